//! Backward chaining: every policy's cost-to-goal, repaired incrementally in the
//! manner of LPA* (Koenig & Likhachev), over the factored prepares graph.
//!
//! # Costs
//! The cost is the number of strides to the goal; the safety measure (34) is only
//! the tie-break of the deployment order (see [`crate::planner`]). Over the
//! factored [`stride_core::prepares::PreparesGraph`]:
//!
//! * instance `a`: `c(a) = 0` for a goal policy, else `1 + min { c(s) : goal(a) ∈ D(s) }`;
//! * situated `s`: `c(s) = min { c(b) : b instantiates s }`, and, for a policy at the
//!   frontier of the known ground (it may prepare domains not yet sensed), also
//!   its provisional cost-to-go, an admissible (never too high) estimate.
//!
//! The repair's nodes are situated policies only: substituting the first line in the
//! second, `c(s) = min(h(s), min_b [goal policy ? 0 : 1 + min_{goal(b) ∈ D(t)} c(t)])`,
//! a graph on situated policies with unit steps, whose instance costs are read off
//! their domains' ([`crate::planner`] keeps them for the deployment keys).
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
//!
//! Two things keep a settle cheap. Costs are whole strides, so the queue is an
//! array of buckets, one per cost. And each node counts the successors attaining
//! its `rhs` (its *support*): with unit steps, ties are the rule, and a raised
//! successor changes a predecessor's `rhs` only if it was the last of them, so
//! only then is the predecessor's lookahead scanned again.

use slotmap::SecondaryMap;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use stride_core::policy::SituatedId;

/// A node of the cost graph: a situated policy.
pub type Node = SituatedId;

/// Every step (one stride) costs this: `rhs(p) ≤ STEP + g(n)` for a successor `n`.
const STEP: f64 = 1.0;

/// What the repair needs to know of the graph.
pub trait Chain {
    /// The lookahead `rhs(n)` from the current costs `g`, and its support: how many
    /// (instance, successor) pairs, or provisional costs, attain it.
    fn lookahead(&self, n: Node, g: &Costs) -> (f64, u32);
    /// The nodes whose lookahead reads `g(n)`, once per pair counted in its support.
    fn predecessors(&self, n: Node, out: &mut Vec<Node>);
}

/// Order-preserving key of a non-negative cost (`f64::INFINITY` included).
fn key(c: f64) -> u64 {
    debug_assert!(c >= 0.0);
    c.to_bits()
}

/// Costs are whole strides (every step costs 1, provisional costs are whole
/// numbers): the queue is an array of buckets, one per cost, with O(1) push and
/// pop. A key that is not a whole number below [`BUCKETS`] goes to an ordered
/// overflow heap, so any cost stays correct.
#[derive(Debug, Clone, Default)]
struct BucketQueue {
    buckets: Vec<Vec<Node>>,
    /// Lowest bucket that may be non-empty.
    low: usize,
    in_buckets: usize,
    overflow: BinaryHeap<Reverse<(u64, Node)>>,
}

/// Whole-stride costs held in buckets; costs of more strides than this (a course
/// of thousands of kilometres) go to the overflow heap.
const BUCKETS: usize = 1 << 16;

impl BucketQueue {
    fn bucket(k: u64) -> Option<usize> {
        let c = f64::from_bits(k);
        (c.fract() == 0.0 && c < BUCKETS as f64).then_some(c as usize)
    }

    fn len(&self) -> usize {
        self.in_buckets + self.overflow.len()
    }

    fn push(&mut self, k: u64, n: Node) {
        match Self::bucket(k) {
            Some(b) => {
                if b >= self.buckets.len() {
                    self.buckets.resize_with(b + 1, Vec::new);
                }
                self.buckets[b].push(n);
                self.low = self.low.min(b);
                self.in_buckets += 1;
            }
            None => self.overflow.push(Reverse((k, n))),
        }
    }

    /// The lowest entry, without removing it.
    fn peek(&mut self) -> Option<(u64, Node)> {
        while self.low < self.buckets.len() && self.buckets[self.low].is_empty() {
            self.low += 1;
        }
        let from_buckets = self
            .buckets
            .get(self.low)
            .and_then(|b| b.last())
            .map(|&n| ((self.low as f64).to_bits(), n));
        let from_overflow = self.overflow.peek().map(|Reverse(e)| *e);
        match (from_buckets, from_overflow) {
            (Some(a), Some(b)) if b.0 < a.0 => Some(b),
            (Some(a), _) => Some(a),
            (None, b) => b,
        }
    }

    /// Removes the entry [`BucketQueue::peek`] returned.
    fn pop(&mut self, k: u64) {
        match Self::bucket(k) {
            Some(b) => {
                self.buckets[b].pop();
                self.in_buckets -= 1;
            }
            None => {
                self.overflow.pop();
            }
        }
    }

