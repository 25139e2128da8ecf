//! The online planner's central invariant: revealing a terrain in patches, in any
//! order and with repeats, ends in the same policies, prepares facts and goal
//! policies as planning the whole terrain at once (`Plan::build`), the same costs
//! as an online planner fed the whole terrain in one patch, and costs that are the
//! true stride counts (checked against a from-scratch shortest path).

use proptest::prelude::*;
use std::collections::{BTreeMap, BTreeSet, HashMap, VecDeque};
use stride_core::control::StrideController;
use stride_core::model::Apex;
use stride_core::plan::Plan;
use stride_core::policy::{PolicyId, SituatedId};
use stride_core::terrain::Terrain;
use stride_online::sensing::patch_of;
use stride_online::{OnlineConfig, OnlinePlanner, TerrainPatch};

/// Content identity of a situated policy: (segment index, template).
type SKey = (i64, usize);
/// Content identity of an instance: its situated policy and its target's.
type IKey = (SKey, Option<SKey>);

#[derive(Debug, PartialEq)]
struct Picture {
    situated: BTreeMap<SKey, u64>,
    instances: BTreeMap<IKey, [u64; 4]>,
    facts: BTreeSet<(IKey, SKey)>,
}

fn skey(s: &stride_core::policy::SituatedPolicy) -> SKey {
    (s.segment().index(), s.template())
}

fn picture<'a>(
    situated: &'a slotmap::SlotMap<SituatedId, stride_core::policy::SituatedPolicy>,
    instantiated: &'a slotmap::SlotMap<PolicyId, stride_core::policy::InstantiatedPolicy>,
    prepared_by: impl Fn(PolicyId) -> Vec<SituatedId>,
) -> (Picture, HashMap<PolicyId, IKey>) {
    let ikey = |a: PolicyId| {
        let i = &instantiated[a];
        (
            skey(&situated[i.situated]),
            i.target.map(|t| skey(&situated[t])),
        )
    };
    let mut keys = HashMap::new();
    let mut p = Picture {
        situated: situated
            .values()
            .map(|s| (skey(s), s.segment().edge_distance().to_bits()))
            .collect(),
        instances: BTreeMap::new(),
        facts: BTreeSet::new(),
    };
    for (a, i) in instantiated {
        let k = ikey(a);
        keys.insert(a, k);
        let bits = [i.goal.y, i.goal.z, i.goal.ydot, i.safety].map(f64::to_bits);
        assert!(
            p.instances.insert(k, bits).is_none(),
            "one instance per pair"
        );
        for s in prepared_by(a) {
            p.facts.insert((k, skey(&situated[s])));
        }
    }
    (p, keys)
}

fn online_picture(o: &OnlinePlanner) -> (Picture, HashMap<PolicyId, IKey>) {
    picture(o.situated(), o.instantiated(), |a| {
        o.graph().prepared_by(a).collect()
    })
}

fn costs(o: &OnlinePlanner) -> BTreeMap<IKey, u64> {
    let (_, keys) = online_picture(o);
    keys.iter()
        .map(|(a, k)| (*k, o.cost(*a).to_bits()))
        .collect()
}

/// Strides to the goal by a breadth-first search from the goal policies over the
/// expanded relation, written independently of the planner's repair.
fn bfs_costs(o: &OnlinePlanner) -> BTreeMap<IKey, u64> {
    let (_, keys) = online_picture(o);
    let mut cost: HashMap<PolicyId, f64> = HashMap::new();
    let mut queue: VecDeque<PolicyId> = o.goal_policies().collect();
    for &g in &queue {
        cost.insert(g, 0.0);
    }
    // preparers of an instance b: every a with goal(a) in D(situated(b)).
    while let Some(b) = queue.pop_front() {
        let s = o.instantiated()[b].situated;
        for a in o.graph().preparers_of(s) {
            if !cost.contains_key(&a) {
                cost.insert(a, cost[&b] + 1.0);
                queue.push_back(a);
            }
        }
    }
    keys.iter()
        .map(|(a, k)| (*k, cost.get(a).copied().unwrap_or(f64::INFINITY).to_bits()))
        .collect()
}

fn config(provisional: bool) -> OnlineConfig {
    OnlineConfig {
        provisional_goals: provisional,
        retire: false,
        ..OnlineConfig::default()
    }
}

/// The first `metres` of rough-10m (so each case plans quickly).
fn course(metres: f64) -> Terrain {
    let t = Terrain::builtin("rough-10m").unwrap();
    let p = patch_of(&t, 0.0, metres, 0);
    Terrain::new(p.regions).unwrap()
}

