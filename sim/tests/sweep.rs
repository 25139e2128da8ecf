//! Sweeps are deterministic for a seed, and shards merge into the single run.

use stride_core::collision::{CollisionParams, TerrainGeometry};
use stride_core::model::Apex;
use stride_core::plan::{Plan, PlanConfig};
use stride_core::terrain::Terrain;
use stride_sim::bhop::Bhop;
use stride_sim::noise::Noise;
use stride_sim::runner::{Setup, SimConfig};
use stride_sim::sweep::{
    merge, sweep, terrain_digest, Grid, GridError, MergeError, SweepError, SweepReport, SweepSpec,
    MAX_GRID_POINTS,
};

/// A named change to a sweep's spec.
type Change = (&'static str, fn(&mut SweepSpec));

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
        terrain_digest: terrain_digest(&terrain),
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
            params: plan.config.policy.params,
        },
        &plan,
        &setup,
        spec,
        shard,
        false,
    )
    .unwrap()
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
    match merge(foreign) {
        Err(MergeError::Mismatch { part: 1, field, .. }) => assert_eq!(field, "spec.seed"),
        other => panic!("{other:?}"),
    }
}

/// Every option in the spec that differs is named, whichever it is; an outcome
/// moved out of range or out of its shard is refused; a part whose counts do
/// not match its outcomes is refused.
#[test]
fn merge_names_the_differing_option_and_refuses_foreign_outcomes() {
    let parts: Vec<_> = (0..2)
        .map(|k| small_sweep(Noise::default(), 1, Some((k, 2))))
        .collect();
    assert!(merge(parts.clone()).is_ok());
    let changes: [Change; 10] = [
        ("spec.options.wind_bound", |s| s.options.wind_bound = 0.1),
        ("spec.options.recovery", |s| s.options.recovery = 0.3),
        ("spec.options.compensation", |s| {
            s.options.compensation = 0.5
        }),
        ("spec.options.pick_best", |s| {
            s.options.pick_best = "blend 0.1".into()
        }),
        ("spec.options.body_radius", |s| s.options.body_radius = 0.2),
        ("spec.options.slip_limits", |s| {
            s.options.slip_limits = Some([0.1; 4])
        }),
        ("spec.options.keep_behind", |s| {
            s.options.keep_behind = Some(2.0)
        }),
        ("spec.options.sensor_behind", |s| {
            s.options.sensor_behind = Some(1.0)
        }),
        ("spec.terrain_digest", |s| s.terrain_digest = "0".into()),
        ("spec.noise.wind", |s| s.noise.wind = -0.2),
    ];
    for (field, change) in changes {
        let mut other = parts.clone();
        change(&mut other[1].spec);
        match merge(other) {
            Err(e @ MergeError::Mismatch { part: 1, .. }) => {
                let MergeError::Mismatch { field: f, .. } = &e else {
                    unreachable!()
                };
                assert_eq!(f, field);
                let msg = e.to_string();
                assert!(msg.contains(field), "{msg}");
            }
            other => panic!("{field}: {other:?}"),
        }
    }
    let mut moved = parts.clone();
    let last = moved[1].outcomes.len() - 1;
    moved[1].outcomes[last].index = moved[1].initial_conditions + 1;
    assert!(matches!(
        merge(moved),
        Err(MergeError::OutOfRange { part: 1, .. })
    ));
    let mut wrong_shard = parts.clone();
    wrong_shard[1].outcomes[0].index = 0;
    assert!(matches!(
        merge(wrong_shard),
        Err(MergeError::Inconsistent { part: 1, .. })
    ));
    let mut short = parts.clone();
    short[0].outcomes.pop();
    assert!(matches!(
        merge(short),
        Err(MergeError::Inconsistent { part: 0, .. })
    ));
    let mut other_n = parts.clone();
    other_n[1].shard = Some((1, 3));
    match merge(other_n) {
        Err(MergeError::Mismatch { field, .. }) => assert_eq!(field, "shard_count"),
        other => panic!("{other:?}"),
    }
}

/// A grid larger than the limit is refused before it is allocated, naming its
/// size; a shard without K < N is refused. (The issue's platform was 1e6 m high;
/// a terrain now refuses that, and a platform at the terrain's height limit still
/// asks for a grid far over the limit.)
#[test]
fn oversized_grids_and_bad_shards_are_refused() {
    let terrain = Terrain::from_json_str(
        r#"{"regions":[{"from":-1,"to":4,"height":0},{"from":4,"to":4.1,"height":1e4},{"from":4.1,"to":10.5,"height":0}]}"#,
    )
    .unwrap();
    let plan = Plan::build(PlanConfig::default(), terrain, Apex::new(9.5, 1.3, 0.0)).unwrap();
    match (Grid::Global { dy: 0.05, dz: 0.05 }).points(&plan, 0.5) {
        Err(e @ GridError::TooLarge { .. }) => {
            assert!(e.to_string().contains(&MAX_GRID_POINTS.to_string()), "{e}")
        }
        other => panic!("{:?}", other.map(|p| p.0.len())),
    }
    let huge_box = Grid::Box {
        y: (0.0, 1.0),
        z: (1.0, 2.0),
        n: (usize::MAX, 2),
    };
    assert!(matches!(
        huge_box.points(&plan, 0.5),
        Err(GridError::TooLarge { .. })
    ));
    let nan_box = Grid::Box {
        y: (f64::NAN, 1.0),
        z: (1.0, 2.0),
        n: (2, 2),
    };
    assert!(matches!(
        nan_box.points(&plan, 0.5),
        Err(GridError::Invalid(_))
    ));
    let ok = Grid::Box {
        y: (0.0, 1.0),
        z: (1.2, 1.8),
        n: (3, 3),
    };
    assert_eq!(ok.points(&plan, 0.5).unwrap().0.len(), 9);
    let geometry = TerrainGeometry::new(&plan.terrain, CollisionParams::default()).unwrap();
    let setup = Setup {
        geometry: &geometry,
        plan: &plan,
        terrain: &plan.terrain,
        noise: Noise::default(),
        config: SimConfig::default(),
    };
    let spec = small_sweep(Noise::default(), 1, None).spec;
    let bhop = Bhop {
        params: plan.config.policy.params,
    };
    let r = sweep(&bhop, &plan, &setup, spec, Some((2, 2)), false);
    assert_eq!(r, Err(SweepError::Shard { k: 2, n: 2 }));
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
