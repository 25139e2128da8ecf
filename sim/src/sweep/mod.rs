//! Domain-of-attraction sweeps (Figs. 16, 17, 20): every start of a grid that lies
//! in the noiseless deployment's domain is run, in parallel, with a seeded random
//! stream per start, so a sweep gives the same result for the same seed whatever the
//! threads, the order, or the sharding. `--shard K/N` runs the starts whose index is
//! `K mod N`; [`merge`] puts the parts back together.

use crate::noise::{run_rng, Noise};
use crate::outcome::Failure;
use crate::runner::{run_with, Hopper, Policies, Setup, StaticPolicies, World};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use stride_core::control::StrideController;
use stride_core::model::Apex;
use stride_core::plan::Plan;
use thiserror::Error;

mod grid;
mod merge;

pub use grid::{Grid, GridError, MAX_GRID_POINTS};
pub use merge::{merge, MergeError};

/// Why a sweep cannot run.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SweepError {
    /// The start grid is malformed or too large.
    #[error(transparent)]
    Grid(#[from] GridError),
    /// A shard `K/N` without `0 ≤ K < N`.
    #[error("shard {k}/{n} needs 0 <= K < N")]
    Shard {
        /// `K`.
        k: usize,
        /// `N`.
        n: usize,
    },
}

/// What a sweep was, for checking that parts belong together.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSpec {
    /// Terrain name or path.
    pub terrain: String,
    /// The terrain's content, hashed ([`terrain_digest`]): the same path may hold
    /// another file by the time another shard runs (empty in parts written before
    /// it existed, which then do not merge with newer ones).
    #[serde(default)]
    pub terrain_digest: String,
    /// Goal apex.
    pub goal: [f64; 3],
    /// Model name.
    pub model: String,
    /// Speed of every start, m/s.
    pub ydot0: f64,
    /// The grid.
    pub grid: Grid,
    /// Disturbances.
    pub noise: Noise,
    /// Seed.
    pub seed: u64,
    /// Most strides per run.
    pub max_steps: usize,
    /// Goal tolerance.
    pub goal_tolerance: f64,
    /// The online planner's sensor range, m, when the runs plan online (`None`:
    /// the static plan).
    #[serde(default)]
    pub online_range: Option<f64>,
    /// The planning and control options that change outcomes (absent in parts
    /// written before it existed, which then do not merge with newer ones).
    #[serde(default)]
    pub options: SweepOptions,
}

/// The planning and control options of a sweep that change its outcomes.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SweepOptions {
    /// Fig. 7's `pickbest`, with its weight for `blend`.
    pub pick_best: String,
    /// The robust order's disturbance bound `[δy, δz, δẏ]`.
    pub disturbance: [f64; 3],
    /// Half-width of the goal policies' success box.
    pub goal_box: f64,
    /// Smallest goal margin of an instantiated pair.
    pub min_goal_margin: f64,
    /// Body radius of the collision checks, m.
    pub body_radius: f64,
    /// Whether the planner prunes with collision checks.
    pub collision_pruning: bool,
    /// The controller's recovery radius.
    pub recovery: f64,
    /// The disturbance compensation gain.
    pub compensation: f64,
    /// The online planner's frontier (`viable`, `optimistic`); empty for the static
    /// plan, and in parts written before it existed.
    #[serde(default)]
    pub frontier: String,
    /// The SLIP model's shift limits (35) `[M, C_a, C_b, w0]`; `None` for BHop.
    #[serde(default)]
    pub slip_limits: Option<[f64; 4]>,
    /// The online sensor's reach behind the apex, m; `None` for the static plan.
    #[serde(default)]
    pub sensor_behind: Option<f64>,
    /// The online planner's retirement distance, m; `None` for the static plan.
    #[serde(default)]
    pub keep_behind: Option<f64>,
    /// Whether the controller predicted each stride on the planner's map
    /// (`--no-predict` turns it off); `false` in parts written before it existed,
    /// whose controllers did not.
    #[serde(default)]
    pub predict: bool,
    /// Whether the controller used the ground height felt at touchdown
    /// (`--no-feel-ground` turns it off); `false` in parts written before it
    /// existed.
    #[serde(default)]
    pub feel_ground: bool,
    /// The plan's wind bound, m/s², that chose the starts
    /// ([`stride_core::plan::PlanConfig::wind_bound`]); 0 in parts written before
    /// it existed, whose starts were every point of a deployed domain.
    #[serde(default)]
    pub wind_bound: f64,
}

