//! Viability on partial maps: the situated policies from which the robot can go on
//! hopping on sensed ground for ever, and the unknown ground treated as unknown.
//!
//! # What is guaranteed
//! While the goal window is open ([`OnlinePlanner::goal_window`]), with
//! [`FrontierMode::Viable`](super::FrontierMode::Viable):
//!
//! 1. The *viable set* `V` is the greatest set of live situated policies, on
//!    segments within [`VIABLE_DEPTH`] of the sensed edge (or nearer than the robot
//!    and what it keeps behind it), each of which owns a goal policy or has an
//!    instance whose goal lies (Def. 2) in the domain of a member of `V`. From a
//!    member, some sequence of strides on sensed ground never ends outside a
//!    domain of `V`: it reaches the goal, or goes on for ever (a recurrent *hold*
//!    set, such as hopping back and forth on a platform) until more ground is seen.
//! 2. Ground not sensed yet is never a foothold, and no flight passes over it: a
//!    flight runs from a liftoff on one sensed segment to a touchdown on another,
//!    monotone in `y`, so only the body's radius at the last sensed foothold can
//!    reach past the edge. With [`OnlineConfig::wall_unsensed`](super::OnlineConfig)
//!    the collision geometry also holds a wall there ([`WALL_HEIGHT`] above the
//!    highest known ground); it is off by default because it made an update 2.5×
//!    slower (more candidate goals (31) tried near the edge) with no course of our
//!    suites crossed that is not crossed without it.
//! 3. Only members of `V` get provisional costs: frontier members (near the sensed
//!    edge, able to jump beyond it) the optimistic estimate of strides to the goal,
//!    every other member a hold cost above [`HOLD`]. So every finite-cost policy has
//!    a finite-cost instance, the deployment lists only policies of `V` and of the
//!    goal's chains, and the controller never selects a policy whose goal lies in
//!    no deployed domain. Progress first: a chain to the goal or to the frontier
//!    always costs less than a hold.
//!
//! Together: as long as the sensed ground is right and the strides land where they
//! aim (no disturbance), the robot's apex is always in a deployed domain. The goal is
//! reached when the ground ahead allows it; when it does not, the robot holds
//! instead of running into a dead end. Under disturbances the guarantee is the
//! deployment's: a disturbed apex must still fall in a deployed domain.
//!
//! Once the goal window closes (the goal and every slot that can hold a goal policy
//! are sensed) there are no provisional costs, walls or holds: the deployment is the
//! static planner's on the known ground.

use super::OnlinePlanner;
use slotmap::SecondaryMap;
use stride_core::index::FastMap;
use stride_core::policy::SituatedId;
use stride_core::terrain::{Region, Terrain, TerrainError};

/// The provisional cost of a hold: above the cost of any chain to the goal or the
/// frontier (a course of 10⁶ strides), so holds are deployed last.
pub const HOLD: f64 = 1.0e6;

/// How far above the highest known ground the wall over unsensed ground stands, m:
/// well above any apex of the templates.
pub const WALL_HEIGHT: f64 = 20.0;

/// How far the wall over unsensed ground reaches beyond the sensed edge, m: beyond
/// every flight of a policy on sensed ground.
pub const WALL_WIDTH: f64 = 100.0;

/// How far back from the sensed edge (or from the robot, whichever is further)
/// the viable set is sought, m: its strides must stay in this window, so an update
/// costs the policies of the window, not of the known terrain.
pub const VIABLE_DEPTH: f64 = 4.0;

/// Where the walls over unsensed ground start: the sensed edge on each side whose
/// goal window is open.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(super) struct Walls {
    /// The left edge of the sensed span, if the window is open to the left.
    pub left: Option<f64>,
    /// The right edge, if the window is open to the right.
    pub right: Option<f64>,
}

impl Walls {
    /// The intervals where the geometry differs between `self` and `other`: what
    /// the planner must re-read.
    pub fn changes(&self, other: &Walls, reach: f64) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        match (self.right, other.right) {
            (Some(a), Some(b)) if a != b => out.push((a.min(b), a.max(b))),
            (Some(a), None) | (None, Some(a)) => out.push((a, a + reach)),
            _ => {}
        }
        match (self.left, other.left) {
            (Some(a), Some(b)) if a != b => out.push((a.min(b), a.max(b))),
            (Some(a), None) | (None, Some(a)) => out.push((a - reach, a)),
            _ => {}
        }
        out
    }

    /// `terrain` with the walls added, for the collision geometry.
    pub fn on(&self, terrain: &Terrain) -> Result<Terrain, TerrainError> {
        let regions = terrain.regions();
        let top = regions.iter().map(|r| r.height).fold(0.0, f64::max) + WALL_HEIGHT;
        let mut out: Vec<Region> = Vec::with_capacity(regions.len() + 2);
        if let Some(lo) = self.left {
            out.push(Region {
                from: lo - WALL_WIDTH,
                to: lo,
                height: top,
            });
        }
        out.extend(regions.iter().copied());
        if let Some(hi) = self.right {
            out.push(Region {
                from: hi,
                to: hi + WALL_WIDTH,
                height: top,
            });
        }
        Terrain::new(out)
    }
}

