//! `stride.run`: one closed-loop run, as `stride run`.

use crate::arrays;
use crate::errors::OrInvalid;
use crate::options::{self, ExperimentKw, OnlineKw, RunKw};
use crate::setup::{prepare, Prepared, Subject};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use stride_core::model::Apex;
use stride_sim::experiment::{run_online, OnlineOptions, RunOptions};
use stride_sim::noise::run_rng;
use stride_sim::outcome::RunResult;
use stride_sim::runner::{run as run_static, Setup};

/// The outcome of one run (`stride run --json`'s fields).
#[pyclass(module = "stride", name = "RunResult", frozen)]
pub struct PyRunResult {
    result: RunResult,
    goal: [f64; 3],
    /// Online runs: per planner update, (sensed metres, seconds, live policies).
    updates: Option<Vec<[f64; 3]>>,
    planner_error: Option<String>,
}

#[pymethods]
impl PyRunResult {
    /// Whether the run reached the goal.
    #[getter]
    fn reached_goal(&self) -> bool {
        self.result.reached_goal
    }

    /// Why it stopped short: "no_policy", "hole", "collision", "step_limit",
    /// "setup", or None.
    #[getter]
    fn failure(&self) -> Option<&'static str> {
        self.result.failure.map(|f| f.as_str())
    }

    /// A human-readable account of the failure, or None.
    #[getter]
    fn failure_detail(&self) -> Option<String> {
        self.result.failure_detail.clone()
    }

    /// Where it failed `(y, z)`, or None.
    #[getter]
    fn failure_at(&self) -> Option<(f64, f64)> {
        self.result.failure_at.map(|[y, z]| (y, z))
    }

    /// Strides taken.
    #[getter]
    fn steps(&self) -> usize {
        self.result.steps
    }

    /// Max-norm distance of the last apex to the goal when reached, else None.
    #[getter]
    fn final_error(&self) -> Option<f64> {
        self.result.reached_goal.then_some(self.result.final_error)
    }

    /// The goal apex `(y, z, ydot)`.
    #[getter]
    fn goal(&self) -> (f64, f64, f64) {
        (self.goal[0], self.goal[1], self.goal[2])
    }

    /// True apex states, `(steps + 1, 3)` float64 `[y, z, ydot]`, the start first.
    #[getter]
    fn apexes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arrays::rows(py, &self.result.apexes)
    }

    /// The control of each stride, `(steps, 3)` (BHop `[dy, theta, k]`, SLIP
    /// `[theta_td, k_c, k_d]`).
    #[getter]
    fn controls<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arrays::rows(py, &self.result.controls)
    }

    /// The goal apex of the policy selected at each stride, `(steps, 3)`.
    #[getter]
    fn goals<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arrays::rows(py, &self.result.goals)
    }

    /// The id of the policy selected at each stride, uint64.
    #[getter]
    fn policies<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        arrays::column(py, self.result.policies.clone())
    }

    /// `(y, ground height)` of each touchdown, `(n, 2)`.
    #[getter]
    fn footholds<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arrays::rows(py, &self.result.footholds)
    }

    /// The horizontal disturbance, m/s², the controller had learnt before each
    /// stride it predicted (`predict=True`), float64; empty without prediction.
    #[getter]
    fn wind_estimates<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arrays::column(py, self.result.wind_estimates.clone())
    }

    /// The body's path `(y, z)`, sampled along every flight, `(n, 2)`.
    #[getter]
    fn path<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arrays::rows(py, &self.result.path)
    }

    /// Online runs: one row per planner update, `[sensed metres, seconds, live
    /// policies]`, `(n, 3)`; None for a static run.
    #[getter]
    fn updates<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray2<f64>>> {
        self.updates.as_ref().map(|u| arrays::rows(py, u))
    }

    /// Online runs: the first planner error, if any (the run went on with the
    /// last list).
    #[getter]
    fn planner_error(&self) -> Option<String> {
        self.planner_error.clone()
    }

    fn __repr__(&self) -> String {
        match self.result.failure {
            None => format!(
                "RunResult(reached the goal in {} strides)",
                self.result.steps
            ),
            Some(f) => format!(
                "RunResult(failed after {} strides: {})",
                self.result.steps,
                f.as_str()
            ),
        }
    }
}

