//! The position-aware SLIP deadbeat controller (12)–(16): the control
//! `u = [θ_td, k_c, k_d]` whose stride from apex `Z0` ends at apex `Z*`.
//!
//! As in the paper, `k_d` is never searched: given `θ_td` and `k_c`, the
//! compression to the bottom `ρ_b` is integrated and the energy balance (12)
//! `k_d = k_c + 2(E* − E0)/(ρ0 − ρ_b)²` makes the apex energy exactly `E*`. What is
//! left are the two monotone relations the paper exploits (Fig. 5): the touchdown
//! angle sets the liftoff direction, hence the apex speed (the inner problem
//! (13)–(14)), and the compression stiffness sets the stance time, hence the apex
//! position (the outer problem (15)–(16)). Instead of two nested 1-D searches we
//! solve both at once by a damped Gauss–Newton (Levenberg–Marquardt) iteration on
//! `(θ_td, ln k_c)` over the **true** numerical return map, minimising
//! `|y − y*|² + |z − z*|² + |ẏ − ẏ*|²` — the zero of `C1` and `C2` when it exists,
//! their least-squares compromise when the target is out of the SLIP's reach. Each
//! iteration costs three strides of two stances each (a stance is ~6 µs), and the
//! BHop deadbeat (25)–(29) gives the starting angle; no approximate analytic stance
//! map is needed at this cost.

use super::{stride, SlipControl, SlipError, DEFAULT_STIFFNESS};
use crate::model::bhop;
use crate::model::{Apex, Params};
use crate::template::Interval;
use nalgebra::{Matrix2, Vector2};
use serde::{Deserialize, Serialize};

/// Admissible SLIP controls.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SlipLimits {
    /// Touchdown angle range, rad.
    pub theta_td: Interval,
    /// Compression stiffness range, N/m.
    pub k_c: Interval,
    /// Range of `k_d/k_c`: the BHop gain `k ∈ [0.7, 1.4]` is `√(k_d/k_c)`, so
    /// `[0.5, 2]` (Section VII-A).
    pub ratio: Interval,
}

impl Default for SlipLimits {
    fn default() -> Self {
        SlipLimits {
            theta_td: Interval::new(-1.2, 1.2),
            k_c: Interval::new(0.25 * DEFAULT_STIFFNESS, 4.0 * DEFAULT_STIFFNESS),
            ratio: Interval::new(0.5, 2.0),
        }
    }
}

/// The touchdown angles (within `limits`) that put the toe, falling from `apex`
/// onto flat ground of height `h`, inside `[window.0, window.1]`: the leg angle
/// decides the foothold, so a controller that must land on a planned foothold
/// searches only these: one contiguous range (the one nearest the upright leg, if
/// several fit). Scanned at 0.01 rad; `None` if no angle does.
pub fn theta_range_for_toe(
    p: &Params,
    apex: Apex,
    h: f64,
    window: (f64, f64),
    limits: Interval,
) -> Option<Interval> {
    let n = ((limits.width() / 0.01).ceil() as usize).max(2);
    let inside = |th: f64| {
        let fall = apex.z - h - p.rho0 * th.cos();
        fall >= 0.0 && {
            let toe = apex.y + apex.ydot * (2.0 * fall / p.g).sqrt() + p.rho0 * th.sin();
            window.0 <= toe && toe <= window.1
        }
    };
    // The toe need not move monotonically with the angle (at speed, a steeper leg
    // also falls longer), so the angles that fit can form several runs: take the
    // run nearest the upright leg.
    let mut runs: Vec<Interval> = Vec::new();
    let mut open: Option<f64> = None;
    let mut last = limits.lo;
    for i in 0..=n {
        let th = limits.lo + limits.width() * i as f64 / n as f64;
        match (inside(th), open) {
            (true, None) => open = Some(th),
            (false, Some(a)) => {
                runs.push(Interval::new(a, last));
                open = None;
            }
            _ => {}
        }
        last = th;
    }
    if let Some(a) = open {
        runs.push(Interval::new(a, last));
    }
    runs.into_iter().min_by(|a, b| {
        let d = |r: &Interval| {
            if r.contains(0.0) {
                0.0
            } else {
                r.lo.abs().min(r.hi.abs())
            }
        };
        d(a).total_cmp(&d(b))
    })
}

/// The BHop velocity gain `k` that corresponds to a SLIP stiffness ratio: for a
/// radial bounce the stored energy `½ k_c x²` is returned as `½ k_d x²`, so the
/// radial speed scales by `√(k_d/k_c)` (Section VII-A's `k ↔ k_d/k_c`).
pub fn bhop_gain_of_ratio(ratio: f64) -> f64 {
    ratio.sqrt()
}

