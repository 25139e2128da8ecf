//! Applying a change of the known ground: what reads the ground, and is redone.
//!
//! | result | reads the ground over |
//! |---|---|
//! | segment slot `k` (exists, height) | the slot `[k·2l, (k+1)·2l]` |
//! | its `d_e` (capped at `c`) | the slot widened by `c` |
//! | a pair's intermediate goal (31) | the hull of the nominal flights it tried, widened by the body radius ([`ChoiceWork::read`]) |
//! | a prepares fact `goal(a) ∈ D(s)` with collision pruning | the fall from `goal(a)` to `s`'s segment |
//! | a goal policy | its ascent to the goal |
//!
//! Results whose interval meets a changed interval are recomputed; the rest stay.

use super::choose::{runs, ChooseJob, Chosen, RUNS};
use super::par::{flat_map_par, par_map, pipeline};
use super::{OnlinePlanner, PairReads, Slot, Touched, UpdateReport};
use rayon::prelude::*;
use slotmap::{Key, SecondaryMap};
use smallvec::SmallVec;
use std::collections::BTreeSet;
use std::sync::Arc;
use stride_core::goal_set::{goal_in_box, success_box};
use stride_core::index::FastMap;
use stride_core::instantiate::{ChoiceTable, GoalChoice, PairShape, ShapeChoices};
use stride_core::model::Apex;
use stride_core::policy::{InstantiatedPolicy, PolicyId, SituatedId, SituatedPolicy};
use stride_core::region::Box3;
use stride_core::safety::safety;
use stride_core::template::Interval;
use stride_core::terrain::Segment;

/// Below this many pairs an update chooses goals on the calling thread.
const PARALLEL_PAIRS: usize = 256;

/// A box spanning `y ∈ [lo, hi]` and everything in `z`, `ẏ`.
pub(super) fn y_band(lo: f64, hi: f64) -> Box3 {
    let all = Interval::new(f64::NEG_INFINITY, f64::INFINITY);
    Box3 {
        y: Interval::new(lo, hi),
        z: all,
        ydot: all,
    }
}

/// A slotmap id as a `u64` ordered as the id is (index, then version).
fn ordinal<K: Key>(k: K) -> u64 {
    k.data().as_ffi().rotate_left(32)
}

/// An id pair as one `u128`, ordered as the pair is (one comparison each).
fn pair_key<A: Key, B: Key>(&(a, b): &(A, B)) -> u128 {
    (u128::from(ordinal(a)) << 64) | u128::from(ordinal(b))
}

/// Sorts id pairs (in their `Ord` order, by packed keys: one comparison each)
/// and drops repeats.
fn sort_dedup<A: Key + Send, B: Key + Send>(v: &mut Vec<(A, B)>) {
    let key = pair_key::<A, B>;
    if v.len() >= PARALLEL_PAIRS * 16 {
        v.par_sort_unstable_by_key(key);
    } else {
        v.sort_unstable_by_key(key);
    }
    v.dedup();
}

/// Pairs of situated policies `(i, j)`, `i` preparing `j`.
type Pairs = Vec<(SituatedId, SituatedId)>;

/// Two sorted lists of id pairs without repeats merged into one (what
/// [`sort_dedup`] leaves of their concatenation).
fn merge_sorted<A: Key, B: Key>(a: Vec<(A, B)>, b: Vec<(A, B)>) -> Vec<(A, B)> {
    let key = pair_key::<A, B>;
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut a, mut b) = (a.into_iter().peekable(), b.into_iter().peekable());
    loop {
        let next = match (a.peek(), b.peek()) {
            (Some(x), Some(y)) if key(x) <= key(y) => a.next(),
            (_, Some(_)) => b.next(),
            (Some(_), None) => a.next(),
            (None, None) => break,
        };
        if let Some(p) = next.filter(|p| out.last() != Some(p)) {
            out.push(p);
        }
    }
    out
}

/// The situated policies an update created, sorted, and marked for membership
/// tests: every pair an update chooses asks of both its policies.
struct Fresh(Vec<SituatedId>, SecondaryMap<SituatedId, ()>);

impl Fresh {
    fn new(mut ids: Vec<SituatedId>) -> Self {
        ids.sort();
        let marks = ids.iter().map(|&s| (s, ())).collect();
        Fresh(ids, marks)
    }

    fn contains(&self, s: SituatedId) -> bool {
        self.1.contains_key(s)
    }
}

