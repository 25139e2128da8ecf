//! SLIP stance, Section IV-A: the dynamics (10) about a fixed toe, with the
//! compression stiffness `k_c` until the bottom (`ρ̇ = 0`, `ρ = ρ_b`) and the
//! decompression stiffness `k_d` after it, up to liftoff (`ρ = ρ0`, `ρ̇ > 0`).
//!
//! Coordinates: the toe is at `(y_t, h)` and the body at
//! `(y_t − ρ sin θ, h + ρ cos θ)`, so `θ > 0` puts the toe ahead of the body
//! (ARCHITECTURE). Differentiating, `[ẏ, ż] = ρ̇ e_ρ + ρ θ̇ e_θ` with the
//! orthonormal `e_ρ = (−sin θ, cos θ)`, `e_θ = (−cos θ, −sin θ)`, hence
//! `ρ̇ = −ẏ sin θ + ż cos θ` and `ρ θ̇ = −ẏ cos θ − ż sin θ`. The Lagrangian
//! `½ m (ρ̇² + ρ² θ̇²) − m g ρ cos θ − ½ k (ρ − ρ0)²` gives (10):
//! `m ρ̈ = m ρ θ̇² − k (ρ − ρ0) − m g cos θ`, `m ρ² θ̈ = −2 m ρ ρ̇ θ̇ + m g ρ sin θ`.
//!
//! (10) is the polar form of Newton's law for the point mass,
//! `m q̈ = −k (|q| − ρ0) q/|q| − m g ẑ` with `q = body − toe`, `|q| = ρ`. We
//! integrate this Cartesian form (four states `[q_y, q_z, ẏ, ż]`): it is the same
//! trajectory, but its right-hand side needs one square root and one division
//! instead of a sine, a cosine and a division, which measured 1.9× faster per
//! stance with fewer steps (`θ` and `ρ` are recovered exactly at the events).
//! The tests integrate (10) as printed, in polar form, as the independent
//! reference. The events are `q·v = ρ ρ̇ = 0` (the bottom), `|q|² = ρ0²`
//! (liftoff) and `q_z = ρ cos θ = 0` (the body at the ground).
//!
//! The integrator is the adaptive Dormand–Prince 8(5,3) of
//! [`super::integrator`]; each event is bracketed by an accepted step, located on
//! the step's Hermite interpolant, refined by Newton's method on the length of an
//! exact step, and the integration restarts exactly there.

use super::integrator::{locate, step_to, Dop853, Failure, Rhs, State, Step};
use super::{check_control, check_params, finite, SlipControl, SlipError};
use crate::model::{FlightState, Params};

/// Longest stance integrated before giving up with [`SlipError::NoLiftoff`], s
/// (a stance of the paper's hopper lasts ~0.2 s).
pub const MAX_STANCE_TIME: f64 = 5.0;

/// Relative and absolute tolerance of the stance integration (per step, on
/// `[q_y, q_z, ẏ, ż]`): energy is kept to ~1e-11 relative over a stance.
const TOL: f64 = 1e-10;

/// Events are refined until the event function (`q·v = ρ ρ̇` at the bottom,
/// m²/s; `|q|² − ρ0²` at liftoff, m²) is this small, times `ρ0²` in m².
const EVENT_TOL: f64 = 1e-12;

/// The outcome of one stance phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StanceResult {
    /// Body state at touchdown (the input).
    pub touchdown: FlightState,
    /// Body state at the bottom (maximal compression, `ρ̇ = 0`).
    pub bottom: FlightState,
    /// Leg length at the bottom `ρ_b`, m (the `ρ_b` of (12)).
    pub rho_bottom: f64,
    /// Body state at liftoff (`ρ = ρ0`, `ρ̇ > 0`).
    pub liftoff: FlightState,
    /// Leg angle at liftoff `θ_lo`, rad (Fig. 5).
    pub theta_liftoff: f64,
    /// Duration of stance, s.
    pub stance_time: f64,
    /// Integrator steps taken (accepted, rejected and event-refinement steps,
    /// twelve evaluations of the dynamics each), for cost reporting.
    pub steps: usize,
}

