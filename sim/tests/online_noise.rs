//! The online planner under noise: it senses the map errors the static planner
//! is given, and its robust cost prices an open δ-box by how much of it is open.

mod support;

use stride_core::model::Apex;
use stride_core::terrain::Terrain;
use stride_sim::experiment::{OnlineOptions, PlanOptions, RunOptions};
use stride_sim::noise::Noise;
use stride_sim::runner::Policies;

/// Under ground noise the online run's sensor reads the map that the static
/// planner is given for the same seed, region for region, so that the two
/// planners are compared on the same map errors (they were once drawn apart).
#[test]
fn online_runs_sense_the_map_the_static_planner_is_given() {
    let truth = Terrain::builtin("well-14m").expect("well-14m");
    let run = RunOptions {
        noise: Noise {
            ground: 0.15,
            ..Noise::default()
        },
        seed: 4,
        ..RunOptions::default()
    };
    let plan = PlanOptions::default();
    let base = run.prepare_world(&plan, truth.clone(), 0).expect("world");
    let map = base
        .noise
        .planner_terrain(&truth, run.seed)
        .expect("the static planner's map");
    let goal = Apex::new(13.0, 1.3, 0.0);
    let mut pol = OnlineOptions::default()
        .policies(&plan, &base, goal, run.seed)
        .expect("online policies");
    let z = Apex::new(1.5, 1.0, 0.5);
    pol.at_apex(z, z);
    let known = pol.planner().terrain().expect("ground sensed");
    let (mut same, mut off_truth) = (0, 0);
    for r in known.regions() {
        let y = 0.5 * (r.from + r.to);
        assert_eq!(Some(r.height), map.height_at(y), "region {r:?}");
        same += 1;
        off_truth += usize::from(Some(r.height) != truth.height_at(y));
    }
    assert!(same >= 2, "only {same} regions sensed");
    assert!(off_truth >= 1, "no sensed region carries a map error");
}

/// `rough-10m` under sensor noise, stream 35 of the sweep's start `[0.273, 1.9,
/// 0.5]`: the fast crossing of the gap `[3.2, 4.0]`, whose δ-box is mostly over the
/// hole, no longer outranks slowing down on the 0.25 m platform first (whose
/// boxes only graze edges), and the run reaches the goal. With a flat open
/// penalty both ways paid the same and the crossing landed at the gap's edge.
#[test]
fn an_open_box_mostly_over_a_hole_gives_way_to_one_that_grazes_an_edge() {
    let r = support::json(&[
        "run",
        "--terrain",
        "rough-10m",
        "--goal",
        "9.5,1.3,0",
        "--start",
        "0.273,1.9,0.5",
        "--sensor-noise",
        "0.05,0.05",
        "--stream",
        "35",
        "--planner",
        "online",
        "--range",
        "3",
        "--json",
    ]);
    assert_eq!(r["reached_goal"], true, "{}", r["failure_detail"]);
    // No foothold within 0.1 m of the gap's far edge.
    for f in r["footholds"].as_array().expect("footholds") {
        let y = f[0].as_f64().expect("y");
        assert!((y - 4.0).abs() > 0.1, "foothold at {y}, by the gap's edge");
    }
}
