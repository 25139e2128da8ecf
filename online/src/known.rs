//! The known terrain: every patch received, merged deterministically.
//!
//! The known ground is a sorted list of disjoint pieces, each with the ground
//! (`Some(height)`) or a measured hole (`None`) and the stamp of the patch it came
//! from; outside the pieces the ground is *unknown*, which the planner treats as a
//! hole (it never plans a foothold it has not seen).
//!
//! # Merging
//! Where a patch overlaps known pieces, each point takes the value of the patch
//! with the **later stamp**; at equal stamps the higher ground wins (a hole is
//! lowest). That rule depends only on the set of patches, not on the order they
//! arrive in, so patches may overlap, repeat or come out of order and the result is
//! the same; a patch with a later stamp *corrects* earlier heights. A merge reports
//! exactly the intervals where the ground changed, which is what the planner
//! invalidates.

use crate::patch::{PatchError, TerrainPatch};
use stride_core::terrain::{Region, Terrain, TerrainError};

#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    from: f64,
    to: f64,
    ground: Option<f64>,
    stamp: u64,
}

/// What a merge changed.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Merge {
    /// Intervals where the ground (unknown counted as a hole) changed, sorted, disjoint.
    pub changed: Vec<(f64, f64)>,
    /// Whether the known span ([`KnownTerrain::span`]) changed.
    pub span_changed: bool,
}

/// The merged patches; see the [module docs](self).
#[derive(Debug, Clone, Default)]
pub struct KnownTerrain {
    pieces: Vec<Piece>,
    /// Nothing left of this is kept or merged (retired ground).
    floor: f64,
}

fn outranks(a: &Piece, b: &Piece) -> bool {
    let rank = |g: Option<f64>| g.unwrap_or(f64::NEG_INFINITY);
    a.stamp > b.stamp || (a.stamp == b.stamp && rank(a.ground).total_cmp(&rank(b.ground)).is_gt())
}

impl KnownTerrain {
    /// Nothing known.
    pub fn new() -> Self {
        KnownTerrain {
            pieces: Vec::new(),
            floor: f64::NEG_INFINITY,
        }
    }

    /// The hull of what has been measured, `(left, right)`, if anything.
    pub fn span(&self) -> Option<(f64, f64)> {
        Some((self.pieces.first()?.from, self.pieces.last()?.to))
    }

    /// Number of pieces held (memory follows this).
    pub fn pieces(&self) -> usize {
        self.pieces.len()
    }

