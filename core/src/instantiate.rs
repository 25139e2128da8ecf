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
//! # The terrain-free part, computed once per pair shape
//! Steps 1–2 read no terrain: in the frame of segment `i` they depend only on the
//! two templates, the segment offset `k_j − k_i` and the height step `h_i − h_j`
//! (a [`PairShape`]). [`ChoiceTable`] keeps, per shape, the grid candidates that
//! meet `j`'s domain, sorted by `d_g` (grid order on ties); segments on a grid
//! repeat shapes, so the planners score each shape once. Step 4 then walks the
//! candidates in that order and stops at the first whose `d_g` is below the best
//! clearance-capped score found: since the cap only lowers a score, the result is
//! the grid's best capped score, the first in grid order on ties, as scoring every
//! candidate would give. The candidates are scored in the shape's frame (segment
//! `i` at `y = 0`, height 0) and moved to the world frame for the terrain checks,
//! so a choice never depends on which pair of a shape was met first.
//!
//! # Cost
//! At most ~200 cheap candidate scores (a handful of flops and two square roots
//! each) plus ~16 exact membership tests and one or two terrain walks per pair.
//! A coarse grid can miss an intersection thinner than a grid cell: such pairs are
//! simply not instantiated, which only loses some edges, never correctness.

use crate::collision::TerrainGeometry;
use crate::flight::{edge_clearance, first_contact, BallisticArc, Contact};
use crate::index::FastMap;
use crate::model::Apex;
use crate::policy::SituatedPolicy;
use crate::region::TemplateRegions;
use crate::terrain::Terrain;
use std::cell::Cell;
use std::sync::Arc;

/// A chosen intermediate goal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoalChoice {
    /// The goal apex, world frame.
    pub goal: Apex,
    /// Its distance to the boundary of the prepared domain, `d_g`.
    pub margin: f64,
}

/// The terrain-free part of a pair: which templates, and where `j` lies from `i`.
/// Pairs of one shape have the same candidate goals in the frame of `i`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct PairShape {
    ti: usize,
    tj: usize,
    /// `k_j − k_i`, segments.
    dk: i64,
    /// `h_i − h_j`, as bits.
    dh: u64,
}

impl PairShape {
    /// The shape of the pair (`i` preparing `j`).
    pub fn of(si: &SituatedPolicy, sj: &SituatedPolicy) -> Self {
        PairShape {
            ti: si.template,
            tj: sj.template,
            dk: sj.segment.index - si.segment.index,
            dh: (si.segment.height - sj.segment.height).to_bits(),
        }
    }

    /// The two situated policies in the shape's frame: `i` at `y = 0`, height 0.
    fn frame(&self, si: &SituatedPolicy, sj: &SituatedPolicy) -> (SituatedPolicy, SituatedPolicy) {
        let (mut a, mut b) = (*si, *sj);
        let w = 2.0 * si.segment.half_length;
        a.segment.center = 0.0;
        a.segment.height = 0.0;
        b.segment.center = self.dk as f64 * w;
        b.segment.height = -f64::from_bits(self.dh);
        (a, b)
    }
}

/// A grid candidate that meets the prepared domain, in its shape's frame.
#[derive(Debug, Clone, Copy)]
struct Scored {
    v: [f64; 2],
    /// Goal apex, relative to segment `i` (`y − c_i`, `z − h_i`).
    goal: Apex,
    /// `d_g`, before the clearance cap.
    margin: f64,
    /// Position on the candidate grid, for grid-order ties.
    index: usize,
}

/// The candidates of one shape, best `d_g` first.
#[derive(Debug, Clone, Default)]
pub struct ShapeChoices {
    scored: Vec<Scored>,
    /// Grid candidates in `j`'s velocity band (for the work counters).
    candidates: usize,
    /// The choice where no ground edge lies under any flight it scores.
    free: Option<FreeChoice>,
    /// The goals whose clearance that search evaluated, with their `d_g`: where
    /// every one's clearance is at least its `d_g`, no cap binds and the search
    /// on terrain is the terrain-free one.
    free_flights: Vec<GoalChoice>,
}

