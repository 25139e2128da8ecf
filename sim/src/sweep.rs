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

/// Which apex states to start from, all at one speed `ẏ0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Grid {
    /// A regular grid over a box in `(y, z)`, `n = (ny, nz)` points.
    Box {
        /// `y` range, m.
        y: (f64, f64),
        /// Apex height range (world), m.
        z: (f64, f64),
        /// Points along `y` and `z`.
        n: (usize, usize),
    },
    /// A regular grid of spacing `(dy, dz)` over the whole course, from the lowest
    /// virtual ground to the highest apex any template allows: the global domain.
    Global {
        /// Spacing along `y`, m.
        dy: f64,
        /// Spacing along `z`, m.
        dz: f64,
    },
}

impl Grid {
    /// The grid's points at speed `ydot`, `y`-major, and the cell size.
    pub fn points(&self, plan: &Plan, ydot: f64) -> (Vec<Apex>, (f64, f64)) {
        let lin = |a: f64, b: f64, n: usize, i: usize| {
            if n <= 1 {
                a
            } else {
                a + (b - a) * i as f64 / (n - 1) as f64
            }
        };
        let (ys, zs, cell): (Vec<f64>, Vec<f64>, (f64, f64)) = match *self {
            Grid::Box { y, z, n } => {
                let step = |(a, b): (f64, f64), n: usize| {
                    if n <= 1 {
                        0.05
                    } else {
                        (b - a) / (n - 1) as f64
                    }
                };
                (
                    (0..n.0).map(|i| lin(y.0, y.1, n.0, i)).collect(),
                    (0..n.1).map(|j| lin(z.0, z.1, n.1, j)).collect(),
                    (step(y, n.0), step(z, n.1)),
                )
            }
            Grid::Global { dy, dz } => {
                let (y0, y1) = plan.terrain.span();
                let hs = plan.terrain.regions().iter().map(|r| r.height);
                let (hmin, hmax) = hs.fold((f64::MAX, f64::MIN), |(a, b), h| (a.min(h), b.max(h)));
                let rho0 = plan.config.params.rho0;
                let zmax_rel = plan
                    .regions
                    .iter()
                    .map(|r| r.domain_box.z.hi - rho0)
                    .fold(0.0, f64::max);
                let (z0, z1) = (hmin + rho0, hmax + rho0 + zmax_rel);
                let ny = ((y1 - y0) / dy).floor() as usize + 1;
                let nz = ((z1 - z0) / dz).floor() as usize + 1;
                (
                    (0..ny).map(|i| y0 + dy * i as f64).collect(),
                    (0..nz).map(|j| z0 + dz * j as f64).collect(),
                    (dy, dz),
                )
            }
        };
        let mut out = Vec::with_capacity(ys.len() * zs.len());
        for &y in &ys {
            for &z in &zs {
                out.push(Apex::new(y, z, ydot));
            }
        }
        (out, cell)
    }
}

/// What a sweep was, for checking that parts belong together.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepSpec {
    /// Terrain name or path.
    pub terrain: String,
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
    /// Grid points inside the noiseless deployment's domain: the sweep's starts.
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

/// Why shards cannot be merged.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum MergeError {
    /// No parts given.
    #[error("nothing to merge")]
    Empty,
    /// Parts of different sweeps.
    #[error("part {part} is from a different sweep (terrain, goal, model, grid, noise, seed, limits or planning and control options differ)")]
    Mismatch {
        /// Index of the offending part.
        part: usize,
    },
    /// Two parts ran the same start.
    #[error("start {index} appears in more than one part")]
    Duplicate {
        /// The start's index.
        index: usize,
    },
    /// Some starts are in no part.
    #[error(
        "{missing} of {total} starts are in no part (first missing: {first}); is a shard missing?"
    )]
    Incomplete {
        /// How many are missing.
        missing: usize,
        /// How many there should be.
        total: usize,
        /// The first missing index.
        first: usize,
    },
}

/// The starts of a grid that lie in the (noiseless) deployment's domain.
pub fn initial_conditions(ideal: &Plan, grid: &Grid, ydot0: f64) -> (Vec<Apex>, usize, (f64, f64)) {
    let ctl = StrideController::new(ideal);
    let (pts, cell) = grid.points(ideal, ydot0);
    let n = pts.len();
    (
        pts.into_iter()
            .filter(|z| ctl.select(*z).is_some())
            .collect(),
        n,
        cell,
    )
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
) -> SweepReport {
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
) -> SweepReport {
    let (starts, grid_points, cell) = initial_conditions(ideal, &spec.grid, spec.ydot0);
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
    summarize(spec, shard, grid_points, cell, starts.len(), outcomes)
}

fn summarize(
    spec: SweepSpec,
    shard: Option<(usize, usize)>,
    grid_points: usize,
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

/// Combines the shards of one sweep into the report a single run gives.
pub fn merge(parts: Vec<SweepReport>) -> Result<SweepReport, MergeError> {
    let first = parts.first().ok_or(MergeError::Empty)?.clone();
    let mut all = Vec::new();
    for (i, p) in parts.into_iter().enumerate() {
        if p.spec != first.spec
            || p.initial_conditions != first.initial_conditions
            || p.grid_points != first.grid_points
        {
            return Err(MergeError::Mismatch { part: i });
        }
        all.extend(p.outcomes);
    }
    all.sort_by_key(|o| o.index);
    for w in all.windows(2) {
        if w[0].index == w[1].index {
            return Err(MergeError::Duplicate { index: w[0].index });
        }
    }
    let total = first.initial_conditions;
    if all.len() != total {
        let have: std::collections::BTreeSet<usize> = all.iter().map(|o| o.index).collect();
        let first_missing = (0..total).find(|i| !have.contains(i)).unwrap_or(total);
        return Err(MergeError::Incomplete {
            missing: total.saturating_sub(all.len()),
            total,
            first: first_missing,
        });
    }
    Ok(summarize(
        first.spec,
        None,
        first.grid_points,
        first.cell,
        total,
        all,
    ))
}
