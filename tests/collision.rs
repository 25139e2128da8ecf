//! Property tests of `stride_core::collision` (issue 4's "Done when") against an
//! independent reference written here from the regions alone, without parry: the
//! ground is the union of the rectangles `[from, to] × [floor, height]`, and the
//! distance from a point to it is the least distance to those rectangles (zero
//! inside). A ball of radius `r` centred at `p` touches the ground iff that distance
//! is at most `r`.
//!
//! 1. A ball cast along a straight chord agrees with dense point sampling of the chord.
//! 2. An arc that clears the ground by the radius plus a margin is never reported.
//! 3. An arc that passes through a riser (or a hole's wall) below its top always is,
//!    no later than the crossing, and where the ball really is near the ground.
//! 4. `ball_intersects`, `segment_intersects` and `leg_collides` agree with the
//!    reference distances.
//!
//! Terrains: random small ones with steps and holes, and the built-in `rough-10m`.

use proptest::prelude::*;
use stride_core::collision::{CollisionParams, TerrainGeometry};
use stride_core::flight::BallisticArc;
use stride_core::terrain::{Region, Terrain};

const G: f64 = 9.81;
/// Agreement tolerance on distances, m (parry's GJK converges far tighter).
const TOL: f64 = 1e-6;
/// The clearance margin of property 2, m.
const MARGIN: f64 = 1e-3;

// ---------------------------------------------------------------------------
// The independent reference.

/// The ground's rectangles `(y0, y1, z0, z1)`, down to the same floor as the
/// geometry's (default 5 m below the lowest ground).
fn rectangles(terrain: &Terrain) -> Vec<[f64; 4]> {
    let floor_depth = CollisionParams::default().floor_depth;
    let lowest = terrain
        .regions()
        .iter()
        .map(|r| r.height)
        .fold(f64::INFINITY, f64::min);
    let floor = lowest - floor_depth;
    terrain
        .regions()
        .iter()
        .map(|r| [r.from, r.to, floor, r.height])
        .collect()
}

/// Distance from `(y, z)` to the ground, 0 inside.
fn distance(rects: &[[f64; 4]], (y, z): (f64, f64)) -> f64 {
    rects
        .iter()
        .map(|&[y0, y1, z0, z1]| {
            let dy = (y0 - y).max(y - y1).max(0.0);
            let dz = (z0 - z).max(z - z1).max(0.0);
            dy.hypot(dz)
        })
        .fold(f64::INFINITY, f64::min)
}

/// How deep `(y, z)` lies inside the ground (0 outside): its distance to the nearest
/// side of a rectangle containing it (a lower bound on the depth in the union).
fn depth(rects: &[[f64; 4]], (y, z): (f64, f64)) -> f64 {
    rects
        .iter()
        .map(|&[y0, y1, z0, z1]| (y - y0).min(y1 - y).min(z - z0).min(z1 - z).max(0.0))
        .fold(0.0, f64::max)
}

fn point_segment(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let s = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p.0 - a.0 - s * dx).hypot(p.1 - a.1 - s * dy)
}

/// Whether the segment meets the closed rectangle (Liang–Barsky clipping).
fn segment_meets_rect(a: (f64, f64), b: (f64, f64), [y0, y1, z0, z1]: [f64; 4]) -> bool {
    let (dy, dz) = (b.0 - a.0, b.1 - a.1);
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    for (p, q) in [
        (-dy, a.0 - y0),
        (dy, y1 - a.0),
        (-dz, a.1 - z0),
        (dz, z1 - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let r = q / p;
            if p < 0.0 {
                lo = lo.max(r);
            } else {
                hi = hi.min(r);
            }
        }
    }
    lo <= hi
}

