//! Choosing the intermediate goal of an instantiated policy (31): a point of
//! `G_f(Φ_i^{p_i}) ∩ D(Φ_j^{p_j})` that maximises its distance to the boundary of
//! the prepared domain `D(Φ_j^{p_j})`, and whose nominal flight clears the terrain.
//!
//! # How
//! A goal apex of policy `i` is determined by its liftoff velocity `v = (ẏ, ż)`
//! (the apex height is `h_i + ρ0 + ż²/2g`) and its position `y`, which (49)–(50)
//! confine to an interval of width `d_u − d_l − 2l`. In `v`-coordinates the domain of
//! `j` is simple: `ẏ ∈ R_V(j)`, energy `E_j = ½m|v|² + mg(h_i − h_j) ∈ R_E(j)` (an
//! annulus), and a `y`-interval of width `2l`. So:
//!
//! 1. take the candidate liftoff velocities precomputed per template on a regular
//!    24 × 24 grid over the goal-velocity set (`GoalVelocitySet::samples`, about
//!    200 points) whose `ẏ ∈ R_V(j)` (a slice, they are sorted);
//! 2. for each, intersect the two `y`-intervals; if they meet, put `y` as close to
//!    the centre of `j`'s interval as the intersection allows and score the apex by
//!    `d_g` ([`crate::region::TemplateRegions::domain_margin`]);
//! 3. refine the best by a compass search in `v` (step halved 4 times from half a
//!    grid cell), keeping every step inside the exact goal-velocity test;
//! 4. the score is `d_g`, capped by the nominal flight's vertical clearance over the
//!    ground edges it passes ([`crate::flight::edge_clearance`]), so a goal whose
//!    flight skims a riser ranks low (a small disturbance would make it strike);
//! 5. accept the best candidate whose nominal flight, from liftoff on segment `i`
//!    through the goal apex down to segment `j`, meets no other ground first
//!    ([`crate::flight::first_contact`]); if the refined best does not clear, the
//!    remaining grid candidates are tried in order of score.
//!
//! # Cost
//! At most ~200 cheap candidate scores (a handful of flops and two square roots
//! each) plus ~16 exact membership tests and one or two terrain walks per pair.
//! A coarse grid can miss an intersection thinner than a grid cell: such pairs are
//! simply not instantiated, which only loses some edges, never correctness.

use crate::collision::TerrainGeometry;
use crate::flight::{edge_clearance, first_contact, BallisticArc, Contact};
use crate::model::Apex;
use crate::policy::SituatedPolicy;
use crate::region::TemplateRegions;
use crate::terrain::Terrain;
use std::cell::Cell;

/// A chosen intermediate goal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalChoice {
    /// The goal apex, world frame.
    pub goal: Apex,
    /// Its distance to the boundary of the prepared domain, `d_g`.
    pub margin: f64,
}

/// The pair (policy `i`, prepared policy `j`) in the frame of `i`.
struct Pair<'a> {
    ri: &'a TemplateRegions,
    si: &'a SituatedPolicy,
    rj: &'a TemplateRegions,
    sj: &'a SituatedPolicy,
    /// The `y`-hull of the terrain read so far, `(lo, hi)`.
    read: Cell<(f64, f64)>,
}

