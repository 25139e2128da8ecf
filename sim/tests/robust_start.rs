//! The robust domain's starts survive their first descent under every wind within
//! the plan's bound, and the bound is what keeps them: without it, the same
//! winds lose starts of the deployed domain on that descent.

use stride_core::collision::{CollisionParams, TerrainGeometry};
use stride_core::model::Apex;
use stride_core::plan::{Plan, PlanConfig};
use stride_core::terrain::Terrain;
use stride_sim::bhop::Bhop;
use stride_sim::noise::Noise;
use stride_sim::outcome::Failure;
use stride_sim::runner::{Setup, SimConfig};
use stride_sim::sweep::{sweep, terrain_digest, Grid, SweepReport, SweepSpec};

fn islands() -> Terrain {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scripts/courses/islands-12m.json"
    );
    Terrain::load(path).unwrap()
}

/// A sweep of the islands' first platforms, two strides at most: enough to see
/// every first descent.
fn first_strides(plan: &Plan, wind: f64) -> SweepReport {
    let terrain = &plan.terrain;
    let noise = Noise {
        wind,
        ..Noise::default()
    };
    let spec = SweepSpec {
        online_range: None,
        terrain: "islands-12m".into(),
        terrain_digest: terrain_digest(terrain),
        goal: plan.goal.to_array(),
        model: "bhop".into(),
        ydot0: 0.5,
        grid: Grid::Box {
            y: (0.0, 2.4),
            z: (1.1, 2.5),
            n: (49, 29),
        },
        noise,
        seed: 1,
        max_steps: 2,
        goal_tolerance: 0.05,
        options: Default::default(),
    };
    let geometry = TerrainGeometry::new(terrain, CollisionParams::default()).unwrap();
    let setup = Setup {
        geometry: &geometry,
        plan,
        terrain,
        noise,
        config: SimConfig {
            max_steps: 2,
            ..SimConfig::default()
        },
    };
    let model = Bhop {
        params: plan.config.policy.params,
    };
    sweep(&model, plan, &setup, spec, None, false).unwrap()
}

/// Starts lost in their first stride, by falling into a hole or striking ground.
fn lost_first(r: &SweepReport) -> usize {
    r.outcomes
        .iter()
        .filter(|o| o.steps <= 1 && matches!(o.failure, Some(Failure::Hole | Failure::Collision)))
        .count()
}

#[test]
fn robust_starts_survive_their_first_descent_under_the_bound() {
    let goal = Apex::new(10.4, 1.3, 0.0);
    let robust = Plan::build(PlanConfig::default(), islands(), goal).unwrap();
    let every = Plan::build(
        PlanConfig {
            wind_bound: 0.0,
            ..PlanConfig::default()
        },
        islands(),
        goal,
    )
    .unwrap();
    for wind in [-0.2, -0.1, 0.1, 0.2] {
        let (r, e) = (first_strides(&robust, wind), first_strides(&every, wind));
        assert_eq!(r.domain_points, e.domain_points, "the same deployed domain");
        assert_eq!(e.initial_conditions, e.domain_points);
        assert!(r.initial_conditions < r.domain_points);
        assert_eq!(lost_first(&r), 0, "wind {wind}: a robust start lost");
        if wind == -0.2 {
            assert!(
                lost_first(&e) > 0,
                "the headwind loses some unfiltered start"
            );
        }
    }
}