    /// Merges `patch`; see the [module docs](self). A patch is validated first and
    /// refused whole if malformed. The part of it left of the retirement line
    /// ([`KnownTerrain::retire_below`]) is ignored.
    pub fn merge(&mut self, patch: &TerrainPatch) -> Result<Merge, PatchError> {
        patch.validate()?;
        let span_before = self.span();
        let new: Vec<Piece> = patch
            .pieces()
            .into_iter()
            .filter_map(|(from, to, ground)| {
                let from = from.max(self.floor);
                (from < to).then_some(Piece {
                    from,
                    to,
                    ground,
                    stamp: patch.stamp,
                })
            })
            .collect();
        let (Some(first), Some(last)) = (new.first(), new.last()) else {
            return Ok(Merge::default());
        };
        let (a, b) = (first.from, last.to);
        // Existing pieces overlapping (a, b): indices i0..i1.
        let i0 = self.pieces.partition_point(|p| p.to <= a);
        let i1 = self.pieces.partition_point(|p| p.from < b);
        let old = &self.pieces[i0..i1];
        let mut cuts: Vec<f64> = new.iter().flat_map(|p| [p.from, p.to]).collect();
        cuts.extend(old.iter().flat_map(|p| [p.from, p.to]));
        cuts.retain(|&x| a <= x && x <= b);
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        // Every piece boundary is a cut, so each window lies inside one piece or
        // none. Not by the midpoint: between two cuts one ulp apart it rounds
        // onto the right end and finds nothing (a 350-patch burst hit this).
        let at = |ps: &[Piece], x0: f64, x1: f64| {
            ps.iter().find(|p| p.from <= x0 && x1 <= p.to).copied()
        };
        let mut out: Vec<Piece> = Vec::new();
        let mut changed: Vec<(f64, f64)> = Vec::new();
        if let Some(p) = old.first().filter(|p| p.from < a) {
            out.push(Piece { to: a, ..*p });
        }
        for w in cuts.windows(2) {
            let (x0, x1) = (w[0], w[1]);
            let n = at(&new, x0, x1).expect("new pieces cover [a, b]");
            let o = at(old, x0, x1);
            let win = match o {
                Some(o) if !outranks(&n, &o) => o,
                _ => n,
            };
            if win.ground != o.and_then(|o| o.ground) {
                match changed.last_mut() {
                    Some(c) if c.1 == x0 => c.1 = x1,
                    _ => changed.push((x0, x1)),
                }
            }
            out.push(Piece {
                from: x0,
                to: x1,
                ..win
            });
        }
        if let Some(p) = old.last().filter(|p| p.to > b) {
            out.push(Piece { from: b, ..*p });
        }
        // Coalesce touching pieces of one origin.
        let mut merged: Vec<Piece> = Vec::with_capacity(out.len());
        for p in out {
            match merged.last_mut() {
                Some(q) if q.to == p.from && q.ground == p.ground && q.stamp == p.stamp => {
                    q.to = p.to
                }
                _ => merged.push(p),
            }
        }
        self.pieces.splice(i0..i1, merged);
        Ok(Merge {
            changed,
            span_changed: self.span() != span_before,
        })
    }

    /// Forgets everything left of `y` and ignores it in later patches: the robot
    /// has passed it. Not reported as a change (no live policy reads it).
    pub fn retire_below(&mut self, y: f64) {
        if y <= self.floor {
            return;
        }
        self.floor = y;
        let i = self.pieces.partition_point(|p| p.to <= y);
        self.pieces.drain(..i);
        if let Some(p) = self.pieces.first_mut() {
            p.from = p.from.max(y);
        }
    }

    /// Accepts patches left of the retirement line again (the robot was
    /// relocated behind it); nothing retired comes back until it is sent again.
    pub fn reopen(&mut self) {
        self.floor = f64::NEG_INFINITY;
    }

    /// The retirement line.
    pub fn floor(&self) -> f64 {
        self.floor
    }

