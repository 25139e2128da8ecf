//! One conformance suite for every deployed list the stride controller (Fig. 8)
//! runs on: a static `Plan`, the online planner's `PolicyList` snapshot, and the
//! list as the controller process reads it from shared memory. The controller is
//! written once (`StrideController<L: DeployedList>`); what each list must get
//! right is its part of the contract: candidates, ranks, domains, ground.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use stride_core::control::{DeployedList, Selection, StrideController};
use stride_core::model::Apex;
use stride_core::plan::{Plan, PlanConfig};
use stride_core::policy::PolicyId;
use stride_core::region::Box3;
use stride_core::template::Interval;
use stride_core::terrain::Terrain;
use stride_ipc::wire::{build_list, ListController};
use stride_online::sensing::patch_of;
use stride_online::{OnlineConfig, OnlinePlanner};
use stride_tests::{plan, ROUGH_GOAL};

/// Recovery distance of the suite (the CLI's default).
const EPS: f64 = 0.1;

/// What the suite saw, for the caller's own expectations.
#[derive(Debug, Default)]
struct Seen {
    samples: usize,
    selected: usize,
    recovered: usize,
}

/// Apexes: half inside random deployed domain boxes, a quarter within `EPS` of
/// one (where recovery acts), a quarter anywhere over their hull. Seeded.
fn samples<L: DeployedList>(list: &L, n: usize, seed: u64) -> Vec<Apex> {
    let boxes: Vec<Box3> = list
        .in_order()
        .map(|c| list.situated(c).domain_box())
        .collect();
    assert!(!boxes.is_empty(), "the suite needs a non-empty list");
    let join = |a: Interval, b: Interval| Interval::new(a.lo.min(b.lo), a.hi.max(b.hi));
    let hull = boxes.iter().skip(1).fold(boxes[0], |h, b| Box3 {
        y: join(h.y, b.y),
        z: join(h.z, b.z),
        ydot: join(h.ydot, b.ydot),
    });
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let pick = |b: &Box3, w: f64, rng: &mut ChaCha8Rng| {
        Apex::new(
            rng.random_range(b.y.lo - w..=b.y.hi + w),
            rng.random_range(b.z.lo - w..=b.z.hi + w),
            rng.random_range(b.ydot.lo - w..=b.ydot.hi + w),
        )
    };
    (0..n)
        .map(|i| match i % 4 {
            0 | 1 => pick(&boxes[rng.random_range(0..boxes.len())], 0.0, &mut rng),
            2 => pick(&boxes[rng.random_range(0..boxes.len())], EPS, &mut rng),
            _ => pick(&hull, 0.0, &mut rng),
        })
        .collect()
}

/// Every candidate of the list by its policy id, from one walk of the whole list.
fn by_policy<L: DeployedList>(list: &L) -> HashMap<PolicyId, L::Candidate> {
    let mut all = HashMap::new();
    for c in list.in_order() {
        all.entry(list.policy(c)).or_insert(c);
    }
    all
}

/// The candidate of a selection.
fn candidate_of<C: Copy>(all: &HashMap<PolicyId, C>, s: &Selection) -> C {
    *all.get(&s.policy)
        .expect("a selection names a listed policy")
}

/// What recovery must pick for `z` outside every domain, by brute force over the
/// whole list: among the policies whose box meets the `EPS` box, whose margin
/// exceeds `−EPS` and whose fall from some apex within `EPS` of `z` lands on their
/// flat ground, the largest
/// margin, then the lowest rank.
fn nearest_recoverable<L: DeployedList>(list: &L, z: Apex) -> Option<(f64, u32, L::Candidate)> {
    let ground = list.known_ground()?;
    let q = Box3::around(z, EPS);
    list.in_order()
        .filter_map(|c| {
            let sp = list.situated(c);
            if !sp.domain_box().intersects(&q) {
                return None;
            }
            let m = sp.domain_margin(list.regions().get(sp.template())?, z);
            let lands = sp.descent_may_reach_its_ground(list.params(), ground, z, EPS);
            (m > -EPS && lands).then_some((m, list.rank(c), c))
        })
        .reduce(|a, b| {
            if b.0 > a.0 || (b.0 == a.0 && b.1 < a.1) {
                b
            } else {
                a
            }
        })
}

