//! Tests of the intermediate-goal choice (31) through the shape table: against a
//! reference that scores every grid candidate in the world frame (the algorithm
//! before the table), independence of the order a [`ChoiceTable`] is filled in,
//! and soundness of the terrain interval a choice reports it read.

use super::*;
use crate::collision::CollisionParams;
use crate::plan::PlanConfig;
use crate::terrain::Region;
use std::collections::HashMap;
use std::time::Instant;

/// Goals and margins of the new path and the reference agree within this.
const TOL: f64 = 1e-9;

/// Long flat parts, steps up and down, a gap, a narrow pit, and two touching
/// regions of one height (one flat extent, but a boundary that the clearance walk
/// sees, so the terrain search runs over ground that is flat).
fn handmade() -> Terrain {
    Terrain::builder()
        .flat(-1.0..2.4, 0.0)
        .flat(2.4..3.0, 0.3)
        .flat(3.0..3.6, 0.55)
        .flat(3.6..4.2, 0.2)
        // gap 4.2 .. 4.8
        .flat(4.8..6.6, 0.1)
        .flat(6.6..8.4, 0.1)
        .flat(8.4..8.85, -0.25)
        .flat(8.85..9.3, 0.0)
        .flat(9.3..12.0, 0.4)
        .build()
        .unwrap()
}

/// A course with its situated policies, as [`crate::plan::Plan::build`] makes them.
struct Course {
    name: String,
    regions: Vec<TemplateRegions>,
    terrain: Terrain,
    geometry: TerrainGeometry,
    situated: Vec<SituatedPolicy>,
}

impl Course {
    fn new(name: &str, terrain: Terrain) -> Self {
        let config = PlanConfig::default();
        let regions = config.template_regions().unwrap();
        let geometry = TerrainGeometry::new(&terrain, CollisionParams::default()).unwrap();
        let mut situated = Vec::new();
        for seg in terrain.segments(config.policy.half_length) {
            let seg = config.capped(seg);
            for r in &regions {
                situated.push(SituatedPolicy::new(r, seg));
            }
        }
        Course {
            name: name.to_owned(),
            regions,
            terrain,
            geometry,
            situated,
        }
    }

    fn builtin(name: &str) -> Self {
        Course::new(name, Terrain::builtin(name).unwrap())
    }

    /// Every pair `(i, j)` whose goal box meets `j`'s domain box (the indexed
    /// broad phase of `Plan::build`), in `Plan::build`'s order.
    fn pairs(&self) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for (i, si) in self.situated.iter().enumerate() {
            for (j, sj) in self.situated.iter().enumerate() {
                if si.goal_box.intersects(&sj.domain_box) {
                    out.push((i, j));
                }
            }
        }
        out
    }

    fn ri(&self, i: usize) -> &TemplateRegions {
        &self.regions[self.situated[i].template]
    }

    fn describe(&self, i: usize, j: usize) -> String {
        let (si, sj) = (&self.situated[i], &self.situated[j]);
        format!(
            "{}: i = template {} on segment {} (centre {}, height {}), \
             j = template {} on segment {} (centre {}, height {})",
            self.name,
            si.template,
            si.segment.index,
            si.segment.center,
            si.segment.height,
            sj.template,
            sj.segment.index,
            sj.segment.center,
            sj.segment.height
        )
    }
}

/// Every pair of `pairs` at stride `stride`, starting at `offset`.
fn strided(pairs: &[(usize, usize)], stride: usize, offset: usize) -> Vec<(usize, usize)> {
    pairs.iter().skip(offset).step_by(stride).copied().collect()
}

// ---------------------------------------------------------------------------
// The reference: the algorithm before the shape table, in the world frame.
// ---------------------------------------------------------------------------

