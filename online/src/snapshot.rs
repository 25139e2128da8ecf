//! Versioned, immutable snapshots of the deployed policy list, and the stride
//! controller (Fig. 8) over one.
//!
//! A snapshot is what the runtime publishes to its subscribers (and what the IPC
//! layer lays out in shared memory): entries in deployed order (each deployed
//! situated policy's first instance), a domain index for the lookup, and the
//! known terrain they were planned on (the controller checks that a fall reaches a
//! policy's segment, as the static controller does).

use std::sync::Arc;
use stride_core::control::Selection;
use stride_core::index::BoxIndex;
use stride_core::model::{Apex, Params};
use stride_core::policy::{PolicyId, SituatedId, SituatedPolicy};
use stride_core::region::{Box3, TemplateRegions};
use stride_core::template::Interval;
use stride_core::terrain::Terrain;

/// One deployed policy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ListEntry {
    /// Stable id of the instantiated policy.
    pub policy: PolicyId,
    /// Stable id of its situated policy.
    pub situated_id: SituatedId,
    /// The situated policy (template, segment, boxes).
    pub situated: SituatedPolicy,
    /// Its goal apex.
    pub goal: Apex,
    /// Cost-to-goal, strides (provisional costs included).
    pub cost: f64,
    /// Safety (34).
    pub safety: f64,
    /// Whether its goal is the global goal.
    pub is_goal_policy: bool,
}

/// An immutable policy list; see the [module docs](self).
#[derive(Debug, Clone)]
pub struct PolicyList {
    /// Version: increases with every update of the planner.
    pub version: u64,
    /// The global goal.
    pub goal: Apex,
    /// Entries in deployed order; an entry's position is its rank.
    pub entries: Vec<ListEntry>,
    index: BoxIndex<u32>,
    terrain: Option<Arc<Terrain>>,
    regions: Arc<Vec<TemplateRegions>>,
    params: Params,
    check_descent: bool,
}

impl PolicyList {
    /// A list over `entries` (in deployed order).
    pub fn new(
        version: u64,
        goal: Apex,
        entries: Vec<ListEntry>,
        terrain: Option<Arc<Terrain>>,
        regions: Arc<Vec<TemplateRegions>>,
        params: Params,
        check_descent: bool,
    ) -> Self {
        let mut index = BoxIndex::default();
        for (i, e) in entries.iter().enumerate() {
            index.insert(i as u32, e.situated.domain_box());
        }
        PolicyList {
            version,
            goal,
            entries,
            index,
            terrain,
            regions,
            params,
            check_descent,
        }
    }

    /// The terrain the list was planned on.
    pub fn terrain(&self) -> Option<&Arc<Terrain>> {
        self.terrain.as_ref()
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether the list is empty.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    fn holds(&self, e: &ListEntry, z: Apex) -> bool {
        let r = &self.regions[e.situated.template()];
        match (&self.terrain, self.check_descent) {
            (Some(t), true) => e.situated.domain_contains_on(r, t, z),
            _ => e.situated.domain_contains(r, z),
        }
    }

    fn selection(&self, rank: u32) -> Selection {
        let e = &self.entries[rank as usize];
        Selection {
            policy: e.policy,
            rank,
            goal: e.goal,
            segment: e.situated.segment(),
            template: e.situated.template(),
            is_goal_policy: e.is_goal_policy,
        }
    }

    /// The first entry whose domain holds `z` (Fig. 8), via the domain index.
    pub fn select(&self, z: Apex) -> Option<Selection> {
        z.check_finite().ok()?;
        let mut best: Option<u32> = None;
        self.index.for_each_containing(z, |i, _| {
            if best.is_some_and(|b| b <= i) {
                return;
            }
            if self.holds(&self.entries[i as usize], z) {
                best = Some(i);
            }
        });
        best.map(|i| self.selection(i))
    }

    /// Fig. 8 as written: the first entry in order whose domain holds `z`.
    pub fn select_by_scan(&self, z: Apex) -> Option<Selection> {
        z.check_finite().ok()?;
        (0..self.entries.len() as u32)
            .find(|&i| self.holds(&self.entries[i as usize], z))
            .map(|i| self.selection(i))
    }

    /// [`PolicyList::select`], else the entry whose domain `z` is nearest to
    /// within `eps` whose ground the fall from `z` reaches, as
    /// `stride_core::control::StrideController::select_with_recovery`.
    pub fn select_with_recovery(&self, z: Apex, eps: f64) -> Option<Selection> {
        if let Some(s) = self.select(z) {
            return Some(s);
        }
        if eps.is_nan() || eps <= 0.0 {
            return None;
        }
        let q = Box3 {
            y: Interval::new(z.y - eps, z.y + eps),
            z: Interval::new(z.z - eps, z.z + eps),
            ydot: Interval::new(z.ydot - eps, z.ydot + eps),
        };
        let mut best: Option<(f64, u32)> = None;
        self.index.for_each_intersecting(&q, |i, _| {
            let e = &self.entries[i as usize];
            let m = e
                .situated
                .domain_margin(&self.regions[e.situated.template()], z);
            let better = best.is_none_or(|(bm, bi)| m > bm || (m == bm && i < bi));
            let lands = self
                .terrain
                .as_ref()
                .is_some_and(|t| e.situated.descent_reaches_its_ground(&self.params, t, z));
            if m > -eps && better && lands {
                best = Some((m, i));
            }
        });
        best.map(|(_, i)| self.selection(i))
    }
}
