//! [`ListSource`]: what a deployed policy list is built from — the static
//! [`Plan`] here, the online planner in `stride-online` — read by whoever lays
//! the list out for a controller (the shared-memory list of `stride-ipc`).
//!
//! The trait lives in core, beside the types it names, so that a crate that
//! publishes lists need not depend on the online planner to name it, and the
//! online planner implements it on its own side: the dependencies stay one way
//! (`core` ← `online`, `core` ← `ipc`).

use crate::model::Apex;
use crate::plan::{Plan, PolicyDefinition};
use crate::policy::{InstantiatedPolicy, PolicyId, SituatedId, SituatedPolicy};
use crate::region::TemplateRegions;

/// One entry of a [`ListSource`].
#[derive(Debug, Clone, Copy)]
pub struct SourceEntry<'a> {
    /// Stable id of the instantiated policy.
    pub policy: PolicyId,
    /// Stable id of its situated policy.
    pub situated_id: SituatedId,
    /// Position in the deployment.
    pub rank: u32,
    /// Cost to the goal.
    pub cost: f64,
    /// The situated policy.
    pub situated: &'a SituatedPolicy,
    /// The instantiated policy.
    pub instantiated: &'a InstantiatedPolicy,
}

/// What a policy list is built from: a static [`Plan`], or the
/// online planner (`stride_online::OnlinePlanner`).
pub trait ListSource {
    /// The policies planned with: what a list's configuration fingerprint
    /// covers, and all a controller needs of the planner's configuration.
    fn policy_definition(&self) -> &PolicyDefinition;
    /// Regions of each template, indexed by `SituatedPolicy::template`.
    fn regions(&self) -> &[TemplateRegions];
    /// The global goal.
    fn goal(&self) -> Apex;
    /// The deployed policies, in any order.
    fn entries(&self) -> Box<dyn Iterator<Item = SourceEntry<'_>> + '_>;
}

impl ListSource for Plan {
    fn policy_definition(&self) -> &PolicyDefinition {
        &self.config.policy
    }
    fn regions(&self) -> &[TemplateRegions] {
        &self.regions
    }
    fn goal(&self) -> Apex {
        self.goal
    }
    /// The deployment's order; the cost is the rank (a static plan has no
    /// cost-to-goal).
    fn entries(&self) -> Box<dyn Iterator<Item = SourceEntry<'_>> + '_> {
        Box::new(self.deployment.order.iter().map(move |&id| {
            let a = &self.instantiated[id];
            let rank = self.deployment.rank[id];
            SourceEntry {
                policy: id,
                situated_id: a.situated,
                rank,
                cost: f64::from(rank),
                situated: &self.situated[a.situated],
                instantiated: a,
            }
        }))
    }
}
