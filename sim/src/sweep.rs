//! Grids of start states: which lie in the deployment's domain, and which of those
//! reach the goal.

use crate::bhop::{run_bhop, SimConfig};
use crate::outcome::Failure;
use serde::Serialize;
use std::collections::BTreeMap;
use stride_core::control::StrideController;
use stride_core::model::Apex;
use stride_core::plan::Plan;

/// A regular grid of apex states at one speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StartGrid {
    /// `y` range, m.
    pub y: (f64, f64),
    /// Apex height range (world), m.
    pub z: (f64, f64),
    /// Points along `y` and `z` (both ≥ 1).
    pub n: (usize, usize),
    /// Horizontal speed of every start, m/s.
    pub ydot: f64,
}

impl StartGrid {
    /// The grid's points, `y`-major.
    pub fn points(&self) -> Vec<Apex> {
        let lin = |(a, b): (f64, f64), n: usize, i: usize| {
            if n <= 1 {
                a
            } else {
                a + (b - a) * i as f64 / (n - 1) as f64
            }
        };
        let mut out = Vec::with_capacity(self.n.0 * self.n.1);
        for i in 0..self.n.0 {
            for j in 0..self.n.1 {
                out.push(Apex::new(
                    lin(self.y, self.n.0, i),
                    lin(self.z, self.n.1, j),
                    self.ydot,
                ));
            }
        }
        out
    }

    /// Cell size `(dy, dz)` for figures.
    pub fn cell(&self) -> (f64, f64) {
        let step = |(a, b): (f64, f64), n: usize| {
            if n <= 1 {
                0.05
            } else {
                (b - a) / (n - 1) as f64
            }
        };
        (step(self.y, self.n.0), step(self.z, self.n.1))
    }
}

/// The outcome at one start.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StartOutcome {
    /// The start apex `[y, z, ẏ]`.
    pub start: [f64; 3],
    /// Whether the start lies in the deployment's domain.
    pub in_domain: bool,
    /// Whether the run reached the goal.
    pub reached: bool,
    /// Strides taken.
    pub steps: usize,
    /// Failure, if any.
    pub failure: Option<Failure>,
}

/// A grid sweep's summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepReport {
    /// Starts in the grid.
    pub initial_conditions: usize,
    /// Starts inside the deployment's domain.
    pub in_domain: usize,
    /// Starts that reached the goal.
    pub reached: usize,
    /// Reached among the starts in the domain.
    pub success_rate: f64,
    /// `in_domain / initial_conditions`.
    pub coverage: f64,
    /// Failures of starts in the domain, by kind.
    pub failures: BTreeMap<String, usize>,
    /// Per-start outcomes.
    pub outcomes: Vec<StartOutcome>,
}

/// Runs every start of the grid that lies in the deployment's domain.
pub fn sweep(plan: &Plan, grid: &StartGrid, cfg: &SimConfig) -> SweepReport {
    let ctl = StrideController::new(plan);
    let mut outcomes = Vec::new();
    let mut failures = BTreeMap::new();
    let (mut in_domain, mut reached) = (0, 0);
    for z in grid.points() {
        let inside = ctl.select(z).is_some();
        let mut o = StartOutcome {
            start: z.to_array(),
            in_domain: inside,
            reached: false,
            steps: 0,
            failure: None,
        };
        if inside {
            in_domain += 1;
            let r = run_bhop(plan, z, cfg);
            o.reached = r.reached_goal;
            o.steps = r.steps;
            o.failure = r.failure;
            if r.reached_goal {
                reached += 1;
            } else if let Some(f) = r.failure {
                *failures.entry(f.as_str().to_string()).or_insert(0) += 1;
            }
        }
        outcomes.push(o);
    }
    let total = outcomes.len();
    SweepReport {
        initial_conditions: total,
        in_domain,
        reached,
        success_rate: if in_domain > 0 {
            reached as f64 / in_domain as f64
        } else {
            0.0
        },
        coverage: if total > 0 {
            in_domain as f64 / total as f64
        } else {
            0.0
        },
        failures,
        outcomes,
    }
}
