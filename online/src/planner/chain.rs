//! The cost graph the repair runs on, the deployment keys, and the frontier's
//! provisional goals.

use super::deploy::{Deployment, Keys};
use super::par::par_map;
use super::robust::{number_window, CellsJob, RobustTable};
use super::rows::RowsDraft;
use super::viable::HOLD;
use super::Touched;
use super::{FrontierMode, OnlinePlanner};
use crate::cost::{Chain, Costs, Node};
use slotmap::{SecondaryMap, SlotMap};
use std::cmp::Reverse;
use stride_core::policy::{InstantiatedPolicy, PolicyId, SituatedId, SituatedPolicy};
use stride_core::prepares::PreparesGraph;

/// The order of the deployment: the robust cost (`planner::robust`), then fewest
/// strides to the goal, then the safest (34), then content, so it never depends on
/// id allocation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct DeployKey {
    robust: u64,
    cost: u64,
    safety: Reverse<i64>,
    tie: (i64, usize, i64, usize),
}

impl DeployKey {
    /// The same key with the robust cost `r` ([`super::robust`]).
    pub(super) fn with_robust(self, r: f64) -> Self {
        DeployKey {
            robust: r.to_bits(),
            ..self
        }
    }

    /// The cost-to-goal, strides.
    pub fn cost(&self) -> f64 {
        f64::from_bits(self.cost)
    }

    /// The robust cost (`planner::robust`; ∞: not robust).
    pub fn robust(&self) -> f64 {
        f64::from_bits(self.robust)
    }
}

/// A total order on `f64` as `i64`.
fn ordered(x: f64) -> i64 {
    let b = x.to_bits() as i64;
    b ^ ((((b >> 63) as u64) >> 1) as i64)
}

/// The cost graph over situated policies. An instance's cost is fixed by those of
/// the domains its goal lies in, `c(a) = 1 + min c(t)` (0 for a goal policy), so the
/// repair queues situated policies only, `c(s) = min(h(s), min_a c(a))`, and reads
/// instance costs through [`View::instance_rhs`]: about 26 instances share each
/// situated policy, and settling them one by one was most of the repair.
struct View<'a> {
    graph: &'a PreparesGraph,
    instantiated: &'a SlotMap<PolicyId, InstantiatedPolicy>,
    frontier: &'a SecondaryMap<SituatedId, f64>,
}

/// Folds `(cost, how many attain it)` into a running (minimum, how many attain it).
fn min_count(acc: (f64, u32), (c, k): (f64, u32)) -> (f64, u32) {
    if c < acc.0 {
        (c, k)
    } else if c == acc.0 && c.is_finite() {
        (acc.0, acc.1 + k)
    } else {
        acc
    }
}

impl View<'_> {
    /// `c(a)` from the situated costs `g`, with how many prepared domains attain it.
    fn instance_rhs(&self, a: PolicyId, g: &Costs) -> (f64, u32) {
        // A goal policy prepares nothing: only an instance without domains needs
        // its own record read.
        let mut acc = (f64::INFINITY, 0);
        let mut any = false;
        self.graph.for_each_prepared(a, |s| {
            any = true;
            acc = min_count(acc, (g.g(s), 1));
        });
        if any {
            return (1.0 + acc.0, acc.1);
        }
        match self.instantiated.get(a) {
            Some(i) if i.target.is_none() => (0.0, 1),
            _ => (f64::INFINITY, 0),
        }
    }
}

impl Chain for View<'_> {
    fn lookahead(&self, s: Node, g: &Costs) -> (f64, u32) {
        let h = self.frontier.get(s).copied().unwrap_or(f64::INFINITY);
        // Support counts (instance, domain) pairs, as predecessors list them.
        let mut acc = min_count((f64::INFINITY, 0), (h, 1));
        self.graph
            .for_each_instance(s, |b| acc = min_count(acc, self.instance_rhs(b, g)));
        acc
    }

    fn predecessors(&self, t: Node, out: &mut Vec<Node>) {
        // Once per (instance, domain) fact, as the support counts them.
        self.graph.for_each_preparer(t, |a| {
            if let Some(i) = self.instantiated.get(a) {
                out.push(i.situated);
            }
        });
    }
}

/// Below this many items the repair's maps run on the calling thread; tasks take
/// at least a quarter of it.
const PARALLEL_ITEMS: usize = 512;

/// [`par_map`] with the repair's thresholds (the re-deployment's too).
pub(super) fn map_all<I: Sync, T: Send>(items: &[I], f: impl Fn(&I) -> T + Sync) -> Vec<T> {
    par_map(items, PARALLEL_ITEMS, PARALLEL_ITEMS / 4, f)
}

/// Instances whose cost a repair rewrote, each with its situated policy (`None`:
/// it left): what [`super::deploy::Deployment::redeploy_changed`] re-deploys.
pub(super) type Recosted = Vec<(PolicyId, Option<SituatedId>)>;

