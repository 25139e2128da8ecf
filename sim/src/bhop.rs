//! The BHop simulator: ballistic flight over the real terrain, the instantaneous
//! stance map (18) at the virtual ground of whatever ground the body reaches, and
//! the stride controller (Fig. 8) choosing the control at each apex.
//!
//! Touchdown happens when the body descends onto the virtual ground of the ground
//! under it (which need not be the segment the planner intended); entering ground
//! from the side is a collision, or a fall into a hole when coming out of one
//! (`stride_core::flight::first_contact`). Deterministic: no randomness yet.

use crate::outcome::{Failure, RunResult};
use stride_core::control::StrideController;
use stride_core::flight::{first_contact, BallisticArc, Contact};
use stride_core::model::bhop::stance;
use stride_core::model::{Apex, FlightState};
use stride_core::plan::Plan;

/// Simulation settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Most strides before giving up.
    pub max_steps: usize,
    /// An apex within this distance (max-norm over `[y, z, ẏ]`) of the goal counts as
    /// reaching it.
    pub goal_tolerance: f64,
    /// Points sampled per flight phase in the recorded path.
    pub path_samples: usize,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            max_steps: 200,
            goal_tolerance: 0.05,
            path_samples: 16,
        }
    }
}

/// Runs the BHop model from apex `start` under the plan's controller.
pub fn run_bhop(plan: &Plan, start: Apex, cfg: &SimConfig) -> RunResult {
    let p = plan.config.params;
    let ctl = StrideController::new(plan);
    let mut res = RunResult {
        reached_goal: false,
        steps: 0,
        failure: None,
        failure_at: None,
        failure_detail: None,
        apexes: vec![start.to_array()],
        controls: Vec::new(),
        policies: Vec::new(),
        footholds: Vec::new(),
        path: vec![[start.y, start.z]],
    };
    let fail = |res: &mut RunResult, f: Failure, at: [f64; 2], why: String| {
        res.failure = Some(f);
        res.failure_at = Some(at);
        res.failure_detail = Some(why);
    };
    let mut z = start;
    loop {
        if z.max_abs_diff(plan.goal) <= cfg.goal_tolerance {
            res.reached_goal = true;
            return res;
        }
        if res.steps >= cfg.max_steps {
            fail(
                &mut res,
                Failure::StepLimit,
                [z.y, z.z],
                format!("{} strides without reaching the goal", cfg.max_steps),
            );
            return res;
        }
        let (sel, u) = match ctl.bhop_control(z) {
            None => {
                let why = format!(
                    "apex [{:.3}, {:.3}, {:.3}] is outside every deployed policy's domain",
                    z.y, z.z, z.ydot
                );
                fail(&mut res, Failure::NoPolicy, [z.y, z.z], why);
                return res;
            }
            Some(Err(e)) => {
                fail(
                    &mut res,
                    Failure::NoPolicy,
                    [z.y, z.z],
                    format!("deadbeat control failed: {e}"),
                );
                return res;
            }
            Some(Ok(x)) => x,
        };
        res.controls.push(u.to_array());
        res.policies.push(sel.policy.to_bits());
        res.steps += 1;
        // Descent from the apex over the real terrain.
        let down = BallisticArc {
            y0: z.y,
            z0: z.z,
            vy: z.ydot,
            vz: 0.0,
            g: p.g,
        };
        let (t_td, y_td, h_td) = match first_contact(&plan.terrain, p.rho0, &down, 0.0) {
            Contact::Touchdown { t, y, height } => (t, y, height),
            c => {
                sample(
                    &mut res.path,
                    &down,
                    0.0,
                    contact_time(&c),
                    cfg.path_samples,
                );
                let (f, at, what) = classify(&c);
                fail(
                    &mut res,
                    f,
                    at,
                    format!(
                        "{what} while descending towards segment {}",
                        sel.segment.index
                    ),
                );
                return res;
            }
        };
        sample(&mut res.path, &down, 0.0, t_td, cfg.path_samples);
        res.footholds.push([y_td, h_td]);
        let td = FlightState {
            y: y_td,
            z: h_td + p.rho0,
            ydot: z.ydot,
            zdot: -p.g * t_td,
        };
        let lo = stance(td, u);
        if lo.zdot <= 0.0 {
            fail(
                &mut res,
                Failure::Collision,
                [lo.y, lo.z],
                format!("no liftoff: vertical liftoff velocity {:.3} m/s", lo.zdot),
            );
            return res;
        }
        // Ascent to the next apex: nothing may be struck before it.
        let up = BallisticArc {
            y0: lo.y,
            z0: lo.z,
            vy: lo.ydot,
            vz: lo.zdot,
            g: p.g,
        };
        let t_apex = lo.zdot / p.g;
        let c = first_contact(&plan.terrain, p.rho0, &up, 0.0);
        if contact_time(&c) < t_apex {
            sample(&mut res.path, &up, 0.0, contact_time(&c), cfg.path_samples);
            let (f, at, what) = classify(&c);
            fail(
                &mut res,
                f,
                at,
                format!("{what} while rising from segment {}", sel.segment.index),
            );
            return res;
        }
        sample(&mut res.path, &up, 0.0, t_apex, cfg.path_samples);
        let (ya, za) = up.at(t_apex);
        z = Apex::new(ya, za, lo.ydot);
        res.apexes.push(z.to_array());
    }
}

fn contact_time(c: &Contact) -> f64 {
    match *c {
        Contact::Touchdown { t, .. } | Contact::Collision { t, .. } | Contact::Hole { t, .. } => t,
    }
}

fn classify(c: &Contact) -> (Failure, [f64; 2], &'static str) {
    match *c {
        Contact::Collision { y, z, .. } => (Failure::Collision, [y, z], "the leg struck a riser"),
        Contact::Hole { y, z, .. } => (Failure::Hole, [y, z], "fell into a hole"),
        Contact::Touchdown { y, height, .. } => {
            (Failure::Collision, [y, height], "touched down early")
        }
    }
}

fn sample(path: &mut Vec<[f64; 2]>, arc: &BallisticArc, t0: f64, t1: f64, n: usize) {
    let n = n.max(1);
    for i in 1..=n {
        let (y, z) = arc.at(t0 + (t1 - t0) * i as f64 / n as f64);
        path.push([y, z]);
    }
}
