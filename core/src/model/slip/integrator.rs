//! An adaptive explicit Runge–Kutta integrator, Dormand–Prince 8(5,3) (the
//! `DOP853` of Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.5, with its
//! combined 5th/3rd-order error estimate and step-size control), for the four
//! stance states of (10) (see `stance` for the coordinates), with event location
//! and an exact restart at the event.
//!
//! Events are bracketed by a sign change over an accepted step, a first root is
//! taken on the cubic Hermite interpolant of the step (`x`, `f` at both ends, no
//! extra evaluations), and the root is then polished by Newton's method on the
//! length of an exact step from the step's start (see `stance::refine`), so the
//! event state has the integrator's own accuracy, not the interpolant's.
//!
//! Order 8 rather than the usual 5(4): measured on this problem at a tolerance of
//! 1e-11, a DOPRI5 with dense output took 124 steps (744 evaluations) per stance
//! and DOP853 22 steps (264), about 3× faster.
//!
//! # Why not a crate
//!
//! Checked on crates.io (`cargo info`, sources read) for this use:
//! `ode_solvers` 0.6 has DOPRI5/DOP853 but no event location (only a `solout`
//! stop flag), collects every step into `Vec`s, and pins `nalgebra` 0.34 (the
//! workspace is on 0.35: a second copy). `russell_ode` 5 has DoPri5/DoPri8 with
//! dense output but no event location, and brings `russell_lab`,
//! `russell_sparse`, `russell_pde` and `structopt`. `diffsol` 0.19 has root
//! finding, but is an implicit-solver framework over dynamic nalgebra/faer
//! vectors, built for large stiff systems. `differential-equations` 0.7 has
//! DOPRI5/DOP853 with dense output and Brent event location, but one event
//! function per solve with a fixed internal root tolerance, allocates a
//! `Solution` (every output point, a timer) per solve, and is a large crate
//! (PDE/DAE/SDE/BVP, its own linear algebra, a `syn` 3 proc-macro) on a
//! fast-moving 0.x API. Stance needs three events at once (the bottom, liftoff,
//! the body reaching the ground), a stiffness switch with an exact restart, and
//! must cost a few microseconds, allocation-free, inside the deadbeat controller
//! of (13)–(16). The code below does exactly that.

/// A state of the autonomous system `ẋ = f(x)`.
pub(crate) type State = [f64; 4];

/// The right-hand side of an autonomous ODE.
pub(crate) trait Rhs {
    /// `f(x)`.
    fn eval(&self, x: &State) -> State;
}

use super::tableau::{A, B, BHH, E5};

/// `x + h Σ a_j k_j`.
#[inline(always)]
fn comb<const N: usize>(x: &State, h: f64, terms: [(f64, &State); N]) -> State {
    let mut out = *x;
    for (i, o) in out.iter_mut().enumerate() {
        let mut acc = 0.0;
        for (a, k) in &terms {
            acc += a * k[i];
        }
        *o += h * acc;
    }
    out
}

