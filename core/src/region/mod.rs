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
pub mod slip;
mod touchdown;

pub use bbox::Box3;
pub use goal::GoalVelocitySet;
pub use slip::{ShiftLimits, SlipAdjust};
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
    /// The SLIP adjustments (35)–(37), when planning BHop policies for a SLIP runner.
    pub slip: Option<SlipAdjust>,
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
        Self::with_adjustment(index, template, params, half_length, None)
    }

    /// As [`TemplateRegions::new`], with the SLIP adjustments of Section VII-A.
    pub fn with_adjustment(
        index: usize,
        template: PolicyTemplate,
        params: Params,
        half_length: f64,
        slip: Option<SlipAdjust>,
    ) -> Result<Self, RegionError> {
        check_template(index, &template, half_length)?;
        let touchdown = TouchdownVelocitySet::new(&template, &params)
            .ok_or(RegionError::EmptyDomain { index })?;
        let goal_velocities =
            GoalVelocitySet::new(&template, &touchdown).ok_or(RegionError::EmptyGoal { index })?;
        let liftoff_hull = match &slip {
            Some(s) => s.liftoff_hull(&template, half_length, goal_velocities.bbox.0),
            None => (
                half_length + template.controls.dy.lo,
                -half_length + template.controls.dy.hi,
            ),
        };
        if liftoff_hull.0 > liftoff_hull.1 {
            return Err(RegionError::EmptyGoal { index });
        }
        let domain_box = domain_box(&template, &params, half_length, slip.as_ref());
        let goal_box = goal::bounding_box(&goal_velocities, liftoff_hull, &params);
        Ok(TemplateRegions {
            index,
            template,
            params,
            half_length,
            touchdown,
            goal_velocities,
            domain_box,
            goal_box,
            slip,
        })
    }

    /// Domain membership (5)/(41), template-local apex.
    pub fn domain_contains(&self, z: Apex) -> bool {
        domain::contains(
            &self.template,
            &self.params,
            self.half_length,
            self.toe_offset(z.ydot),
            z,
        )
    }

    /// How far ahead of the BHop touchdown point the foot lands: 0 for BHop, `Y` of
    /// (37) for SLIP.
    pub fn toe_offset(&self, ydot: f64) -> f64 {
        self.slip.map_or(0.0, |s| s.toe_offset(ydot))
    }

    /// Distance-to-boundary measure `d_g` of (34) for a template-local apex inside
    /// the domain (negative outside). Computed by `region::domain::margin`, whose docs say how.
    pub fn domain_margin(&self, z: Apex) -> f64 {
        domain::margin(
            &self.template,
            &self.params,
            self.half_length,
            self.slip.as_ref(),
            z,
        )
    }

    /// Feasible goal membership (6)/Appendix B, template-local apex.
    pub fn goal_contains(&self, z: Apex) -> bool {
        goal::contains(self, z)
    }

    /// The bounding rectangle `((y_lo, y_hi), (z_lo, z_hi))` of the domain's cross
    /// section at speed `ydot`, template-local; `None` if the section is empty. For
    /// figures (like the paper's Fig. 13).
    pub fn domain_section(&self, ydot: f64) -> Option<((f64, f64), (f64, f64))> {
        let (t, p, l) = (&self.template, &self.params, self.half_length);
        if !t.velocity.contains(ydot) {
            return None;
        }
        let ke = 0.5 * p.mass * ydot * ydot;
        let z0 = ((t.energy.lo - ke) / (p.mass * p.g)).max(0.0);
        let z1 = (t.energy.hi - ke) / (p.mass * p.g);
        if z1 < z0 {
            return None;
        }
        let fall = |zeta: f64| ydot * (2.0 * zeta / p.g).sqrt() + self.toe_offset(ydot);
        let (f0, f1) = (fall(z0), fall(z1));
        Some((
            (-l - f0.max(f1), l - f0.min(f1)),
            (p.rho0 + z0, p.rho0 + z1),
        ))
    }

    /// The bounding rectangle of the feasible goal region's cross section at speed
    /// `ydot`, template-local, by scanning the goal-velocity set; `None` if empty.
    pub fn goal_section(&self, ydot: f64) -> Option<((f64, f64), (f64, f64))> {
        let p = &self.params;
        let (_, vz) = self.goal_velocities.bbox;
        let (a, b) = self.liftoff_interval(ydot);
        let n = 200;
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..=n {
            let w = vz.lo + vz.width() * i as f64 / n as f64;
            if self.goal_velocities.contains([ydot, w]) {
                lo = lo.min(w);
                hi = hi.max(w);
            }
        }
        if lo > hi || a > b {
            return None;
        }
        let (u0, u1) = (ydot * lo / p.g, ydot * hi / p.g);
        Some((
            (a + u0.min(u1), b + u0.max(u1)),
            (
                p.rho0 + lo * lo / (2.0 * p.g),
                p.rho0 + hi * hi / (2.0 * p.g),
            ),
        ))
    }

    /// The liftoff-position interval of feasible goals with speed `ydot`,
    /// template-local: `y_lo ∈ [l + d_l, −l + d_u]` (49)–(50) for BHop; the adjusted,
    /// speed-dependent interval of [`slip`] for SLIP.
    pub fn liftoff_interval(&self, ydot: f64) -> (f64, f64) {
        match &self.slip {
            Some(s) => s.liftoff_interval(&self.template, self.half_length, ydot),
            None => {
                let d = self.template.controls.dy;
                (self.half_length + d.lo, -self.half_length + d.hi)
            }
        }
    }
}

/// Refuses a template whose limits are not finite, whose `R_E` or `R_V` is not
/// an interval, whose gains break `0 < k_l < 1 < k_u` (29), whose angle range
/// spans π or more, or whose `Δy` range (49)–(50) is shorter than the segment.
fn check_template(
    index: usize,
    template: &PolicyTemplate,
    half_length: f64,
) -> Result<(), RegionError> {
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
    if c.theta.width() >= std::f64::consts::PI || c.theta.lo < -std::f64::consts::FRAC_PI_2 - 1e-12
    {
        return Err(bad(
            "θ limits must lie in [−π/2, π/2 + π) and span less than π",
        ));
    }
    if c.dy.width() < 2.0 * half_length {
        return Err(bad("Δy range must be at least the segment length 2l"));
    }
    Ok(())
}

/// The domain's bounding box, template-local; for SLIP (41) shifted back by the
/// toe offset `Y` of (37) over the box's speeds, since the foot lands `Y` ahead.
fn domain_box(
    template: &PolicyTemplate,
    params: &Params,
    half_length: f64,
    slip: Option<&SlipAdjust>,
) -> Box3 {
    let mut domain_box = domain::bounding_box(template, params, half_length);
    if let Some(s) = slip {
        let (a, b) = (
            s.toe_offset(domain_box.ydot.lo),
            s.toe_offset(domain_box.ydot.hi),
        );
        domain_box.y =
            crate::template::Interval::new(domain_box.y.lo - a.max(b), domain_box.y.hi - a.min(b));
    }
    domain_box
}
