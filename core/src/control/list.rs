//! The deployed list as the stride controller reads it, and the static [`Plan`]'s.
//!
//! Fig. 8 needs little of a deployment: the policies near an apex, each with its
//! rank and its domain, in an order the scan can follow. A static plan, the online
//! planner's snapshot and the list in shared memory each store that differently;
//! [`DeployedList`] is what they share, so that the selection, the scan and the
//! recovery are written once, in [`super::StrideController`].

use crate::model::{Apex, Params};
use crate::plan::Plan;
use crate::policy::{PolicyId, SituatedId, SituatedPolicy};
use crate::region::{Box3, TemplateRegions};
use crate::terrain::Terrain;

/// A deployed policy list (Fig. 7's `PolicyList`) as the stride controller of
/// Fig. 8 reads it.
///
/// A *candidate* names one deployed policy. Only the lowest-rank deployed
/// instance of each situated policy can ever be selected (all its instances share
/// one domain), so the box queries may report just those; the in-order walk may
/// report every instance, as Fig. 8's list holds them.
pub trait DeployedList {
    /// A handle on one deployed policy: an id, an index, a borrowed entry.
    type Candidate: Copy;

    /// The model parameters the list was planned with.
    fn params(&self) -> &Params;

    /// The template regions, by template index. A candidate naming a template
    /// beyond them has an empty domain.
    fn regions(&self) -> &[TemplateRegions];

    /// The ground over which the domain test also requires the fall from the apex
    /// to reach the segment first (collision-aware planning), or `None` for the
    /// analytic test (41) alone.
    fn descent_ground(&self) -> Option<&Terrain>;

    /// The ground as the planner knew it when it built the list: where recovery
    /// checks that a fall lands on a policy's flat ground, and where footholds are
    /// read. `None`: no recovery, footholds are the segments.
    fn known_ground(&self) -> Option<&Terrain>;

    /// Calls `f` for every selectable candidate whose domain box contains `z`
    /// (more are allowed: the controller tests each domain).
    fn for_each_containing(&self, z: Apex, f: impl FnMut(Self::Candidate));

    /// Calls `f` for every selectable candidate whose domain box meets `q`
    /// (more are allowed: the controller tests each box).
    fn for_each_meeting(&self, q: &Box3, f: impl FnMut(Self::Candidate));

    /// Every deployed policy in deployed order, lowest rank first: the list Fig. 8
    /// scans.
    fn in_order(&self) -> impl Iterator<Item = Self::Candidate> + '_;

    /// The candidate's position in the deployment; lower is preferred.
    fn rank(&self, c: Self::Candidate) -> u32;

    /// The candidate's situated policy (template, segment, domain box).
    fn situated(&self, c: Self::Candidate) -> SituatedPolicy;

    /// The candidate's stable policy id.
    fn policy(&self, c: Self::Candidate) -> PolicyId;

    /// The candidate's goal apex, world frame.
    fn goal(&self, c: Self::Candidate) -> Apex;

    /// Whether the candidate is a goal policy (its goal is the global goal).
    fn is_goal_policy(&self, c: Self::Candidate) -> bool;
}

/// A plan's candidates: the instance and its situated policy.
impl DeployedList for Plan {
    type Candidate = (PolicyId, SituatedId);

    fn params(&self) -> &Params {
        &self.config.policy.params
    }

    fn regions(&self) -> &[TemplateRegions] {
        &self.regions
    }

    fn descent_ground(&self) -> Option<&Terrain> {
        // Collision pruning planned with the fall; so does the controller.
        self.geometry.as_ref().map(|_| &self.terrain)
    }

    fn known_ground(&self) -> Option<&Terrain> {
        Some(&self.terrain)
    }

    fn for_each_containing(&self, z: Apex, mut f: impl FnMut(Self::Candidate)) {
        let d = &self.deployment;
        d.index
            .for_each_containing(z, |s, _| f((d.first_instance[s], s)));
    }

    fn for_each_meeting(&self, q: &Box3, mut f: impl FnMut(Self::Candidate)) {
        let d = &self.deployment;
        d.index
            .for_each_intersecting(q, |s, _| f((d.first_instance[s], s)));
    }

    fn in_order(&self) -> impl Iterator<Item = Self::Candidate> + '_ {
        self.deployment
            .order
            .iter()
            .map(|&id| (id, self.instantiated[id].situated))
    }

    fn rank(&self, (id, _): Self::Candidate) -> u32 {
        self.deployment.rank[id]
    }

    fn situated(&self, (_, s): Self::Candidate) -> SituatedPolicy {
        self.situated[s]
    }

    fn policy(&self, (id, _): Self::Candidate) -> PolicyId {
        id
    }

    fn goal(&self, (id, _): Self::Candidate) -> Apex {
        self.instantiated[id].goal
    }

    fn is_goal_policy(&self, (id, _): Self::Candidate) -> bool {
        self.instantiated[id].target.is_none()
    }
}
