//! Robust costs online: the static planner's robust criterion
//! ([`stride_core::robust`]) as a cost, so the rolling-horizon deployment holds up
//! under wind, sensor and map errors.
//!
//! # The robust cost
//! For an instance `a` whose goal's δ-box ([`PlanConfig::disturbance`]) lies in the
//! union of the domains of its *cells* (exact-conservative,
//! [`CoverageMap::cells_of`]) and whose stride clears every edge it passes when
//! its arrival is off by δ ([`CoverageMap::stride_is_robust`]),
//! `R(a) = 1 + max { R(t) : t a cell of a }`; otherwise the same plus a penalty:
//! [`OPEN_PENALTY`], or [`UNKNOWN_PENALTY`] when every part of the box that lies in
//! no domain reaches ground not sensed yet (it may close once sensed; a part over
//! a known hole or off known ground will not), times the share of the box's parts
//! that lie in no domain (of its cells and missing parts, the static order's
//! coverage share), so that a box mostly over a hole costs more than one that only
//! grazes an edge; in full when the stride itself does not clear an edge under δ
//! ([`stride_core::robust::Cells::struck`]). For a goal policy 0; ∞ if it has no
//! cells (or one behind the robot's window). A situated policy's `R(s)` is the least over its
//! instances, or its provisional cost at the frontier. It is a min-max
//! shortest path (an AND–OR graph), solved like Knuth's generalisation of
//! Dijkstra's algorithm: situated policies are settled in increasing `R`, and an
//! instance is settled when the last of its cells is, at one more than that cell.
//!
//! # What it gives
//! The deployment key is `(R, cost, −safety, content)`. A selected instance of
//! finite `R` whose box is closed sends every arrival within δ of its goal into a
//! cell of lower `R`, and the controller selects from there a policy of `R` at most
//! that cell's: the list position, counted in `R`, strictly decreases under any
//! disturbance within δ — robust sequential composition, as the static robust
//! order gives. An open box keeps that for the arrivals that land in a domain. Instances of
//! infinite `R` fall back to the strides order; once a run reaches a policy of
//! finite `R` it stays among them, so undisturbed runs still end at the goal.
//!
//! # Cost of an update
//! Cells are cached per instance and recomputed for new instances and for those
//! whose goals lie within reach of a change (ground, or domains that came or went).
//! `R` is solved afresh over the policies ahead of the robot (the sensed window when
//! retiring is on): `O(instances × cells)` of the window.
//!
//! [`PlanConfig::disturbance`]: stride_core::plan::PlanConfig::disturbance

use super::chain::{DeployKey, Recosted};
use super::deploy::offer_first;
use super::par::par_map_beside;
use super::rows::{cell_instances, CellRows, RowsSize};
use super::situate::y_band;
use super::viable::HOLD;
use super::{union, OnlinePlanner, Slot};
use slotmap::{SecondaryMap, SlotMap};
use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap};
use std::sync::Arc;
use stride_core::policy::{InstantiatedPolicy, PolicyId, SituatedId, SituatedPolicy};
use stride_core::region::TemplateRegions;
use stride_core::robust::{Cells, CoverageMap, Disturbance, SlotLookup};
use stride_core::terrain::Terrain;

/// What a stride whose δ-box is not wholly in its cells' domains (or whose flight
/// does not clear the edges under δ) adds to the robust cost: a robust way up to
/// this many strides longer is preferred, and an open one still ranks by where its
/// arrivals can land.
pub const OPEN_PENALTY: f64 = 20.0;

/// What a stride adds whose δ-box is open only where it reaches ground not sensed
/// yet ([`stride_core::robust::Cells::open_only_at_unknown`]): less than
/// [`OPEN_PENALTY`], so that near the sensed edge a way whose boxes may still
/// close outranks a shorter one whose box is known to fall into a hole or off its
/// ground. Unsensed ground is unknown: neither free nor lost.
pub const UNKNOWN_PENALTY: f64 = 10.0;