/// A solved (or best-effort) deadbeat control.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SlipDeadbeat {
    /// The control.
    pub u: SlipControl,
    /// The apex the true return map reaches with it.
    pub reached: Apex,
    /// `max(|Δy|, |Δz|, |Δẏ|)` between `reached` and the target.
    pub error: f64,
    /// Strides evaluated.
    pub strides: usize,
}

/// Iteration settings.
const MAX_ITERATIONS: usize = 14;
const TOLERANCE: f64 = 1e-7;
const FD_STEP: f64 = 1e-5;
/// Touchdown angles of the starting grid.
const GRID_THETA: usize = 9;

struct Problem<'a> {
    p: &'a Params,
    from: Apex,
    to: Apex,
    h: f64,
    lim: &'a SlipLimits,
    de: f64,
    strides: usize,
}

impl Problem<'_> {
    fn control(&self, x: Vector2<f64>, rho_b: f64) -> SlipControl {
        let k_c = self.lim.k_c.clamp(DEFAULT_STIFFNESS * x[1].exp());
        let theta = self.lim.theta_td.clamp(x[0]);
        let dx = self.p.rho0 - rho_b;
        let k_d = if dx > 1e-9 {
            k_c + 2.0 * self.de / (dx * dx)
        } else {
            k_c
        };
        SlipControl::new(theta, k_c, self.lim.ratio.clamp(k_d / k_c) * k_c)
    }

    /// The stride for `x = (θ_td, ln(k_c/k0))` with `k_d` from (12).
    fn eval(&mut self, x: Vector2<f64>) -> Option<(SlipControl, Apex, [f64; 3])> {
        // The compression (and so ρ_b) does not depend on k_d: probe with k_d = k_c,
        // and if that stride has no apex, with the stiffest admissible k_d.
        let u0 = self.control(x, self.p.rho0);
        let mut probe = None;
        for ratio in [1.0, self.lim.ratio.hi] {
            let up = SlipControl {
                k_d: u0.k_c * ratio,
                ..u0
            };
            self.strides += 1;
            if let Ok((a, st)) = stride(self.p, self.from, up, self.h) {
                probe = Some((up, a, st.rho_bottom));
                break;
            }
        }
        let (up, a0, rho_b) = probe?;
        let u = self.control(x, rho_b);
        let apex = if u.k_d == up.k_d {
            a0
        } else {
            self.strides += 1;
            stride(self.p, self.from, u, self.h).ok()?.0
        };
        let r = [
            apex.y - self.to.y,
            apex.z - self.to.z,
            apex.ydot - self.to.ydot,
        ];
        Some((u, apex, r))
    }
}

fn cost(r: &[f64; 3]) -> f64 {
    r.iter().map(|x| x * x).sum()
}

/// A point of the search: `x = (θ_td, ln(k_c/k0))`, its control, the apex it
/// reaches and the residuals to the target.
#[derive(Clone, Copy)]
struct Candidate {
    x: Vector2<f64>,
    u: SlipControl,
    apex: Apex,
    r: [f64; 3],
}

