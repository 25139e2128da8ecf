//! The reactive stride controller (Fig. 8) over a deployed list.
//!
//! At each apex the controller selects the first deployed policy, in deployed
//! order, whose domain contains the apex, and steers to its goal with the model's
//! deadbeat controller. Fig. 8 scans the list; here the list's bounding-box index
//! finds the candidates and the lowest rank wins, which selects the same policy as
//! the scan ([`StrideController::select_by_scan`], kept as the reference and the
//! benchmark baseline).
//!
//! The controller is written once, over any [`DeployedList`]: a static [`Plan`],
//! the online planner's snapshot (`stride_online::snapshot::PolicyList`) and the
//! list in shared memory (`stride_ipc`) each implement the trait.

mod foothold;
mod list;

pub use foothold::{bhop_toward, slip_toward, ControlError, Foothold, FOOTHOLD_MARGIN};
pub use list::DeployedList;

use crate::model::bhop::BhopControl;
use crate::model::slip::{SlipControl, SlipLimits};
use crate::model::{Apex, ModelError};
use crate::plan::Plan;
use crate::policy::PolicyId;
use crate::region::Box3;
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

/// The stride controller of Fig. 8 over a deployed list (by default a [`Plan`]).
#[derive(Debug)]
pub struct StrideController<'a, L = Plan> {
    list: &'a L,
}

impl<L> Clone for StrideController<'_, L> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<L> Copy for StrideController<'_, L> {}

impl<'a, L: DeployedList> StrideController<'a, L> {
    /// A controller over the list.
    pub fn new(list: &'a L) -> Self {
        StrideController { list }
    }

