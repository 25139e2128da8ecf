//! The paper's guarantee (Section V-B): without noise, every start inside the
//! deployment's domain reaches the goal. Checked on grids over the start
//! platforms of the built-in courses, in the real-terrain simulator.

use stride_core::model::Apex;
use stride_sim::bhop::{run_bhop, SimConfig};
use stride_sim::sweep::{sweep, StartGrid};
use stride_tests::{plan, ROUGH_GOAL, WELL_GOAL};

#[test]
fn every_start_in_the_domain_reaches_the_goal_on_rough_10m() {
    let plan = plan("rough-10m", ROUGH_GOAL);
    let grid = StartGrid {
        y: (0.0, 1.0),
        z: (1.1, 1.9),
        n: (21, 17),
        ydot: 0.5,
    };
    let r = sweep(&plan, &grid, &SimConfig::default());
    assert!(
        r.in_domain > r.initial_conditions / 2,
        "coverage collapsed: {}",
        r.in_domain
    );
    let bad: Vec<_> = r
        .outcomes
        .iter()
        .filter(|o| o.in_domain && !o.reached)
        .collect();
    assert!(
        bad.is_empty(),
        "{} in-domain starts failed, e.g. {:?}",
        bad.len(),
        bad.first()
    );
    // Starts outside the domain are reported, not run.
    assert_eq!(r.failures.values().sum::<usize>(), 0);
}

#[test]
fn every_start_in_the_domain_reaches_the_goal_on_well_14m() {
    let plan = plan("well-14m", WELL_GOAL);
    let grid = StartGrid {
        y: (1.0, 2.2),
        z: (0.6, 1.4),
        n: (13, 9),
        ydot: 0.0,
    };
    let r = sweep(&plan, &grid, &SimConfig::default());
    assert!(r.in_domain > 0);
    assert_eq!(r.reached, r.in_domain, "failures: {:?}", r.failures);
    let run = run_bhop(&plan, Apex::new(1.6, 0.8, 0.0), &SimConfig::default());
    assert!(
        run.reached_goal,
        "standard start failed: {:?}",
        run.failure_detail
    );
}

#[test]
fn noiseless_runs_hit_every_intermediate_goal_exactly() {
    // Deadbeat control on the planned segment: each apex after the first is the
    // selected policy's goal to rounding.
    let plan = plan("rough-10m", ROUGH_GOAL);
    let run = run_bhop(&plan, Apex::new(0.3, 1.5, 0.5), &SimConfig::default());
    assert!(run.reached_goal);
    for (k, bits) in run.policies.iter().enumerate() {
        let id = stride_core::policy::PolicyId::from_bits(*bits);
        let goal = plan.instantiated[id].goal;
        let got = Apex::from_array(run.apexes[k + 1]);
        assert!(
            got.max_abs_diff(goal) < 1e-9,
            "stride {k}: {got:?} vs {goal:?}"
        );
    }
}

#[test]
fn runs_are_deterministic() {
    let a = plan("rough-10m", ROUGH_GOAL);
    let b = plan("rough-10m", ROUGH_GOAL);
    let start = Apex::new(0.6, 1.7, 0.5);
    let (ra, rb) = (
        run_bhop(&a, start, &SimConfig::default()),
        run_bhop(&b, start, &SimConfig::default()),
    );
    assert_eq!(ra, rb);
    assert_eq!(a.stats.instantiated, b.stats.instantiated);
    assert_eq!(a.stats.edges, b.stats.edges);
}

#[test]
fn a_start_outside_every_domain_fails_with_no_policy() {
    let plan = plan("rough-10m", ROUGH_GOAL);
    // 5 m above the ground: far outside every energy band.
    let run = run_bhop(&plan, Apex::new(0.5, 6.0, 0.5), &SimConfig::default());
    assert!(!run.reached_goal);
    assert_eq!(run.failure, Some(stride_sim::outcome::Failure::NoPolicy));
    assert_eq!(run.steps, 0);
}
