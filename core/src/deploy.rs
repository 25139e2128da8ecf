//! The deployment (Fig. 7): a total order of instantiated policies by backchaining
//! from the goal policies, with `pickbest` by the safety measure (34).

use crate::index::BoxIndex;
use crate::policy::{InstantiatedPolicy, PolicyId, SituatedId, SituatedPolicy};
use crate::prepares::PreparesGraph;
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
}

/// How `pickbest` of Fig. 7 orders the queue.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum PickBest {
    /// The safest policy first, by (34), as in the paper's experiments.
    #[default]
    Safety,
    /// The policy fewest strides from the goal first (its depth in the backchaining
    /// tree), then the safest: shorter runs, still any order Fig. 7 allows.
    DepthThenSafety,
    /// The largest `h − λ·depth`: the safety measure (34) less `λ` per stride to the
    /// goal, so long chains of safe hops in place rank below progress.
    SafetyLessDepth(f64),
}

/// Queue entry: ordered by (negated depth when it counts) and safety, ties broken
/// by content so the order does not depend on id allocation.
struct Queued {
    depth_key: i64,
    score: f64,
    tie: (i64, usize, i64, usize),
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
        self.depth_key
            .cmp(&o.depth_key)
            .then_with(|| self.score.total_cmp(&o.score))
            .then_with(|| o.tie.cmp(&self.tie))
    }
}

impl Deployment {
    /// DEPLOY of Fig. 7, given the goal policies `P_G` and the prepares graph.
    ///
    /// `pickbest` takes the safest queued policy (34); `findUnusedPrepares` returns
    /// the instances whose goals lie in the picked policy's domain and that are
    /// neither listed nor queued. Every listed policy after the goal policies has
    /// its goal inside the domain of an earlier one, which is what the controller's
    /// guarantee rests on.
    ///
    /// # Complexity
    /// `O(E log V)` for `E` stored goal-in-domain edges: each situated policy is
    /// expanded once, when its first instance is listed.
    pub fn build(
        pick: PickBest,
        goal_policies: &[PolicyId],
        situated: &SlotMap<SituatedId, SituatedPolicy>,
        instantiated: &SlotMap<PolicyId, InstantiatedPolicy>,
        graph: &PreparesGraph,
    ) -> Deployment {
        let entry = |id: PolicyId, depth: u32| {
            let a = &instantiated[id];
            let s = &situated[a.situated];
            let (ts, tt) = a
                .target
                .map(|t| (situated[t].segment.index, situated[t].template))
                .unwrap_or((i64::MIN, usize::MAX));
            Queued {
                depth_key: match pick {
                    PickBest::DepthThenSafety => -i64::from(depth),
                    _ => 0,
                },
                depth,
                score: match pick {
                    PickBest::SafetyLessDepth(l) => a.safety - l * f64::from(depth),
                    _ => a.safety,
                },
                tie: (s.segment.index, s.template, ts, tt),
                id,
            }
        };
        let mut used: SecondaryMap<PolicyId, ()> = SecondaryMap::new();
        let mut queue = BinaryHeap::new();
        for &g in goal_policies {
            if used.insert(g, ()).is_none() {
                queue.push(entry(g, 0));
            }
        }
        let mut d = Deployment::default();
        while let Some(Queued { id, depth, .. }) = queue.pop() {
            d.rank.insert(id, d.order.len() as u32);
            d.order.push(id);
            let s = instantiated[id].situated;
            if d.first_instance.contains_key(s) {
                continue; // its preparers were queued when its first instance was listed
            }
            d.first_instance.insert(s, id);
            d.index.insert(s, situated[s].domain_box);
            for b in graph.preparers_of(s) {
                if used.insert(b, ()).is_none() {
                    queue.push(entry(b, depth + 1));
                }
            }
        }
        d
    }

    /// Number of deployed instances.
    pub fn len(&self) -> usize {
        self.order.len()
    }

    /// Whether nothing is deployed.
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }
}