/// Steps 2–3 with every clearance `+∞` (no edges), in the shape's frame.
#[derive(Debug, Clone, Copy)]
struct FreeChoice {
    choice: GoalChoice,
    /// `y`-hull of every nominal flight whose clearance the search evaluated.
    hull: (f64, f64),
}

impl ShapeChoices {
    /// Whether no grid candidate meets the prepared domain: no pair of this shape
    /// is instantiated, whatever the terrain.
    pub fn is_empty(&self) -> bool {
        self.scored.is_empty()
    }

    /// Steps 1–2 of the module docs for `shape`.
    fn compute(
        ri: &TemplateRegions,
        si: &SituatedPolicy,
        rj: &TemplateRegions,
        sj: &SituatedPolicy,
        shape: &PairShape,
    ) -> Self {
        let (fi, fj) = shape.frame(si, sj);
        let p = &ri.params;
        if !can_meet(ri, rj, fi.segment.height - fj.segment.height) {
            return ShapeChoices::default();
        }
        let vel = rj.template.velocity;
        let cands = ri.goal_velocities.samples_with_speed_in(vel.lo, vel.hi);
        let mut scored: Vec<Scored> = cands
            .iter()
            .enumerate()
            .filter_map(|(index, &v)| {
                goal_for(ri, &fi, rj, &fj, v).map(|c| Scored {
                    v,
                    goal: c.goal,
                    margin: c.margin,
                    index,
                })
            })
            .collect();
        scored.sort_by(|a, b| b.margin.total_cmp(&a.margin).then(a.index.cmp(&b.index)));
        // The same search as on terrain, with no edge anywhere: it scores exactly the
        // flights it would on ground without edges under them.
        let hull = Cell::new((f64::INFINITY, f64::NEG_INFINITY));
        let flights = std::cell::RefCell::new(Vec::new());
        let flight = |c: GoalChoice| {
            let (arc, t_td) = nominal_flight(&fi, &fj, p, c.goal);
            let (y0, _) = arc.at(0.0);
            let (y1, _) = arc.at(t_td);
            let (lo, hi) = hull.get();
            hull.set((lo.min(y0.min(y1)), hi.max(y0.max(y1))));
            flights.borrow_mut().push(c);
            c
        };
        let free = search(
            &scored,
            &ri.goal_velocities,
            |v| goal_for(ri, &fi, rj, &fj, v),
            |c| c,
            flight,
        )
        .map(|(choice, _)| FreeChoice {
            choice,
            hull: hull.get(),
        });
        ShapeChoices {
            scored,
            candidates: cands.len(),
            free_flights: {
                let mut f = flights.into_inner();
                f.shrink_to_fit();
                f
            },
            free,
        }
    }
}

/// [`ShapeChoices`] by [`PairShape`], for one template set: the terrain-free work
/// of (31), done once per shape. Its entries are pure functions of their shape, so
/// a table gives the same choices however it was filled and whatever it forgot.
///
/// Memory is bounded by two generations: when the current one outgrows its byte
/// budget it becomes the old one (the previous old one is dropped), and shapes
/// read from the old one through [`ChoiceTable::lookup`] move back to the current.
/// Shapes in use near the robot stay; those of terrain left behind go.
#[derive(Debug, Clone)]
pub struct ChoiceTable {
    shapes: FastMap<PairShape, Arc<ShapeChoices>>,
    old: FastMap<PairShape, Arc<ShapeChoices>>,
    /// Approximate heap bytes of the current generation.
    bytes: usize,
    budget: usize,
}

/// Bytes per generation of a [`ChoiceTable::new`] table (two generations at most).
pub const TABLE_BUDGET: usize = 16 << 20;

impl Default for ChoiceTable {
    fn default() -> Self {
        Self::with_budget(TABLE_BUDGET)
    }
}

impl ShapeChoices {
    /// Approximate heap bytes held, with the table's entry for it.
    fn bytes(&self) -> usize {
        std::mem::size_of::<ShapeChoices>()
            + std::mem::size_of::<(PairShape, Arc<ShapeChoices>)>()
            + 16
            + self.scored.capacity() * std::mem::size_of::<Scored>()
            + self.free_flights.capacity() * std::mem::size_of::<GoalChoice>()
    }
}