    fn rebuild(&mut self, live: impl Iterator<Item = (u64, Node)>) {
        for b in &mut self.buckets {
            b.clear();
        }
        self.in_buckets = 0;
        self.low = 0;
        self.overflow.clear();
        for (k, n) in live {
            self.push(k, n);
        }
    }
}

/// One node's costs and queue key, kept together (the repair reads all three).
#[derive(Debug, Clone, Copy)]
struct Entry {
    g: f64,
    rhs: f64,
    /// Successors attaining `rhs`: a raised successor changes `rhs` only when it
    /// was the last of them.
    support: u32,
    queued: Option<u64>,
}

const UNKNOWN: Entry = Entry {
    g: f64::INFINITY,
    rhs: f64::INFINITY,
    support: 0,
    queued: None,
};

/// Costs and the queue of inconsistent nodes.
#[derive(Debug, Clone, Default)]
pub struct Costs {
    nodes: SecondaryMap<SituatedId, Entry>,
    queue: BucketQueue,
    queued_len: usize,
}

impl Costs {
    fn entry(&self, n: Node) -> Entry {
        self.nodes.get(n).copied().unwrap_or(UNKNOWN)
    }

    fn entry_mut(&mut self, n: Node) -> &mut Entry {
        if !self.nodes.contains_key(n) {
            self.nodes.insert(n, UNKNOWN);
        }
        &mut self.nodes[n]
    }

    fn queued(&self, n: Node) -> Option<u64> {
        self.entry(n).queued
    }

    fn enqueue(&mut self, n: Node, k: u64) -> Option<u64> {
        let old = self.entry_mut(n).queued.replace(k);
        self.queued_len += usize::from(old.is_none());
        old
    }

    fn dequeue(&mut self, n: Node) {
        let old = self.nodes.get_mut(n).and_then(|e| e.queued.take());
        self.queued_len -= usize::from(old.is_some());
    }

    /// The settled cost of `n` (`INFINITY` if unknown or unreachable).
    pub fn g(&self, n: Node) -> f64 {
        self.entry(n).g
    }

    fn rhs(&self, n: Node) -> f64 {
        self.entry(n).rhs
    }

    fn set(&mut self, n: Node, g: Option<f64>, rhs: Option<f64>) {
        let e = self.entry_mut(n);
        if let Some(g) = g {
            e.g = g;
        }
        if let Some(r) = rhs {
            e.rhs = r;
        }
    }

    /// Forgets a removed node (its neighbours must be [`Costs::touch`]ed).
    pub fn remove(&mut self, n: Node) {
        let old = self.nodes.remove(n);
        self.queued_len -= usize::from(old.is_some_and(|e| e.queued.is_some()));
    }

    /// Recomputes `rhs(n)` and queues `n` if it became inconsistent (UpdateVertex).
    pub fn touch(&mut self, chain: &impl Chain, n: Node) {
        let la = chain.lookahead(n, self);
        self.touch_with(n, la);
    }

    /// [`Costs::touch`] with the lookahead `(rhs, support)` of `n` already computed
    /// (against the current costs): touches of many nodes can compute theirs in
    /// parallel first, as a touch changes no `g`.
    pub fn touch_with(&mut self, n: Node, (rhs, support): (f64, u32)) {
        let e = self.entry_mut(n);
        e.rhs = rhs;
        e.support = support;
        let g = e.g;
        if g == rhs {
            self.dequeue(n);
        } else {
            let k = key(g.min(rhs));
            if self.enqueue(n, k) != Some(k) {
                self.queue.push(k, n);
                self.compact();
            }
        }
    }

    /// `rhs(n) = min(rhs(n), candidate)`, queued if that makes `n` inconsistent.
    fn lower(&mut self, n: Node, candidate: f64) {
        let e = self.entry_mut(n);
        if candidate == e.rhs && candidate.is_finite() {
            e.support += 1; // the lowered successor now attains it too
        }
        if candidate < e.rhs {
            e.rhs = candidate;
            e.support = 1;
            let g = e.g;
            if g != candidate {
                let k = key(g.min(candidate));
                if self.enqueue(n, k) != Some(k) {
                    self.queue.push(k, n);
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
        while let Some((k, n)) = self.queue.peek() {
            if self.queued(n) != Some(k) {
                self.queue.pop(k);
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
            self.queue.pop(k);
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
                    self.lower(p, rhs + STEP);
                }
                continue;
            }
            // Raised: forget the old cost and look again.
            self.set(n, Some(f64::INFINITY), None);
            self.touch(chain, n);
            changed(n);
            for &p in &preds {
                // rhs is always exact, so n attained a predecessor's rhs iff the
                // old step through n equals it; it changes only if n was the last.
                let step = g + STEP;
                let e = self.entry_mut(p);
                if e.rhs < step {
                    continue;
                }
                if e.rhs == step && e.support > 1 {
                    e.support -= 1;
                    continue;
                }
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
            let live: Vec<(u64, Node)> = self
                .nodes
                .iter()
                .filter_map(|(s, e)| e.queued.map(|k| (k, s)))
                .collect();
            self.queue.rebuild(live.into_iter());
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
