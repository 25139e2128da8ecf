//! [`ListController`]: the controller's side of the borrowed list, and
//! [`SharedList`], the list as core's [`DeployedList`], so Fig. 8, its scan and
//! recovery on shared memory are core's [`StrideController`]'s.

use super::{config_fingerprint, ListView, PolicyEntry, PolicyListHeader, WireError};
use stride_core::control::DeployedList;
#[cfg(doc)]
use stride_core::control::StrideController;
use stride_core::model::{Apex, Params};
use stride_core::plan::{PolicyDefinition, PolicyDefinitionError};
use stride_core::policy::{PolicyId, SituatedPolicy};
use stride_core::region::{Box3, TemplateRegions};
use stride_core::terrain::Terrain;

/// The controller's side of the list: the template regions built from the same
/// [`PolicyDefinition`] as the planner's, and optionally the terrain for the
/// collision-aware domain test ([`SituatedPolicy::domain_contains_on`](stride_core::policy::SituatedPolicy::domain_contains_on)).
#[derive(Debug, Clone)]
pub struct ListController {
    params: Params,
    regions: Vec<TemplateRegions>,
    fingerprint: u64,
    terrain: Option<Terrain>,
}

impl ListController {
    /// Builds the template regions of `policy` exactly as
    /// [`Plan::build`](stride_core::plan::Plan::build) does
    /// ([`PolicyDefinition::template_regions`], validation included).
    pub fn new(policy: &PolicyDefinition) -> Result<Self, PolicyDefinitionError> {
        Ok(ListController {
            params: policy.params,
            regions: policy.template_regions()?,
            fingerprint: config_fingerprint(policy),
            terrain: None,
        })
    }

    /// Also require that the fall from the apex reaches the entry's segment
    /// before any other ground, as [`Plan::domain_holds`](stride_core::plan::Plan::domain_holds) does with collision
    /// pruning on.
    pub fn with_terrain(mut self, terrain: Terrain) -> Self {
        self.terrain = Some(terrain);
        self
    }

    /// The fingerprint lists must carry.
    pub fn fingerprint(&self) -> u64 {
        self.fingerprint
    }

    /// The template regions.
    pub fn regions(&self) -> &[TemplateRegions] {
        &self.regions
    }

    /// Checks a borrowed list against this controller's configuration.
    pub fn view<'a>(
        &self,
        header: &'a PolicyListHeader,
        entries: &'a [PolicyEntry],
    ) -> Result<ListView<'a>, WireError> {
        ListView::new(header, entries, Some(self.fingerprint))
    }

    /// The borrowed list as core's stride controller reads it
    /// ([`StrideController`]), with this controller's regions and, for the
    /// domain test, its terrain. No ground the planner knew: without
    /// [`SharedList::with_known_ground`] recovery selects nothing.
    pub fn on<'a>(&'a self, view: ListView<'a>) -> SharedList<'a> {
        SharedList {
            controller: self,
            view,
            known: None,
        }
    }
}

/// A list in shared memory as a [`DeployedList`]: candidates are the entries
/// (with their situated policy), only selectable ones near an apex, all of them
/// in rank order for the scan. An entry whose segment is not one, or which names
/// an unknown template, has an empty domain and is never a candidate.
#[derive(Debug, Clone, Copy)]
pub struct SharedList<'a> {
    controller: &'a ListController,
    view: ListView<'a>,
    known: Option<&'a Terrain>,
}

impl<'a> SharedList<'a> {
    /// With the ground the planner knew (the list does not carry it): where
    /// recovery checks a fall's landing and footholds are read.
    pub fn with_known_ground(self, known: Option<&'a Terrain>) -> Self {
        SharedList { known, ..self }
    }

    /// The view.
    pub fn view(&self) -> &ListView<'a> {
        &self.view
    }

    /// The candidate of entry `e`, if its domain can hold anything.
    fn candidate(&self, e: &'a PolicyEntry) -> Option<(&'a PolicyEntry, SituatedPolicy)> {
        let r = self.controller.regions.get(e.template as usize)?;
        let region = self
            .controller
            .terrain
            .as_ref()
            .and_then(|t| t.region_index_at(e.segment_center))
            .unwrap_or(0);
        Some((e, e.situated(r, region)?))
    }
}

impl<'a> DeployedList for SharedList<'a> {
    type Candidate = (&'a PolicyEntry, SituatedPolicy);

    fn params(&self) -> &Params {
        &self.controller.params
    }

    fn regions(&self) -> &[TemplateRegions] {
        &self.controller.regions
    }

    fn descent_ground(&self) -> Option<&Terrain> {
        self.controller.terrain.as_ref()
    }

    fn known_ground(&self) -> Option<&Terrain> {
        self.known
    }

    /// The selectable entries of the segments within the header's reach of
    /// `z.y` whose wire domain box contains `z`: at most (templates × segments in
    /// reach), independent of the list's length.
    fn for_each_containing(&self, z: Apex, mut f: impl FnMut(Self::Candidate)) {
        self.view
            .selectable_near(z.y)
            .filter(|e| e.domain_box().contains(z))
            .filter_map(|e| self.candidate(e))
            .for_each(&mut f);
    }

    fn for_each_meeting(&self, q: &Box3, mut f: impl FnMut(Self::Candidate)) {
        self.view
            .selectable_within(q.y.lo, q.y.hi)
            .filter(|e| e.domain_box().intersects(q))
            .filter_map(|e| self.candidate(e))
            .for_each(&mut f);
    }

    /// Entries are laid out by segment; the scan sorts them by rank first.
    fn in_order(&self) -> impl Iterator<Item = Self::Candidate> + '_ {
        let mut all: Vec<_> = self
            .view
            .entries()
            .iter()
            .filter_map(|e| self.candidate(e))
            .collect();
        all.sort_by_key(|(e, _)| e.rank);
        all.into_iter()
    }

    fn rank(&self, (e, _): Self::Candidate) -> u32 {
        e.rank
    }

    fn situated(&self, (_, s): Self::Candidate) -> SituatedPolicy {
        s
    }

    fn policy(&self, (e, _): Self::Candidate) -> PolicyId {
        e.policy()
    }

    fn goal(&self, (e, _): Self::Candidate) -> Apex {
        e.goal()
    }

    fn is_goal_policy(&self, (e, _): Self::Candidate) -> bool {
        e.is_goal_policy()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The controller refuses a definition the planner would refuse, instead of
    /// building regions from it (it used to skip the planner's validation).
    #[test]
    fn a_definition_the_planner_refuses_builds_no_controller() {
        let flat = PolicyDefinition {
            half_length: 0.0,
            ..PolicyDefinition::default()
        };
        assert!(matches!(
            ListController::new(&flat),
            Err(PolicyDefinitionError::HalfLength(_))
        ));
        let mut massless = PolicyDefinition::default();
        massless.params.mass = 0.0;
        assert!(matches!(
            ListController::new(&massless),
            Err(PolicyDefinitionError::Params(_))
        ));
        let c = ListController::new(&PolicyDefinition::default()).expect("default");
        assert_eq!(
            c.regions().len(),
            PolicyDefinition::default().templates.len()
        );
        assert_eq!(
            c.fingerprint(),
            config_fingerprint(&PolicyDefinition::default())
        );
    }
}