impl OnlinePlanner {
    /// Redoes what reads the changed intervals of ground, in the order of the
    /// table in the [module docs](self): segment slots, pairs' goals, prepares
    /// facts, goal policies.
    pub(super) fn apply_changes(&mut self, changed: &[(f64, f64)], report: &mut UpdateReport) {
        let ks = self.slots_to_recheck(changed);
        for &(a, b) in changed {
            // The cells read the ground under the goals' falls.
            self.cells_stale_around(a, b);
        }
        let (fresh, edge_changed) = self.resituate_slots(ks, report);
        self.take_edge_distances(edge_changed);
        let pairs = self.pairs_to_choose(changed, &fresh);
        let fresh_instances = self.choose_pairs(pairs, &fresh, report);
        let t = std::time::Instant::now();
        self.update_facts(changed, &fresh, fresh_instances);
        report.facts_seconds += t.elapsed().as_secs_f64();
        self.update_goal_policies(&fresh, report);
    }

    /// Step 1: the segment slots whose existence, height or capped `d_e` a change may
    /// have moved.
    fn slots_to_recheck(&self, changed: &[(f64, f64)]) -> BTreeSet<i64> {
        let l = self.config.plan.policy.half_length;
        let w = 2.0 * l;
        let cap = self.config.plan.edge_distance_cap.unwrap_or(f64::INFINITY);
        let mut ks: BTreeSet<i64> = BTreeSet::new();
        // Without a cap a change moves d_e along its whole flat run: every slot of
        // the known span may change (clamped there, so the slot numbers stay finite).
        let (span_lo, span_hi) = self
            .known
            .span()
            .map_or((f64::NEG_INFINITY, f64::INFINITY), |(a, b)| (a - w, b + w));
        for &(a, b) in changed {
            let (lo, hi) = if cap.is_finite() {
                (a - cap - w, b + cap + w)
            } else {
                (f64::NEG_INFINITY, f64::INFINITY)
            };
            let (lo, hi) = (lo.max(span_lo).min(a - w), hi.min(span_hi).max(b + w));
            let lo = lo.max(self.known.floor());
            if lo > hi {
                continue;
            }
            let k0 = (lo / w).floor() as i64 - 1;
            let k1 = (hi / w).ceil() as i64 + 1;
            ks.extend(self.slots.range(k0..=k1).map(|(k, _)| *k));
            if let Some(t) = &self.terrain {
                ks.extend(
                    t.segments_in(l, k0 as f64 * w, (k1 + 1) as f64 * w)
                        .iter()
                        .map(|s| s.index()),
                );
            }
        }
        ks
    }

    /// Re-reads slots `ks`: a slot that appeared, vanished or moved height has its
    /// policies retired and/or situated afresh; one whose only change is `d_e`
    /// is returned in the second list.
    fn resituate_slots(
        &mut self,
        ks: BTreeSet<i64>,
        report: &mut UpdateReport,
    ) -> (Fresh, Vec<i64>) {
        let l = self.config.plan.policy.half_length;
        let w = 2.0 * l;
        let mut fresh_situated: Vec<SituatedId> = Vec::new();
        let mut edge_changed: Vec<i64> = Vec::new();
        for k in ks {
            let fresh = self.terrain.as_ref().and_then(|t| {
                t.segments_in(l, k as f64 * w, (k + 1) as f64 * w)
                    .into_iter()
                    .find(|s| s.index() == k)
                    .map(|s| self.config.plan.capped(s))
            });
            let old = self.slots.get(&k).map(|s| s.segment);
            match (old, fresh) {
                (None, None) => {}
                (Some(o), Some(n)) if o.height() == n.height() && o.center() == n.center() => {
                    if o.edge_distance() != n.edge_distance() {
                        edge_changed.push(k);
                        let slot = self.slots.get_mut(&k).expect("slot exists");
                        slot.segment = n;
                    }
                }
                (o, n) => {
                    if o.is_some() {
                        let slot = self.slots.remove(&k).expect("slot exists");
                        self.remove_situated_all(&slot.situated, report);
                    }
                    if let Some(seg) = n {
                        fresh_situated.extend(self.add_slot(seg, report));
                    }
                }
            }
        }
        (Fresh::new(fresh_situated), edge_changed)
    }

