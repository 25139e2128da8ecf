//! Backward chaining: every policy's cost-to-goal, repaired incrementally in the
//! manner of LPA* (Koenig & Likhachev), over the factored prepares graph.
//!
//! # Costs
//! The cost is the number of strides to the goal; the safety measure (34) is only
//! the tie-break of the deployment order (see [`crate::planner`]). Over the two
//! kinds of node of [`stride_core::prepares::PreparesGraph`]:
//!
//! * instance `a`: `c(a) = 0` for a goal policy, else `1 + min { c(s) : goal(a) ∈ D(s) }`;
//! * situated `s`: `c(s) = min { c(b) : b instantiates s }`, and, for a policy at the
//!   frontier of the known ground (it may prepare domains not yet sensed), also
//!   its provisional cost-to-go, an admissible (never too high) estimate.
//!
//! Every stride costs 1, so the fixed point is unique and a selected instance's goal
//! lies in the domain of a situated policy of cost exactly one less: the stride
//! controller's guarantee.
//!
//! # Repair
//! Each node keeps `g` (its cost) and `rhs` (the one-step lookahead above). A node
//! is *locally inconsistent* when they differ; inconsistent nodes wait in a priority
//! queue keyed by `min(g, rhs)`. An insertion or removal makes only its neighbours
//! inconsistent; popping in key order settles exactly the nodes whose cost changes
//! (lowered ones once, raised ones twice), as in LPA* without a start state, and
//! leaves every node consistent, so the result equals a from-scratch computation.

use slotmap::SecondaryMap;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use stride_core::policy::{PolicyId, SituatedId};

/// A node of the cost graph.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Node {
    /// A situated policy.
    Situated(SituatedId),
    /// An instantiated policy.
    Instance(PolicyId),
}

/// What the repair needs to know of the graph.
pub trait Chain {
    /// The lookahead `rhs(n)` from the current costs `g`.
    fn lookahead(&self, n: Node, g: &Costs) -> f64;
    /// The nodes whose lookahead reads `g(n)`.
    fn predecessors(&self, n: Node, out: &mut Vec<Node>);
    /// The cost of the step from predecessor `p` to `n`: `rhs(p) ≤ weight + g(n)`.
    fn weight(&self, p: Node, n: Node) -> f64;
}

/// Order-preserving key of a non-negative cost (`f64::INFINITY` included).
fn key(c: f64) -> u64 {
    debug_assert!(c >= 0.0);
    c.to_bits()
}

/// Costs and the queue of inconsistent nodes.
#[derive(Debug, Clone, Default)]
pub struct Costs {
    g_s: SecondaryMap<SituatedId, f64>,
    g_i: SecondaryMap<PolicyId, f64>,
    rhs_s: SecondaryMap<SituatedId, f64>,
    rhs_i: SecondaryMap<PolicyId, f64>,
    queue: BinaryHeap<Reverse<(u64, Node)>>,
    queued_s: SecondaryMap<SituatedId, u64>,
    queued_i: SecondaryMap<PolicyId, u64>,
    queued_len: usize,
}

impl Costs {
    fn queued(&self, n: Node) -> Option<u64> {
        match n {
            Node::Situated(s) => self.queued_s.get(s),
            Node::Instance(a) => self.queued_i.get(a),
        }
        .copied()
    }

    fn enqueue(&mut self, n: Node, k: u64) -> Option<u64> {
        let old = match n {
            Node::Situated(s) => self.queued_s.insert(s, k),
            Node::Instance(a) => self.queued_i.insert(a, k),
        };
        self.queued_len += usize::from(old.is_none());
        old
    }

    fn dequeue(&mut self, n: Node) {
        let old = match n {
            Node::Situated(s) => self.queued_s.remove(s),
            Node::Instance(a) => self.queued_i.remove(a),
        };
        self.queued_len -= usize::from(old.is_some());
    }

    /// The settled cost of `n` (`INFINITY` if unknown or unreachable).
    pub fn g(&self, n: Node) -> f64 {
        match n {
            Node::Situated(s) => self.g_s.get(s),
            Node::Instance(a) => self.g_i.get(a),
        }
        .copied()
        .unwrap_or(f64::INFINITY)
    }

    fn rhs(&self, n: Node) -> f64 {
        match n {
            Node::Situated(s) => self.rhs_s.get(s),
            Node::Instance(a) => self.rhs_i.get(a),
        }
        .copied()
        .unwrap_or(f64::INFINITY)
    }

    fn set(&mut self, n: Node, g: Option<f64>, rhs: Option<f64>) {
        match n {
            Node::Situated(s) => {
                if let Some(g) = g {
                    self.g_s.insert(s, g);
                }
                if let Some(r) = rhs {
                    self.rhs_s.insert(s, r);
                }
            }
            Node::Instance(a) => {
                if let Some(g) = g {
                    self.g_i.insert(a, g);
                }
                if let Some(r) = rhs {
                    self.rhs_i.insert(a, r);
                }
            }
        }
    }

