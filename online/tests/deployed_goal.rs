//! `OnlinePlanner::deployed_goal_near`: the apex harnesses place a robot at
//! lies where the controller has a policy.

use stride_core::control::StrideController;
use stride_core::model::Apex;
use stride_core::terrain::generate::CourseSpec;
use stride_online::sensing::patch_of;
use stride_online::{OnlineConfig, OnlinePlanner};

/// Revealing two generated courses half a metre at a time with the robot placed
/// at `deployed_goal_near(edge - 3)`: once anything is deployed, the controller
/// over the planner's snapshot selects a policy at that apex after every update.
#[test]
fn a_deployed_goal_has_a_policy_after_every_update() {
    for seed in [2, 5] {
        let c = CourseSpec {
            length: 30.0,
            seed,
            difficulty: 0.7,
        }
        .generate()
        .expect("course");
        let t = &c.terrain;
        let mut o = OnlinePlanner::new(OnlineConfig::default(), c.goal).expect("planner");
        let (a, b) = t.span();
        let (mut edge, mut stamp, mut placed) = (a, 0, 0);
        while edge < b - 0.5 {
            stamp += 1;
            let patch = patch_of(t, edge, edge + 0.5, stamp);
            let z = o
                .deployed_goal_near(edge - 3.0)
                .unwrap_or(Apex::new(edge - 3.0, 1.5, 0.5));
            o.update_at(&[patch], z).expect("update");
            edge += 0.5;
            let Some(z) = o.deployed_goal_near(edge - 3.0) else {
                continue;
            };
            placed += 1;
            let list = o.snapshot();
            assert!(
                StrideController::new(&list).select(z).is_some(),
                "seed {seed}, edge {edge}: no policy at deployed goal {z:?}"
            );
        }
        assert!(placed > 20, "seed {seed}: only {placed} placements");
    }
}
