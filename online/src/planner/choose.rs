//! Choosing the pairs' intermediate goals (31), pipelined with applying them.
//!
//! The choices are independent of each other and computed in parallel; applying
//! them (new instances into the graph, the keys and the indices) is serial and
//! writes the planner. The pairs are cut into runs of whole `i` groups, which
//! every thread chooses, each run whole, by a [`ChooseJob`] that shares,
//! read-only, what choosing reads, while the planner's thread applies them in
//! order and chooses whenever the next run is not ready
//! ([`super::par::pipeline`]). Runs are applied in pair order, so the outcome is
//! the unpipelined one.

use slotmap::SlotMap;
use std::ops::Range;
use std::sync::Arc;
use stride_core::collision::TerrainGeometry;
use stride_core::instantiate::{choose_goal_with, ChoiceWork, GoalChoice, ShapeChoices};
use stride_core::policy::{SituatedId, SituatedPolicy};
use stride_core::region::TemplateRegions;
use stride_core::terrain::Terrain;

/// A pair's choice, if any, and the interval of ground it read.
pub(super) type Chosen = (Option<GoalChoice>, (f64, f64));

/// No choice, nothing read.
const NOTHING: Chosen = (None, (f64::INFINITY, f64::NEG_INFINITY));

/// Runs a pipeline is cut into: enough that the first run's choosing and the
/// last run's applying, which nothing overlaps, are short, and that the threads
/// that choose share the runs evenly.
pub(super) const RUNS: usize = 16;

/// What choosing the goals of a list of pairs reads, shared with the planner.
pub(super) struct ChooseJob<'p> {
    pairs: &'p [(SituatedId, SituatedId)],
    shapes: Vec<Option<Arc<ShapeChoices>>>,
    situated: Arc<SlotMap<SituatedId, SituatedPolicy>>,
    regions: Arc<Vec<TemplateRegions>>,
    terrain: Option<Arc<Terrain>>,
    geometry: Option<Arc<TerrainGeometry>>,
    min_margin: f64,
}

impl<'p> ChooseJob<'p> {
    /// The job of `pairs`, whose shapes' candidates are `shapes`, on the planner's
    /// state; choices under `min_margin` are dropped.
    pub(super) fn new(
        pairs: &'p [(SituatedId, SituatedId)],
        shapes: Vec<Option<Arc<ShapeChoices>>>,
        (situated, regions): (
            &Arc<SlotMap<SituatedId, SituatedPolicy>>,
            &Arc<Vec<TemplateRegions>>,
        ),
        (terrain, geometry): (&Option<Arc<Terrain>>, &Option<Arc<TerrainGeometry>>),
        min_margin: f64,
    ) -> Self {
        ChooseJob {
            pairs,
            shapes,
            situated: situated.clone(),
            regions: regions.clone(),
            terrain: terrain.clone(),
            geometry: geometry.clone(),
            min_margin,
        }
    }

    /// The choices of the pairs in `range`, in order, as the static planner
    /// makes them, on this thread ([`super::par::pipeline`] shares the runs).
    /// Pairs whose shape meets no domain need no terrain.
    pub(super) fn choose(&self, range: Range<usize>) -> Vec<Chosen> {
        let Some(terrain) = self.terrain.as_deref() else {
            return vec![NOTHING; range.len()];
        };
        let (situated, regions) = (&*self.situated, &*self.regions);
        let geometry = self.geometry.as_deref();
        let mut out = vec![NOTHING; range.len()];
        for (k, c) in range.clone().zip(&mut out) {
            let Some(shape) = self.shapes[k].as_deref().filter(|s| !s.is_empty()) else {
                continue;
            };
            let (i, j) = self.pairs[k];
            let (si, sj) = (&situated[i], &situated[j]);
            let (ri, rj) = (&regions[si.template()], &regions[sj.template()]);
            let mut wk = ChoiceWork::default();
            let choice = choose_goal_with(shape, ri, si, rj, sj, terrain, geometry, &mut wk)
                .filter(|c| c.margin >= self.min_margin);
            *c = (choice, wk.read);
        }
        out
    }
}

/// `pairs` (sorted by `i`) cut into at most `n` runs of about equal length,
/// each of whole `i` groups; none empty.
pub(super) fn runs(pairs: &[(SituatedId, SituatedId)], n: usize) -> Vec<Range<usize>> {
    let want = pairs.len().div_ceil(n.max(1)).max(1);
    let mut out = Vec::with_capacity(n);
    let mut start = 0;
    while start < pairs.len() {
        let mut end = (start + want).min(pairs.len());
        // Move the cut to the end of the group it falls in.
        while end < pairs.len() && pairs[end].0 == pairs[end - 1].0 {
            end += 1;
        }
        out.push(start..end);
        start = end;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use slotmap::KeyData;

    fn id(n: u64) -> SituatedId {
        SituatedId::from(KeyData::from_ffi((1 << 32) | n))
    }

    #[test]
    fn runs_cover_the_pairs_in_order_and_never_split_a_group() {
        // Groups of i = 0..10 of sizes 1..=10.
        let pairs: Vec<(SituatedId, SituatedId)> = (0..10u64)
            .flat_map(|i| (0..=i).map(move |j| (id(i), id(j))))
            .collect();
        for n in [1, 2, 3, 6, 100] {
            let rs = runs(&pairs, n);
            assert!(rs.len() <= n.max(1), "{n}: {} runs", rs.len());
            assert_eq!(rs[0].start, 0);
            assert_eq!(rs.last().map(|r| r.end), Some(pairs.len()));
            for w in rs.windows(2) {
                assert_eq!(w[0].end, w[1].start);
                assert_ne!(
                    pairs[w[1].start].0,
                    pairs[w[1].start - 1].0,
                    "{n}: a group split"
                );
            }
            assert!(rs.iter().all(|r| !r.is_empty()));
        }
        assert!(runs(&[], 4).is_empty());
    }
}
