//! The deployment (Fig. 7): a total order of instantiated policies by backchaining
//! from the goal policies, with `pickbest` by the safety measure (34).

use crate::index::BoxIndex;
use crate::policy::{InstantiatedPolicy, PolicyId, SituatedId, SituatedPolicy};
use crate::prepares::PreparesGraph;
use crate::robust::{CoverageMap, Disturbance};
use slotmap::{SecondaryMap, SlotMap};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// The deployed policy list and the controller's lookup structures.
#[derive(Debug, Clone, Default)]
pub struct Deployment {
    /// `PolicyList` of Fig. 7, in deployed order.
    pub order: Vec<PolicyId>,
    /// Position of each deployed instance in `order`.
    pub rank: SecondaryMap<PolicyId, u32>,
    /// For each situated policy with a deployed instance, its first (lowest-rank)
    /// instance: the only one the stride controller (Fig. 8) can ever select, since
    /// all instances of a situated policy share its domain.
    pub first_instance: SecondaryMap<SituatedId, PolicyId>,
    /// Domains of the situated policies in `first_instance`, for the controller.
    pub index: BoxIndex<SituatedId>,
    /// With [`PickBest::Robust`], for each first instance, the share of the cells of
    /// its goal's δ-box ([`crate::robust`]) listed before it, counting the parts in
    /// no domain as never listed: 1 when the box is fully covered, so that every
    /// arrival within `δ` of the goal selects an earlier policy. Goal policies: 1.
    pub coverage: SecondaryMap<PolicyId, f64>,
}

/// How `pickbest` of Fig. 7 orders the queue.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum PickBest {
    /// Robust coverage first (the default): policies whose goal's δ-box
    /// ([`crate::robust`]) lies wholly in the domains already listed first, then the
    /// most reliable (the share of the box listed, times the least reliability of
    /// the domains it meets), then the fewest strides to the goal in the worst case
    /// over those domains, then the safest (34). A fully covered policy moves the
    /// list position strictly down from every arrival within `δ` of its goal.
    #[default]
    Robust,
    /// The safest policy first, by (34), as in the paper's experiments.
    Safety,
    /// The policy fewest strides from the goal first (its depth in the backchaining
    /// tree), then the safest: shorter runs, still any order Fig. 7 allows.
    DepthThenSafety,
    /// The largest `h − λ·depth`: the safety measure (34) less `λ` per stride to the
    /// goal, so long chains of safe hops in place rank below progress.
    SafetyLessDepth(f64),
}

/// A queue entry's key, largest first: robust coverage (full, then the
/// reliability, [`Coverage`]), negated depth when it counts, the score, and
/// content for ties so the order does not depend on id allocation.
#[derive(Debug, Clone, Copy)]
struct Key {
    full: bool,
    covered: f64,
    depth_key: i64,
    score: f64,
    tie: (i64, usize, i64, usize),
}

struct Queued {
    key: Key,
    version: u32,
    depth: u32,
    id: PolicyId,
}

impl PartialEq for Queued {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Queued {}
impl PartialOrd for Queued {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Queued {
    fn cmp(&self, o: &Self) -> Ordering {
        let (a, b) = (&self.key, &o.key);
        a.full
            .cmp(&b.full)
            .then_with(|| a.covered.total_cmp(&b.covered))
            .then_with(|| a.depth_key.cmp(&b.depth_key))
            .then_with(|| a.score.total_cmp(&b.score))
            .then_with(|| b.tie.cmp(&a.tie))
            .then_with(|| self.version.cmp(&o.version))
    }
}

/// The robust coverage of a queued instance's δ-box: how many of the cells it
/// needs are listed, the deepest of those, and the least reliability among them.
///
/// The share of listed cells stands for the chance that a disturbed arrival is
/// caught by an earlier policy; a policy's *reliability* is its share times the
/// least reliability of the cells it lands in, the chance along the chain to the
/// goal (1 for a chain of fully covered policies). Ordering by it prefers a short
/// partly covered way to the goal over a long one.
#[derive(Debug, Clone, Copy, Default)]
struct Coverage {
    need: u32,
    have: u32,
    closed: bool,
    depth: u32,
    rel: f64,
}

/// What a listed situated policy passes to the coverage of the boxes that meet
/// its domain.
#[derive(Debug, Clone, Copy)]
struct Listed {
    depth: u32,
    rel: f64,
}

impl Coverage {
    /// Counts one more of the box's cells as listed.
    fn add(&mut self, cell: Listed) {
        self.have += 1;
        self.depth = self.depth.max(cell.depth);
        self.rel = self.rel.min(cell.rel);
    }