/// The suite: run on `n` seeded samples of `list`.
fn conformance<L: DeployedList>(list: &L, n: usize, seed: u64) -> Seen {
    let ctl = StrideController::new(list);
    let all = by_policy(list);
    let mut seen = Seen::default();
    for z in samples(list, n, seed) {
        seen.samples += 1;
        let sel = ctl.select(z);
        // The index lookup selects what Fig. 8's scan selects.
        assert_eq!(sel, ctl.select_by_scan(z), "index and scan differ at {z:?}");
        if let Some(s) = sel {
            seen.selected += 1;
            let c = candidate_of(&all, &s);
            assert_eq!(list.rank(c), s.rank);
            let sp = list.situated(c);
            let r = &list.regions()[sp.template()];
            assert!(
                sp.domain_box().contains(z) && r.domain_contains(sp.to_local(z)),
                "{s:?} selected at {z:?} outside its domain (41)"
            );
            let clear = |t| sp.descent_is_clear(list.params(), t, z);
            assert!(
                list.descent_ground().is_none_or(clear),
                "{s:?}: the fall from {z:?} misses"
            );
        }
        // Recovery: the selection where there is one, else the nearest domain.
        let rec = ctl.select_with_recovery(z, EPS);
        match sel {
            Some(_) => assert_eq!(rec, sel, "recovery changed a selection at {z:?}"),
            None => {
                let want = nearest_recoverable(list, z).map(|(_, _, c)| list.policy(c));
                assert_eq!(rec.map(|s| s.policy), want, "recovery at {z:?}");
                seen.recovered += usize::from(rec.is_some());
            }
        }
        for eps in [0.0, -1.0, f64::NAN] {
            assert_eq!(ctl.select_with_recovery(z, eps), sel, "eps {eps} at {z:?}");
        }
        ranked_agrees(list, &all, &ctl, z, rec);
    }
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        for z in [
            Apex::new(bad, 1.5, 0.5),
            Apex::new(0.5, bad, 0.5),
            Apex::new(0.5, 1.5, bad),
        ] {
            assert_eq!(ctl.select(z), None);
            assert_eq!(ctl.select_by_scan(z), None);
            assert_eq!(ctl.select_with_recovery(z, EPS), None);
            assert!(ctl.bhop_control(z).is_none());
        }
    }
    eprintln!("{seen:?}");
    assert!(
        seen.selected > seen.samples / 4,
        "only {} of {} samples selected a policy: the suite would mean little",
        seen.selected,
        seen.samples
    );
    seen
}

/// The controller's ranked candidates at `z`: Fig. 8's (or the recovered)
/// selection first, the domains containing `z` by rank before the near ones, each
/// domain within `EPS` of `z`, no policy twice.
fn ranked_agrees<L: DeployedList>(
    list: &L,
    by_id: &HashMap<PolicyId, L::Candidate>,
    ctl: &StrideController<'_, L>,
    z: Apex,
    rec: Option<Selection>,
) {
    let all = ctl.ranked(z, EPS);
    assert_eq!(
        all.first().copied(),
        rec,
        "ranked's first is not the selection at {z:?}"
    );
    let cands: Vec<L::Candidate> = all.iter().map(|s| candidate_of(by_id, s)).collect();
    let inside: Vec<bool> = cands.iter().map(|&c| ctl.domain_holds(c, z)).collect();
    let n_in = inside.iter().take_while(|&&i| i).count();
    assert!(
        !inside[n_in..].contains(&true),
        "a containing domain after a near one at {z:?}"
    );
    assert!(
        all[..n_in].windows(2).all(|w| w[0].rank < w[1].rank),
        "containing domains out of rank order at {z:?}"
    );
    for ((s, &c), &inside) in all.iter().zip(&cands).zip(&inside) {
        let sp = list.situated(c);
        let m = sp.domain_margin(&list.regions()[sp.template()], z);
        assert!(inside || m > -EPS, "{s:?} is {m} from {z:?}, beyond {EPS}");
        let twice = all.iter().filter(|o| o.policy == s.policy).count();
        assert_eq!(twice, 1, "{s:?} listed {twice} times at {z:?}");
    }
    assert_eq!(
        ctl.ranked(z, 0.0).len(),
        n_in,
        "eps 0 offered a near domain at {z:?}"
    );
}

fn plan_without_collision() -> Plan {
    let mut config = PlanConfig::default();
    config.policy.collision = None;
    Plan::build(config, Terrain::builtin("rough-10m").unwrap(), ROUGH_GOAL).unwrap()
}

/// The online planner's list on `rough-10m`, sensed up to `edge`.
fn online_list(edge: f64) -> stride_online::snapshot::PolicyList {
    let t = Terrain::builtin("rough-10m").unwrap();
    let mut o = OnlinePlanner::new(OnlineConfig::default(), ROUGH_GOAL).unwrap();
    o.update(&[patch_of(&t, t.span().0 - 0.5, edge, 1)])
        .unwrap();
    o.settle_all();
    o.snapshot()
}