/// The instances whose goal lies in a domain whose cost changed, and those whose
/// facts changed: their costs, kept in `inst_key` for the deployment keys.
/// Returns them with their situated policies (read beside their domains).
fn recost_instances(
    view: &View,
    costs: &Costs,
    inst_key: &mut SecondaryMap<PolicyId, DeployKey>,
    fresh_costs: Vec<PolicyId>,
    mut changed_domains: Vec<SituatedId>,
) -> Recosted {
    changed_domains.sort_unstable();
    changed_domains.dedup();
    let mut changed = fresh_costs;
    for &t in &changed_domains {
        view.graph.for_each_preparer(t, |a| changed.push(a));
    }
    // (Repeats are cheaper to recompute than to sort away.)
    let cs = map_all(&changed, |&a| {
        (view.instance_rhs(a, costs).0, view.graph.owner(a))
    });
    changed
        .into_iter()
        .zip(cs)
        .map(|(a, (c, s))| {
            if let Some(k) = inst_key.get_mut(a) {
                k.cost = c.to_bits();
            }
            (a, s)
        })
        .collect()
}

/// Touches the nodes `touched` by the change; returns the instances touched (an
/// instance's facts or existence feed its situated policy's lookahead).
fn touch_queued(
    touched: Vec<Touched>,
    situated: &SlotMap<SituatedId, SituatedPolicy>,
    view: &View,
    costs: &mut Costs,
) -> Vec<PolicyId> {
    let mut fresh_costs: Vec<PolicyId> = Vec::new();
    let mut owners: Vec<Node> = touched
        .into_iter()
        .filter_map(|n| match n {
            Touched::Situated(s) => situated.contains_key(s).then_some(s),
            Touched::Instance(a) => view.instantiated.get(a).map(|i| {
                fresh_costs.push(a);
                i.situated
            }),
        })
        .collect();
    owners.sort_unstable();
    owners.dedup();
    // Touches change no g: their lookaheads can be read in parallel first.
    let las = map_all(&owners, |&n| view.lookahead(n, costs));
    for (n, la) in owners.into_iter().zip(las) {
        costs.touch_with(n, la);
    }
    fresh_costs
}

impl OnlinePlanner {
    /// Touches every node queued by the change, repairs the costs, and re-deploys
    /// the situated policies whose instances changed cost. Returns the nodes settled.
    pub(super) fn repair_costs(&mut self) -> usize {
        let (settled, changed, _) = self.repair_costs_beside(None, None);
        self.redeploy(changed, None);
        settled
    }

    /// Re-deploys the situated policies of the instances `changed` by a repair,
    /// but those of `skip` (the robust solve's window, re-deployed after it).
    pub(super) fn redeploy(
        &mut self,
        changed: Recosted,
        skip: Option<&SecondaryMap<SituatedId, u32>>,
    ) {
        let (keys, deployment) = self.keys_and_deployment();
        deployment.redeploy_changed(&keys, changed, skip);
    }

    /// What choosing a first instance reads, beside the deployment it writes.
    pub(super) fn keys_and_deployment(&mut self) -> (Keys<'_>, &mut Deployment) {
        let keys = Keys {
            graph: &self.graph,
            situated: &self.situated,
            inst_key: &self.inst_key,
        };
        (keys, &mut self.deployment)
    }

    /// The touches, the repair and the re-costing of [`OnlinePlanner::repair_costs`]
    /// (not the re-deployment, which runs beside the robust solve), with the cached
    /// cells of `job` computed, stored, and the robust solve's table of `window`
    /// built from them, beside them in one `rayon::join`. The repair runs on one
    /// thread; the cells and the table write only the cells, and read neither the
    /// costs nor the keys, which the other side writes.
    pub(super) fn repair_costs_beside(
        &mut self,
        job: Option<CellsJob>,
        window: Option<&[SituatedId]>,
    ) -> (usize, Recosted, Option<RobustTable>) {
        let touched = std::mem::take(&mut self.touched);
        let starts = self.robot_domains();
        let starts = (!starts.is_empty()).then_some(&starts[..]);
        let view = View {
            graph: &self.graph,
            instantiated: &self.instantiated,
            frontier: &self.frontier,
        };
        let local = window.map(|w| number_window(w, std::mem::take(&mut self.inst_robust.scratch)));
        let size = self.inst_robust.size;
        let (slots, regions, graph) = (&self.slots, &self.regions[..], &self.graph);
        let (situated, instantiated) = (&self.situated, &self.instantiated);
        let (costs, inst_key) = (&mut self.costs, &mut self.inst_key);
        let inst_cells = &mut self.inst_cells;
        let local_ref = local.as_ref();
        let ((settled, changed), rows) = rayon::join(
            || {
                let mut changed_domains = Vec::new();
                let fresh = touch_queued(touched, situated, &view, costs);
                let settled = costs.repair(&view, starts, |t| changed_domains.push(t));
                let changed = recost_instances(&view, costs, inst_key, fresh, changed_domains);
                (settled, changed)
            },
            || {
                // The window is read beside the cells job but for the job's
                // instances, which are read from its answer.
                let pending = job.as_ref().map_or(&[][..], |j| j.ids());
                let (cells, draft) = rayon::join(
                    || {
                        job.as_ref()
                            .map(|j| j.run(slots, regions, situated, instantiated))
                    },
                    || {
                        let cells = &*inst_cells;
                        window.zip(local_ref).map(|(w, local)| {
                            RowsDraft::read(graph, cells, (w, local), pending, size)
                        })
                    },
                );
                let cells = cells.unwrap_or_default();
                // The rows are finished beside the storing of the cells (each
                // insert a cache miss or two), which they do not read.
                let (rows, ()) = rayon::join(
                    || {
                        draft
                            .zip(local_ref)
                            .map(|(d, local)| d.finish(instantiated, local, (pending, &cells)))
                    },
                    || {
                        for (&a, c) in pending.iter().zip(&cells) {
                            inst_cells.insert(a, c.clone());
                        }
                    },
                );
                rows
            },
        );
        (
            settled,
            changed,
            local.zip(rows).map(|(l, r)| RobustTable::new(l, r)),
        )
    }

