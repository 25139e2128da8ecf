//! The ball-hopper (BHop) model, Section IV-B: ballistic flight (17), an
//! instantaneous controllable stance transition (18)–(21) at the virtual ground
//! `h + ρ0`, the apex return map (22)–(24) and its analytic deadbeat inverse
//! (25)–(29).
//!
//! All maps take the height `h` of the ground the hopper touches down on; heights
//! are world heights (ARCHITECTURE conventions).

use super::{Apex, FlightState, ModelError, Params};
use serde::{Deserialize, Serialize};

/// BHop control `u = [Δy, θ, k]` (18)–(21): horizontal shift during stance (m),
/// touchdown angle (rad, `θ > 0` puts the toe ahead of the body), velocity gain
/// along the leg (dimensionless, `k = k_d/k_c` of the SLIP model).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BhopControl {
    /// Horizontal shift `Δy`, m.
    pub dy: f64,
    /// Touchdown angle `θ`, rad.
    pub theta: f64,
    /// Velocity gain `k`.
    pub k: f64,
}

impl BhopControl {
    /// `[Δy, θ, k]`.
    pub fn to_array(self) -> [f64; 3] {
        [self.dy, self.theta, self.k]
    }

    /// The control from `[Δy, θ, k]`.
    pub fn from_array(u: [f64; 3]) -> Self {
        BhopControl {
            dy: u[0],
            theta: u[1],
            k: u[2],
        }
    }

    /// Refuses NaN and infinite components.
    pub fn check_finite(self) -> Result<Self, ModelError> {
        for (name, v) in [("dy", self.dy), ("theta", self.theta), ("k", self.k)] {
            if !v.is_finite() {
                return Err(ModelError::NonFinite {
                    what: name,
                    value: v,
                });
            }
        }
        Ok(self)
    }
}

/// Descent map (23): from an apex to touchdown on the virtual ground `h + ρ0`.
///
/// # Arguments
/// * `apex` — world apex state; must lie at or above `h + ρ0`.
/// * `h` — ground height under the touchdown, m.
///
/// # Returns
/// The flight state at touchdown (`z = h + ρ0`, `ż ≤ 0`).
pub fn descent(p: &Params, apex: Apex, h: f64) -> Result<FlightState, ModelError> {
    apex.check_finite()?;
    let zeta = apex.z - h - p.rho0;
    if zeta < 0.0 {
        return Err(ModelError::BelowVirtualGround {
            z: apex.z,
            virtual_ground: h + p.rho0,
        });
    }
    let t = (2.0 * zeta / p.g).sqrt();
    Ok(FlightState {
        y: apex.y + apex.ydot * t,
        z: h + p.rho0,
        ydot: apex.ydot,
        zdot: -(2.0 * p.g * zeta).sqrt(),
    })
}

/// Stance velocity map, the lower-right block of `A` (19)–(20):
/// `R(θ) diag(1, −k) R(−θ)` applied to `[ẏ, ż]`. The velocity component along
/// `(cos θ, sin θ)` is kept; the component along the leg `(−sin θ, cos θ)` is
/// reversed and scaled by `k`.
pub fn stance_velocity(theta: f64, k: f64, ydot: f64, zdot: f64) -> (f64, f64) {
    let (s, c) = theta.sin_cos();
    let a = 1.0 - (1.0 + k) * s * s;
    let b = (1.0 + k) * s * c;
    let d = 1.0 - (1.0 + k) * c * c;
    (a * ydot + b * zdot, b * ydot + d * zdot)
}

/// Stance map `F_s` (18): `X_lo = A X_td + B`, with `B = [Δy, 0, 0, 0]` (21).
pub fn stance(td: FlightState, u: BhopControl) -> FlightState {
    let (ydot, zdot) = stance_velocity(u.theta, u.k, td.ydot, td.zdot);
    FlightState {
        y: td.y + u.dy,
        z: td.z,
        ydot,
        zdot,
    }
}

/// Ascent map `F_u` (24): from liftoff (`ż > 0`) to the next apex.
pub fn ascent(p: &Params, lo: FlightState) -> Result<Apex, ModelError> {
    if lo.zdot.is_nan() || lo.zdot < 0.0 {
        return Err(ModelError::NoLiftoff { zdot: lo.zdot });
    }
    Ok(Apex {
        y: lo.y + lo.ydot * lo.zdot / p.g,
        z: lo.z + lo.zdot * lo.zdot / (2.0 * p.g),
        ydot: lo.ydot,
    })
}

/// Apex return map `F_a = F_u ∘ F_s ∘ F_d` (22): the next apex after one stride
/// on flat ground of height `h`.
pub fn apex_return_map(p: &Params, apex: Apex, u: BhopControl, h: f64) -> Result<Apex, ModelError> {
    p.validate()?;
    u.check_finite()?;
    if !h.is_finite() {
        return Err(ModelError::NonFinite {
            what: "ground height",
            value: h,
        });
    }
    let next = ascent(p, stance(descent(p, apex, h)?, u))?;
    for (what, value) in [
        ("next apex y", next.y),
        ("next apex z", next.z),
        ("next apex ydot", next.ydot),
    ] {
        if !value.is_finite() {
            return Err(ModelError::Overflow { what, value });
        }
    }
    Ok(next)
}