/// A goal on the course (on the platform [2.6, 3.2] at 0.25 m).
const GOAL: Apex = Apex::new(2.9, 1.55, 0.0);
/// A goal beyond what is revealed: every cost rests on the frontier's provisional goals.
const FAR_GOAL: Apex = Apex::new(9.5, 1.3, 0.0);

fn reveal(cfg: OnlineConfig, patches: &[TerrainPatch]) -> OnlinePlanner {
    reveal_towards(cfg, GOAL, patches)
}

fn reveal_towards(cfg: OnlineConfig, goal: Apex, patches: &[TerrainPatch]) -> OnlinePlanner {
    let mut o = OnlinePlanner::new(cfg, goal).unwrap();
    for p in patches {
        o.update(std::slice::from_ref(p)).unwrap();
    }
    o
}

/// Patches cut at `cuts` (fractions of the course), in the order `order`, each
/// possibly followed by a repeat of an earlier one.
fn patches(t: &Terrain, cuts: &[f64], order: &[usize], repeats: &[bool]) -> Vec<TerrainPatch> {
    let (a, b) = t.span();
    let mut pts: Vec<f64> = cuts.iter().map(|c| a + c * (b - a)).collect();
    pts.push(a - 0.5);
    pts.push(b + 0.5);
    pts.sort_by(f64::total_cmp);
    pts.dedup();
    let pieces: Vec<TerrainPatch> = pts.windows(2).map(|w| patch_of(t, w[0], w[1], 1)).collect();
    let mut idx: Vec<usize> = (0..pieces.len()).collect();
    // A permutation from `order`.
    for (i, o) in order.iter().enumerate().take(idx.len()) {
        let n = idx.len();
        idx.swap(i % n, o % n);
    }
    let mut out = Vec::new();
    for (n, &i) in idx.iter().enumerate() {
        out.push(pieces[i].clone());
        if repeats.get(n).copied().unwrap_or(false) {
            out.push(pieces[idx[n / 2]].clone());
        }
    }
    out
}

#[test]
fn whole_terrain_at_once_matches_the_static_planner() {
    let t = course(5.0);
    let cfg = config(false);
    let plan = Plan::build(cfg.plan.clone(), t.clone(), GOAL).unwrap();
    let (want, _) = picture(&plan.situated, &plan.instantiated, |a| {
        plan.graph.prepared_by(a).collect()
    });
    let o = reveal(cfg, &[patch_of(&t, -1.0, 5.0, 1)]);
    let (got, _) = online_picture(&o);
    assert_eq!(got.situated, want.situated);
    assert_eq!(got.instances.len(), want.instances.len());
    assert_eq!(got.instances, want.instances);
    assert_eq!(got.facts, want.facts);
    assert_eq!(costs(&o), bfs_costs(&o));
    assert!(o.goal_policies().count() > 0);
}

/// With `d_e` not capped (as the static planner), a patch changes the edge
/// distance of every segment on its flat run: the update must reach them all (and
/// keep its slot range finite) to end as the static plan.
#[test]
fn uncapped_edge_distance_in_patches_matches_the_static_planner() {
    let t = course(5.0);
    let mut cfg = config(false);
    cfg.plan.edge_distance_cap = None;
    let plan = Plan::build(cfg.plan.clone(), t.clone(), GOAL).unwrap();
    let (want, _) = picture(&plan.situated, &plan.instantiated, |a| {
        plan.graph.prepared_by(a).collect()
    });
    let o = reveal(cfg, &patches(&t, &[0.3, 0.55, 0.8], &[2, 0, 3, 1], &[true]));
    let (got, _) = online_picture(&o);
    assert_eq!(got.situated, want.situated);
    assert_eq!(got.instances, want.instances);
    assert_eq!(got.facts, want.facts);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    #[test]
    fn revealing_in_patches_in_any_order_equals_revealing_at_once(
        cuts in proptest::collection::vec(0.0f64..1.0, 1..6),
        order in proptest::collection::vec(0usize..16, 8),
        repeats in proptest::collection::vec(any::<bool>(), 8),
        far in any::<bool>(),
    ) {
        let t = course(5.0);
        let goal = if far { FAR_GOAL } else { GOAL };
        let (a, b) = t.span();
        let whole = reveal_towards(config(true), goal, &[patch_of(&t, a - 0.5, b + 0.5, 1)]);
        let parts = reveal_towards(config(true), goal, &patches(&t, &cuts, &order, &repeats));
        let (a, _) = online_picture(&whole);
        let (b, _) = online_picture(&parts);
        prop_assert_eq!(&a, &b);
        prop_assert_eq!(costs(&whole), costs(&parts));
        // The controller selects the same policy for the same state.
        let (sa, sb) = (whole.snapshot(), parts.snapshot());
        let key_a: HashMap<PolicyId, IKey> = online_picture(&whole).1;
        let key_b: HashMap<PolicyId, IKey> = online_picture(&parts).1;
        let mut selected = 0;
        for i in 0..400 {
            let z = Apex::new(0.1 + 3.8 * (i as f64 * 0.618).fract(), 1.1 + 0.5 * (i as f64 * 0.377).fract(), -0.2 + 1.2 * (i as f64 * 0.131).fract());
            let (x, y) = (StrideController::new(&sa).select(z), StrideController::new(&sb).select(z));
            prop_assert_eq!(x.map(|s| key_a[&s.policy]), y.map(|s| key_b[&s.policy]));
            selected += usize::from(x.is_some());
        }
        prop_assert!(selected > 0);
    }
}

