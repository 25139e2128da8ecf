//! What the planner is built from ([`PlanConfig`]: a [`PolicyDefinition`] and
//! the planner's knobs), and why a configuration is refused ([`ConfigError`]).

#[cfg(doc)]
use super::Plan;
use super::{PlanError, PolicyDefinition, PolicyDefinitionError};
use crate::deploy::PickBest;
use crate::region::TemplateRegions;
use crate::robust::Disturbance;
use crate::safety::SafetyWeights;
use crate::terrain::Segment;
use thiserror::Error;

/// Largest component of the disturbance bound `δ` (m, m, m/s): every instance's
/// robust cost looks up the cells its goal's δ-box can meet, so their number grows
/// with `δ`. At 10 (ten leg lengths) `stride plan` on `rough-10m` took 2.8 s
/// against 1.6 s at the default `δ`; a bound that large already covers the course.
pub const MAX_DISTURBANCE: f64 = 10.0;

/// What the planner is built from: the policies ([`PolicyDefinition`], all a
/// controller needs) and the knobs that decide which of them the plan deploys
/// and in what order.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanConfig {
    /// The hopper, the segment length, the templates and their adjustments.
    pub policy: PolicyDefinition,
    /// Weights of the safety measure (34).
    pub weights: SafetyWeights,
    /// How candidate pairs of regions are found.
    pub broad_phase: BroadPhase,
    /// How the deployment orders policies.
    pub pick_best: PickBest,
    /// Pairs whose best intermediate goal lies closer than this to the prepared
    /// domain's boundary (`d_g` of (34)) are not instantiated: such a goal is missed
    /// by any disturbance. 0 keeps every pair, as the paper; the default, 1 cm,
    /// drops 8 % of the instances on `rough-10m` but only 3 of its 4 870
    /// global-domain starts, and on `well-14m` lifts BHop success under sensor
    /// noise from 5 % to 98 %.
    pub min_goal_margin: f64,
    /// Saturate `d_e` of (34) at this distance, m. `None` (the default) is the
    /// paper's measure. The online planner needs a cap: without one, revealing the
    /// far end of a long platform changes `d_e`, hence the safety, of every policy
    /// on it, and an update's cost would follow the platform's length instead of
    /// the change. Past a metre of flat ground on both sides no stride can tell.
    pub edge_distance_cap: Option<f64>,
    /// The bound `δ` on one stride's arrival error that the robust `pickbest`
    /// ([`PickBest::Robust`]) orders by.
    pub disturbance: Disturbance,
    /// Half-width of the success box around the goal, in every apex coordinate
    /// (the runner's goal tolerance): situated policies whose feasible goal region
    /// meets it are goal policies ([`crate::goal_set`]). 0 is the paper's test.
    pub goal_tolerance: f64,
    /// Bound on the horizontal acceleration a disturbance applies in flight,
    /// m/s² either way. The first descent from a start is beyond any control, so
    /// the robust domain ([`super::Plan::descent_is_robust`]) leaves out the
    /// starts whose fall a push this large moves off its flat stretch. The default,
    /// 0.2, is the paper's wind (Section VI-C); 0 keeps every start of the
    /// deployed domains.
    pub wind_bound: f64,
}

/// How the planner finds the pairs of regions to compare.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BroadPhase {
    /// Through the bounding-box index (Section V-A): linear in terrain length.
    #[default]
    Indexed,
    /// Every pair of situated policies goes to the exact comparison, and every
    /// goal is tested against every domain: quadratic. The baseline the index is
    /// measured against.
    AllPairs,
}

impl Default for PlanConfig {
    fn default() -> Self {
        PlanConfig {
            policy: PolicyDefinition::default(),
            weights: SafetyWeights::default(),
            broad_phase: BroadPhase::default(),
            pick_best: PickBest::default(),
            min_goal_margin: 0.01,
            edge_distance_cap: None,
            disturbance: Disturbance::default(),
            goal_tolerance: 0.05,
            wind_bound: 0.2,
        }
    }
}

impl PlanConfig {
    /// `segment` with its `d_e` saturated at [`PlanConfig::edge_distance_cap`].
    pub fn capped(&self, mut segment: Segment) -> Segment {
        if let Some(cap) = self.edge_distance_cap {
            segment.edge_distance = segment.edge_distance.min(cap);
        }
        segment
    }