/// The stance dynamics in Cartesian form about the toe, divided by `m`:
/// `q̈ = (k/m)(ρ0/|q| − 1) q − g ẑ` for the state `[q_y, q_z, ẏ, ż]`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Spring {
    /// `k / m`, 1/s².
    pub k_over_m: f64,
    /// Rest length ρ0, m.
    pub rho0: f64,
    /// Gravity, m/s².
    pub g: f64,
}

impl Rhs for Spring {
    #[inline(always)]
    fn eval(&self, x: &State) -> State {
        let [qy, qz, vy, vz] = *x;
        let s = self.k_over_m * (self.rho0 / (qy * qy + qz * qz).sqrt() - 1.0);
        [vy, vz, s * qy, s * qz - self.g]
    }
}

/// The body state of `x` about the toe `(toe_y, h)`.
fn body(toe_y: f64, h: f64, x: &State) -> FlightState {
    FlightState {
        y: toe_y + x[0],
        z: h + x[1],
        ydot: x[2],
        zdot: x[3],
    }
}

/// `q·v = ρ ρ̇`.
fn q_dot_v(x: &State) -> f64 {
    x[0] * x[2] + x[1] * x[3]
}

/// `g` crossed to the side `g > 0` (or reached zero) during the step.
fn crossed_up(prev: f64, cur: f64) -> bool {
    (prev <= 0.0 && cur > 0.0) || (prev < 0.0 && cur == 0.0)
}

/// Refines an event inside `last` (first estimate at the step fraction `s`) by
/// Newton's method on the length of an exact DOP853 step from the step's start;
/// `g` returns the event function and its time derivative given `x` and `f(x)`.
/// Stops once `|g| ≤ tol` (two steps as a rule). Returns the step length to the
/// event and the state there.
fn refine<S: Rhs>(
    sys: &S,
    last: &Step,
    s: f64,
    g: impl Fn(&State, &State) -> (f64, f64),
    tol: f64,
    steps: &mut usize,
) -> (f64, State) {
    let mut he = s * last.h;
    let mut st = step_to(sys, &last.x0, &last.f0, he);
    *steps += 1;
    for _ in 0..4 {
        let (gv, gd) = g(&st.0, &st.1);
        let next = he - gv / gd;
        if gv.abs() <= tol || !next.is_finite() {
            break;
        }
        he = next.clamp(0.0, 1.5 * last.h);
        st = step_to(sys, &last.x0, &last.f0, he);
        *steps += 1;
    }
    (he, st.0)
}

fn integrator_error(t: f64, f: Failure) -> SlipError {
    SlipError::Integrator {
        t,
        reason: match f {
            Failure::StepUnderflow => "the step size underflowed (the dynamics became singular)",
            Failure::TooManySteps => "too many steps (the dynamics are too stiff)",
        },
    }
}

/// A step size from the faster of the spring period `2π √(m/k)` and the pendulum
/// time scale `2π √(ρ0/g)`.
fn initial_step(p: &Params, k: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    (tau * (p.mass / k).sqrt()).min(tau * (p.rho0 / p.g).sqrt()) / 32.0
}

