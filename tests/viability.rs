//! The online planner on partial maps (`stride_online::planner::viable`): it never
//! walks into a dead end on ground it has not seen, the goal window is always
//! served, and a small seeded suite of generated courses is crossed at every
//! sensing range wherever the static planner crosses it.

use proptest::prelude::*;
use stride_core::collision::{CollisionParams, TerrainGeometry};
use stride_core::control::StrideController;
use stride_core::model::Apex;
use stride_core::plan::{Plan, PlanConfig, PolicyDefinition};
use stride_core::terrain::generate::CourseSpec;
use stride_core::terrain::hazards::HazardSpec;
use stride_core::terrain::Terrain;
use stride_online::sensing::{patch_of, Sensor, SensorConfig};
use stride_online::{FrontierMode, OnlineConfig, OnlinePlanner};
use stride_sim::bhop::Bhop;
use stride_sim::noise::{run_rng, Noise};
use stride_sim::online::OnlinePolicies;
use stride_sim::outcome::RunResult;
use stride_sim::runner::{run_with, SimConfig, World};
use stride_tests::run_bhop;

/// The start of every run here, as the CLI's default.
const START: Apex = Apex::new(0.3, 1.5, 0.5);

fn sim_config() -> SimConfig {
    SimConfig {
        max_steps: 3000,
        path_samples: 0,
        ..SimConfig::default()
    }
}

/// Runs the online planner with the sensor `range` ahead over `terrain`, without
/// disturbances and without the controller's recovery (every apex must lie in a
/// deployed domain).
fn run_online(t: &Terrain, goal: Apex, start: Apex, range: f64, mode: FrontierMode) -> RunResult {
    let cfg = OnlineConfig {
        frontier: mode,
        ..OnlineConfig::default()
    };
    run_with_config(t, goal, start, range, cfg)
}

/// The strides order alone (no robust costs): what the frontier does by itself.
fn strides_only(mode: FrontierMode) -> OnlineConfig {
    OnlineConfig {
        frontier: mode,
        robust: false,
        ..OnlineConfig::default()
    }
}

fn run_with_config(
    t: &Terrain,
    goal: Apex,
    start: Apex,
    range: f64,
    cfg: OnlineConfig,
) -> RunResult {
    let planner = OnlinePlanner::new(cfg, goal).expect("planner");
    let sensor = Sensor::new(
        SensorConfig {
            range,
            ..SensorConfig::default()
        },
        t,
    )
    .expect("sensor");
    let mut pol = OnlinePolicies::new(planner, sensor);
    let geometry = TerrainGeometry::new(t, CollisionParams::default()).expect("geometry");
    let world = World {
        terrain: t,
        geometry: &geometry,
        noise: Noise::default(),
        config: sim_config(),
    };
    let params = PolicyDefinition::default().params;
    run_with(
        &Bhop { params },
        &mut pol,
        &world,
        start,
        &mut run_rng(0, 0),
    )
}

fn run_static(t: &Terrain, goal: Apex) -> RunResult {
    let plan = Plan::build(PlanConfig::default(), t.clone(), goal).expect("plan");
    run_bhop(&plan, START)
}

fn deadend() -> (Terrain, Apex) {
    let t = Terrain::builtin("deadend-40m").expect("deadend-40m");
    (t, Apex::new(39.192, 0.934, 0.0))
}

fn describe(r: &RunResult) -> String {
    format!(
        "{} strides, {:?}: {:?}",
        r.steps, r.failure, r.failure_detail
    )
}

#[test]
fn the_dead_end_is_crossed_at_every_range() {
    let (t, goal) = deadend();
    assert!(run_static(&t, goal).reached_goal);
    for range in [2.0, 3.0, 5.0, 10.0] {
        let r = run_online(&t, goal, START, range, FrontierMode::Viable);
        assert!(r.reached_goal, "range {range}: {}", describe(&r));
        // The viable frontier alone, without the robust order, crosses it too.
        let cfg = strides_only(FrontierMode::Viable);
        let r = run_with_config(&t, goal, START, range, cfg);
        assert!(
            r.reached_goal,
            "strides order, range {range}: {}",
            describe(&r)
        );
    }
}

