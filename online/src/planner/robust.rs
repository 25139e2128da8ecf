//! Robust costs online: the static planner's robust criterion
//! ([`stride_core::robust`]) as a cost, so the rolling-horizon deployment holds up
//! under wind, sensor and map errors.
//!
//! # The robust cost
//! For an instance `a` whose goal's δ-box ([`PlanConfig::disturbance`]) lies in the
//! union of the domains of its *cells* (exact-conservative,
//! [`CoverageMap::cells_of`]) and whose stride clears every edge it passes when
//! its arrival is off by δ ([`CoverageMap::stride_is_robust`]),
//! `R(a) = 1 + max { R(t) : t a cell of a }`; otherwise the same plus
//! [`OPEN_PENALTY`]; for a goal policy 0; ∞ if it has no cells (or one behind the
//! robot's window). A situated policy's `R(s)` is the least over its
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

use super::par::par_map;
use super::situate::y_band;
use super::viable::HOLD;
use super::OnlinePlanner;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use stride_core::index::FastMap;
use stride_core::policy::{PolicyId, SituatedId};
use stride_core::robust::{CoverageMap, SlotLookup};

/// What a stride whose δ-box is not wholly in its cells' domains (or whose flight
/// does not clear the edges under δ) adds to the robust cost: a robust way up to
/// this many strides longer is preferred, and an open one still ranks by where its
/// arrivals can land.
pub const OPEN_PENALTY: f64 = 20.0;

impl OnlinePlanner {
    /// How far from a goal the terrain and domains its cells read can lie, m.
    pub(super) fn cell_reach(&self) -> f64 {
        let r = &self.reach;
        r.dom_hi.max(-r.dom_lo)
            + 2.0 * self.config.plan.half_length
            + self.config.plan.disturbance.y
    }

    /// Marks the cells of goals within reach of `[a, b]` for recomputation.
    pub(super) fn cells_stale_around(&mut self, a: f64, b: f64) {
        if self.config.robust {
            let d = self.cell_reach();
            self.cells_stale.push((a - d, b + d));
        }
    }

    /// Recomputes the cached cells of new instances and of those near a change.
    fn refresh_cells(&mut self) {
        let bands = std::mem::take(&mut self.cells_stale);
        let mut ids = std::mem::take(&mut self.cells_fresh);
        for (lo, hi) in bands {
            self.goal_points
                .for_each_intersecting(&y_band(lo, hi), |a, _| ids.push(a));
        }
        ids.retain(|a| {
            self.instantiated
                .get(*a)
                .is_some_and(|i| i.target.is_some())
        });
        ids.sort_unstable();
        ids.dedup();
        let Some(terrain) = self.terrain.clone() else {
            return;
        };
        let slots = &self.slots;
        let lookup = |k: i64, t: usize| slots.get(&k).and_then(|s| s.situated.get(t)).copied();
        let lookup: SlotLookup = &lookup;
        let map = CoverageMap::with_lookup(&terrain, &self.regions, lookup);
        let delta = self.config.plan.disturbance;
        let fresh = par_map(&ids, 256, 64, |&a| {
            // As the static robust order reads it.
            map.instance_cells(&self.situated, &self.instantiated[a], &delta)
        });
        for (a, c) in ids.into_iter().zip(fresh) {
            self.inst_cells.insert(a, c);
        }
    }