impl Pair<'_> {
    /// The best goal with liftoff velocity `v`, if any lies in the intersection.
    fn goal_for(&self, v: [f64; 2]) -> Option<GoalChoice> {
        let p = &self.ri.params;
        let l = self.ri.half_length;
        let (vy, vz) = (v[0], v[1]);
        let tj = &self.rj.template;
        if !tj.velocity.contains(vy) {
            return None;
        }
        let dh = self.si.segment.height - self.sj.segment.height;
        let zeta_i = vz * vz / (2.0 * p.g);
        let zeta_j = zeta_i + dh;
        if zeta_j < 0.0 {
            return None;
        }
        let e_j = 0.5 * p.mass * (vy * vy + vz * vz) + p.mass * p.g * dh;
        if !tj.energy.contains(e_j) {
            return None;
        }
        let (lo_a, lo_b) = self.ri.liftoff_interval(vy);
        let up = vy * vz / p.g;
        let (a1, b1) = (
            self.si.segment.center + lo_a + up,
            self.si.segment.center + lo_b + up,
        );
        let cj = self.sj.segment.center - vy * (2.0 * zeta_j / p.g).sqrt() - self.rj.toe_offset(vy);
        // Keep a nanometre off both ends, so the goal passes the exact region
        // tests after rounding.
        let (lo, hi) = (a1.max(cj - l) + 1e-9, b1.min(cj + l) - 1e-9);
        if lo > hi {
            return None;
        }
        let goal = Apex::new(
            cj.clamp(lo, hi),
            self.si.segment.height + p.rho0 + zeta_i,
            vy,
        );
        let margin = self.sj.domain_margin(self.rj, goal);
        (margin > 0.0).then_some(GoalChoice { goal, margin })
    }

    /// The nominal flight (liftoff on `i`, through the goal, down to `j`) of the virtual foot.
    fn nominal_flight(&self, goal: Apex) -> (BallisticArc, f64) {
        let arc = self.si.liftoff_foot_arc(&self.ri.params, goal);
        let t_td = arc
            .descending_time_at(self.sj.segment.height)
            .unwrap_or(0.0);
        (arc, t_td)
    }

    /// Records that terrain along `arc` over `[0, t]`, widened by `pad`, was read.
    fn reads(&self, arc: &BallisticArc, t: f64, pad: f64) {
        let (y0, _) = arc.at(0.0);
        let (y1, _) = arc.at(t);
        let (lo, hi) = self.read.get();
        self.read
            .set((lo.min(y0.min(y1) - pad), hi.max(y0.max(y1) + pad)));
    }

    /// `c` with its margin reduced to the nominal flight's clearance over ground edges.
    fn with_clearance(&self, terrain: &Terrain, c: GoalChoice) -> GoalChoice {
        let (arc, t_td) = self.nominal_flight(c.goal);
        self.reads(&arc, t_td, READ_PAD);
        let clear = edge_clearance(terrain, &arc, 0.0, t_td);
        GoalChoice {
            margin: c.margin.min(clear),
            ..c
        }
    }

    /// Whether the nominal flight from liftoff on `i` through `goal` lands on `j` first.
    fn flight_is_clear(&self, terrain: &Terrain, geometry: &TerrainGeometry, goal: Apex) -> bool {
        let (arc, t_td) = self.nominal_flight(goal);
        self.reads(&arc, t_td, geometry.params().body_radius + READ_PAD);
        let foot_clear = matches!(first_contact(terrain, &arc, 0.0),
            Contact::Touchdown { y, height, .. }
                if (height - self.sj.segment.height).abs() < 1e-12 && self.sj.segment.contains(y));
        if !foot_clear {
            return false;
        }
        // The body (a ball ρ0 above the virtual foot) and the vertical leg at liftoff
        // and at touchdown, against the terrain's solid geometry.
        let rho0 = self.ri.params.rho0;
        let body = arc.shifted(0.0, rho0);
        let (y_lo, _) = arc.at(0.0);
        let (y_td, _) = arc.at(t_td);
        geometry.body_arc_collides(&body, 0.0, t_td).is_none()
            && !geometry.leg_collides(
                (y_lo, self.si.segment.height + rho0),
                (y_lo, self.si.segment.height),
            )
            && !geometry.leg_collides(
                (y_td, self.sj.segment.height + rho0),
                (y_td, self.sj.segment.height),
            )
    }
}

/// Statistics of one call, for the planner's counters.
#[derive(Debug, Clone, Copy, Default)]
pub struct ChoiceWork {
    /// Candidate liftoff velocities scored.
    pub candidates: usize,
    /// Whether the best candidate's flight was blocked by terrain.
    pub blocked: bool,
    /// Whether the regions met but every candidate's flight collided: the pair was
    /// pruned.
    pub pruned: bool,
    /// The `y`-interval of terrain the choice read, `(lo, hi)` (empty, `lo > hi`,
    /// when the regions did not meet): the choice can change only if the ground
    /// there does. The online planner recomputes a pair when it does.
    pub read: (f64, f64),
}