/// Exact distance from the segment to the ground, 0 if it meets it.
fn segment_distance(rects: &[[f64; 4]], a: (f64, f64), b: (f64, f64)) -> f64 {
    rects
        .iter()
        .map(|&r| {
            if segment_meets_rect(a, b, r) {
                return 0.0;
            }
            let [y0, y1, z0, z1] = r;
            let ends = [a, b].map(|p| distance(&[r], p));
            let corners = [(y0, z0), (y0, z1), (y1, z0), (y1, z1)].map(|c| point_segment(c, a, b));
            ends.into_iter()
                .chain(corners)
                .fold(f64::INFINITY, f64::min)
        })
        .fold(f64::INFINITY, f64::min)
}

fn lerp(a: (f64, f64), b: (f64, f64), s: f64) -> (f64, f64) {
    (a.0 + s * (b.0 - a.0), a.1 + s * (b.1 - a.1))
}

/// The least `distance − radius` over dense samples of the arc during `[t0, t1]`.
fn arc_samples_min(rects: &[[f64; 4]], arc: &BallisticArc, t0: f64, t1: f64, radius: f64) -> f64 {
    (0..=ARC_SAMPLES)
        .map(|i| {
            distance(
                rects,
                arc.at(t0 + (t1 - t0) * i as f64 / ARC_SAMPLES as f64),
            )
        })
        .fold(f64::INFINITY, f64::min)
        - radius
}

/// A lower bound on the arc's true clearance `distance − radius` over `[t0, t1]`:
/// the sampled least, lowered by what the arc can dip between samples (distance is
/// 1-Lipschitz, and the speed is bounded by its components' extremes at the ends).
fn arc_clearance(rects: &[[f64; 4]], arc: &BallisticArc, t0: f64, t1: f64, radius: f64) -> f64 {
    let ([vy0, vz0], [vy1, vz1]) = (
        <[f64; 2]>::from(arc.velocity(t0)),
        <[f64; 2]>::from(arc.velocity(t1)),
    );
    let vmax = vy0.abs().max(vy1.abs()).hypot(vz0.abs().max(vz1.abs()));
    let dt = (t1 - t0) / ARC_SAMPLES as f64;
    arc_samples_min(rects, arc, t0, t1, radius) - 0.5 * vmax * dt
}

/// Samples per arc in the reference checks.
const ARC_SAMPLES: usize = 4000;

// ---------------------------------------------------------------------------
// Terrains.

fn rough() -> Terrain {
    Terrain::builtin("rough-10m").expect("built-in course")
}

/// 2–7 regions of width 0.2–1.5 m and height −0.5–1 m, each followed by a hole
/// of 0.1–0.6 m with probability 0.3 (else touching the next).
fn synthetic() -> impl Strategy<Value = Terrain> {
    prop::collection::vec(
        (0.2..1.5_f64, -0.5..1.0_f64, any::<bool>(), 0.0..1.0_f64),
        2..8,
    )
    .prop_map(|spec| {
        let mut y = 0.0;
        let regions = spec
            .into_iter()
            .map(|(width, height, _, gap)| {
                let r = Region::new(y, y + width, height);
                y += width
                    + if gap < 0.3 {
                        0.1 + gap * 5.0 / 3.0
                    } else {
                        0.0
                    };
                r
            })
            .collect();
        Terrain::new(regions).expect("valid synthetic terrain")
    })
}

fn terrain() -> impl Strategy<Value = Terrain> {
    prop_oneof![1 => Just(rough()), 3 => synthetic()]
}

fn geometry(t: &Terrain) -> TerrainGeometry {
    TerrainGeometry::new(t, CollisionParams::default()).expect("default params")
}

