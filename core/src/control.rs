//! The reactive stride controller (Fig. 8) over a deployment.
//!
//! At each apex the controller selects the first deployed policy, in deployed
//! order, whose domain contains the apex, and steers to its goal with the model's
//! deadbeat controller. Fig. 8 scans the list; here a bounding-box index over the
//! deployed domains finds the candidates and the lowest rank wins, which selects the
//! same policy as the scan ([`StrideController::select_by_scan`], kept as the
//! reference and the benchmark baseline).

use crate::model::bhop::{self, BhopControl};
use crate::model::{Apex, ModelError};
use crate::plan::Plan;
use crate::policy::PolicyId;
use crate::region::Box3;
use crate::template::Interval;
use crate::terrain::Segment;

/// The policy the controller selected for an apex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Selection {
    /// The instantiated policy.
    pub policy: PolicyId,
    /// Its position in the deployment.
    pub rank: u32,
    /// Its goal apex.
    pub goal: Apex,
    /// The segment its foot lands on.
    pub segment: Segment,
    /// Index of its template.
    pub template: usize,
    /// Whether it is a goal policy (its goal is the global goal).
    pub is_goal_policy: bool,
}

/// The stride controller of Fig. 8 over a [`Plan`].
#[derive(Debug, Clone, Copy)]
pub struct StrideController<'a> {
    plan: &'a Plan,
}

impl<'a> StrideController<'a> {
    /// A controller over the plan's deployment.
    pub fn new(plan: &'a Plan) -> Self {
        StrideController { plan }
    }

    fn selection(&self, id: PolicyId) -> Selection {
        let p = self.plan;
        let a = &p.instantiated[id];
        let s = &p.situated[a.situated];
        Selection {
            policy: id,
            rank: p.deployment.rank[id],
            goal: a.goal,
            segment: s.segment,
            template: s.template,
            is_goal_policy: a.target.is_none(),
        }
    }

    /// The first deployed policy whose domain contains `z`, via the domain index.
    ///
    /// # Complexity
    /// `O(k)` for the `k` deployed domains whose boxes contain `z` (tens), independent
    /// of the number of deployed policies. Returns `None` for non-finite apexes.
    pub fn select(&self, z: Apex) -> Option<Selection> {
        z.check_finite().ok()?;
        let p = self.plan;
        let d = &p.deployment;
        let mut best: Option<(u32, PolicyId)> = None;
        d.index.for_each_containing(z, |s, _| {
            let id = d.first_instance[s];
            let rank = d.rank[id];
            if best.is_some_and(|(r, _)| r <= rank) {
                return;
            }
            let sp = &p.situated[s];
            if p.domain_holds(sp, z) {
                best = Some((rank, id));
            }
        });
        best.map(|(_, id)| self.selection(id))
    }

    /// [`StrideController::select`], and when no deployed domain contains `z`, the
    /// deployed policy whose domain `z` is nearest to, if within `eps` (by the
    /// domain margin `d_g` of (34)) and the fall from `z` lands on that policy's
    /// flat ground (perhaps beside its segment).
    ///
    /// A measured apex slightly outside every domain is usually a true state inside
    /// one, seen through sensor noise; this recovers it instead of stopping. Outside
    /// the paper's guarantee: the deadbeat control may then leave the template's
    /// limits slightly. `eps = 0` is [`StrideController::select`].
    pub fn select_with_recovery(&self, z: Apex, eps: f64) -> Option<Selection> {
        if let Some(s) = self.select(z) {
            return Some(s);
        }
        if eps.is_nan() || eps <= 0.0 {
            return None;
        }
        let p = self.plan;
        let d = &p.deployment;
        let q = Box3 {
            y: Interval::new(z.y - eps, z.y + eps),
            z: Interval::new(z.z - eps, z.z + eps),
            ydot: Interval::new(z.ydot - eps, z.ydot + eps),
        };
        let mut best: Option<(f64, u32, PolicyId)> = None;
        d.index.for_each_intersecting(&q, |s, _| {
            let sp = &p.situated[s];
            let m = sp.domain_margin(&p.regions[sp.template], z);
            let id = d.first_instance[s];
            let rank = d.rank[id];
            let better = best.is_none_or(|(bm, br, _)| m > bm || (m == bm && rank < br));
            if m > -eps && better && sp.descent_reaches_its_ground(&p.config.params, &p.terrain, z)
            {
                best = Some((m, rank, id));
            }
        });
        best.map(|(_, _, id)| self.selection(id))
    }

    /// STRIDECONTROL of Fig. 8 as written: scan the whole list in order.
    ///
    /// # Complexity
    /// `O(n)` in the number of deployed policies.
    pub fn select_by_scan(&self, z: Apex) -> Option<Selection> {
        z.check_finite().ok()?;
        let p = self.plan;
        p.deployment
            .order
            .iter()
            .find(|&&id| {
                let sp = &p.situated[p.instantiated[id].situated];
                p.domain_holds(sp, z)
            })
            .map(|&id| self.selection(id))
    }

    /// The BHop control for apex `z`: the selected policy and the deadbeat control
    /// (25)–(29) to its goal on its segment's ground.
    pub fn bhop_control(&self, z: Apex) -> Option<Result<(Selection, BhopControl), ModelError>> {
        let sel = self.select(z)?;
        let params = &self.plan.config.params;
        Some(bhop::deadbeat(params, z, sel.goal, sel.segment.height).map(|u| (sel, u)))
    }
}