#[test]
fn a_correction_matches_planning_the_corrected_terrain() {
    let t = course(5.0);
    // First a wrong picture: the step [1.2, 1.8] 8 cm higher, then the correction.
    let mut wrong: Vec<_> = t.regions().to_vec();
    for r in &mut wrong {
        if r.from >= 1.0 && r.to <= 1.8 {
            r.height += 0.08;
        }
    }
    let wrong = Terrain::new(wrong).unwrap();
    let mut o = OnlinePlanner::new(config(false), GOAL).unwrap();
    o.update(&[patch_of(&wrong, -0.5, 4.5, 1)]).unwrap();
    let r = o.update(&[patch_of(&t, 0.9, 1.9, 2)]).unwrap();
    assert!((r.changed_metres - 0.6).abs() < 1e-9, "{r:?}");
    let fresh = reveal(config(false), &[patch_of(&t, -0.5, 4.5, 1)]);
    assert_eq!(online_picture(&o).0, online_picture(&fresh).0);
    assert_eq!(costs(&o), costs(&fresh));
    assert_eq!(costs(&o), bfs_costs(&o));
}

/// The controller's guarantee, online: every deployed policy that is not a goal
/// policy has its goal in the domain of a situated policy of cost exactly one less
/// (a deployed one, or a frontier policy holding that provisional cost).
#[test]
fn every_deployed_goal_lies_in_a_domain_of_lower_cost() {
    let t = course(5.0);
    for goal in [GOAL, FAR_GOAL] {
        let o = reveal_towards(config(true), goal, &[patch_of(&t, -1.5, 3.6, 1)]);
        let mut checked = 0;
        for (key, a) in o.deployed() {
            let inst = &o.instantiated()[a];
            if inst.target.is_none() {
                assert_eq!(key.cost(), 0.0);
                continue;
            }
            let best = o
                .graph()
                .prepared_by(a)
                .map(|s| o.situated_cost(s))
                .fold(f64::INFINITY, f64::min);
            assert_eq!(best, key.cost() - 1.0, "{inst:?}");
            // …and that domain really holds the goal.
            let s = o
                .graph()
                .prepared_by(a)
                .find(|&s| o.situated_cost(s) == best)
                .unwrap();
            let sp = &o.situated()[s];
            assert!(sp.domain_contains(&o.regions()[sp.template()], inst.goal));
            checked += 1;
        }
        assert!(checked > 100, "{checked}");
    }
}

/// Retirement: walking a robot along 40 m of generated course with the sensor
/// ahead, the live policies follow the window, not the distance.
#[test]
fn memory_follows_the_sensed_window() {
    use stride_core::terrain::generate::CourseSpec;
    let c = CourseSpec {
        length: 45.0,
        seed: 2,
        difficulty: 0.5,
    }
    .generate()
    .unwrap();
    let mut o = OnlinePlanner::new(OnlineConfig::default(), c.goal).unwrap();
    let mut live = Vec::new();
    let mut y = 0.5;
    while y < 40.0 {
        let h = c.terrain.height_at(y).unwrap_or(0.0);
        o.apex(Apex::new(y, h + 1.3, 0.5)).unwrap();
        o.update(&[patch_of(&c.terrain, y - 0.5, y + 3.0, 1)])
            .unwrap();
        live.push((y, o.live_policies()));
        y += 0.5;
    }
    let early = live
        .iter()
        .filter(|(y, _)| *y < 10.0)
        .map(|l| l.1)
        .max()
        .unwrap();
    let late = live
        .iter()
        .filter(|(y, _)| *y >= 10.0)
        .map(|l| l.1)
        .max()
        .unwrap();
    assert!(
        late as f64 <= 1.5 * early as f64,
        "early {early}, late {late}"
    );
    assert!(o.known().span().unwrap().0 > 30.0, "{:?}", o.known().span());
}
