//! `OnlinePlanner::update_at`: a stride's ground and its apex in one update, as
//! `update` then `apex` would take them, with one repair.

use stride_core::control::StrideController;
use stride_core::model::Apex;
use stride_core::terrain::generate::CourseSpec;
use stride_core::terrain::Terrain;
use stride_online::sensing::patch_of;
use stride_online::{OnlineConfig, OnlineError, OnlinePlanner};

fn course(seed: u64) -> (Terrain, Apex) {
    let c = CourseSpec {
        length: 24.0,
        seed,
        difficulty: 0.6,
    }
    .generate()
    .expect("course");
    (c.terrain, c.goal)
}

/// The robot 3 m behind the sensed edge, 1.3 m over the ground there.
fn robot(t: &Terrain, y: f64) -> Apex {
    let h = t.height_at(y).unwrap_or(0.0);
    Apex::new(y, h + 1.3, 0.8)
}

/// What the controller selects at `z`, by content (ids differ between planners).
fn selection(o: &OnlinePlanner, z: Apex) -> Option<(i64, usize, [u64; 3])> {
    let list = o.snapshot();
    StrideController::new(&list).select(z).map(|s| {
        let g = [
            s.goal.y.to_bits(),
            s.goal.z.to_bits(),
            s.goal.ydot.to_bits(),
        ];
        (s.segment.index(), s.template, g)
    })
}

/// Walking two generated courses with retirement on: after every stride the
/// planner fed `update_at` holds the policies and prepares facts of the planner
/// fed `update` then `apex`, and its controller selects the same policy at the
/// robot's apex; it never holds more live policies (it retires before it adds).
#[test]
fn ground_and_apex_in_one_update_plan_what_the_two_calls_plan() {
    for seed in [3, 8] {
        let (t, goal) = course(seed);
        let mut two = OnlinePlanner::new(OnlineConfig::default(), goal).expect("planner");
        let mut one = OnlinePlanner::new(OnlineConfig::default(), goal).expect("planner");
        let (a, b) = t.span();
        let (mut edge, mut stamp, mut selected) = (a + 3.0, 1, 0);
        let first = patch_of(&t, a, edge, stamp);
        two.update(std::slice::from_ref(&first)).expect("update");
        one.update(&[first]).expect("update");
        while edge < b {
            stamp += 1;
            let to = (edge + 0.9).min(b);
            let patch = patch_of(&t, edge, to, stamp);
            let z = robot(&t, to - 3.0);
            two.update(std::slice::from_ref(&patch)).expect("update");
            two.apex(z).expect("apex");
            one.update_at(&[patch], z).expect("update_at");
            edge = to;
            let (s2, s1) = (two.stats(), one.stats());
            assert_eq!(
                (
                    s2.segments,
                    s2.situated,
                    s2.instantiated,
                    s2.facts,
                    s2.goal_policies
                ),
                (
                    s1.segments,
                    s1.situated,
                    s1.instantiated,
                    s1.facts,
                    s1.goal_policies
                ),
                "seed {seed}, edge {edge}"
            );
            assert_eq!(two.known().span(), one.known().span());
            let sel = selection(&one, z);
            assert_eq!(selection(&two, z), sel, "seed {seed}, apex {z:?}");
            selected += usize::from(sel.is_some());
        }
        assert!(
            selected > 5,
            "seed {seed}: only {selected} apexes selected a policy"
        );
        assert!(one.peak_policies() <= two.peak_policies());
    }
}

/// A refused apex does not cost the stride's ground: the patch is merged and
/// planned, the jump is reported, and the robot stays where it was.
#[test]
fn a_refused_apex_still_merges_the_ground() {
    let (t, goal) = course(3);
    let mut o = OnlinePlanner::new(OnlineConfig::default(), goal).expect("planner");
    let (a, _) = t.span();
    o.update_at(&[patch_of(&t, a, a + 4.0, 1)], robot(&t, a + 1.0))
        .expect("first stride");
    let before = o.stats().situated;
    let far = robot(&t, a + 15.0);
    let r = o.update_at(&[patch_of(&t, a + 4.0, a + 5.0, 2)], far);
    assert!(matches!(r, Err(OnlineError::ApexJump { .. })), "{r:?}");
    assert_eq!(o.known().span().map(|s| s.1), Some(a + 5.0));
    assert!(
        o.stats().situated > before,
        "the new ground was not situated"
    );
    assert_eq!(o.robot().map(|z| z.y), Some(a + 1.0));
}
