//! Piecewise-constant terrain with holes (world frame: `y` horizontal, `z` up, metres).
//!
//! A [`Terrain`] is a sorted list of non-overlapping [`Region`]s, each a flat
//! stretch of ground `[from, to)` at a constant `height`; the last region is
//! closed, `[from, to]`. Gaps between regions and everything outside them are
//! holes. Touching regions of exactly equal height are joined on construction
//! (the canonical form); touching regions whose heights agree within
//! [`HEIGHT_TOLERANCE`] form one *flat extent*, from which
//! the edge distance `d_e` of eq. (34) and the segment cover of Section III-C
//! ([`Terrain::segments`]) are derived.

mod builder;
mod builtin;
mod cover;
mod error;
mod file;
pub mod generate;
pub mod hazards;
mod json;
mod validate;

pub use builder::TerrainBuilder;
pub use cover::{Segment, SegmentError, COVER_TOLERANCE};
pub use error::TerrainError;
pub use file::MAX_FILE_BYTES;
pub use validate::{MAX_HEIGHT, MAX_POSITION};

use serde::{Deserialize, Serialize};

/// Two regions touch when the gap between them is at most this (metres).
pub const TOUCH_TOLERANCE: f64 = 1e-9;
/// Two touching regions are one flat extent when their heights differ by at most this (metres).
pub const HEIGHT_TOLERANCE: f64 = 1e-12;

/// A flat stretch of ground: `[from, to)` at `height` (the terrain's last region is `[from, to]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Region {
    /// Left end (m).
    pub from: f64,
    /// Right end (m), greater than `from`.
    pub to: f64,
    /// Ground height (m).
    pub height: f64,
}

impl Region {
    /// The stretch `[from, to)` at `height` (m), unchecked: a [`Terrain`] or
    /// [`Region::check`] validates it.
    pub const fn new(from: f64, to: f64, height: f64) -> Region {
        Region { from, to, height }
    }
}

/// A maximal run of touching equal-height regions `first..=last`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct FlatRun {
    from: f64,
    to: f64,
    first: usize,
    last: usize,
}

/// Validated piecewise-constant terrain: regions sorted by `from`, non-empty,
/// finite and non-overlapping, with optional name and description.
#[derive(Debug, Clone, PartialEq)]
pub struct Terrain {
    regions: Vec<Region>,
    /// Flat extents, in order.
    runs: Vec<FlatRun>,
    /// `run_of[i]` is the index in `runs` of region `i`'s flat extent.
    run_of: Vec<usize>,
    name: Option<String>,
    description: Option<String>,
}

impl Terrain {
    /// Validates `regions` (which must already be sorted by `from`) into a terrain.
    ///
    /// Checks, region by region: finiteness, magnitude (`|from|`, `|to|` at most
    /// [`MAX_POSITION`], `|height|` at most [`MAX_HEIGHT`]), `from < to`, order
    /// (`from` not below the previous `from`) and then overlap (`from` not below
    /// the previous `to`; touching is fine). Touching regions (`to == from`) of
    /// exactly equal height are joined into one region, so [`Terrain::regions`]
    /// is canonical: the same ground, however split, is the same terrain and
    /// gets the same plan.
    pub fn new(regions: Vec<Region>) -> Result<Terrain, TerrainError> {
        let regions = validate::canonical(regions)?;
        let mut runs: Vec<FlatRun> = Vec::new();
        let mut run_of = Vec::with_capacity(regions.len());
        for (i, r) in regions.iter().enumerate() {
            match runs.last_mut() {
                Some(run)
                    if r.from - run.to <= TOUCH_TOLERANCE
                        && (r.height - regions[i - 1].height).abs() <= HEIGHT_TOLERANCE =>
                {
                    run.to = r.to;
                    run.last = i;
                }
                _ => runs.push(FlatRun {
                    from: r.from,
                    to: r.to,
                    first: i,
                    last: i,
                }),
            }
            run_of.push(runs.len() - 1);
        }
        Ok(Terrain {
            regions,
            runs,
            run_of,
            name: None,
            description: None,
        })
    }

    /// Replaces the name and description.
    pub fn with_meta(self, name: Option<String>, description: Option<String>) -> Terrain {
        Terrain {
            name,
            description,
            ..self
        }
    }

    /// The course name, if any.
    pub fn name(&self) -> Option<&str> {
        self.name.as_deref()
    }

    /// The course description, if any.
    pub fn description(&self) -> Option<&str> {
        self.description.as_deref()
    }

    /// The regions, sorted by `from`.
    pub fn regions(&self) -> &[Region] {
        &self.regions
    }

    /// `(first.from, last.to)`.
    pub fn span(&self) -> (f64, f64) {
        let first = self.regions.first().map_or(0.0, |r| r.from);
        let last = self.regions.last().map_or(0.0, |r| r.to);
        (first, last)
    }