    /// Whether the whole δ-box lies in listed domains.
    fn full(&self) -> bool {
        self.closed && self.have == self.need
    }

    /// The share of the box's cells listed (parts in no domain count as unlisted).
    fn share(&self) -> f64 {
        if self.full() {
            1.0
        } else {
            f64::from(self.have) / f64::from(self.need.max(1))
        }
    }
}

/// What the robust `pickbest` reads: the cells of every δ-box.
#[derive(Debug, Clone, Copy)]
pub struct Robustness<'m, 'a> {
    /// The cells of a box.
    pub map: &'m CoverageMap<'a>,
    /// The disturbance bound.
    pub delta: Disturbance,
}

/// The state of one DEPLOY run.
struct Run<'x> {
    pick: PickBest,
    robust: Option<Robustness<'x, 'x>>,
    situated: &'x SlotMap<SituatedId, SituatedPolicy>,
    instantiated: &'x SlotMap<PolicyId, InstantiatedPolicy>,
    graph: &'x PreparesGraph,
    d: Deployment,
    queue: BinaryHeap<Queued>,
    used: SecondaryMap<PolicyId, ()>,
    coverage: SecondaryMap<PolicyId, Coverage>,
    version: SecondaryMap<PolicyId, u32>,
    /// Queued instances waiting for a situated policy to be listed.
    waiting: SecondaryMap<SituatedId, Vec<PolicyId>>,
    /// Each listed situated policy's depth and reliability.
    listed: SecondaryMap<SituatedId, Listed>,
}

impl Run<'_> {
    fn key(&self, id: PolicyId, depth: u32) -> Key {
        let a = &self.instantiated[id];
        let s = &self.situated[a.situated];
        let (ts, tt) = a
            .target
            .map(|t| (self.situated[t].segment.index, self.situated[t].template))
            .unwrap_or((i64::MIN, usize::MAX));
        let tie = (s.segment.index, s.template, ts, tt);
        let (full, covered) = match (self.pick, self.coverage.get(id)) {
            (PickBest::Robust, Some(c)) => (c.full(), c.share() * c.rel),
            _ => (false, 0.0),
        };
        Key {
            full: full || (self.pick == PickBest::Robust && a.target.is_none()),
            covered,
            depth_key: match self.pick {
                PickBest::DepthThenSafety | PickBest::Robust => -i64::from(depth),
                _ => 0,
            },
            score: match self.pick {
                PickBest::SafetyLessDepth(l) => a.safety - l * f64::from(depth),
                _ => a.safety,
            },
            tie,
        }
    }

    fn push(&mut self, id: PolicyId, depth: u32) {
        let version = self.version.get(id).copied().unwrap_or(0);
        let key = self.key(id, depth);
        self.queue.push(Queued {
            key,
            version,
            depth,
            id,
        });
    }

    /// Queues preparer `b` of a policy listed at `depth`.
    fn enqueue(&mut self, b: PolicyId, depth: u32) {
        if self.used.insert(b, ()).is_some() {
            return;
        }
        let Some(r) = self.robust else {
            return self.push(b, depth + 1);
        };
        let a = &self.instantiated[b];
        if self.d.first_instance.contains_key(a.situated) {
            // Its domain is listed already: Fig. 8 never selects it, so its key
            // does not matter.
            return self.push(b, depth + 1);
        }
        let cells = r.map.instance_cells(self.situated, a, &r.delta);
        let missing = cells.missing;
        let mut c = Coverage {
            need: (cells.cells.len() as u32) + missing,
            closed: missing == 0,
            depth,
            rel: 1.0,
            ..Coverage::default()
        };
        for s in cells.cells {
            match self.listed.get(s) {
                Some(&l) => c.add(l),
                None => self.waiting.entry(s).unwrap().or_default().push(b),
            }
        }
        self.coverage.insert(b, c);
        self.push(b, c.depth + 1);
    }