/// Slack added to every interval of terrain read, m: covers rounding in the walks.
const READ_PAD: f64 = 1e-6;

/// Chooses the intermediate goal for `i` preparing `j`, or `None` when the regions
/// do not meet (on the candidate grid) or every meeting point's flight is blocked.
pub fn choose_goal(
    ri: &TemplateRegions,
    si: &SituatedPolicy,
    rj: &TemplateRegions,
    sj: &SituatedPolicy,
    terrain: &Terrain,
    geometry: Option<&TerrainGeometry>,
    work: &mut ChoiceWork,
) -> Option<GoalChoice> {
    let pair = Pair {
        ri,
        si,
        rj,
        sj,
        read: Cell::new((f64::INFINITY, f64::NEG_INFINITY)),
    };
    let found = choose(&pair, terrain, geometry, work);
    work.read = pair.read.get();
    found
}

fn choose(
    pair: &Pair,
    terrain: &Terrain,
    geometry: Option<&TerrainGeometry>,
    work: &mut ChoiceWork,
) -> Option<GoalChoice> {
    let (ri, rj) = (pair.ri, pair.rj);
    let vel = rj.template.velocity;
    // No sample can meet j's energy range or reach j's height: nothing to score.
    // (Exactly the samples' own tests in `goal_for`, over their extremes.)
    let p = &ri.params;
    let dh = pair.si.segment.height - pair.sj.segment.height;
    let (s2_lo, s2_hi, vz2_hi) = ri.goal_velocities.sample_speed2;
    let e = |s2: f64| 0.5 * p.mass * s2 + p.mass * p.g * dh;
    let energy = rj.template.energy;
    if e(s2_hi) < energy.lo || e(s2_lo) > energy.hi || vz2_hi / (2.0 * p.g) + dh < 0.0 {
        return None;
    }
    let cands = ri.goal_velocities.samples_with_speed_in(vel.lo, vel.hi);
    work.candidates += cands.len();
    // Without collision pruning the hopper is the paper's point: no terrain checks.
    let clearance = |c: GoalChoice| match geometry {
        Some(_) => pair.with_clearance(terrain, c),
        None => c,
    };
    let mut best: Option<(GoalChoice, [f64; 2])> = None;
    for &v in cands {
        if let Some(c) = pair.goal_for(v) {
            // The clearance walk costs more than the score: only for contenders.
            if best.is_none_or(|(b, _)| c.margin > b.margin) {
                let c = clearance(c);
                if best.is_none_or(|(b, _)| c.margin > b.margin) {
                    best = Some((c, v));
                }
            }
        }
    }
    let (mut choice, mut v) = best?;
    // Compass search on the exact region.
    let w = &ri.goal_velocities;
    let mut step = [w.sample_step[0] / 2.0, w.sample_step[1] / 2.0];
    for _ in 0..4 {
        let mut improved = true;
        while improved {
            improved = false;
            for dir in [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]] {
                let cand = [v[0] + dir[0] * step[0], v[1] + dir[1] * step[1]];
                if !w.contains(cand) {
                    continue;
                }
                if let Some(c) = pair.goal_for(cand).map(clearance) {
                    if c.margin > choice.margin {
                        choice = c;
                        v = cand;
                        improved = true;
                    }
                }
            }
        }
        step = [step[0] / 2.0, step[1] / 2.0];
    }
    let Some(geometry) = geometry else {
        return Some(choice);
    };
    if pair.flight_is_clear(terrain, geometry, choice.goal) {
        return Some(choice);
    }
    work.blocked = true;
    let mut all: Vec<GoalChoice> = cands
        .iter()
        .filter_map(|&v| pair.goal_for(v))
        .map(clearance)
        .collect();
    all.sort_by(|a, b| b.margin.total_cmp(&a.margin));
    let found = all
        .into_iter()
        .find(|c| c.margin > 0.0 && pair.flight_is_clear(terrain, geometry, c.goal));
    work.pruned = found.is_none();
    found
}