/// The nominal flight of the virtual foot, world frame (liftoff on `si` through
/// `goal`, down to `sj`'s height).
fn ref_flight(
    ri: &TemplateRegions,
    si: &SituatedPolicy,
    sj: &SituatedPolicy,
    goal: Apex,
) -> (BallisticArc, f64) {
    let arc = si.liftoff_foot_arc(&ri.params, goal);
    let t_td = arc.descending_time_at(sj.segment.height).unwrap_or(0.0);
    (arc, t_td)
}

/// What the reference did, besides its answer.
#[derive(Debug, Clone, Copy, Default)]
struct RefTrace {
    /// The refined best's flight was blocked.
    blocked: bool,
}

/// The old algorithm: every grid candidate scored in grid order, world frame.
fn reference_choose(
    ri: &TemplateRegions,
    si: &SituatedPolicy,
    rj: &TemplateRegions,
    sj: &SituatedPolicy,
    terrain: &Terrain,
    geometry: Option<&TerrainGeometry>,
) -> Option<GoalChoice> {
    reference_traced(ri, si, rj, sj, terrain, geometry).0
}

fn reference_traced(
    ri: &TemplateRegions,
    si: &SituatedPolicy,
    rj: &TemplateRegions,
    sj: &SituatedPolicy,
    terrain: &Terrain,
    geometry: Option<&TerrainGeometry>,
) -> (Option<GoalChoice>, RefTrace) {
    let mut trace = RefTrace::default();
    let p = &ri.params;
    // The energy pre-check.
    let dh = si.segment.height - sj.segment.height;
    let (s2_lo, s2_hi, vz2_hi) = ri.goal_velocities.sample_speed2;
    let e = |s2: f64| 0.5 * p.mass * s2 + p.mass * p.g * dh;
    let energy = rj.template.energy;
    if e(s2_hi) < energy.lo || e(s2_lo) > energy.hi || vz2_hi / (2.0 * p.g) + dh < 0.0 {
        return (None, trace);
    }
    let vel = rj.template.velocity;
    let cands = ri.goal_velocities.samples_with_speed_in(vel.lo, vel.hi);
    // World frame throughout: `goal_for` on the world-frame policies.
    let world = |v: [f64; 2]| goal_for(ri, si, rj, sj, v);
    let clearance = |c: GoalChoice| match geometry {
        Some(_) => {
            let (arc, t_td) = ref_flight(ri, si, sj, c.goal);
            let clear = edge_clearance(terrain, &arc, 0.0, t_td);
            GoalChoice {
                margin: c.margin.min(clear),
                ..c
            }
        }
        None => c,
    };
    let mut best: Option<(GoalChoice, [f64; 2])> = None;
    for &v in cands {
        if let Some(c) = world(v) {
            if best.is_none_or(|(b, _)| c.margin > b.margin) {
                let c = clearance(c);
                if best.is_none_or(|(b, _)| c.margin > b.margin) {
                    best = Some((c, v));
                }
            }
        }
    }
    let Some((mut choice, mut v)) = best else {
        return (None, trace);
    };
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
                if let Some(c) = world(cand).map(clearance) {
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
        return (Some(choice), trace);
    };
    // `Pair::flight_is_clear` reads only `si`, `sj` and the terrain (world frame).
    let pair = Pair {
        ri,
        si,
        rj,
        sj,
        fi: *si,
        fj: *sj,
        read: Cell::new((f64::INFINITY, f64::NEG_INFINITY)),
    };
    if pair.flight_is_clear(terrain, geometry, choice.goal) {
        return (Some(choice), trace);
    }
    trace.blocked = true;
    let mut all: Vec<GoalChoice> = cands
        .iter()
        .filter_map(|&v| world(v))
        .map(clearance)
        .collect();
    // Stable: grid order on ties.
    all.sort_by(|a, b| b.margin.total_cmp(&a.margin));
    let found = all
        .into_iter()
        .find(|c| c.margin > 0.0 && pair.flight_is_clear(terrain, geometry, c.goal));
    (found, trace)
}

