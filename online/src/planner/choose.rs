//! Choosing the pairs' intermediate goals (31), pipelined with applying them.
//!
//! The choices are independent of each other and computed in parallel; applying
//! them (new instances into the graph, the keys and the indices) is serial and
//! writes the planner. The pairs are cut into runs of whole `i` groups, and
//! while one run's choices are applied the next run's are chosen, by a
//! [`ChooseJob`] that shares, read-only, what choosing reads. Runs are applied in
//! pair order, so the outcome is the unpipelined one.

use super::par::par_map_beside;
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
/// last run's applying, which nothing overlaps, are short.
pub(super) const RUNS: usize = 6;

/// Live pairs per parallel task: a task is stolen by the thread that is done
/// applying the run before.
const TASK: usize = 16;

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
    /// makes them. Pairs whose shape meets no domain need no terrain and no task.
    pub(super) fn choose(&self, range: Range<usize>) -> Vec<Chosen> {
        let Some(terrain) = self.terrain.as_deref() else {
            return vec![NOTHING; range.len()];
        };
        let live: Vec<usize> = range
            .clone()
            .filter(|&k| self.shapes[k].as_ref().is_some_and(|s| !s.is_empty()))
            .collect();
        let (situated, regions) = (&*self.situated, &*self.regions);
        let one = |&k: &usize| {
            let (i, j) = self.pairs[k];
            let (si, sj) = (&situated[i], &situated[j]);
            let (ri, rj) = (&regions[si.template()], &regions[sj.template()]);
            let shape = self.shapes[k].as_deref().expect("live pairs have a shape");
            let mut wk = ChoiceWork::default();
            let geometry = self.geometry.as_deref();
            let c = choose_goal_with(shape, ri, si, rj, sj, terrain, geometry, &mut wk)
                .filter(|c| c.margin >= self.min_margin);
            (c, wk.read)
        };
        let chosen = par_map_beside(&live, TASK, one);
        let mut out = vec![NOTHING; range.len()];
        for (k, c) in live.into_iter().zip(chosen) {
            out[k - range.start] = c;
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