/// The twelve stages of one DOP853 step from `x0` (`k[0] = f0 = f(x0)`) and the
/// 8th-order solution at its end; eleven evaluations of `f`. Zero entries of the
/// tableau are skipped.
#[rustfmt::skip]
#[inline(always)]
fn stages<S: Rhs>(sys: &S, x0: &State, f0: &State, h: f64) -> ([State; 12], State) {
    let mut k = [[0.0; 4]; 12];
    k[0] = *f0;
    k[1] = sys.eval(&comb(x0, h, [(A[1][0], &k[0])]));
    k[2] = sys.eval(&comb(x0, h, [(A[2][0], &k[0]), (A[2][1], &k[1])]));
    k[3] = sys.eval(&comb(x0, h, [(A[3][0], &k[0]), (A[3][2], &k[2])]));
    k[4] = sys.eval(&comb(x0, h, [(A[4][0], &k[0]), (A[4][2], &k[2]), (A[4][3], &k[3])]));
    k[5] = sys.eval(&comb(x0, h, [(A[5][0], &k[0]), (A[5][3], &k[3]), (A[5][4], &k[4])]));
    k[6] = sys.eval(&comb(x0, h, [(A[6][0], &k[0]), (A[6][3], &k[3]), (A[6][4], &k[4]),
        (A[6][5], &k[5])]));
    k[7] = sys.eval(&comb(x0, h, [(A[7][0], &k[0]), (A[7][3], &k[3]), (A[7][4], &k[4]),
        (A[7][5], &k[5]), (A[7][6], &k[6])]));
    k[8] = sys.eval(&comb(x0, h, [(A[8][0], &k[0]), (A[8][3], &k[3]), (A[8][4], &k[4]),
        (A[8][5], &k[5]), (A[8][6], &k[6]), (A[8][7], &k[7])]));
    k[9] = sys.eval(&comb(x0, h, [(A[9][0], &k[0]), (A[9][3], &k[3]), (A[9][4], &k[4]),
        (A[9][5], &k[5]), (A[9][6], &k[6]), (A[9][7], &k[7]), (A[9][8], &k[8])]));
    k[10] = sys.eval(&comb(x0, h, [(A[10][0], &k[0]), (A[10][3], &k[3]), (A[10][4], &k[4]),
        (A[10][5], &k[5]), (A[10][6], &k[6]), (A[10][7], &k[7]), (A[10][8], &k[8]),
        (A[10][9], &k[9])]));
    k[11] = sys.eval(&comb(x0, h, [(A[11][0], &k[0]), (A[11][3], &k[3]), (A[11][4], &k[4]),
        (A[11][5], &k[5]), (A[11][6], &k[6]), (A[11][7], &k[7]), (A[11][8], &k[8]),
        (A[11][9], &k[9]), (A[11][10], &k[10])]));
    let x1 = comb(x0, h, [(B[0], &k[0]), (B[5], &k[5]), (B[6], &k[6]), (B[7], &k[7]),
        (B[8], &k[8]), (B[9], &k[9]), (B[10], &k[10]), (B[11], &k[11])]);
    (k, x1)
}

/// An exact step of size `h` from `x0` (with `f0 = f(x0)`): the state at its end
/// and `f` there (twelve evaluations).
pub(crate) fn step_to<S: Rhs>(sys: &S, x0: &State, f0: &State, h: f64) -> (State, State) {
    let (_, x1) = stages(sys, x0, f0, h);
    (x1, sys.eval(&x1))
}

/// The DOP853 error norm (≤ 1 accepts): the 5th-order estimate, damped by the
/// 3rd-order one as in Hairer's code; NaN if the step left the domain of `f`.
fn error_norm(k: &[State; 12], x0: &State, x1: &State, h: f64, rtol: f64, atol: f64) -> f64 {
    let (mut e5, mut e3) = (0.0, 0.0);
    for i in 0..4 {
        let sc = atol + rtol * x0[i].abs().max(x1[i].abs());
        let (mut a5, mut bk) = (0.0, 0.0);
        // Stages 2..=5 carry zero weights.
        for j in [0, 5, 6, 7, 8, 9, 10, 11] {
            a5 += E5[j] * k[j][i];
            bk += B[j] * k[j][i];
        }
        let a3 = bk - BHH[0] * k[0][i] - BHH[1] * k[8][i] - BHH[2] * k[11][i];
        e5 += (a5 / sc) * (a5 / sc);
        e3 += (a3 / sc) * (a3 / sc);
    }
    let mut deno = e5 + 0.01 * e3;
    if deno <= 0.0 {
        deno = 1.0;
    }
    h.abs() * e5 / (4.0 * deno).sqrt()
}

/// One accepted step: its ends and `f` there.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Step {
    /// Step start.
    pub x0: State,
    /// `f(x0)`.
    pub f0: State,
    /// Step end.
    pub x1: State,
    /// `f(x1)`.
    pub f1: State,
    /// Step size.
    pub h: f64,
}

impl Step {
    /// The cubic Hermite interpolant at the step fraction `s ∈ [0, 1]` (a first
    /// guess for event location; events are then polished by exact steps).
    pub fn at(&self, s: f64) -> State {
        let s2 = s * s;
        let s3 = s2 * s;
        let (h00, h10, h01, h11) = (
            2.0 * s3 - 3.0 * s2 + 1.0,
            s3 - 2.0 * s2 + s,
            3.0 * s2 - 2.0 * s3,
            s3 - s2,
        );
        let mut out = [0.0; 4];
        for (i, o) in out.iter_mut().enumerate() {
            *o = h00 * self.x0[i]
                + h01 * self.x1[i]
                + self.h * (h10 * self.f0[i] + h11 * self.f1[i]);
        }
        out
    }
}