impl ChoiceTable {
    /// An empty table with the default budget.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty table whose current generation holds about `bytes` bytes.
    pub fn with_budget(bytes: usize) -> Self {
        ChoiceTable {
            shapes: FastMap::default(),
            old: FastMap::default(),
            bytes: 0,
            budget: bytes,
        }
    }

    /// Shapes held (both generations).
    pub fn len(&self) -> usize {
        self.shapes.len() + self.old.len()
    }

    /// Whether the table is empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Approximate heap bytes held (both generations' entries).
    pub fn bytes(&self) -> usize {
        self.bytes + self.old.values().map(|c| c.bytes()).sum::<usize>()
    }

    /// The candidates of `shape`, if held.
    pub fn get(&self, shape: &PairShape) -> Option<&Arc<ShapeChoices>> {
        self.shapes.get(shape).or_else(|| self.old.get(shape))
    }

    /// The candidates of `shape`, if held, and whether they are in the old
    /// generation, from which [`ChoiceTable::lookup`] would move them: a lookup
    /// that only reads, for many shapes at once.
    pub fn held(&self, shape: &PairShape) -> Option<(&Arc<ShapeChoices>, bool)> {
        match self.shapes.get(shape) {
            Some(c) => Some((c, false)),
            None => self.old.get(shape).map(|c| (c, true)),
        }
    }

    /// The candidates of `shape`, if held, moved to the current generation.
    pub fn lookup(&mut self, shape: &PairShape) -> Option<Arc<ShapeChoices>> {
        if let Some(c) = self.shapes.get(shape) {
            return Some(c.clone());
        }
        let c = self.old.remove(shape)?;
        self.insert(*shape, c.clone());
        Some(c)
    }

    /// The candidates of the pair's shape, computed now if missing.
    pub fn entry(
        &mut self,
        ri: &TemplateRegions,
        si: &SituatedPolicy,
        rj: &TemplateRegions,
        sj: &SituatedPolicy,
    ) -> Arc<ShapeChoices> {
        let shape = PairShape::of(si, sj);
        if let Some(c) = self.lookup(&shape) {
            return c;
        }
        let c = Arc::new(ShapeChoices::compute(ri, si, rj, sj, &shape));
        self.insert(shape, c.clone());
        c
    }

    /// Computes the candidates of a pair's shape without storing them (for filling
    /// a table in parallel: compute, then [`ChoiceTable::insert`]).
    pub fn compute(
        ri: &TemplateRegions,
        si: &SituatedPolicy,
        rj: &TemplateRegions,
        sj: &SituatedPolicy,
    ) -> (PairShape, Arc<ShapeChoices>) {
        let shape = PairShape::of(si, sj);
        let c = Arc::new(ShapeChoices::compute(ri, si, rj, sj, &shape));
        (shape, c)
    }

    /// Stores computed candidates in the current generation.
    pub fn insert(&mut self, shape: PairShape, c: Arc<ShapeChoices>) {
        let b = c.bytes();
        if self.bytes + b > self.budget && !self.shapes.is_empty() {
            self.old = std::mem::take(&mut self.shapes);
            self.bytes = 0;
        }
        self.bytes += b;
        if let Some(prev) = self.shapes.insert(shape, c) {
            self.bytes -= prev.bytes();
        }
    }
}

/// Whether any grid candidate of `ri` can meet `rj`'s energy band and reach its
/// height across a step `dh = h_i − h_j`: exactly the candidates' own tests in
/// `goal_for`, over the grid's extremes. A pair failing it is never
/// instantiated, on any terrain.
pub fn can_meet(ri: &TemplateRegions, rj: &TemplateRegions, dh: f64) -> bool {
    let p = &ri.params;
    let (s2_lo, s2_hi, vz2_hi) = ri.goal_velocities.sample_speed2;
    let e = |s2: f64| 0.5 * p.mass * s2 + p.mass * p.g * dh;
    let energy = rj.template.energy;
    !(e(s2_hi) < energy.lo || e(s2_lo) > energy.hi || vz2_hi / (2.0 * p.g) + dh < 0.0)
}

