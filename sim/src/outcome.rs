//! What a simulated run produced.

use serde::{Deserialize, Serialize};

/// Why a run stopped short of the goal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Failure {
    /// The apex lay outside every deployed policy's domain (or the policy's deadbeat
    /// control could not be computed).
    NoPolicy,
    /// The hopper fell into a hole.
    Hole,
    /// The leg or body struck the ground elsewhere than at a touchdown.
    Collision,
    /// The step limit was reached.
    StepLimit,
    /// The run's settings were refused (noise outside its limits): nothing ran.
    Setup,
}

impl Failure {
    /// The name used in JSON output.
    pub fn as_str(self) -> &'static str {
        match self {
            Failure::NoPolicy => "no_policy",
            Failure::Hole => "hole",
            Failure::Collision => "collision",
            Failure::StepLimit => "step_limit",
            Failure::Setup => "setup",
        }
    }
}

/// One simulated run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunResult {
    /// Whether the run reached the goal: an apex within the goal tolerance, or the
    /// completion of a stride of a goal policy (the plan's last policy).
    pub reached_goal: bool,
    /// Max-norm distance of the last apex to the goal, when the goal was reached
    /// (0 without disturbances; the last stride's error with them).
    pub final_error: f64,
    /// Strides taken.
    pub steps: usize,
    /// Why the run stopped, if not at the goal.
    pub failure: Option<Failure>,
    /// Where it failed `[y, z]`, if it did.
    pub failure_at: Option<[f64; 2]>,
    /// A human-readable account of the failure.
    pub failure_detail: Option<String>,
    /// True apex states `[y, z, ẏ]`, the start first.
    pub apexes: Vec<[f64; 3]>,
    /// Control of each stride (`[Δy, θ, k]` for BHop).
    pub controls: Vec<[f64; 3]>,
    /// Stable id (bits) of the policy selected at each stride.
    pub policies: Vec<u64>,
    /// The goal apex of the policy selected at each stride.
    pub goals: Vec<[f64; 3]>,
    /// `(y, ground height)` of each touchdown.
    pub footholds: Vec<[f64; 2]>,
    /// The horizontal disturbance, m/s², the controller had estimated from the
    /// strides before each stride it predicted (`SimConfig::predict`; empty
    /// without prediction or without a map to predict on).
    pub wind_estimates: Vec<f64>,
    /// Dense body path `(y, z)` for figures.
    #[serde(skip)]
    pub path: Vec<[f64; 2]>,
}
