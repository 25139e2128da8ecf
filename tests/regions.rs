//! Property tests of the BHop domain (5)/(41) and feasible goal (6) regions of the
//! paper's twenty templates, checked against the dynamics: the descent map for the
//! foot and the touchdown energy, and the deadbeat controller plus the apex return
//! map for reachability. No test re-evaluates the regions' own formulas.
//!
//! Touchdown velocities are handled through an independent description of
//! `V_td` (the velocity strip × the energy annulus in the lower half-plane, built
//! here from the template alone), checked against the descent of domain points.

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use std::sync::OnceLock;
use stride_core::model::bhop::{apex_return_map, deadbeat, descent, stance, BhopControl};
use stride_core::model::{Apex, Params};
use stride_core::region::{Box3, TemplateRegions};
use stride_core::template::{paper_templates, ControlLimits, Interval, PolicyTemplate};

/// Half segment length `l` of the paper's experiments (2l = 0.15 m).
const HALF_LENGTH: f64 = 0.075;
/// Rounding slack when comparing a control with its limits.
const LIMIT_TOL: f64 = 1e-12;
/// Required accuracy of the return map on the target apex.
const HIT_TOL: f64 = 1e-9;

fn regions() -> &'static [TemplateRegions] {
    static R: OnceLock<Vec<TemplateRegions>> = OnceLock::new();
    R.get_or_init(|| {
        paper_templates()
            .into_iter()
            .enumerate()
            .map(|(i, t)| {
                TemplateRegions::new(i, t, Params::default(), HALF_LENGTH)
                    .unwrap_or_else(|e| panic!("template {i}: {e}"))
            })
            .collect()
    })
}

/// `cases` cases, or `PROPTEST_CASES` when set (for longer soak runs).
fn config(cases: u32) -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(cases);
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

// ---------------------------------------------------------------------------
// Sampling
// ---------------------------------------------------------------------------

fn uniform(rng: &mut ChaCha8Rng, i: Interval) -> f64 {
    i.lo + (i.hi - i.lo) * rng.random::<f64>()
}

fn inflate(i: Interval, frac: f64) -> Interval {
    let pad = frac * i.width();
    Interval::new(i.lo - pad, i.hi + pad)
}

fn inflate_box(b: &Box3, frac: f64) -> Box3 {
    Box3 {
        y: inflate(b.y, frac),
        z: inflate(b.z, frac),
        ydot: inflate(b.ydot, frac),
    }
}

fn in_box(rng: &mut ChaCha8Rng, b: &Box3) -> Apex {
    Apex::new(uniform(rng, b.y), uniform(rng, b.z), uniform(rng, b.ydot))
}

/// Rejection sampling inside `b` until `accept`.
fn sample(rng: &mut ChaCha8Rng, b: &Box3, accept: impl Fn(Apex) -> bool) -> Apex {
    for _ in 0..1_000_000 {
        let z = in_box(rng, b);
        if accept(z) {
            return z;
        }
    }
    panic!("rejection sampling found no point in {b:?}");
}

fn sample_domain(rng: &mut ChaCha8Rng, r: &TemplateRegions) -> Apex {
    sample(rng, &r.domain_box, |z| r.domain_contains(z))
}

fn sample_goal(rng: &mut ChaCha8Rng, r: &TemplateRegions) -> Apex {
    sample(rng, &r.goal_box, |z| r.goal_contains(z))
}

fn random_control(rng: &mut ChaCha8Rng, c: &ControlLimits) -> BhopControl {
    BhopControl {
        dy: uniform(rng, c.dy),
        theta: uniform(rng, c.theta),
        k: uniform(rng, c.k),
    }
}

// ---------------------------------------------------------------------------
// Admissibility of a control, measured on the control itself
// ---------------------------------------------------------------------------