// ---------------------------------------------------------------------------
// Which branch of `choose` a pair takes, worked out from the shape.
// ---------------------------------------------------------------------------

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Path {
    /// No grid candidate meets the domain (or the energy pre-check failed).
    Empty,
    /// No collision geometry: the free choice.
    NoGeometry,
    /// Flat ground under every flight the free search scored.
    Flat,
    /// The search on terrain.
    Search,
}

fn path_of(shape: &ShapeChoices, si: &SituatedPolicy, terrain: &Terrain, geometry: bool) -> Path {
    match shape.free {
        None => Path::Empty,
        Some(_) if !geometry => Path::NoGeometry,
        Some(f) => {
            let c = si.segment.center;
            if terrain.is_flat_over(c + f.hull.0 - READ_PAD, c + f.hull.1 + READ_PAD) {
                Path::Flat
            } else {
                Path::Search
            }
        }
    }
}

fn agree(a: Option<GoalChoice>, b: Option<GoalChoice>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) => {
            (a.goal.y - b.goal.y).abs() <= TOL
                && (a.goal.z - b.goal.z).abs() <= TOL
                && (a.goal.ydot - b.goal.ydot).abs() <= TOL
                && (a.margin - b.margin).abs() <= TOL
        }
        _ => false,
    }
}

fn show(c: Option<GoalChoice>) -> String {
    match c {
        None => "None".into(),
        Some(c) => format!(
            "goal [{:.15}, {:.15}, {:.15}] margin {:.15e}",
            c.goal.y, c.goal.z, c.goal.ydot, c.margin
        ),
    }
}

/// Per-path counts of one comparison run.
#[derive(Debug, Default, Clone, Copy)]
struct Counts {
    pairs: usize,
    some_geometry: usize,
    some_free: usize,
    empty: usize,
    no_geometry: usize,
    flat: usize,
    search: usize,
    blocked: usize,
    pruned: usize,
    /// Blocked, and the fallback found another clear candidate.
    rescued: usize,
    /// Pairs whose new and reference answers are not bit-identical (but agree
    /// within [`TOL`]): the two frames round differently.
    inexact: usize,
    /// Largest difference in any component of an agreeing pair.
    max_diff: f64,
}

impl Counts {
    fn add(&mut self, o: &Counts) {
        self.pairs += o.pairs;
        self.some_geometry += o.some_geometry;
        self.some_free += o.some_free;
        self.empty += o.empty;
        self.no_geometry += o.no_geometry;
        self.flat += o.flat;
        self.search += o.search;
        self.blocked += o.blocked;
        self.pruned += o.pruned;
        self.rescued += o.rescued;
        self.inexact += o.inexact;
        self.max_diff = self.max_diff.max(o.max_diff);
    }

    fn diff(&mut self, a: Option<GoalChoice>, b: Option<GoalChoice>) {
        if let (Some(a), Some(b)) = (a, b) {
            let d = [
                a.goal.y - b.goal.y,
                a.goal.z - b.goal.z,
                a.goal.ydot - b.goal.ydot,
                a.margin - b.margin,
            ]
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()));
            self.inexact += usize::from(d != 0.0);
            if d <= TOL {
                self.max_diff = self.max_diff.max(d);
            }
        }
    }
}