    /// Index of the region containing `y`, or `None` over a hole or outside the span.
    ///
    /// Regions are half-open `[from, to)`, except the last, `[from, to]`. O(log n).
    pub fn region_index_at(&self, y: f64) -> Option<usize> {
        let i = self
            .regions
            .partition_point(|r| r.from <= y)
            .checked_sub(1)?;
        let r = &self.regions[i];
        let last = i + 1 == self.regions.len();
        (y < r.to || (last && y <= r.to)).then_some(i)
    }

    /// Ground height at `y`, or `None` over a hole.
    pub fn height_at(&self, y: f64) -> Option<f64> {
        self.region_index_at(y).map(|i| self.regions[i].height)
    }

    /// Whether one region holds `[y_min, y_max]` with both ends strictly inside:
    /// no ground edge lies over the interval.
    pub fn is_flat_over(&self, y_min: f64, y_max: f64) -> bool {
        match self.regions_overlapping(y_min, y_max) {
            [r] => r.from < y_min && y_max < r.to,
            _ => false,
        }
    }

    /// The contiguous slice of regions whose closed `[from, to]` intersects the
    /// closed `[y_min, y_max]`. O(log n); empty if `y_min > y_max`.
    pub fn regions_overlapping(&self, y_min: f64, y_max: f64) -> &[Region] {
        let (start, end) = self.overlapping_range(y_min, y_max);
        &self.regions[start..end]
    }

    fn overlapping_range(&self, y_min: f64, y_max: f64) -> (usize, usize) {
        if y_min.is_nan() || y_max.is_nan() {
            return (0, 0);
        }
        // Both `from` and `to` increase along the regions, so both predicates are partitions.
        let start = self.regions.partition_point(|r| r.to < y_min);
        let end = self.regions.partition_point(|r| r.from <= y_max);
        (start, end.max(start))
    }

    fn run_at(&self, y: f64) -> Option<&FlatRun> {
        self.region_index_at(y).map(|i| &self.runs[self.run_of[i]])
    }

    /// The flat extent containing `y` as `(from, to)`: the maximal run of
    /// touching regions (gap at most [`TOUCH_TOLERANCE`]) whose heights agree
    /// within [`HEIGHT_TOLERANCE`]. `None` over a hole.
    pub fn flat_extent(&self, y: f64) -> Option<(f64, f64)> {
        self.run_at(y).map(|run| (run.from, run.to))
    }

    /// The edge distance `d_e` of eq. (34): distance from `y` to the nearer end
    /// of its flat extent ([`Terrain::flat_extent`]). `None` over a hole.
    pub fn edge_distance(&self, y: f64) -> Option<f64> {
        self.flat_extent(y).map(|(from, to)| (y - from).min(to - y))
    }