/// The window's solve table: its situated policies numbered in `local` (a scratch
/// map kept between solves, indexed by id: no hashing, and a solve does not grow
/// a map to the largest policy id), and its AND–OR graph over those numbers.
pub(super) struct RobustTable {
    local: SecondaryMap<SituatedId, u32>,
    rows: CellRows,
}

/// The window's situated policies numbered in order, in `local` (the scratch
/// map, which comes empty): the table's numbering, and the membership test of
/// the re-deployment, which leaves the window's policies to the robust solve.
pub(super) fn number_window(
    members: &[SituatedId],
    mut local: SecondaryMap<SituatedId, u32>,
) -> SecondaryMap<SituatedId, u32> {
    for (i, &s) in (0u32..).zip(members) {
        local.insert(s, i);
    }
    local
}

impl RobustTable {
    /// The table of the window numbered in `local` ([`number_window`]), whose
    /// `rows` are [`super::rows::RowsDraft::finish`]'s.
    pub(super) fn new(local: SecondaryMap<SituatedId, u32>, rows: CellRows) -> Self {
        RobustTable { local, rows }
    }

    /// The scratch map, emptied of `members`.
    fn into_scratch(self, members: &[SituatedId]) -> SecondaryMap<SituatedId, u32> {
        let mut local = self.local;
        for &s in members {
            local.remove(s);
        }
        local
    }
}

/// The situated policies of the slots from `k0` on, one row per slot, for the
/// cells' (slot, template) lookups; slots past the rows are read from the tree.
struct SlotTable<'a> {
    k0: i64,
    rows: Vec<&'a [SituatedId]>,
    slots: &'a BTreeMap<i64, Slot>,
}

impl<'a> SlotTable<'a> {
    /// The table of slots `k0..=k1` (rows for slot numbers, not slots: none when
    /// the goals lie far apart, and every lookup reads the tree).
    fn new(slots: &'a BTreeMap<i64, Slot>, k0: i64, k1: i64) -> Self {
        let mut rows: Vec<&[SituatedId]> = Vec::new();
        let width = k1.saturating_sub(k0);
        if k0 <= k1 && width <= 4 * slots.len() as i64 + 64 {
            for (&k, slot) in slots.range(k0..=k1) {
                rows.resize((k - k0) as usize, &[]);
                rows.push(&slot.situated);
            }
        }
        SlotTable { k0, rows, slots }
    }

    fn get(&self, k: i64, t: usize) -> Option<SituatedId> {
        let row = k
            .checked_sub(self.k0)
            .and_then(|i| usize::try_from(i).ok())
            .and_then(|i| self.rows.get(i));
        match row {
            Some(row) => row.get(t).copied(),
            None => self.slots.get(&k).and_then(|s| s.situated.get(t)).copied(),
        }
    }
}

/// Cached cells to recompute, with what computing them reads besides the
/// policies and slots ([`OnlinePlanner::cells_job`]).
pub(super) struct CellsJob {
    ids: Vec<PolicyId>,
    terrain: Arc<Terrain>,
    /// The slots the cells can look up.
    k0: i64,
    k1: i64,
    span: Option<(f64, f64)>,
    delta: Disturbance,
}

impl CellsJob {
    /// The instances whose cells are recomputed, sorted.
    pub(super) fn ids(&self) -> &[PolicyId] {
        &self.ids
    }

    /// Computes the cells of [`CellsJob::ids`], in their order, as the static
    /// robust order reads them.
    pub(super) fn run(
        &self,
        slots: &BTreeMap<i64, Slot>,
        regions: &[TemplateRegions],
        situated: &SlotMap<SituatedId, SituatedPolicy>,
        instantiated: &SlotMap<PolicyId, InstantiatedPolicy>,
    ) -> Vec<Cells> {
        let table = SlotTable::new(slots, self.k0, self.k1);
        let lookup = |k: i64, t: usize| table.get(k, t);
        let lookup: SlotLookup = &lookup;
        let mut map = CoverageMap::with_lookup(&self.terrain, regions, lookup);
        if let Some((lo, hi)) = self.span {
            map = map.with_known_span(lo, hi);
        }
        // Beside the cost repair: in small tasks, which its thread takes when done.
        par_map_beside(&self.ids, 64, |&a| {
            map.instance_cells(situated, &instantiated[a], &self.delta)
        })
    }
}

