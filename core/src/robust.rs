//! Robust coverage: which domains a disturbed arrival at a goal can land in.
//!
//! Fig. 7 guarantees that a policy's goal lies in the domain of an earlier-listed
//! policy, so an undisturbed run moves strictly down the list. A disturbance that
//! moves the arrival by up to `δ` keeps that property if the whole **δ-box** around
//! the goal lies in domains listed earlier: the controller (Fig. 8) then selects an
//! earlier policy from every disturbed arrival, the list position strictly
//! decreases, and the run reaches a goal policy. That is robust sequential
//! composition (Burridge, Rizzi & Koditschek 1999), the criterion of the robust
//! `pickbest` ([`crate::deploy::PickBest::Robust`]).
//!
//! [`CoverageMap::cells_of`] finds, for a box, the situated policies ("cells")
//! whose domains the box can meet, and counts the parts of the box that lie in no
//! domain at all. The test is exact-conservative, not sampled: every apex of the
//! box whose fall lands on the flat stretch under the box's centre lands in one of
//! the cells, and when nothing is missing, every apex of the box does.
//!
//! Why it is conservative and exact: on one flat stretch at height `h` an apex
//! `Z = [y, z, ẏ]` belongs to the domain (41) of template `t` on segment `k` iff
//! `ẏ ∈ R_V(t)`, `E = mgζ + ½mẏ² ∈ R_E(t)` with `ζ = z − h − ρ0`, and its
//! touchdown `y_td = y + ẏ√(2ζ/g)` lies in slot `k` (with collision pruning, the
//! fall must also reach the stretch before other ground). For `ẏ` of one sign,
//! `y_td` is monotone in each coordinate, so its range over a box is spanned by
//! the corners; `E` is monotone in `ζ` and `|ẏ|`. The box's points therefore lie
//! in the product of the slots meeting the `y_td` range and the templates whose
//! `R_E × R_V` rectangle meets the box's `E × ẏ` range: those are the cells. A
//! part of the box is *missing* (in no domain) when the touchdown range leaves the
//! stretch, a slot there is not a segment, a template cell does not exist, the
//! apex is below the virtual ground, the `E × ẏ` range is not covered by the
//! templates' union, or higher ground beside the stretch could intercept a fall.
//!
//! For SLIP plans (41) adds the toe offset `Y` of (36)–(37) to the touchdown while
//! the fall is still tested with the BHop foot, so apexes whose two touchdowns fall
//! in different slots belong to no domain; the cells include both ranges but these
//! thin gaps (width `Y`, a few cm) are not counted as missing. For SLIP a full
//! coverage is therefore approximate, not a proof.

use crate::flight::{first_contact, ground_edges, BallisticArc, Contact};
use crate::index::FastMap;
use crate::model::{Apex, Params};
use crate::policy::{InstantiatedPolicy, SituatedId, SituatedPolicy};
use crate::region::{Box3, SlipAdjust, TemplateRegions};
use crate::template::Interval;
use crate::terrain::Terrain;
use serde::{Deserialize, Serialize};
use slotmap::SlotMap;
use smallvec::SmallVec;

/// The bound `δ` on how far one stride's arrival can be from its goal apex: the
/// half-widths of the δ-box `[y ± δy] × [z ± δz] × [ẏ ± δẏ]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Disturbance {
    /// Horizontal position, m.
    pub y: f64,
    /// Height, m.
    pub z: f64,
    /// Horizontal speed, m/s.
    pub ydot: f64,
}

impl Default for Disturbance {
    /// `(0.10 m, 0.05 m, 0.15 m/s)`: the per-stride arrival errors measured under
    /// the paper's wind (−0.2 m/s²: 5th–95th percentile −2 to −4 cm and −0.09 to
    /// −0.13 m/s, worst −8.5 cm, −0.185 m/s) with the sensor's ±5 cm, ±5 cm/s on top.
    fn default() -> Self {
        Disturbance {
            y: 0.10,
            z: 0.05,
            ydot: 0.15,
        }
    }
}

impl Disturbance {
    /// The δ-box around `goal`.
    pub fn box_around(&self, goal: Apex) -> Box3 {
        Box3 {
            y: Interval::new(goal.y - self.y, goal.y + self.y),
            z: Interval::new(goal.z - self.z, goal.z + self.z),
            ydot: Interval::new(goal.ydot - self.ydot, goal.ydot + self.ydot),
        }
    }

