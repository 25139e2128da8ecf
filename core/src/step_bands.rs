//! The height steps at which a pair of templates can be instantiated at all.
//!
//! A pair `(i, j)`'s shape is `(t_i, t_j, Δk, Δh)` ([`crate::instantiate::PairShape`]):
//! its templates, the segments between them and the height step
//! `Δh = h_i − h_j`. A grid candidate `v = (ẏ, ż)` of `t_i` gives a goal in
//! `D(j)` (31) only if it passes the tests of `goal_for` that come before the
//! domain margin:
//!
//! * `ẏ` in `t_j`'s velocity band;
//! * `ζ_j = ζ_i + Δh ≥ 0`, with `ζ_i = ż² / 2g` (the apex is above `j`'s ground);
//! * `e_j = ½m(ẏ² + ż²) + m g Δh` in `t_j`'s energy band;
//! * the liftoff interval `[a₁, b₁]` of `i` meets the window `[c_j − l, c_j + l]`
//!   around `c_j = Δk·2l − ẏ·√(2ζ_j/g) − toe(ẏ)`, the liftoff that lands on `j`'s
//!   centre.
//!
//! For fixed `(t_i, t_j, Δk)` each test holds on an interval of `Δh` (`c_j` is
//! monotone in `Δh`), so each candidate admits one interval; [`StepBands`] keeps
//! their union for every `(t_i, t_j, Δk)` that admits any. A pair whose step
//! lies outside its bands has an empty shape, on any terrain: its choice is
//! never computed. Every end is widened by [`PAD`], so the bands are a
//! superset of what the tests admit, rounding included.
//!
//! On the default templates, on the online benchmark's course (100 m known),
//! about two thirds of the pairs whose boxes meet have empty shapes, and no
//! candidate of an empty shape got as far as the margin: the bands leave out
//! all of them (the tests check the same on random steps).

use crate::region::TemplateRegions;

/// Widening of every band end, m: far above the rounding of the tests (about
/// 1e-15 m), far below any height step of a terrain (millimetres).
pub const PAD: f64 = 1e-7;

/// For every template pair and segment offset, the height steps `Δh = h_i − h_j`
/// at which some grid candidate passes the tests before the margin (module docs).
#[derive(Debug, Clone, Default)]
pub struct StepBands {
    /// Templates.
    n: usize,
    /// Per `(t_i, t_j)` (row-major): the first `Δk` held and the ranges into
    /// `bands` of `Δk`, `Δk + 1`, ….
    pairs: Vec<(i64, Vec<(u32, u32)>)>,
    /// Sorted, disjoint `[lo, hi]` bands, per `(t_i, t_j, Δk)` contiguous.
    bands: Vec<(f64, f64)>,
}

impl StepBands {
    /// The bands of every pair of `regions` on segments of half-length
    /// `half_length` (that of the regions' segments). `O(n² · candidates)`.
    pub fn new(regions: &[TemplateRegions], half_length: f64) -> Self {
        let n = regions.len();
        let mut out = StepBands {
            n,
            pairs: Vec::with_capacity(n * n),
            bands: Vec::new(),
        };
        let mut per_dk: Vec<Vec<(f64, f64)>> = Vec::new();
        for ri in regions {
            for rj in regions {
                let dk_lo = candidate_bands(ri, rj, half_length, &mut per_dk);
                let mut ranges = Vec::with_capacity(per_dk.len());
                for b in &mut per_dk {
                    let start = out.bands.len() as u32;
                    out.bands.extend(merged(b));
                    ranges.push((start, out.bands.len() as u32));
                }
                out.pairs.push((dk_lo, ranges));
            }
        }
        out
    }

    /// Whether a pair of templates `ti` preparing `tj`, `dk = k_j − k_i` segments
    /// apart with `dh = h_i − h_j`, may have a goal: `false` means its shape is
    /// empty. Templates outside the list are admitted (nothing is known of them).
    pub fn admits(&self, ti: usize, tj: usize, dk: i64, dh: f64) -> bool {
        if ti >= self.n || tj >= self.n {
            return true;
        }
        let (dk_lo, ranges) = &self.pairs[ti * self.n + tj];
        let Some(&(a, b)) = usize::try_from(dk - dk_lo).ok().and_then(|k| ranges.get(k)) else {
            return false;
        };
        let bands = &self.bands[a as usize..b as usize];
        let k = bands.partition_point(|&(_, hi)| hi < dh);
        bands.get(k).is_some_and(|&(lo, _)| lo <= dh)
    }

    /// Bands held, over every template pair and offset.
    pub fn len(&self) -> usize {
        self.bands.len()
    }

    /// Whether no pair admits any step.
    pub fn is_empty(&self) -> bool {
        self.bands.is_empty()
    }
}