    /// `d_e` changed in place: the safety (34), hence the key, of every instance
    /// of the slots' policies.
    fn take_edge_distances(&mut self, edge_changed: Vec<i64>) {
        let w = self.config.plan.weights;
        for k in edge_changed {
            let slot = &self.slots[&k];
            let seg = slot.segment;
            for &s in &slot.situated.clone() {
                let same_slot = Arc::make_mut(&mut self.situated)[s].update_edge_distance(&seg);
                debug_assert!(same_slot, "slot {k} moved in an edge-distance change");
                let mut ids: Vec<PolicyId> = Vec::new();
                self.graph.for_each_instance(s, |a| ids.push(a));
                for a in ids {
                    let inst = &mut self.instantiated[a];
                    inst.safety = safety(&w, seg.edge_distance(), inst.goal_margin);
                    let k = self.fresh_key(a, self.instance_cost(a));
                    self.inst_key.insert(a, k);
                }
                self.deployment.mark(s);
            }
        }
    }

    /// Step 2: the pairs to choose a goal for: every pair with a new policy, and the
    /// surviving pairs whose choice read changed ground; sorted, no repeats.
    fn pairs_to_choose(
        &self,
        changed: &[(f64, f64)],
        fresh: &Fresh,
    ) -> Vec<(SituatedId, SituatedId)> {
        let (from_fresh, mut rest) = self.pairs_of_fresh(fresh);
        for &(a, b) in changed {
            self.pairs_reading(a, b, fresh, &mut rest);
        }
        sort_dedup(&mut rest);
        merge_sorted(from_fresh, rest)
    }

    /// The pairs with a new policy on either side: those whose `i` is new, sorted
    /// and without repeats (each `i`'s sorted in its own task, so that only the
    /// others need the serial sort), and the others. Pairs whose height step lies
    /// outside their templates' step bands (never instantiated, and a pair's
    /// step is fixed for its life) are left out. The enumeration only reads: one
    /// task per new policy.
    fn pairs_of_fresh(&self, fresh: &Fresh) -> (Pairs, Pairs) {
        let bands = &self.step_bands;
        let can = |si: &SituatedPolicy, sj: &SituatedPolicy| {
            let (gi, gj) = (si.segment(), sj.segment());
            let dk = gj.index() - gi.index();
            bands.admits(si.template(), sj.template(), dk, gi.height() - gj.height())
        };
        let (situated, domains, goal_boxes) = (&self.situated, &self.domains, &self.goal_boxes);
        // `fresh.0` is sorted, and the index reports each box once.
        let from_fresh = flat_map_par(&fresh.0, |&i, out| {
            let si = &situated[i];
            let start = out.len();
            domains.for_each_intersecting(&si.goal_box(), |j, _| {
                if can(si, &situated[j]) {
                    out.push((i, j));
                }
            });
            out[start..].sort_unstable_by_key(|&(_, j)| ordinal(j));
        });
        let to_fresh = flat_map_par(&fresh.0, |&j, out| {
            let sj = &situated[j];
            goal_boxes.for_each_intersecting(&sj.domain_box(), |i, _| {
                if !fresh.contains(i) && can(&situated[i], sj) {
                    out.push((i, j));
                }
            });
        });
        (from_fresh, to_fresh)
    }

    /// The surviving pairs whose choice read ground in `[a, b]`: among the
    /// policies whose domain meets the band within the pairs' reach of the change
    /// (those on segments with centres in it, widened by the domains' extent;
    /// slots are cheaper to walk than the box index here, which holds each box in
    /// several buckets).
    fn pairs_reading(
        &self,
        a: f64,
        b: f64,
        fresh: &Fresh,
        pairs: &mut Vec<(SituatedId, SituatedId)>,
    ) {
        let (lo, hi) = (
            a - self.reach.pair - self.reach.dom_hi,
            b + self.reach.pair - self.reach.dom_lo,
        );
        let ids = self.situated_on_slots(self.slot_of(lo) - 1, self.slot_of(hi) + 1);
        for i in ids {
            if fresh.contains(i) {
                continue;
            }
            let Some(reads) = self.pair_reads.get(i) else {
                continue;
            };
            if reads.hull.0 > b || a > reads.hull.1 {
                continue;
            }
            for &(j, lo, hi) in &reads.pairs {
                if self.situated.contains_key(j) && !fresh.contains(j) && lo <= b && a <= hi {
                    pairs.push((i, j));
                }
            }
        }
    }

