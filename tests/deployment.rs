//! The deployment respects the prepares order (Fig. 7), and robust composition
//! holds for the controller (the lookup itself: `conformance.rs`).

use proptest::prelude::*;
use stride_core::control::StrideController;
use stride_core::deploy::PickBest;
use stride_core::model::Apex;
use stride_core::plan::{BroadPhase, Plan, PlanConfig};
use stride_core::terrain::Terrain;
use stride_tests::{plan, ROUGH_GOAL};

#[test]
fn every_deployed_goal_lies_in_the_domain_of_an_earlier_policy() {
    let plan = plan("rough-10m", ROUGH_GOAL);
    let d = &plan.deployment;
    for (rank, &id) in d.order.iter().enumerate() {
        let a = &plan.instantiated[id];
        if a.target.is_none() {
            // A goal policy ends in the success box around the goal.
            assert!(a.goal.max_abs_diff(plan.goal) <= plan.config.goal_tolerance + 1e-12);
            continue;
        }
        // Some situated policy listed strictly earlier has a domain holding this goal.
        let ok = d.first_instance.iter().any(|(s, &first)| {
            let sp = &plan.situated[s];
            (d.rank[first] as usize) < rank
                && sp.domain_contains_on(&plan.regions[sp.template()], &plan.terrain, a.goal)
        });
        assert!(
            ok,
            "deployed policy at rank {rank} has no earlier policy preparing it"
        );
        // Its goal is reachable: inside its own feasible goal region (6).
        let sp = &plan.situated[a.situated];
        assert!(sp.goal_contains(&plan.regions[sp.template()], a.goal));
    }
}

#[test]
fn all_pairs_and_indexed_broad_phases_build_the_same_plan() {
    let t = Terrain::builtin("rough-10m").unwrap();
    // A shorter course keeps the quadratic baseline quick.
    let short = Terrain::new(
        t.regions()
            .iter()
            .copied()
            .filter(|r| r.to <= 5.5)
            .collect(),
    )
    .unwrap();
    let goal = Apex::new(5.2, 1.75, 0.0);
    let a = Plan::build(PlanConfig::default(), short.clone(), goal).unwrap();
    let cfg = PlanConfig {
        broad_phase: BroadPhase::AllPairs,
        ..PlanConfig::default()
    };
    let b = Plan::build(cfg, short, goal).unwrap();
    assert_eq!(a.stats.instantiated, b.stats.instantiated);
    assert_eq!(a.stats.edges, b.stats.edges);
    assert_eq!(a.stats.deployed, b.stats.deployed);
    let ga: Vec<_> = a
        .deployment
        .order
        .iter()
        .map(|&i| a.instantiated[i].goal.to_array())
        .collect();
    let gb: Vec<_> = b
        .deployment
        .order
        .iter()
        .map(|&i| b.instantiated[i].goal.to_array())
        .collect();
    assert_eq!(ga, gb);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1))]
    /// Robust sequential composition: from every apex of the δ-box around a fully
    /// covered policy's goal the controller selects a policy listed before it.
    #[test]
    fn a_fully_covered_goal_box_selects_earlier_policies(seed in any::<u64>()) {
        use rand::{Rng, SeedableRng};
        let plan = plan("rough-10m", ROUGH_GOAL);
        let ctl = StrideController::new(&plan);
        let d = &plan.deployment;
        let delta = plan.config.disturbance;
        let full: Vec<_> = d
            .first_instance
            .values()
            .copied()
            .filter(|&id| d.coverage[id] >= 1.0 && plan.instantiated[id].target.is_some())
            .collect();
        prop_assert!(full.len() > 200, "only {} fully covered policies", full.len());
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let u = |rng: &mut rand_chacha::ChaCha8Rng, c: f64, w: f64| c + rng.random_range(-w..=w);
        for _ in 0..20_000 {
            let id = full[rng.random_range(0..full.len())];
            let g = plan.instantiated[id].goal;
            let z = Apex::new(u(&mut rng, g.y, delta.y), u(&mut rng, g.z, delta.z), u(&mut rng, g.ydot, delta.ydot));
            let sel = ctl.select(z);
            prop_assert!(
                sel.is_some_and(|s| s.rank < d.rank[id]),
                "{:?} within δ of the goal of rank {} selects {:?}",
                z, d.rank[id], sel.map(|s| s.rank)
            );
        }
    }
}

/// The first instances whose δ-box, sampled on a 5³ grid, selects only earlier
/// policies, and the number of first instances.
fn sampled_robust(plan: &Plan) -> (usize, usize) {
    let ctl = StrideController::new(plan);
    let d = &plan.deployment;
    let delta = plan.config.disturbance;
    let n = 5;
    let at = |c: f64, w: f64, i: usize| c - w + 2.0 * w * i as f64 / (n - 1) as f64;
    let firsts: Vec<_> = d.first_instance.values().copied().collect();
    let robust = firsts
        .iter()
        .filter(|&&id| {
            let g = plan.instantiated[id].goal;
            plan.instantiated[id].target.is_some()
                && (0..n * n * n).all(|k| {
                    let z = Apex::new(
                        at(g.y, delta.y, k % n),
                        at(g.z, delta.z, (k / n) % n),
                        at(g.ydot, delta.ydot, k / (n * n)),
                    );
                    ctl.select(z).is_some_and(|s| s.rank < d.rank[id])
                })
        })
        .count();
    (robust, firsts.len())
}

#[test]
fn the_robust_order_covers_far_more_goal_boxes_than_the_papers() {
    // The property above is not automatic: under the paper's order (34) few
    // policies' δ-boxes lie in earlier domains; under the robust order most do.
    let robust = plan("rough-10m", ROUGH_GOAL);
    let t = Terrain::builtin("rough-10m").unwrap();
    let cfg = PlanConfig {
        pick_best: PickBest::Safety,
        ..PlanConfig::default()
    };
    let paper = Plan::build(cfg, t, ROUGH_GOAL).unwrap();
    let (r, rn) = sampled_robust(&robust);
    let (p, pn) = sampled_robust(&paper);
    eprintln!("robust order {r} of {rn}, paper's order {p} of {pn}");
    assert!(r * 2 > rn, "robust order: only {r} of {rn}");
    assert!(
        r > 3 * p,
        "robust order {r} of {rn}, paper's order {p} of {pn}"
    );
    // Every policy the deployment counts as fully covered passes the sampled test.
    assert!(r >= robust.deployment.fully_covered() - robust.goal_policies.len());
}