/// Compares `choose_goal` (with and without geometry) with the reference on
/// `pairs`; disagreements are appended to `bad`.
fn compare(course: &Course, pairs: &[(usize, usize)], bad: &mut Vec<String>) -> Counts {
    let mut n = Counts::default();
    let (terrain, geometry) = (&course.terrain, &course.geometry);
    for &(i, j) in pairs {
        let (si, sj) = (&course.situated[i], &course.situated[j]);
        let (ri, rj) = (course.ri(i), course.ri(j));
        let (_, shape) = ChoiceTable::compute(ri, si, rj, sj);
        n.pairs += 1;

        // Without geometry.
        let mut wk = ChoiceWork::default();
        let new = choose_goal(ri, si, rj, sj, terrain, None, &mut wk);
        let old = reference_choose(ri, si, rj, sj, terrain, None);
        match path_of(&shape, si, terrain, false) {
            Path::Empty => n.empty += 1,
            _ => n.no_geometry += 1,
        }
        n.some_free += usize::from(new.is_some());
        n.diff(new, old);
        if !agree(new, old) {
            bad.push(format!(
                "[no geometry] {}\n    new {}\n    ref {}",
                course.describe(i, j),
                show(new),
                show(old)
            ));
        }
        if wk.read.0 <= wk.read.1 || wk.blocked || wk.pruned {
            bad.push(format!(
                "[no geometry] {}: read {:?}, blocked {}, pruned {}",
                course.describe(i, j),
                wk.read,
                wk.blocked,
                wk.pruned
            ));
        }

        // With geometry.
        let mut wk = ChoiceWork::default();
        let new = choose_goal(ri, si, rj, sj, terrain, Some(geometry), &mut wk);
        let (old, trace) = reference_traced(ri, si, rj, sj, terrain, Some(geometry));
        let path = path_of(&shape, si, terrain, true);
        match path {
            Path::Empty => {}
            Path::NoGeometry => unreachable!(),
            Path::Flat => n.flat += 1,
            Path::Search => n.search += 1,
        }
        n.blocked += usize::from(wk.blocked);
        n.pruned += usize::from(wk.pruned);
        n.rescued += usize::from(wk.blocked && !wk.pruned);
        n.diff(new, old);
        n.some_geometry += usize::from(new.is_some());
        if !agree(new, old) || wk.blocked != trace.blocked {
            bad.push(format!(
                "[geometry, {path:?}] {}\n    new {} (blocked {})\n    ref {} (blocked {})",
                course.describe(i, j),
                show(new),
                wk.blocked,
                show(old),
                trace.blocked
            ));
        }
        // On flat ground an unblocked choice is the free one, moved.
        if path == Path::Flat && !wk.blocked {
            let moved = shape.free.map(|f| GoalChoice {
                goal: Apex::new(
                    si.segment.center + f.choice.goal.y,
                    si.segment.height + f.choice.goal.z,
                    f.choice.goal.ydot,
                ),
                margin: f.choice.margin,
            });
            assert_eq!(
                choice_bits(new),
                choice_bits(moved),
                "{}",
                course.describe(i, j)
            );
        }
    }
    n
}

/// The new path equals the reference on the builtin rough courses and a
/// hand-made one, on every branch.
#[test]
fn choice_matches_the_reference_on_every_path() {
    let start = Instant::now();
    let courses = [
        (Course::builtin("rough-10m"), 3),
        (Course::builtin("well-14m"), 3),
        (Course::builtin("risers-12m"), 5),
        (Course::new("handmade", handmade()), 3),
    ];
    let mut bad = Vec::new();
    let mut total = Counts::default();
    for (course, stride) in &courses {
        let all = course.pairs();
        let n = compare(course, &strided(&all, *stride, 3), &mut bad);
        eprintln!(
            "{} ({} pairs, stride {stride}): {n:?}",
            course.name,
            all.len()
        );
        total.add(&n);
    }
    eprintln!("total: {total:?}, {:.2} s", start.elapsed().as_secs_f64());
    let shown: Vec<&String> = bad.iter().take(30).collect();
    assert!(
        bad.is_empty(),
        "{} disagreements with the reference, first {}:\n{}",
        bad.len(),
        shown.len(),
        shown
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n")
    );
    // Coverage: a few thousand non-None choices, and every branch taken.
    assert!(total.some_free >= 3000, "{total:?}");
    assert!(total.some_geometry >= 3000, "{total:?}");
    assert!(total.empty >= 1000, "{total:?}");
    assert!(total.no_geometry >= 3000, "{total:?}");
    assert!(total.flat >= 1000, "{total:?}");
    assert!(total.search >= 1000, "{total:?}");
    assert!(total.blocked >= 100, "{total:?}");
    assert!(total.pruned >= 100, "{total:?}");
    assert!(total.rescued >= 10, "{total:?}");
}