/// Why the integrator stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Failure {
    /// The step size fell below the round-off floor.
    StepUnderflow,
    /// More attempted steps than [`MAX_STEPS`].
    TooManySteps,
}

/// Upper bound on attempted steps in one run (a stance takes a few tens).
pub(crate) const MAX_STEPS: usize = 100_000;

/// Adaptive DOP853 state: the current point, `f` there (first same as last), the
/// next step size, and the last accepted step (for events).
pub(crate) struct Dop853<S: Rhs> {
    /// The system.
    pub sys: S,
    rtol: f64,
    atol: f64,
    /// Current time.
    pub t: f64,
    /// Current state.
    pub x: State,
    fx: State,
    /// Proposed size of the next step.
    pub h: f64,
    /// Steps attempted (accepted and rejected).
    pub steps: usize,
    /// The last accepted step (valid after `advance`).
    pub last: Step,
}

impl<S: Rhs> Dop853<S> {
    /// Start at `(t, x)` with the initial step `h`.
    pub fn new(sys: S, rtol: f64, atol: f64, t: f64, x: State, h: f64) -> Self {
        let fx = sys.eval(&x);
        let last = Step {
            x0: x,
            f0: fx,
            x1: x,
            f1: fx,
            h: 0.0,
        };
        Dop853 {
            sys,
            rtol,
            atol,
            t,
            x,
            fx,
            h,
            steps: 0,
            last,
        }
    }

    /// Restart exactly at `(t, x)` (after an event, possibly with a changed
    /// system), with the next step no larger than `h_max`.
    pub fn restart(&mut self, t: f64, x: State, h_max: f64) {
        self.t = t;
        self.x = x;
        self.fx = self.sys.eval(&x);
        self.h = self.h.min(h_max);
    }

    /// Take one accepted step of at most `h_max`; on return `last` holds it and
    /// `(t, x)` its end.
    pub fn advance(&mut self, h_max: f64) -> Result<(), Failure> {
        let mut rejected = false;
        loop {
            if self.steps >= MAX_STEPS {
                return Err(Failure::TooManySteps);
            }
            let h = self.h.min(h_max);
            if h <= 1e-14 * (1.0 + self.t.abs()) {
                return Err(Failure::StepUnderflow);
            }
            self.steps += 1;
            let (k, x1) = stages(&self.sys, &self.x, &self.fx, h);
            let err = error_norm(&k, &self.x, &x1, h, self.rtol, self.atol);
            if err.is_nan() || err > 1.0 {
                // Shrink (hard on NaN: a stage left the domain of `f`).
                let fac = if err.is_nan() {
                    0.2
                } else {
                    (0.9 * err.powf(-0.125)).max(0.333)
                };
                self.h = h * fac;
                rejected = true;
                continue;
            }
            let grow = if err == 0.0 {
                6.0
            } else {
                0.9 * err.powf(-0.125)
            };
            let cap = if rejected { 1.0 } else { 6.0 };
            self.h = h * grow.clamp(0.333, cap);
            let f1 = self.sys.eval(&x1);
            self.last = Step {
                x0: self.x,
                f0: self.fx,
                x1,
                f1,
                h,
            };
            self.t += h;
            self.x = x1;
            self.fx = f1;
            return Ok(());
        }
    }
}

/// The root in `s ∈ [0, 1]` of `g(step.at(s))`, given `g(0) = g0` and `g(1) = g1`
/// of opposite signs (or `g1 = 0`), by the Illinois variant of regula falsi.
pub(crate) fn locate(step: &Step, g: impl Fn(&State) -> f64, g0: f64, g1: f64) -> f64 {
    let (mut a, mut b, mut ga, mut gb) = (0.0, 1.0, g0, g1);
    let mut side = 0i8;
    for _ in 0..100 {
        if gb == 0.0 || b - a < 1e-13 {
            break;
        }
        let s = (a * gb - b * ga) / (gb - ga);
        let s = if s.is_finite() && s > a && s < b {
            s
        } else {
            0.5 * (a + b)
        };
        let gs = g(&step.at(s));
        if gs == 0.0 {
            return s;
        }
        if (gs > 0.0) == (gb > 0.0) {
            b = s;
            gb = gs;
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        } else {
            a = s;
            ga = gs;
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        }
    }
    // The end with the crossing sign of `g1` (the event has happened there).
    b
}