    /// Whether every half-width is finite and non-negative.
    pub fn is_valid(&self) -> bool {
        [self.y, self.z, self.ydot]
            .iter()
            .all(|v| v.is_finite() && *v >= 0.0)
    }
}

/// A box's cells, inline up to [`CELLS_INLINE`]: planners keep one list per
/// instance, and most boxes meet at most that many domains.
pub type CellList = SmallVec<[SituatedId; CELLS_INLINE]>;

/// The templates a box's falls can land in: inline for the paper's twenty, so that
/// a box's cells (thousands an update online) cost no allocation for them.
type TemplateList = SmallVec<[usize; 24]>;

/// How many cells a [`CellList`] holds without an allocation: 84 % of the boxes
/// of an online planner's instances (100 m of a generated course, 2026-12-21:
/// 3 cells 23 %, 6 cells 33 %, 8 or 9 cells 12 %, 12 cells 8 %).
pub const CELLS_INLINE: usize = 8;

/// The cells a box can meet, and how many parts of it lie in no domain.
#[derive(Debug, Clone, PartialEq)]
pub struct Cells {
    /// Situated policies whose domains the box can meet, sorted, without repeats.
    pub cells: CellList,
    /// Parts of the box that lie in no domain (0: the box lies in the union of the
    /// cells' domains).
    pub missing: u32,
    /// Of the missing parts, those missing only because they reach past the known
    /// span ([`CoverageMap::with_known_span`]): ground not sensed yet, which may
    /// still hold domains. Always 0 without a known span.
    pub unknown: u32,
    /// The span of ground `[lo, hi]` (m) the answer was read from: ground, and the
    /// slots whose situated policies were looked up. A change of ground or of
    /// situated policies wholly outside it leaves the answer as it is, so an
    /// incremental planner recomputes only the cells whose span a change meets.
    pub reads: (f64, f64),
    /// Whether one of the missing parts is the instance's stride, which does not
    /// clear the edges it passes under `δ` ([`CoverageMap::instance_cells`]).
    pub struck: bool,
}

impl Default for Cells {
    fn default() -> Self {
        Cells {
            cells: CellList::new(),
            missing: 0,
            unknown: 0,
            reads: (f64::INFINITY, f64::NEG_INFINITY),
            struck: false,
        }
    }
}

impl Cells {
    /// Whether the box lies in the union of the cells' domains.
    pub fn closed(&self) -> bool {
        self.missing == 0
    }

    /// Whether every missing part reaches ground not sensed yet (and one does):
    /// the box may close once the ground is sensed, where a part that falls into a
    /// known hole or off known ground will not.
    pub fn open_only_at_unknown(&self) -> bool {
        self.missing > 0 && self.unknown == self.missing
    }

    /// Whether the span read meets `[a, b]` (touching counts).
    pub fn reads_meet(&self, a: f64, b: f64) -> bool {
        self.reads.0 <= b && a <= self.reads.1
    }

    fn read(&mut self, lo: f64, hi: f64) {
        self.reads = (self.reads.0.min(lo), self.reads.1.max(hi));
    }
}

/// The situated policy on (segment slot, template), if any.
pub type SlotLookup<'a> = &'a (dyn Fn(i64, usize) -> Option<SituatedId> + Sync);

/// How a [`CoverageMap`] finds the situated policy of a (slot, template).
#[derive(Clone)]
enum BySlot<'a> {
    Map(FastMap<(i64, usize), SituatedId>),
    Lookup(SlotLookup<'a>),
}

impl std::fmt::Debug for BySlot<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BySlot::Map(m) => write!(f, "Map({} policies)", m.len()),
            BySlot::Lookup(_) => write!(f, "Lookup"),
        }
    }
}

impl BySlot<'_> {
    fn get(&self, k: i64, t: usize) -> Option<SituatedId> {
        match self {
            BySlot::Map(m) => m.get(&(k, t)).copied(),
            BySlot::Lookup(f) => f(k, t),
        }
    }
}

/// What [`CoverageMap::cells_of`] reads: the terrain, the templates and the
/// situated policies by (segment slot, template).
#[derive(Debug, Clone)]
pub struct CoverageMap<'a> {
    terrain: &'a Terrain,
    params: Params,
    half_length: f64,
    bands: Vec<(Interval, Interval)>,
    slip: Option<SlipAdjust>,
    by_slot: BySlot<'a>,
    /// The templates' bounding `E × ẏ` rectangle, when their union fills it (the
    /// paper's grid (33) does): then a rectangle inside it is covered.
    tiled: Option<(Interval, Interval)>,
    /// The span of ground sensed so far, for a partial map; `None`: all is known.
    known: Option<(f64, f64)>,
    /// The lowest ground, m: a fall that meets nothing has fallen past it.
    lowest: f64,
}

