//! `stride.sweep`: a domain-of-attraction sweep (Figs. 16, 17, 20), as
//! `stride sweep`, on rayon's global pool with the GIL released.

use crate::arrays;
use crate::errors::{invalid, OrInvalid};
use crate::options::{self, ExperimentKw, ExperimentOptions, OnlineKw, RunKw};
use crate::setup::{prepare, Prepared, Subject};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use stride_core::plan::Plan;
use stride_sim::experiment::{sweep_experiment, sweep_options};
use stride_sim::outcome::Failure;
use stride_sim::sweep::{terrain_digest, Grid, SweepReport, SweepSpec};

/// Failure codes of `SweepResult.failure`: `FAILURE_NAMES[code]` (0: none).
const FAILURES: [Failure; 5] = [
    Failure::NoPolicy,
    Failure::Hole,
    Failure::Collision,
    Failure::StepLimit,
    Failure::Setup,
];

/// `(None, "no_policy", "hole", "collision", "step_limit", "setup")`.
pub fn failure_names(py: Python<'_>) -> PyResult<Bound<'_, PyTuple>> {
    let names = std::iter::once(None).chain(FAILURES.iter().map(|f| Some(f.as_str())));
    PyTuple::new(py, names.collect::<Vec<_>>())
}

fn failure_code(f: Option<Failure>) -> u8 {
    f.and_then(|f| FAILURES.iter().position(|g| *g == f))
        .map_or(0, |i| i as u8 + 1)
}

/// A sweep's outcome: one row per start run (`stride sweep --json`'s `outcomes`)
/// and its summary.
#[pyclass(module = "stride", name = "SweepResult", frozen)]
pub struct PySweepResult {
    report: SweepReport,
    seconds: f64,
}

#[pymethods]
impl PySweepResult {
    /// The start apexes run, `(runs, 3)` float64 `[y, z, ydot]`.
    #[getter]
    fn starts<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let s: Vec<[f64; 3]> = self.report.outcomes.iter().map(|o| o.start).collect();
        arrays::rows(py, &s)
    }

    /// Each start's index among the sweep's initial conditions (`stream` of
    /// `stride.run` replays it), int64.
    #[getter]
    fn index<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        arrays::column(
            py,
            self.report
                .outcomes
                .iter()
                .map(|o| o.index as i64)
                .collect(),
        )
    }

    /// Whether each run reached the goal, bool `(runs,)`.
    #[getter]
    fn reached<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        arrays::column(py, self.report.outcomes.iter().map(|o| o.reached).collect())
    }

    /// Strides of each run, int64 `(runs,)`.
    #[getter]
    fn steps<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i64>> {
        arrays::column(
            py,
            self.report
                .outcomes
                .iter()
                .map(|o| o.steps as i64)
                .collect(),
        )
    }

    /// Failure code of each run, uint8 `(runs,)`: `stride.FAILURE_NAMES[code]`
    /// (0 none, 1 no_policy, 2 hole, 3 collision, 4 step_limit, 5 setup).
    #[getter]
    fn failure<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u8>> {
        arrays::column(
            py,
            self.report
                .outcomes
                .iter()
                .map(|o| failure_code(o.failure))
                .collect(),
        )
    }

    /// Distance of each run's last apex to the goal if reached, else NaN.
    #[getter]
    fn final_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v = self
            .report
            .outcomes
            .iter()
            .map(|o| o.final_error.unwrap_or(f64::NAN));
        arrays::column(py, v.collect())
    }

    /// Reached runs / runs.
    #[getter]
    fn success_rate(&self) -> f64 {
        self.report.success_rate
    }

    /// Runs in this result (all starts unless sharded).
    #[getter]
    fn runs(&self) -> usize {
        self.report.runs
    }

    /// Points of the grid.
    #[getter]
    fn grid_points(&self) -> usize {
        self.report.grid_points
    }

    /// Grid points in the noiseless deployment's robust domain: the sweep's starts.
    #[getter]
    fn initial_conditions(&self) -> usize {
        self.report.initial_conditions
    }

    /// Grid points in the noiseless deployment's domain, robust or not.
    #[getter]
    fn domain_points(&self) -> usize {
        self.report.domain_points
    }

    /// Mean strides over the runs that reached the goal.
    #[getter]
    fn mean_steps(&self) -> f64 {
        self.report.mean_steps
    }

    /// The grid's cell `(dy, dz)`, m.
    #[getter]
    fn cell(&self) -> (f64, f64) {
        self.report.cell
    }

    /// `(k, n)` if this is the k-th of n shards, else None.
    #[getter]
    fn shard(&self) -> Option<(usize, usize)> {
        self.report.shard
    }

    /// Failures by name, as a dict.
    #[getter]
    fn failures<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (f, n) in &self.report.failures {
            d.set_item(f.as_str(), n)?;
        }
        Ok(d)
    }

    /// Wall time of the sweep (planning included), s.
    #[getter]
    fn seconds(&self) -> f64 {
        self.seconds
    }

    /// The report as `stride sweep --json` prints it (without `seconds`): a shard's
    /// JSON merges with the CLI's (`stride merge`).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.report).or_invalid()
    }

    fn __repr__(&self) -> String {
        let r = &self.report;
        format!(
            "SweepResult({} of {} runs reached the goal, {:.2} %)",
            r.reached,
            r.runs,
            100.0 * r.success_rate
        )
    }
}