/// The spans of ground (or of situated policies) that changed, and the new
/// instances: what makes cached cells stale.
pub(super) type CellChanges = (Vec<(f64, f64)>, Vec<PolicyId>);

/// What the next solve needs of the last one. `R` itself is kept in each
/// instance's deployment key ([`super::chain::DeployKey::robust`]): a solve
/// rewrites the keys of the window's instances, and of the instances of the
/// policies that left the window since, whose `R` is no longer solved (∞).
#[derive(Debug, Default)]
pub(super) struct Solved {
    /// The window of the last solve.
    members: Vec<SituatedId>,
    /// Empty between solves: numbers the window's policies during one.
    pub(super) scratch: SecondaryMap<SituatedId, u32>,
    /// The last table's size, which the next one's parts are sized by.
    pub(super) size: RowsSize,
}

/// Writes `r` as the robust cost in the key of instance `a`; returns whether the
/// key changed.
fn set_robust(inst_key: &mut SecondaryMap<PolicyId, DeployKey>, a: PolicyId, r: f64) -> bool {
    inst_key.get_mut(a).is_some_and(|k| {
        let fresh = k.with_robust(r);
        std::mem::replace(k, fresh) != fresh
    })
}

impl OnlinePlanner {
    /// How far from a goal the terrain and domains its cells read can lie, m.
    pub(super) fn cell_reach(&self) -> f64 {
        let r = &self.reach;
        r.dom_hi.max(-r.dom_lo)
            + 2.0 * self.config.plan.policy.half_length
            + self.config.plan.disturbance.y
    }

    /// Marks `[a, b]` as changed (ground, or the situated policies on it): the
    /// cached cells whose read span meets it are recomputed.
    pub(super) fn cells_stale_around(&mut self, a: f64, b: f64) {
        if self.config.robust {
            self.cells_stale.push((a, b));
        }
    }

    /// The instances whose cached cells a change makes stale: those whose goals lie
    /// within [`OnlinePlanner::cell_reach`] of a changed span and whose cells read
    /// it ([`stride_core::robust::Cells::reads`]), and the new ones.
    ///
    /// `changes` are [`OnlinePlanner::take_cell_changes`]'s: the search only reads,
    /// so [`OnlinePlanner::finish`] runs it beside the viable set's.
    pub(super) fn stale_cells(&self, (changed, mut ids): CellChanges) -> Vec<PolicyId> {
        let changed = union(changed);
        let d = self.cell_reach();
        for &(lo, hi) in &changed {
            self.goal_points
                .for_each_in(&y_band(lo - d, hi + d), |a, _| ids.push(a));
        }
        // The test reads only `a`: filtering first sorts fewer.
        ids.retain(|&a| {
            self.instantiated.get(a).is_some_and(|i| i.target.is_some())
                && self
                    .inst_cells
                    .get(a)
                    .is_none_or(|c| changed.iter().any(|&(lo, hi)| c.reads_meet(lo, hi)))
        });
        ids.sort_unstable();
        ids.dedup();
        ids
    }

    /// The spans of changed ground and the new instances since the last update,
    /// taken (`None` when robust costs are off).
    pub(super) fn take_cell_changes(&mut self) -> Option<CellChanges> {
        self.config.robust.then(|| {
            (
                std::mem::take(&mut self.cells_stale),
                std::mem::take(&mut self.cells_fresh),
            )
        })
    }