/// The best goal with liftoff velocity `v`, if any lies in the intersection of
/// `G_f(i)` and `D(j)` (world or shape frame, as `si` and `sj` are given).
fn goal_for(
    ri: &TemplateRegions,
    si: &SituatedPolicy,
    rj: &TemplateRegions,
    sj: &SituatedPolicy,
    v: [f64; 2],
) -> Option<GoalChoice> {
    let p = &ri.params;
    let l = ri.half_length;
    let (vy, vz) = (v[0], v[1]);
    let tj = &rj.template;
    if !tj.velocity.contains(vy) {
        return None;
    }
    let dh = si.segment.height - sj.segment.height;
    let zeta_i = vz * vz / (2.0 * p.g);
    let zeta_j = zeta_i + dh;
    if zeta_j < 0.0 {
        return None;
    }
    let e_j = 0.5 * p.mass * (vy * vy + vz * vz) + p.mass * p.g * dh;
    if !tj.energy.contains(e_j) {
        return None;
    }
    let (lo_a, lo_b) = ri.liftoff_interval(vy);
    let up = vy * vz / p.g;
    let (a1, b1) = (si.segment.center + lo_a + up, si.segment.center + lo_b + up);
    let cj = sj.segment.center - vy * (2.0 * zeta_j / p.g).sqrt() - rj.toe_offset(vy);
    // Keep a nanometre off both ends, so the goal passes the exact region tests
    // after rounding.
    let (lo, hi) = (a1.max(cj - l) + 1e-9, b1.min(cj + l) - 1e-9);
    if lo > hi {
        return None;
    }
    let goal = Apex::new(cj.clamp(lo, hi), si.segment.height + p.rho0 + zeta_i, vy);
    let margin = sj.domain_margin(rj, goal);
    (margin > 0.0).then_some(GoalChoice { goal, margin })
}

/// The nominal flight of the virtual foot: liftoff on `si`, through `goal`, down
/// to `sj`'s height (world or shape frame, as given).
fn nominal_flight(
    si: &SituatedPolicy,
    sj: &SituatedPolicy,
    p: &crate::model::Params,
    goal: Apex,
) -> (BallisticArc, f64) {
    let arc = si.liftoff_foot_arc(p, goal);
    let t_td = arc.descending_time_at(sj.segment.height).unwrap_or(0.0);
    (arc, t_td)
}

/// Steps 2–3 of the module docs: the best capped score over the sorted grid
/// candidates (first in grid order on ties), refined by a compass search on the
/// exact region. `goal_for` scores a liftoff velocity, `place` moves a candidate to
/// the frame `goal_for` answers in, and `clearance` caps a score.
fn search(
    scored: &[Scored],
    w: &crate::region::GoalVelocitySet,
    goal_for: impl Fn([f64; 2]) -> Option<GoalChoice>,
    place: impl Fn(GoalChoice) -> GoalChoice,
    clearance: impl Fn(GoalChoice) -> GoalChoice,
) -> Option<(GoalChoice, [f64; 2])> {
    // The cap only lowers a score, so candidates whose d_g is below the best
    // capped score cannot win.
    let mut best: Option<(GoalChoice, [f64; 2], usize)> = None;
    for sc in scored {
        if best.is_some_and(|(b, _, _)| sc.margin < b.margin) {
            break;
        }
        let c = clearance(place(GoalChoice {
            goal: sc.goal,
            margin: sc.margin,
        }));
        if best
            .is_none_or(|(b, _, bi)| c.margin > b.margin || (c.margin == b.margin && sc.index < bi))
        {
            best = Some((c, sc.v, sc.index));
        }
    }
    let (mut choice, mut v, _) = best?;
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
                // The cap only lowers a score: a candidate whose d_g does not beat
                // the best cannot, and its flight need not be read.
                let Some(c) = goal_for(cand).filter(|c| c.margin > choice.margin) else {
                    continue;
                };
                let c = clearance(c);
                if c.margin > choice.margin {
                    choice = c;
                    v = cand;
                    improved = true;
                }
            }
        }
        step = [step[0] / 2.0, step[1] / 2.0];
    }
    Some((choice, v))
}

/// The pair (policy `i`, prepared policy `j`): world frame for the terrain checks,
/// the shape's frame (`fi`, `fj`) for the scores.
struct Pair<'a> {
    ri: &'a TemplateRegions,
    si: &'a SituatedPolicy,
    rj: &'a TemplateRegions,
    sj: &'a SituatedPolicy,
    fi: SituatedPolicy,
    fj: SituatedPolicy,
    /// The `y`-hull of the terrain read so far, `(lo, hi)`.
    read: Cell<(f64, f64)>,
}