    /// The list it selects from.
    pub fn list(&self) -> &'a L {
        self.list
    }

    /// Whether the domain of candidate `c` contains the world apex `z`: (41), and
    /// where the list has a descent ground, the fall reaching `c`'s segment first.
    pub fn domain_holds(&self, c: L::Candidate, z: Apex) -> bool {
        let sp = self.list.situated(c);
        self.list
            .regions()
            .get(sp.template())
            .is_some_and(|r| sp.domain_holds(r, self.list.descent_ground(), z))
    }

    /// The selection of candidate `c`.
    pub fn selection(&self, c: L::Candidate) -> Selection {
        let (l, sp) = (self.list, self.list.situated(c));
        Selection {
            policy: l.policy(c),
            rank: l.rank(c),
            goal: l.goal(c),
            segment: sp.segment(),
            template: sp.template(),
            is_goal_policy: l.is_goal_policy(c),
        }
    }

    /// The first deployed policy whose domain contains `z` (Fig. 8), through the
    /// list's domain index: the lowest rank among the containing domains.
    ///
    /// # Complexity
    /// `O(k)` for the `k` deployed domains whose boxes contain `z` (tens), independent
    /// of the number of deployed policies. Returns `None` for non-finite apexes.
    pub fn select(&self, z: Apex) -> Option<Selection> {
        z.check_finite().ok()?;
        let mut best: Option<(u32, L::Candidate)> = None;
        self.list.for_each_containing(z, |c| {
            let rank = self.list.rank(c);
            if best.is_some_and(|(r, _)| r <= rank) {
                return;
            }
            if self.domain_holds(c, z) {
                best = Some((rank, c));
            }
        });
        best.map(|(_, c)| self.selection(c))
    }

    /// [`StrideController::select`], and when no deployed domain contains `z`, the
    /// deployed policy whose domain `z` is nearest to, if within `eps` (by the
    /// domain margin `d_g` of (34); ties to the lower rank) and the fall from some
    /// apex within `eps` of `z` lands on that policy's flat ground as the list
    /// knows it (perhaps beside its segment;
    /// [`crate::policy::SituatedPolicy::descent_may_reach_its_ground`]). A list without known
    /// ground recovers nothing.
    ///
    /// A measured apex slightly outside every domain is usually a true state inside
    /// one, seen through sensor noise; this recovers it instead of stopping. The
    /// fall is asked of the apexes within `eps`, not of the measurement alone: a
    /// start near a platform's end whose measurement falls 1 cm past the edge is
    /// a true apex that lands (on the test courses, most sensor-noise failures
    /// were such first apexes). Outside
    /// the paper's guarantee: the deadbeat control may then leave the template's
    /// limits slightly. `eps = 0` is [`StrideController::select`].
    pub fn select_with_recovery(&self, z: Apex, eps: f64) -> Option<Selection> {
        if let Some(s) = self.select(z) {
            return Some(s);
        }
        let mut best: Option<(f64, u32, L::Candidate)> = None;
        self.for_each_near(z, eps, |m, rank, c, lands| {
            // The fall is checked last: it is the dear test.
            let better = best.is_none_or(|(bm, br, _)| m > bm || (m == bm && rank < br));
            if better && lands() {
                best = Some((m, rank, c));
            }
        });
        best.map(|(_, _, c)| self.selection(c))
    }

    /// Every policy the controller could steer `z` by, in the order it prefers
    /// them: the deployed domains containing `z` by rank (the first is
    /// [`StrideController::select`]'s), then the domains `z` is within `eps` of,
    /// nearest first, as [`StrideController::select_with_recovery`] ranks them (so
    /// the first entry is always its answer).
    ///
    /// Fig. 8 takes the first; a controller that can predict a stride (the SLIP
    /// running BHop plans, Section VII) may skip those it predicts to fail.
    pub fn ranked(&self, z: Apex, eps: f64) -> Vec<Selection> {
        if z.check_finite().is_err() {
            return Vec::new();
        }
        let mut inside: Vec<(u32, L::Candidate)> = Vec::new();
        self.list.for_each_containing(z, |c| {
            if self.domain_holds(c, z) {
                inside.push((self.list.rank(c), c));
            }
        });
        inside.sort_by_key(|&(r, _)| r);
        let mut out: Vec<Selection> = inside.iter().map(|&(_, c)| self.selection(c)).collect();
        for (_, _, c) in self.near(z, eps) {
            let s = self.selection(c);
            if !out.iter().any(|o| o.policy == s.policy) {
                out.push(s);
            }
        }
        out
    }

    /// The deployed policies whose domain `z` is within `eps` of (by the domain
    /// margin `d_g` of (34); a domain containing `z` by (41) alone counts), whose
    /// fall from `z` lands on their flat ground as the list knows it: nearest
    /// first, ties to the lower rank.
    fn near(&self, z: Apex, eps: f64) -> Vec<(f64, u32, L::Candidate)> {
        let mut out = Vec::new();
        self.for_each_near(z, eps, |m, rank, c, lands| {
            if lands() {
                out.push((m, rank, c));
            }
        });
        out.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        out
    }

    /// Calls `f(margin, rank, candidate, lands)` for every deployed policy whose
    /// domain box meets the `eps` box around `z` and whose domain margin exceeds
    /// `−eps`; `lands()` tells whether the fall from `z` reaches its flat ground
    /// as the list knows it (the costly test, left to the caller). Nothing for a
    /// non-positive or NaN `eps`, a non-finite `z`, or a list without known ground.
    fn for_each_near(
        &self,
        z: Apex,
        eps: f64,
        mut f: impl FnMut(f64, u32, L::Candidate, &dyn Fn() -> bool),
    ) {
        if eps.is_nan() || eps <= 0.0 || z.check_finite().is_err() {
            return;
        }
        let l = self.list;
        let Some(ground) = l.known_ground() else {
            return;
        };
        let q = Box3::around(z, eps);
        l.for_each_meeting(&q, |c| {
            let sp = l.situated(c);
            let Some(r) = l.regions().get(sp.template()) else {
                return;
            };
            let m = sp.domain_margin(r, z);
            if m > -eps && sp.domain_box().intersects(&q) {
                let lands = || sp.descent_may_reach_its_ground(l.params(), ground, z, eps);
                f(m, l.rank(c), c, &lands);
            }
        });
    }

    /// STRIDECONTROL of Fig. 8 as written: scan the whole list in order.
    ///
    /// # Complexity
    /// `O(n)` in the number of deployed policies.
    pub fn select_by_scan(&self, z: Apex) -> Option<Selection> {
        z.check_finite().ok()?;
        self.list
            .in_order()
            .find(|&c| self.domain_holds(c, z))
            .map(|c| self.selection(c))
    }

    /// The foothold of a selected policy: its segment, on the flat ground around
    /// it as the list knows it ([`Foothold::on`]).
    pub fn foothold(&self, sel: &Selection) -> Foothold {
        Foothold::on_ground(&sel.segment, self.list.known_ground())
    }

    /// The BHop control for apex `z`: the selected policy and the deadbeat control
    /// (25)–(29) to its goal on its segment's ground.
    pub fn bhop_control(&self, z: Apex) -> Option<Result<(Selection, BhopControl), ModelError>> {
        let sel = self.select(z)?;
        let u = crate::model::bhop::deadbeat(self.list.params(), z, sel.goal, sel.segment.height());
        Some(u.map(|u| (sel, u)))
    }

    /// The SLIP control for apex `z` (Section VII): the selected policy and the
    /// deadbeat control (12)–(16) to its goal with the toe on its foothold
    /// ([`slip_toward`]).
    pub fn slip_control(
        &self,
        z: Apex,
        limits: &SlipLimits,
    ) -> Option<Result<(Selection, SlipControl), ControlError>> {
        let sel = self.select(z)?;
        let u = slip_toward(
            self.list.params(),
            limits,
            z,
            sel.goal,
            &self.foothold(&sel),
        );
        Some(u.map(|u| (sel, u)))
    }
}
