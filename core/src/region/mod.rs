//! Domain and feasible-goal regions of BHop stride policy templates
//! (Appendices A and B), as exact membership tests with bounding boxes.
//!
//! Regions are computed once per template in **template-local** coordinates: the
//! segment is centred at `y = 0` on ground of height `0` (so the virtual ground is
//! at `z = ρ0`). Situating a template on a segment `(p_y, h)` (8) shifts them by
//! `(p_y, h)` in `(y, z)`; see [`crate::policy`].

mod bbox;
mod domain;
mod goal;
mod touchdown;

pub use bbox::Box3;
pub use goal::GoalVelocitySet;
pub use touchdown::TouchdownVelocitySet;

use crate::model::{Apex, Params};
use crate::template::PolicyTemplate;
use thiserror::Error;

/// Why a template's regions cannot be built.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum RegionError {
    /// No apex state satisfies the template's energy and velocity ranges.
    #[error("template {index}: the domain is empty (no speed in R_V fits the energy range R_E)")]
    EmptyDomain {
        /// Template index.
        index: usize,
    },
    /// No apex is reachable from every domain point (6).
    #[error("template {index}: the feasible goal region is empty")]
    EmptyGoal {
        /// Template index.
        index: usize,
    },
    /// A template parameter is malformed.
    #[error("template {index}: {what}")]
    Invalid {
        /// Template index.
        index: usize,
        /// What is wrong.
        what: String,
    },
}

/// A template together with its regions, ready to be situated.
#[derive(Debug, Clone)]
pub struct TemplateRegions {
    /// Index of the template in the planner's template list.
    pub index: usize,
    /// The template Φ.
    pub template: PolicyTemplate,
    /// Model parameters the regions were computed for.
    pub params: Params,
    /// Half segment length `l`, m.
    pub half_length: f64,
    /// The set of touchdown velocities of domain points.
    pub touchdown: TouchdownVelocitySet,
    /// The set of liftoff velocities of feasible goals.
    pub goal_velocities: GoalVelocitySet,
    /// Bounding box of the domain, template-local.
    pub domain_box: Box3,
    /// Bounding box of the feasible goal region, template-local.
    pub goal_box: Box3,
}

impl TemplateRegions {
    /// Computes the regions of `template` for a hopper `params` on segments of
    /// half-length `half_length`.
    ///
    /// # Complexity
    /// Dominated by sampling the goal-velocity set for its bounding box
    /// (`O(n²)` with a fixed `n = 256`): about a millisecond per template.
    pub fn new(
        index: usize,
        template: PolicyTemplate,
        params: Params,
        half_length: f64,
    ) -> Result<Self, RegionError> {
        let bad = |what: &str| RegionError::Invalid {
            index,
            what: what.to_string(),
        };
        let finite = [
            template.energy.lo,
            template.energy.hi,
            template.velocity.lo,
            template.velocity.hi,
            template.controls.dy.lo,
            template.controls.dy.hi,
            template.controls.theta.lo,
            template.controls.theta.hi,
            template.controls.k.lo,
            template.controls.k.hi,
            half_length,
        ];
        if finite.iter().any(|v| !v.is_finite()) {
            return Err(bad("a limit is not a finite number"));
        }
        if template.energy.lo < 0.0 || template.energy.lo > template.energy.hi {
            return Err(bad("R_E must be an interval of non-negative energies"));
        }
        if template.velocity.lo > template.velocity.hi {
            return Err(bad("R_V must have lo <= hi"));
        }
        let c = template.controls;
        if !(0.0 < c.k.lo && c.k.lo < 1.0 && 1.0 < c.k.hi) {
            return Err(bad("k limits must satisfy 0 < k_l < 1 < k_u"));
        }
        if c.theta.width() >= std::f64::consts::PI
            || c.theta.lo < -std::f64::consts::FRAC_PI_2 - 1e-12
        {
            return Err(bad(
                "θ limits must lie in [−π/2, π/2 + π) and span less than π",
            ));
        }
        if c.dy.width() < 2.0 * half_length {
            return Err(bad("Δy range must be at least the segment length 2l"));
        }
        let touchdown = TouchdownVelocitySet::new(&template, &params)
            .ok_or(RegionError::EmptyDomain { index })?;
        let goal_velocities =
            GoalVelocitySet::new(&template, &touchdown).ok_or(RegionError::EmptyGoal { index })?;
        let domain_box = domain::bounding_box(&template, &params, half_length);
        let goal_box = goal::bounding_box(&goal_velocities, &template, &params, half_length);
        Ok(TemplateRegions {
            index,
            template,
            params,
            half_length,
            touchdown,
            goal_velocities,
            domain_box,
            goal_box,
        })
    }

    /// Domain membership (5)/(41), template-local apex.
    pub fn domain_contains(&self, z: Apex) -> bool {
        domain::contains(&self.template, &self.params, self.half_length, z)
    }

    /// Distance-to-boundary measure `d_g` of (34) for a template-local apex inside
    /// the domain (negative outside). See [`domain::margin`] for how it is computed.
    pub fn domain_margin(&self, z: Apex) -> f64 {
        domain::margin(&self.template, &self.params, self.half_length, z)
    }

    /// Feasible goal membership (6)/Appendix B, template-local apex.
    pub fn goal_contains(&self, z: Apex) -> bool {
        goal::contains(self, z)
    }

    /// The liftoff-position interval of feasible goals, template-local:
    /// `y_lo ∈ [l + d_l, −l + d_u]` (49)–(50).
    pub fn liftoff_interval(&self) -> (f64, f64) {
        let d = self.template.controls.dy;
        (self.half_length + d.lo, -self.half_length + d.hi)
    }
}
