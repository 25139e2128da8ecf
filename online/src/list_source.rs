//! The online planner as a [`ListSource`]: its deployment order and costs to
//! the goal, for publishing the list to a controller process.

use crate::OnlinePlanner;
use stride_core::list_source::{ListSource, SourceEntry};
use stride_core::model::Apex;
use stride_core::plan::PolicyDefinition;
use stride_core::region::TemplateRegions;

/// The online planner's deployment: its order and costs-to-goal.
impl ListSource for OnlinePlanner {
    fn policy_definition(&self) -> &PolicyDefinition {
        &self.config().plan.policy
    }
    fn regions(&self) -> &[TemplateRegions] {
        self.regions()
    }
    fn goal(&self) -> Apex {
        self.goal()
    }
    fn entries(&self) -> Box<dyn Iterator<Item = SourceEntry<'_>> + '_> {
        Box::new(self.deployed().enumerate().map(move |(rank, (key, id))| {
            let a = &self.instantiated()[id];
            SourceEntry {
                policy: id,
                situated_id: a.situated,
                rank: rank as u32,
                cost: key.cost(),
                situated: &self.situated()[a.situated],
                instantiated: a,
            }
        }))
    }
}