    /// The cells to recompute, `ids` ([`OnlinePlanner::stale_cells`]), as a job
    /// that borrows nothing of the planner: [`OnlinePlanner::finish`] runs it beside
    /// the cost repair, which it neither reads nor writes. `None` when nothing is
    /// sensed.
    pub(super) fn cells_job(&self, ids: Vec<PolicyId>) -> Option<CellsJob> {
        let terrain = self.terrain.clone()?;
        let (k0, k1) = self.slot_range(&ids);
        Some(CellsJob {
            ids,
            terrain,
            k0,
            k1,
            span: self.known.span(),
            delta: self.config.plan.disturbance,
        })
    }

    /// The slots the cells of `ids` can look up: those within
    /// [`OnlinePlanner::cell_reach`] of their goals (empty: `k0 > k1`).
    fn slot_range(&self, ids: &[PolicyId]) -> (i64, i64) {
        let (lo, hi) = ids
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &a| {
                let y = self.instantiated[a].goal.y;
                (lo.min(y), hi.max(y))
            });
        let d = self.cell_reach();
        if lo <= hi {
            (self.slot_of(lo - d), self.slot_of(hi + d))
        } else {
            (0, -1)
        }
    }

    /// The situated policies the robust costs are solved over: those ahead of the
    /// robot (towards the goal), less what it keeps behind; all without a robot.
    pub(super) fn robust_window(&self) -> Vec<SituatedId> {
        let w = 2.0 * self.config.plan.policy.half_length;
        let back = self.config.keep_behind + w;
        let Some(z) = self.robot else {
            return self.situated.keys().collect();
        };
        if self.goal.y >= z.y {
            self.situated_on_slots(self.slot_of(z.y - back), i64::MAX)
                .collect()
        } else {
            self.situated_on_slots(i64::MIN, self.slot_of(z.y + back))
                .collect()
        }
    }

    /// Where the solve over `members`, the window, starts (module docs): each
    /// policy's offers `(local number, R)`, in window order. Reads the repaired
    /// costs.
    fn robust_seeds(&self, members: &[SituatedId]) -> Vec<(u32, f64)> {
        let near_edge = self.edge_band();
        let mut seeds = Vec::new();
        for (i, &s) in (0u32..).zip(members) {
            if self.goal_instance.contains_key(s) {
                seeds.push((i, 0.0));
            }
            // At the sensed edge a δ-box reaches ground not sensed yet, whose domains
            // are unknown: there the nominal cost stands in for the robust one, as
            // the frontier's estimate stands in for the goal.
            let c = self.costs.g(s);
            if c < HOLD && near_edge(self.situated[s].segment().center()) {
                seeds.push((i, c));
            }
            // Holds are safe, not progress: a robust way to a hold must not outrank
            // a way to the goal or the frontier.
            if let Some(&h) = self.frontier.get(s).filter(|&&h| h < HOLD) {
                seeds.push((i, h));
            }
        }
        seeds
    }

    /// Solves `R` ([`solve_rows`]) and reads each window policy's first instance
    /// under it ([`firsts_of`]) beside the re-deployment of the instances a repair
    /// `changed` outside the window: both only read the keys. Returns the `R` of
    /// each of the table's instances, and the firsts.
    fn solve_beside(
        &mut self,
        members: &[SituatedId],
        table: &mut RobustTable,
        changed: Recosted,
    ) -> (Vec<f64>, Firsts) {
        let seeds = self.robust_seeds(members);
        let RobustTable { local, rows } = table;
        let (keys, deployment) = self.keys_and_deployment();
        let n = members.len();
        let (answer, ()) = rayon::join(
            || {
                let solved = solve_rows(rows, n, &seeds);
                let firsts = firsts_of(rows, &solved, keys.inst_key, n);
                (solved, firsts)
            },
            || deployment.redeploy_changed(&keys, changed, Some(local)),
        );
        answer
    }
}

/// Each window policy's first instance, by local number.
type Firsts = Vec<Option<(DeployKey, PolicyId)>>;