impl OnlinePlanner {
    /// The viable set `V` (module docs), as the greatest fixed point: every live
    /// policy starts in it, and a policy none of whose (instance, domain) facts
    /// leads into `V` any more leaves it, which may empty its preparers in turn.
    ///
    /// Only policies in the window of `viable_window` are members: a path that
    /// leaves the window does not count (conservative).
    ///
    /// # Complexity
    /// `O(policies and facts in the window)`: each fact is counted once and
    /// discounted at most once.
    pub(super) fn viable_set(&self) -> SecondaryMap<SituatedId, ()> {
        let (lo, hi) = self.viable_window();
        let inside = |s: SituatedId| {
            self.situated
                .get(s)
                .is_some_and(|p| lo <= p.segment().center() && p.segment().center() <= hi)
        };
        let members: Vec<SituatedId> = self
            .situated_on_slots(self.slot_of(lo) - 1, self.slot_of(hi) + 1)
            .filter(|&s| inside(s))
            .collect();
        let mut successors: FastMap<SituatedId, u32> = FastMap::default();
        let mut dead: Vec<SituatedId> = Vec::new();
        for s in members {
            let n = if self.goal_instance.contains_key(s) {
                u32::MAX
            } else {
                let mut n = 0u32;
                self.graph.for_each_instance(s, |a| {
                    self.graph
                        .for_each_prepared(a, |t| n += u32::from(inside(t)))
                });
                n
            };
            successors.insert(s, n);
            if n == 0 {
                dead.push(s);
            }
        }
        while let Some(t) = dead.pop() {
            self.graph.for_each_preparer(t, |a| {
                let Some(u) = self.instantiated.get(a).map(|i| i.situated) else {
                    return;
                };
                if let Some(n) = successors.get_mut(&u) {
                    if *n > 0 && *n != u32::MAX {
                        *n -= 1;
                        if *n == 0 {
                            dead.push(u);
                        }
                    }
                }
            });
        }
        successors
            .iter()
            .filter(|(_, &n)| n > 0)
            .map(|(&s, _)| (s, ()))
            .collect()
    }

    /// The `y`-window of segment centres `V` is sought in: [`VIABLE_DEPTH`] from
    /// the open edge, widened to the robot and what is kept behind it.
    fn viable_window(&self) -> (f64, f64) {
        let (open_lo, open_hi) = self.goal_window();
        let Some((lo, hi)) = self.known.span() else {
            return (f64::NEG_INFINITY, f64::INFINITY);
        };
        let back = self.config.keep_behind + 2.0 * self.config.plan.policy.half_length;
        match (open_lo, open_hi, self.robot) {
            (false, true, r) => (
                r.map_or(hi - VIABLE_DEPTH, |r| (r.y - back).min(hi - VIABLE_DEPTH)),
                f64::INFINITY,
            ),
            (true, false, r) => (
                f64::NEG_INFINITY,
                r.map_or(lo + VIABLE_DEPTH, |r| (r.y + back).max(lo + VIABLE_DEPTH)),
            ),
            _ => (f64::NEG_INFINITY, f64::INFINITY),
        }
    }

    /// The viable set `V` as it should be now: without an open window (or in the
    /// optimistic mode) empty. It only reads, so [`OnlinePlanner::finish`]
    /// computes it beside the stale cells, then sets it ([`OnlinePlanner::set_viable`]).
    pub(super) fn viable_now(&self) -> SecondaryMap<SituatedId, ()> {
        if self.viability_applies() {
            self.viable_set()
        } else {
            SecondaryMap::new()
        }
    }

    /// Makes `fresh` the viable set, re-evaluating the frontier of the policies
    /// that entered or left it.
    pub(super) fn set_viable(&mut self, fresh: SecondaryMap<SituatedId, ()>) {
        let mut flipped: Vec<SituatedId> = fresh
            .keys()
            .filter(|s| !self.viable.contains_key(*s))
            .collect();
        flipped.extend(
            self.viable
                .keys()
                .filter(|s| !fresh.contains_key(*s) && self.situated.contains_key(*s)),
        );
        self.viable = fresh;
        for s in flipped {
            self.set_frontier(s);
        }
    }

    /// Whether viability shapes the frontier now: the viable mode, provisional goals
    /// on, and the goal window open.
    pub(super) fn viability_applies(&self) -> bool {
        self.config.frontier == super::FrontierMode::Viable
            && self.config.provisional_goals
            && self.goal_window() != (false, false)
    }

    /// The walls the geometry should hold now.
    fn walls_now(&self) -> Walls {
        let span = self.known.span();
        match span {
            Some((lo, hi)) if self.config.wall_unsensed && self.viability_applies() => {
                let (left, right) = self.goal_window();
                Walls {
                    left: left.then_some(lo),
                    right: right.then_some(hi),
                }
            }
            _ => Walls::default(),
        }
    }

    /// Moves the walls to where they should stand now; returns the intervals where
    /// the geometry changed, for the planner to re-read (none when they stay).
    pub(super) fn move_walls(&mut self) -> Vec<(f64, f64)> {
        let walls = self.walls_now();
        let changed = self.walls.changes(&walls, self.reach.pair + 1.0);
        self.walls = walls;
        changed
    }

    /// Whether the goal window is open `(to the left, to the right)`: some segment
    /// slot that could hold a goal policy (its goal box meets the success box) is not
    /// wholly sensed yet. While it is open the frontier may stand in for the goal.
    pub fn goal_window(&self) -> (bool, bool) {
        let Some((lo, hi)) = self.known.span() else {
            return (true, true);
        };
        let r = &self.reach;
        let l = self.config.plan.policy.half_length;
        let tol = self.config.plan.goal_tolerance;
        let y = self.goal.y;
        // Candidates' centres lie in [y − tol − goal_hi, y + tol − goal_lo]; a slot
        // is a segment once its 2l are sensed, on the slot grid of width 2l.
        let pad = 2.0 * l + 1e-9;
        (
            y - tol - r.goal_hi - l - pad < lo,
            y + tol - r.goal_lo + l + pad > hi,
        )
    }
}