// ---------------------------------------------------------------------------
// The table's entries are pure functions of the shape.
// ---------------------------------------------------------------------------

fn choice_bits(c: Option<GoalChoice>) -> Option<[u64; 4]> {
    c.map(|c| {
        [
            c.goal.y.to_bits(),
            c.goal.z.to_bits(),
            c.goal.ydot.to_bits(),
            c.margin.to_bits(),
        ]
    })
}

fn work_bits(w: &ChoiceWork) -> (usize, bool, bool, u64, u64) {
    (
        w.candidates,
        w.blocked,
        w.pruned,
        w.read.0.to_bits(),
        w.read.1.to_bits(),
    )
}

/// Bit-identical shape entries.
fn same_shape(a: &ShapeChoices, b: &ShapeChoices) -> bool {
    let sc = |s: &Scored| {
        (
            s.v.map(f64::to_bits),
            [s.goal.y, s.goal.z, s.goal.ydot, s.margin].map(f64::to_bits),
            s.index,
        )
    };
    let free = |f: &Option<FreeChoice>| {
        f.map(|f| {
            (
                choice_bits(Some(f.choice)),
                f.hull.0.to_bits(),
                f.hull.1.to_bits(),
            )
        })
    };
    a.candidates == b.candidates
        && free(&a.free) == free(&b.free)
        && a.scored.len() == b.scored.len()
        && a.scored.iter().zip(&b.scored).all(|(x, y)| sc(x) == sc(y))
}

/// A table filled first from another course, then in reverse pair order, gives
/// bit-identical choices (and work) to scoring each pair's shape afresh.
#[test]
fn table_fill_order_does_not_change_choices() {
    let start = Instant::now();
    let course = Course::builtin("rough-10m");
    let other = Course::new("handmade", handmade());
    let mut table = ChoiceTable::new();
    // Which pair (course, y of i) first computed each shape.
    let mut first: HashMap<PairShape, (u8, u64)> = HashMap::new();
    for &(i, j) in strided(&other.pairs(), 4, 1).iter().rev() {
        let (si, sj) = (&other.situated[i], &other.situated[j]);
        first
            .entry(PairShape::of(si, sj))
            .or_insert((1, si.segment.center.to_bits()));
        table.entry(other.ri(i), si, other.ri(j), sj);
    }
    let prefilled = table.len();
    let (terrain, geometry) = (&course.terrain, &course.geometry);
    let (mut pairs, mut elsewhere, mut other_course, mut some) = (0, 0, 0, 0);
    for &(i, j) in strided(&course.pairs(), 3, 2).iter().rev() {
        let (si, sj) = (&course.situated[i], &course.situated[j]);
        let (ri, rj) = (course.ri(i), course.ri(j));
        let key = PairShape::of(si, sj);
        let who = *first.entry(key).or_insert((0, si.segment.center.to_bits()));
        let entry = table.entry(ri, si, rj, sj);
        // The entry equals the shape scored from this very pair.
        let (k, fresh) = ChoiceTable::compute(ri, si, rj, sj);
        assert_eq!(k, key);
        assert!(same_shape(&entry, &fresh), "{}", course.describe(i, j));
        pairs += 1;
        let met_elsewhere = who != (0, si.segment.center.to_bits());
        elsewhere += usize::from(met_elsewhere);
        other_course += usize::from(who.0 == 1);
        for g in [None, Some(geometry)] {
            let mut wa = ChoiceWork::default();
            let a = choose_goal_with(&entry, ri, si, rj, sj, terrain, g, &mut wa);
            let mut wb = ChoiceWork::default();
            let b = choose_goal(ri, si, rj, sj, terrain, g, &mut wb);
            assert_eq!(
                (choice_bits(a), work_bits(&wa)),
                (choice_bits(b), work_bits(&wb)),
                "{} (geometry {})",
                course.describe(i, j),
                g.is_some()
            );
            some += usize::from(a.is_some() && met_elsewhere);
        }
    }
    eprintln!(
        "{pairs} pairs, {prefilled} shapes prefilled from another course, {elsewhere} pairs \
         whose shape was first met elsewhere ({other_course} on the other course), \
         {some} non-None choices from such entries, {:.2} s",
        start.elapsed().as_secs_f64()
    );
    assert!(prefilled > 1000);
    assert!(elsewhere * 2 > pairs, "{elsewhere} of {pairs}");
    assert!(other_course >= 1000, "{other_course}");
    assert!(some >= 3000, "{some}");
}

