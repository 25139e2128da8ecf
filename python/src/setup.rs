//! What `run` and `sweep` start from: a `Plan` (its terrain, goal and options) or a
//! terrain, and the plans the CLI would build for the same arguments.

use crate::errors::{invalid, OrInvalid};
use crate::options;
use crate::plan::PyPlan;
use crate::terrain::TerrainArg;
use pyo3::prelude::*;
use std::sync::Arc;
use stride_core::model::Apex;
use stride_core::plan::Plan;
use stride_sim::experiment::{default_goal, Base, PlanOptions, RunOptions};

/// The first argument of `run` and `sweep`.
#[derive(FromPyObject)]
pub enum Subject<'py> {
    /// A plan: its terrain, goal and planning options.
    Plan(PyRef<'py, PyPlan>),
    /// A terrain, planned with the default options.
    Terrain(TerrainArg<'py>),
}

/// An experiment: the world, the goal, and (for static runs) the plans.
pub struct Prepared {
    pub base: Base,
    pub goal: Apex,
    pub options: PlanOptions,
    pub label: String,
    /// The plan on the true terrain (its domain defines a sweep's starts).
    pub ideal: Option<Arc<Plan>>,
    /// The plan the controller uses: on the noisy map with ground noise.
    pub plan: Option<Arc<Plan>>,
}

/// The world of `subject` for `run`, and with `plans` its plans as `stride run` and
/// `stride sweep` build them: a given `Plan` is reused where the CLI's plan would
/// be the same (BHop, no ground noise), else the terrain is planned again with its
/// options (SLIP adjustments (35)–(37), the noisy map). Planning releases the GIL.
pub fn prepare(
    py: Python<'_>,
    subject: &Subject<'_>,
    goal: Option<[f64; 3]>,
    run: &RunOptions,
    path_samples: usize,
    plans: bool,
) -> PyResult<Prepared> {
    let goal = goal.map(|g| options::apex("goal", g)).transpose()?;
    let (truth, options, label, given) = match subject {
        Subject::Plan(p) => {
            if goal.is_some() {
                return Err(invalid(
                    "goal: a Plan has its own goal; pass a terrain to choose one",
                ));
            }
            let plan = p.plan.clone();
            (plan.terrain.clone(), p.options, p.label.clone(), Some(plan))
        }
        Subject::Terrain(t) => {
            let (terrain, label) = t.resolve()?;
            (terrain, PlanOptions::default(), label, None)
        }
    };
    let base = run
        .prepare_world(&options, truth, path_samples)
        .or_invalid()?;
    // As the CLI: a goal not given is the default on each map planned (the noisy
    // map's own, with ground noise); a Plan's goal is given.
    let asked = given.as_ref().map(|p| p.goal).or(goal);
    let goal = asked.unwrap_or_else(|| default_goal(&base.truth));
    let mut out = Prepared {
        base,
        goal,
        options,
        label,
        ideal: None,
        plan: None,
    };
    if !plans {
        return Ok(out);
    }
    let b = &out.base;
    let reuse = given.filter(|_| b.slip.is_none());
    let ideal = match reuse {
        Some(p) => p,
        None => Arc::new(
            py.detach(|| options.build(b.truth.clone(), asked, b.slip))
                .or_invalid()?,
        ),
    };
    let plan = if b.noise.ground > 0.0 {
        Arc::new(
            py.detach(|| options.build(b.map.clone(), asked, b.slip))
                .or_invalid()?,
        )
    } else {
        ideal.clone()
    };
    out.ideal = Some(ideal);
    out.plan = Some(plan);
    Ok(out)
}

/// The CLI's default terrain, `rough-10m`.
pub fn default_subject<'py>() -> Subject<'py> {
    Subject::Terrain(TerrainArg::Name("rough-10m".into()))
}
