//! Forward chaining from the robot's apex, and retirement of what it has left
//! behind, so memory follows the sensed window and not the course length.

use super::{OnlineError, OnlinePlanner, UpdateReport};
use crate::limits::{APEX_JUMP_SLACK, MAX_COORDINATE};
use slotmap::SecondaryMap;
use std::time::Instant;
use stride_core::model::Apex;
use stride_core::policy::SituatedId;

impl OnlinePlanner {
    /// The situated policies the robot at apex `z` can still reach: those whose
    /// domain box holds `z`, then every domain holding the goal of an instance of a
    /// reached policy, transitively (forward chaining over Def. 2).
    ///
    /// # Complexity
    /// `O(reached policies and their facts)`.
    pub fn forward_reachable(&self, z: Apex) -> SecondaryMap<SituatedId, ()> {
        let mut seen: SecondaryMap<SituatedId, ()> = SecondaryMap::new();
        let mut stack = Vec::new();
        self.domain_points
            .for_each_containing(z, |s, _| stack.push(s));
        while let Some(s) = stack.pop() {
            if seen.insert(s, ()).is_some() {
                continue;
            }
            self.graph.for_each_instance(s, |a| {
                self.graph.for_each_prepared(a, |t| {
                    if !seen.contains_key(t) {
                        stack.push(t);
                    }
                });
            });
        }
        seen
    }

    /// The robot reached apex `z`. With [`super::OnlineConfig::retire`], retires
    /// the segments (and every policy on them) whose right end lies more than
    /// `keep_behind` behind `z`; the known terrain well behind them is forgotten.
    /// Retirement is not a change of the ground: nothing else is recomputed.
    ///
    /// An apex the robot cannot have reached (a sensor glitch) is refused before it
    /// retires anything, so a glitch never costs known ground: see
    /// [`OnlineError::ApexRange`] and [`OnlineError::ApexJump`].
    pub fn apex(&mut self, z: Apex) -> Result<UpdateReport, OnlineError> {
        super::par::on_pool(|| self.apex_here(z))
    }

    fn apex_here(&mut self, z: Apex) -> Result<UpdateReport, OnlineError> {
        let start = Instant::now();
        let mut report = UpdateReport::default();
        let retired = self.take_apex(z, &mut report)?;
        self.finish_or_settle(retired, &mut report);
        report.seconds = start.elapsed().as_secs_f64();
        Ok(report)
    }

    /// Admits apex `z` ([`OnlinePlanner::admit_apex`]), moves the robot there
    /// and retires what lies past `keep_behind` behind it, up to the repair.
    /// Returns whether anything was retired (the repair then has work).
    pub(super) fn take_apex(
        &mut self,
        z: Apex,
        report: &mut UpdateReport,
    ) -> Result<bool, OnlineError> {
        z.check_finite().map_err(OnlineError::Apex)?;
        self.admit_apex(z)?;
        self.robot = Some(z);
        if !self.config.retire {
            return Ok(false);
        }
        // Only what lies past `keep_behind` goes: ground behind the robot that no
        // nominal chain reaches is where a disturbed stride lands (a map error in
        // a well sends the robot back), and the static plan keeps it.
        let cut = z.y - self.config.keep_behind;
        let doomed: Vec<i64> = self
            .slots
            .iter()
            .filter(|(_, slot)| slot.segment.right() < cut)
            .map(|(k, _)| *k)
            .collect();
        if doomed.is_empty() {
            return Ok(false);
        }
        let mut ss = Vec::new();
        for k in doomed {
            ss.extend(
                self.slots
                    .remove(&k)
                    .into_iter()
                    .flat_map(|slot| slot.situated),
            );
        }
        self.remove_situated_all(&ss, report);
        // Keep the ground any live policy may read.
        let margin = self.reach.pair
            + self.config.plan.edge_distance_cap.unwrap_or(0.0)
            + 2.0 * self.config.plan.policy.half_length;
        let floor = self
            .slots
            .values()
            .next()
            .map_or(cut, |s| s.segment.left().min(cut))
            - margin;
        if self.config.plan.edge_distance_cap.is_some() {
            self.known.retire_below(floor);
            self.rebuild_terrain()?;
        }
        Ok(true)
    }

    /// Refuses an apex the robot cannot have reached, before it retires anything:
    /// beyond [`MAX_COORDINATE`], or (with retirement on) further than a stride
    /// (plus [`APEX_JUMP_SLACK`]) from the last accepted apex (from the known
    /// ground for the first). A refused jump is held; if the next apex lies within a
    /// stride of it, the robot really was moved (a reset, a relocation): it is
    /// accepted and ground behind the retirement line is taken again.
    fn admit_apex(&mut self, z: Apex) -> Result<(), OnlineError> {
        if z.y.abs() > MAX_COORDINATE {
            return Err(OnlineError::ApexRange {
                y: z.y,
                max: MAX_COORDINATE,
            });
        }
        // Without retirement an apex only tells the cost repair where to stop:
        // a glitch costs nothing known, and a jump is no sign of one.
        if !self.config.retire {
            return Ok(());
        }
        let limit = self.reach.stride + APEX_JUMP_SLACK;
        let pending = self.pending_apex.take();
        let Some((lo, hi)) = self.robot.map(|a| (a.y, a.y)).or(self.known.span()) else {
            return Ok(());
        };
        let distance = (lo - z.y).max(z.y - hi).max(0.0);
        if distance <= limit {
            return Ok(());
        }
        if pending.is_some_and(|p| (p.y - z.y).abs() <= limit) {
            self.known.reopen();
            return Ok(());
        }
        self.pending_apex = Some(z);
        Err(OnlineError::ApexJump {
            y: z.y,
            lo,
            hi,
            distance,
            limit,
        })
    }

    /// After an apex: the full [`OnlinePlanner::finish`] if something `changed`
    /// (policies retired, ground merged), else only the costs the robot's new
    /// place needs ([`OnlinePlanner::settle_at_robot`]).
    pub(super) fn finish_or_settle(&mut self, changed: bool, report: &mut UpdateReport) {
        if changed {
            self.finish(report);
        } else {
            self.settle_at_robot(report);
        }
    }

    /// Costs queued while the robot was elsewhere may be needed where it is now.
    pub(super) fn settle_at_robot(&mut self, report: &mut UpdateReport) {
        if self.costs.inconsistent() > 0 {
            report.settled += self.repair_costs();
            if report.settled > 0 {
                self.version += 1;
            }
        }
    }

    /// The last apex reported, if any.
    pub fn robot(&self) -> Option<Apex> {
        self.robot
    }

    /// An apex a robot running the current deployment can be at near `y`: the
    /// goal of the deployed policy, goal policies aside, whose goal lies nearest
    /// `y` (ties: the first in deployed order). Such a goal lies in its target's
    /// domain (31), and a deployed policy's target is deployed, so a robot there
    /// has a policy. `None` while no such policy is deployed.
    ///
    /// For harnesses that place a robot on a course without simulating its
    /// strides (`stride bench online`): a made-up apex can lie in no domain,
    /// where a real run would already have stopped, and the repair then runs
    /// unfocused.
    ///
    /// # Complexity
    /// `O(deployed)`.
    pub fn deployed_goal_near(&self, y: f64) -> Option<Apex> {
        let mut best: Option<Apex> = None;
        for (_, a) in self.deployment.iter() {
            let i = &self.instantiated[a];
            if i.target.is_none() {
                continue;
            }
            let g = i.goal;
            if best.is_none_or(|b| (g.y - y).abs() < (b.y - y).abs()) {
                best = Some(g);
            }
        }
        best
    }
}
