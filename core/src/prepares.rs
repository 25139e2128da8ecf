//! The prepares graph (Def. 1, Def. 2) on `petgraph::stable_graph::StableDiGraph`.
//!
//! Def. 2: `Φ_i^{p_i}[Z_i] ⪰ Φ_j^{p_j}[Z_j]` iff `Z_i ∈ D(Φ_j^{p_j})`. The condition
//! depends on `Φ_j^{p_j}[Z_j]` only through its situated policy, so the graph
//! stores the relation factored through situated nodes, exactly and without loss:
//!
//! * `instantiated a → situated s` when `goal(a) ∈ D(s)` ("a prepares every instance
//!   of s");
//! * `situated s → instantiated b` when `b` instantiates `s`.
//!
//! Then `a ⪰ b` iff `a → situated(b)`. Storing the relation this way needs
//! `O(instances × domains containing a goal)` edges instead of that times the
//! instances per situated policy (about 30 here), and inserting or retiring a policy
//! in place touches only its own edges. [`PreparesGraph::prepares_pairs`] counts the
//! expanded relation, the figure comparable with the paper's Fig. 12.
//!
//! Def. 1 (can prepare, `⪰_c`) is carried by each instance's `target`: the situated
//! policy whose domain its goal was chosen in.
//!
//! Node indices stay inside this module; ids ([`PolicyId`], [`SituatedId`]) are
//! what callers hold.

use crate::policy::{PolicyId, SituatedId};
use petgraph::stable_graph::{NodeIndex, StableDiGraph};
use petgraph::Direction;
use slotmap::SecondaryMap;
use smallvec::SmallVec;

/// The domains one instance's goal lies in: nearly always one or two, kept inline
/// so that the cost repair's scan of a policy's instances reads their domains
/// from the map's own (contiguous) slots instead of one heap block each.
type Domains = SmallVec<[SituatedId; 2]>;

/// A node of the prepares graph.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PreparesNode {
    /// A situated policy (a domain).
    Situated(SituatedId),
    /// An instantiated policy (a goal).
    Instantiated(PolicyId),
}

/// The prepares relation over instantiated policies, factored through situated ones.
///
/// Beside the petgraph graph (the graph of record, which the iterator methods
/// walk) it keeps the same edges as plain id lists per node, which the
/// `for_each_*` methods read: the online planner's cost repair walks them for every
/// settled policy, and petgraph's edge lists are linked through one array in
/// insertion order, so each step of a walk was a cache miss.
#[derive(Debug, Clone, Default)]
pub struct PreparesGraph {
    graph: StableDiGraph<PreparesNode, ()>,
    /// `s → b`: the instances of each situated policy.
    instances: SecondaryMap<SituatedId, Vec<PolicyId>>,
    /// `a → s` by target: the instances whose goal lies in each domain, once per edge.
    preparers: SecondaryMap<SituatedId, Vec<PolicyId>>,
    /// `a → s` by source: the domains each instance's goal lies in, once per edge,
    /// and the instance's situated policy (while it is in the graph).
    prepared: SecondaryMap<PolicyId, (Option<SituatedId>, Domains)>,
    situated: SecondaryMap<SituatedId, NodeIndex>,
    instantiated: SecondaryMap<PolicyId, NodeIndex>,
}

impl PreparesGraph {
    /// An empty graph.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a situated policy. Idempotent.
    pub fn add_situated(&mut self, s: SituatedId) {
        if !self.situated.contains_key(s) {
            let n = self.graph.add_node(PreparesNode::Situated(s));
            self.situated.insert(s, n);
            self.instances.insert(s, Vec::new());
            self.preparers.insert(s, Vec::new());
        }
    }

    /// Adds instance `a` of situated policy `s` (which must have been added).
    pub fn add_instantiated(&mut self, a: PolicyId, s: SituatedId) {
        let n = self.graph.add_node(PreparesNode::Instantiated(a));
        self.instantiated.insert(a, n);
        let owner = self.situated.get(s).map(|&sn| {
            self.graph.add_edge(sn, n, ());
            s
        });
        if let Some(s) = owner {
            self.instances[s].push(a);
        }
        self.prepared.insert(a, (owner, Domains::new()));
    }

    /// Records `goal(a) ∈ D(s)`: `a` prepares every instance of `s` (Def. 2).
    pub fn add_prepares(&mut self, a: PolicyId, s: SituatedId) {
        if let (Some(&an), Some(&sn)) = (self.instantiated.get(a), self.situated.get(s)) {
            self.graph.add_edge(an, sn, ());
            self.prepared[a].1.push(s);
            self.preparers[s].push(a);
        }
    }

    /// [`PreparesGraph::add_prepares`] for each domain of `domains`.
    pub fn add_prepares_all(&mut self, a: PolicyId, domains: impl IntoIterator<Item = SituatedId>) {
        let (Some(&an), Some(prepared)) = (self.instantiated.get(a), self.prepared.get_mut(a))
        else {
            return;
        };
        for s in domains {
            if let Some(&sn) = self.situated.get(s) {
                self.graph.add_edge(an, sn, ());
                self.preparers[s].push(a);
                prepared.1.push(s);
            }
        }
    }