/// The same course with the optimistic frontier of earlier versions (and the
/// strides order): fast strides towards unsensed ground end where no policy exists.
#[test]
fn the_optimistic_frontier_runs_into_the_dead_end() {
    let (t, goal) = deadend();
    let cfg = strides_only(FrontierMode::Optimistic);
    let r = run_with_config(&t, goal, START, 3.0, cfg);
    assert!(!r.reached_goal, "{}", describe(&r));
}

/// The goal inside the sensed span with the ground just past it unsensed: goal
/// policies and the frontier together must deploy something.
#[test]
fn the_goal_window_is_served() {
    let flat = Terrain::builtin("flat-10m").unwrap();
    let r = run_online(
        &flat,
        Apex::new(9.44, 1.3, 0.0),
        Apex::new(6.5, 1.5, 0.5),
        3.0,
        FrontierMode::Viable,
    );
    assert!(r.reached_goal, "{}", describe(&r));
    let c = CourseSpec {
        length: 20.0,
        seed: 130,
        difficulty: 0.0,
    }
    .generate()
    .unwrap();
    let r = run_online(&c.terrain, c.goal, START, 10.0, FrontierMode::Viable);
    assert!(r.reached_goal, "{}", describe(&r));
}

/// Every course of a small seeded suite of both generators that the static planner
/// crosses, the online planner crosses at ranges 2, 3, 5 and 10 m.
#[test]
fn generated_courses_are_crossed_wherever_the_static_planner_crosses_them() {
    let mut courses = Vec::new();
    for (seed, length, difficulty) in [(301, 20.0, 0.67), (302, 25.0, 1.0)] {
        let c = CourseSpec {
            length,
            seed,
            difficulty,
        };
        courses.push((format!("{c:?}"), c.generate().unwrap()));
    }
    for (seed, length) in [(311, 20.0), (312, 25.0)] {
        let c = HazardSpec { length, seed };
        courses.push((format!("{c:?}"), c.generate().unwrap()));
    }
    let mut crossed = 0;
    for (name, c) in &courses {
        if !run_static(&c.terrain, c.goal).reached_goal {
            continue;
        }
        crossed += 1;
        for range in [2.0, 3.0, 5.0, 10.0] {
            let r = run_online(&c.terrain, c.goal, START, range, FrontierMode::Viable);
            assert!(r.reached_goal, "{name}, range {range}: {}", describe(&r));
        }
    }
    assert!(crossed >= 3, "the static planner crossed only {crossed}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// The viability guarantee on partial maps: with the ground revealed up to any
    /// edge, every deployed policy's goal is selected by the controller from the
    /// deployed list (the exact domain test), so a robot that lands where it aims
    /// is never left without a policy.
    #[test]
    fn every_deployed_goal_lies_in_a_deployed_domain(
        seed in 0u64..1000,
        edge in 3.0f64..14.0,
        hazards in any::<bool>(),
    ) {
        let c = if hazards {
            HazardSpec { length: 20.0, seed }.generate().unwrap()
        } else {
            CourseSpec { length: 20.0, seed, difficulty: 0.7 }.generate().unwrap()
        };
        let mut o = OnlinePlanner::new(OnlineConfig::default(), c.goal).unwrap();
        o.update(&[patch_of(&c.terrain, -1.0, edge, 1)]).unwrap();
        o.settle_all();
        let list = o.snapshot();
        prop_assert!(!list.is_empty());
        let ctl = StrideController::new(&list);
        for (_, a) in o.deployed() {
            let inst = &o.instantiated()[a];
            if inst.target.is_some() {
                prop_assert!(ctl.select(inst.goal).is_some(), "{inst:?}");
            }
        }
    }
}

/// The same check has teeth: with the optimistic frontier (strides order),
/// revealed to just past the dead end's first step, some deployed goal lies in no
/// deployed domain.
#[test]
fn the_optimistic_frontier_deploys_goals_outside_every_deployed_domain() {
    let (t, goal) = deadend();
    let mut o = OnlinePlanner::new(strides_only(FrontierMode::Optimistic), goal).unwrap();
    o.update(&[patch_of(&t, -1.0, 3.3, 1)]).unwrap();
    o.settle_all();
    let list = o.snapshot();
    let ctl = StrideController::new(&list);
    let stranded = o
        .deployed()
        .filter(|&(_, a)| {
            let inst = &o.instantiated()[a];
            inst.target.is_some() && ctl.select(inst.goal).is_none()
        })
        .count();
    assert!(stranded > 0);
}
