//! The segment cover of Section III-C: the candidate footholds of the planner.

use std::ops::Range;

use serde::Serialize;
use thiserror::Error;

use super::{FlatRun, Terrain};

/// Slack (metres) at both ends when testing whether a grid slot lies inside a
/// flat extent, so that e.g. `8.0 * 0.15 = 1.2000000000000002` counts as inside `[.., 1.2]`.
pub const COVER_TOLERANCE: f64 = 1e-9;

/// Why [`Segment::new`] refused its parts.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
#[non_exhaustive]
pub enum SegmentError {
    /// The half length is not positive and finite.
    #[error("segment half length {0} m is not positive and finite")]
    HalfLength(f64),
    /// The slot index is the last `i64`: the slot has no right end.
    #[error("segment index {0} has no next grid slot")]
    Index(i64),
    /// The ground height is not finite.
    #[error("segment height {0} m is not finite")]
    Height(f64),
    /// The edge distance `d_e` is NaN or negative.
    #[error("segment edge distance {0} m is not a non-negative number")]
    EdgeDistance(f64),
}

/// One segment of the cover (Section III-C): the grid slot
/// `[index * 2l, (index + 1) * 2l]` (`l` = `half_length`), lying on flat ground.
///
/// The fields are read through methods of the same names: a segment's centre is
/// its slot's midpoint and its `d_e` is a non-negative distance, which only the
/// cover ([`Terrain::segments`]) and [`Segment::new`] establish.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Segment {
    /// Global grid index `k`; the segment spans `[k * 2l, (k + 1) * 2l]`.
    pub(crate) index: i64,
    /// Midpoint (m).
    pub(crate) center: f64,
    /// Ground height under the segment (m).
    pub(crate) height: f64,
    /// Half the segment length, `l` (m).
    pub(crate) half_length: f64,
    /// `d_e` of eq. (34) at the centre: distance to the nearer end of the flat extent (m).
    pub(crate) edge_distance: f64,
    /// Index of the terrain region containing the centre.
    pub(crate) region: usize,
}

impl Segment {
    /// A segment in grid slot `index` (`[index * 2l, (index + 1) * 2l]`, centre
    /// computed as the cover computes it), for lists that carry segments outside
    /// a terrain, such as the shared-memory list. Refuses the last `i64` index
    /// (its slot has no right end), a non-positive or
    /// non-finite `half_length`, a non-finite height, and an edge distance `d_e`
    /// that is NaN or negative (it may be below `half_length` where the planner
    /// caps it, [`crate::plan::PlanConfig::edge_distance_cap`]).
    pub fn new(
        index: i64,
        half_length: f64,
        height: f64,
        edge_distance: f64,
        region: usize,
    ) -> Result<Segment, SegmentError> {
        if !(half_length.is_finite() && half_length > 0.0) {
            return Err(SegmentError::HalfLength(half_length));
        }
        if !height.is_finite() {
            return Err(SegmentError::Height(height));
        }
        if edge_distance.is_nan() || edge_distance < 0.0 {
            return Err(SegmentError::EdgeDistance(edge_distance));
        }
        let next = index.checked_add(1).ok_or(SegmentError::Index(index))?;
        let (left, right) = (
            grid_point(index, half_length),
            grid_point(next, half_length),
        );
        Ok(Segment {
            index,
            center: 0.5 * (left + right),
            height,
            half_length,
            edge_distance,
            region,
        })
    }

    /// Global grid index `k`; the segment spans `[k * 2l, (k + 1) * 2l]`.
    pub fn index(&self) -> i64 {
        self.index
    }

    /// Midpoint (m).
    pub fn center(&self) -> f64 {
        self.center
    }

    /// Ground height under the segment (m).
    pub fn height(&self) -> f64 {
        self.height
    }

    /// Half the segment length, `l` (m).
    pub fn half_length(&self) -> f64 {
        self.half_length
    }

    /// `d_e` of eq. (34) at the centre: distance to the nearer end of the flat
    /// extent (m), saturated where the planner caps it.
    pub fn edge_distance(&self) -> f64 {
        self.edge_distance
    }