/// How close to the known span's end a stretch's end or a slot must be, m, to be
/// the sensed edge rather than a known one.
const EDGE_TOLERANCE: f64 = 1e-6;

impl<'a> CoverageMap<'a> {
    /// The map over `situated` on `terrain`.
    pub fn new(
        terrain: &'a Terrain,
        regions: &[TemplateRegions],
        situated: &SlotMap<SituatedId, SituatedPolicy>,
    ) -> Self {
        let by_slot = situated
            .iter()
            .map(|(id, s)| ((s.segment.index, s.template), id))
            .collect();
        Self::build(terrain, regions, BySlot::Map(by_slot))
    }

    /// The map over the situated policies `lookup` finds by (segment slot,
    /// template), on `terrain`: for a planner that keeps its own index of them.
    pub fn with_lookup(
        terrain: &'a Terrain,
        regions: &[TemplateRegions],
        lookup: SlotLookup<'a>,
    ) -> Self {
        Self::build(terrain, regions, BySlot::Lookup(lookup))
    }

    fn build(terrain: &'a Terrain, regions: &[TemplateRegions], by_slot: BySlot<'a>) -> Self {
        let first = regions.first();
        let bands: Vec<(Interval, Interval)> = regions
            .iter()
            .map(|r| (r.template.energy, r.template.velocity))
            .collect();
        let hull = bands
            .iter()
            .fold(None, |h: Option<(Interval, Interval)>, &(e, v)| {
                Some(match h {
                    None => (e, v),
                    Some((he, hv)) => (
                        Interval::new(he.lo.min(e.lo), he.hi.max(e.hi)),
                        Interval::new(hv.lo.min(v.lo), hv.hi.max(v.hi)),
                    ),
                })
            });
        let tiled = hull.filter(|&(e, v)| rectangle_covered(e, v, bands.iter().copied()));
        CoverageMap {
            tiled,
            terrain,
            params: first.map(|r| r.params).unwrap_or_default(),
            half_length: first.map_or(0.075, |r| r.half_length),
            bands,
            slip: first.and_then(|r| r.slip),
            by_slot,
            known: None,
            lowest: terrain
                .regions()
                .iter()
                .map(|r| r.height)
                .fold(f64::INFINITY, f64::min),
        }
    }

    /// The same map for a partial map whose sensed ground spans `[lo, hi]`: parts
    /// of a box missing only because they reach past it are counted as
    /// [`Cells::unknown`] too.
    pub fn with_known_span(mut self, lo: f64, hi: f64) -> Self {
        self.known = Some((lo, hi));
        self
    }

    /// Whether `[lo, hi]` reaches an end of the known span.
    fn reaches_unknown(&self, lo: f64, hi: f64) -> bool {
        self.at_known_lo(lo) || self.at_known_hi(hi)
    }

    /// Whether `y` lies at or before the known span's lower end.
    fn at_known_lo(&self, y: f64) -> bool {
        self.known.is_some_and(|(a, _)| y <= a + EDGE_TOLERANCE)
    }

    /// Whether `y` lies at or past the known span's upper end.
    fn at_known_hi(&self, y: f64) -> bool {
        self.known.is_some_and(|(_, b)| y >= b - EDGE_TOLERANCE)
    }

    /// Whether the stride from liftoff on `si` to `goal`, landing at height
    /// `landing`, keeps clear of the ground when its arrival is off by up to `δ`:
    /// at every ground edge the foot's nominal flight passes (a change of height,
    /// or a hole's side), the flight moved by up to `±δy` horizontally still clears
    /// the edge by `δz`. The arc is concave, so over the shifts its height at the
    /// edge is least at `±δy`. A shift that puts the edge before liftoff asks for
    /// room between the liftoff point and a riser: the leg's clearance at liftoff
    /// over the shift `δ` allows. A flight that skims an edge is struck by a
    /// disturbed one, and by an error in the map of that edge's height.
    pub fn stride_is_robust(
        &self,
        si: &SituatedPolicy,
        landing: f64,
        goal: Apex,
        delta: &Disturbance,
    ) -> bool {
        let arc = si.liftoff_foot_arc(&self.params, goal);
        self.flight_clears(&arc, flight_span(&arc, landing), delta)
    }