// ---------------------------------------------------------------------------
// The read interval.
// ---------------------------------------------------------------------------

/// Whether region `r` keeps `s` as it is (does not reach the segment's span).
fn spares(r: &Region, s: &SituatedPolicy) -> bool {
    r.to < s.segment.left() - 1e-9 || r.from > s.segment.right() + 1e-9
}

/// `terrain` with the heights of regions `which` shifted by `dz`, and its geometry.
fn shifted(terrain: &Terrain, which: &[usize], dz: f64) -> (Terrain, TerrainGeometry) {
    let t = terrain
        .with_heights_perturbed(|k, r| {
            if which.contains(&k) {
                r.height + dz
            } else {
                r.height
            }
        })
        .unwrap();
    let g = TerrainGeometry::new(&t, CollisionParams::default()).unwrap();
    (t, g)
}

/// Ground changed only outside the reported read interval leaves the choice (and
/// its work) unchanged; ground changed inside it changes some choices.
#[test]
fn ground_outside_the_read_interval_does_not_change_the_choice() {
    let start = Instant::now();
    let courses = [
        Course::builtin("rough-10m"),
        Course::builtin("well-14m"),
        Course::new("handmade", handmade()),
    ];
    let (mut checked, mut outside_checks, mut inside_checks, mut changed) = (0, 0, 0, 0);
    let mut by_path = [0usize; 4];
    let mut changed_by_path = [0usize; 4];
    let (mut empty, mut no_geometry) = (0, 0);
    for course in &courses {
        let terrain = &course.terrain;
        let all = course.pairs();
        // The pairs whose regions meet, at a stride.
        let mut table = ChoiceTable::new();
        let live: Vec<(usize, usize)> = strided(&all, 5, 4)
            .into_iter()
            .filter(|&(i, j)| {
                let (si, sj) = (&course.situated[i], &course.situated[j]);
                let shape = table.entry(course.ri(i), si, course.ri(j), sj);
                if shape.is_empty() {
                    // Nothing read.
                    let mut wk = ChoiceWork::default();
                    let c = choose_goal_with(
                        &shape,
                        course.ri(i),
                        si,
                        course.ri(j),
                        sj,
                        terrain,
                        Some(&course.geometry),
                        &mut wk,
                    );
                    assert!(c.is_none() && wk.read.0 > wk.read.1);
                    empty += 1;
                }
                !shape.is_empty()
            })
            .collect();
        for (n, &(i, j)) in live.iter().enumerate() {
            let (si, sj) = (&course.situated[i], &course.situated[j]);
            let (ri, rj) = (course.ri(i), course.ri(j));
            let shape = table.entry(ri, si, rj, sj);
            let path = path_of(&shape, si, terrain, true);
            let mut wk = ChoiceWork::default();
            let c = choose_goal(ri, si, rj, sj, terrain, Some(&course.geometry), &mut wk);
            let (lo, hi) = wk.read;
            assert!(lo <= hi, "{}", course.describe(i, j));
            // Without geometry nothing is read, and nothing can change the choice.
            if n % 8 == 0 {
                let mut w0 = ChoiceWork::default();
                let c0 = choose_goal(ri, si, rj, sj, terrain, None, &mut w0);
                assert!(w0.read.0 > w0.read.1);
                let others: Vec<usize> = (0..terrain.regions().len())
                    .filter(|&k| {
                        let r = &terrain.regions()[k];
                        spares(r, si) && spares(r, sj)
                    })
                    .collect();
                let (t2, _) = shifted(terrain, &others, 0.83);
                let mut w1 = ChoiceWork::default();
                let c1 = choose_goal(ri, si, rj, sj, &t2, None, &mut w1);
                assert_eq!(choice_bits(c0), choice_bits(c1));
                no_geometry += 1;
            }
            let regions = terrain.regions();
            let keeps = |k: &usize| spares(&regions[*k], si) && spares(&regions[*k], sj);
            let outside: Vec<usize> = (0..regions.len())
                .filter(|&k| regions[k].to < lo || regions[k].from > hi)
                .filter(keeps)
                .collect();
            let inside: Vec<usize> = (0..regions.len())
                .filter(|&k| !(regions[k].to < lo || regions[k].from > hi))
                .filter(keeps)
                .collect();
            checked += 1;
            let p = path as usize;
            by_path[p] += 1;
            if !outside.is_empty() {
                for dz in [0.37, -0.29, 1.5] {
                    let (t2, g2) = shifted(terrain, &outside, dz);
                    let mut w2 = ChoiceWork::default();
                    let c2 = choose_goal(ri, si, rj, sj, &t2, Some(&g2), &mut w2);
                    assert_eq!(
                        (choice_bits(c2), work_bits(&w2)),
                        (choice_bits(c), work_bits(&wk)),
                        "{}: regions {outside:?} (outside the read interval [{lo}, {hi}]) \
                         shifted by {dz} changed the choice",
                        course.describe(i, j)
                    );
                }
                outside_checks += 1;
            }
            if !inside.is_empty() {
                let (t3, g3) = shifted(terrain, &inside, 1.0);
                let mut w3 = ChoiceWork::default();
                let c3 = choose_goal(ri, si, rj, sj, &t3, Some(&g3), &mut w3);
                inside_checks += 1;
                if choice_bits(c3) != choice_bits(c) {
                    changed += 1;
                    changed_by_path[p] += 1;
                }
            }
        }
    }
    eprintln!(
        "{checked} pairs checked (by path {by_path:?}), {empty} with nothing to read, \
         {no_geometry} without geometry; {outside_checks} with ground outside the read \
         interval shifted (unchanged), {inside_checks} with ground inside shifted, \
         {changed} changed (by path {changed_by_path:?}), {:.2} s",
        start.elapsed().as_secs_f64()
    );
    assert!(checked >= 2000, "{checked}");
    assert!(empty >= 1000, "{empty}");
    assert!(no_geometry >= 200, "{no_geometry}");
    assert!(outside_checks >= 1500, "{outside_checks}");
    assert!(by_path[Path::Flat as usize] >= 500 && by_path[Path::Search as usize] >= 500);
    // Teeth: ground the choice did read does matter.
    assert!(changed >= 50, "{changed} of {inside_checks}");
}