    /// Index of the terrain region containing the centre.
    pub fn region(&self) -> usize {
        self.region
    }

    /// Whether `|y - center| <= half_length`.
    pub fn contains(&self, y: f64) -> bool {
        (y - self.center).abs() <= self.half_length
    }

    /// Left end, `center - half_length`.
    pub fn left(&self) -> f64 {
        self.center - self.half_length
    }

    /// Right end, `center + half_length`.
    pub fn right(&self) -> f64 {
        self.center + self.half_length
    }
}

/// End `k * 2l` of the global grid, computed directly (never accumulated).
fn grid_point(k: i64, half_length: f64) -> f64 {
    k as f64 * 2.0 * half_length
}

impl Terrain {
    /// The segment cover of Section III-C with segments of length `2 * half_length`.
    ///
    /// The grid is global (slot `k` spans `[k * 2l, (k + 1) * 2l]`), so the cover
    /// of a part of the terrain agrees with that of the whole. A slot is in the
    /// cover iff it lies entirely inside one flat extent ([`Terrain::flat_extent`]),
    /// with [`COVER_TOLERANCE`] at both ends. Sorted by index; linear in the
    /// number of segments. Empty unless `half_length` is positive and finite.
    pub fn segments(&self, half_length: f64) -> Vec<Segment> {
        self.cover(
            half_length,
            f64::NEG_INFINITY,
            f64::INFINITY,
            0..self.runs.len(),
        )
    }

    /// The segments of [`Terrain::segments`] (same grid) whose span lies in
    /// `[y_min, y_max]`, with [`COVER_TOLERANCE`] at both ends.
    pub fn segments_in(&self, half_length: f64, y_min: f64, y_max: f64) -> Vec<Segment> {
        if y_min.is_nan() || y_max.is_nan() || y_min > y_max {
            return Vec::new();
        }
        let (start, end) = self.overlapping_range(y_min - COVER_TOLERANCE, y_max + COVER_TOLERANCE);
        if start >= end {
            return Vec::new();
        }
        let runs = self.run_of[start]..self.run_of[end - 1] + 1;
        self.cover(half_length, y_min, y_max, runs)
    }

    /// Segments of the runs `runs`, clipped to `[lo, hi]`.
    fn cover(&self, half_length: f64, lo: f64, hi: f64, runs: Range<usize>) -> Vec<Segment> {
        let width = 2.0 * half_length;
        if !(half_length > 0.0 && width.is_finite()) {
            return Vec::new();
        }
        let mut out: Vec<Segment> = Vec::new();
        for run in &self.runs[runs] {
            let a = run.from.max(lo) - COVER_TOLERANCE;
            let b = run.to.min(hi) + COVER_TOLERANCE;
            // Start one slot early: the exact test below decides.
            let mut k = ((a / width).floor() as i64).saturating_sub(1);
            if let Some(prev) = out.last() {
                match prev.index.checked_add(1) {
                    Some(next) => k = k.max(next),
                    None => break,
                }
            }
            while let Some(k1) = k.checked_add(1) {
                let (left, right) = (grid_point(k, half_length), grid_point(k1, half_length));
                if right > b {
                    break;
                }
                if left >= a {
                    out.push(self.segment(run, k, 0.5 * (left + right), half_length));
                }
                k = k1;
            }
        }
        out
    }

