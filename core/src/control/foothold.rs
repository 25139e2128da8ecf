//! The stride's control towards a selected policy's goal, landing on its foothold:
//! the BHop deadbeat (25)–(29) and the SLIP deadbeat (12)–(16) with the leg angle
//! restricted to the planned ground.

use crate::model::bhop::{self, BhopControl};
use crate::model::slip::{self, theta_range_for_toe, SlipControl, SlipError, SlipLimits};
use crate::model::{Apex, ModelError, Params};
use crate::terrain::{Segment, Terrain};
use thiserror::Error;

/// Margin kept from the edges of the flat ground a foot is meant to land on, m.
pub const FOOTHOLD_MARGIN: f64 = 0.05;

/// Where the planner means the foot to land: the selected policy's ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Foothold {
    /// Ground height as the planner sees it, m.
    pub height: f64,
    /// Where on that ground the foot may land, `(y_lo, y_hi)`, m: the flat stretch
    /// holding the policy's segment, [`FOOTHOLD_MARGIN`] in from its edges.
    pub window: (f64, f64),
}

impl Foothold {
    /// The foothold of `segment`, given the flat ground `flat` (`(y_lo, y_hi)`, m)
    /// it lies on as the planner knows it: that ground less the margin, or the
    /// segment alone where the ground is unknown or the margin would not hold the
    /// segment.
    pub fn on(segment: &Segment, flat: Option<(f64, f64)>) -> Foothold {
        let (left, right) = (segment.left(), segment.right());
        let window = flat
            .map(|(a, b)| (a + FOOTHOLD_MARGIN, b - FOOTHOLD_MARGIN))
            .filter(|&(a, b)| a <= left && right <= b)
            .unwrap_or((left, right));
        Foothold {
            height: segment.height(),
            window,
        }
    }

    /// [`Foothold::on`] with the flat ground read from `ground`, the terrain as
    /// the planner knows it (`None`: unknown).
    pub fn on_ground(segment: &Segment, ground: Option<&Terrain>) -> Foothold {
        Foothold::on(
            segment,
            ground.and_then(|t| t.flat_extent(segment.center())),
        )
    }
}

/// Why no control for a stride was found.
#[derive(Debug, Error)]
pub enum ControlError {
    /// The BHop deadbeat (25)–(29) has no solution.
    #[error(transparent)]
    Bhop(#[from] ModelError),
    /// No admissible touchdown angle puts the SLIP toe on the foothold.
    #[error("no leg angle puts the toe on the planned foothold")]
    NoLegAngle {
        /// The foothold window, `(y_lo, y_hi)`, m.
        window: (f64, f64),
    },
    /// The SLIP deadbeat (12)–(16) failed.
    #[error(transparent)]
    Slip(#[from] SlipError),
}

/// The BHop deadbeat control (25)–(29) from apex `from` to apex `to` (world
/// frame, m, m/s) with the virtual ground at the foothold's height.
pub fn bhop_toward(
    p: &Params,
    from: Apex,
    to: Apex,
    foothold: &Foothold,
) -> Result<BhopControl, ControlError> {
    Ok(bhop::deadbeat(p, from, to, foothold.height)?)
}

/// The SLIP deadbeat control (12)–(16) from apex `from` to apex `to` (world frame,
/// m, m/s), searched only among the leg angles of `limits` that put the toe on
/// the foothold's window (Section VII: the SLIP toe, not the body, picks the
/// ground it lands on).
pub fn slip_toward(
    p: &Params,
    limits: &SlipLimits,
    from: Apex,
    to: Apex,
    foothold: &Foothold,
) -> Result<SlipControl, ControlError> {
    let h = foothold.height;
    let theta = theta_range_for_toe(p, from, h, foothold.window, limits.theta_td).ok_or(
        ControlError::NoLegAngle {
            window: foothold.window,
        },
    )?;
    let limits = SlipLimits {
        theta_td: theta,
        ..*limits
    };
    Ok(slip::deadbeat(p, from, to, h, &limits)?.u)
}