/// Runs the hopper from `start` under the stride controller, as `stride run`
/// with the same options (the same result for the same arguments). Releases the
/// GIL while it runs.
///
/// Args:
///     plan_or_terrain: a `Plan` (its terrain, goal and planning options), or a
///         `Terrain`, built-in name or file path (planned with `Plan`'s defaults).
///     start: the true start apex `(y, z, ydot)`, world (m, m, m/s).
///     goal: with a terrain: the goal apex (default: `Terrain.default_goal()`).
///     model: "bhop" (the ball-hopper, Section IV-B) or "slip" (Section IV-A, on
///         BHop plans adjusted as in Section VII-A; a Plan is then re-planned).
///     planner: "static" (plan the whole terrain first, the paper) or "online"
///         (plan as a limited-range sensor reveals the terrain).
///     range: online: how far ahead of the apex the sensor sees, m, in (0, 100].
///     sensor_behind: online: how far behind the apex the sensor sees, m.
///     keep_behind: online: policies further behind the robot are retired, m.
///     frontier: online: "viable" (only policies from which the robot can go on
///         hopping on sensed ground stand in for an unsensed goal) or "optimistic".
///     wall_unsensed: online, viable frontier: also a wall over unsensed ground.
///     online_order: online: "robust" (robust cost first) or "strides".
///     wind: constant horizontal acceleration in flight, m/s² (the paper: -0.2).
///     sensor_noise: `(P, V)`: uniform apex sensor noise ±P m on y and z, ±V m/s
///         on ydot (the paper: (0.05, 0.05)); None for none.
///     ground_noise: each region's height as the planner sees it is off by up to
///         ±this, m (the paper: 0.15).
///     slip_limits: SLIP only: the shift limits (35) `(M, C_a, C_b, w0)`.
///     seed: seed of every random draw.
///     stream: the run's random stream: a sweep's start index replays that run.
///     max_steps: most strides, 1..=100000.
///     recovery: steer an apex outside every domain by less than this with the
///         nearest domain's policy; 0 is the paper's controller.
///     compensation: disturbance compensation gain in [0, 1]; 0 is off.
///     goal_tolerance: max-norm distance to the goal that counts as reaching it.
///     predict: fly each stride over the planner's map before taking it and skip
///         policies whose stride would collide or leave every domain (the CLI's
///         default); False is Fig. 8's choice as it is (`--no-predict`).
///     feel_ground: control each stride with the ground height felt where the
///         foot has touched that platform before (the default); False is the
///         map's height (`--no-feel-ground`).
///
/// Returns:
///     RunResult: `reached_goal`, `failure`, `steps`, `apexes` and `controls` as
///     `(n, 3)` float64 arrays, and more.
///
/// Raises:
///     InvalidInput (a ValueError): an argument out of range or unknown, a goal
///         no stride can end at; the message is the Rust error's.
#[pyfunction]
#[pyo3(
    text_signature = "(plan_or_terrain='rough-10m', start=(0.3, 1.5, 0.5), *, goal=None, \
    model='bhop', planner='static', range=3.0, sensor_behind=0.5, keep_behind=1.0, \
    frontier='viable', wall_unsensed=False, online_order='robust', wind=0.0, sensor_noise=None, \
    ground_noise=0.0, slip_limits=None, seed=1, stream=0, max_steps=200, recovery=0.1, \
    compensation=0.0, goal_tolerance=0.05, predict=True, feel_ground=True)"
)]
#[pyo3(signature = (
    plan_or_terrain = None, start = [0.3, 1.5, 0.5], *, goal = None, model = "bhop",
    planner = "static", range = 3.0, sensor_behind = 0.5, keep_behind = 1.0,
    frontier = "viable", wall_unsensed = false, online_order = "robust", wind = 0.0,
    sensor_noise = None, ground_noise = 0.0, slip_limits = None, seed = 1, stream = 0,
    max_steps = 200, recovery = 0.1, compensation = 0.0, goal_tolerance = 0.05,
    predict = true, feel_ground = true
))]
#[allow(clippy::too_many_arguments)]
pub fn run(
    py: Python<'_>,
    plan_or_terrain: Option<Subject<'_>>,
    start: [f64; 3],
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
    stream: u64,
    max_steps: usize,
    recovery: f64,
    compensation: f64,
    goal_tolerance: f64,
    predict: bool,
    feel_ground: bool,
) -> PyResult<PyRunResult> {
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
    let start = options::apex("start", start)?;
    let subject = plan_or_terrain.unwrap_or_else(crate::setup::default_subject);
    let e = prepare(py, &subject, goal, &x.run, 16, x.online.is_none())?;
    match &x.online {
        Some(online_opts) => online_run(py, online_opts, &x.run, &e, start, (seed, stream)),
        None => static_run(py, &e, start, (seed, stream)),
    }
}

/// An online run (`planner="online"`) of the prepared experiment `e` on the
/// random stream `stream` of `seed`, the planner's updates kept for
/// `RunResult.updates`.
fn online_run(
    py: Python<'_>,
    online_opts: &OnlineOptions,
    run_opts: &RunOptions,
    e: &Prepared,
    start: Apex,
    (seed, stream): (u64, u64),
) -> PyResult<PyRunResult> {
    let mut rng = run_rng(seed, stream);
    let (result, pol) = py
        .detach(|| {
            run_online(
                online_opts,
                &e.options,
                run_opts,
                &e.base,
                e.goal,
                start,
                &mut rng,
            )
        })
        .or_invalid()?;
    let updates = pol
        .updates
        .iter()
        .map(|u| [u.sensed_metres, u.seconds, u.policies as f64])
        .collect();
    Ok(PyRunResult {
        result,
        goal: e.goal.to_array(),
        updates: Some(updates),
        planner_error: pol.error.as_ref().map(|e| e.to_string()),
    })
}

/// A static run (`planner="static"`) on the prepared experiment's plan, on the
/// random stream `stream` of `seed`.
fn static_run(
    py: Python<'_>,
    e: &Prepared,
    start: Apex,
    (seed, stream): (u64, u64),
) -> PyResult<PyRunResult> {
    let mut rng = run_rng(seed, stream);
    let Some(plan) = e.plan.as_deref() else {
        return Err(crate::errors::invalid(
            "internal: the run's plan was not built",
        ));
    };
    let b = &e.base;
    let setup = Setup {
        plan,
        terrain: &b.truth,
        geometry: &b.geometry,
        noise: b.noise,
        config: b.config,
    };
    let result = py.detach(|| run_static(b.model.as_ref(), &setup, start, &mut rng));
    Ok(PyRunResult {
        result,
        goal: plan.goal.to_array(),
        updates: None,
        planner_error: None,
    })
}