    /// The situated policies the robust costs are solved over: those ahead of the
    /// robot (towards the goal), less what it keeps behind; all without a robot.
    fn robust_window(&self) -> Vec<SituatedId> {
        let w = 2.0 * self.config.plan.half_length;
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

    /// Solves `R` over the window (module docs) into `self.inst_robust`.
    fn solve_robust(&mut self, members: &[SituatedId]) {
        // Hash maps, not secondary maps: these are sized by the window, and a
        // secondary map by the largest key ever allocated.
        let inside: FastMap<SituatedId, ()> = members.iter().map(|&s| (s, ())).collect();
        let mut pending: FastMap<PolicyId, u32> = FastMap::default();
        let mut by_cell: FastMap<SituatedId, Vec<PolicyId>> = FastMap::default();
        let mut heap: BinaryHeap<Reverse<(u64, SituatedId)>> = BinaryHeap::new();
        let mut best: FastMap<SituatedId, f64> = FastMap::default();
        let offer = |best: &mut FastMap<SituatedId, f64>,
                     heap: &mut BinaryHeap<Reverse<(u64, SituatedId)>>,
                     s: SituatedId,
                     r: f64| {
            if best.get(&s).is_none_or(|&b| r < b) {
                best.insert(s, r);
                heap.push(Reverse((r.to_bits(), s)));
            }
        };
        let near_edge = self.edge_band();
        for &s in members {
            if self.goal_instance.contains_key(s) {
                offer(&mut best, &mut heap, s, 0.0);
            }
            // At the sensed edge a δ-box reaches ground not sensed yet, whose domains
            // are unknown: there the nominal cost stands in for the robust one, as
            // the frontier's estimate stands in for the goal.
            let c = self.costs.g(s);
            if c < HOLD && near_edge(self.situated[s].segment.center) {
                offer(&mut best, &mut heap, s, c);
            }
            // Holds are safe, not progress: a robust way to a hold must not outrank
            // a way to the goal or the frontier.
            if let Some(&h) = self.frontier.get(s).filter(|&&h| h < HOLD) {
                offer(&mut best, &mut heap, s, h);
            }
            self.graph.for_each_instance(s, |a| {
                let Some(c) = self.inst_cells.get(a) else {
                    return;
                };
                if c.cells.is_empty() || !c.cells.iter().all(|t| inside.contains_key(t)) {
                    return;
                }
                pending.insert(a, c.cells.len() as u32);
                for &t in &c.cells {
                    by_cell.entry(t).or_default().push(a);
                }
            });
        }
        self.inst_robust.clear();
        let mut done: FastMap<SituatedId, ()> = FastMap::default();
        while let Some(Reverse((bits, t))) = heap.pop() {
            if done.insert(t, ()).is_some() {
                continue;
            }
            let r = f64::from_bits(bits);
            for &a in by_cell.get(&t).map_or(&[][..], |v| &v[..]) {
                let n = pending.get_mut(&a).expect("counted");
                *n -= 1;
                if *n == 0 {
                    // Cells settle in increasing R: the last is the largest. A box
                    // not wholly in the cells pays the open penalty.
                    let open = if self.inst_cells[a].closed() {
                        0.0
                    } else {
                        OPEN_PENALTY
                    };
                    self.inst_robust.insert(a, 1.0 + r + open);
                    offer(
                        &mut best,
                        &mut heap,
                        self.instantiated[a].situated,
                        1.0 + r + open,
                    );
                }
            }
        }
    }

    /// Whether a segment centre lies within [`super::OnlineConfig::frontier_depth`]
    /// plus `δy` and a slot of a sensed edge on the side of an open goal window.
    fn edge_band(&self) -> impl Fn(f64) -> bool {
        let (open_lo, open_hi) = self.goal_window();
        let span = self.known.span();
        let d = self.config.frontier_depth
            + self.config.plan.disturbance.y
            + 2.0 * self.config.plan.half_length;
        move |c: f64| match span {
            Some((lo, hi)) => (open_hi && c >= hi - d) || (open_lo && c <= lo + d),
            None => false,
        }
    }

    /// Refreshes cells, solves `R` over the window and re-deploys the window's
    /// policies by the robust key. Off ([`super::OnlineConfig::robust`]): nothing.
    pub(super) fn refresh_robust(&mut self) {
        if !self.config.robust {
            return;
        }
        self.refresh_cells();
        let members = self.robust_window();
        let old: Vec<PolicyId> = self.inst_robust.keys().copied().collect();
        self.solve_robust(&members);
        let mut touched: Vec<SituatedId> = Vec::new();
        // Every instance solved now, and those solved before that are not any more
        // (each once).
        let mut again: Vec<PolicyId> = self.inst_robust.keys().copied().collect();
        again.extend(
            old.into_iter()
                .filter(|a| !self.inst_robust.contains_key(a)),
        );
        for a in again {
            if let Some(k) = self.inst_key.get(a).copied() {
                let fresh = self.fresh_key(a, k.cost());
                if fresh != k {
                    self.inst_key.insert(a, fresh);
                    touched.push(self.instantiated[a].situated);
                }
            }
        }
        touched.sort_unstable();
        touched.dedup();
        for s in touched {
            let b = self.first_of(s);
            self.deploy_first(s, b);
        }
    }

    /// The robust cost of instance `a`: 0 for a goal policy, ∞ when not solved.
    pub(super) fn robust_cost(&self, a: PolicyId) -> f64 {
        match self.instantiated.get(a) {
            Some(i) if i.target.is_none() => 0.0,
            _ => self.inst_robust.get(&a).copied().unwrap_or(f64::INFINITY),
        }
    }
}