/// The shortcut of [`Pair::flight_is_clear`] over flat ground: wherever
/// `body_clears_flat_ground` and the flatness test let it skip the body and leg
/// checks, running those checks finds them clear. Flights of many speeds and
/// heights from liftoff points across every region of the test courses, the
/// skipped ones and a count of how many there were.
#[test]
fn flat_ground_shortcut_only_skips_clear_checks() {
    let params = crate::model::Params::default();
    let c = CollisionParams::default();
    let reach = c.body_radius * (1.0 + c.sagitta_fraction) + READ_PAD;
    let (mut skipped, mut checked) = (0usize, 0usize);
    for terrain in [
        handmade(),
        Terrain::builtin("rough-10m").unwrap(),
        Terrain::builtin("well-14m").unwrap(),
    ] {
        let geometry = TerrainGeometry::new(&terrain, c).unwrap();
        let (a, b) = terrain.span();
        let mut y0 = a;
        while y0 < b {
            y0 += 0.013;
            let Some(h) = terrain.height_at(y0) else {
                continue;
            };
            for vy in [-2.4, -1.1, -0.3, 0.0, 0.4, 1.2, 2.4] {
                for vz in [0.5, 1.5, 2.5, 3.5] {
                    let arc = BallisticArc::new(y0, h, vy, vz, params.g);
                    let t_td = arc.descending_time_at(h).unwrap_or(0.0);
                    let (y1, _) = arc.at(t_td);
                    let flat = terrain.is_flat_over(y0.min(y1) - reach, y0.max(y1) + reach);
                    checked += 1;
                    if !(flat && body_clears_flat_ground(&c, params.rho0, arc.g, t_td)) {
                        continue;
                    }
                    skipped += 1;
                    let body = arc.shifted(0.0, params.rho0);
                    assert!(
                        geometry.body_arc_collides(&body, 0.0, t_td).is_none(),
                        "body hits flat ground: y0 {y0}, v ({vy}, {vz})"
                    );
                    for y in [y0, y1] {
                        assert!(
                            !geometry.leg_collides((y, h + params.rho0), (y, h)),
                            "leg hits flat ground at {y}"
                        );
                    }
                }
            }
        }
    }
    assert!(
        skipped > 5_000 && skipped < checked,
        "{skipped} of {checked}"
    );
}

