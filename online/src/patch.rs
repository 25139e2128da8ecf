//! Terrain patches: what a sensor (or a user's mapping pipeline) reports of the
//! ground over an interval.

use serde::{Deserialize, Serialize};
use stride_core::terrain::{Region, TerrainError};
use thiserror::Error;

/// The ground over `[from, to]` as measured at `stamp`: exactly `regions` (clipped to
/// the interval), and holes between and around them.
///
/// A later stamp overrides an earlier one where they overlap; see
/// [`crate::known::KnownTerrain`] for how patches merge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainPatch {
    /// Left end of the measured interval, m.
    pub from: f64,
    /// Right end, m (`> from`).
    pub to: f64,
    /// When it was measured (any monotone clock: sensor sweep count, nanoseconds).
    pub stamp: u64,
    /// The flat stretches of ground seen in `[from, to]`, sorted, non-overlapping.
    pub regions: Vec<Region>,
}

/// Why a patch is refused. Nothing of a refused patch is merged.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PatchError {
    /// The interval is empty, reversed or not finite.
    #[error("terrain patch [{from}, {to}]: the interval must be finite with from < to")]
    Interval {
        /// Left end.
        from: f64,
        /// Right end.
        to: f64,
    },
    /// A region has a non-finite value or `from >= to`.
    #[error("terrain patch region {index} [{from}, {to}) at height {height}: must be finite with from < to")]
    Region {
        /// Index of the region in the patch.
        index: usize,
        /// Its left end.
        from: f64,
        /// Its right end.
        to: f64,
        /// Its height.
        height: f64,
    },
    /// Regions out of order or overlapping.
    #[error("terrain patch region {index} starts at {from}, before the previous region ends at {previous_to}")]
    Overlap {
        /// Index of the offending region.
        index: usize,
        /// Its left end.
        from: f64,
        /// The previous region's right end.
        previous_to: f64,
    },
    /// A region beyond the terrain's limits ([`stride_core::terrain::MAX_POSITION`],
    /// [`stride_core::terrain::MAX_HEIGHT`]): merged, it would make every later
    /// rebuild of the known terrain fail.
    #[error("terrain patch region {index}: `{field}` = {value:?} is beyond the terrain's limit of ±{limit} m")]
    OutOfBounds {
        /// Index of the region in the patch.
        index: usize,
        /// The field (`from`, `to` or `height`).
        field: &'static str,
        /// Its value.
        value: f64,
        /// The limit, m.
        limit: f64,
    },
}

impl TerrainPatch {
    /// Checks the patch; see [`PatchError`].
    pub fn validate(&self) -> Result<(), PatchError> {
        if !(self.from.is_finite() && self.to.is_finite() && self.from < self.to) {
            return Err(PatchError::Interval {
                from: self.from,
                to: self.to,
            });
        }
        let mut previous_to = f64::NEG_INFINITY;
        for (index, r) in self.regions.iter().enumerate() {
            // The terrain's own rule for one region (`Region::check`), named here as
            // this patch's region.
            match r.check(index) {
                Ok(()) => {}
                Err(TerrainError::OutOfBounds {
                    field,
                    value,
                    limit,
                    ..
                }) if r.from < r.to => {
                    return Err(PatchError::OutOfBounds {
                        index,
                        field,
                        value,
                        limit,
                    })
                }
                Err(_) => {
                    return Err(PatchError::Region {
                        index,
                        from: r.from,
                        to: r.to,
                        height: r.height,
                    })
                }
            }
            if r.from < previous_to {
                return Err(PatchError::Overlap {
                    index,
                    from: r.from,
                    previous_to,
                });
            }
            previous_to = r.to;
        }
        Ok(())
    }

    /// The patch as pieces covering `[from, to]` exactly: ground where a region is,
    /// `None` (a hole) elsewhere.
    pub(crate) fn pieces(&self) -> Vec<(f64, f64, Option<f64>)> {
        let mut out = Vec::new();
        let mut at = self.from;
        for r in &self.regions {
            let (a, b) = (r.from.max(self.from), r.to.min(self.to));
            if a >= b {
                continue;
            }
            if a > at {
                out.push((at, a, None));
            }
            out.push((a, b, Some(r.height)));
            at = b;
        }
        if at < self.to {
            out.push((at, self.to, None));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_cover_the_interval_with_holes_between_regions() {
        let p = TerrainPatch {
            from: 0.0,
            to: 3.0,
            stamp: 1,
            regions: vec![Region::new(-1.0, 1.0, 0.0), Region::new(1.5, 2.0, 0.2)],
        };
        assert_eq!(
            p.pieces(),
            vec![
                (0.0, 1.0, Some(0.0)),
                (1.0, 1.5, None),
                (1.5, 2.0, Some(0.2)),
                (2.0, 3.0, None)
            ]
        );
    }

    /// A height a terrain refuses is refused on arrival: merged, it would make
    /// every later rebuild of the known terrain fail, and the planner stick.
    #[test]
    fn a_region_a_terrain_would_refuse_is_refused_on_arrival() {
        let p = TerrainPatch {
            from: 0.0,
            to: 3.0,
            stamp: 1,
            regions: vec![
                Region::new(0.0, 1.0, 0.0),
                Region::new(1.0, 2.0, 2.0 * stride_core::terrain::MAX_HEIGHT),
            ],
        };
        let e = p.validate().unwrap_err();
        assert!(
            matches!(
                e,
                PatchError::OutOfBounds {
                    index: 1,
                    field: "height",
                    ..
                }
            ),
            "{e:?}"
        );
        assert!(e.to_string().contains("height"), "{e}");
    }

    #[test]
    fn bad_patches_name_what_is_wrong() {
        let mut p = TerrainPatch {
            from: 1.0,
            to: 1.0,
            stamp: 0,
            regions: vec![],
        };
        assert!(matches!(p.validate(), Err(PatchError::Interval { .. })));
        p.to = 2.0;
        p.regions = vec![Region::new(1.0, f64::NAN, 0.0)];
        assert!(matches!(
            p.validate(),
            Err(PatchError::Region { index: 0, .. })
        ));
        p.regions = vec![Region::new(1.0, 1.5, 0.0), Region::new(1.4, 1.8, 0.0)];
        assert!(matches!(
            p.validate(),
            Err(PatchError::Overlap { index: 1, .. })
        ));
    }
}
