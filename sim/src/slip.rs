//! The SLIP model in the closed loop (Section VII): the position-aware deadbeat
//! controller (12)–(16) towards the BHop plan's goals
//! (`stride_core::control::slip_toward`), the toe touching down at
//! `θ_td` on whatever ground lies under it, and the stance dynamics (10) integrated
//! on the true ground.

use crate::outcome::Failure;
use crate::runner::{Foothold, Hopper, StanceFailure};
use stride_core::control::{slip_toward, ControlError};
use stride_core::model::slip::{stance, SlipControl, SlipError, SlipLimits};
use stride_core::model::{Apex, FlightState, Params};

/// The spring-loaded inverted pendulum of Section IV-A.
#[derive(Debug, Clone, Copy, Default)]
pub struct Slip {
    /// Mass, leg length, gravity.
    pub params: Params,
    /// Admissible controls of the deadbeat controller.
    pub limits: SlipLimits,
}

impl Hopper for Slip {
    fn params(&self) -> &Params {
        &self.params
    }

    fn control(&self, from: Apex, to: Apex, foothold: &Foothold) -> Result<[f64; 3], ControlError> {
        slip_toward(&self.params, &self.limits, from, to, foothold).map(|u| u.to_array())
    }

    fn touchdown_offset(&self, u: &[f64; 3]) -> (f64, f64) {
        let (s, c) = u[0].sin_cos();
        (self.params.rho0 * s, -self.params.rho0 * c)
    }

    fn stance(
        &self,
        td: FlightState,
        u: &[f64; 3],
        h: f64,
    ) -> Result<(FlightState, (f64, f64)), StanceFailure> {
        let fail = |kind, e: SlipError| StanceFailure {
            kind,
            at: [td.y, td.z],
            detail: e.to_string(),
        };
        match stance(&self.params, td, SlipControl::from_array(*u), h) {
            Ok(st) => {
                if st.liftoff.zdot <= 0.0 {
                    return Err(StanceFailure {
                        kind: Failure::Collision,
                        at: [st.liftoff.y, st.liftoff.z],
                        detail: format!(
                            "lifted off moving down (ż = {:.3} m/s): no apex",
                            st.liftoff.zdot
                        ),
                    });
                }
                let (s, c) = st.theta_liftoff.sin_cos();
                Ok((st.liftoff, (self.params.rho0 * s, -self.params.rho0 * c)))
            }
            Err(e @ SlipError::BodyHitsGround { .. }) => Err(fail(Failure::Collision, e)),
            Err(e) => Err(fail(Failure::Collision, e)),
        }
    }
}