    /// Lists `id`; when it is its situated policy's first instance, queues the
    /// preparers of that domain and raises the coverage of what waited for it.
    fn list(&mut self, id: PolicyId, depth: u32) {
        self.d.rank.insert(id, self.d.order.len() as u32);
        self.d.order.push(id);
        let s = self.instantiated[id].situated;
        if self.d.first_instance.contains_key(s) {
            return; // its preparers were queued when its first instance was listed
        }
        self.d.first_instance.insert(s, id);
        self.d.index.insert(s, self.situated[s].domain_box);
        // Only goal policies are listed first without a coverage: they end the run.
        let (share, rel) = self
            .coverage
            .get(id)
            .map_or((1.0, 1.0), |c| (c.share(), c.rel));
        if self.robust.is_some() {
            self.d.coverage.insert(id, share);
        }
        let cell = Listed {
            depth,
            rel: share * rel,
        };
        self.listed.insert(s, cell);
        for b in self.waiting.remove(s).unwrap_or_default() {
            let skip = self
                .d
                .first_instance
                .contains_key(self.instantiated[b].situated);
            let Some(c) = self.coverage.get_mut(b).filter(|_| !skip) else {
                continue; // its own domain is listed: its key no longer matters
            };
            c.add(cell);
            let dd = c.depth + 1;
            *self.version.entry(b).unwrap().or_insert(0) += 1;
            self.push(b, dd);
        }
        let graph = self.graph;
        for b in graph.preparers_of(s) {
            self.enqueue(b, depth);
        }
    }
}

impl Deployment {
    /// DEPLOY of Fig. 7, given the goal policies `P_G` and the prepares graph.
    ///
    /// `pickbest` takes the best queued policy by `pick`; `findUnusedPrepares`
    /// returns the instances whose goals lie in the picked policy's domain and that
    /// are neither listed nor queued. Every listed policy after the goal policies has
    /// its goal inside the domain of an earlier one, which is what the controller's
    /// guarantee rests on, whatever the key. [`PickBest::Robust`] needs `robust`
    /// (without it, it orders as [`PickBest::DepthThenSafety`]); its keys only rise
    /// as domains are listed, so a raised key is pushed again and the stale entry
    /// skipped (a lazy heap).
    ///
    /// # Complexity
    /// `O(E log V)` for `E` stored goal-in-domain edges: each situated policy is
    /// expanded once, when its first instance is listed; with `robust`, one more
    /// entry per (instance, cell of its δ-box).
    pub fn build(
        pick: PickBest,
        robust: Option<Robustness<'_, '_>>,
        goal_policies: &[PolicyId],
        situated: &SlotMap<SituatedId, SituatedPolicy>,
        instantiated: &SlotMap<PolicyId, InstantiatedPolicy>,
        graph: &PreparesGraph,
    ) -> Deployment {
        let mut run = Run {
            pick,
            robust: robust.filter(|_| pick == PickBest::Robust),
            situated,
            instantiated,
            graph,
            d: Deployment::default(),
            queue: BinaryHeap::new(),
            used: SecondaryMap::new(),
            coverage: SecondaryMap::new(),
            version: SecondaryMap::new(),
            waiting: SecondaryMap::new(),
            listed: SecondaryMap::new(),
        };
        for &g in goal_policies {
            if run.used.insert(g, ()).is_none() {
                run.push(g, 0);
            }
        }
        while let Some(q) = run.queue.pop() {
            if q.version != run.version.get(q.id).copied().unwrap_or(0) {
                continue; // a raised key was pushed again
            }
            run.list(q.id, q.depth);
        }
        run.d
    }

    /// Number of deployed instances.
    pub fn len(&self) -> usize {
        self.order.len()
    }

    /// Situated policies whose first instance is fully covered (robust coverage 1).
    pub fn fully_covered(&self) -> usize {
        self.coverage.values().filter(|&&c| c >= 1.0).count()
    }

    /// Whether nothing is deployed.
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }
}