    /// Forgets a removed node (its neighbours must be [`Costs::touch`]ed).
    pub fn remove(&mut self, n: Node) {
        match n {
            Node::Situated(s) => {
                self.g_s.remove(s);
                self.rhs_s.remove(s);
            }
            Node::Instance(a) => {
                self.g_i.remove(a);
                self.rhs_i.remove(a);
            }
        }
        self.dequeue(n);
    }

    /// Recomputes `rhs(n)` and queues `n` if it became inconsistent (UpdateVertex).
    pub fn touch(&mut self, chain: &impl Chain, n: Node) {
        let rhs = chain.lookahead(n, self);
        self.set(n, None, Some(rhs));
        let g = self.g(n);
        if g == rhs {
            self.dequeue(n);
        } else {
            let k = key(g.min(rhs));
            if self.enqueue(n, k) != Some(k) {
                self.queue.push(Reverse((k, n)));
                self.compact();
            }
        }
    }

    /// `rhs(n) = min(rhs(n), candidate)`, queued if that makes `n` inconsistent.
    fn lower(&mut self, n: Node, candidate: f64) {
        if candidate < self.rhs(n) {
            self.set(n, None, Some(candidate));
            let g = self.g(n);
            if g != candidate {
                let k = key(g.min(candidate));
                if self.enqueue(n, k) != Some(k) {
                    self.queue.push(Reverse((k, n)));
                    self.compact();
                }
            } else {
                self.dequeue(n);
            }
        }
    }

    /// Settles every inconsistent node; calls `changed` for each node whose `g`
    /// changed (possibly more than once). Returns how many nodes were settled.
    ///
    /// With `starts` (the nodes the robot is in), the repair stops as LPA* does once
    /// every start node is consistent and no queued key is below the lowest start
    /// key: the costs the controller reads at the robot, and along every path it can
    /// follow from there to the goal, are then exact; nodes with higher keys (behind
    /// the robot, further from the goal) stay queued for a later repair.
    pub fn repair(
        &mut self,
        chain: &impl Chain,
        starts: Option<&[Node]>,
        mut changed: impl FnMut(Node),
    ) -> usize {
        let mut preds = Vec::new();
        let mut settled = 0;
        let mut bound = 0u64;
        while let Some(&Reverse((k, n))) = self.queue.peek() {
            if self.queued(n) != Some(k) {
                self.queue.pop();
                continue; // stale entry: re-queued with another key, or removed
            }
            if let Some(starts) = starts {
                if k > bound {
                    // Refresh the bound; stop if the starts are settled below it.
                    let mut consistent = true;
                    bound = u64::MAX;
                    for &s in starts {
                        let (g, rhs) = (self.g(s), self.rhs(s));
                        consistent &= g == rhs;
                        bound = bound.min(key(g.min(rhs)));
                    }
                    if consistent && k > bound {
                        break;
                    }
                }
            }
            self.queue.pop();
            self.dequeue(n);
            settled += 1;
            let (g, rhs) = (self.g(n), self.rhs(n));
            preds.clear();
            chain.predecessors(n, &mut preds);
            if g > rhs {
                self.set(n, Some(rhs), None);
                changed(n);
                // Lowered: a predecessor's lookahead can only fall to this value
                // plus its step; no need to rescan its other successors.
                for &p in &preds {
                    self.lower(p, rhs + chain.weight(p, n));
                }
                continue;
            } else {
                // Raised: forget the old cost and look again.
                self.set(n, Some(f64::INFINITY), None);
                self.touch(chain, n);
            }
            changed(n);
            for &p in &preds {
                self.touch(chain, p);
            }
        }
        settled
    }

    /// Drops stale heap entries (re-queued or removed nodes) once they outnumber
    /// the live ones: with the repair stopped at the robot, entries of nodes
    /// behind it would otherwise pile up for the length of the course.
    fn compact(&mut self) {
        if self.queue.len() > 2 * self.queued_len + 4096 {
            let live: Vec<Reverse<(u64, Node)>> = self
                .queued_s
                .iter()
                .map(|(s, &k)| Reverse((k, Node::Situated(s))))
                .chain(
                    self.queued_i
                        .iter()
                        .map(|(a, &k)| Reverse((k, Node::Instance(a)))),
                )
                .collect();
            self.queue = BinaryHeap::from(live);
        }
    }

    /// Heap entries held (live and stale).
    pub fn heap_len(&self) -> usize {
        self.queue.len()
    }

    /// Nodes waiting in the queue.
    pub fn inconsistent(&self) -> usize {
        self.queued_len
    }
}