/// Inverse of the ascent map: the liftoff state (on the virtual ground `h + ρ0`)
/// whose apex is `target`.
pub fn liftoff_for(p: &Params, target: Apex, h: f64) -> Result<FlightState, ModelError> {
    target.check_finite()?;
    let zeta = target.z - h - p.rho0;
    if zeta < 0.0 {
        return Err(ModelError::BelowVirtualGround {
            z: target.z,
            virtual_ground: h + p.rho0,
        });
    }
    let zdot = (2.0 * p.g * zeta).sqrt();
    Ok(FlightState {
        y: target.y - target.ydot * zdot / p.g,
        z: h + p.rho0,
        ydot: target.ydot,
        zdot,
    })
}

/// Analytic deadbeat controller (25)–(29): the unique control (θ modulo π) whose
/// stride from `from` lands exactly on `to`, touching down and lifting off on
/// ground of height `h`.
///
/// `Δy` is (26). The velocity change `Δv = v_lo − v_td` lies along the leg, which
/// gives `tan θ = −Δẏ/Δż` (28) (θ is returned in `(−π/2, π/2]`; the stance map is
/// π-periodic in θ, ERRATA), and (29) for `k` (with `ż_ld, ẏ_ld` read as
/// `ż_td, ẏ_td`, ERRATA).
///
/// The result is not checked against any template's control limits.
pub fn deadbeat(p: &Params, from: Apex, to: Apex, h: f64) -> Result<BhopControl, ModelError> {
    p.validate()?;
    if !h.is_finite() {
        return Err(ModelError::NonFinite {
            what: "ground height",
            value: h,
        });
    }
    let td = descent(p, from, h)?;
    let lo = liftoff_for(p, to, h)?;
    let (dvy, dvz) = (lo.ydot - td.ydot, lo.zdot - td.zdot);
    let dv2 = dvy * dvy + dvz * dvz;
    let dy = lo.y - td.y;
    // Same velocity before and after: any leg angle with a radial-free stance works.
    let scale = 1.0 + td.ydot.abs() + td.zdot.abs();
    if dv2.sqrt() <= 1e-12 * scale {
        return Ok(BhopControl {
            dy,
            theta: 0.0,
            k: 1.0,
        });
    }
    // (29): k = |Δv|² / (v_td · (v_td − v_lo)) − 1.
    let denom = -(td.ydot * dvy + td.zdot * dvz);
    if denom <= 1e-12 * dv2 {
        return Err(ModelError::Unreachable {
            reason: "the required velocity change has no component against the touchdown velocity \
                     (it would need k ≤ −1 or an infinite gain)",
        });
    }
    let k = dv2 / denom - 1.0;
    // (28) modulo π into (−π/2, π/2].
    let mut theta = (-dvy).atan2(dvz);
    if theta > std::f64::consts::FRAC_PI_2 {
        theta -= std::f64::consts::PI;
    } else if theta <= -std::f64::consts::FRAC_PI_2 {
        theta += std::f64::consts::PI;
    }
    Ok(BhopControl { dy, theta, k })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stance_block_matches_rotation_form() {
        // R(θ) diag(1, −k) R(−θ) computed by matrix products, against (20).
        let (theta, k) = (0.37_f64, 1.2);
        let r = |t: f64| nalgebra::Matrix2::new(t.cos(), -t.sin(), t.sin(), t.cos());
        let m = r(theta) * nalgebra::Matrix2::new(1.0, 0.0, 0.0, -k) * r(-theta);
        let v = nalgebra::Vector2::new(0.8, -3.1);
        let want = m * v;
        let got = stance_velocity(theta, k, v.x, v.y);
        assert!((got.0 - want.x).abs() < 1e-14 && (got.1 - want.y).abs() < 1e-14);
    }

    #[test]
    fn energy_scales_only_along_the_leg() {
        let p = Params::default();
        let td = descent(&p, Apex::new(0.0, 1.6, 0.9), 0.0).unwrap();
        let lo = stance(
            td,
            BhopControl {
                dy: 0.1,
                theta: 0.2,
                k: 1.0,
            },
        );
        let e = |s: FlightState| s.ydot * s.ydot + s.zdot * s.zdot;
        assert!((e(td) - e(lo)).abs() < 1e-12, "k = 1 must conserve speed");
        let lo2 = stance(
            td,
            BhopControl {
                dy: 0.1,
                theta: 0.2,
                k: 1.3,
            },
        );
        assert!(e(lo2) > e(td));
    }

    #[test]
    fn deadbeat_hits_target() {
        let p = Params::default();
        let from = Apex::new(0.3, 1.7, 0.6);
        let to = Apex::new(0.9, 1.55, 0.8);
        let u = deadbeat(&p, from, to, 0.2).unwrap();
        let got = apex_return_map(&p, from, u, 0.2).unwrap();
        assert!(got.max_abs_diff(to) < 1e-12, "{got:?} vs {to:?}");
    }

    #[test]
    fn below_virtual_ground_is_refused() {
        let p = Params::default();
        assert!(matches!(
            descent(&p, Apex::new(0.0, 0.9, 0.0), 0.0),
            Err(ModelError::BelowVirtualGround { .. })
        ));
        assert!(matches!(
            deadbeat(
                &p,
                Apex::new(0.0, f64::NAN, 0.0),
                Apex::new(0.0, 1.5, 0.0),
                0.0
            ),
            Err(ModelError::NonFinite { .. })
        ));
    }
}