/// A digest of `terrain`'s ground (FNV-1a over its regions' bits, hex): equal for
/// the same regions on every machine, whatever the name or description.
pub fn terrain_digest(terrain: &stride_core::terrain::Terrain) -> String {
    let h = terrain
        .regions()
        .iter()
        .flat_map(|r| [r.from, r.to, r.height])
        .flat_map(|x| x.to_bits().to_le_bytes())
        .fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
        });
    format!("{h:016x}")
}

/// The outcome at one start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StartOutcome {
    /// Index among the sweep's initial conditions.
    pub index: usize,
    /// The start apex `[y, z, ẏ]`.
    pub start: [f64; 3],
    /// Whether the run reached the goal.
    pub reached: bool,
    /// Strides taken.
    pub steps: usize,
    /// Failure, if any.
    pub failure: Option<Failure>,
    /// Distance of the last apex to the goal, if reached (max-norm over `[y, z, ẏ]`).
    pub final_error: Option<f64>,
}

/// A sweep's result (or one shard of it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepReport {
    /// What was swept.
    pub spec: SweepSpec,
    /// `(K, N)` if this is the K-th of N shards.
    pub shard: Option<(usize, usize)>,
    /// Points of the grid.
    pub grid_points: usize,
    /// Grid cell size `(dy, dz)`, m.
    pub cell: (f64, f64),
    /// Grid points inside the noiseless deployment's domain, robust or not.
    #[serde(default)]
    pub domain_points: usize,
    /// Of those, the points in its robust domain
    /// ([`stride_core::plan::Plan::descent_is_robust`]): the sweep's starts.
    pub initial_conditions: usize,
    /// Starts run in this report (all of them unless sharded).
    pub runs: usize,
    /// Runs that reached the goal.
    pub reached: usize,
    /// `reached / runs`.
    pub success_rate: f64,
    /// Failures by kind.
    pub failures: BTreeMap<Failure, usize>,
    /// Mean strides to the goal over the runs that reached it.
    pub mean_steps: f64,
    /// Largest distance of a final apex to the goal among the runs that reached it.
    pub max_final_error: f64,
    /// Per-start outcomes, by index.
    pub outcomes: Vec<StartOutcome>,
}

/// The starts of a grid in a deployment's domain.
#[derive(Debug, Clone, PartialEq)]
pub struct Starts {
    /// The grid points in the domain, in grid order.
    pub starts: Vec<Apex>,
    /// Points of the whole grid.
    pub grid_points: usize,
    /// Grid points in a deployed domain, robust or not.
    pub domain_points: usize,
    /// The grid's cell `(dy, dz)`, m.
    pub cell: (f64, f64),
}

/// The starts of a grid in the (noiseless) deployment's robust domain: in a
/// deployed domain, with a first descent that a push within the plan's wind bound
/// keeps on its flat stretch ([`Plan::descent_is_robust`]).
pub fn initial_conditions(ideal: &Plan, grid: &Grid, ydot0: f64) -> Result<Starts, GridError> {
    let ctl = StrideController::new(ideal);
    let (pts, cell) = grid.points(ideal, ydot0)?;
    let grid_points = pts.len();
    let in_domain: Vec<Apex> = pts
        .into_iter()
        .filter(|z| ctl.select(*z).is_some())
        .collect();
    let domain_points = in_domain.len();
    Ok(Starts {
        starts: in_domain
            .into_iter()
            .filter(|z| ideal.descent_is_robust(*z))
            .collect(),
        grid_points,
        domain_points,
        cell,
    })
}