impl Problem<'_> {
    fn candidate(&mut self, x: Vector2<f64>) -> Option<Candidate> {
        self.eval(x).map(|(u, apex, r)| Candidate { x, u, apex, r })
    }

    /// The starting point: the BHop deadbeat's angle `theta0` (the same leg-angle
    /// meaning), then, unless that is already close, the best of a coarse grid
    /// over `(θ_td, k_c)`.
    fn start(&mut self, theta0: f64) -> Option<Candidate> {
        let consider = |pb: &mut Self, best: &mut Option<Candidate>, x: Vector2<f64>| {
            if let Some(c) = pb.candidate(x) {
                if best.as_ref().is_none_or(|b| cost(&c.r) < cost(&b.r)) {
                    *best = Some(c);
                }
            }
        };
        let theta = self.lim.theta_td;
        let mut best: Option<Candidate> = None;
        consider(self, &mut best, Vector2::new(theta.clamp(theta0), 0.0));
        if best.as_ref().is_none_or(|b| cost(&b.r) > 1e-4) {
            for i in 0..GRID_THETA {
                let th = -0.6 + 1.2 * i as f64 / (GRID_THETA - 1) as f64;
                for s0 in [-0.7, 0.0, 0.7] {
                    consider(self, &mut best, Vector2::new(theta.clamp(th), s0));
                }
            }
        }
        best
    }

    /// Forward-difference Jacobian of the three residuals in `(θ, ln k_c)` at `c`
    /// (backward where the forward stride fails); `None` where neither evaluates.
    fn jacobian(&mut self, c: &Candidate) -> Option<[[f64; 2]; 3]> {
        let mut jac = [[0.0; 2]; 3];
        for j in 0..2 {
            let mut got = false;
            for h_fd in [FD_STEP, -FD_STEP] {
                let mut xp = c.x;
                xp[j] += h_fd;
                if let Some((_, _, rp)) = self.eval(xp) {
                    for i in 0..3 {
                        jac[i][j] = (rp[i] - c.r[i]) / h_fd;
                    }
                    got = true;
                    break;
                }
            }
            if !got {
                return None;
            }
        }
        Some(jac)
    }

    /// One Levenberg–Marquardt step from `c` with damping `lambda` (adapted in
    /// place): the first of up to six damped steps that lowers the cost.
    fn lm_step(&mut self, c: &Candidate, lambda: &mut f64) -> Option<Candidate> {
        let jac = self.jacobian(c)?;
        let mut jtj = Matrix2::<f64>::zeros();
        let mut jtr = Vector2::<f64>::zeros();
        for (row, ri) in jac.iter().zip(c.r) {
            for a in 0..2 {
                jtr[a] += row[a] * ri;
                for b in 0..2 {
                    jtj[(a, b)] += row[a] * row[b];
                }
            }
        }
        for _ in 0..6 {
            let mut m = jtj;
            m[(0, 0)] += *lambda * jtj[(0, 0)].max(1e-12);
            m[(1, 1)] += *lambda * jtj[(1, 1)].max(1e-12);
            let step = m.lu().solve(&(-jtr))?;
            if let Some(n) = self.candidate(c.x + step) {
                if cost(&n.r) < cost(&c.r) {
                    *lambda = (*lambda / 3.0).max(1e-9);
                    return Some(n);
                }
            }
            *lambda *= 4.0;
        }
        None
    }

    /// Levenberg–Marquardt on the true return map from `c` until every residual
    /// is within [`TOLERANCE`], no step improves, or [`MAX_ITERATIONS`].
    fn refine(&mut self, mut c: Candidate) -> Candidate {
        let mut lambda: f64 = 1e-3;
        for _ in 0..MAX_ITERATIONS {
            if c.r.iter().all(|e| e.abs() < TOLERANCE) {
                break;
            }
            match self.lm_step(&c, &mut lambda) {
                Some(n) => c = n,
                None => break,
            }
        }
        c
    }
}

fn check_finite(from: Apex, to: Apex, h: f64) -> Result<(), SlipError> {
    for (what, v) in [
        ("from y", from.y),
        ("from z", from.z),
        ("from ydot", from.ydot),
        ("to y", to.y),
        ("to z", to.z),
        ("to ydot", to.ydot),
        ("ground h", h),
    ] {
        if !v.is_finite() {
            return Err(SlipError::NonFinite { what, value: v });
        }
    }
    Ok(())
}

/// The position-aware deadbeat control (12)–(16) from apex `from` to apex `to`,
/// touching down and lifting off on flat ground of height `h`.
///
/// Returns the best control found and the apex the true return map reaches with
/// it; `error` is zero (to ~1e-7) when the target is reachable within `limits`.
/// Fails when the target is at or below the ground, or when no stride from `from`
/// can be evaluated at all (e.g. an apex too low for any touchdown).
pub fn deadbeat(
    p: &Params,
    from: Apex,
    to: Apex,
    h: f64,
    limits: &SlipLimits,
) -> Result<SlipDeadbeat, SlipError> {
    check_finite(from, to, h)?;
    if to.z <= h {
        return Err(SlipError::TargetBelowGround { z: to.z, ground: h });
    }
    let energy = |a: Apex| p.mass * p.g * a.z + 0.5 * p.mass * a.ydot * a.ydot;
    let mut pb = Problem {
        p,
        from,
        to,
        h,
        lim: limits,
        de: energy(to) - energy(from),
        strides: 0,
    };
    let theta0 = bhop::deadbeat(p, from, to, h)
        .map(|u| u.theta)
        .unwrap_or(0.0);
    let Some(start) = pb.start(theta0) else {
        // Nothing evaluates: report why, from the plain stride at the start.
        let u = SlipControl::new(
            limits.theta_td.clamp(theta0),
            DEFAULT_STIFFNESS,
            DEFAULT_STIFFNESS,
        );
        return Err(stride(p, from, u, h)
            .err()
            .unwrap_or(SlipError::NoApex { zdot: 0.0 }));
    };
    let c = pb.refine(start);
    let error = c.r.iter().fold(0.0_f64, |m, e| m.max(e.abs()));
    Ok(SlipDeadbeat {
        u: c.u,
        reached: c.apex,
        error,
        strides: pb.strides,
    })
}