/// Checks a touchdown state for [`stance`] and returns the toe's `y` and the
/// body's state relative to the toe: the inputs finite, the body at the leg's
/// rest length above the ground, and the leg loaded (the body moving towards
/// the toe, or at rest with gravity pulling it in).
fn loaded_touchdown(
    p: &Params,
    td: FlightState,
    u: SlipControl,
    h: f64,
) -> Result<(f64, State), SlipError> {
    check_params(p)?;
    check_control(u)?;
    finite("ground height h", h)?;
    finite("touchdown y", td.y)?;
    finite("touchdown z", td.z)?;
    finite("touchdown ydot", td.ydot)?;
    finite("touchdown zdot", td.zdot)?;
    let (s, c) = u.theta_td.sin_cos();
    let expected = h + p.rho0 * c;
    if (td.z - expected).abs() > 1e-9 * (1.0 + h.abs() + p.rho0) {
        return Err(SlipError::NotAtTouchdown { z: td.z, expected });
    }
    let x0: State = [-p.rho0 * s, p.rho0 * c, td.ydot, td.zdot];
    // ρ̇ (10) at touchdown, and ρ ρ̈ + ρ̇² = |v|² + q·q̈ with the spring at rest.
    let rho_dot = -td.ydot * s + td.zdot * c;
    let pull = td.ydot * td.ydot + td.zdot * td.zdot - p.g * x0[1];
    if rho_dot > 0.0 || (rho_dot == 0.0 && pull >= 0.0) {
        return Err(SlipError::LegNotLoaded { rho_dot });
    }
    Ok((td.y + p.rho0 * s, x0))
}

/// Refuses a step on which the body reaches the ground (`z = 0` relative to the
/// toe, values `hp` before and `hc` after) at or before the phase event at
/// fraction `s_event` of the step.
fn body_hits_before(
    last: &Step,
    t_prev: f64,
    (hp, hc): (f64, f64),
    s_event: f64,
) -> Result<(), SlipError> {
    let s_hit = locate(last, |x: &State| x[1], hp, hc);
    if s_hit <= s_event {
        let at = last.at(s_hit);
        return Err(SlipError::BodyHitsGround {
            t: t_prev + s_hit * last.h,
            theta: (-at[0]).atan2(at[1]),
        });
    }
    Ok(())
}

/// The stance integration in progress: the DOP853 integrator on [`Spring`],
/// the event-refinement steps it does not count itself, and the longest leg
/// seen since the bottom (reported by [`SlipError::NoLiftoff`]).
struct StanceRun {
    ode: Dop853<Spring>,
    extra_steps: usize,
    rho_max: f64,
}

/// The step on which a phase event (or the body at the ground) was found: the
/// time at the step's start, the step, and the event's fraction of it
/// (`∞` when only the ground was reached).
struct EventStep {
    t_prev: f64,
    last: Step,
    s_event: f64,
}

impl StanceRun {
    /// Compression from the touchdown state `x0` relative to the toe, spring `k_c`.
    fn new(p: &Params, u: SlipControl, x0: State) -> Self {
        let sys = Spring {
            k_over_m: u.k_c / p.mass,
            rho0: p.rho0,
            g: p.g,
        };
        StanceRun {
            ode: Dop853::new(sys, TOL, TOL, 0.0, x0, initial_step(p, u.k_c)),
            extra_steps: 0,
            rho_max: f64::NAN,
        }
    }

    /// Integrates until `phase` crosses to `phase > 0` or the body reaches the
    /// ground (refused unless after the phase event), at most
    /// [`MAX_STANCE_TIME`]; `track_rho` keeps `rho_max` up to date.
    fn next_event(
        &mut self,
        phase: impl Fn(&State) -> f64,
        track_rho: bool,
    ) -> Result<EventStep, SlipError> {
        let ground = |x: &State| x[1];
        loop {
            if self.ode.t >= MAX_STANCE_TIME * (1.0 - 1e-12) {
                return Err(SlipError::NoLiftoff {
                    time_limit: MAX_STANCE_TIME,
                    rho_max: self.rho_max,
                });
            }
            let t_prev = self.ode.t;
            self.ode
                .advance(MAX_STANCE_TIME - t_prev)
                .map_err(|f| integrator_error(t_prev, f))?;
            let last = self.ode.last;
            let (x_prev, x) = (last.x0, last.x1);
            let (gp, gc) = (phase(&x_prev), phase(&x));
            let event = crossed_up(gp, gc);
            let (hp, hc) = (ground(&x_prev), ground(&x));
            let hit = hp > 0.0 && hc <= 0.0;
            if !event && !hit {
                if track_rho {
                    self.rho_max = self.rho_max.max(x[0].hypot(x[1]));
                }
                continue;
            }
            let s_event = if event {
                locate(&last, &phase, gp, gc)
            } else {
                f64::INFINITY
            };
            if hit {
                body_hits_before(&last, t_prev, (hp, hc), s_event)?;
            }
            return Ok(EventStep {
                t_prev,
                last,
                s_event,
            });
        }
    }