/// The grid: the whole course at `spacing`, or the `y`, `z`, `n` box.
fn grid(
    spacing: (f64, f64),
    y: Option<(f64, f64)>,
    z: Option<(f64, f64)>,
    n: Option<(usize, usize)>,
) -> PyResult<Grid> {
    let range = |what: &str, (a, b): (f64, f64)| -> PyResult<(f64, f64)> {
        let a = options::coordinate(what, a)?;
        let b = options::coordinate(what, b)?;
        if a > b {
            return Err(invalid(format!("{what} = ({a}, {b}): expected lo <= hi")));
        }
        Ok((a, b))
    };
    match (y, z, n) {
        (None, None, None) => {
            let (dy, dz) = spacing;
            for (what, v) in [("spacing dy", dy), ("spacing dz", dz)] {
                options::within(what, v, 0.005, f64::MAX)?;
            }
            Ok(Grid::Global { dy, dz })
        }
        (Some(y), Some(z), Some((ny, nz))) => {
            if !(1..=2000).contains(&ny) || !(1..=2000).contains(&nz) {
                return Err(invalid(format!(
                    "n = ({ny}, {nz}): expected 1..=2000 points each"
                )));
            }
            Ok(Grid::Box {
                y: range("y", y)?,
                z: range("z", z)?,
                n: (ny, nz),
            })
        }
        _ => Err(invalid(
            "a box grid needs all of y, z and n (or none, for the whole course)",
        )),
    }
}