/// The shortcut refuses parameters under which the checks could find a contact:
/// a body as large as the leg, or chords too few for the sagitta bound.
#[test]
fn flat_ground_shortcut_refuses_unsafe_parameters() {
    let c = CollisionParams::default();
    let rho0 = crate::model::Params::default().rho0;
    assert!(body_clears_flat_ground(&c, rho0, 9.81, 1.0));
    let big = CollisionParams {
        body_radius: rho0,
        ..c
    };
    assert!(!body_clears_flat_ground(&big, rho0, 9.81, 1.0));
    let few = CollisionParams { max_chords: 1, ..c };
    assert!(!body_clears_flat_ground(&few, rho0, 9.81, 1.0));
    let no_toe = CollisionParams {
        toe_tolerance: 0.0,
        ..c
    };
    assert!(!body_clears_flat_ground(&no_toe, rho0, 9.81, 1.0));
}

/// A table with a small budget forgets shapes but never answers differently, and
/// holds at most two generations' worth.
#[test]
fn a_small_table_stays_small_and_answers_as_a_large_one() {
    let course = Course::builtin("rough-10m");
    let budget = 256 << 10;
    let mut small = ChoiceTable::with_budget(budget);
    let mut large = ChoiceTable::with_budget(usize::MAX);
    let (terrain, geometry) = (&course.terrain, Some(&course.geometry));
    let mut largest = 0;
    for &(i, j) in strided(&course.pairs(), 2, 0).iter() {
        let (si, sj) = (&course.situated[i], &course.situated[j]);
        let (ri, rj) = (course.ri(i), course.ri(j));
        let (a, b) = (small.entry(ri, si, rj, sj), large.entry(ri, si, rj, sj));
        largest = largest.max(a.bytes());
        assert!(same_shape(&a, &b), "{}", course.describe(i, j));
        let (mut wa, mut wb) = (ChoiceWork::default(), ChoiceWork::default());
        assert_eq!(
            choice_bits(choose_goal_with(
                &a, ri, si, rj, sj, terrain, geometry, &mut wa
            )),
            choice_bits(choose_goal_with(
                &b, ri, si, rj, sj, terrain, geometry, &mut wb
            )),
        );
        assert!(
            small.bytes() <= 2 * budget + largest,
            "{} bytes",
            small.bytes()
        );
    }
    assert!(
        large.bytes() > 4 * budget,
        "the course must overflow the small table"
    );
    assert!(small.len() < large.len());
}
