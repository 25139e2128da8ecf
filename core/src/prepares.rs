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

/// A node of the prepares graph.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PreparesNode {
    /// A situated policy (a domain).
    Situated(SituatedId),
    /// An instantiated policy (a goal).
    Instantiated(PolicyId),
}

/// The prepares relation over instantiated policies, factored through situated ones.
#[derive(Debug, Clone, Default)]
pub struct PreparesGraph {
    graph: StableDiGraph<PreparesNode, ()>,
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
        }
    }

    /// Adds instance `a` of situated policy `s` (which must have been added).
    pub fn add_instantiated(&mut self, a: PolicyId, s: SituatedId) {
        let n = self.graph.add_node(PreparesNode::Instantiated(a));
        self.instantiated.insert(a, n);
        if let Some(&sn) = self.situated.get(s) {
            self.graph.add_edge(sn, n, ());
        }
    }

    /// Records `goal(a) ∈ D(s)`: `a` prepares every instance of `s` (Def. 2).
    pub fn add_prepares(&mut self, a: PolicyId, s: SituatedId) {
        if let (Some(&an), Some(&sn)) = (self.instantiated.get(a), self.situated.get(s)) {
            self.graph.add_edge(an, sn, ());
        }
    }

    /// Withdraws `goal(a) ∈ D(s)` (the ground between changed). Returns whether it was there.
    pub fn remove_prepares(&mut self, a: PolicyId, s: SituatedId) -> bool {
        if let (Some(&an), Some(&sn)) = (self.instantiated.get(a), self.situated.get(s)) {
            if let Some(e) = self.graph.find_edge(an, sn) {
                self.graph.remove_edge(e);
                return true;
            }
        }
        false
    }

    /// Removes an instantiated policy and its edges.
    pub fn remove_instantiated(&mut self, a: PolicyId) {
        if let Some(n) = self.instantiated.remove(a) {
            self.graph.remove_node(n);
        }
    }

    /// Removes a situated policy and its edges (its instances stay; remove them too).
    pub fn remove_situated(&mut self, s: SituatedId) {
        if let Some(n) = self.situated.remove(s) {
            self.graph.remove_node(n);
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
    /// Calls `f` for each situated policy whose domain holds `a`'s goal: the loop
    /// form of [`PreparesGraph::prepared_by`], for the cost repair's hot paths.
    pub fn for_each_prepared(&self, a: PolicyId, mut f: impl FnMut(SituatedId)) {
        if let Some(&n) = self.instantiated.get(a) {
            for m in self.graph.neighbors_directed(n, Direction::Outgoing) {
                if let PreparesNode::Situated(s) = self.graph[m] {
                    f(s);
                }
            }
        }
    }

    /// Calls `f` for each instance of `s`: the loop form of
    /// [`PreparesGraph::instances_of`].
    pub fn for_each_instance(&self, s: SituatedId, mut f: impl FnMut(PolicyId)) {
        if let Some(&n) = self.situated.get(s) {
            for m in self.graph.neighbors_directed(n, Direction::Outgoing) {
                if let PreparesNode::Instantiated(a) = self.graph[m] {
                    f(a);
                }
            }
        }
    }

    /// Calls `f` for each instance whose goal lies in `s`'s domain: the loop form
    /// of [`PreparesGraph::preparers_of`].
    pub fn for_each_preparer(&self, s: SituatedId, mut f: impl FnMut(PolicyId)) {
        if let Some(&n) = self.situated.get(s) {
            for m in self.graph.neighbors_directed(n, Direction::Incoming) {
                if let PreparesNode::Instantiated(a) = self.graph[m] {
                    f(a);
                }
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
