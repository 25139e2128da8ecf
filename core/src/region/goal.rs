//! The BHop feasible goal region, Appendix B, as an exact test of definition (6).
//!
//! A goal apex `Z*` (template-local) lifts off at `v = (ẏ*, √(2gζ*))` from
//! `y_lo = y* − ẏ* v_z/g`. From a domain point with touchdown velocity `w` and
//! touchdown position `y_td ∈ [−l, l]`, the deadbeat control (25)–(29) is unique
//! (θ modulo π), so (6) splits into
//!
//! * position: `Δy = y_lo − y_td ∈ [d_l, d_u]` for every `y_td ∈ [−l, l]`, that is
//!   `y_lo ∈ [l + d_l, −l + d_u]` — (49)–(50);
//! * velocity: for every `w ∈ V_td` ([`TouchdownVelocitySet`]) the gain and the angle
//!   that send `w` to `v` are admissible.
//!
//! With `Δ = v − w` (which lies along the leg), (29) reads
//! `k = (|v|² − w·v)/(|w|² − w·v)`, so `k_l ≤ k ≤ k_u` is the pair of quadratic
//! conditions `f_l = |v|² − k_l|w|² − (1 − k_l) w·v ≥ 0` and
//! `f_u = k_u|w|² + (1 − k_u) w·v − |v|² ≥ 0` (the denominator is then positive). The
//! angle condition (28) bounds the direction of `Δ` to a cone: two half-planes
//! `n·(v − w) ≥ 0`. Each must hold for all `w ∈ V_td`:
//!
//! * `n·w` is linear: its maximum is at a corner or on the outer arc
//!   ([`TouchdownVelocitySet::max_linear`]), independent of `v`;
//! * `f_l` is concave in `w`, so its minimum is at a corner (on each arc `f_l` is
//!   monotone in `w·v`, which is unimodal with its maximum outside the lower half);
//! * `f_u` is convex in `w` with its unconstrained minimum at
//!   `w* = (k_u − 1)/(2k_u)·v` in the upper half-plane, so its minimum over `V_td` is
//!   at a corner or at the foot `(w*_y, 0)` on a piece of the line `w_z = 0`.
//!
//! This replaces the closed form (43)–(48), which is wrong as printed and, even
//! corrected, over-approximates the region for the lowest energy bands (ERRATA).
//! The tests check it against the dynamics by sampling.

use super::{Box3, TemplateRegions, TouchdownVelocitySet};
use crate::model::{Apex, Params};
use crate::template::{Interval, PolicyTemplate};

/// The set `W` of liftoff velocities `v = (ẏ, ż)` that are reachable with admissible
/// `θ` and `k` from every touchdown velocity of the domain.
#[derive(Debug, Clone)]
pub struct GoalVelocitySet {
    vertices: Vec<[f64; 2]>,
    flat_pieces: Vec<(f64, f64)>,
    /// Half-planes `n·v ≥ c` from the angle limits.
    half_planes: Vec<([f64; 2], f64)>,
    k_lo: f64,
    k_hi: f64,
    /// Bounding box `[ẏ range, ż range]`, padded by one sampling cell.
    pub bbox: (Interval, Interval),
    /// Range of `ẏ·ż` over the set (the apex's horizontal offset from liftoff
    /// times `g`), padded likewise.
    pub product_range: Interval,
    /// Points of `W` on a regular grid over the bounding box (each passes
    /// [`GoalVelocitySet::contains`]); the planner's candidate intermediate goals.
    pub samples: Vec<[f64; 2]>,
    /// Range of `|v|²` over `samples` and the largest `ż²`, (m/s)²: a pair whose
    /// energy window no sample can meet is rejected before any sample is scored.
    pub sample_speed2: (f64, f64, f64),
    /// Grid spacing of `samples`, m/s.
    pub sample_step: [f64; 2],
}

/// Resolution of the polar sampling that finds the bounding box.
const BBOX_SAMPLES: usize = 256;
/// Resolution per axis of the candidate grid.
pub const CANDIDATE_GRID: usize = 24;

/// What the polar scan of [`GoalVelocitySet::polar_scan`] saw of `W`: the
/// ranges of `ẏ`, `ż` and `ẏ·ż` over the scan points inside it, and the scan's
/// spacing `pad`, m/s.
struct PolarScan {
    y: (f64, f64),
    z: (f64, f64),
    product: (f64, f64),
    pad: f64,
}