    fn segment(&self, run: &FlatRun, index: i64, center: f64, half_length: f64) -> Segment {
        let run_regions = &self.regions[run.first..=run.last];
        let region = run.first
            + run_regions
                .partition_point(|r| r.from <= center)
                .saturating_sub(1);
        Segment {
            index,
            center,
            height: self.regions[region].height,
            half_length,
            edge_distance: (center - run.from).min(run.to - center),
            region,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::Region;

    const TINY: f64 = 1e-7;

    fn rough() -> Terrain {
        Terrain::builtin("rough-10m").unwrap()
    }

    /// Brute force: every grid slot over the span whose ends lie in the flat extent of its centre.
    fn brute_force(t: &Terrain, l: f64) -> Vec<i64> {
        let w = 2.0 * l;
        let (lo, hi) = t.span();
        let k_range = (lo / w).floor() as i64 - 3..=(hi / w).ceil() as i64 + 3;
        k_range
            .filter(|&k| {
                let (left, right) = (k as f64 * w, (k + 1) as f64 * w);
                t.flat_extent(0.5 * (left + right))
                    .is_some_and(|(from, to)| {
                        left >= from - COVER_TOLERANCE && right <= to + COVER_TOLERANCE
                    })
            })
            .collect()
    }

    fn check_cover(t: &Terrain, l: f64) {
        let segs = t.segments(l);
        for s in &segs {
            assert_eq!(s.half_length, l);
            assert!((s.left() - s.index as f64 * 2.0 * l).abs() < 1e-12);
            for y in [s.left() + TINY, s.center, s.right() - TINY] {
                assert_eq!(t.height_at(y), Some(s.height), "segment {s:?} at {y}");
                assert_eq!(
                    t.flat_extent(y),
                    t.flat_extent(s.center),
                    "segment {s:?} at {y}"
                );
            }
            let (from, to) = t.flat_extent(s.center).unwrap();
            assert!(s.left() >= from - COVER_TOLERANCE && s.right() <= to + COVER_TOLERANCE);
            assert_eq!(t.region_index_at(s.center), Some(s.region));
            assert_eq!(t.edge_distance(s.center), Some(s.edge_distance));
            assert!(s.edge_distance > 0.0 && s.edge_distance <= 0.5 * (to - from) + 1e-12);
            assert!(s.edge_distance >= l - COVER_TOLERANCE);
        }
        for pair in segs.windows(2) {
            assert!(pair[0].index < pair[1].index);
            assert!(
                pair[0].right() <= pair[1].left() + 1e-12,
                "{pair:?} overlap"
            );
        }
        let indices: Vec<i64> = segs.iter().map(|s| s.index).collect();
        assert_eq!(indices, brute_force(t, l), "l = {l}");
    }

    #[test]
    fn rough_cover_lies_on_ground_and_is_complete() {
        assert_eq!(rough().segments(0.075).len(), 63);
        check_cover(&rough(), 0.075);
    }

    #[test]
    fn covers_are_complete_for_many_lengths() {
        for name in Terrain::builtin_names() {
            let t = Terrain::builtin(name).unwrap();
            for l in [0.05, 0.075, 0.1, 0.13, 0.2, 0.37, 1.0] {
                check_cover(&t, l);
            }
        }
    }

    #[test]
    fn tolerance_admits_rounded_grid_ends() {
        // 3 * 2 * 0.05 = 0.30000000000000004 > 0.3, the end of the first region.
        assert!(grid_point(3, 0.05) > 0.3);
        let t = Terrain::builder()
            .flat(0.0..0.3, 0.0)
            .flat(0.3..0.6, 1.0)
            .build()
            .unwrap();
        let segs = t.segments(0.05);
        let got: Vec<(i64, usize)> = segs.iter().map(|s| (s.index, s.region)).collect();
        assert_eq!(got, [(0, 0), (1, 0), (2, 0), (3, 1), (4, 1), (5, 1)]);
        // rough-10m's first region [-1, 1.2) holds slots -6..=7.
        let first: Vec<i64> = rough()
            .segments(0.075)
            .iter()
            .take_while(|s| s.region == 0)
            .map(|s| s.index)
            .collect();
        assert_eq!(first, (-6..=7).collect::<Vec<_>>());
    }

    #[test]
    fn merged_extent_is_covered_across_the_seam() {
        // Level within HEIGHT_TOLERANCE but not equal: two regions, one extent.
        let t = Terrain::builder()
            .flat(0.0..1.0, 0.0)
            .flat(1.0..2.0, 1e-13)
            .build()
            .unwrap();
        assert_eq!(t.regions().len(), 2);
        let segs = t.segments(0.3);
        // Slots [0, .6], [.6, 1.2], [1.2, 1.8]: the middle one spans the seam.
        assert_eq!(segs.iter().map(|s| s.index).collect::<Vec<_>>(), [0, 1, 2]);
        assert_eq!((segs[1].region, segs[2].region), (0, 1));
        assert!((segs[1].edge_distance - 0.9).abs() < 1e-12);
    }

    #[test]
    fn segments_in_is_the_filter_of_segments() {
        let t = rough();
        let l = 0.075;
        let all = t.segments(l);
        let mut bounds: Vec<f64> = vec![-2.0, -1.0, 0.0, 1.2, 1.35, 3.2, 3.9, 4.0, 5.0, 10.5, 11.0];
        bounds.extend((0..40).map(|i| -1.3 + 0.31 * f64::from(i)));
        for &y_min in &bounds {
            for &y_max in &bounds {
                let expected: Vec<Segment> = all
                    .iter()
                    .filter(|s| {
                        s.left() >= y_min - COVER_TOLERANCE && s.right() <= y_max + COVER_TOLERANCE
                    })
                    .copied()
                    .collect();
                assert_eq!(
                    t.segments_in(l, y_min, y_max),
                    expected,
                    "[{y_min}, {y_max}]"
                );
            }
        }
        assert!(t.segments_in(l, f64::NAN, 5.0).is_empty());
        assert_eq!(t.segments_in(l, f64::NEG_INFINITY, f64::INFINITY), all);
    }

    #[test]
    fn grid_is_global_under_partial_knowledge() {
        let full = rough();
        let l = 0.075;
        let all = full.segments(l);
        for cut in [2.0, 4.3, 5.0, 7.77] {
            let known: Vec<Region> = full
                .regions()
                .iter()
                .filter(|r| r.from < cut)
                .map(|r| Region {
                    to: r.to.min(cut),
                    ..*r
                })
                .collect();
            let part = Terrain::new(known).unwrap();
            for s in part.segments(l) {
                let f = all
                    .iter()
                    .find(|f| f.index == s.index)
                    .expect("in full cover");
                assert_eq!(
                    (f.center, f.height, f.region),
                    (s.center, s.height, s.region)
                );
            }
        }
    }

    #[test]
    fn degenerate_half_lengths_give_empty_covers() {
        let t = rough();
        for l in [0.0, -0.1, f64::NAN, f64::INFINITY, f64::MAX] {
            assert!(t.segments(l).is_empty(), "l = {l}");
        }
        // Longer than any flat extent.
        assert!(t.segments(2.0).is_empty());
    }

    #[test]
    fn segment_geometry() {
        let s = rough().segments(0.075)[0];
        assert!(s.contains(s.center) && s.contains(s.left()) && s.contains(s.right()));
        assert!(!s.contains(s.right() + 1e-6) && !s.contains(f64::NAN));
        assert!((s.right() - s.left() - 0.15).abs() < 1e-12);
    }

    #[test]
    fn segments_rebuilt_from_their_parts_are_the_cover_s() {
        for l in [0.075, 0.1, 0.2] {
            for s in rough().segments(l) {
                let again = Segment::new(s.index, l, s.height, s.edge_distance, s.region);
                assert_eq!(again, Ok(s), "slot {} at l = {l}", s.index);
            }
        }
    }

    #[test]
    fn parts_that_are_no_segment_are_refused() {
        for l in [0.0, -0.075, f64::NAN, f64::INFINITY] {
            let r = Segment::new(3, l, 0.0, 1.0, 0);
            assert!(
                matches!(r, Err(SegmentError::HalfLength(_))),
                "l = {l}: {r:?}"
            );
        }
        assert!(matches!(
            Segment::new(3, 0.075, f64::NAN, 1.0, 0),
            Err(SegmentError::Height(_))
        ));
        for d in [f64::NAN, -0.01] {
            assert!(matches!(
                Segment::new(3, 0.075, 0.0, d, 0),
                Err(SegmentError::EdgeDistance(_))
            ));
        }
        let last = Segment::new(i64::MAX, 0.075, 0.0, 1.0, 0);
        assert_eq!(last, Err(SegmentError::Index(i64::MAX)));
        // A capped d_e below l is a segment's (the online planner caps d_e).
        assert!(Segment::new(3, 0.075, 0.0, 0.05, 0).is_ok());
    }
}
