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

use super::{OnlinePlanner, Slot, UpdateReport};
use crate::cost::Node;
use rayon::prelude::*;
use std::collections::BTreeSet;
use stride_core::instantiate::{choose_goal, ChoiceWork, GoalChoice};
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

fn point_box(z: Apex) -> Box3 {
    Box3 {
        y: Interval::new(z.y, z.y),
        z: Interval::new(z.z, z.z),
        ydot: Interval::new(z.ydot, z.ydot),
    }
}

impl OnlinePlanner {
    pub(super) fn apply_changes(&mut self, changed: &[(f64, f64)], report: &mut UpdateReport) {
        let l = self.config.plan.half_length;
        let w = 2.0 * l;
        let cap = self.config.plan.edge_distance_cap.unwrap_or(f64::INFINITY);
        // 1. Segment slots whose existence, height or capped d_e may have changed.
        let mut ks: BTreeSet<i64> = BTreeSet::new();
        for &(a, b) in changed {
            let (lo, hi) = if cap.is_finite() {
                (a - cap - w, b + cap + w)
            } else {
                (f64::NEG_INFINITY, f64::INFINITY)
            };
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
                        .map(|s| s.index),
                );
            }
        }
        let mut fresh_situated: Vec<SituatedId> = Vec::new();
        let mut edge_changed: Vec<i64> = Vec::new();
        for k in ks {
            let fresh = self.terrain.as_ref().and_then(|t| {
                t.segments_in(l, k as f64 * w, (k + 1) as f64 * w)
                    .into_iter()
                    .find(|s| s.index == k)
                    .map(|s| self.config.plan.capped(s))
            });
            let old = self.slots.get(&k).map(|s| s.segment);
            match (old, fresh) {
                (None, None) => {}
                (Some(o), Some(n)) if o.height == n.height && o.center == n.center => {
                    if o.edge_distance != n.edge_distance {
                        edge_changed.push(k);
                        let slot = self.slots.get_mut(&k).expect("slot exists");
                        slot.segment = n;
                    }
                }
                (o, n) => {
                    if o.is_some() {
                        let slot = self.slots.remove(&k).expect("slot exists");
                        for s in slot.situated {
                            self.remove_situated(s, report);
                        }
                    }
                    if let Some(seg) = n {
                        fresh_situated.extend(self.add_slot(seg, report));
                    }
                }
            }
        }
        // d_e changed in place: safety of every instance of the slot's policies.
        for k in edge_changed {
            let slot = &self.slots[&k];
            let seg = slot.segment;
            for &s in &slot.situated.clone() {
                self.situated[s].segment = seg;
                let ids: Vec<PolicyId> = self.graph.instances_of(s).collect();
                let w = self.config.plan.weights;
                for a in ids {
                    let inst = &mut self.instantiated[a];
                    inst.safety = safety(&w, seg.edge_distance, inst.goal_margin);
                }
                self.dirty.insert(s, ());
            }
        }
        let is_fresh = |s: SituatedId, fresh: &[SituatedId]| fresh.binary_search(&s).is_ok();
        fresh_situated.sort();

        // 2. Pairs: every pair with a new policy, and surviving pairs whose choice
        // read changed ground.
        let mut pairs: Vec<(SituatedId, SituatedId)> = Vec::new();
        for &i in &fresh_situated {
            let gb = self.situated[i].goal_box;
            self.domains
                .for_each_intersecting(&gb, |j, _| pairs.push((i, j)));
        }
        for &j in &fresh_situated {
            let db = self.situated[j].domain_box;
            self.goal_boxes.for_each_intersecting(&db, |i, _| {
                if !is_fresh(i, &fresh_situated) {
                    pairs.push((i, j));
                }
            });
        }
        for &(a, b) in changed {
            let band = y_band(a - self.reach.pair, b + self.reach.pair);
            self.domains.for_each_intersecting(&band, |i, _| {
                if is_fresh(i, &fresh_situated) {
                    return;
                }
                if let Some(reads) = self.pair_reads.get(i) {
                    for &(j, lo, hi) in reads {
                        if self.situated.contains_key(j)
                            && !is_fresh(j, &fresh_situated)
                            && lo <= b
                            && a <= hi
                        {
                            pairs.push((i, j));
                        }
                    }
                }
            });
        }
        pairs.sort();
        pairs.dedup();
        // The choices are independent: computed in parallel, applied in order.
        let t = std::time::Instant::now();
        let choices = self.choose_all(&pairs);
        report.choose_seconds += t.elapsed().as_secs_f64();
        report.pairs_evaluated += pairs.len();
        let mut fresh_instances: Vec<PolicyId> = Vec::new();
        for ((i, j), (choice, read)) in pairs.into_iter().zip(choices) {
            self.apply_choice(i, j, choice, read, &mut fresh_instances, report);
        }

        let t = std::time::Instant::now();
        // 3. Prepares facts: of every new instance; into every new domain; and
        // those whose fall reads changed ground.
        let facts = self.facts_of_all(&fresh_instances);
        for (&a, ss) in fresh_instances.iter().zip(facts) {
            for s in ss {
                self.graph.add_prepares(a, s);
            }
            self.touched.push(Node::Instance(a));
        }
        fresh_instances.sort();
        for &s in &fresh_situated {
            let db = self.situated[s].domain_box;
            let mut aa = Vec::new();
            self.goal_points
                .for_each_intersecting(&db, |a, _| aa.push(a));
            for a in aa {
                if fresh_instances.binary_search(&a).is_err() {
                    self.set_fact(a, s);
                }
            }
        }
        if self.config.plan.collision.is_some() {
            let fact_reach = self.reach.dom_hi.max(-self.reach.dom_lo) + l;
            for &(a, b) in changed {
                let band = y_band(a - fact_reach, b + fact_reach);
                let mut aa = Vec::new();
                self.goal_points
                    .for_each_intersecting(&band, |x, _| aa.push(x));
                for x in aa {
                    if fresh_instances.binary_search(&x).is_ok() {
                        continue;
                    }
                    let goal = self.instantiated[x].goal;
                    let mut ss = Vec::new();
                    self.domains.for_each_containing(goal, |s, _| ss.push(s));
                    for s in ss {
                        if is_fresh(s, &fresh_situated) {
                            continue;
                        }
                        let seg = self.situated[s].segment;
                        let (lo, hi) = (goal.y.min(seg.left()), goal.y.max(seg.right()));
                        if lo <= b && a <= hi {
                            self.set_fact(x, s);
                        }
                    }
                }
            }
        }

        report.facts_seconds += t.elapsed().as_secs_f64();
        // 4. Goal policies: new policies, and the few whose goal region holds the
        // goal (their ascent may read changed ground).
        let mut gs = Vec::new();
        self.goal_boxes
            .for_each_containing(self.goal, |s, _| gs.push(s));
        gs.extend(fresh_situated.iter().copied());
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
            let id = self.situated.insert(s);
            self.domains.insert(id, s.domain_box);
            self.goal_boxes.insert(id, s.goal_box);
            self.graph.add_situated(id);
            self.touched.push(Node::Situated(id));
            ids.push(id);
        }
        report.situated_added += ids.len();
        self.slots.insert(
            seg.index,
            Slot {
                segment: seg,
                situated: ids.clone(),
            },
        );
        ids
    }

    /// Removes situated policy `s`, its instances and the instances aimed at it.
    pub(super) fn remove_situated(&mut self, s: SituatedId, report: &mut UpdateReport) {
        let Some(sp) = self.situated.get(s).copied() else {
            return;
        };
        let mut doomed: Vec<PolicyId> = self.graph.instances_of(s).collect();
        doomed.extend(self.targeted_by.remove(s).unwrap_or_default());
        let preparers: Vec<PolicyId> = self.graph.preparers_of(s).collect();
        for a in doomed {
            self.remove_instance(a, report);
        }
        self.graph.remove_situated(s);
        self.domains.remove(s, &sp.domain_box);
        self.goal_boxes.remove(s, &sp.goal_box);
        self.pair_reads.remove(s);
        self.goal_instance.remove(s);
        self.frontier.remove(s);
        if let Some((k, _)) = self.first_instance.remove(s) {
            self.deployed.remove(&k);
        }
        self.costs.remove(Node::Situated(s));
        self.situated.remove(s);
        self.dirty.remove(s);
        for a in preparers {
            if self.instantiated.contains_key(a) {
                self.touched.push(Node::Instance(a));
            }
        }
        report.situated_removed += 1;
    }

    fn remove_instance(&mut self, a: PolicyId, report: &mut UpdateReport) {
        let Some(inst) = self.instantiated.remove(a) else {
            return;
        };
        self.graph.remove_instantiated(a);
        self.goal_points.remove(a, &point_box(inst.goal));
        match inst.target {
            Some(j) => {
                self.pair_instance.remove(&(inst.situated, j));
                if let Some(v) = self.targeted_by.get_mut(j) {
                    v.retain(|&x| x != a);
                }
            }
            None => {
                self.goal_instance.remove(inst.situated);
            }
        }
        self.costs.remove(Node::Instance(a));
        if self.situated.contains_key(inst.situated) {
            self.touched.push(Node::Situated(inst.situated));
            self.dirty.insert(inst.situated, ());
        }
        report.instances_removed += 1;
    }

    fn add_instance(&mut self, inst: InstantiatedPolicy, report: &mut UpdateReport) -> PolicyId {
        let a = self.instantiated.insert(inst);
        self.graph.add_instantiated(a, inst.situated);
        self.goal_points.insert(a, point_box(inst.goal));
        match inst.target {
            Some(j) => {
                self.pair_instance.insert((inst.situated, j), a);
                match self.targeted_by.get_mut(j) {
                    Some(v) => v.push(a),
                    None => {
                        self.targeted_by.insert(j, vec![a]);
                    }
                }
            }
            None => {
                self.goal_instance.insert(inst.situated, a);
            }
        }
        self.touched.push(Node::Instance(a));
        self.touched.push(Node::Situated(inst.situated));
        self.dirty.insert(inst.situated, ());
        report.instances_added += 1;
        a
    }

    /// The intermediate goal (31) of every pair, as the static planner chooses it,
    /// with the interval of ground each choice read.
    fn choose_all(
        &self,
        pairs: &[(SituatedId, SituatedId)],
    ) -> Vec<(Option<GoalChoice>, (f64, f64))> {
        let Some(terrain) = self.terrain.as_deref() else {
            return vec![(None, (f64::INFINITY, f64::NEG_INFINITY)); pairs.len()];
        };
        let (situated, regions) = (&self.situated, &self.regions);
        let (geometry, min_margin) = (self.geometry.as_ref(), self.config.plan.min_goal_margin);
        let one = |&(i, j): &(SituatedId, SituatedId)| {
            let (si, sj) = (&situated[i], &situated[j]);
            let (ri, rj) = (&regions[si.template], &regions[sj.template]);
            let mut wk = ChoiceWork::default();
            let c = choose_goal(ri, si, rj, sj, terrain, geometry, &mut wk)
                .filter(|c| c.margin >= min_margin);
            (c, wk.read)
        };
        if pairs.len() < PARALLEL_PAIRS {
            pairs.iter().map(one).collect()
        } else {
            pairs.par_iter().with_min_len(64).map(one).collect()
        }
    }

    /// Replaces the instance of pair `(i, j)` if its choice changed.
    fn apply_choice(
        &mut self,
        i: SituatedId,
        j: SituatedId,
        choice: Option<GoalChoice>,
        read: (f64, f64),
        fresh: &mut Vec<PolicyId>,
        report: &mut UpdateReport,
    ) {
        let si = self.situated[i];
        // Remember where it read, for later changes.
        let reads = match self.pair_reads.get_mut(i) {
            Some(v) => v,
            None => {
                self.pair_reads.insert(i, Vec::new());
                &mut self.pair_reads[i]
            }
        };
        reads.retain(|&(x, _, _)| x != j);
        if read.0 <= read.1 {
            reads.push((j, read.0, read.1));
        }
        let old = self.pair_instance.get(&(i, j)).copied();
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
                    safety: safety(&w, si.segment.edge_distance, c.margin),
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
        let r = &self.regions[sp.template];
        r.domain_contains(sp.to_local(inst.goal))
            && match (&self.geometry, &self.terrain) {
                (Some(_), Some(t)) => sp.descent_is_clear(&self.config.plan.params, t, inst.goal),
                (Some(_), None) => false,
                (None, _) => true,
            }
    }

    /// The domains holding the goal of each of `instances`, in parallel.
    fn facts_of_all(&self, instances: &[PolicyId]) -> Vec<Vec<SituatedId>> {
        let one = |&a: &PolicyId| {
            let mut ss = Vec::new();
            self.domains
                .for_each_containing(self.instantiated[a].goal, |s, _| {
                    if self.fact_holds(a, s) {
                        ss.push(s);
                    }
                });
            ss
        };
        if instances.len() < PARALLEL_PAIRS / 4 {
            instances.iter().map(one).collect()
        } else {
            instances.par_iter().with_min_len(16).map(one).collect()
        }
    }

    /// Sets or withdraws the fact `goal(a) ∈ D(s)` (Def. 2) from the exact domain
    /// test and, with collision pruning, a fall from the goal that lands on `s`.
    fn set_fact(&mut self, a: PolicyId, s: SituatedId) {
        let holds = self.fact_holds(a, s);
        if holds != self.graph.prepares(a, s) {
            if holds {
                self.graph.add_prepares(a, s);
            } else {
                self.graph.remove_prepares(a, s);
            }
            self.touched.push(Node::Instance(a));
        }
    }

    /// Adds or removes the goal policy of `s` (its goal region holds the goal and,
    /// with collision pruning, its ascent to it is clear).
    pub(super) fn check_goal_policy(&mut self, s: SituatedId, report: &mut UpdateReport) {
        let sp = self.situated[s];
        let r = &self.regions[sp.template];
        let goal = self.goal;
        let holds = sp.goal_contains(r, goal)
            && match (&self.geometry, &self.terrain) {
                (Some(_), Some(t)) => sp.ascent_is_clear(&self.config.plan.params, t, goal),
                (Some(_), None) => false,
                (None, _) => true,
            };
        let old = self.goal_instance.get(s).copied();
        if let Some(a) = old {
            if holds && self.instantiated[a].goal == goal {
                return;
            }
            self.remove_instance(a, report);
        }
        if holds {
            let w = self.config.plan.weights;
            self.add_instance(
                InstantiatedPolicy {
                    situated: s,
                    goal,
                    target: None,
                    goal_margin: 0.0,
                    safety: safety(&w, sp.segment.edge_distance, 0.0),
                },
                report,
            );
        }
    }
}
