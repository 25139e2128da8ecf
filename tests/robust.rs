//! Robust coverage (`core::robust`) against the controller's own membership test:
//! every apex of a closed δ-box lies in a domain, and in one of the box's cells.
//! (An open box may hold apexes whose fall lands off the stretch under its centre;
//! the cells do not list those domains, and the box counts as not covered.)

use rand::{Rng, SeedableRng};
use stride_core::model::Apex;
use stride_core::plan::Plan;
use stride_core::robust::CoverageMap;
use stride_tests::{plan, ROUGH_GOAL, WELL_GOAL};

/// The situated policies whose domain (with its fall, as the controller tests it)
/// holds `z`.
fn holders(plan: &Plan, z: Apex) -> Vec<stride_core::policy::SituatedId> {
    plan.situated
        .iter()
        .filter(|(_, s)| plan.domain_holds(s, z))
        .map(|(id, _)| id)
        .collect()
}

fn check(plan: &Plan, seed: u64) -> (usize, usize) {
    let map = CoverageMap::new(&plan.terrain, &plan.regions, &plan.situated);
    let delta = plan.config.disturbance;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let ids: Vec<_> = plan.instantiated.keys().collect();
    let (mut closed, mut held) = (0, 0);
    for _ in 0..400 {
        let g = plan.instantiated[ids[rng.random_range(0..ids.len())]].goal;
        let b = delta.box_around(g);
        let cells = map.cells_of(&b);
        closed += usize::from(cells.closed());
        for _ in 0..40 {
            let z = Apex::new(
                rng.random_range(b.y.lo..=b.y.hi),
                rng.random_range(b.z.lo..=b.z.hi),
                rng.random_range(b.ydot.lo..=b.ydot.hi),
            );
            if !cells.closed() {
                continue;
            }
            let h = holders(plan, z);
            held += usize::from(!h.is_empty());
            assert!(
                !h.is_empty(),
                "{z:?} in the closed δ-box of {g:?} lies in no domain"
            );
            for s in &h {
                assert!(
                    cells.cells.contains(s),
                    "{z:?} in the closed δ-box of {g:?} lies in a domain the cells miss"
                );
            }
        }
    }
    (closed, held)
}

#[test]
fn every_apex_of_a_closed_box_lies_in_one_of_its_cells() {
    let (closed, held) = check(&plan("rough-10m", ROUGH_GOAL), 1);
    // Teeth: most goals' boxes are closed, so the assertions ran on many apexes.
    assert!(closed > 150, "only {closed} of 400 boxes closed");
    assert_eq!(held, 40 * closed);
    let (closed, _) = check(&plan("well-14m", WELL_GOAL), 2);
    assert!(
        closed > 150,
        "only {closed} of 400 boxes closed on well-14m"
    );
}
