//! What a deployed list's policies are ([`PolicyDefinition`]): the part of the
//! planner's configuration that the controller's domain test (41) depends on,
//! and why one is refused ([`PolicyDefinitionError`]).
//!
//! A controller that runs a list needs these five values and no others — the
//! planner's weights and orders only decide which policies the list holds — so
//! they are their own type, and the configuration fingerprint of `stride-ipc`
//! (`wire::config_fingerprint`) is a function of exactly this type.

use crate::collision::CollisionParams;
use crate::model::{ModelError, Params};
use crate::region::{RegionError, SlipAdjust, TemplateRegions};
use crate::template::{paper_templates, PolicyTemplate};
use thiserror::Error;

/// The policies a plan is made of: the hopper, the segment length, the
/// templates (4) and how their regions are adjusted and pruned. Two lists built
/// from equal definitions are read by the same domain test.
#[derive(Debug, Clone, PartialEq)]
pub struct PolicyDefinition {
    /// The hopper.
    pub params: Params,
    /// Half segment length `l` (the paper's `2l = 0.15 m`).
    pub half_length: f64,
    /// The templates (4); default the paper's twenty (33).
    pub templates: Vec<PolicyTemplate>,
    /// Plan BHop policies for a SLIP runner, with the adjustments of Section VII-A.
    pub slip: Option<SlipAdjust>,
    /// Body–ground collision pruning (issue 4): the nominal flight of every
    /// intermediate goal, and the fall from any apex the controller accepts, must
    /// clear the terrain with the body of this radius and the leg. `None` plans for
    /// the paper's point hopper that passes through walls.
    pub collision: Option<CollisionParams>,
}

impl Default for PolicyDefinition {
    fn default() -> Self {
        PolicyDefinition {
            params: Params::default(),
            half_length: 0.075,
            templates: paper_templates(),
            slip: None,
            collision: Some(CollisionParams::default()),
        }
    }
}

impl PolicyDefinition {
    /// Refuses a definition no region can be built from: hopper parameters that
    /// are not positive, no templates, a half segment length that is not
    /// positive and finite. (Collision parameters are checked where the terrain's
    /// geometry is built.)
    pub fn validate(&self) -> Result<(), PolicyDefinitionError> {
        self.params
            .validate()
            .map_err(PolicyDefinitionError::Params)?;
        if self.templates.is_empty() {
            return Err(PolicyDefinitionError::NoTemplates);
        }
        if !(self.half_length > 0.0 && self.half_length.is_finite()) {
            return Err(PolicyDefinitionError::HalfLength(self.half_length));
        }
        Ok(())
    }

    /// The regions of every template, in order (Section IV, with the SLIP
    /// adjustments of Section VII-A when set), after [`PolicyDefinition::validate`]:
    /// what the planner situates and the controller's domain test reads.
    pub fn template_regions(&self) -> Result<Vec<TemplateRegions>, PolicyDefinitionError> {
        self.validate()?;
        Ok(self
            .templates
            .iter()
            .enumerate()
            .map(|(i, t)| {
                TemplateRegions::with_adjustment(i, *t, self.params, self.half_length, self.slip)
            })
            .collect::<Result<Vec<_>, _>>()?)
    }
}

/// Why a [`PolicyDefinition`] was refused; each message names the value and
/// what it must be, or the template whose regions are empty.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PolicyDefinitionError {
    /// Bad hopper parameters.
    #[error("invalid hopper parameters: {0}")]
    Params(#[source] ModelError),
    /// The template list is empty.
    #[error("invalid planner configuration: no policy templates")]
    NoTemplates,
    /// The half segment length is not positive and finite.
    #[error("invalid planner configuration: half segment length must be positive, got {0}")]
    HalfLength(f64),
    /// A template is malformed or has empty regions
    /// ([`PolicyDefinition::template_regions`] only).
    #[error(transparent)]
    Region(#[from] RegionError),
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::{ConfigError, PlanConfig, PlanError};

    /// Each refused value meets its own variant; the default passes.
    #[test]
    fn a_bad_value_is_refused_by_name() {
        assert_eq!(PolicyDefinition::default().validate(), Ok(()));
        let mut no_templates = PolicyDefinition::default();
        no_templates.templates.clear();
        assert_eq!(
            no_templates.validate(),
            Err(PolicyDefinitionError::NoTemplates)
        );
        for l in [0.0, -0.1, f64::INFINITY] {
            let d = PolicyDefinition {
                half_length: l,
                ..PolicyDefinition::default()
            };
            assert_eq!(d.validate(), Err(PolicyDefinitionError::HalfLength(l)));
        }
        let mut heavy = PolicyDefinition::default();
        heavy.params.mass = -1.0;
        assert!(matches!(
            heavy.validate(),
            Err(PolicyDefinitionError::Params(_))
        ));
    }

    /// A malformed template passes `validate` (it builds nothing) but not
    /// `template_regions`, which names it; the planner reports it as a region
    /// error, a refused value as bad configuration.
    #[test]
    fn a_malformed_template_is_named_when_its_regions_are_built() {
        let mut config = PlanConfig::default();
        let t = &mut config.policy.templates[3];
        t.velocity.lo = t.velocity.hi + 1.0;
        assert_eq!(config.policy.validate(), Ok(()));
        assert!(matches!(
            config.policy.template_regions(),
            Err(PolicyDefinitionError::Region(RegionError::Invalid {
                index: 3,
                ..
            }))
        ));
        assert!(matches!(
            config.template_regions(),
            Err(PlanError::Region(RegionError::Invalid { index: 3, .. }))
        ));
        config.policy.half_length = 0.0;
        assert!(matches!(
            config.template_regions(),
            Err(PlanError::Config(ConfigError::Policy(
                PolicyDefinitionError::HalfLength(_)
            )))
        ));
        let regions = PolicyDefinition::default().template_regions().unwrap();
        assert_eq!(regions.len(), PolicyDefinition::default().templates.len());
        assert!(regions.iter().enumerate().all(|(i, r)| r.index == i));
    }
}