    /// [`CoverageMap::stride_is_robust`] for the foot's flight `arc` over `[lo, hi]`.
    fn flight_clears(&self, arc: &BallisticArc, (lo, hi): (f64, f64), delta: &Disturbance) -> bool {
        if arc.vy == 0.0 {
            return true;
        }
        let z_at = |y: f64| {
            let t = (y - arc.y0) / arc.vy;
            arc.z0 + arc.vz * t - 0.5 * arc.g * t * t
        };
        let clears = |y: f64, h: f64| {
            !(lo < y && y < hi)
                || [-delta.y, delta.y]
                    .iter()
                    .all(|d| z_at(y - d) - h >= delta.z)
        };
        ground_edges(self.terrain.regions_overlapping(lo, hi))
            .filter(|e| !e.level)
            .all(|e| clears(e.y, e.height))
    }

    /// What a robust order reads of instance `a`: the cells of the δ-box around its
    /// goal, with one more missing part when its stride does not clear the edges
    /// under `δ` ([`CoverageMap::stride_is_robust`]).
    pub fn instance_cells(
        &self,
        situated: &SlotMap<SituatedId, SituatedPolicy>,
        a: &InstantiatedPolicy,
        delta: &Disturbance,
    ) -> Cells {
        let mut cells = self.cells_of(&delta.box_around(a.goal));
        let clear = a.target.is_none_or(|t| {
            let arc = situated[a.situated].liftoff_foot_arc(&self.params, a.goal);
            let span = flight_span(&arc, situated[t].segment.height);
            cells.read(span.0, span.1);
            self.flight_clears(&arc, span, delta)
        });
        cells.missing += u32::from(!clear);
        cells.struck = !clear;
        cells
    }

    /// The cells the box `b` can meet (see the module docs).
    ///
    /// # Complexity
    /// One fall and one region query per sign of `ẏ` in the box, then one lookup per
    /// cell (about a dozen for the default `δ`).
    pub fn cells_of(&self, b: &Box3) -> Cells {
        let mut out = Cells::default();
        let v = b.ydot;
        if v.lo < 0.0 && 0.0 < v.hi {
            self.add_signed(b, Interval::new(v.lo, 0.0), &mut out);
            self.add_signed(b, Interval::new(0.0, v.hi), &mut out);
        } else {
            self.add_signed(b, v, &mut out);
        }
        out.cells.sort_unstable();
        out.cells.dedup();
        out
    }

    /// The cells of the part of `b` with speeds in `v`, one sign of `ẏ`.
    fn add_signed(&self, b: &Box3, v: Interval, out: &mut Cells) {
        let p = &self.params;
        let mid = Apex::new(
            0.5 * (b.y.lo + b.y.hi),
            0.5 * (b.z.lo + b.z.hi),
            0.5 * (v.lo + v.hi),
        );
        let arc = BallisticArc::foot_fall(p, mid);
        out.read(b.y.lo, b.y.hi);
        let Contact::Touchdown {
            y: y_mid,
            height: h,
            ..
        } = first_contact(self.terrain, &arc, 0.0)
        else {
            self.add_fall_without_ground(mid, out);
            return;
        };
        out.read(y_mid, y_mid);
        let Some(stretch) = self.terrain.flat_extent(y_mid) else {
            out.read(f64::NEG_INFINITY, f64::INFINITY);
            out.missing += 1;
            return;
        };
        let (zeta, fall) = self.fall_onto_stretch(b, v, stretch, h, out);
        self.add_slot_cells(b, v, (zeta, fall), stretch, out);
    }

    /// The box's middle apex `mid` falls onto no ground: one missing part, and
    /// unknown when the fall may reach unsensed ground.
    fn add_fall_without_ground(&self, mid: Apex, out: &mut Cells) {
        let p = &self.params;
        // A fall that meets no ground read all the ground on its way.
        let (lo, hi) = match mid.ydot {
            v if v > 0.0 => (mid.y, f64::INFINITY),
            v if v < 0.0 => (f64::NEG_INFINITY, mid.y),
            _ => (f64::NEG_INFINITY, f64::INFINITY),
        };
        out.read(lo, hi);
        out.missing += 1;
        // Past the lowest ground the fall has travelled at most this far.
        let reach = mid.ydot.abs() * (2.0 * (mid.z - self.lowest - p.rho0).max(0.0) / p.g).sqrt();
        out.unknown += u32::from(self.reaches_unknown(mid.y - reach, mid.y + reach));
    }