    /// Chooses the pairs' goals (independent: in parallel), records what each
    /// read, and applies the choices in pair order, each run of pairs once it is
    /// chosen, while the threads choose the next ([`super::choose`]); returns the
    /// new instances.
    fn choose_pairs(
        &mut self,
        pairs: Vec<(SituatedId, SituatedId)>,
        fresh: &Fresh,
        report: &mut UpdateReport,
    ) -> Vec<PolicyId> {
        let t = std::time::Instant::now();
        let shapes = self.shapes_of(&pairs);
        let job = ChooseJob::new(
            &pairs,
            shapes,
            (&self.situated, &self.regions),
            (&self.terrain, &self.geometry),
            self.config.plan.min_goal_margin,
        );
        let runs = runs(&pairs, RUNS);
        let mut fresh_instances: Vec<PolicyId> = Vec::new();
        // This thread applies the runs in order; every thread chooses.
        pipeline(
            runs.len(),
            |k| job.choose(runs[k].clone()),
            |k, chosen| {
                let run = &pairs[runs[k].clone()];
                self.apply_run(run, chosen, fresh, &mut fresh_instances, report)
            },
        );
        report.choose_seconds += t.elapsed().as_secs_f64();
        report.pairs_evaluated += pairs.len();
        fresh_instances
    }

    /// Records what the choices of a run of `pairs` read and applies them.
    fn apply_run(
        &mut self,
        pairs: &[(SituatedId, SituatedId)],
        choices: Vec<Chosen>,
        fresh: &Fresh,
        fresh_instances: &mut Vec<PolicyId>,
        report: &mut UpdateReport,
    ) {
        // Runs are whole `i` groups, sorted: each `i`'s reads are rewritten once.
        let mut k0 = 0;
        for group in pairs.chunk_by(|p, q| p.0 == q.0) {
            let reads: Vec<(SituatedId, f64, f64)> = group
                .iter()
                .zip(&choices[k0..k0 + group.len()])
                .map(|(&(_, j), (_, r))| (j, r.0, r.1))
                .collect();
            self.record_reads(group[0].0, &reads);
            k0 += group.len();
        }
        for (&(i, j), (choice, _)) in pairs.iter().zip(choices) {
            // A pair with a new policy has no instance yet.
            let new = fresh.contains(i) || fresh.contains(j);
            if !(new && choice.is_none()) {
                self.apply_choice(i, j, choice, new, fresh_instances, report);
            }
        }
    }

    /// Step 3, prepares facts: of every new instance; into every new domain; and those
    /// whose fall reads changed ground.
    fn update_facts(
        &mut self,
        changed: &[(f64, f64)],
        fresh: &Fresh,
        mut fresh_instances: Vec<PolicyId>,
    ) {
        let facts = self.facts_of_all(&fresh_instances);
        for (&a, ss) in fresh_instances.iter().zip(facts) {
            self.graph.add_prepares_all(a, ss);
            self.touched.push(Touched::Instance(a));
        }
        fresh_instances.sort();
        let mut recheck = self.facts_into_fresh(fresh, &fresh_instances);
        if self.config.plan.policy.collision.is_some() {
            for &(a, b) in changed {
                recheck.extend(self.facts_reading(a, b, fresh, &fresh_instances));
            }
        }
        sort_dedup(&mut recheck);
        let holds = par_map(&recheck, PARALLEL_PAIRS / 4, 32, |&(a, s)| {
            self.fact_holds(a, s)
        });
        for (&(a, s), h) in recheck.iter().zip(holds) {
            self.set_fact(a, s, h);
        }
    }

    /// Facts of surviving instances into new domains.
    fn facts_into_fresh(
        &self,
        fresh: &Fresh,
        fresh_instances: &[PolicyId],
    ) -> Vec<(PolicyId, SituatedId)> {
        let goal_points = &self.goal_points;
        flat_map_par(&fresh.0, |&s, out| {
            goal_points.for_each_in(&self.situated[s].domain_box(), |a, _| {
                if fresh_instances.binary_search(&a).is_err() {
                    out.push((a, s));
                }
            });
        })
    }

