//! Forward chaining from the robot's apex (`OnlinePlanner::forward_reachable`):
//! the situated policies it can still reach by Def. 2.

use stride_core::model::Apex;
use stride_core::terrain::generate::CourseSpec;
use stride_online::sensing::patch_of;
use stride_online::{OnlineConfig, OnlinePlanner};

/// On a generated course sensed in steps: every domain holding the apex is
/// reached, every domain holding the goal of an instance of a reached policy is
/// reached (the set is closed under the prepares relation), and ground well
/// behind the robot, which no stride goes back to, is not all reached.
#[test]
fn forward_chaining_holds_the_apex_domains_and_is_closed_under_prepares() {
    let course = CourseSpec {
        length: 14.0,
        seed: 5,
        difficulty: 0.5,
    }
    .generate()
    .expect("course");
    let t = &course.terrain;
    let config = OnlineConfig {
        retire: false,
        ..OnlineConfig::default()
    };
    let mut o = OnlinePlanner::new(config, course.goal).expect("planner");
    let (a, b) = t.span();
    let mut edge = a;
    let mut stamp = 0;
    while edge < b {
        stamp += 1;
        let to = (edge + 0.7).min(b);
        o.update(&[patch_of(t, edge, to, stamp)]).expect("update");
        edge = to;
    }
    let y = a + 6.0;
    let z = Apex::new(y, t.height_at(y).unwrap_or(0.0) + 1.3, 0.8);
    let reached = o.forward_reachable(z);
    let mut holding = 0;
    for (s, sp) in o.situated() {
        if sp.domain_contains(&o.regions()[sp.template()], z) {
            holding += 1;
            assert!(reached.contains_key(s), "{s:?} holds the apex");
        }
    }
    assert!(holding > 0, "no domain holds the apex {z:?}");
    for (s, _) in reached.iter() {
        o.graph().for_each_instance(s, |b| {
            o.graph().for_each_prepared(b, |t| {
                assert!(reached.contains_key(t), "{t:?} is prepared from {s:?}");
            });
        });
    }
    let behind = o
        .situated()
        .iter()
        .filter(|(_, sp)| sp.segment().right() < y - 3.0)
        .count();
    let behind_reached = o
        .situated()
        .iter()
        .filter(|(s, sp)| sp.segment().right() < y - 3.0 && reached.contains_key(*s))
        .count();
    assert!(behind > 0, "nothing behind the apex");
    assert!(
        behind_reached < behind,
        "all {behind} policies 3 m behind the apex are reached"
    );
}
