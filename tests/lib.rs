//! Shared helpers for stride's cross-crate integration tests.

use stride_core::model::Apex;
use stride_core::plan::{Plan, PlanConfig};
use stride_core::terrain::Terrain;

/// The standard goal of `rough-10m` (Section VI-B).
pub const ROUGH_GOAL: Apex = Apex::new(9.5, 1.3, 0.0);
/// The standard goal of `well-14m`.
pub const WELL_GOAL: Apex = Apex::new(13.0, 1.3, 0.0);

/// Plans on a built-in course with the default configuration.
pub fn plan(course: &str, goal: Apex) -> Plan {
    let t = Terrain::builtin(course).expect("built-in course");
    Plan::build(PlanConfig::default(), t, goal).expect("plan")
}

use stride_core::collision::{CollisionParams, TerrainGeometry};
use stride_sim::bhop::Bhop;
use stride_sim::noise::{run_rng, Noise};
use stride_sim::outcome::RunResult;
use stride_sim::runner::{run, Setup, SimConfig};

/// Runs the BHop model without disturbances from `start`.
pub fn run_bhop(plan: &Plan, start: Apex) -> RunResult {
    let geometry =
        TerrainGeometry::new(&plan.terrain, CollisionParams::default()).expect("geometry");
    let setup = Setup {
        geometry: &geometry,
        plan,
        terrain: &plan.terrain,
        noise: Noise::default(),
        config: SimConfig::default(),
    };
    run(
        &Bhop {
            params: plan.config.policy.params,
        },
        &setup,
        start,
        &mut run_rng(0, 0),
    )
}
