//! The cost graph the repair runs on, the deployment keys, and the frontier's
//! provisional goals.

use super::OnlinePlanner;
use crate::cost::{Chain, Costs, Node};
use slotmap::{SecondaryMap, SlotMap};
use std::cmp::Reverse;
use stride_core::policy::{InstantiatedPolicy, PolicyId, SituatedId, SituatedPolicy};
use stride_core::prepares::PreparesGraph;

/// The order of the deployment: fewest strides to the goal, then the safest (34),
/// then content, so it never depends on id allocation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct DeployKey {
    cost: u64,
    safety: Reverse<i64>,
    tie: (i64, usize, i64, usize),
}

impl DeployKey {
    /// The cost-to-goal, strides.
    pub fn cost(&self) -> f64 {
        f64::from_bits(self.cost)
    }
}

/// A total order on `f64` as `i64`.
fn ordered(x: f64) -> i64 {
    let b = x.to_bits() as i64;
    b ^ ((((b >> 63) as u64) >> 1) as i64)
}

struct View<'a> {
    graph: &'a PreparesGraph,
    instantiated: &'a SlotMap<PolicyId, InstantiatedPolicy>,
    frontier: &'a SecondaryMap<SituatedId, f64>,
}

impl Chain for View<'_> {
    fn lookahead(&self, n: Node, g: &Costs) -> (f64, u32) {
        // The minimum and how many attain it.
        let min_count = |acc: (f64, u32), c: f64| {
            if c < acc.0 {
                (c, 1)
            } else if c == acc.0 && c.is_finite() {
                (acc.0, acc.1 + 1)
            } else {
                acc
            }
        };
        match n {
            Node::Instance(a) => match self.instantiated.get(a) {
                Some(i) if i.target.is_none() => (0.0, 1),
                Some(_) => {
                    let (m, k) = self
                        .graph
                        .prepared_by(a)
                        .map(|s| g.g(Node::Situated(s)))
                        .fold((f64::INFINITY, 0), min_count);
                    (1.0 + m, k)
                }
                None => (f64::INFINITY, 0),
            },
            Node::Situated(s) => {
                let h = self.frontier.get(s).copied().unwrap_or(f64::INFINITY);
                self.graph
                    .instances_of(s)
                    .map(|b| g.g(Node::Instance(b)))
                    .fold(min_count((f64::INFINITY, 0), h), min_count)
            }
        }
    }

    fn weight(&self, p: Node, _n: Node) -> f64 {
        match p {
            // An instance's lookahead is one stride more than the domain's cost…
            Node::Instance(_) => 1.0,
            // …a situated policy's, its cheapest instance's.
            Node::Situated(_) => 0.0,
        }
    }

    fn predecessors(&self, n: Node, out: &mut Vec<Node>) {
        match n {
            Node::Situated(s) => out.extend(self.graph.preparers_of(s).map(Node::Instance)),
            Node::Instance(a) => {
                if let Some(i) = self.instantiated.get(a) {
                    out.push(Node::Situated(i.situated));
                }
            }
        }
    }
}

impl OnlinePlanner {
    /// Touches every node queued by the change, repairs the costs, and re-deploys
    /// the situated policies whose instances changed cost. Returns the nodes settled.
    pub(super) fn repair_costs(&mut self) -> usize {
        let mut touched = std::mem::take(&mut self.touched);
        // A situated policy is touched once per instance added or removed.
        touched.sort_unstable();
        touched.dedup();
        let view = View {
            graph: &self.graph,
            instantiated: &self.instantiated,
            frontier: &self.frontier,
        };
        for n in touched {
            let alive = match n {
                Node::Situated(s) => self.situated.contains_key(s),
                Node::Instance(a) => self.instantiated.contains_key(a),
            };
            if alive {
                self.costs.touch(&view, n);
            }
        }
        let mut starts = Vec::new();
        if let (Some(z), true) = (self.robot, self.focus) {
            // The domains the controller would select from (exact test, and the
            // fall reaches the segment), as a virtual start: LPA* settles them.
            self.domains.for_each_containing(z, |s, _| {
                let sp = &self.situated[s];
                let r = &self.regions[sp.template];
                let holds = match &self.terrain {
                    Some(t) if self.geometry.is_some() => sp.domain_contains_on(r, t, z),
                    _ => sp.domain_contains(r, z),
                };
                if holds {
                    starts.push(Node::Situated(s));
                }
            });
        }
        let starts = (!starts.is_empty()).then_some(&starts[..]);
        let mut changed = Vec::new();
        let settled = self.costs.repair(&view, starts, |n| {
            if let Node::Instance(a) = n {
                changed.push(a);
            }
        });

        // Policies whose instances were added, removed or changed safety are
        // re-deployed in full; for an instance whose cost alone changed, comparing
        // it with the deployed first instance suffices, unless it was that one and
        // got worse.
        for a in changed {
            let Some(s) = self.instantiated.get(a).map(|i| i.situated) else {
                continue;
            };
            if self.dirty.contains_key(s) {
                continue;
            }
            let k = self
                .costs
                .g(Node::Instance(a))
                .is_finite()
                .then(|| self.key(a));
            match (self.first_instance.get(s).copied(), k) {
                (Some((fk, b)), Some(k)) if b == a && k <= fk => self.deploy_first(s, Some((k, a))),
                (Some((_, b)), _) if b == a => {
                    self.dirty.insert(s, ());
                }
                (first, Some(k)) if first.is_none_or(|(fk, _)| k < fk) => {
                    self.deploy_first(s, Some((k, a)))
                }
                _ => {}
            }
        }
        let dirty: Vec<SituatedId> = self.dirty.keys().collect();
        self.dirty.clear();
        for s in dirty {
            self.redeploy(s);
        }
        settled
    }

