//! `stride.Plan`: the static planner's deployment (Figs. 6–7) and its stride
//! controller (Fig. 8).

use crate::errors::OrInvalid;
use crate::options::{self, PlanKw};
use crate::policy::{self, PyPolicy, Row};
use crate::terrain::TerrainArg;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;
use stride_core::control::StrideController;
use stride_core::plan::Plan;
use stride_sim::bhop::Bhop;
use stride_sim::experiment::{ModelKind, PlanOptions};
use stride_sim::runner::{Foothold, Hopper};
use stride_sim::slip::Slip;

/// The static plan of a whole terrain towards a goal, as `stride plan` builds it:
/// segments, situated and instantiated policies, the prepares graph (Def. 2) and
/// the deployment (Fig. 7). Planning releases the GIL.
///
/// Args:
///     terrain: a `Terrain`, or a built-in name or terrain file path.
///     goal: the goal apex `(y, z, ydot)` (world: m, m, m/s); default at rest
///         1.3 m above the last ground, 1 m before the terrain's end.
///     pick_best: the deployment order: "robust" (robust coverage of each goal's
///         δ-box first, then strides, then safety), "safety" (the paper's, (34)),
///         "depth" (fewest strides, then safest) or "blend" (safety less
///         `depth_weight` per stride).
///     depth_weight: with "blend": safety lost per stride to the goal.
///     disturbance: with "robust": the bound δ `(dy, dz, dydot)` on one stride's
///         arrival error, each in [0, 10].
///     body_radius: the body ball's radius for collision checks, m, in [0, 1].
///     collision_pruning: prune with body and leg collision checks (False: the
///         paper's point hopper).
///     min_goal_margin: do not instantiate pairs whose goal is nearer than this to
///         the prepared domain's boundary (`d_g` of (34)).
///     goal_box: half-width of the success box around the goal (max-norm).
///     wind_bound: bound on a horizontal push in flight, m/s², in [0, 10]: starts
///         whose first descent it can move off their platform are outside the
///         robust domain, and sweeps leave them out (0: every start).
///     all_pairs: plan without the bounding-box broad phase (quadratic).
///
/// Raises:
///     InvalidInput (a ValueError): an option out of range, an unknown terrain,
///         a goal no stride can end at; the message is the Rust error's.
#[pyclass(module = "stride", name = "Plan", frozen)]
pub struct PyPlan {
    pub plan: Arc<Plan>,
    pub options: PlanOptions,
    /// The terrain's name or how it was made.
    pub label: String,
}

