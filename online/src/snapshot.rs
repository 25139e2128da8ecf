//! Versioned, immutable snapshots of the deployed policy list, as the stride
//! controller (Fig. 8, `stride_core::control::StrideController`) reads them.
//!
//! A snapshot is what the runtime publishes to its subscribers (and what the IPC
//! layer lays out in shared memory): entries in deployed order (each deployed
//! situated policy's first instance), a domain index for the lookup, and the
//! known terrain they were planned on (the controller checks that a fall reaches a
//! policy's segment, as the static controller does).

use std::sync::Arc;
use stride_core::control::DeployedList;
use stride_core::index::BoxIndex;
use stride_core::model::{Apex, Params};
use stride_core::policy::{PolicyId, SituatedId, SituatedPolicy};
use stride_core::region::{Box3, TemplateRegions};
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
}

/// Candidates are ranks: an entry's position in the list.
impl DeployedList for PolicyList {
    type Candidate = u32;

    fn params(&self) -> &Params {
        &self.params
    }

    fn regions(&self) -> &[TemplateRegions] {
        &self.regions
    }

    fn descent_ground(&self) -> Option<&Terrain> {
        self.terrain.as_deref().filter(|_| self.check_descent)
    }

    fn known_ground(&self) -> Option<&Terrain> {
        self.terrain.as_deref()
    }

    fn for_each_containing(&self, z: Apex, mut f: impl FnMut(u32)) {
        self.index.for_each_containing(z, |i, _| f(i));
    }

    fn for_each_meeting(&self, q: &Box3, mut f: impl FnMut(u32)) {
        self.index.for_each_intersecting(q, |i, _| f(i));
    }

    fn in_order(&self) -> impl Iterator<Item = u32> + '_ {
        0..self.entries.len() as u32
    }

    fn rank(&self, i: u32) -> u32 {
        i
    }

    fn situated(&self, i: u32) -> SituatedPolicy {
        self.entries[i as usize].situated
    }

    fn policy(&self, i: u32) -> PolicyId {
        self.entries[i as usize].policy
    }

    fn goal(&self, i: u32) -> Apex {
        self.entries[i as usize].goal
    }

    fn is_goal_policy(&self, i: u32) -> bool {
        self.entries[i as usize].is_goal_policy
    }
}