    /// Facts of surviving instances into surviving domains whose fall (goal to
    /// segment) passes over `[a, b]`.
    fn facts_reading(
        &self,
        a: f64,
        b: f64,
        fresh: &Fresh,
        fresh_instances: &[PolicyId],
    ) -> Vec<(PolicyId, SituatedId)> {
        let (lo, hi) = self.fall_band(a, b, fresh);
        let mut aa = Vec::new();
        self.goal_points
            .for_each_in(&y_band(lo, hi), |x, _| aa.push(x));
        aa.retain(|x| fresh_instances.binary_search(x).is_err());
        let (instantiated, situated) = (&self.instantiated, &self.situated);
        flat_map_par(&aa, |&x, out| {
            let goal = instantiated[x].goal;
            self.domain_points.for_each_containing(goal, |s, _| {
                if fresh.contains(s) {
                    return;
                }
                let seg = situated[s].segment();
                let (lo, hi) = (goal.y.min(seg.left()), goal.y.max(seg.right()));
                if lo <= b && a <= hi {
                    out.push((x, s));
                }
            });
        })
    }

    /// Step 4, goal policies: new policies, and the few whose goal region meets the
    /// success box (their ascent may read changed ground).
    fn update_goal_policies(&mut self, fresh: &Fresh, report: &mut UpdateReport) {
        let mut gs = Vec::new();
        let success = success_box(self.goal, self.config.plan.goal_tolerance);
        self.goal_boxes
            .for_each_intersecting(&success, |s, _| gs.push(s));
        gs.extend(fresh.0.iter().copied());
        gs.sort();
        gs.dedup();
        for s in gs {
            self.check_goal_policy(s, report);
        }
    }

    fn add_slot(&mut self, seg: Segment, report: &mut UpdateReport) -> Vec<SituatedId> {
        let mut ids = Vec::with_capacity(self.regions.len());
        for r in self.regions.iter() {
            let s = SituatedPolicy::new(r, seg);
            let id = Arc::make_mut(&mut self.situated).insert(s);
            self.domains.insert(id, s.domain_box());
            self.domain_points
                .insert(id, self.template_band[s.template()], s.domain_box());
            self.goal_boxes.insert(id, s.goal_box());
            self.graph.add_situated(id);
            self.touched.push(Touched::Situated(id));
            ids.push(id);
        }
        report.situated_added += ids.len();
        // New domains change the cells of the goals around them.
        self.cells_stale_around(seg.left(), seg.right());
        self.slots.insert(
            seg.index(),
            Slot {
                segment: seg,
                situated: ids.clone(),
            },
        );
        ids
    }

    /// Removes the situated policies `ss`, their instances and the instances aimed
    /// at them. Retirement and a re-sensed slot remove a slot's worth or more at
    /// once, so the work is ordered for that: the graph's nodes of `ss` go first
    /// (their instances' edges are then unlinked from short lists), and the
    /// instances' goal points leave their buckets in one pass over each.
    pub(super) fn remove_situated_all(&mut self, ss: &[SituatedId], report: &mut UpdateReport) {
        let ss: Vec<(SituatedId, SituatedPolicy)> = ss
            .iter()
            .filter_map(|&s| self.situated.get(s).map(|sp| (s, *sp)))
            .collect();
        let mut doomed: Vec<PolicyId> = Vec::new();
        let mut preparers: Vec<PolicyId> = Vec::new();
        for &(s, _) in &ss {
            self.graph.for_each_instance(s, |a| doomed.push(a));
            doomed.extend(self.targeted_by.remove(s).unwrap_or_default());
            self.graph.for_each_preparer(s, |a| preparers.push(a));
        }
        for &(s, _) in &ss {
            self.graph.remove_situated(s);
        }
        doomed.sort_unstable();
        doomed.dedup();
        doomed.retain(|&a| self.instantiated.contains_key(a));
        let goals: Vec<Apex> = doomed.iter().map(|&a| self.instantiated[a].goal).collect();
        self.goal_points
            .remove_all(&goals, |a| doomed.binary_search(&a).is_ok());
        for a in doomed {
            self.forget_instance(a, report);
        }
        for (s, sp) in ss {
            self.cells_stale_around(sp.segment().left(), sp.segment().right());
            self.domains.remove(s, &sp.domain_box());
            self.domain_points
                .remove(s, self.template_band[sp.template()], &sp.domain_box());
            self.goal_boxes.remove(s, &sp.goal_box());
            self.pair_reads.remove(s);
            self.pair_instance.remove(s);
            self.goal_instance.remove(s);
            self.frontier.remove(s);
            self.deployment.forget(s);
            self.costs.remove(s);
            Arc::make_mut(&mut self.situated).remove(s);
            report.situated_removed += 1;
        }
        for a in preparers {
            if self.instantiated.contains_key(a) {
                self.touched.push(Touched::Instance(a));
            }
        }
    }

