//! The deployment respects the prepares order (Fig. 7), and the controller's
//! indexed lookup agrees with Fig. 8's in-order scan.

use proptest::prelude::*;
use stride_core::control::StrideController;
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
            assert_eq!(a.goal, plan.goal);
            continue;
        }
        // Some situated policy listed strictly earlier has a domain holding this goal.
        let ok = d.first_instance.iter().any(|(s, &first)| {
            let sp = &plan.situated[s];
            (d.rank[first] as usize) < rank
                && sp.domain_contains_on(&plan.regions[sp.template], &plan.terrain, a.goal)
        });
        assert!(
            ok,
            "deployed policy at rank {rank} has no earlier policy preparing it"
        );
        // Its goal is reachable: inside its own feasible goal region (6).
        let sp = &plan.situated[a.situated];
        assert!(sp.goal_contains(&plan.regions[sp.template], a.goal));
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
    #[test]
    fn indexed_lookup_selects_what_the_scan_selects(seed in any::<u64>()) {
        use rand::{Rng, SeedableRng};
        let plan = plan("rough-10m", ROUGH_GOAL);
        let ctl = StrideController::new(&plan);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let (y0, y1) = plan.terrain.span();
        let mut inside = 0;
        for k in 0..3000 {
            // Half near deployed goals (where runs go), half anywhere.
            let z = if k % 2 == 0 {
                let id = plan.deployment.order[rng.random_range(0..plan.deployment.len())];
                let g = plan.instantiated[id].goal;
                Apex::new(g.y + rng.random_range(-0.1..0.1), g.z + rng.random_range(-0.1..0.1), g.ydot + rng.random_range(-0.1..0.1))
            } else {
                Apex::new(rng.random_range(y0..y1), rng.random_range(0.5..3.0), rng.random_range(-3.0..3.0))
            };
            let a = ctl.select(z).map(|s| s.policy);
            let b = ctl.select_by_scan(z).map(|s| s.policy);
            prop_assert_eq!(a, b, "at {:?}", z);
            inside += usize::from(a.is_some());
        }
        prop_assert!(inside > 500, "too few states inside any domain ({inside}) for the test to mean much");
    }
}

#[test]
fn non_finite_apex_selects_nothing() {
    let plan = plan("rough-10m", ROUGH_GOAL);
    let ctl = StrideController::new(&plan);
    assert!(ctl.select(Apex::new(f64::NAN, 1.5, 0.5)).is_none());
    assert!(ctl.select(Apex::new(0.5, f64::INFINITY, 0.5)).is_none());
}
