//! `stride.OnlinePlanner`: the incremental planner in-process, for a mapping
//! pipeline that streams terrain patches into it.

use crate::errors::{invalid, OrInvalid};
use crate::options::{self, OnlineKw, PlanKw};
use crate::policy::{self, PyPolicy, Row};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use stride_core::control::StrideController;
use stride_core::terrain::Region;
use stride_online::batch::{
    apply_patches, apply_patches_at, check_patch, known_hull, BatchOutcome,
};
use stride_online::snapshot::PolicyList;
use stride_online::{OnlinePlanner, TerrainPatch, UpdateReport};

/// The online planner, as `stride run --planner online` and `stride planner` run
/// it: it knows only the terrain patches it is given, updates its policies, the
/// prepares graph, the costs and the deployment in place, and retires what the
/// robot has left behind. Updates release the GIL.
///
/// Args:
///     goal: the goal apex `(y, z, ydot)`, world (m, m, m/s).
///     pick_best, depth_weight, disturbance, body_radius, collision_pruning,
///     min_goal_margin, goal_box: as `stride.Plan` (with the online planner's
///         cap of 1 m on `d_e`).
///     keep_behind: policies further than this behind the robot are retired, m.
///     frontier: "viable" or "optimistic" (see `stride.run`).
///     wall_unsensed: a wall over unsensed ground in the collision geometry.
///     online_order: "robust" (robust cost first) or "strides".
///
/// Raises:
///     InvalidInput (a ValueError): an option out of range, a bad goal.
#[pyclass(module = "stride", name = "OnlinePlanner")]
pub struct PyOnlinePlanner {
    planner: OnlinePlanner,
    list: PolicyList,
}

/// An update's report as a dict.
fn report<'py>(
    py: Python<'py>,
    r: &UpdateReport,
    version: u64,
    live: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("changed_metres", r.changed_metres)?;
    d.set_item("situated_added", r.situated_added)?;
    d.set_item("situated_removed", r.situated_removed)?;
    d.set_item("instances_added", r.instances_added)?;
    d.set_item("instances_removed", r.instances_removed)?;
    d.set_item("pairs_evaluated", r.pairs_evaluated)?;
    d.set_item("seconds", r.seconds)?;
    d.set_item("version", version)?;
    d.set_item("policies", live)?;
    Ok(d)
}

/// The patch of `regions` `(from, to, height)` measured over `window` at `stamp`.
fn terrain_patch(regions: Vec<(f64, f64, f64)>, window: (f64, f64), stamp: u64) -> TerrainPatch {
    TerrainPatch {
        from: window.0,
        to: window.1,
        stamp,
        regions: regions
            .into_iter()
            .map(|(from, to, height)| Region { from, to, height })
            .collect(),
    }
}

impl PyOnlinePlanner {
    /// A batch's outcome: its refusal as an error, else the update's report
    /// (an empty one if nothing was merged), as [`PyOnlinePlanner::after`].
    fn after_batch<'py>(
        &mut self,
        py: Python<'py>,
        out: BatchOutcome,
    ) -> PyResult<Bound<'py, PyDict>> {
        if let Some((_, why)) = out.refused.first() {
            return Err(invalid(why));
        }
        let r = match out.update {
            Some(r) => r.or_invalid()?,
            None => UpdateReport::default(),
        };
        self.after(py, &r)
    }

    /// Takes a new snapshot if the planner moved on, and the report as a dict.
    fn after<'py>(&mut self, py: Python<'py>, r: &UpdateReport) -> PyResult<Bound<'py, PyDict>> {
        if self.planner.version() != self.list.version {
            self.list = self.planner.snapshot();
        }
        report(py, r, self.planner.version(), self.planner.live_policies())
    }
}