    /// A new terrain with region `i`'s height replaced by `f(i, &region_i)`
    /// (same bounds, name and description), re-validated.
    pub fn with_heights_perturbed(
        &self,
        mut f: impl FnMut(usize, &Region) -> f64,
    ) -> Result<Terrain, TerrainError> {
        let regions = self
            .regions
            .iter()
            .enumerate()
            .map(|(i, r)| Region {
                height: f(i, r),
                ..*r
            })
            .collect();
        Ok(Terrain::new(regions)?.with_meta(self.name.clone(), self.description.clone()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Within [`HEIGHT_TOLERANCE`] of this height, but not equal: not joined into one region.
    const LEVEL: f64 = 1e-13;

    /// [0,1)@0, [1,2)@LEVEL, [2,3)@0.5, hole, [4,5)@0.5, [5,6]@0.5 + LEVEL (touching, last).
    fn sample() -> Terrain {
        Terrain::builder()
            .flat(0.0..1.0, 0.0)
            .flat(1.0..2.0, LEVEL)
            .flat(2.0..3.0, 0.5)
            .flat(4.0..5.0, 0.5)
            .flat(5.0..6.0, 0.5 + LEVEL)
            .build()
            .unwrap()
    }

    #[test]
    fn new_does_not_sort_and_checks_finiteness() {
        let e =
            Terrain::new(vec![Region::new(2.0, 3.0, 0.0), Region::new(0.0, 1.0, 0.0)]).unwrap_err();
        assert!(
            matches!(e, TerrainError::OutOfOrder { region: 1, .. }),
            "{e}"
        );
        let e = Terrain::new(vec![
            Region::new(0.0, 1.0, 0.0),
            Region::new(1.0, f64::INFINITY, 0.0),
        ])
        .unwrap_err();
        assert!(
            matches!(
                e,
                TerrainError::NonFinite {
                    region: 1,
                    field: "to",
                    ..
                }
            ),
            "{e}"
        );
        let e = Terrain::new(vec![Region::new(0.0, 1.0, f64::NAN)]).unwrap_err();
        assert!(
            matches!(
                e,
                TerrainError::NonFinite {
                    region: 0,
                    field: "height",
                    ..
                }
            ),
            "{e}"
        );
        assert!(matches!(Terrain::new(vec![]), Err(TerrainError::NoRegions)));
    }

    #[test]
    fn region_lookup_at_boundaries_holes_and_outside() {
        let t = sample();
        assert_eq!(t.span(), (0.0, 6.0));
        assert_eq!(t.region_index_at(0.0), Some(0));
        assert_eq!(t.region_index_at(0.999), Some(0));
        assert_eq!(t.region_index_at(1.0), Some(1));
        assert_eq!(t.region_index_at(2.0), Some(2));
        assert_eq!(t.height_at(2.0), Some(0.5));
        assert_eq!(t.height_at(1.999), Some(LEVEL));
        // [2,3) is half-open and followed by a hole.
        assert_eq!(t.region_index_at(3.0), None);
        assert_eq!(t.height_at(3.5), None);
        assert_eq!(t.region_index_at(4.0), Some(3));
        // The last region is closed.
        assert_eq!(t.region_index_at(6.0), Some(4));
        assert_eq!(t.height_at(6.0 + 1e-12), None);
        assert_eq!(t.height_at(-1e-12), None);
        assert_eq!(t.height_at(f64::NAN), None);
        assert_eq!(t.height_at(f64::INFINITY), None);
    }

    #[test]
    fn regions_overlapping_is_closed_intersection() {
        let t = sample();
        assert_eq!(t.regions_overlapping(3.2, 3.8), &[] as &[Region]);
        assert_eq!(t.regions_overlapping(3.0, 3.8), &t.regions()[2..3]);
        assert_eq!(t.regions_overlapping(3.0, 4.0), &t.regions()[2..4]);
        assert_eq!(t.regions_overlapping(1.0, 1.0), &t.regions()[0..2]);
        assert_eq!(t.regions_overlapping(-5.0, 50.0), t.regions());
        assert_eq!(t.regions_overlapping(7.0, 8.0), &[] as &[Region]);
        assert_eq!(t.regions_overlapping(5.0, 1.0), &[] as &[Region]);
        assert_eq!(t.regions_overlapping(f64::NAN, 1.0), &[] as &[Region]);
        assert_eq!(t.regions_overlapping(0.5, f64::NAN), &[] as &[Region]);
    }

    #[test]
    fn flat_extent_merges_only_touching_equal_heights() {
        let t = sample();
        assert_eq!(t.flat_extent(0.5), Some((0.0, 2.0)));
        assert_eq!(t.flat_extent(1.5), Some((0.0, 2.0)));
        // Different height: not merged.
        assert_eq!(t.flat_extent(2.5), Some((2.0, 3.0)));
        // Same height across a gap: not merged; touching: merged.
        assert_eq!(t.flat_extent(4.5), Some((4.0, 6.0)));
        assert_eq!(t.flat_extent(6.0), Some((4.0, 6.0)));
        assert_eq!(t.flat_extent(3.5), None);
        // Within tolerances.
        let t = Terrain::builder()
            .flat(0.0..1.0, 0.2)
            .flat(1.0 + 1e-10..2.0, 0.2 + 1e-13)
            .build()
            .unwrap();
        assert_eq!(t.flat_extent(0.5), Some((0.0, 2.0)));
        let t = Terrain::builder()
            .flat(0.0..1.0, 0.2)
            .flat(1.0 + 1e-8..2.0, 0.2)
            .build()
            .unwrap();
        assert_eq!(t.flat_extent(0.5), Some((0.0, 1.0)));
        let t = Terrain::builder()
            .flat(0.0..1.0, 0.2)
            .flat(1.0..2.0, 0.2 + 1e-9)
            .build()
            .unwrap();
        assert_eq!(t.flat_extent(1.5), Some((1.0, 2.0)));
    }

    #[test]
    fn edge_distance_eq34() {
        let t = sample();
        assert_eq!(t.edge_distance(0.5), Some(0.5));
        assert_eq!(t.edge_distance(1.5), Some(0.5));
        assert_eq!(t.edge_distance(1.0), Some(1.0));
        assert_eq!(t.edge_distance(5.5), Some(0.5));
        assert_eq!(t.edge_distance(2.0), Some(0.0));
        assert_eq!(t.edge_distance(3.5), None);
    }

    #[test]
    fn perturbed_heights_keep_bounds_and_meta() {
        let t = sample().with_meta(Some("s".into()), None);
        let p = t
            .with_heights_perturbed(|i, reg| reg.height + i as f64)
            .unwrap();
        assert_eq!(p.name(), Some("s"));
        for (i, (a, b)) in t.regions().iter().zip(p.regions()).enumerate() {
            assert_eq!(
                (a.from, a.to, a.height + i as f64),
                (b.from, b.to, b.height)
            );
        }
        // Region 0 and 1 no longer share a height.
        assert_eq!(p.flat_extent(0.5), Some((0.0, 1.0)));
        let e = t.with_heights_perturbed(|_, _| f64::NAN).unwrap_err();
        assert!(matches!(
            e,
            TerrainError::NonFinite {
                region: 0,
                field: "height",
                ..
            }
        ));
    }
}