    /// Refuses a configuration the planner cannot plan with: a policy definition
    /// [`PolicyDefinition::validate`] refuses, NaN or negative margins, weights,
    /// tolerances and bounds (a NaN margin would silently drop every pair).
    /// [`Plan::build`] and the online planner call it, through
    /// [`PlanConfig::template_regions`].
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.policy.validate()?;
        let nonneg = |what: &'static str, value: f64| {
            if value.is_finite() && value >= 0.0 {
                Ok(())
            } else {
                Err(ConfigError::NotFiniteNonNegative { what, value })
            }
        };
        nonneg("the minimum goal margin", self.min_goal_margin)?;
        nonneg("the safety weight w_e", self.weights.edge)?;
        nonneg("the safety weight w_g", self.weights.goal)?;
        nonneg("the wind bound", self.wind_bound)?;
        if let PickBest::SafetyLessDepth(w) = self.pick_best {
            if !w.is_finite() {
                return Err(ConfigError::DepthWeight(w));
            }
        }
        let d = self.disturbance;
        if !(d.is_valid() && [d.y, d.z, d.ydot].iter().all(|v| *v <= MAX_DISTURBANCE)) {
            return Err(ConfigError::Disturbance(d));
        }
        if !(self.goal_tolerance.is_finite() && self.goal_tolerance >= 0.0) {
            return Err(ConfigError::GoalTolerance(self.goal_tolerance));
        }
        if let Some(cap) = self.edge_distance_cap {
            if cap.is_nan() || cap <= 0.0 {
                return Err(ConfigError::EdgeDistanceCap(cap));
            }
        }
        Ok(())
    }

    /// The regions of every template ([`PolicyDefinition::template_regions`]),
    /// after the whole configuration passed [`PlanConfig::validate`].
    pub fn template_regions(&self) -> Result<Vec<TemplateRegions>, PlanError> {
        self.validate()?;
        Ok(self.policy.template_regions()?)
    }
}

/// A refused policy definition as [`Plan::build`] reports it: a template whose
/// regions are empty stays [`PlanError::Region`], a refused value is bad
/// configuration ([`ConfigError::Policy`]).
impl From<PolicyDefinitionError> for PlanError {
    fn from(e: PolicyDefinitionError) -> Self {
        match e {
            PolicyDefinitionError::Region(r) => PlanError::Region(r),
            e => PlanError::Config(ConfigError::Policy(e)),
        }
    }
}

/// Why [`PlanConfig::validate`] refused a configuration; each message names the
/// value and what it must be.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// A refused policy definition (hopper parameters, templates, segment
    /// length; never [`PolicyDefinitionError::Region`], which
    /// [`PlanConfig::validate`] does not build).
    #[error(transparent)]
    Policy(#[from] PolicyDefinitionError),
    /// A margin or weight that must be a finite number ≥ 0.
    #[error("invalid planner configuration: {what} must be a finite number ≥ 0, got {value}")]
    NotFiniteNonNegative {
        /// Which value.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// A distance that must be ≥ 0 (infinity allowed: "no limit").
    #[error("invalid planner configuration: {what} must be ≥ 0, got {value}")]
    Negative {
        /// Which value.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// The depth weight of [`PickBest::SafetyLessDepth`] is not finite.
    #[error("invalid planner configuration: the depth weight must be a finite number, got {0}")]
    DepthWeight(f64),
    /// The disturbance bound is not finite, non-negative and at most [`MAX_DISTURBANCE`].
    #[error(
        "invalid planner configuration: the disturbance bound must be finite, non-negative and at most {MAX_DISTURBANCE}, got {0:?}"
    )]
    Disturbance(Disturbance),
    /// The goal tolerance is not finite and non-negative.
    #[error("invalid planner configuration: the goal tolerance must be finite and non-negative, got {0}")]
    GoalTolerance(f64),
    /// The edge-distance cap is not positive.
    #[error("invalid planner configuration: edge distance cap must be positive, got {0}")]
    EdgeDistanceCap(f64),
}
