//! The spring-loaded inverted pendulum (SLIP) model, Section IV-A: a point mass
//! `m` on a massless telescoping leg of rest length `ρ0`, ballistic in flight
//! (17), with the stance dynamics (10) and the once-per-step control
//! `u = [θ_td, k_c, k_d]` of (11): the leg angle at touchdown and the spring
//! constants during compression and decompression.
//!
//! The apex return map (11) `Z' = f_a(Z, u)` is computed numerically (not with
//! the paper's approximate analytic map, its ref. 41): [`descent`] (ballistic, touchdown when
//! `z − ρ0 cos θ_td = h`), [`stance`] (10) and the ballistic ascent to the next
//! apex ([`ascent`]). Switching the spring at the bottom from `k_c` to `k_d`
//! changes the mechanical energy by `½ (k_d − k_c)(ρ0 − ρ_b)²`, the energy
//! balance behind (12).
//!
//! Conventions (ARCHITECTURE): world frame, apex `z` is the world height of the
//! centre of mass, `θ` is measured from the vertical and `θ > 0` puts the toe
//! ahead of the body, at `y + ρ0 sin θ_td` at touchdown.

mod deadbeat;
mod error;
mod integrator;
mod stance;
mod tableau;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_events;

pub use deadbeat::{bhop_gain_of_ratio, deadbeat, theta_range_for_toe, SlipDeadbeat, SlipLimits};
pub use error::SlipError;
pub use stance::{stance, StanceResult, MAX_STANCE_TIME};

use super::{Apex, FlightState, Params};
use serde::{Deserialize, Serialize};

/// A common leg stiffness for the paper's hopper (`m = 80 kg`, `ρ0 = 1 m`), N/m:
/// the paper gives none; ERRATA takes `k = 20 kN/m` (`k ρ0 / (m g) ≈ 25`).
pub const DEFAULT_STIFFNESS: f64 = 20_000.0;

/// SLIP control `u = [θ_td, k_c, k_d]` of (11): touchdown leg angle (rad,
/// `θ > 0` puts the toe ahead), compression and decompression stiffness (N/m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SlipControl {
    /// Leg angle from the vertical at touchdown `θ_td`, rad.
    pub theta_td: f64,
    /// Spring constant during compression `k_c`, N/m.
    pub k_c: f64,
    /// Spring constant during decompression `k_d`, N/m.
    pub k_d: f64,
}

impl SlipControl {
    /// A control from its three components.
    pub const fn new(theta_td: f64, k_c: f64, k_d: f64) -> Self {
        SlipControl { theta_td, k_c, k_d }
    }

    /// `[θ_td, k_c, k_d]`.
    pub fn to_array(self) -> [f64; 3] {
        [self.theta_td, self.k_c, self.k_d]
    }

    /// The control from `[θ_td, k_c, k_d]`.
    pub fn from_array(u: [f64; 3]) -> Self {
        SlipControl::new(u[0], u[1], u[2])
    }

    /// Refuses NaN and infinite components.
    pub fn check_finite(self) -> Result<Self, SlipError> {
        finite("theta_td", self.theta_td)?;
        finite("k_c", self.k_c)?;
        finite("k_d", self.k_d)?;
        Ok(self)
    }
}

/// `Err(NonFinite)` unless `v` is finite.
fn finite(what: &'static str, v: f64) -> Result<f64, SlipError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(SlipError::NonFinite { what, value: v })
    }
}

/// Mass, rest length and gravity must be positive and finite.
fn check_params(p: &Params) -> Result<(), SlipError> {
    for (what, v) in [("mass", p.mass), ("rho0", p.rho0), ("g", p.g)] {
        finite(what, v)?;
        if v <= 0.0 {
            return Err(SlipError::InvalidParams { what, value: v });
        }
    }
    Ok(())
}

/// A finite control with positive stiffnesses and `|θ_td| < π/2`.
fn check_control(u: SlipControl) -> Result<(), SlipError> {
    u.check_finite()?;
    if u.theta_td.abs() >= std::f64::consts::FRAC_PI_2 {
        return Err(SlipError::ToeMisses {
            theta_td: u.theta_td,
        });
    }
    for (which, v) in [("k_c", u.k_c), ("k_d", u.k_d)] {
        if v <= 0.0 {
            return Err(SlipError::NonPositiveStiffness { which, value: v });
        }
    }
    Ok(())
}

fn check_apex(apex: Apex) -> Result<(), SlipError> {
    finite("apex y", apex.y)?;
    finite("apex z", apex.z)?;
    finite("apex ydot", apex.ydot)?;
    Ok(())
}

/// Descent (17) from an apex to touchdown on flat ground of height `h` with the
/// leg held at `θ_td`: touchdown when `z − ρ0 cos θ_td = h`, the toe then at
/// `(y + ρ0 sin θ_td, h)`.
///
/// Fails if `|θ_td| ≥ π/2` ([`SlipError::ToeMisses`]) or the apex is below the
/// touchdown height ([`SlipError::ApexTooLow`]).
pub fn descent(p: &Params, apex: Apex, theta_td: f64, h: f64) -> Result<FlightState, SlipError> {
    check_params(p)?;
    check_apex(apex)?;
    finite("theta_td", theta_td)?;
    finite("ground height h", h)?;
    if theta_td.abs() >= std::f64::consts::FRAC_PI_2 {
        return Err(SlipError::ToeMisses { theta_td });
    }
    let z_td = h + p.rho0 * theta_td.cos();
    let fall = apex.z - z_td;
    if fall < 0.0 {
        return Err(SlipError::ApexTooLow {
            z: apex.z,
            touchdown_height: z_td,
        });
    }
    let t = (2.0 * fall / p.g).sqrt();
    Ok(FlightState {
        y: apex.y + apex.ydot * t,
        z: z_td,
        ydot: apex.ydot,
        zdot: -p.g * t,
    })
}

/// Ascent (17) from liftoff to the apex of the following flight.
///
/// Fails with [`SlipError::NoApex`] unless `ż > 0` at liftoff.
pub fn ascent(p: &Params, lo: FlightState) -> Result<Apex, SlipError> {
    check_params(p)?;
    finite("liftoff zdot", lo.zdot)?;
    if lo.zdot <= 0.0 {
        return Err(SlipError::NoApex { zdot: lo.zdot });
    }
    let apex = Apex {
        y: lo.y + lo.ydot * lo.zdot / p.g,
        z: lo.z + lo.zdot * lo.zdot / (2.0 * p.g),
        ydot: lo.ydot,
    };
    check_apex(apex)?;
    Ok(apex)
}

/// The SLIP apex return map (11) on flat ground of height `h`: descent, stance
/// (10), ascent.
pub fn apex_return_map(p: &Params, apex: Apex, u: SlipControl, h: f64) -> Result<Apex, SlipError> {
    stride(p, apex, u, h).map(|(a, _)| a)
}

/// The apex return map (11), also returning the stance (for diagnostics and the
/// deadbeat controller of (12)–(16)).
pub fn stride(
    p: &Params,
    apex: Apex,
    u: SlipControl,
    h: f64,
) -> Result<(Apex, StanceResult), SlipError> {
    check_control(u)?;
    let td = descent(p, apex, u.theta_td, h)?;
    let st = stance(p, td, u, h)?;
    Ok((ascent(p, st.liftoff)?, st))
}
