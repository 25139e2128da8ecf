//! Sweeps are deterministic for a seed, and shards merge into the single run.

use stride_core::collision::{CollisionParams, TerrainGeometry};
use stride_core::model::Apex;
use stride_core::plan::{Plan, PlanConfig};
use stride_core::terrain::Terrain;
use stride_sim::bhop::Bhop;
use stride_sim::noise::Noise;
use stride_sim::runner::{Setup, SimConfig};
use stride_sim::sweep::{merge, sweep, Grid, MergeError, SweepReport, SweepSpec};

fn small_sweep(noise: Noise, seed: u64, shard: Option<(usize, usize)>) -> SweepReport {
    let terrain = Terrain::builtin("rough-10m").unwrap();
    let plan = Plan::build(
        PlanConfig::default(),
        terrain.clone(),
        Apex::new(9.5, 1.3, 0.0),
    )
    .unwrap();
    let grid = Grid::Box {
        y: (0.0, 1.0),
        z: (1.2, 1.8),
        n: (9, 7),
    };
    let spec = SweepSpec {
        online_range: None,
        terrain: "rough-10m".into(),
        goal: plan.goal.to_array(),
        model: "bhop".into(),
        ydot0: 0.5,
        grid,
        noise,
        seed,
        max_steps: 60,
        goal_tolerance: 0.05,
        options: Default::default(),
    };
    let geometry = TerrainGeometry::new(&terrain, CollisionParams::default()).unwrap();
    let setup = Setup {
        geometry: &geometry,
        plan: &plan,
        terrain: &terrain,
        noise,
        config: SimConfig {
            max_steps: 60,
            ..SimConfig::default()
        },
    };
    sweep(
        &Bhop {
            params: plan.config.params,
        },
        &plan,
        &setup,
        spec,
        shard,
        false,
    )
}

fn noisy() -> Noise {
    Noise {
        wind: -0.2,
        sensor: Some((0.05, 0.05)),
        ground: 0.0,
    }
}

#[test]
fn a_seeded_sweep_gives_the_same_outcomes_twice() {
    let (a, b) = (
        small_sweep(noisy(), 11, None),
        small_sweep(noisy(), 11, None),
    );
    assert_eq!(a, b);
    assert!(a.runs > 20);
    // Noise really acts: another seed changes some outcome.
    let c = small_sweep(noisy(), 12, None);
    assert_ne!(a.outcomes, c.outcomes);
}

#[test]
fn shards_merge_into_the_single_run() {
    let whole = small_sweep(noisy(), 5, None);
    let parts: Vec<_> = (0..3)
        .map(|k| small_sweep(noisy(), 5, Some((k, 3))))
        .collect();
    assert!(parts.iter().all(|p| p.runs < whole.runs));
    assert_eq!(parts.iter().map(|p| p.runs).sum::<usize>(), whole.runs);
    // Through JSON, as `stride merge` reads them.
    let parts: Vec<SweepReport> = parts
        .iter()
        .map(|p| serde_json::from_str(&serde_json::to_string(p).unwrap()).unwrap())
        .collect();
    assert_eq!(merge(parts.clone()).unwrap(), whole);
    // A missing shard, a repeated one, or a foreign one is refused.
    assert!(matches!(
        merge(parts[..2].to_vec()),
        Err(MergeError::Incomplete { .. })
    ));
    let mut dup = parts.clone();
    dup.push(parts[0].clone());
    assert!(matches!(merge(dup), Err(MergeError::Duplicate { .. })));
    let mut foreign = parts.clone();
    foreign[1] = small_sweep(noisy(), 6, Some((1, 3)));
    assert!(matches!(
        merge(foreign),
        Err(MergeError::Mismatch { part: 1 })
    ));
}

#[test]
fn without_noise_every_start_of_the_sweep_reaches_the_goal() {
    let r = small_sweep(Noise::default(), 1, None);
    assert_eq!(r.reached, r.runs);
    assert!(r.failures.is_empty());
    // Runs end on a goal policy's goal: the goal itself, or the nearest feasible
    // point of the success box around it.
    let tol = stride_core::plan::PlanConfig::default().goal_tolerance;
    assert!(r.max_final_error <= tol + 1e-9, "{}", r.max_final_error);
}