/// Runs every start of a grid that lies in the deployed domain, as `stride sweep`
/// with the same options (the same outcomes for the same arguments and seed):
/// in parallel on rayon's global pool, with the GIL released.
///
/// Args:
///     plan_or_terrain, goal, model, planner, range, sensor_behind, keep_behind,
///     frontier, wall_unsensed, online_order, wind, sensor_noise, ground_noise,
///     slip_limits, seed, max_steps, recovery, compensation, goal_tolerance, predict,
///     feel_ground:
///         as `stride.run` (each start runs with the seed's stream of its index).
///     ydot0: the horizontal speed of every start, m/s.
///     spacing: `(dy, dz)` of the grid over the whole course (the global
///         domain), m, each at least 0.005.
///     y, z: instead, a box: ranges `(lo, hi)` of start positions and apex heights
///         (world), m; with `n = (ny, nz)` grid points (1..=2000 each).
///     shard: `(k, n)`: run only the starts whose index is k mod n (0 <= k < n);
///         `to_json()` of the parts merges with `stride merge`.
///     progress: show a progress bar on stderr.
///
/// Returns:
///     SweepResult: `starts (n, 3)`, `reached (n,)`, `steps (n,)`, `failure`
///     codes, `success_rate`, and the summary of `stride sweep --json`.
///
/// Raises:
///     InvalidInput (a ValueError): an argument out of range or unknown, a grid
///         too large; the message is the Rust error's.
#[pyfunction]
#[pyo3(
    text_signature = "(plan_or_terrain='rough-10m', *, goal=None, model='bhop', \
    planner='static', range=3.0, sensor_behind=0.5, keep_behind=1.0, frontier='viable', \
    wall_unsensed=False, online_order='robust', wind=0.0, sensor_noise=None, ground_noise=0.0, \
    slip_limits=None, seed=1, max_steps=200, recovery=0.1, compensation=0.0, \
    goal_tolerance=0.05, predict=True, feel_ground=True, ydot0=0.5, spacing=(0.05, 0.05), y=None, z=None, n=None, shard=None, \
    progress=False)"
)]
#[pyo3(signature = (
    plan_or_terrain = None, *, goal = None, model = "bhop", planner = "static",
    range = 3.0, sensor_behind = 0.5, keep_behind = 1.0, frontier = "viable",
    wall_unsensed = false, online_order = "robust", wind = 0.0, sensor_noise = None,
    ground_noise = 0.0, slip_limits = None, seed = 1, max_steps = 200, recovery = 0.1,
    compensation = 0.0, goal_tolerance = 0.05, predict = true, feel_ground = true, ydot0 = 0.5, spacing = (0.05, 0.05),
    y = None, z = None, n = None, shard = None, progress = false
))]
#[allow(clippy::too_many_arguments)]
pub fn sweep(
    py: Python<'_>,
    plan_or_terrain: Option<Subject<'_>>,
    goal: Option<[f64; 3]>,
    model: &str,
    planner: &str,
    range: f64,
    sensor_behind: f64,
    keep_behind: f64,
    frontier: &str,
    wall_unsensed: bool,
    online_order: &str,
    wind: f64,
    sensor_noise: Option<(f64, f64)>,
    ground_noise: f64,
    slip_limits: Option<[f64; 4]>,
    seed: u64,
    max_steps: usize,
    recovery: f64,
    compensation: f64,
    goal_tolerance: f64,
    predict: bool,
    feel_ground: bool,
    ydot0: f64,
    spacing: (f64, f64),
    y: Option<(f64, f64)>,
    z: Option<(f64, f64)>,
    n: Option<(usize, usize)>,
    shard: Option<(usize, usize)>,
    progress: bool,
) -> PyResult<PySweepResult> {
    let t0 = std::time::Instant::now();
    let x = ExperimentKw {
        run: RunKw {
            model,
            wind,
            sensor_noise,
            ground_noise,
            slip_limits,
            seed,
            max_steps,
            recovery,
            compensation,
            goal_tolerance,
            predict,
            feel_ground,
        },
        planner,
        online: OnlineKw {
            range,
            sensor_behind,
            keep_behind,
            frontier,
            wall_unsensed,
            online_order,
        },
    }
    .options()?;
    let grid = grid(spacing, y, z, n)?;
    let ydot0 = options::coordinate("ydot0", ydot0)?;
    if let Some((k, n)) = shard.filter(|(k, n)| k >= n) {
        return Err(invalid(format!("shard = ({k}, {n}): needs 0 <= k < n")));
    }
    let subject = plan_or_terrain.unwrap_or_else(crate::setup::default_subject);
    let e = prepare(py, &subject, goal, &x.run, 0, true)?;
    let (ideal, plan) = match (&e.ideal, &e.plan) {
        (Some(i), Some(p)) => (i.as_ref(), p.as_ref()),
        _ => return Err(invalid("internal: the sweep's plans were not built")),
    };
    let spec = sweep_spec(&e, plan, &x, grid, ydot0, seed);
    let with = x.online.as_ref().map(|o| (o, &e.options));
    let report = py
        .detach(|| sweep_experiment(ideal, plan, &e.base, spec, shard, progress, with))
        .or_invalid()?;
    Ok(PySweepResult {
        report,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

/// What the sweep's report records of its set-up (`stride sweep --json`'s
/// fields): the experiment `e` with its `plan`, the options `x`, the grid, the
/// start speed `ydot0` and the seed.
fn sweep_spec(
    e: &Prepared,
    plan: &Plan,
    x: &ExperimentOptions,
    grid: Grid,
    ydot0: f64,
    seed: u64,
) -> SweepSpec {
    let online = x.online.as_ref();
    SweepSpec {
        terrain: e.label.clone(),
        terrain_digest: terrain_digest(&e.base.truth),
        goal: plan.goal.to_array(),
        model: x.run.model.name().to_string(),
        ydot0,
        grid,
        noise: e.base.noise,
        seed,
        max_steps: e.base.config.max_steps,
        goal_tolerance: e.base.config.goal_tolerance,
        online_range: online.map(|o| o.range),
        options: sweep_options(&e.options, &x.run, online, &e.base),
    }
}