/// Fills `per_dk` with the unmerged bands of every `Δk` some candidate of `ri`
/// admits into `rj`'s domain, from the returned `Δk` on.
fn candidate_bands(
    ri: &TemplateRegions,
    rj: &TemplateRegions,
    l: f64,
    per_dk: &mut Vec<Vec<(f64, f64)>>,
) -> i64 {
    let vel = rj.template.velocity;
    let mut found: Vec<(i64, f64, f64)> = Vec::new();
    for &v in ri.goal_velocities.samples_with_speed_in(vel.lo, vel.hi) {
        if let Some(c) = Candidate::of(ri, rj, l, v) {
            c.for_each_band(|dk, lo, hi| found.push((dk, lo, hi)));
        }
    }
    per_dk.clear();
    let Some(dk_lo) = found.iter().map(|f| f.0).min() else {
        return 0;
    };
    for (dk, lo, hi) in found {
        let k = (dk - dk_lo) as usize;
        if k >= per_dk.len() {
            per_dk.resize_with(k + 1, Vec::new);
        }
        per_dk[k].push((lo, hi));
    }
    dk_lo
}

/// Sorts `b` and merges its overlapping bands.
fn merged(b: &mut [(f64, f64)]) -> Vec<(f64, f64)> {
    b.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(b.len());
    for &(lo, hi) in b.iter() {
        match out.last_mut() {
            Some(last) if lo <= last.1 => last.1 = last.1.max(hi),
            _ => out.push((lo, hi)),
        }
    }
    out
}

/// One grid candidate's tests, reduced to what depends on `(Δk, Δh)`.
struct Candidate {
    ydot: f64,
    g: f64,
    /// `ζ_i`, m.
    zeta_i: f64,
    /// `√(2ζ_j/g)` over the steps the energy band and `ζ_j ≥ 0` allow, s.
    s: (f64, f64),
    /// The liftoff window `c_j` must lie in, less `toe(ẏ)`: `[a₁ − l + toe, b₁ + l + toe]`.
    window: (f64, f64),
    /// Segment length `2l`, m.
    w: f64,
}

impl Candidate {
    /// The candidate `v` of `ri` preparing `rj`; `None` if it admits no step.
    fn of(ri: &TemplateRegions, rj: &TemplateRegions, l: f64, v: [f64; 2]) -> Option<Candidate> {
        let p = &ri.params;
        let (ydot, zdot) = (v[0], v[1]);
        if !rj.template.velocity.contains(ydot) {
            return None;
        }
        let zeta_i = zdot * zdot / (2.0 * p.g);
        // e_j = k + m g Δh in the band, and Δh ≥ −ζ_i.
        let k = 0.5 * p.mass * (ydot * ydot + zdot * zdot);
        let e = rj.template.energy;
        let mg = p.mass * p.g;
        let dh_lo = ((e.lo - k) / mg - PAD).max(-zeta_i);
        let dh_hi = (e.hi - k) / mg + PAD;
        let (lo_a, lo_b) = ri.liftoff_interval(ydot);
        let up = ydot * zdot / p.g;
        let (a1, b1) = (lo_a + up, lo_b + up);
        if dh_lo > dh_hi || a1 > b1 {
            return None;
        }
        let s = |dh: f64| (2.0 * (zeta_i + dh).max(0.0) / p.g).sqrt();
        let toe = rj.toe_offset(ydot);
        Some(Candidate {
            ydot,
            g: p.g,
            zeta_i,
            s: (s(dh_lo), s(dh_hi)),
            window: (a1 - l + toe - PAD, b1 + l + toe + PAD),
            w: 2.0 * l,
        })
    }

    /// Calls `f(Δk, lo, hi)` for every offset at which some step in `[lo, hi]`
    /// passes: `Δk·w − ẏ·s` in the window for an `s` of the energy's range.
    fn for_each_band(&self, mut f: impl FnMut(i64, f64, f64)) {
        let (s0, s1) = self.s;
        let (p, q) = self.window;
        // Δk·w ∈ [p + ẏ s, q + ẏ s] for s ∈ [s0, s1].
        let (m0, m1) = (
            (self.ydot * s0).min(self.ydot * s1),
            (self.ydot * s0).max(self.ydot * s1),
        );
        let k0 = ((p + m0) / self.w).floor() as i64;
        let k1 = ((q + m1) / self.w).ceil() as i64;
        for dk in k0..=k1 {
            // ẏ s ∈ [Δk·w − q, Δk·w − p].
            let (u0, u1) = (dk as f64 * self.w - q, dk as f64 * self.w - p);
            let (lo, hi) = if self.ydot > 0.0 {
                (u0 / self.ydot, u1 / self.ydot)
            } else if self.ydot < 0.0 {
                (u1 / self.ydot, u0 / self.ydot)
            } else if u0 <= 0.0 && 0.0 <= u1 {
                (s0, s1)
            } else {
                continue;
            };
            let (lo, hi) = (lo.max(s0), hi.min(s1));
            if lo <= hi {
                // ζ_j = g s²/2, Δh = ζ_j − ζ_i.
                let dh = |s: f64| 0.5 * self.g * s * s - self.zeta_i;
                f(dk, dh(lo) - PAD, dh(hi) + PAD);
            }
        }
    }
}

#[cfg(test)]
#[path = "step_bands_tests.rs"]
mod tests;