    /// The falls from `b` (speeds `v`) onto the flat stretch `(a, e)` of height
    /// `h` under the box's middle: the box's apex heights above the stretch
    /// `ζ` (clamped at 0) and the touchdown range. Counts a missing part for
    /// an apex below the stretch, a fall leaving it, and ground that can
    /// intercept the fall.
    fn fall_onto_stretch(
        &self,
        b: &Box3,
        v: Interval,
        (a, e): (f64, f64),
        h: f64,
        out: &mut Cells,
    ) -> (Interval, Interval) {
        let rho0 = self.params.rho0;
        let zeta = Interval::new(b.z.lo - h - rho0, b.z.hi - h - rho0);
        if zeta.lo < 0.0 {
            out.missing += 1;
        }
        let zeta = Interval::new(zeta.lo.max(0.0), zeta.hi.max(0.0));
        let fall = self.touchdown_range(b.y, zeta, v, 0.0);
        // Beyond the fall, the stretch's extent `(a, e)` is not read: a change there
        // moves `a` or `e` without moving which side of them the fall lies on.
        out.read(fall.lo, fall.hi);
        if fall.lo < a || fall.hi > e {
            out.missing += 1;
            // Unknown when each side that leaves the stretch leaves it at the
            // sensed edge.
            let lo_ok = fall.lo >= a || self.at_known_lo(a);
            let hi_ok = fall.hi <= e || self.at_known_hi(e);
            out.unknown += u32::from(lo_ok && hi_ok);
        }
        if self.intercepted(b.y, fall, (a, e), h) {
            out.missing += 1;
        }
        (zeta, fall)
    }

    /// The situated cells in the slots of the stretch `(a, e)` that the falls
    /// (and, for SLIP, the toe positions) reach, one per template that covers
    /// `ζ` and `v`; a missing part for each slot and template with no cell.
    fn add_slot_cells(
        &self,
        b: &Box3,
        v: Interval,
        (zeta, fall): (Interval, Interval),
        (a, e): (f64, f64),
        out: &mut Cells,
    ) {
        let slots = match &self.slip {
            Some(s) => {
                let toe = self.touchdown_range(b.y, zeta, v, s.toe_offset(1.0));
                Interval::new(fall.lo.min(toe.lo), fall.hi.max(toe.hi))
            }
            None => fall,
        };
        out.read(slots.lo, slots.hi);
        let slots = Interval::new(slots.lo.max(a), slots.hi.min(e));
        let templates = self.templates_for(zeta, v, out);
        let two_l = 2.0 * self.half_length;
        let (k0, k1) = (
            (slots.lo / two_l).floor() as i64,
            (slots.hi / two_l).floor() as i64,
        );
        out.read(k0 as f64 * two_l, (k1 + 1) as f64 * two_l);
        for k in k0..=k1 {
            // A slot the sensed edge cuts may hold a segment once it is sensed.
            let edge = self.reaches_unknown(k as f64 * two_l, (k + 1) as f64 * two_l);
            for &t in &templates {
                match self.by_slot.get(k, t) {
                    Some(id) => out.cells.push(id),
                    None => {
                        out.missing += 1;
                        out.unknown += u32::from(edge);
                    }
                }
            }
        }
    }

    /// The range of `y + ẏ√(2ζ/g) + c·ẏ` over the box: extremes at its corners,
    /// since it is monotone in each coordinate for `ẏ` of one sign.
    fn touchdown_range(&self, y: Interval, zeta: Interval, v: Interval, c: f64) -> Interval {
        let g = self.params.g;
        let mut r = Interval::new(f64::INFINITY, f64::NEG_INFINITY);
        for yy in [y.lo, y.hi] {
            for zz in [zeta.lo, zeta.hi] {
                for vv in [v.lo, v.hi] {
                    let td = yy + vv * (2.0 * zz / g).sqrt() + c * vv;
                    r = Interval::new(r.lo.min(td), r.hi.max(td));
                }
            }
        }
        r
    }

    /// Whether ground off the stretch `(a, e)` of height `h`, higher than it, lies
    /// under some fall from the box: such ground can catch the foot before the
    /// stretch does. Lower ground and holes cannot (the foot is above `h` until it
    /// touches down on the stretch).
    fn intercepted(&self, y: Interval, fall: Interval, (a, e): (f64, f64), h: f64) -> bool {
        let (lo, hi) = (y.lo.min(fall.lo), y.hi.max(fall.hi));
        if a <= lo && hi <= e {
            return false;
        }
        self.terrain
            .regions_overlapping(lo, hi)
            .iter()
            .any(|r| (r.from < a - 1e-9 || r.to > e + 1e-9) && r.height > h + 1e-9)
    }