/// The half-planes `n·v ≥ max_{w ∈ V_td} n·w` of the angle limits (28): the
/// direction of `Δ = v − w` must lie in the cone `[θ_l, θ_u]` for every `w`.
fn angle_half_planes(t: &PolicyTemplate, td: &TouchdownVelocitySet) -> Vec<([f64; 2], f64)> {
    let c = t.controls;
    let mut half_planes = Vec::new();
    // θ_line(Δ) ≥ θ_l  ⇔  (−cos θ_l, −sin θ_l)·Δ ≥ 0, for Δ_z ≥ 0 and θ_l > −π/2.
    if c.theta.lo > -std::f64::consts::FRAC_PI_2 + 1e-12 {
        let n = [-c.theta.lo.cos(), -c.theta.lo.sin()];
        half_planes.push((n, td.max_linear(n)));
    }
    // θ_line(Δ) ≤ θ_u  ⇔  (cos θ_u, sin θ_u)·Δ ≥ 0, for θ_u < π/2.
    if c.theta.hi < std::f64::consts::FRAC_PI_2 - 1e-12 {
        let n = [c.theta.hi.cos(), c.theta.hi.sin()];
        half_planes.push((n, td.max_linear(n)));
    }
    half_planes
}

impl GoalVelocitySet {
    /// `None` when no velocity is reachable from all of `V_td`.
    pub fn new(t: &PolicyTemplate, td: &TouchdownVelocitySet) -> Option<Self> {
        let c = t.controls;
        let mut w = GoalVelocitySet {
            vertices: td.vertices.clone(),
            flat_pieces: td.flat_pieces.clone(),
            half_planes: angle_half_planes(t, td),
            k_lo: c.k.lo,
            k_hi: c.k.hi,
            bbox: (Interval::new(0.0, 0.0), Interval::new(0.0, 0.0)),
            product_range: Interval::new(0.0, 0.0),
            samples: Vec::new(),
            sample_speed2: (f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY),
            sample_step: [0.0, 0.0],
        };
        // Every reachable speed satisfies k_l|w| ≤ |v| ≤ k_u|w| for each w ∈ V_td.
        let (s_min, s_max) = td.speed_range();
        let (r0, r1) = (c.k.lo * s_max, c.k.hi * s_min);
        if r0 > r1 {
            return None;
        }
        let scan = w.polar_scan(r0, r1)?;
        w.bound(&scan, r1);
        w.sample_grid();
        Some(w)
    }

    /// Scans the half-annulus `r0 ≤ |v| ≤ r1`, `v_z ≥ 0` on a polar grid of
    /// [`BBOX_SAMPLES`]² cells; `None` when no scan point lies in `W`.
    fn polar_scan(&self, r0: f64, r1: f64) -> Option<PolarScan> {
        let n = BBOX_SAMPLES;
        let (dr, dphi) = ((r1 - r0) / n as f64, std::f64::consts::PI / n as f64);
        let (mut ylo, mut yhi, mut zlo, mut zhi) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        let (mut prod_lo, mut prod_hi) = (f64::MAX, f64::MIN);
        for i in 0..=n {
            let r = r0 + dr * i as f64;
            for j in 0..=n {
                let phi = dphi * j as f64;
                let v = [r * phi.cos(), r * phi.sin()];
                if self.contains(v) {
                    ylo = ylo.min(v[0]);
                    yhi = yhi.max(v[0]);
                    zlo = zlo.min(v[1]);
                    zhi = zhi.max(v[1]);
                    prod_lo = prod_lo.min(v[0] * v[1]);
                    prod_hi = prod_hi.max(v[0] * v[1]);
                }
            }
        }
        if ylo > yhi {
            return None;
        }
        Some(PolarScan {
            y: (ylo, yhi),
            z: (zlo, zhi),
            product: (prod_lo, prod_hi),
            pad: dr.max(r1 * dphi),
        })
    }

    /// Sets [`Self::bbox`] and [`Self::product_range`] from the scan, padded by
    /// its spacing so that they hold all of `W`, not only the scan points.
    fn bound(&mut self, s: &PolarScan, r1: f64) {
        let pad = s.pad;
        let ((ylo, yhi), (zlo, zhi)) = (s.y, s.z);
        // A point of W lies within `pad` of a sample in each component, so its
        // product lies within `pad·(|ẏ| + |ż|) + pad²` of the sample's.
        let pp = pad * (ylo.abs().max(yhi.abs()) + zhi.abs()) + 2.0 * pad * pad;
        self.product_range = Interval::new(s.product.0 - pp, s.product.1 + pp);
        self.bbox = (
            Interval::new((ylo - pad).max(-r1), (yhi + pad).min(r1)),
            Interval::new((zlo - pad).max(0.0), (zhi + pad).min(r1)),
        );
    }