    fn remove_instance(&mut self, a: PolicyId, report: &mut UpdateReport) {
        if let Some(inst) = self.forget_instance(a, report) {
            self.goal_points.remove(a, &inst.goal);
        }
    }

    /// Removes instance `a` from everything but the goal points; returns it.
    fn forget_instance(
        &mut self,
        a: PolicyId,
        report: &mut UpdateReport,
    ) -> Option<InstantiatedPolicy> {
        let inst = self.instantiated.remove(a)?;
        self.graph.remove_instantiated(a);
        match inst.target {
            Some(j) => {
                if let Some(v) = self.pair_instance.get_mut(inst.situated) {
                    v.retain(|&(x, _)| x != j);
                }
                if let Some(v) = self.targeted_by.get_mut(j) {
                    v.retain(|&x| x != a);
                }
            }
            None => {
                self.goal_instance.remove(inst.situated);
            }
        }
        self.inst_key.remove(a);
        self.inst_cells.remove(a);
        if self.situated.contains_key(inst.situated) {
            self.touched.push(Touched::Situated(inst.situated));
            self.deployment.mark(inst.situated);
        }
        report.instances_removed += 1;
        Some(inst)
    }

    fn add_instance(&mut self, inst: InstantiatedPolicy, report: &mut UpdateReport) -> PolicyId {
        let a = self.instantiated.insert(inst);
        let k = self.fresh_key(a, f64::INFINITY);
        self.inst_key.insert(a, k);
        self.graph.add_instantiated(a, inst.situated);
        self.goal_points.insert(a, inst.goal);
        match inst.target {
            Some(j) => {
                if self.config.robust {
                    self.cells_fresh.push(a);
                }
                if let Some(e) = self.pair_instance.entry(inst.situated) {
                    e.or_default().push((j, a));
                }
                if let Some(e) = self.targeted_by.entry(j) {
                    e.or_default().push(a);
                }
            }
            None => {
                self.goal_instance.insert(inst.situated, a);
            }
        }
        // Touching the instance touches its situated policy, and the repair compares
        // it with the deployed first instance.
        self.touched.push(Touched::Instance(a));
        report.instances_added += 1;
        a
    }

    /// The scored candidates of each pair's shape, scoring the shapes missing from
    /// the choice table first, in parallel.
    fn shapes_of(&mut self, pairs: &[(SituatedId, SituatedId)]) -> Vec<Option<Arc<ShapeChoices>>> {
        // Looked up in parallel (about a cache miss a pair), then the shapes of
        // the old generation moved to the current one in pair order.
        let (situated, table) = (&self.situated, &self.table);
        let held = par_map(pairs, PARALLEL_PAIRS, 64, |&(i, j)| {
            let shape = PairShape::of(&situated[i], &situated[j]);
            (shape, table.held(&shape).map(|(c, old)| (c.clone(), old)))
        });
        let mut out: Vec<Option<Arc<ShapeChoices>>> = Vec::with_capacity(pairs.len());
        // The slots still empty, and the first pair of each missing shape.
        let mut empty: Vec<(usize, PairShape)> = Vec::new();
        let mut missing: FastMap<PairShape, (SituatedId, SituatedId)> = FastMap::default();
        for (k, ((shape, got), &(i, j))) in held.into_iter().zip(pairs).enumerate() {
            let got = match got {
                Some((_, true)) => self.table.lookup(&shape),
                Some((c, false)) => Some(c),
                None => None,
            };
            if got.is_none() {
                empty.push((k, shape));
                missing.entry(shape).or_insert((i, j));
            }
            out.push(got);
        }
        if empty.is_empty() {
            return out;
        }
        let mut missing: Vec<(PairShape, (SituatedId, SituatedId))> = missing.into_iter().collect();
        // A fixed order, so that the table fills the same way on every run.
        missing.sort_unstable_by_key(|m| m.1);
        let (situated, regions) = (&self.situated, &self.regions);
        let one = |&(_, (i, j)): &(PairShape, (SituatedId, SituatedId))| {
            let (si, sj) = (&situated[i], &situated[j]);
            ChoiceTable::compute(&regions[si.template()], si, &regions[sj.template()], sj).1
        };
        let computed = par_map(&missing, PARALLEL_PAIRS / 8, 8, one);
        // Kept here as well: inserting may retire the table's older generation.
        let mut fresh: FastMap<PairShape, Arc<ShapeChoices>> = FastMap::default();
        for ((shape, _), c) in missing.into_iter().zip(computed) {
            self.table.insert(shape, c.clone());
            fresh.insert(shape, c);
        }
        for (k, shape) in empty {
            out[k] = fresh.get(&shape).cloned();
        }
        out
    }