impl Pair<'_> {
    /// The best goal with liftoff velocity `v`, world frame, with its `d_g`.
    fn goal_for(&self, v: [f64; 2]) -> Option<GoalChoice> {
        goal_for(self.ri, &self.fi, self.rj, &self.fj, v).map(|c| self.to_world(c))
    }

    /// A choice in the shape's frame, moved to the world frame.
    fn to_world(&self, c: GoalChoice) -> GoalChoice {
        let s = &self.si.segment;
        GoalChoice {
            goal: Apex::new(s.center + c.goal.y, s.height + c.goal.z, c.goal.ydot),
            margin: c.margin,
        }
    }

    /// The nominal flight (liftoff on `i`, through the goal, down to `j`) of the virtual foot.
    fn nominal_flight(&self, goal: Apex) -> (BallisticArc, f64) {
        nominal_flight(self.si, self.sj, &self.ri.params, goal)
    }

    /// Records that terrain over `[lo, hi]` was read.
    fn read_interval(&self, lo: f64, hi: f64) {
        let (a, b) = self.read.get();
        self.read.set((a.min(lo), b.max(hi)));
    }

    /// Records that terrain along `arc` over `[0, t]`, widened by `pad`, was read.
    fn reads(&self, arc: &BallisticArc, t: f64, pad: f64) {
        let (y0, _) = arc.at(0.0);
        let (y1, _) = arc.at(t);
        let (lo, hi) = self.read.get();
        self.read
            .set((lo.min(y0.min(y1) - pad), hi.max(y0.max(y1) + pad)));
    }

    /// Whether every one of `flights` (shape frame) clears the ground edges under
    /// it by at least its `d_g`, so the clearance caps none of their scores.
    /// Records the flights read, as [`Pair::with_clearance`] does.
    fn caps_nothing(&self, terrain: &Terrain, flights: &[GoalChoice]) -> bool {
        flights.iter().all(|&f| {
            let c = self.to_world(f);
            self.with_clearance(terrain, c).margin == c.margin
        })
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
        let c = geometry.params();
        // The body sweep inflates the ball by up to a chord's sagitta.
        let reach = c.body_radius * (1.0 + c.sagitta_fraction.max(0.0));
        self.reads(&arc, t_td, reach + READ_PAD);
        let foot_clear = matches!(first_contact(terrain, &arc, 0.0),
            Contact::Touchdown { y, height, .. }
                if (height - self.sj.segment.height).abs() < 1e-12 && self.sj.segment.contains(y));
        if !foot_clear {
            return false;
        }
        // The body (a ball ρ0 above the virtual foot) and the vertical leg at liftoff
        // and at touchdown, against the terrain's solid geometry.
        let rho0 = self.ri.params.rho0;
        let (y_lo, _) = arc.at(0.0);
        let (y_td, _) = arc.at(t_td);
        if body_clears_flat_ground(c, rho0, arc.g, t_td)
            && terrain.is_flat_over(
                y_lo.min(y_td) - reach - READ_PAD,
                y_lo.max(y_td) + reach + READ_PAD,
            )
        {
            return true;
        }
        let body = arc.shifted(0.0, rho0);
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

/// Whether, over one flat region holding the flight with the body's reach to
/// spare, the body and leg checks of a flight of `t_td` seconds under gravity `g`
/// must come out clear, so they need not run. The body's centre stays at least
/// `ρ0` above the ground (the foot's arc is concave and both its ends are on the
/// ground), the sweep's chords lie at most their sagitta below the arc and inflate
/// the ball by it, and the sagitta is at most `sagitta_fraction · r` unless the
/// chord count is capped; the leg ends `toe_tolerance` above the ground. Margins of
/// a millimetre cover parry's tolerances.
fn body_clears_flat_ground(
    c: &crate::collision::CollisionParams,
    rho0: f64,
    g: f64,
    t_td: f64,
) -> bool {
    let r = c.body_radius;
    let target = c.sagitta_fraction * r;
    if !(target > 0.0 && t_td.is_finite() && t_td >= 0.0) {
        return false;
    }
    let chords = t_td * (g.abs() / (8.0 * target)).sqrt();
    chords <= c.max_chords as f64
        && rho0 - r - target > 1e-3
        && c.toe_tolerance > 1e-3
        && c.toe_tolerance < rho0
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
/// Scores the pair's shape afresh; planners keep a [`ChoiceTable`] and call
/// [`choose_goal_with`].
pub fn choose_goal(
    ri: &TemplateRegions,
    si: &SituatedPolicy,
    rj: &TemplateRegions,
    sj: &SituatedPolicy,
    terrain: &Terrain,
    geometry: Option<&TerrainGeometry>,
    work: &mut ChoiceWork,
) -> Option<GoalChoice> {
    let (_, shape) = ChoiceTable::compute(ri, si, rj, sj);
    choose_goal_with(&shape, ri, si, rj, sj, terrain, geometry, work)
}

/// [`choose_goal`] with the candidates of the pair's shape already scored
/// (`shape` must be the [`ChoiceTable`] entry of [`PairShape::of`]`(si, sj)`).
#[allow(clippy::too_many_arguments)]
pub fn choose_goal_with(
    shape: &ShapeChoices,
    ri: &TemplateRegions,
    si: &SituatedPolicy,
    rj: &TemplateRegions,
    sj: &SituatedPolicy,
    terrain: &Terrain,
    geometry: Option<&TerrainGeometry>,
    work: &mut ChoiceWork,
) -> Option<GoalChoice> {
    work.read = (f64::INFINITY, f64::NEG_INFINITY);
    if shape.scored.is_empty() {
        work.candidates += shape.candidates;
        return None;
    }
    let (fi, fj) = PairShape::of(si, sj).frame(si, sj);
    let pair = Pair {
        ri,
        si,
        rj,
        sj,
        fi,
        fj,
        read: Cell::new((f64::INFINITY, f64::NEG_INFINITY)),
    };
    let found = choose(&pair, shape, terrain, geometry, work);
    work.read = pair.read.get();
    found
}

fn choose(
    pair: &Pair,
    shape: &ShapeChoices,
    terrain: &Terrain,
    geometry: Option<&TerrainGeometry>,
    work: &mut ChoiceWork,
) -> Option<GoalChoice> {
    work.candidates += shape.candidates;
    let free = shape.free?;
    let choice = pair.to_world(free.choice);
    // Without collision pruning the hopper is the paper's point: no terrain checks.
    let Some(geometry) = geometry else {
        return Some(choice);
    };
    let clearance = |c: GoalChoice| pair.with_clearance(terrain, c);
    let ci = pair.si.segment.center;
    let (lo, hi) = (ci + free.hull.0 - READ_PAD, ci + free.hull.1 + READ_PAD);
    let choice = if terrain.is_flat_over(lo, hi) {
        // No ground edge under any flight the search scores: every clearance is
        // +∞ and the search on terrain is the terrain-free one.
        pair.read_interval(lo, hi);
        choice
    } else if pair.caps_nothing(terrain, &shape.free_flights) {
        // Edges under the flights, but none caps a score: the same search again.
        choice
    } else {
        search(
            &shape.scored,
            &pair.ri.goal_velocities,
            |v| pair.goal_for(v),
            |c| pair.to_world(c),
            clearance,
        )?
        .0
    };
    if pair.flight_is_clear(terrain, geometry, choice.goal) {
        return Some(choice);
    }
    work.blocked = true;
    // The grid candidates by capped score, grid order on ties.
    let mut all: Vec<(GoalChoice, usize)> = shape
        .scored
        .iter()
        .map(|sc| {
            let c = pair.to_world(GoalChoice {
                goal: sc.goal,
                margin: sc.margin,
            });
            (clearance(c), sc.index)
        })
        .collect();
    all.sort_by(|a, b| b.0.margin.total_cmp(&a.0.margin).then(a.1.cmp(&b.1)));
    let found = all
        .into_iter()
        .map(|(c, _)| c)
        .find(|c| c.margin > 0.0 && pair.flight_is_clear(terrain, geometry, c.goal));
    work.pruned = found.is_none();
    found
}

#[cfg(test)]
#[path = "instantiate_tests.rs"]
mod tests;