    /// Fills [`Self::samples`] with the centres of a [`CANDIDATE_GRID`]² grid
    /// over the bounding box that lie in `W`, sorted by `ẏ`, and their
    /// [`Self::sample_speed2`].
    fn sample_grid(&mut self) {
        let g = CANDIDATE_GRID;
        let (by, bz) = self.bbox;
        self.sample_step = [by.width() / g as f64, bz.width() / g as f64];
        for i in 0..g {
            for j in 0..g {
                let v = [
                    by.lo + (i as f64 + 0.5) * self.sample_step[0],
                    bz.lo + (j as f64 + 0.5) * self.sample_step[1],
                ];
                if self.contains(v) {
                    self.samples.push(v);
                }
            }
        }
        for v in &self.samples {
            let s2 = v[0] * v[0] + v[1] * v[1];
            let (lo, hi, vz2) = self.sample_speed2;
            self.sample_speed2 = (lo.min(s2), hi.max(s2), vz2.max(v[1] * v[1]));
        }
        // Sorted by ẏ so a velocity window is a contiguous slice.
        self.samples
            .sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    }

    /// Exact membership: `v` is reachable with admissible `θ`, `k` from every
    /// touchdown velocity of the domain.
    pub fn contains(&self, v: [f64; 2]) -> bool {
        if !v[0].is_finite() || !v[1].is_finite() || v[1] < 0.0 {
            return false;
        }
        for (n, c) in &self.half_planes {
            if n[0] * v[0] + n[1] * v[1] < *c {
                return false;
            }
        }
        let v2 = v[0] * v[0] + v[1] * v[1];
        let f_l = |w: [f64; 2]| {
            let wv = w[0] * v[0] + w[1] * v[1];
            v2 - self.k_lo * (w[0] * w[0] + w[1] * w[1]) - (1.0 - self.k_lo) * wv
        };
        let f_u = |w: [f64; 2]| {
            let wv = w[0] * v[0] + w[1] * v[1];
            self.k_hi * (w[0] * w[0] + w[1] * w[1]) + (1.0 - self.k_hi) * wv - v2
        };
        for &w in &self.vertices {
            if f_l(w) < 0.0 || f_u(w) < 0.0 {
                return false;
            }
        }
        let foot = (self.k_hi - 1.0) / (2.0 * self.k_hi) * v[0];
        for &(a, b) in &self.flat_pieces {
            if a <= foot && foot <= b && f_u([foot, 0.0]) < 0.0 {
                return false;
            }
        }
        true
    }

    /// The samples with `ẏ` in `[lo, hi]`.
    pub fn samples_with_speed_in(&self, lo: f64, hi: f64) -> &[[f64; 2]] {
        let a = self.samples.partition_point(|s| s[0] < lo);
        let b = self.samples.partition_point(|s| s[0] <= hi);
        &self.samples[a..b.max(a)]
    }
}

/// Membership in the feasible goal region, template-local apex.
pub fn contains(r: &TemplateRegions, z: Apex) -> bool {
    let p = &r.params;
    let zeta = z.z - p.rho0;
    if zeta.is_nan() || zeta < 0.0 {
        return false;
    }
    let vz = (2.0 * p.g * zeta).sqrt();
    if !r.goal_velocities.contains([z.ydot, vz]) {
        return false;
    }
    let y_lo = z.y - z.ydot * vz / p.g;
    let (a, b) = r.liftoff_interval(z.ydot);
    a <= y_lo && y_lo <= b
}

/// Bounding box of the goal region from the (padded) ranges of `W` and the hull of
/// the liftoff interval: the apex position is `y_lo + ẏ v_z/g`.
pub fn bounding_box(w: &GoalVelocitySet, liftoff: (f64, f64), p: &Params) -> Box3 {
    let (vy, vz) = w.bbox;
    let (fmin, fmax) = (w.product_range.lo / p.g, w.product_range.hi / p.g);
    Box3 {
        y: Interval::new(liftoff.0 + fmin, liftoff.1 + fmax),
        z: Interval::new(
            p.rho0 + vz.lo * vz.lo / (2.0 * p.g),
            p.rho0 + vz.hi * vz.hi / (2.0 * p.g),
        ),
        ydot: vy,
    }
}
