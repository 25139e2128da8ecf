//! The BHop model in the closed loop: the analytic deadbeat controller (25)–(29),
//! the instantaneous stance map (18) at the virtual ground, and a virtual foot `ρ0`
//! straight below the body.

use crate::outcome::Failure;
use crate::runner::{Foothold, Hopper, StanceFailure};
use stride_core::control::{bhop_toward, ControlError};
use stride_core::model::bhop::{stance, BhopControl};
use stride_core::model::{Apex, FlightState, Params};

/// The ball-hopper of Section IV-B.
#[derive(Debug, Clone, Copy, Default)]
pub struct Bhop {
    /// Mass, leg length, gravity.
    pub params: Params,
}

impl Hopper for Bhop {
    fn params(&self) -> &Params {
        &self.params
    }

    fn control(&self, from: Apex, to: Apex, foothold: &Foothold) -> Result<[f64; 3], ControlError> {
        bhop_toward(&self.params, from, to, foothold).map(|u| u.to_array())
    }

    fn touchdown_offset(&self, _u: &[f64; 3]) -> (f64, f64) {
        (0.0, -self.params.rho0)
    }

    fn stance(
        &self,
        td: FlightState,
        u: &[f64; 3],
        _h: f64,
    ) -> Result<(FlightState, (f64, f64)), StanceFailure> {
        let lo = stance(td, BhopControl::from_array(*u));
        if lo.zdot <= 0.0 {
            return Err(StanceFailure {
                kind: Failure::Collision,
                at: [lo.y, lo.z],
                detail: format!("no liftoff: vertical liftoff velocity {:.3} m/s", lo.zdot),
            });
        }
        Ok((lo, (0.0, -self.params.rho0)))
    }
}