    /// Remembers where the choices of pairs `(i, j)` for the `j`s of `reads` (sorted
    /// by `j`) read the ground, for later changes; empty reads are dropped.
    fn record_reads(&mut self, i: SituatedId, reads: &[(SituatedId, f64, f64)]) {
        if self.pair_reads.get(i).is_none() {
            self.pair_reads.insert(i, PairReads::default());
        }
        let r = &mut self.pair_reads[i];
        r.pairs
            .retain(|(x, _, _)| reads.binary_search_by(|p| p.0.cmp(x)).is_err());
        r.pairs.extend(reads.iter().filter(|(_, lo, hi)| lo <= hi));
        r.hull = r
            .pairs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |h, p| {
                (h.0.min(p.1), h.1.max(p.2))
            });
    }

    /// Replaces the instance of pair `(i, j)` if its choice changed.
    fn apply_choice(
        &mut self,
        i: SituatedId,
        j: SituatedId,
        choice: Option<GoalChoice>,
        new: bool,
        fresh: &mut Vec<PolicyId>,
        report: &mut UpdateReport,
    ) {
        let si = self.situated[i];
        let old = if new {
            None
        } else {
            self.pair_instance
                .get(i)
                .and_then(|v| v.iter().find(|&&(x, _)| x == j))
                .map(|&(_, a)| a)
        };
        if let (Some(a), Some(c)) = (old, choice) {
            let o = &self.instantiated[a];
            if o.goal == c.goal && o.goal_margin == c.margin {
                return; // unchanged
            }
        }
        if let Some(a) = old {
            self.remove_instance(a, report);
        }
        if let Some(c) = choice {
            let w = self.config.plan.weights;
            let a = self.add_instance(
                InstantiatedPolicy {
                    situated: i,
                    goal: c.goal,
                    target: Some(j),
                    goal_margin: c.margin,
                    safety: safety(&w, si.segment().edge_distance(), c.margin),
                },
                report,
            );
            fresh.push(a);
        }
    }

    /// Whether `goal(a) ∈ D(s)` (Def. 2) holds: the exact domain test and, with
    /// collision pruning, a fall from the goal that lands on `s`.
    fn fact_holds(&self, a: PolicyId, s: SituatedId) -> bool {
        let inst = &self.instantiated[a];
        if inst.target.is_none() {
            return false; // a goal policy ends the run; its goal prepares nothing
        }
        let sp = &self.situated[s];
        let r = &self.regions[sp.template()];
        r.domain_contains(sp.to_local(inst.goal))
            && match (&self.geometry, &self.terrain) {
                (Some(_), Some(t)) => {
                    sp.descent_is_clear(&self.config.plan.policy.params, t, inst.goal)
                }
                (Some(_), None) => false,
                (None, _) => true,
            }
    }

    /// The domains holding the goal of each of `instances`, in parallel.
    fn facts_of_all(&self, instances: &[PolicyId]) -> Vec<SmallVec<[SituatedId; 8]>> {
        let one = |&a: &PolicyId| {
            // About five domains hold a goal: inline, no allocation per instance.
            let mut ss = SmallVec::new();
            self.domain_points
                .for_each_containing(self.instantiated[a].goal, |s, _| {
                    if self.fact_holds(a, s) {
                        ss.push(s);
                    }
                });
            ss
        };
        par_map(instances, PARALLEL_PAIRS / 4, 16, one)
    }

    /// The `y`-band of goals whose fall onto a surviving (not `fresh`) segment can
    /// cross `[a, b]`: the fall spans the goal and the segment, so a goal left of
    /// `a` needs a surviving segment reaching `a`, and one right of `b` a segment
    /// reaching back to `b`; a domain holds goals at most `dom_lo`/`dom_hi` from
    /// its segment's centre.
    fn fall_band(&self, a: f64, b: f64, fresh: &Fresh) -> (f64, f64) {
        let w = 2.0 * self.config.plan.policy.half_length;
        let survives = |slot: &&Slot| slot.situated.first().is_some_and(|&s| !fresh.contains(s));
        let reach = self.reach.dom_hi.max(-self.reach.dom_lo) + w;
        let k = |y: f64| (y / w).floor() as i64;
        // The leftmost surviving segment with right end ≥ a, within reach of a.
        let lo = self
            .slots
            .range(k(a - w)..=k(a + reach))
            .map(|(_, s)| s)
            .find(|s| survives(s) && s.segment.right() >= a)
            .map_or(a, |s| a.min(s.segment.center() + self.reach.dom_lo));
        // The rightmost surviving segment with left end ≤ b, within reach of b.
        let hi = self
            .slots
            .range(k(b - reach)..=k(b + w))
            .map(|(_, s)| s)
            .rev()
            .find(|s| survives(s) && s.segment.left() <= b)
            .map_or(b, |s| b.max(s.segment.center() + self.reach.dom_hi));
        (lo, hi)
    }

    /// Sets or withdraws the fact `goal(a) ∈ D(s)` (Def. 2), as `holds` says
    /// ([`OnlinePlanner::fact_holds`]).
    fn set_fact(&mut self, a: PolicyId, s: SituatedId, holds: bool) {
        if holds != self.graph.prepares(a, s) {
            if holds {
                self.graph.add_prepares(a, s);
            } else {
                self.graph.remove_prepares(a, s);
            }
            self.touched.push(Touched::Instance(a));
        }
    }

    /// Adds or removes the goal policy of `s` (its goal region holds the goal and,
    /// with collision pruning, its ascent to it is clear).
    pub(super) fn check_goal_policy(&mut self, s: SituatedId, report: &mut UpdateReport) {
        let sp = self.situated[s];
        let r = &self.regions[sp.template()];
        let ground = match (&self.geometry, &self.terrain) {
            (Some(_), Some(t)) => Some(Some(&**t)),
            (Some(_), None) => None,
            (None, _) => Some(None),
        };
        let tol = self.config.plan.goal_tolerance;
        let params = &self.config.plan.policy.params;
        let holds = ground.and_then(|t| goal_in_box(&sp, r, params, t, self.goal, tol));
        let old = self.goal_instance.get(s).copied();
        if let Some(a) = old {
            if holds == Some(self.instantiated[a].goal) {
                return;
            }
            self.remove_instance(a, report);
        }
        if let Some(goal) = holds {
            let w = self.config.plan.weights;
            self.add_instance(
                InstantiatedPolicy {
                    situated: s,
                    goal,
                    target: None,
                    goal_margin: 0.0,
                    safety: safety(&w, sp.segment().edge_distance(), 0.0),
                },
                report,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{merge_sorted, sort_dedup};
    use slotmap::SlotMap;
    use stride_core::policy::PolicyId;

    /// Merging two sorted, repeat-free lists leaves what sorting their
    /// concatenation and dropping repeats leaves, repeats across them included.
    #[test]
    fn merging_sorted_pair_lists_equals_sorting_their_concatenation() {
        let mut ids: SlotMap<PolicyId, ()> = SlotMap::with_key();
        let mut keys: Vec<PolicyId> = (0..40).map(|_| ids.insert(())).collect();
        // Retired and reused slots: versions above 1, so the order is not the
        // insertion order.
        for &k in keys.iter().step_by(3) {
            ids.remove(k);
        }
        keys.retain(|&k| ids.contains_key(k));
        keys.extend((0..14).map(|_| ids.insert(())));
        let pair = |n: usize| (keys[(n * 7) % keys.len()], keys[(n * 11) % keys.len()]);
        let mut a: Vec<_> = (0..60).map(pair).collect();
        let mut b: Vec<_> = (40..130).map(pair).collect();
        sort_dedup(&mut a);
        sort_dedup(&mut b);
        let mut want = [a.clone(), b.clone()].concat();
        sort_dedup(&mut want);
        assert!(
            want.len() < a.len() + b.len(),
            "no repeats across the lists"
        );
        assert_eq!(merge_sorted(a.clone(), b.clone()), want);
        assert_eq!(merge_sorted(b, a), want);
        assert_eq!(
            merge_sorted(Vec::<(PolicyId, PolicyId)>::new(), Vec::new()),
            vec![]
        );
    }
}
