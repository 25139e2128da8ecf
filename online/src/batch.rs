//! One rule for a batch of terrain patches, shared by the in-process
//! [`crate::runtime`] and the `stride planner` process: every patch is checked on
//! its own (well formed, and within the [`crate::limits`]); a refused patch is
//! reported with its reason and nothing of it is merged, and every other patch of
//! the batch is merged in one planner update. A bad patch never costs the good
//! ones beside it.

use crate::limits::{
    MAX_COORDINATE, MAX_PATCH_HEIGHT, MAX_PATCH_LENGTH, MAX_PATCH_REACH, MAX_PATCH_REGIONS,
};
use crate::patch::{PatchError, TerrainPatch};
use crate::planner::{OnlineError, OnlinePlanner, UpdateReport};
use stride_core::model::Apex;
use thiserror::Error;

/// Why one patch of a batch was refused.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PatchRefusal {
    /// The patch itself is malformed.
    #[error(transparent)]
    Malformed(#[from] PatchError),
    /// An end of the window lies beyond [`MAX_COORDINATE`].
    #[error("terrain patch [{from}, {to}]: |y| must be at most {max} m")]
    Coordinate {
        /// Left end.
        from: f64,
        /// Right end.
        to: f64,
        /// [`MAX_COORDINATE`].
        max: f64,
    },
    /// The window is longer than [`MAX_PATCH_LENGTH`].
    #[error("terrain patch [{from}, {to}] is {} m long; at most {max} m (send longer ground in several patches)", to - from)]
    Length {
        /// Left end.
        from: f64,
        /// Right end.
        to: f64,
        /// [`MAX_PATCH_LENGTH`].
        max: f64,
    },
    /// The window lies further than [`MAX_PATCH_REACH`] from the known ground and
    /// the robot.
    #[error("terrain patch [{from}, {to}] lies {distance} m from the known ground and the robot [{lo}, {hi}]; at most {max} m")]
    Reach {
        /// Left end.
        from: f64,
        /// Right end.
        to: f64,
        /// Left end of what the planner knows (ground and robot).
        lo: f64,
        /// Right end of it.
        hi: f64,
        /// Gap between the two, m.
        distance: f64,
        /// [`MAX_PATCH_REACH`].
        max: f64,
    },
    /// A region's height exceeds [`MAX_PATCH_HEIGHT`].
    #[error("terrain patch region {index} at height {height} m: |height| must be at most {max} m")]
    Height {
        /// Index of the region.
        index: usize,
        /// Its height.
        height: f64,
        /// [`MAX_PATCH_HEIGHT`].
        max: f64,
    },
    /// More regions than [`MAX_PATCH_REGIONS`].
    #[error("terrain patch with {count} regions; at most {max}")]
    Regions {
        /// Regions given.
        count: usize,
        /// [`MAX_PATCH_REGIONS`].
        max: usize,
    },
}

/// What [`apply_patches`] did.
#[derive(Debug, Default)]
pub struct BatchOutcome {
    /// Patches merged.
    pub applied: usize,
    /// Refused patches: index in the batch and why.
    pub refused: Vec<(usize, PatchRefusal)>,
    /// The planner update of the accepted patches (`None` if none was accepted).
    pub update: Option<Result<UpdateReport, OnlineError>>,
}

/// Checks `p` against the limits, given the interval `known` the planner already
/// knows (ground and robot), if any.
pub fn check_patch(p: &TerrainPatch, known: Option<(f64, f64)>) -> Result<(), PatchRefusal> {
    let (from, to) = (p.from, p.to);
    // The limits first (each false for NaN, which `validate` then names): they
    // are tighter than the terrain's own, which `validate` applies to regions.
    let finite = from.is_finite() && to.is_finite();
    if finite && (from.abs() > MAX_COORDINATE || to.abs() > MAX_COORDINATE) {
        return Err(PatchRefusal::Coordinate {
            from,
            to,
            max: MAX_COORDINATE,
        });
    }
    if finite && to - from > MAX_PATCH_LENGTH {
        return Err(PatchRefusal::Length {
            from,
            to,
            max: MAX_PATCH_LENGTH,
        });
    }
    if p.regions.len() > MAX_PATCH_REGIONS {
        return Err(PatchRefusal::Regions {
            count: p.regions.len(),
            max: MAX_PATCH_REGIONS,
        });
    }
    if let Some((index, r)) = p
        .regions
        .iter()
        .enumerate()
        .find(|(_, r)| r.height.abs() > MAX_PATCH_HEIGHT)
    {
        return Err(PatchRefusal::Height {
            index,
            height: r.height,
            max: MAX_PATCH_HEIGHT,
        });
    }
    p.validate()?;
    if let Some((lo, hi)) = known {
        let distance = (lo - to).max(from - hi).max(0.0);
        if distance > MAX_PATCH_REACH {
            return Err(PatchRefusal::Reach {
                from,
                to,
                lo,
                hi,
                distance,
                max: MAX_PATCH_REACH,
            });
        }
    }
    Ok(())
}