/// Runs a sweep: the starts of `grid` in `ideal`'s domain, each with the `setup`
/// (whose plan may be built on a noisy map). `shard = Some((k, n))` runs only the
/// starts with index `≡ k (mod n)`. Shows a progress bar on stderr if `progress`.
pub fn sweep(
    model: &(dyn Hopper + Sync),
    ideal: &Plan,
    setup: &Setup,
    spec: SweepSpec,
    shard: Option<(usize, usize)>,
    progress: bool,
) -> Result<SweepReport, SweepError> {
    let plan = setup.plan;
    sweep_with(model, ideal, &setup.world(), spec, shard, progress, &|| {
        Box::new(StaticPolicies(plan))
    })
}

/// [`sweep`] with the policies of every run from `policies` (a fresh online
/// planner per start, say).
pub fn sweep_with<'p>(
    model: &(dyn Hopper + Sync),
    ideal: &Plan,
    world: &World,
    spec: SweepSpec,
    shard: Option<(usize, usize)>,
    progress: bool,
    policies: &(dyn Fn() -> Box<dyn Policies + 'p> + Sync),
) -> Result<SweepReport, SweepError> {
    if let Some((k, n)) = shard.filter(|(k, n)| k >= n) {
        return Err(SweepError::Shard { k, n });
    }
    let Starts {
        starts,
        grid_points,
        domain_points,
        cell,
    } = initial_conditions(ideal, &spec.grid, spec.ydot0)?;
    let mine: Vec<(usize, Apex)> = starts
        .iter()
        .copied()
        .enumerate()
        .filter(|(i, _)| shard.is_none_or(|(k, n)| i % n == k))
        .collect();
    let bar = if progress {
        ProgressBar::new(mine.len() as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} sweep [{bar:40}] {pos}/{len} starts, {elapsed} elapsed, eta {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut world = *world;
    world.config.path_samples = 0;
    let seed = spec.seed;
    let outcomes: Vec<StartOutcome> = mine
        .par_iter()
        .map(|&(index, start)| {
            let mut rng = run_rng(seed, index as u64);
            let mut p = policies();
            let r = run_with(model, p.as_mut(), &world, start, &mut rng);
            bar.inc(1);
            StartOutcome {
                index,
                start: start.to_array(),
                reached: r.reached_goal,
                steps: r.steps,
                failure: r.failure,
                final_error: r.reached_goal.then_some(r.final_error),
            }
        })
        .collect();
    bar.finish_and_clear();
    Ok(summarize(
        spec,
        shard,
        (grid_points, domain_points),
        cell,
        starts.len(),
        outcomes,
    ))
}

fn summarize(
    spec: SweepSpec,
    shard: Option<(usize, usize)>,
    (grid_points, domain_points): (usize, usize),
    cell: (f64, f64),
    initial_conditions: usize,
    mut outcomes: Vec<StartOutcome>,
) -> SweepReport {
    outcomes.sort_by_key(|o| o.index);
    let reached = outcomes.iter().filter(|o| o.reached).count();
    let mut failures = BTreeMap::new();
    for f in outcomes.iter().filter_map(|o| o.failure) {
        *failures.entry(f).or_insert(0) += 1;
    }
    let steps: usize = outcomes.iter().filter(|o| o.reached).map(|o| o.steps).sum();
    let runs = outcomes.len();
    SweepReport {
        spec,
        shard,
        grid_points,
        domain_points,
        cell,
        initial_conditions,
        runs,
        reached,
        success_rate: if runs > 0 {
            reached as f64 / runs as f64
        } else {
            0.0
        },
        failures,
        mean_steps: if reached > 0 {
            steps as f64 / reached as f64
        } else {
            0.0
        },
        max_final_error: outcomes
            .iter()
            .filter_map(|o| o.final_error)
            .fold(0.0, f64::max),
        outcomes,
    }
}