/// The first instance of each of a window's `n` policies once the `R` of
/// `solved` is written into the keys: read off the `rows` (where each policy's
/// instances are listed) before the keys are written, so that it can run beside
/// the re-deployment, which reads them too.
fn firsts_of(
    rows: &CellRows,
    solved: &[f64],
    inst_key: &SecondaryMap<PolicyId, DeployKey>,
    n: usize,
) -> Firsts {
    let fresh = rows.insts.iter().map(|&(a, _)| a).zip(&rows.owner);
    let fresh = fresh.zip(solved.iter().copied());
    let outside = rows.outside.iter().map(|(a, i)| ((*a, i), f64::INFINITY));
    let mut firsts: Firsts = vec![None; n];
    for ((a, &i), r) in fresh.chain(outside) {
        let k = inst_key.get(a).map(|k| k.with_robust(r));
        offer_first(&mut firsts[i as usize], a, k);
    }
    for &(a, i) in &rows.kept {
        offer_first(&mut firsts[i as usize], a, inst_key.get(a).copied());
    }
    firsts
}

/// Solves `R` over a window of `n` policies on its `rows` from `seeds`
/// ([`OnlinePlanner::robust_seeds`]; module docs): the `R` of each of the rows'
/// instances, in their order (∞: not settled).
fn solve_rows(rows: &mut CellRows, n: usize, seeds: &[(u32, f64)]) -> Vec<f64> {
    let CellRows {
        insts,
        owner,
        penalty,
        parts,
        ..
    } = rows;
    let mut best = vec![f64::INFINITY; n];
    let mut heap: BinaryHeap<Reverse<(u64, u32)>> = BinaryHeap::new();
    let offer = |best: &mut [f64], heap: &mut BinaryHeap<Reverse<(u64, u32)>>, i: u32, r: f64| {
        if r < best[i as usize] {
            best[i as usize] = r;
            heap.push(Reverse((r.to_bits(), i)));
        }
    };
    for &(i, r) in seeds {
        offer(&mut best, &mut heap, i, r);
    }
    let mut solved = vec![f64::INFINITY; insts.len()];
    let mut done = vec![false; n];
    while let Some(Reverse((bits, t))) = heap.pop() {
        if std::mem::replace(&mut done[t as usize], true) {
            continue;
        }
        let r = f64::from_bits(bits);
        for k in cell_instances(parts, t) {
            let (_, left) = &mut insts[k as usize];
            *left -= 1;
            if *left == 0 {
                // Cells settle in increasing R: the last is the largest.
                let open = penalty[k as usize];
                solved[k as usize] = 1.0 + r + open;
                offer(&mut best, &mut heap, owner[k as usize], 1.0 + r + open);
            }
        }
    }
    solved
}

impl OnlinePlanner {
    /// Whether a segment centre lies within [`super::OnlineConfig::frontier_depth`]
    /// plus `δy` and a slot of a sensed edge on the side of an open goal window.
    fn edge_band(&self) -> impl Fn(f64) -> bool {
        let (open_lo, open_hi) = self.goal_window();
        let span = self.known.span();
        let d = self.config.frontier_depth
            + self.config.plan.disturbance.y
            + 2.0 * self.config.plan.policy.half_length;
        move |c: f64| match span {
            Some((lo, hi)) => (open_hi && c >= hi - d) || (open_lo && c <= lo + d),
            None => false,
        }
    }