/// What `planner` knows: the hull of its known ground and its robot's last apex
/// (what [`check_patch`] measures a patch's reach from).
pub fn known_hull(planner: &OnlinePlanner) -> Option<(f64, f64)> {
    let robot = planner.robot().map(|z| (z.y, z.y));
    match (planner.known().span(), robot) {
        (Some((a, b)), Some((y, _))) => Some((a.min(y), b.max(y))),
        (s, r) => s.or(r),
    }
}

/// Checks every patch of `patches` (in order: an accepted patch widens what the
/// planner knows for the next), and merges the accepted ones in one
/// [`OnlinePlanner::update`]. See the [module docs](self).
pub fn apply_patches(planner: &mut OnlinePlanner, patches: &[TerrainPatch]) -> BatchOutcome {
    let (good, mut out) = accepted(planner, patches);
    if !good.is_empty() {
        out.update = Some(planner.update(&good));
    }
    out
}

/// [`apply_patches`] with the robot's newest apex `z` taken in the same update
/// ([`OnlinePlanner::update_at`]: one repair for both); with no patch accepted,
/// the apex alone ([`OnlinePlanner::apex`]), whose result is then `update`.
pub fn apply_patches_at(
    planner: &mut OnlinePlanner,
    patches: &[TerrainPatch],
    z: Apex,
) -> BatchOutcome {
    let (good, mut out) = accepted(planner, patches);
    out.update = Some(if good.is_empty() {
        planner.apex(z)
    } else {
        planner.update_at(&good, z)
    });
    out
}

/// The patches of `patches` that pass [`check_patch`], and the outcome so far.
fn accepted(
    planner: &OnlinePlanner,
    patches: &[TerrainPatch],
) -> (Vec<TerrainPatch>, BatchOutcome) {
    let mut out = BatchOutcome::default();
    let mut known = known_hull(planner);
    let mut good = Vec::with_capacity(patches.len());
    for (i, p) in patches.iter().enumerate() {
        match check_patch(p, known) {
            Ok(()) => {
                known = Some(known.map_or((p.from, p.to), |(a, b)| (a.min(p.from), b.max(p.to))));
                good.push(p.clone());
            }
            Err(e) => out.refused.push((i, e)),
        }
    }
    out.applied = good.len();
    (good, out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use stride_core::terrain::Region;

    fn patch(from: f64, to: f64, height: f64) -> TerrainPatch {
        TerrainPatch {
            from,
            to,
            stamp: 1,
            regions: vec![Region { from, to, height }],
        }
    }

    #[test]
    fn each_limit_refuses_with_its_own_reason() {
        let near = Some((0.0, 3.0));
        assert_eq!(check_patch(&patch(3.0, 6.0, 0.0), near), Ok(()));
        assert!(matches!(
            check_patch(&patch(1e12, 1e12 + 3.0, 0.0), None),
            Err(PatchRefusal::Coordinate { .. })
        ));
        assert!(matches!(
            check_patch(&patch(0.0, 1e5, 0.0), None),
            Err(PatchRefusal::Length { .. })
        ));
        assert!(matches!(
            check_patch(&patch(500.0, 503.0, 0.0), near),
            Err(PatchRefusal::Reach { distance, .. }) if distance == 497.0
        ));
        assert!(matches!(
            check_patch(&patch(0.0, 3.0, 1e6), near),
            Err(PatchRefusal::Height { index: 0, .. })
        ));
        assert!(matches!(
            check_patch(&patch(3.0, 1.0, 0.0), near),
            Err(PatchRefusal::Malformed(PatchError::Interval { .. }))
        ));
    }
}