/// Signed distance of `θ` to the limits, modulo π (the stance map is π-periodic).
fn theta_margin(limits: Interval, theta: f64) -> f64 {
    [theta, theta - PI, theta + PI]
        .into_iter()
        .map(|t| limits.margin(t))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Margin of the velocity part `(θ, k)` of a control (≥ 0 admissible).
fn velocity_control_margin(c: &ControlLimits, u: BhopControl) -> f64 {
    c.k.margin(u.k).min(theta_margin(c.theta, u.theta))
}

/// Margin of the whole control (≥ 0 admissible).
fn control_margin(c: &ControlLimits, u: BhopControl) -> f64 {
    c.dy.margin(u.dy).min(velocity_control_margin(c, u))
}

/// Margin of the deadbeat control from `from` to `to` (h = 0); `−∞` when deadbeat
/// finds no control at all.
fn deadbeat_margin(r: &TemplateRegions, from: Apex, to: Apex) -> f64 {
    match deadbeat(&r.params, from, to, 0.0) {
        Ok(u) => control_margin(&r.template.controls, u),
        Err(_) => f64::NEG_INFINITY,
    }
}

/// Margin of the velocity part of the deadbeat control sending touchdown velocity
/// `w` to liftoff velocity `v` (positions chosen so that `Δy = 0`).
fn velocity_margin(r: &TemplateRegions, w: [f64; 2], v: [f64; 2]) -> f64 {
    let from = apex_from_touchdown(&r.params, w, 0.0);
    let to = apex_from_liftoff(&r.params, v, 0.0);
    match deadbeat(&r.params, from, to, 0.0) {
        Ok(u) => velocity_control_margin(&r.template.controls, u),
        Err(_) => f64::NEG_INFINITY,
    }
}

/// `Z*` is reached from `Z0`: the deadbeat control is admissible and the return map
/// lands on `Z*`. `Err` describes the failure.
fn reaches(r: &TemplateRegions, from: Apex, to: Apex) -> Result<(), String> {
    let p = &r.params;
    let u = deadbeat(p, from, to, 0.0).map_err(|e| format!("deadbeat failed: {e}"))?;
    let m = control_margin(&r.template.controls, u);
    if m < -LIMIT_TOL {
        return Err(format!(
            "control {u:?} inadmissible (margin {m:e}) for limits {:?}",
            r.template.controls
        ));
    }
    let got = apex_return_map(p, from, u, 0.0).map_err(|e| format!("return map failed: {e}"))?;
    let err = got.max_abs_diff(to);
    if err > HIT_TOL {
        return Err(format!("landed on {got:?}, error {err:e}"));
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// Building apexes from flight quantities (inverting descent and ascent)
// ---------------------------------------------------------------------------

/// The template-local apex whose descent touches down at `y_td` with velocity `w`
/// (`w_z ≤ 0`).
///
/// The fall time is taken from the rounded apex height, as the descent map will,
/// so that the foot lands on `y_td` up to rounding even for `w_z ≈ 0`.
fn apex_from_touchdown(p: &Params, w: [f64; 2], y_td: f64) -> Apex {
    let z = p.rho0 + w[1] * w[1] / (2.0 * p.g);
    let fall = (2.0 * (z - p.rho0) / p.g).sqrt();
    Apex::new(y_td - w[0] * fall, z, w[0])
}

/// The template-local apex reached by lifting off at `y_lo` with velocity `v`
/// (`v_z ≥ 0`).
fn apex_from_liftoff(p: &Params, v: [f64; 2], y_lo: f64) -> Apex {
    let z = p.rho0 + v[1] * v[1] / (2.0 * p.g);
    let rise = (2.0 * (z - p.rho0) / p.g).sqrt();
    Apex::new(y_lo + v[0] * rise, z, v[0])
}

/// The template-local apex of speed `ẏ` and energy `E` whose foot lands at `y_td`.
fn apex_from_energy(p: &Params, ydot: f64, e: f64, y_td: f64) -> Apex {
    let zeta = ((e - 0.5 * p.mass * ydot * ydot) / (p.mass * p.g)).max(0.0);
    Apex::new(y_td - ydot * (2.0 * zeta / p.g).sqrt(), p.rho0 + zeta, ydot)
}

// ---------------------------------------------------------------------------
// An independent description of the touchdown-velocity set V_td
// ---------------------------------------------------------------------------

/// `V_td = { w | w_y ∈ [ya, yb], w_z ≤ 0, r_in ≤ |w| ≤ r_out }`, from the template.
#[derive(Debug, Clone, Copy)]
struct TdSet {
    ya: f64,
    yb: f64,
    r_in: f64,
    r_out: f64,
}

/// One piece of the boundary of `V_td`, parametrised by `s ∈ [0, 1]`.
#[derive(Debug, Clone, Copy)]
enum Piece {
    Arc { r: f64, a0: f64, a1: f64 },
    Seg { p0: [f64; 2], p1: [f64; 2] },
}

impl Piece {
    fn at(&self, s: f64) -> [f64; 2] {
        match *self {
            Piece::Arc { r, a0, a1 } => {
                let a = a0 + s * (a1 - a0);
                [r * a.cos(), r * a.sin().min(0.0)]
            }
            Piece::Seg { p0, p1 } => [p0[0] + s * (p1[0] - p0[0]), p0[1] + s * (p1[1] - p0[1])],
        }
    }
}

impl TdSet {
    fn new(t: &PolicyTemplate, p: &Params) -> Self {
        let r_in = (2.0 * t.energy.lo / p.mass).sqrt();
        let r_out = (2.0 * t.energy.hi / p.mass).sqrt();
        TdSet {
            ya: t.velocity.lo.max(-r_out),
            yb: t.velocity.hi.min(r_out),
            r_in,
            r_out,
        }
    }

    fn contains(&self, w: [f64; 2]) -> bool {
        let r2 = w[0] * w[0] + w[1] * w[1];
        (self.ya..=self.yb).contains(&w[0])
            && w[1] <= 0.0
            && (self.r_in * self.r_in..=self.r_out * self.r_out).contains(&r2)
    }

    fn z_lo(&self, y: f64) -> f64 {
        -(self.r_out * self.r_out - y * y).max(0.0).sqrt()
    }

    fn z_hi(&self, y: f64) -> f64 {
        -(self.r_in * self.r_in - y * y).max(0.0).sqrt()
    }

    /// The boundary: outer arc, inner arc, the flat pieces on `w_z = 0` and the two
    /// sides of the strip.
    fn pieces(&self) -> Vec<Piece> {
        let ang = |y: f64, r: f64| -(y / r).clamp(-1.0, 1.0).acos();
        let mut out = vec![Piece::Arc {
            r: self.r_out,
            a0: ang(self.ya, self.r_out),
            a1: ang(self.yb, self.r_out),
        }];
        let (lo, hi) = (self.ya.max(-self.r_in), self.yb.min(self.r_in));
        if lo < hi {
            out.push(Piece::Arc {
                r: self.r_in,
                a0: ang(lo, self.r_in),
                a1: ang(hi, self.r_in),
            });
        }
        if self.ya < -self.r_in {
            out.push(Piece::Seg {
                p0: [self.ya, 0.0],
                p1: [self.yb.min(-self.r_in), 0.0],
            });
        }
        if self.yb > self.r_in {
            out.push(Piece::Seg {
                p0: [self.ya.max(self.r_in), 0.0],
                p1: [self.yb, 0.0],
            });
        }
        for y in [self.ya, self.yb] {
            out.push(Piece::Seg {
                p0: [y, self.z_lo(y)],
                p1: [y, self.z_hi(y)],
            });
        }
        out
    }

    /// The corners: the ends of every boundary piece.
    fn vertices(&self) -> Vec<[f64; 2]> {
        self.pieces()
            .iter()
            .flat_map(|p| [p.at(0.0), p.at(1.0)])
            .collect()
    }

    /// The points of an `n × n` grid over the strip × `[−r_out, 0]` inside the set.
    fn grid(&self, n: usize) -> Vec<[f64; 2]> {
        let mut out = Vec::new();
        for i in 0..=n {
            for j in 0..=n {
                let w = [
                    self.ya + (self.yb - self.ya) * i as f64 / n as f64,
                    -self.r_out * j as f64 / n as f64,
                ];
                if self.contains(w) {
                    out.push(w);
                }
            }
        }
        out
    }

    /// `min_{w ∈ V_td} f(w)` by brute force: a grid over the set, dense sampling of
    /// every boundary piece and local refinement around each sampled local minimum
    /// on the boundary. Returns the minimum and where it is.
    fn minimise(&self, f: &impl Fn([f64; 2]) -> f64) -> (f64, [f64; 2]) {
        const GRID: usize = 30;
        const COARSE: usize = 200;
        const ROUNDS: usize = 6;
        const FINE: usize = 20;
        let mut best = (f64::INFINITY, [f64::NAN, f64::NAN]);
        let consider = |w: [f64; 2], best: &mut (f64, [f64; 2])| {
            let v = f(w);
            if v < best.0 || best.1[0].is_nan() {
                *best = (v, w);
            }
            v
        };
        for w in self.grid(GRID) {
            consider(w, &mut best);
        }
        for piece in self.pieces() {
            let vals: Vec<f64> = (0..=COARSE)
                .map(|i| consider(piece.at(i as f64 / COARSE as f64), &mut best))
                .collect();
            let mut minima: Vec<usize> = (0..=COARSE)
                .filter(|&i| {
                    (i == 0 || vals[i] <= vals[i - 1]) && (i == COARSE || vals[i] <= vals[i + 1])
                })
                .filter(|&i| vals[i].is_finite())
                .collect();
            minima.sort_by(|&a, &b| vals[a].total_cmp(&vals[b]));
            for &i in minima.iter().take(6) {
                let mut lo = i.saturating_sub(1) as f64 / COARSE as f64;
                let mut hi = (i + 1).min(COARSE) as f64 / COARSE as f64;
                for _ in 0..ROUNDS {
                    let (mut bs, mut bv) = (lo, f64::INFINITY);
                    for j in 0..=FINE {
                        let s = lo + (hi - lo) * j as f64 / FINE as f64;
                        let v = consider(piece.at(s), &mut best);
                        if v < bv {
                            (bs, bv) = (s, v);
                        }
                    }
                    let step = (hi - lo) / FINE as f64;
                    lo = (bs - step).max(0.0);
                    hi = (bs + step).min(1.0);
                }
            }
        }
        best
    }
}

fn td_set(r: &TemplateRegions) -> TdSet {
    TdSet::new(&r.template, &r.params)
}

/// Extreme points of the domain: `ẏ` at both ends of `R_V` and `E` at both ends of
/// `R_E` (clipped to feasibility where `½ m ẏ² > E`: either the speed is lowered to
/// `√(2E/m)` or the energy raised to `½ m ẏ²`), the vertices of `V_td`, each with
/// the foot at `−l`, `0` and `+l`.
fn extreme_domain_points(r: &TemplateRegions) -> Vec<Apex> {
    let (p, t, l) = (&r.params, &r.template, r.half_length);
    let mut out = Vec::new();
    for y_td in [-l, 0.0, l] {
        for v in [t.velocity.lo, t.velocity.hi] {
            for e in [t.energy.lo, t.energy.hi] {
                if 0.5 * p.mass * v * v <= e {
                    out.push(apex_from_energy(p, v, e, y_td));
                } else {
                    let vc = v.signum() * (2.0 * e / p.mass).sqrt();
                    if t.velocity.contains(vc) {
                        // On the virtual ground: no fall, the foot is under the apex.
                        out.push(apex_from_touchdown(p, [vc, 0.0], y_td));
                    }
                    let ec = 0.5 * p.mass * v * v;
                    if t.energy.contains(ec) {
                        out.push(apex_from_energy(p, v, ec, y_td));
                    }
                }
            }
        }
        for w in td_set(r).vertices() {
            out.push(apex_from_touchdown(p, w, y_td));
        }
    }
    out
}

/// Checks through the dynamics that `z` is (up to rounding) a domain point: the
/// descent lands the foot on the segment with a speed in `R_V` and an energy in
/// `R_E`.
fn assert_on_domain_closure(r: &TemplateRegions, z: Apex) {
    let p = &r.params;
    let td = descent(p, z, 0.0).unwrap_or_else(|e| panic!("{z:?}: {e}"));
    let e = 0.5 * p.mass * (td.ydot * td.ydot + td.zdot * td.zdot);
    let l = r.half_length + 1e-12;
    let ee = inflate(r.template.energy, 1e-12);
    assert!(
        td.y.abs() <= l && ee.contains(e) && inflate(r.template.velocity, 1e-12).contains(td.ydot),
        "template {}: extreme point {z:?} is not in the domain closure (foot {}, E {e})",
        r.index,
        td.y
    );
}

// ---------------------------------------------------------------------------
// Domain (5)
// ---------------------------------------------------------------------------

/// Why `z` is or is not a domain point according to the dynamics: `None` when it
/// is one, otherwise the failed condition.
fn domain_by_dynamics(r: &TemplateRegions, z: Apex) -> Option<&'static str> {
    let p = &r.params;
    let Ok(td) = descent(p, z, 0.0) else {
        return Some("no descent to the virtual ground");
    };
    if !r.template.velocity.contains(z.ydot) {
        return Some("speed outside R_V");
    }
    let e = 0.5 * p.mass * (td.ydot * td.ydot + td.zdot * td.zdot);
    if !r.template.energy.contains(e) {
        return Some("touchdown energy outside R_E");
    }
    if !(-r.half_length..=r.half_length).contains(&td.y) {
        return Some("foot off the segment");
    }
    None
}

proptest! {
    #![proptest_config(config(128))]

    /// (5): from every domain point, whatever admissible control is applied, the
    /// foot lands on the segment `[−l, l]` (computed by the descent map; the stance
    /// only shifts the body by `Δy` from that foothold), and the touchdown speed and
    /// energy are in `R_V` and `R_E`.
    #[test]
    fn domain_points_put_the_foot_on_the_segment_for_every_control(
        index in 0usize..20,
        seed in any::<u64>(),
    ) {
        let r = &regions()[index];
        let p = &r.params;
        let l = r.half_length;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let td_set = td_set(r);
        for _ in 0..16 {
            let z = sample_domain(&mut rng, r);
            prop_assert_eq!(domain_by_dynamics(r, z), None, "template {} point {:?}", index, z);
            let td = descent(p, z, 0.0).unwrap();
            prop_assert!(
                td_set.contains([td.ydot, td.zdot]),
                "template {index}: touchdown velocity ({}, {}) of {z:?} is outside V_td",
                td.ydot, td.zdot
            );
            for _ in 0..8 {
                let u = random_control(&mut rng, &r.template.controls);
                let lo = stance(td, u);
                let foot = lo.y - u.dy;
                prop_assert!(
                    (-l..=l).contains(&foot),
                    "template {index}: {z:?} with {u:?}: foot at {foot}"
                );
            }
        }
    }

    /// The converse of (5): points of the domain box (and around it) that
    /// `domain_contains` rejects fail one of the dynamic conditions, and points it
    /// accepts pass all of them.
    #[test]
    fn domain_membership_agrees_with_the_descent_map(
        index in 0usize..20,
        seed in any::<u64>(),
    ) {
        let r = &regions()[index];
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let around = inflate_box(&r.domain_box, 0.25);
        for i in 0..256 {
            let z = in_box(&mut rng, if i % 2 == 0 { &r.domain_box } else { &around });
            let dynamic = domain_by_dynamics(r, z);
            prop_assert_eq!(
                r.domain_contains(z),
                dynamic.is_none(),
                "template {} point {:?}: dynamics say {:?}",
                index,
                z,
                dynamic
            );
        }
    }
}

// ---------------------------------------------------------------------------
// Goal (6)
// ---------------------------------------------------------------------------

proptest! {
    #![proptest_config(config(128))]

    /// (6): every sampled goal point is reached with admissible controls from
    /// sampled domain points and from the extreme points of the domain.
    #[test]
    fn goal_points_are_reached_from_sampled_and_extreme_domain_points(
        index in 0usize..20,
        seed in any::<u64>(),
    ) {
        let r = &regions()[index];
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let extremes = extreme_domain_points(r);
        for &z in &extremes {
            assert_on_domain_closure(r, z);
        }
        for _ in 0..4 {
            let goal = sample_goal(&mut rng, r);
            let sampled: Vec<Apex> = (0..16).map(|_| sample_domain(&mut rng, r)).collect();
            for &from in sampled.iter().chain(&extremes) {
                let res = reaches(r, from, goal);
                prop_assert!(
                    res.is_ok(),
                    "template {index}: goal {goal:?} not reached from {from:?}: {}",
                    res.unwrap_err()
                );
            }
        }
    }
}

/// A dense set of domain points: the brute-force touchdown velocities (grid,
/// boundary, vertices) with the foot at `−l`, `0` and `+l`, and the extreme points.
fn worst_domain_margin(r: &TemplateRegions, goal: Apex) -> (f64, Apex) {
    let p = &r.params;
    let set = td_set(r);
    let mut worst = (f64::INFINITY, Apex::new(f64::NAN, f64::NAN, f64::NAN));
    for y_td in [-r.half_length, 0.0, r.half_length] {
        let (m, w) = set.minimise(&|w| deadbeat_margin(r, apex_from_touchdown(p, w, y_td), goal));
        if m < worst.0 {
            worst = (m, apex_from_touchdown(p, w, y_td));
        }
    }
    for z in extreme_domain_points(r) {
        let m = deadbeat_margin(r, z, goal);
        if m < worst.0 {
            worst = (m, z);
        }
    }
    worst
}

fn random_direction(rng: &mut ChaCha8Rng) -> [f64; 3] {
    loop {
        let d: [f64; 3] = std::array::from_fn(|_| 2.0 * rng.random::<f64>() - 1.0);
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if n > 0.1 && n <= 1.0 {
            return d.map(|x| x / n);
        }
    }
}

fn along(z: Apex, d: [f64; 3], t: f64) -> Apex {
    Apex::new(z.y + t * d[0], z.z + t * d[1], z.ydot + t * d[2])
}

/// The first exit of `inside(z + t d)` for `t > 0`, bracketed by bisection:
/// `(t_in, t_out)`, `None` if no exit within `t_max`.
fn exit_along(
    inside: impl Fn(Apex) -> bool,
    z: Apex,
    d: [f64; 3],
    t_max: f64,
) -> Option<(f64, f64)> {
    let (mut a, mut b) = (0.0, 1e-4);
    while inside(along(z, d, b)) {
        a = b;
        b *= 1.5;
        if b > t_max {
            return None;
        }
    }
    for _ in 0..80 {
        let m = 0.5 * (a + b);
        if inside(along(z, d, m)) {
            a = m;
        } else {
            b = m;
        }
    }
    Some((a, b))
}

proptest! {
    #![proptest_config(config(96))]

    /// Points just outside the goal region (1e-3, and also 1e-6, beyond its boundary
    /// along a random direction) are not reachable from some domain point of a dense
    /// set: the deadbeat control from it is inadmissible or does not exist.
    #[test]
    fn points_just_outside_the_goal_fail_from_some_domain_point(
        index in 0usize..20,
        seed in any::<u64>(),
    ) {
        let r = &regions()[index];
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let inside = sample_goal(&mut rng, r);
        let d = random_direction(&mut rng);
        let Some((_, t_out)) = exit_along(|z| r.goal_contains(z), inside, d, 50.0) else {
            panic!("template {index}: goal region unbounded along {d:?} from {inside:?}");
        };
        for step in [1e-3, 1e-6] {
            let outside = along(inside, d, t_out + step);
            // Re-entering a non-convex region: nothing to check.
            if r.goal_contains(outside) {
                continue;
            }
            let (m, from) = worst_domain_margin(r, outside);
            prop_assert!(
                m < 0.0,
                "template {index}: {outside:?} ({step:e} outside the goal region, boundary \
                 at {:?}) is reached admissibly from every domain point tested; worst \
                 margin {m:e} at {from:?}",
                along(inside, d, t_out)
            );
        }
    }

    /// The other side of the same boundary: goal points just inside it (1e-3 and
    /// 1e-6) are reached admissibly from every point of the dense domain set, and
    /// the return map from the worst of them lands on the goal.
    #[test]
    fn points_just_inside_the_goal_boundary_are_reached_from_every_domain_point(
        index in 0usize..20,
        seed in any::<u64>(),
    ) {
        let r = &regions()[index];
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let inside = sample_goal(&mut rng, r);
        let d = random_direction(&mut rng);
        let Some((t_in, _)) = exit_along(|z| r.goal_contains(z), inside, d, 50.0) else {
            panic!("template {index}: goal region unbounded along {d:?} from {inside:?}");
        };
        for step in [1e-3, 1e-6] {
            let goal = along(inside, d, (t_in - step).max(0.0));
            if !r.goal_contains(goal) {
                continue;
            }
            let (m, from) = worst_domain_margin(r, goal);
            prop_assert!(
                m >= -LIMIT_TOL,
                "template {index}: goal {goal:?} ({step:e} inside the boundary) needs an \
                 inadmissible control from {from:?}: margin {m:e}"
            );
            let res = reaches(r, from, goal);
            prop_assert!(res.is_ok(), "template {index}: {goal:?} from {from:?}: {res:?}");
        }
    }
}

// ---------------------------------------------------------------------------
// Bounding boxes
// ---------------------------------------------------------------------------

/// Every point of a generous box around the bounding boxes that passes the
/// membership tests lies inside the bounding boxes (domain box, goal box and the
/// goal-velocity box).
#[test]
fn bounding_boxes_contain_every_member() {
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_b0c5);
    for r in regions() {
        let i = r.index;
        let mut hits = [0usize; 3];
        let around = inflate_box(&r.domain_box, 0.5);
        for _ in 0..40_000 {
            let z = in_box(&mut rng, &around);
            if r.domain_contains(z) {
                hits[0] += 1;
                assert!(
                    r.domain_box.contains(z),
                    "template {i}: domain point {z:?} outside {:?}",
                    r.domain_box
                );
            }
        }
        let around = inflate_box(&r.goal_box, 0.5);
        for _ in 0..400_000 {
            let z = in_box(&mut rng, &around);
            if r.goal_contains(z) {
                hits[1] += 1;
                assert!(
                    r.goal_box.contains(z),
                    "template {i}: goal point {z:?} outside {:?}",
                    r.goal_box
                );
            }
        }
        let (by, bz) = r.goal_velocities.bbox;
        let (ay, az) = (inflate(by, 0.5), inflate(bz, 0.5));
        for _ in 0..40_000 {
            let v = [uniform(&mut rng, ay), uniform(&mut rng, az).max(0.0)];
            if r.goal_velocities.contains(v) {
                hits[2] += 1;
                assert!(
                    by.contains(v[0]) && bz.contains(v[1]),
                    "template {i}: goal velocity {v:?} outside {:?}",
                    r.goal_velocities.bbox
                );
            }
        }
        assert!(
            hits.iter().all(|&h| h >= 100),
            "template {i}: too few members sampled {hits:?}"
        );
    }
}

// ---------------------------------------------------------------------------
// The goal-velocity set W against brute force over V_td
// ---------------------------------------------------------------------------

/// `GoalVelocitySet::contains(v)` agrees with brute force over `V_td`: the deadbeat
/// controls from a dense set of touchdown velocities (grid, dense boundary with
/// local refinement, vertices) to `v` are all admissible exactly when `contains(v)`.
/// Velocities whose brute-force margin is within `BAND` of zero are counted as
/// undecidable and skipped.
#[test]
fn goal_velocity_set_agrees_with_brute_force_over_touchdown_velocities() {
    const BAND: f64 = 1e-7;
    let mut rng = ChaCha8Rng::seed_from_u64(0x00c0_ffee);
    let (mut n_in, mut n_out, mut n_band) = (0usize, 0usize, 0usize);
    let mut failures = Vec::new();
    for r in regions() {
        let w_set = &r.goal_velocities;
        let set = td_set(r);
        // The dense set really consists of touchdown velocities of domain points.
        for w in set.grid(30) {
            let z = apex_from_touchdown(&r.params, w, 0.0);
            let td = descent(&r.params, z, 0.0).unwrap();
            assert!(
                (td.ydot - w[0]).abs() < 1e-12 && (td.zdot - w[1]).abs() < 1e-12,
                "template {}: {w:?} -> {td:?}",
                r.index
            );
            let on_edge = w[1] == 0.0
                || [set.ya, set.yb].contains(&w[0])
                || (w[0].hypot(w[1]) - set.r_in).abs() < 1e-9
                || (w[0].hypot(w[1]) - set.r_out).abs() < 1e-9;
            assert!(
                on_edge || r.domain_contains(z),
                "template {}: grid velocity {w:?} gives non-domain apex {z:?}",
                r.index
            );
        }
        let (by, bz) = w_set.bbox;
        let (ay, az) = (inflate(by, 0.5), inflate(bz, 0.5));
        let mut vs: Vec<[f64; 2]> = (0..120)
            .map(|_| [uniform(&mut rng, ay), uniform(&mut rng, az).abs()])
            .collect();
        // Goals on the virtual ground (ζ* = 0).
        vs.extend((0..5).map(|_| [uniform(&mut rng, ay), 0.0]));
        // The planner's candidate goals.
        for _ in 0..20 {
            let s = w_set.samples[rng.random_range(0..w_set.samples.len())];
            vs.push(s);
        }
        // Near the boundary: bisect between a member and a random point, then step
        // off the boundary by ±1e-5 and ±1e-3 along the ray.
        for _ in 0..20 {
            let a = w_set.samples[rng.random_range(0..w_set.samples.len())];
            let b = [uniform(&mut rng, ay), uniform(&mut rng, az).abs()];
            if w_set.contains(b) {
                continue;
            }
            let (mut lo, mut hi) = (0.0, 1.0);
            let at = |t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
            for _ in 0..60 {
                let m = 0.5 * (lo + hi);
                if w_set.contains(at(m)) {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            let len = (b[0] - a[0]).hypot(b[1] - a[1]);
            for step in [-1e-3, -1e-5, 1e-5, 1e-3] {
                let v = at(hi + step / len);
                if v[1] >= 0.0 {
                    vs.push(v);
                }
            }
        }
        for v in vs {
            let (m, w) = set.minimise(&|w| velocity_margin(r, w, v));
            let claimed = w_set.contains(v);
            if m.abs() <= BAND {
                eprintln!(
                    "skipped: template {} v = {v:?}: brute-force worst margin {m:e} at w = \
                     {w:?}, contains = {claimed}",
                    r.index
                );
                n_band += 1;
                continue;
            }
            if claimed {
                n_in += 1;
            } else {
                n_out += 1;
            }
            if claimed != (m > 0.0) {
                failures.push(format!(
                    "template {}: v = {v:?}: contains = {claimed}, brute-force worst margin \
                     {m:e} at w = {w:?}",
                    r.index
                ));
            }
        }
    }
    eprintln!(
        "W vs brute force: {n_in} members, {n_out} non-members checked, {n_band} within \
         {BAND:e} of the boundary skipped, {} disagreements",
        failures.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
