//! The paper's guarantee (Section V-B): without noise, every start inside the
//! deployment's domain reaches the goal. Checked on grids over the start
//! platforms of the built-in courses, in the real-terrain simulator.

use stride_core::control::StrideController;
use stride_core::model::Apex;
use stride_core::plan::Plan;
use stride_tests::{plan, run_bhop, ROUGH_GOAL, WELL_GOAL};

/// Runs every start of a `ny × nz` grid over a box that lies in the deployed
/// domain; returns (grid points, starts in the domain, failed starts).
fn grid(
    plan: &Plan,
    y: (f64, f64),
    z: (f64, f64),
    n: (usize, usize),
    ydot: f64,
) -> (usize, usize, Vec<Apex>) {
    let ctl = StrideController::new(plan);
    let (mut inside, mut failed) = (0, vec![]);
    for i in 0..n.0 {
        for j in 0..n.1 {
            let s = Apex::new(
                y.0 + (y.1 - y.0) * i as f64 / (n.0 - 1) as f64,
                z.0 + (z.1 - z.0) * j as f64 / (n.1 - 1) as f64,
                ydot,
            );
            if ctl.select(s).is_some() {
                inside += 1;
                if !run_bhop(plan, s).reached_goal {
                    failed.push(s);
                }
            }
        }
    }
    (n.0 * n.1, inside, failed)
}

#[test]
fn every_start_in_the_domain_reaches_the_goal_on_rough_10m() {
    let plan = plan("rough-10m", ROUGH_GOAL);
    let (total, inside, failed) = grid(&plan, (0.0, 1.0), (1.1, 1.9), (21, 17), 0.5);
    assert!(
        inside > total / 2,
        "coverage collapsed: {inside} of {total}"
    );
    assert!(
        failed.is_empty(),
        "{} in-domain starts failed, e.g. {:?}",
        failed.len(),
        failed.first()
    );
}

#[test]
fn every_start_in_the_domain_reaches_the_goal_on_well_14m() {
    let plan = plan("well-14m", WELL_GOAL);
    let (_, inside, failed) = grid(&plan, (1.0, 2.2), (0.6, 1.4), (13, 9), 0.0);
    assert!(inside > 0);
    assert!(
        failed.is_empty(),
        "{} in-domain starts failed, e.g. {:?}",
        failed.len(),
        failed.first()
    );
    let run = run_bhop(&plan, Apex::new(1.6, 0.8, 0.0));
    assert!(
        run.reached_goal,
        "standard start failed: {:?}",
        run.failure_detail
    );
}

#[test]
fn noiseless_runs_hit_every_intermediate_goal_exactly() {
    // Deadbeat control on the planned segment: each apex after the first is the
    // selected policy's goal to rounding, and the last is a goal policy's goal: the
    // goal itself or the nearest feasible point of the success box around it.
    let plan = plan("rough-10m", ROUGH_GOAL);
    let run = run_bhop(&plan, Apex::new(0.3, 1.5, 0.5));
    assert!(run.reached_goal);
    assert!(run.final_error <= plan.config.goal_tolerance);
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
    let (ra, rb) = (run_bhop(&a, start), run_bhop(&b, start));
    assert_eq!(ra.apexes, rb.apexes);
    assert_eq!(ra.controls, rb.controls);
    assert_eq!(a.stats.instantiated, b.stats.instantiated);
    assert_eq!(a.stats.edges, b.stats.edges);
}

#[test]
fn a_start_outside_every_domain_fails_with_no_policy() {
    let plan = plan("rough-10m", ROUGH_GOAL);
    // 5 m above the ground: far outside every energy band.
    let run = run_bhop(&plan, Apex::new(0.5, 6.0, 0.5));
    assert!(!run.reached_goal);
    assert_eq!(run.failure, Some(stride_sim::outcome::Failure::NoPolicy));
    assert_eq!(run.steps, 0);
}