    /// Withdraws `goal(a) ∈ D(s)` (the ground between changed). Returns whether it was there.
    pub fn remove_prepares(&mut self, a: PolicyId, s: SituatedId) -> bool {
        if let (Some(&an), Some(&sn)) = (self.instantiated.get(a), self.situated.get(s)) {
            if let Some(e) = self.graph.find_edge(an, sn) {
                self.graph.remove_edge(e);
                remove_domain(&mut self.prepared[a].1, s);
                remove_one(&mut self.preparers[s], a);
                return true;
            }
        }
        false
    }

    /// Removes an instantiated policy and its edges.
    pub fn remove_instantiated(&mut self, a: PolicyId) {
        if let Some(n) = self.instantiated.remove(a) {
            self.graph.remove_node(n);
            if let Some((owner, domains)) = self.prepared.remove(a) {
                if let Some(v) = owner.and_then(|s| self.instances.get_mut(s)) {
                    remove_one(v, a);
                }
                for t in domains {
                    if let Some(v) = self.preparers.get_mut(t) {
                        remove_one(v, a);
                    }
                }
            }
        }
    }

    /// Removes a situated policy and its edges (its instances stay; remove them too).
    pub fn remove_situated(&mut self, s: SituatedId) {
        if let Some(n) = self.situated.remove(s) {
            self.graph.remove_node(n);
            for b in self.instances.remove(s).unwrap_or_default() {
                if let Some(p) = self.prepared.get_mut(b) {
                    p.0 = None;
                }
            }
            for a in self.preparers.remove(s).unwrap_or_default() {
                if let Some(p) = self.prepared.get_mut(a) {
                    remove_domain(&mut p.1, s);
                }
            }
        }
    }

    fn neighbors(&self, n: NodeIndex, d: Direction) -> impl Iterator<Item = PreparesNode> + '_ {
        self.graph.neighbors_directed(n, d).map(|m| self.graph[m])
    }

    /// Instances whose goal lies in `D(s)`: every instance of `s` is prepared by them.
    pub fn preparers_of(&self, s: SituatedId) -> impl Iterator<Item = PolicyId> + '_ {
        let n = self.situated.get(s).copied();
        n.into_iter()
            .flat_map(move |n| self.neighbors(n, Direction::Incoming))
            .filter_map(|x| match x {
                PreparesNode::Instantiated(a) => Some(a),
                PreparesNode::Situated(_) => None,
            })
    }

    /// The instances of situated policy `s`.
    pub fn instances_of(&self, s: SituatedId) -> impl Iterator<Item = PolicyId> + '_ {
        let n = self.situated.get(s).copied();
        n.into_iter()
            .flat_map(move |n| self.neighbors(n, Direction::Outgoing))
            .filter_map(|x| match x {
                PreparesNode::Instantiated(a) => Some(a),
                PreparesNode::Situated(_) => None,
            })
    }

    /// The situated policies whose domains contain `goal(a)`.
    pub fn prepared_by(&self, a: PolicyId) -> impl Iterator<Item = SituatedId> + '_ {
        let n = self.instantiated.get(a).copied();
        n.into_iter()
            .flat_map(move |n| self.neighbors(n, Direction::Outgoing))
            .filter_map(|x| match x {
                PreparesNode::Situated(s) => Some(s),
                PreparesNode::Instantiated(_) => None,
            })
    }
    /// The situated policy instance `a` instantiates, while both are in the graph:
    /// kept beside `a`'s domains, so that a walk reading those has it at hand.
    pub fn owner(&self, a: PolicyId) -> Option<SituatedId> {
        self.prepared.get(a).and_then(|p| p.0)
    }

    /// Calls `f` for each situated policy whose domain holds `a`'s goal: the loop
    /// form of [`PreparesGraph::prepared_by`], for the cost repair's hot paths.
    pub fn for_each_prepared(&self, a: PolicyId, mut f: impl FnMut(SituatedId)) {
        if let Some((_, domains)) = self.prepared.get(a) {
            for &s in domains {
                f(s);
            }
        }
    }

    /// Calls `f` for each instance of `s`: the loop form of
    /// [`PreparesGraph::instances_of`].
    pub fn for_each_instance(&self, s: SituatedId, mut f: impl FnMut(PolicyId)) {
        if let Some(v) = self.instances.get(s) {
            for &a in v {
                f(a);
            }
        }
    }

    /// Calls `f` for each instance whose goal lies in `s`'s domain: the loop form
    /// of [`PreparesGraph::preparers_of`].
    pub fn for_each_preparer(&self, s: SituatedId, mut f: impl FnMut(PolicyId)) {
        if let Some(v) = self.preparers.get(s) {
            for &a in v {
                f(a);
            }
        }
    }

    /// Whether instance `a` prepares instance `b` of situated policy `sb` (Def. 2).
    pub fn prepares(&self, a: PolicyId, sb: SituatedId) -> bool {
        match (self.instantiated.get(a), self.situated.get(sb)) {
            (Some(&an), Some(&sn)) => self.graph.contains_edge(an, sn),
            _ => false,
        }
    }

    /// Nodes stored.
    pub fn node_count(&self) -> usize {
        self.graph.node_count()
    }

    /// Edges stored (both kinds).
    pub fn edge_count(&self) -> usize {
        self.graph.edge_count()
    }

    /// Stored `a → s` edges (goal-in-domain facts).
    pub fn goal_in_domain_count(&self) -> usize {
        self.instantiated
            .values()
            .map(|&n| {
                self.graph
                    .neighbors_directed(n, Direction::Outgoing)
                    .count()
            })
            .sum()
    }

    /// Size of the expanded relation `{(a, b) | a ⪰ b}` of Def. 2.
    ///
    /// # Complexity
    /// `O(edges)`.
    pub fn prepares_pairs(&self) -> usize {
        self.situated
            .values()
            .map(|&n| {
                let instances = self
                    .graph
                    .neighbors_directed(n, Direction::Outgoing)
                    .count();
                let preparers = self
                    .graph
                    .neighbors_directed(n, Direction::Incoming)
                    .count();
                instances * preparers
            })
            .sum()
    }
}