    /// The templates whose `R_E × R_V` meets the box's energies and speeds; one more
    /// missing part unless their union covers that `E × ẏ` rectangle.
    fn templates_for(&self, zeta: Interval, v: Interval, out: &mut Cells) -> TemplateList {
        let p = &self.params;
        let (v2lo, v2hi) = if v.lo >= 0.0 {
            (v.lo * v.lo, v.hi * v.hi)
        } else {
            (v.hi * v.hi, v.lo * v.lo)
        };
        let energy = Interval::new(
            p.mass * p.g * zeta.lo + 0.5 * p.mass * v2lo,
            p.mass * p.g * zeta.hi + 0.5 * p.mass * v2hi,
        );
        let meets = |a: Interval, b: Interval| a.lo <= b.hi && b.lo <= a.hi;
        let mut ts = TemplateList::new();
        ts.extend(
            (0..self.bands.len())
                .filter(|&t| meets(self.bands[t].0, energy) && meets(self.bands[t].1, v)),
        );
        let inside = |(he, hv): (Interval, Interval)| {
            he.lo <= energy.lo && energy.hi <= he.hi && hv.lo <= v.lo && v.hi <= hv.hi
        };
        let covered = match self.tiled {
            Some(h) if inside(h) => true,
            _ => rectangle_covered(energy, v, ts.iter().map(|&t| self.bands[t])),
        };
        if !covered {
            out.missing += 1;
        }
        ts
    }
}

/// The span `[lo, hi]` (m) of the foot's flight `arc` from liftoff to touchdown at
/// height `landing`: the ground [`CoverageMap::stride_is_robust`] reads.
fn flight_span(arc: &BallisticArc, landing: f64) -> (f64, f64) {
    let t_td = arc.descending_time_at(landing).unwrap_or(0.0);
    let (ya, _) = arc.at(0.0);
    let (yb, _) = arc.at(t_td);
    (ya.min(yb), ya.max(yb))
}

/// Whether the closed rectangles `rects` cover the closed rectangle `ex × vx`:
/// every elementary cell between the rectangles' edges has its centre covered.
fn rectangle_covered(
    ex: Interval,
    vx: Interval,
    rects: impl Iterator<Item = (Interval, Interval)> + Clone,
) -> bool {
    let cuts = |lo: f64, hi: f64, ends: Vec<f64>| {
        let mut c: Vec<f64> = ends.into_iter().filter(|x| lo < *x && *x < hi).collect();
        c.extend([lo, hi]);
        c.sort_by(f64::total_cmp);
        c.dedup();
        c
    };
    let ec = cuts(
        ex.lo,
        ex.hi,
        rects.clone().flat_map(|(e, _)| [e.lo, e.hi]).collect(),
    );
    let vc = cuts(
        vx.lo,
        vx.hi,
        rects.clone().flat_map(|(_, v)| [v.lo, v.hi]).collect(),
    );
    let mid = |c: &[f64], i: usize| {
        if c.len() == 1 {
            c[0]
        } else {
            0.5 * (c[i] + c[i + 1])
        }
    };
    let (ne, nv) = (
        ec.len().saturating_sub(1).max(1),
        vc.len().saturating_sub(1).max(1),
    );
    (0..ne).all(|i| {
        (0..nv).all(|j| {
            let (x, y) = (mid(&ec, i), mid(&vc, j));
            rects.clone().any(|(e, v)| e.contains(x) && v.contains(y))
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rectangles_cover_only_without_gaps() {
        let i = Interval::new;
        let grid = [
            (i(0.0, 1.0), i(0.0, 1.0)),
            (i(1.0, 2.0), i(0.0, 1.0)),
            (i(0.0, 2.0), i(1.0, 2.0)),
        ];
        assert!(rectangle_covered(
            i(0.5, 1.5),
            i(0.5, 1.5),
            grid.iter().copied()
        ));
        assert!(!rectangle_covered(
            i(0.5, 2.5),
            i(0.5, 1.5),
            grid.iter().copied()
        ));
        let holed = [grid[0], grid[2]];
        assert!(!rectangle_covered(
            i(0.5, 1.5),
            i(0.5, 1.5),
            holed.iter().copied()
        ));
        assert!(rectangle_covered(
            i(0.2, 0.2),
            i(0.5, 0.5),
            holed.iter().copied()
        ));
    }
}