    fn key(&self, a: PolicyId) -> DeployKey {
        let i = &self.instantiated[a];
        let s = &self.situated[i.situated];
        let (ts, tt) = i
            .target
            .and_then(|t| self.situated.get(t))
            .map(|t| (t.segment.index, t.template))
            .unwrap_or((i64::MIN, usize::MAX));
        DeployKey {
            cost: self.costs.g(Node::Instance(a)).to_bits(),
            safety: Reverse(ordered(i.safety)),
            tie: (s.segment.index, s.template, ts, tt),
        }
    }

    /// Re-selects the first instance of `s` (the lowest key of finite cost).
    fn redeploy(&mut self, s: SituatedId) {
        if !self.situated.contains_key(s) {
            return;
        }
        let best = self
            .graph
            .instances_of(s)
            .filter(|&a| self.costs.g(Node::Instance(a)).is_finite())
            .map(|a| (self.key(a), a))
            .min();
        self.deploy_first(s, best);
    }

    /// Makes `best` the deployed first instance of `s` (none: `s` is not deployed).
    fn deploy_first(&mut self, s: SituatedId, best: Option<(DeployKey, PolicyId)>) {
        let old = self.first_instance.get(s).copied();
        if old == best {
            return;
        }
        if let Some((k, _)) = old {
            self.deployed.remove(&k);
        }
        match best {
            Some((k, a)) => {
                self.deployed.insert(k, a);
                self.first_instance.insert(s, (k, a));
            }
            None => {
                self.first_instance.remove(s);
            }
        }
    }

    /// The provisional cost-to-go of `s` if it is at the frontier: its segment lies
    /// within [`super::OnlineConfig::frontier_depth`] of the last sensed ground on
    /// the goal's side, and its goal box reaches a domain of a segment
    /// beyond that edge. Admissible: a stride advances at most `reach.stride`, and
    /// at least one stride onto unsensed ground is needed.
    fn provisional_cost(&self, s: &SituatedPolicy) -> Option<f64> {
        if !self.config.provisional_goals {
            return None;
        }
        let (lo, hi) = self.known.span()?;
        let l = self.config.plan.half_length;
        let r = &self.reach;
        let c = s.segment.center;
        let y = self.goal.y;
        let depth = self.config.frontier_depth;
        // Depth is counted from the last foothold (segment) sensed: behind a sensed
        // hole the frontier stays on the last ground before it.
        let g_lo = self.slots.values().next().map_or(lo, |s| s.segment.left());
        let g_hi = self
            .slots
            .values()
            .next_back()
            .map_or(hi, |s| s.segment.right());
        // At least one stride onto ground beyond the edge, then the fewest strides
        // from there; and no fewer than the fewest from `s` itself.
        let lb = |d: f64| (d / r.stride).ceil().max(0.0);
        if y > hi && c >= g_hi.min(hi) - depth && s.goal_box.y.hi > hi + l + r.dom_lo {
            Some((1.0 + lb(y - (hi + l) - r.dom_hi)).max(lb(y - (c + r.dom_hi)).max(1.0)))
        } else if y < lo && c <= g_lo.max(lo) + depth && s.goal_box.y.lo < lo - l + r.dom_hi {
            Some((1.0 + lb((lo - l) + r.dom_lo - y)).max(lb((c + r.dom_lo) - y).max(1.0)))
        } else {
            None
        }
    }

    fn set_frontier(&mut self, s: SituatedId) {
        let h = self.provisional_cost(&self.situated[s]);
        if self.frontier.get(s).copied() != h {
            match h {
                Some(h) => self.frontier.insert(s, h),
                None => self.frontier.remove(s),
            };
            self.touched.push(Node::Situated(s));
        }
    }

    /// Re-evaluates the frontier near the ends of the known span that moved.
    pub(super) fn refresh_frontier(&mut self, before: Option<(f64, f64)>) {
        let after = self.known.span();
        let (Some(b), Some(a)) = (before, after) else {
            self.refresh_frontier_all();
            return;
        };
        let r = self.reach;
        let l = self.config.plan.half_length;
        let mut ss = Vec::new();
        let right = (
            b.1.min(a.1) + l + r.dom_lo - r.goal_hi - 0.1,
            b.1.max(a.1) + 1.0,
        );
        let left = (
            b.0.min(a.0) - 1.0,
            b.0.max(a.0) - l + r.dom_hi - r.goal_lo + 0.1,
        );
        for (lo, hi) in [right, left] {
            if lo <= hi {
                self.domains
                    .for_each_intersecting(&super::situate::y_band(lo, hi), |s, _| ss.push(s));
            }
        }
        // Policies that were frontier but are far from the new ends (a large jump).
        ss.extend(self.frontier.keys());
        ss.sort();
        ss.dedup();
        for s in ss {
            self.set_frontier(s);
        }
    }

    /// Re-evaluates every policy's frontier status (after a goal change).
    pub(super) fn refresh_frontier_all(&mut self) {
        let all: Vec<SituatedId> = self.situated.keys().collect();
        for s in all {
            self.set_frontier(s);
        }
    }
}
