//! Running models: the state conventions shared by every model and the
//! ball-hopper (BHop) model of Section IV-B.
//!
//! Conventions (ARCHITECTURE): world frame, `y` horizontal, `z` vertical, gravity
//! `g` along −z; an apex state `Z = [y, z, ẏ]` (2) carries the **world** height of
//! the centre of mass.

pub mod bhop;
pub mod slip;

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Standard gravity used throughout the paper's experiments, m/s².
pub const G: f64 = 9.81;

/// Largest magnitude of an apex component accepted from outside (a goal, a
/// start), in m or m/s. At 1e6 m an `f64` position still resolves 1.2e-10 m, a
/// tenth of the 1e-9 m tolerances the terrain's touching tests use; beyond a few
/// times that, positions are coarser than those tolerances.
pub const MAX_APEX_COMPONENT: f64 = 1e6;

/// Physical parameters of a hopper (Section VI-A: `m = 80 kg`, `ρ0 = 1 m`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Params {
    /// Body mass `m`, kg.
    pub mass: f64,
    /// Rest leg length `ρ0`, m. The BHop model's virtual ground is `ρ0` above the ground.
    pub rho0: f64,
    /// Gravitational acceleration `g`, m/s².
    pub g: f64,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            mass: 80.0,
            rho0: 1.0,
            g: G,
        }
    }
}

impl Params {
    /// Refuses a mass, rest length or gravity that is not a positive finite number:
    /// every map divides by `g` and scales by `m` and `ρ0`.
    pub fn validate(&self) -> Result<(), ModelError> {
        for (what, value) in [("mass", self.mass), ("rho0", self.rho0), ("g", self.g)] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ModelError::InvalidParams { what, value });
            }
        }
        Ok(())
    }

    /// Apex energy (Section III-B) of an apex at world height `z` and speed `ẏ`
    /// above ground of height `h`: `E = m g (z − h − ρ0) + ½ m ẏ²`, joules.
    pub fn apex_energy(&self, z: f64, ydot: f64, h: f64) -> f64 {
        self.mass * self.g * (z - h - self.rho0) + 0.5 * self.mass * ydot * ydot
    }
}

/// Apex state `Z = [y, z, ẏ]` (2): position (m, world frame) and horizontal speed (m/s)
/// at the top of a flight phase, where `ż = 0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Apex {
    /// Horizontal position, m.
    pub y: f64,
    /// World height of the centre of mass, m.
    pub z: f64,
    /// Horizontal speed, m/s.
    pub ydot: f64,
}

impl Apex {
    /// An apex state from its three components, unchecked: for constants and
    /// computed states. Values from outside go through [`Apex::try_new`] (or
    /// [`Apex::check_bounded`]); every library entry point that takes an apex
    /// checks it.
    pub const fn new(y: f64, z: f64, ydot: f64) -> Self {
        Apex { y, z, ydot }
    }

    /// An apex state whose components are finite and at most
    /// [`MAX_APEX_COMPONENT`] in magnitude.
    pub fn try_new(y: f64, z: f64, ydot: f64) -> Result<Self, ModelError> {
        Apex { y, z, ydot }.check_bounded()
    }

    /// Refuses NaN, infinite, and components larger than [`MAX_APEX_COMPONENT`].
    pub fn check_bounded(self) -> Result<Self, ModelError> {
        self.check_finite()?;
        for (what, value) in [("y", self.y), ("z", self.z), ("ydot", self.ydot)] {
            if value.abs() > MAX_APEX_COMPONENT {
                return Err(ModelError::OutOfRange {
                    what,
                    value,
                    max: MAX_APEX_COMPONENT,
                });
            }
        }
        Ok(self)
    }

    /// `[y, z, ẏ]`.
    pub fn to_array(self) -> [f64; 3] {
        [self.y, self.z, self.ydot]
    }

    /// The apex from `[y, z, ẏ]`.
    pub fn from_array(a: [f64; 3]) -> Self {
        Apex::new(a[0], a[1], a[2])
    }

    /// Refuses NaN and infinite components.
    pub fn check_finite(self) -> Result<Self, ModelError> {
        for (name, v) in [("y", self.y), ("z", self.z), ("ydot", self.ydot)] {
            if !v.is_finite() {
                return Err(ModelError::NonFinite {
                    what: name,
                    value: v,
                });
            }
        }
        Ok(self)
    }

    /// Largest absolute component difference (m and m/s mixed, as in the paper's
    /// apex coordinates).
    pub fn max_abs_diff(self, other: Apex) -> f64 {
        (self.y - other.y)
            .abs()
            .max((self.z - other.z).abs())
            .max((self.ydot - other.ydot).abs())
    }
}

/// Flight state `X = [y, z, ẏ, ż]` (1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlightState {
    /// Horizontal position, m.
    pub y: f64,
    /// World height, m.
    pub z: f64,
    /// Horizontal velocity, m/s.
    pub ydot: f64,
    /// Vertical velocity, m/s.
    pub zdot: f64,
}

/// What can go wrong when evaluating a model's maps.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ModelError {
    /// An input was NaN or infinite.
    #[error("{what} is not a finite number ({value})")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// The apex lies below the virtual ground of the ground it is meant to land on.
    #[error(
        "apex height {z} m is below the virtual ground {virtual_ground} m \
         (ground height + leg length): the leg would already be in the ground"
    )]
    BelowVirtualGround {
        /// The apex's world height, m.
        z: f64,
        /// Ground height + ρ0, m.
        virtual_ground: f64,
    },
    /// The stance map sends the body downwards: there is no liftoff, so no next apex.
    #[error("the control gives a liftoff velocity ż = {zdot} m/s that does not leave the ground")]
    NoLiftoff {
        /// Vertical liftoff velocity, m/s.
        zdot: f64,
    },
    /// An input is finite but larger in magnitude than the model accepts.
    #[error("{what} = {value:e} is out of range: its magnitude must be at most {max:e}")]
    OutOfRange {
        /// Which input.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The largest magnitude accepted.
        max: f64,
    },
    /// A physical parameter is not a positive finite number.
    #[error("parameter {what} = {value} must be a positive finite number")]
    InvalidParams {
        /// Which parameter.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// The map's result overflowed: finite inputs so large that the next state is not.
    #[error("the {what} is not finite ({value}): the inputs are too large for one stride")]
    Overflow {
        /// Which result.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// No control of the model's form reaches the target apex from the initial one.
    #[error("no control reaches the target apex: {reason}")]
    Unreachable {
        /// Why.
        reason: &'static str,
    },
}