    /// Compression with `k_c` up to the bottom, the first `q·v = ρ ρ̇ = 0`;
    /// returns its time and state.
    fn compress_to_bottom(&mut self, tol: f64) -> Result<(f64, State), SlipError> {
        let at = self.next_event(q_dot_v, false)?;
        // d(q·v)/dt = |v|² + q·q̈.
        let g = |x: &State, f: &State| {
            (
                q_dot_v(x),
                x[2] * x[2] + x[3] * x[3] + x[0] * f[2] + x[1] * f[3],
            )
        };
        let (he, xb) = refine(
            &self.ode.sys,
            &at.last,
            at.s_event,
            g,
            tol,
            &mut self.extra_steps,
        );
        Ok((at.t_prev + he, xb))
    }

    /// Switches the spring to `k_d` at the bottom `(tb, xb)` and restarts there.
    fn switch_spring(&mut self, p: &Params, u: SlipControl, (tb, xb): (f64, State)) {
        self.rho_max = xb[0].hypot(xb[1]);
        self.ode.sys.k_over_m = u.k_d / p.mass;
        // Keep the step the controller found, shorter for a stiffer spring.
        let h_max = self.ode.h * (u.k_c / u.k_d).sqrt().min(1.0);
        self.ode.restart(tb, xb, h_max);
    }

    /// Decompression with `k_d` up to liftoff, `|q|² = ρ0²`; returns its time
    /// and state.
    fn decompress_to_liftoff(&mut self, rho0_sq: f64, tol: f64) -> Result<(f64, State), SlipError> {
        let ext = |x: &State| x[0] * x[0] + x[1] * x[1] - rho0_sq;
        let at = self.next_event(ext, true)?;
        let g = |x: &State, _: &State| (ext(x), 2.0 * q_dot_v(x));
        let (he, xl) = refine(
            &self.ode.sys,
            &at.last,
            at.s_event,
            g,
            tol,
            &mut self.extra_steps,
        );
        Ok((at.t_prev + he, xl))
    }
}

/// SLIP stance (10) from a touchdown state of the body on flat ground of height
/// `h`, the toe at the touchdown position `(td.y + ρ0 sin θ_td, h)`; `td.z` must
/// be `h + ρ0 cos θ_td` (to 1e-9 m), as [`super::descent`] gives it.
///
/// The spring is `k_c` until the bottom (the first `ρ̇ = 0`) and `k_d` from then
/// until liftoff (`ρ = ρ0` with `ρ̇ > 0`), at most [`MAX_STANCE_TIME`].
pub fn stance(
    p: &Params,
    td: FlightState,
    u: SlipControl,
    h: f64,
) -> Result<StanceResult, SlipError> {
    let (toe_y, x0) = loaded_touchdown(p, td, u, h)?;
    let rho0_sq = p.rho0 * p.rho0;
    let tol = EVENT_TOL * rho0_sq;
    let mut run = StanceRun::new(p, u, x0);
    let (tb, xb) = run.compress_to_bottom(tol)?;
    run.switch_spring(p, u, (tb, xb));
    let (tl, xl) = run.decompress_to_liftoff(rho0_sq, tol)?;
    Ok(StanceResult {
        touchdown: td,
        bottom: body(toe_y, h, &xb),
        rho_bottom: xb[0].hypot(xb[1]),
        liftoff: body(toe_y, h, &xl),
        theta_liftoff: (-xl[0]).atan2(xl[1]),
        stance_time: tl,
        steps: run.ode.steps + run.extra_steps,
    })
}