    /// The known ground as a terrain (touching pieces of equal height joined into one
    /// region, so a terrain revealed in pieces is the terrain itself), or `None` when
    /// no ground is known.
    pub fn terrain(&self) -> Option<Result<Terrain, TerrainError>> {
        let mut regions: Vec<Region> = Vec::new();
        for p in &self.pieces {
            let Some(height) = p.ground else { continue };
            match regions.last_mut() {
                Some(r) if r.to == p.from && r.height == height => r.to = p.to,
                _ => regions.push(Region {
                    from: p.from,
                    to: p.to,
                    height,
                }),
            }
        }
        (!regions.is_empty()).then(|| Terrain::new(regions))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn patch(from: f64, to: f64, stamp: u64, regions: &[(f64, f64, f64)]) -> TerrainPatch {
        TerrainPatch {
            from,
            to,
            stamp,
            regions: regions
                .iter()
                .map(|&(from, to, height)| Region { from, to, height })
                .collect(),
        }
    }

    fn regions(k: &KnownTerrain) -> Vec<(f64, f64, f64)> {
        k.terrain()
            .map(|t| {
                t.unwrap()
                    .regions()
                    .iter()
                    .map(|r| (r.from, r.to, r.height))
                    .collect()
            })
            .unwrap_or_default()
    }

    #[test]
    fn pieces_in_any_order_give_the_whole() {
        let whole = [(0.0, 1.0, 0.0), (1.2, 3.0, 0.1), (3.0, 4.0, -0.1)];
        let parts = [
            patch(2.5, 4.0, 1, &whole),
            patch(0.0, 1.1, 1, &whole),
            patch(0.9, 2.6, 1, &whole),
            patch(0.0, 1.1, 1, &whole),
        ];
        let mut k = KnownTerrain::new();
        for p in parts.iter().rev() {
            k.merge(p).unwrap();
        }
        assert_eq!(regions(&k), whole.to_vec());
        let mut k2 = KnownTerrain::new();
        for p in &parts {
            k2.merge(p).unwrap();
        }
        assert_eq!(regions(&k2), whole.to_vec());
    }

    /// Cuts one ulp apart (0.6 and 12 · 0.05 = 0.6000000000000001) merge.
    #[test]
    fn windows_one_ulp_wide_merge() {
        let mut k = KnownTerrain::new();
        k.merge(&patch(0.0, 0.6, 1, &[(0.0, 0.6, 0.0)])).unwrap();
        let b = 12.0 * 0.05;
        assert!(b > 0.6);
        k.merge(&patch(0.55, b, 2, &[(0.55, 0.6, 0.0)])).unwrap();
        assert_eq!(regions(&k), vec![(0.0, 0.6, 0.0)]);
    }

    #[test]
    fn a_later_stamp_corrects_and_reports_exactly_the_change() {
        let mut k = KnownTerrain::new();
        let m = k.merge(&patch(0.0, 4.0, 1, &[(0.0, 4.0, 0.0)])).unwrap();
        assert_eq!(m.changed, vec![(0.0, 4.0)]);
        assert!(m.span_changed);
        // A repeat changes nothing.
        let m = k.merge(&patch(0.0, 4.0, 1, &[(0.0, 4.0, 0.0)])).unwrap();
        assert_eq!(m, Merge::default());
        // A correction of [1, 2] to 0.05.
        let m = k.merge(&patch(1.0, 2.0, 2, &[(1.0, 2.0, 0.05)])).unwrap();
        assert_eq!(m.changed, vec![(1.0, 2.0)]);
        assert!(!m.span_changed);
        // An older measurement arriving late does not undo it.
        let m = k.merge(&patch(0.0, 4.0, 1, &[(0.0, 4.0, 0.0)])).unwrap();
        assert!(m.changed.is_empty());
        assert_eq!(
            regions(&k),
            vec![(0.0, 1.0, 0.0), (1.0, 2.0, 0.05), (2.0, 4.0, 0.0)]
        );
        // Equal stamps: the higher ground wins whichever came first.
        let mut a = KnownTerrain::new();
        a.merge(&patch(0.0, 1.0, 5, &[(0.0, 1.0, 0.3)])).unwrap();
        a.merge(&patch(0.0, 1.0, 5, &[])).unwrap();
        assert_eq!(regions(&a), vec![(0.0, 1.0, 0.3)]);
    }

    #[test]
    fn retired_ground_is_forgotten_and_not_remerged() {
        let mut k = KnownTerrain::new();
        k.merge(&patch(0.0, 4.0, 1, &[(0.0, 4.0, 0.0)])).unwrap();
        k.retire_below(1.5);
        assert_eq!(k.span(), Some((1.5, 4.0)));
        let m = k.merge(&patch(0.0, 2.0, 2, &[(0.0, 2.0, 0.2)])).unwrap();
        assert_eq!(m.changed, vec![(1.5, 2.0)]);
        assert_eq!(k.span(), Some((1.5, 4.0)));
    }

    #[test]
    fn a_malformed_patch_is_refused_whole() {
        let mut k = KnownTerrain::new();
        k.merge(&patch(0.0, 4.0, 1, &[(0.0, 4.0, 0.0)])).unwrap();
        assert!(k
            .merge(&patch(0.0, 2.0, 2, &[(0.0, 1.0, 0.0), (0.5, 2.0, 0.1)]))
            .is_err());
        assert_eq!(regions(&k), vec![(0.0, 4.0, 0.0)]);
    }
}