#[pymethods]
impl PyOnlinePlanner {
    #[new]
    #[pyo3(text_signature = "(goal, *, pick_best='robust', depth_weight=0.02, \
        disturbance=(0.1, 0.05, 0.15), body_radius=0.1, collision_pruning=True, \
        min_goal_margin=0.01, goal_box=0.05, keep_behind=1.0, frontier='viable', \
        wall_unsensed=False, online_order='robust')")]
    #[pyo3(signature = (
        goal, *, pick_best = "robust", depth_weight = 0.02,
        disturbance = [0.1, 0.05, 0.15], body_radius = 0.1, collision_pruning = true,
        min_goal_margin = 0.01, goal_box = 0.05, keep_behind = 1.0, frontier = "viable",
        wall_unsensed = false, online_order = "robust"
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        goal: [f64; 3],
        pick_best: &str,
        depth_weight: f64,
        disturbance: [f64; 3],
        body_radius: f64,
        collision_pruning: bool,
        min_goal_margin: f64,
        goal_box: f64,
        keep_behind: f64,
        frontier: &str,
        wall_unsensed: bool,
        online_order: &str,
    ) -> PyResult<Self> {
        let plan = PlanKw {
            pick_best,
            depth_weight,
            disturbance,
            body_radius,
            collision_pruning,
            min_goal_margin,
            goal_box,
            // The online planner has no robust start domain to bound.
            wind_bound: stride_core::plan::PlanConfig::default().wind_bound,
            all_pairs: false,
        }
        .options()?;
        let online = OnlineKw {
            range: 3.0,
            sensor_behind: 0.5,
            keep_behind,
            frontier,
            wall_unsensed,
            online_order,
        }
        .options()?;
        let goal = options::apex("goal", goal)?;
        let planner = online.planner(&plan, None, goal).or_invalid()?;
        let list = planner.snapshot();
        Ok(PyOnlinePlanner { planner, list })
    }

    /// Merges the ground measured over `window` and updates the planner: the
    /// patch is checked alone against the planner's limits (as the `stride
    /// planner` process checks each patch), then merged.
    ///
    /// Args:
    ///     regions: the flat stretches seen in the window, `(from, to, height)`
    ///         (m), sorted, non-overlapping; the rest of the window is holes.
    ///     window: `(from, to)` of the measured interval, m.
    ///     stamp: when it was measured (any monotone clock); a later stamp
    ///         overrides an earlier one where they overlap.
    ///
    /// Returns:
    ///     dict: the update's report (`changed_metres`, `instances_added`,
    ///     `seconds`, `version`, `policies`, ...).
    ///
    /// Raises:
    ///     InvalidInput: a malformed patch or one beyond the planner's limits (the
    ///         message names the reason); nothing of it is merged.
    fn patch<'py>(
        &mut self,
        py: Python<'py>,
        regions: Vec<(f64, f64, f64)>,
        window: (f64, f64),
        stamp: u64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let patch = terrain_patch(regions, window, stamp);
        let planner = &mut self.planner;
        let out = py.detach(|| apply_patches(planner, std::slice::from_ref(&patch)));
        self.after_batch(py, out)
    }

    /// A stride's sensing and the apex it ended at, in one update: `patch` then
    /// `apex` repair the costs and the deployment twice, this once (the CLI's
    /// rolling-horizon runs and the planner process update so).
    ///
    /// Args:
    ///     regions, window, stamp: the patch, as `patch`'s.
    ///     state: the robot's (measured) apex `(y, z, ydot)`, as `apex`'s.
    ///
    /// Returns:
    ///     dict: the update's report, as `patch`'s.
    ///
    /// Raises:
    ///     InvalidInput: a malformed patch or one beyond the planner's limits
    ///         (nothing changes), or an apex `apex` refuses (the patch is merged
    ///         all the same, and the robot stays where it was).
    fn update_at<'py>(
        &mut self,
        py: Python<'py>,
        regions: Vec<(f64, f64, f64)>,
        window: (f64, f64),
        stamp: u64,
        state: [f64; 3],
    ) -> PyResult<Bound<'py, PyDict>> {
        let z = options::apex("state", state)?;
        let patch = terrain_patch(regions, window, stamp);
        check_patch(&patch, known_hull(&self.planner)).or_invalid()?;
        let planner = &mut self.planner;
        let out = py.detach(|| apply_patches_at(planner, std::slice::from_ref(&patch), z));
        self.after_batch(py, out)
    }

    /// The robot's (measured) apex `(y, z, ydot)`: focuses the cost repair there
    /// and retires the policies and ground behind it.
    ///
    /// Raises:
    ///     InvalidInput: an apex the robot cannot have reached (not finite, out of
    ///         range, or a jump).
    fn apex<'py>(&mut self, py: Python<'py>, state: [f64; 3]) -> PyResult<Bound<'py, PyDict>> {
        let z = options::apex("state", state)?;
        let planner = &mut self.planner;
        let r = py.detach(|| planner.apex(z)).or_invalid()?;
        self.after(py, &r)
    }

    /// Changes the global goal; goal policies and costs are recomputed.
    fn set_goal<'py>(&mut self, py: Python<'py>, goal: [f64; 3]) -> PyResult<Bound<'py, PyDict>> {
        let g = options::apex("goal", goal)?;
        let planner = &mut self.planner;
        let r = py.detach(|| planner.set_goal(g)).or_invalid()?;
        self.after(py, &r)
    }

    /// The stride controller (Fig. 8) on the current list: the first entry whose
    /// domain holds `apex`, else (with `recovery > 0`) the nearest within it.
    ///
    /// Returns:
    ///     Policy, or None.
    #[pyo3(signature = (apex, recovery = 0.0))]
    fn select(&self, apex: [f64; 3], recovery: f64) -> PyResult<Option<PyPolicy>> {
        let z = options::apex("apex", apex)?;
        let eps = options::within("recovery", recovery, 0.0, stride_sim::limits::MAX_TOLERANCE)?;
        Ok(StrideController::new(&self.list)
            .select_with_recovery(z, eps)
            .map(PyPolicy::from))
    }

    /// The current deployed list, as a numpy structured array: the fields of
    /// `Plan.policies()` and `cost` (strides to the goal, provisional costs
    /// included).
    fn policies<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let rows: Vec<Row> = self
            .list
            .entries
            .iter()
            .map(|e| Row {
                id: e.policy.to_bits(),
                situated: &e.situated,
                goal: e.goal,
                safety: e.safety,
                is_goal_policy: e.is_goal_policy,
                cost: Some(e.cost),
            })
            .collect();
        policy::table(py, &rows, true)
    }

    /// The list's version: increases with every update.
    #[getter]
    fn version(&self) -> u64 {
        self.planner.version()
    }

    /// Live (situated + instantiated) policies.
    #[getter]
    fn live_policies(&self) -> usize {
        self.planner.live_policies()
    }

    /// The goal apex `(y, z, ydot)`.
    #[getter]
    fn goal(&self) -> (f64, f64, f64) {
        let g = self.planner.goal();
        (g.y, g.z, g.ydot)
    }

    /// The planner's counts (`segments`, `situated`, `instantiated`,
    /// `goal_policies`, `facts`, `deployed`, `provisional`, `known_pieces`,
    /// `viable`), as a dict.
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.planner.stats();
        let d = PyDict::new(py);
        d.set_item("segments", s.segments)?;
        d.set_item("situated", s.situated)?;
        d.set_item("instantiated", s.instantiated)?;
        d.set_item("goal_policies", s.goal_policies)?;
        d.set_item("facts", s.facts)?;
        d.set_item("deployed", s.deployed)?;
        d.set_item("provisional", s.provisional)?;
        d.set_item("known_pieces", s.known_pieces)?;
        d.set_item("viable", s.viable)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let g = self.planner.goal();
        format!(
            "OnlinePlanner(goal=({}, {}, {}), version {}, {} deployed)",
            g.y,
            g.z,
            g.ydot,
            self.planner.version(),
            self.list.entries.len()
        )
    }
}