#[pymethods]
impl PyPlan {
    #[new]
    #[pyo3(
        text_signature = "(terrain, goal=None, *, pick_best='robust', depth_weight=0.02, \
        disturbance=(0.1, 0.05, 0.15), body_radius=0.1, collision_pruning=True, \
        min_goal_margin=0.01, goal_box=0.05, wind_bound=0.2, all_pairs=False)"
    )]
    #[pyo3(signature = (
        terrain, goal = None, *, pick_best = "robust", depth_weight = 0.02,
        disturbance = [0.1, 0.05, 0.15], body_radius = 0.1, collision_pruning = true,
        min_goal_margin = 0.01, goal_box = 0.05, wind_bound = 0.2, all_pairs = false
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        terrain: TerrainArg<'_>,
        goal: Option<[f64; 3]>,
        pick_best: &str,
        depth_weight: f64,
        disturbance: [f64; 3],
        body_radius: f64,
        collision_pruning: bool,
        min_goal_margin: f64,
        goal_box: f64,
        wind_bound: f64,
        all_pairs: bool,
    ) -> PyResult<Self> {
        let options = PlanKw {
            pick_best,
            depth_weight,
            disturbance,
            body_radius,
            collision_pruning,
            min_goal_margin,
            goal_box,
            wind_bound,
            all_pairs,
        }
        .options()?;
        let goal = goal.map(|g| options::apex("goal", g)).transpose()?;
        let (t, label) = terrain.resolve()?;
        let plan = py.detach(|| options.build(t, goal, None)).or_invalid()?;
        Ok(PyPlan {
            plan: Arc::new(plan),
            options,
            label,
        })
    }

    /// The goal apex `(y, z, ydot)`.
    #[getter]
    fn goal(&self) -> (f64, f64, f64) {
        let g = self.plan.goal;
        (g.y, g.z, g.ydot)
    }

    /// The terrain's name, or how it was made.
    #[getter]
    fn terrain_name(&self) -> String {
        self.label.clone()
    }

    /// Segments of the terrain's cover.
    #[getter]
    fn segments(&self) -> usize {
        self.plan.stats.segments
    }

    /// Situated policies (8).
    #[getter]
    fn situated(&self) -> usize {
        self.plan.stats.situated
    }

    /// Instantiated policies (31).
    #[getter]
    fn instantiated(&self) -> usize {
        self.plan.stats.instantiated
    }

    /// Goal policies.
    #[getter]
    fn goal_policies(&self) -> usize {
        self.plan.stats.goal_policies
    }

    /// Prepares pairs (Def. 2, expanded).
    #[getter]
    fn edges(&self) -> usize {
        self.plan.stats.edges
    }

    /// Deployed instantiated policies.
    #[getter]
    fn deployed(&self) -> usize {
        self.plan.stats.deployed
    }

    /// Every count `stride plan --json` prints (`segments`, `situated`,
    /// `instantiated`, `goal_policies`, `edges`, `stored_edges`, `deployed`,
    /// `deployed_situated`, `robust_situated`, `comparisons_mean`,
    /// `comparisons_max`, `blocked_choices`, `candidates_scored`, `pruned`,
    /// `build_seconds`), as a dict.
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = &self.plan.stats;
        let d = PyDict::new(py);
        d.set_item("segments", s.segments)?;
        d.set_item("situated", s.situated)?;
        d.set_item("instantiated", s.instantiated)?;
        d.set_item("goal_policies", s.goal_policies)?;
        d.set_item("edges", s.edges)?;
        d.set_item("stored_edges", s.stored_edges)?;
        d.set_item("deployed", s.deployed)?;
        d.set_item("deployed_situated", s.deployed_situated)?;
        d.set_item("robust_situated", s.robust_situated)?;
        d.set_item("comparisons_mean", s.comparisons_mean)?;
        d.set_item("comparisons_max", s.comparisons_max)?;
        d.set_item("blocked_choices", s.blocked_choices)?;
        d.set_item("candidates_scored", s.candidates_scored)?;
        let pruned = PyDict::new(py);
        pruned.set_item("pairs", s.pruned.pairs)?;
        pruned.set_item("goal_policies", s.pruned.goal_policies)?;
        pruned.set_item("prepares", s.pruned.prepares)?;
        d.set_item("pruned", pruned)?;
        d.set_item("build_seconds", s.build_seconds)?;
        Ok(d)
    }

    /// The stride controller of Fig. 8: the first deployed policy whose domain
    /// holds `apex` (with collision pruning: whose fall from `apex` reaches its
    /// segment first).
    ///
    /// Args:
    ///     apex: the measured apex `(y, z, ydot)`, world.
    ///     recovery: if no domain holds it, the nearest one within this distance
    ///         (by the domain margin of (34)) onto whose ground the fall from some
    ///         apex within this distance lands; 0 is the paper's controller.
    ///
    /// Returns:
    ///     Policy, or None outside the deployed domain.
    #[pyo3(signature = (apex, recovery = 0.0))]
    fn select(&self, apex: [f64; 3], recovery: f64) -> PyResult<Option<PyPolicy>> {
        let z = options::apex("apex", apex)?;
        let eps = options::within("recovery", recovery, 0.0, stride_sim::limits::MAX_TOLERANCE)?;
        Ok(StrideController::new(self.plan.as_ref())
            .select_with_recovery(z, eps)
            .map(PyPolicy::from))
    }

    /// The policy `select(apex)` picks and the model's deadbeat control from `apex`
    /// to its goal, landing on its foothold, as the simulator computes it: BHop
    /// `(dy, theta, k)` of (25)–(29), SLIP `(theta_td, k_c, k_d)` of (12)–(16).
    ///
    /// Returns:
    ///     `(Policy, u)` with `u` a float64 array of 3, or None outside the
    ///     deployed domain.
    ///
    /// Raises:
    ///     InvalidInput: a bad apex or model, or a deadbeat control that cannot be
    ///         computed (the message says why).
    #[pyo3(signature = (apex, model = "bhop", recovery = 0.0))]
    fn control<'py>(
        &self,
        py: Python<'py>,
        apex: [f64; 3],
        model: &str,
        recovery: f64,
    ) -> PyResult<Option<(PyPolicy, Bound<'py, PyArray1<f64>>)>> {
        let kind = options::model(model)?;
        let z = options::apex("apex", apex)?;
        let eps = options::within("recovery", recovery, 0.0, stride_sim::limits::MAX_TOLERANCE)?;
        let Some(sel) = StrideController::new(self.plan.as_ref()).select_with_recovery(z, eps)
        else {
            return Ok(None);
        };
        let params = self.plan.config.policy.params;
        let hopper: Box<dyn Hopper> = match kind {
            ModelKind::Bhop => Box::new(Bhop { params }),
            ModelKind::Slip => Box::new(Slip {
                params,
                limits: Default::default(),
            }),
        };
        let seg = sel.segment;
        let foothold = Foothold::on(&seg, self.plan.terrain.flat_extent(seg.center()));
        let u = hopper.control(z, sel.goal, &foothold).or_invalid()?;
        Ok(Some((PyPolicy::from(sel), PyArray1::from_slice(py, &u))))
    }

    /// The deployed list in order, as a numpy structured array: `id`, `rank`,
    /// `template`, `segment_index`, `segment_center`, `segment_height`,
    /// `domain_lo` and `domain_hi` (the domain's world bounding box, each
    /// `(y, z, ydot)`), `goal` `(y, z, ydot)`, `safety` (34), `is_goal_policy`.
    fn policies<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let p = &self.plan;
        let rows: Vec<Row> = p
            .deployment
            .order
            .iter()
            .map(|&id| {
                let a = &p.instantiated[id];
                Row {
                    id: id.to_bits(),
                    situated: &p.situated[a.situated],
                    goal: a.goal,
                    safety: a.safety,
                    is_goal_policy: a.target.is_none(),
                    cost: None,
                }
            })
            .collect();
        policy::table(py, &rows, false)
    }

    fn __repr__(&self) -> String {
        let g = self.plan.goal;
        format!(
            "Plan({:?} towards ({}, {}, {}): {} deployed of {} instantiated)",
            self.label, g.y, g.z, g.ydot, self.plan.stats.deployed, self.plan.stats.instantiated
        )
    }
}