    /// Solves `R` over `members`, the window, on its `table` (built beside the
    /// cost repair), beside re-deploying the policies outside the window whose
    /// instances the repair `changed`; writes `R` into the keys, and re-deploys the
    /// window's policies (the re-deployment of the costs left them here: as the
    /// sensed edge moves, the `R` of nearly all of them moves too), whose first
    /// instances are read off the table's rows beside the solve, and those whose
    /// keys moved as they left the window.
    pub(super) fn refresh_robust(
        &mut self,
        members: Vec<SituatedId>,
        mut table: RobustTable,
        changed: Recosted,
    ) {
        let (solved, firsts) = self.solve_beside(&members, &mut table, changed);
        self.inst_robust.size = table.rows.size(members.len());
        let rows = &table.rows;
        let fresh = rows.insts.iter().map(|&(a, _)| a).zip(solved);
        let outside = rows.outside.iter().map(|&(a, _)| (a, f64::INFINITY));
        for (a, r) in fresh.chain(outside) {
            if let Some(k) = self.inst_key.get_mut(a) {
                *k = k.with_robust(r);
            }
        }
        // The policies that left the window: their `R` is no longer solved.
        let left: Vec<SituatedId> = self
            .inst_robust
            .members
            .iter()
            .copied()
            .filter(|&s| !table.local.contains_key(s))
            .collect();
        let mut moved = Vec::new();
        for s in left {
            let mut gone = false;
            let (inst_key, inst_cells) = (&mut self.inst_key, &self.inst_cells);
            self.graph.for_each_instance(s, |a| {
                // As in the table: goal policies keep their 0.
                if inst_cells.contains_key(a) {
                    gone |= set_robust(inst_key, a, f64::INFINITY);
                }
            });
            if gone {
                moved.push(s);
            }
        }
        self.inst_robust.scratch = table.into_scratch(&members);
        let (keys, deployment) = self.keys_and_deployment();
        for (&s, b) in members.iter().zip(firsts) {
            deployment.set_first(s, b);
        }
        for s in moved {
            deployment.set_first(s, keys.first_of(s));
        }
        self.inst_robust.members = members;
    }

    /// The robust cost of instance `a`: 0 for a goal policy, ∞ when not solved.
    pub(super) fn robust_cost(&self, a: PolicyId) -> f64 {
        match self.instantiated.get(a) {
            Some(i) if i.target.is_none() => 0.0,
            _ => self.inst_key.get(a).map_or(f64::INFINITY, |k| k.robust()),
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::planner::{OnlineConfig, OnlinePlanner};
    use crate::sensing::patch_of;
    use stride_core::robust::CoverageMap;
    use stride_core::terrain::generate::CourseSpec;

    /// The cells cached through a run of updates (ground revealed in steps, then a
    /// correction of ground already known) are the cells computed afresh on the
    /// final map: the read spans leave out no change that moves an answer.
    #[test]
    fn cached_cells_equal_cells_computed_afresh() {
        let spec = CourseSpec {
            length: 12.0,
            seed: 5,
            difficulty: 0.8,
        };
        let course = spec.generate().expect("course");
        let goal = course.goal;
        let course = course.terrain;
        let config = OnlineConfig {
            retire: false,
            ..OnlineConfig::default()
        };
        let mut o = OnlinePlanner::new(config, goal).expect("planner");
        let (a, b) = course.span();
        let mut edge = a + 1.0;
        let mut stamp = 0;
        while edge < b {
            stamp += 1;
            o.update(&[patch_of(&course, a, edge.min(b), stamp)])
                .expect("update");
            edge += 0.45;
        }
        // A correction: the ground of one platform re-sensed 4 cm higher.
        let mut raised = patch_of(&course, 5.0, 6.0, stamp + 1);
        for r in &mut raised.regions {
            r.height += 0.04;
        }
        o.update(&[raised]).expect("correction");
        let terrain = o.terrain.clone().expect("terrain");
        let slots = &o.slots;
        let lookup = |k: i64, t: usize| slots.get(&k).and_then(|s| s.situated.get(t)).copied();
        let (lo, hi) = o.known.span().expect("sensed");
        let map = CoverageMap::with_lookup(&terrain, &o.regions, &lookup).with_known_span(lo, hi);
        let delta = o.config.plan.disturbance;
        let mut checked = 0;
        for (a, inst) in o.instantiated.iter() {
            if inst.target.is_none() {
                continue;
            }
            let fresh = map.instance_cells(&o.situated, inst, &delta);
            assert_eq!(o.inst_cells.get(a), Some(&fresh), "instance {a:?}");
            checked += 1;
        }
        assert!(checked > 1000, "only {checked} instances checked");
    }
}