    /// The domains the controller would select from at the robot's apex (exact
    /// test, and the fall reaches the segment): LPA*'s virtual start. Empty
    /// without a robot or when the repair is not focused.
    fn robot_domains(&self) -> Vec<SituatedId> {
        let mut starts = Vec::new();
        if let (Some(z), true) = (self.robot, self.focus) {
            self.domain_points.for_each_containing(z, |s, _| {
                let sp = &self.situated[s];
                let r = &self.regions[sp.template()];
                let holds = match &self.terrain {
                    Some(t) if self.geometry.is_some() => sp.domain_contains_on(r, t, z),
                    _ => sp.domain_contains(r, z),
                };
                if holds {
                    starts.push(s);
                }
            });
        }
        starts
    }

    /// The cost-to-goal of instance `a` (strides), as of the last repair.
    pub(super) fn instance_cost(&self, a: PolicyId) -> f64 {
        self.inst_key.get(a).map_or(f64::INFINITY, DeployKey::cost)
    }

    /// The key of instance `a` at `cost`, from its safety and content.
    pub(super) fn fresh_key(&self, a: PolicyId, cost: f64) -> DeployKey {
        let i = &self.instantiated[a];
        let s = &self.situated[i.situated];
        let (ts, tt) = i
            .target
            .and_then(|t| self.situated.get(t))
            .map(|t| (t.segment().index(), t.template()))
            .unwrap_or((i64::MIN, usize::MAX));
        DeployKey {
            robust: self.robust_cost(a).to_bits(),
            cost: cost.to_bits(),
            safety: Reverse(ordered(i.safety)),
            tie: (s.segment().index(), s.template(), ts, tt),
        }
    }

    /// The provisional cost-to-go of `s`, if any ([`super::viable`] says which
    /// policies get one and why).
    ///
    /// At the frontier: `s`'s segment lies within
    /// [`super::OnlineConfig::frontier_depth`] of the last sensed ground on the side
    /// of the open goal window, and its goal box reaches a domain of a segment
    /// beyond that edge. Admissible: a stride advances at most `reach.stride`, and
    /// at least one stride onto unsensed ground is needed. In the viable mode a
    /// frontier policy must also be viable; every other viable policy holds, at
    /// [`HOLD`] plus the same estimate from where it stands.
    fn provisional_cost(&self, id: SituatedId) -> Option<f64> {
        if !self.config.provisional_goals {
            return None;
        }
        let (open_lo, open_hi) = self.goal_window();
        let (lo, hi) = self.known.span()?;
        let s = &self.situated[id];
        let l = self.config.plan.policy.half_length;
        let r = &self.reach;
        let c = s.segment().center();
        let y = self.goal.y;
        let depth = self.config.frontier_depth;
        let viable = match self.config.frontier {
            FrontierMode::Optimistic => None,
            FrontierMode::Viable => Some(self.viable.contains_key(id)),
        };
        if viable == Some(false) {
            return None;
        }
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
        let right = || lb(y - (c + r.dom_hi)).max(1.0);
        let left = || lb((c + r.dom_lo) - y).max(1.0);
        if open_hi && c >= g_hi.min(hi) - depth && s.goal_box().y.hi > hi + l + r.dom_lo {
            Some((1.0 + lb(y - (hi + l) - r.dom_hi)).max(right()))
        } else if open_lo && c <= g_lo.max(lo) + depth && s.goal_box().y.lo < lo - l + r.dom_hi {
            Some((1.0 + lb((lo - l) + r.dom_lo - y)).max(left()))
        } else if viable == Some(true) {
            Some(HOLD + if y >= c { right() } else { left() })
        } else {
            None
        }
    }

    pub(super) fn set_frontier(&mut self, s: SituatedId) {
        let h = self.provisional_cost(s);
        if self.frontier.get(s).copied() != h {
            match h {
                Some(h) => self.frontier.insert(s, h),
                None => self.frontier.remove(s),
            };
            self.touched.push(Touched::Situated(s));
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
        let l = self.config.plan.policy.half_length;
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
