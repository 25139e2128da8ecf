//! The same ground gives the same plan however it is split into regions (issue 14):
//! a random short course, its regions cut into touching pieces of the same height,
//! planned both ways.

use proptest::prelude::*;
use stride_core::model::Apex;
use stride_core::plan::{Plan, PlanConfig};
use stride_core::terrain::{Region, Terrain};

/// A short course: a 2.5 m start platform at 0, up to three platforms (steps of at
/// most 0.3 m, gaps of at most 0.4 m), and a 2.5 m finish platform.
fn course() -> impl Strategy<Value = Vec<Region>> {
    let platform = (0u32..=4, 6u32..=16, -3i32..=3); // gap, length (dm), height (dm)
    prop::collection::vec(platform, 0..=3).prop_map(|ps| {
        let mut regions = vec![Region::new(-1.0, 1.5, 0.0)];
        let mut at = 1.5;
        for (gap, len, h) in ps.into_iter().chain([(0, 25, 0)]) {
            at += f64::from(gap) * 0.1;
            let to = at + f64::from(len) * 0.1;
            regions.push(Region::new(at, to, f64::from(h) * 0.1));
            at = to;
        }
        regions
    })
}

/// `regions` with each one cut at the given fractions of its length (the cuts are
/// exact: each piece starts where the previous one ends, at the same height).
fn split(regions: &[Region], cuts: &[Vec<f64>]) -> Vec<Region> {
    let mut out = Vec::new();
    for (r, fractions) in regions.iter().zip(cuts.iter().cycle()) {
        let mut points: Vec<f64> = fractions
            .iter()
            .map(|f| r.from + f * (r.to - r.from))
            .filter(|&p| r.from < p && p < r.to)
            .collect();
        points.sort_by(f64::total_cmp);
        points.dedup();
        let mut from = r.from;
        for p in points.into_iter().chain([r.to]) {
            out.push(Region { from, to: p, ..*r });
            from = p;
        }
    }
    out
}

/// A deployed instance: its segment's grid index, its template and its goal.
type Deployed = (i64, usize, [f64; 3]);

/// What a plan is, for comparison: its counts (situated, instantiated, deployed)
/// and its deployed list, in order.
fn summary(plan: &Plan) -> (usize, usize, usize, Vec<Deployed>) {
    let deployed = plan
        .deployment
        .order
        .iter()
        .map(|id| {
            let p = &plan.instantiated[*id];
            let s = &plan.situated[p.situated];
            (
                s.segment().index(),
                s.template(),
                [p.goal.y, p.goal.z, p.goal.ydot],
            )
        })
        .collect();
    (
        plan.stats.situated,
        plan.stats.instantiated,
        plan.stats.deployed,
        deployed,
    )
}

fn plan(regions: Vec<Region>) -> Result<Plan, String> {
    let terrain = Terrain::new(regions).map_err(|e| e.to_string())?;
    let goal = Apex::new(terrain.span().1 - 1.0, 1.3, 0.0);
    Plan::build(PlanConfig::default(), terrain, goal).map_err(|e| e.to_string())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn splitting_regions_changes_nothing(
        regions in course(),
        cuts in prop::collection::vec(prop::collection::vec(0.0..1.0f64, 0..=6), 1..=4),
    ) {
        let pieces = split(&regions, &cuts);
        let whole = Terrain::new(regions.clone()).unwrap();
        let cut = Terrain::new(pieces.clone()).unwrap();
        // The canonical form: the pieces are joined back into the regions.
        prop_assert_eq!(cut.regions(), whole.regions());
        let (a, b) = (plan(regions), plan(pieces));
        match (&a, &b) {
            (Ok(a), Ok(b)) => {
                prop_assert!(a.stats.deployed > 0);
                prop_assert_eq!(summary(a), summary(b));
            }
            _ => prop_assert_eq!(a.err(), b.err()),
        }
    }
}

#[test]
fn a_flat_course_in_a_thousand_pieces_is_the_flat_course() {
    let whole = vec![Region::new(-1.0, 9.0, 0.0)];
    let pieces: Vec<Region> = (0..1000)
        .map(|i| {
            let to = if i == 999 {
                9.0
            } else {
                -1.0 + f64::from(i + 1) * 0.01
            };
            Region::new(-1.0 + f64::from(i) * 0.01, to, 0.0)
        })
        .collect();
    let (a, b) = (plan(whole).unwrap(), plan(pieces).unwrap());
    assert_eq!(b.terrain.regions().len(), 1);
    assert_eq!(summary(&a), summary(&b));
}