fn max_height(t: &Terrain) -> f64 {
    t.regions()
        .iter()
        .map(|r| r.height)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// A point near the terrain: `y` over the span ± 0.5 m, `z` from 0.6 m below the
/// lowest to 0.8 m above the highest ground, from unit coordinates.
fn near(t: &Terrain, (u, v): (f64, f64)) -> (f64, f64) {
    let (lo, hi) = t.span();
    let zmin = t
        .regions()
        .iter()
        .map(|r| r.height)
        .fold(f64::INFINITY, f64::min);
    (
        lo - 0.5 + u * (hi - lo + 1.0),
        zmin - 0.6 + v * (max_height(t) - zmin + 1.4),
    )
}

fn unit2() -> impl Strategy<Value = (f64, f64)> {
    (0.0..=1.0_f64, 0.0..=1.0_f64)
}

// ---------------------------------------------------------------------------
// Properties.

proptest! {
    #![proptest_config(ProptestConfig::with_cases(192))]

    /// 1. The cast along a chord agrees with sampling the chord densely: it hits iff
    /// some sample penetrates, at the first place the ball touches.
    #[test]
    fn chord_cast_agrees_with_dense_sampling(
        t in terrain(),
        a in unit2(),
        d in (-1.0..1.0_f64, -1.0..1.0_f64),
        radius in 0.02..0.3_f64,
    ) {
        let (geo, rects) = (geometry(&t), rectangles(&t));
        let a = near(&t, a);
        let b = (a.0 + 1.5 * d.0, a.1 + 1.5 * d.1);
        const N: usize = 3000;
        let clear: Vec<f64> = (0..=N)
            .map(|i| distance(&rects, lerp(a, b, i as f64 / N as f64)) - radius)
            .collect();
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let slack = 0.5 * len / N as f64;
        let penetrates = clear.iter().any(|&c| c < -TOL);
        let clears = clear.iter().all(|&c| c > slack + TOL);
        let cast = geo.ball_cast(a, b, radius);
        // The same motion as a straight "arc" (no gravity, no wind) is one exact chord.
        let line = BallisticArc { ay: 0.0, ..BallisticArc::new(a.0, a.1, b.0 - a.0, b.1 - a.1, 0.0) };
        let arc_hit = geo.ball_arc_collides(&line, 0.0, 1.0, radius);
        prop_assert_eq!(cast.is_some(), arc_hit.is_some());
        if penetrates {
            prop_assert!(cast.is_some(), "missed: min clearance {}", clear.iter().fold(f64::INFINITY, |m, &c| m.min(c)));
        }
        if clears {
            prop_assert!(cast.is_none(), "false hit {:?}", cast);
        }
        if let Some(s) = cast {
            prop_assert!((0.0..=1.0).contains(&s));
            prop_assert!((arc_hit.map(|h| h.t).unwrap_or(f64::NAN) - s).abs() < 1e-9);
            // Touching there, and clear of the ground before.
            prop_assert!(distance(&rects, lerp(a, b, s)) - radius < TOL, "not touching at {}", s);
            let before = (s * N as f64).floor() as usize;
            for (i, &c) in clear.iter().enumerate().take(before) {
                prop_assert!(c > -TOL, "sample {} (of {}) penetrates before the hit at {}", i, N, s);
            }
        }
    }

    /// 2. An arc clearing the ground by the radius plus a margin is never reported. The
    /// arc is random, then raised by bisection to (about) the least shift at which
    /// its certified clearance reaches `MARGIN + extra`, so it passes close to the
    /// ground: within 1–51 mm of touching, by the reference.
    #[test]
    fn arcs_that_clear_the_ground_are_clear(
        t in terrain(),
        a in unit2(),
        v in (-3.0..3.0_f64, -2.0..5.0_f64),
        wind in prop_oneof![3 => Just(0.0), 1 => -2.0..2.0_f64],
        duration in 0.1..1.5_f64,
        radius in 0.02..0.3_f64,
        extra in 0.0..0.05_f64,
    ) {
        let (geo, rects) = (geometry(&t), rectangles(&t));
        let (y0, z0) = near(&t, a);
        let mut arc = BallisticArc { ay: wind, ..BallisticArc::new(y0, z0, v.0, v.1, G) };
        let target = MARGIN + extra;
        // Bisect the upward shift between 0 (if it fails) and one that puts the whole
        // arc above the highest ground by the radius and the target (which passes).
        let passes = |dz: f64| arc_clearance(&rects, &arc.shifted(0.0, dz), 0.0, duration, radius) >= target;
        let lowest = (0..=ARC_SAMPLES)
            .map(|i| arc.at(duration * i as f64 / ARC_SAMPLES as f64).1)
            .fold(f64::INFINITY, f64::min);
        let (mut lo, mut hi) = (0.0, (max_height(&t) + radius + target + 0.01 - lowest).max(0.0));
        prop_assert!(passes(hi));
        if !passes(lo) {
            for _ in 0..30 {
                let mid = 0.5 * (lo + hi);
                if passes(mid) { hi = mid } else { lo = mid }
            }
            arc = arc.shifted(0.0, hi);
        }
        let hit = geo.ball_arc_collides(&arc, 0.0, duration, radius);
        prop_assert!(hit.is_none(), "clear arc {:?} reported hit {:?}", arc, hit);
    }

    /// 3. An arc whose centre crosses a riser or a hole's wall below its top edge is
    /// always reported, no later than the crossing, and where the ball touches.
    #[test]
    fn arcs_through_a_riser_collide(
        t in terrain(),
        pick in 0.0..1.0_f64,
        right_side in any::<bool>(),
        below in 0.001..1.0_f64,
        v in (-3.0..3.0_f64, -3.0..3.0_f64),
        wind in prop_oneof![3 => Just(0.0), 1 => -2.0..2.0_f64],
        t_cross in 0.05..1.0_f64,
        after in 0.05..0.5_f64,
        radius in 0.02..0.3_f64,
    ) {
        let (geo, rects) = (geometry(&t), rectangles(&t));
        let regions = t.regions();
        let k = ((pick * regions.len() as f64) as usize).min(regions.len() - 1);
        let r = regions[k];
        let wall = if right_side { r.to } else { r.from };
        let z_cross = r.height - below;
        let (vy, vz) = v;
        // Solve for the start so that arc.at(t_cross) = (wall, z_cross).
        let y0 = wall - vy * t_cross - 0.5 * wind * t_cross * t_cross;
        let z0 = z_cross - vz * t_cross + 0.5 * G * t_cross * t_cross;
        let arc = BallisticArc { ay: wind, ..BallisticArc::new(y0, z0, vy, vz, G) };
        let (yc, zc) = arc.at(t_cross);
        prop_assert!((yc - wall).abs() < 1e-9 && (zc - z_cross).abs() < 1e-9);
        let t1 = t_cross + after;
        let hit = geo.ball_arc_collides(&arc, 0.0, t1, radius);
        prop_assert!(hit.is_some(), "missed the wall at y = {} z = {}", wall, z_cross);
        let hit = hit.unwrap_or_else(|| unreachable!());
        prop_assert!(hit.t <= t_cross + 1e-9, "hit at {} after crossing at {}", hit.t, t_cross);
        prop_assert!(hit.t >= 0.0);
        let d = distance(&rects, (hit.y, hit.z));
        prop_assert!(d <= radius + 1e-4, "reported {:?} is {} from the ground", hit, d);
        // Conservative: no sample before the reported time penetrates.
        if hit.t > 0.0 {
            let before = arc_samples_min(&rects, &arc, 0.0, hit.t, radius);
            prop_assert!(before > -TOL, "the ball penetrated ({}) before the reported hit {:?} of {:?}", before, hit, arc);
        }
    }

    /// 4a. `ball_intersects` agrees with the reference distance.
    #[test]
    fn ball_intersects_agrees_with_the_distance(
        t in terrain(),
        p in unit2(),
        radius in 0.0..0.4_f64,
    ) {
        let (geo, rects) = (geometry(&t), rectangles(&t));
        let c = near(&t, p);
        let d = distance(&rects, c);
        let hit = geo.ball_intersects(c, radius);
        if d < radius - TOL {
            prop_assert!(hit, "d = {} r = {}", d, radius);
        }
        if d > radius + TOL {
            prop_assert!(!hit, "d = {} r = {}", d, radius);
        }
    }

    /// 4b. The segment and leg checks agree with the reference segment distance.
    #[test]
    fn segment_and_leg_checks_agree_with_the_distance(
        t in terrain(),
        a in unit2(),
        b in unit2(),
        toe_at in 0.0..1.0_f64,
        pick in 0.0..1.0_f64,
        angle in -0.9..0.9_f64,
        leg in 0.3..1.2_f64,
    ) {
        let (geo, rects) = (geometry(&t), rectangles(&t));
        // A free segment near the terrain.
        let (a, b) = (near(&t, a), near(&t, b));
        check_segment(&geo, &rects, a, b)?;

        // A leg standing on some region's top, the body `leg` away at `angle` from
        // the vertical: it collides iff its part short of the toe tolerance does.
        let regions = t.regions();
        let k = ((pick * regions.len() as f64) as usize).min(regions.len() - 1);
        let r = regions[k];
        let toe = (r.from + toe_at * (r.to - r.from), r.height);
        let body = (toe.0 - leg * angle.sin(), toe.1 + leg * angle.cos());
        let tol = geo.params().toe_tolerance;
        let end = lerp(body, toe, (leg - tol) / leg);
        let d = segment_distance(&rects, body, end);
        let collides = geo.leg_collides(body, toe);
        prop_assert_eq!(collides, geo.segment_intersects(body, end));
        if d > TOL {
            prop_assert!(!collides, "leg {:?}→{:?} clear by {} but collides", body, toe, d);
        }
        if max_depth(&rects, body, end) > TOL {
            prop_assert!(collides, "leg {:?}→{:?} enters the ground but is clear", body, toe);
        }
    }
}

/// The deepest a dense sample of the segment lies inside the ground.
fn max_depth(rects: &[[f64; 4]], a: (f64, f64), b: (f64, f64)) -> f64 {
    const N: usize = 2000;
    (0..=N)
        .map(|i| depth(rects, lerp(a, b, i as f64 / N as f64)))
        .fold(0.0, f64::max)
}

fn check_segment(
    geo: &TerrainGeometry,
    rects: &[[f64; 4]],
    a: (f64, f64),
    b: (f64, f64),
) -> Result<(), TestCaseError> {
    let d = segment_distance(rects, a, b);
    let hit = geo.segment_intersects(a, b);
    if d > TOL {
        prop_assert!(
            !hit,
            "segment {:?}→{:?} clear by {} but intersects",
            a,
            b,
            d
        );
    }
    if max_depth(rects, a, b) > TOL {
        prop_assert!(
            hit,
            "segment {:?}→{:?} enters the ground but is clear",
            a,
            b
        );
    }
    Ok(())
}

/// Deterministic companions on `rough-10m`: a stride arc high over the course is
/// clear; the same arc lowered into the high platform's riser is not.
#[test]
fn rough_course_stride_arcs() {
    let t = rough();
    let geo = geometry(&t);
    // From y = 0.2 at z = 1.8, 1 s of flight (vz = g/2), 1 m forward: over the
    // 0.35 m and 0.6 m steps with plenty of room.
    let high = BallisticArc::new(0.2, 1.8, 1.0, 0.5 * G, G);
    assert!(geo.ball_arc_collides(&high, 0.0, 1.0, 0.1).is_none());
    // Level, low and fast into the riser at y = 1.2 (0 → 0.35 m).
    let low = BallisticArc::new(0.6, 0.25, 3.0, 0.0, 0.0);
    let hit = geo
        .ball_arc_collides(&low, 0.0, 1.0, 0.1)
        .expect("strikes the riser");
    assert!((hit.y - 1.1).abs() < 1e-6, "{hit:?}");
    // The leg planted at y = 1.15 leaning back over the riser is clear; leaning
    // forward into the step, it is not.
    assert!(!geo.leg_collides((0.9, 0.95), (1.15, 0.0)));
    assert!(geo.leg_collides((1.5, 0.9), (1.15, 0.0)));
}