/// Lists `a` and `b` made from one plan select, recover and steer alike.
fn same_selections<A: DeployedList, B: DeployedList>(a: &A, b: &B, n: usize, seed: u64) {
    let (ca, cb) = (StrideController::new(a), StrideController::new(b));
    let key = |s: Selection| {
        let seg = s.segment;
        (
            s.policy,
            s.rank,
            s.goal,
            seg.index(),
            s.template,
            s.is_goal_policy,
        )
    };
    let mut hits = 0;
    for z in samples(a, n, seed) {
        let sa = ca.select_with_recovery(z, EPS).map(key);
        assert_eq!(sa, cb.select_with_recovery(z, EPS).map(key), "at {z:?}");
        if let (Some(Ok((_, ua))), Some(Ok((_, ub)))) = (ca.bhop_control(z), cb.bhop_control(z)) {
            assert_eq!(ua, ub, "control at {z:?}");
            hits += 1;
        }
    }
    assert!(hits > n / 4, "only {hits} of {n} samples steered");
}

/// The plan's list as `build_list` lays it out for shared memory.
fn wire_list(plan: &Plan) -> (ListController, stride_ipc::wire::PolicyList) {
    let mut controller = ListController::new(&plan.config.policy).expect("regions");
    if plan.descent_ground().is_some() {
        controller = controller.with_terrain(plan.terrain.clone());
    }
    (controller, build_list(plan).expect("list"))
}

#[test]
fn the_shared_memory_list_conforms_and_selects_as_its_plan() {
    for p in [plan("rough-10m", ROUGH_GOAL), plan_without_collision()] {
        let (controller, list) = wire_list(&p);
        let view = controller.view(&list.header, &list.entries).expect("view");
        let shared = controller.on(view).with_known_ground(Some(&p.terrain));
        let seen = conformance(&shared, 3000, 5);
        assert!(seen.recovered > 0, "{seen:?}");
        same_selections(&p, &shared, 3000, 6);
        // Without the planner's ground the list recovers nothing.
        assert_eq!(conformance(&controller.on(view), 500, 7).recovered, 0);
    }
}

#[test]
fn a_plan_conforms() {
    let seen = conformance(&plan("rough-10m", ROUGH_GOAL), 3000, 1);
    assert!(seen.recovered > 0, "{seen:?}");
}

#[test]
fn a_plan_without_collision_pruning_conforms() {
    let p = plan_without_collision();
    assert!(p.descent_ground().is_none());
    let seen = conformance(&p, 3000, 2);
    assert!(seen.recovered > 0, "{seen:?}");
}

#[test]
fn the_online_snapshot_conforms() {
    let seen = conformance(&online_list(11.0), 3000, 3);
    assert!(seen.recovered > 0, "{seen:?}");
}

#[test]
fn a_partly_sensed_online_snapshot_conforms() {
    let seen = conformance(&online_list(4.0), 2000, 4);
    assert!(seen.recovered > 0, "{seen:?}");
}

/// Recovery takes a domain when the fall from *some* apex within `EPS` of the
/// measured one lands on its ground (`descent_may_reach_its_ground`, which
/// tries the 27 apexes of a 3 × 3 × 3 grid over the box inside the `EPS`
/// ball). Checked against sampling that box, for domains the box meets: where
/// 60 random apexes find one that lands, it must say yes in at least 99 % of
/// the cases (measured while writing this, over 40 seeds of samples: all but 1
/// of 46 195). Where it says yes, one of its grid apexes lands, by construction.
#[test]
fn recovery_lands_from_some_apex_within_eps_as_sampling_finds() {
    let p = plan("rough-10m", ROUGH_GOAL);
    let ground = p.known_ground().expect("a plan knows its ground");
    let e = EPS / 3f64.sqrt();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let (mut yes, mut no, mut found, mut missed) = (0, 0, 0, 0);
    for z in (1..=4).flat_map(|seed| samples(&p, 1500, seed)) {
        let q = Box3::around(z, EPS);
        let near: Vec<_> = (p.in_order())
            .filter(|&c| p.situated(c).domain_box().intersects(&q))
            .collect();
        if near.is_empty() {
            continue;
        }
        let sp = p.situated(near[rng.random_range(0..near.len())]);
        let says = sp.descent_may_reach_its_ground(p.params(), ground, z, EPS);
        let lands = (0..60).any(|_| {
            let w = Apex::new(
                z.y + rng.random_range(-e..=e),
                z.z + rng.random_range(-e..=e),
                z.ydot + rng.random_range(-e..=e),
            );
            sp.descent_reaches_its_ground(p.params(), ground, w)
        });
        if lands {
            found += 1;
            missed += usize::from(!says);
        }
        if says {
            yes += 1;
        } else {
            no += 1;
        }
    }
    assert!(
        yes > 50 && no > 50,
        "both outcomes seen: {yes} yes, {no} no"
    );
    assert!(
        found > 500 && missed * 100 <= found,
        "missed {missed} of {found} boxes where a sampled apex lands"
    );
}