/// Removes one occurrence of `x` from `v` (order is not kept).
fn remove_one<T: PartialEq>(v: &mut Vec<T>, x: T) {
    if let Some(i) = v.iter().position(|y| *y == x) {
        v.swap_remove(i);
    }
}

/// [`remove_one`] for an instance's domains.
fn remove_domain(v: &mut Domains, x: SituatedId) {
    if let Some(i) = v.iter().position(|y| *y == x) {
        v.swap_remove(i);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use slotmap::SlotMap;

    fn sorted<T: Ord>(mut v: Vec<T>) -> Vec<T> {
        v.sort();
        v
    }

    /// The id lists agree with petgraph's edges after any sequence of insertions
    /// and removals, parallel edges included.
    #[test]
    fn adjacency_lists_follow_the_graph_through_random_edits() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut ss: SlotMap<SituatedId, ()> = SlotMap::with_key();
        let mut aa: SlotMap<PolicyId, ()> = SlotMap::with_key();
        let mut g = PreparesGraph::new();
        let mut live_s: Vec<SituatedId> = Vec::new();
        let mut live_a: Vec<PolicyId> = Vec::new();
        for step in 0..4000 {
            match rng.random_range(0..10) {
                0 | 1 => {
                    let s = ss.insert(());
                    g.add_situated(s);
                    live_s.push(s);
                }
                2..=4 if !live_s.is_empty() => {
                    let a = aa.insert(());
                    let s = live_s[rng.random_range(0..live_s.len())];
                    g.add_instantiated(a, s);
                    live_a.push(a);
                }
                5 if !live_s.is_empty() && !live_a.is_empty() => {
                    let a = live_a[rng.random_range(0..live_a.len())];
                    let s = live_s[rng.random_range(0..live_s.len())];
                    g.add_prepares(a, s);
                }
                6 if !live_s.is_empty() && !live_a.is_empty() => {
                    let a = live_a[rng.random_range(0..live_a.len())];
                    let pick = |rng: &mut rand_chacha::ChaCha8Rng| {
                        live_s[rng.random_range(0..live_s.len())]
                    };
                    let domains = vec![pick(&mut rng), pick(&mut rng), pick(&mut rng)];
                    g.add_prepares_all(a, domains);
                }
                7 if !live_s.is_empty() && !live_a.is_empty() => {
                    let a = live_a[rng.random_range(0..live_a.len())];
                    let s = live_s[rng.random_range(0..live_s.len())];
                    g.remove_prepares(a, s);
                }
                8 if !live_a.is_empty() => {
                    let a = live_a.swap_remove(rng.random_range(0..live_a.len()));
                    g.remove_instantiated(a);
                }
                9 if live_s.len() > 3 => {
                    let s = live_s.swap_remove(rng.random_range(0..live_s.len()));
                    g.remove_situated(s);
                }
                _ => {}
            }
            if step % 97 == 0 || step == 3999 {
                for &s in &live_s {
                    let mut v = Vec::new();
                    g.for_each_instance(s, |a| v.push(a));
                    assert_eq!(sorted(v), sorted(g.instances_of(s).collect()));
                    let mut v = Vec::new();
                    g.for_each_preparer(s, |a| v.push(a));
                    assert_eq!(sorted(v), sorted(g.preparers_of(s).collect()));
                }
                for &a in &live_a {
                    let mut v = Vec::new();
                    g.for_each_prepared(a, |s| v.push(s));
                    assert_eq!(sorted(v), sorted(g.prepared_by(a).collect()));
                }
            }
        }
        assert!(g.edge_count() > 100);
    }
}
