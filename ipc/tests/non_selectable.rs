//! "Selectable first, then the others": a list where situated policies have
//! several instances. The online planner deploys one instance per situated
//! policy, so its lists (what `stride demo` publishes) have no non-selectable
//! entries; a static plan deploys several. This source takes a static plan and
//! adds, after the first deployed instance of each situated policy, up to
//! [`EXTRA`] of its undeployed instances, ranked just after it, so that selectable and
//! non-selectable ranks interleave.

use std::collections::{HashMap, HashSet};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use stride_core::control::StrideController;
use stride_core::list_source::{ListSource, SourceEntry};
use stride_core::model::Apex;
use stride_core::plan::{Plan, PlanConfig, PolicyDefinition};
use stride_core::policy::SituatedId;
use stride_core::region::TemplateRegions;
use stride_core::terrain::Terrain;
use stride_ipc::wire::{build_list, ListController, PolicyEntry};

/// Other instances listed per situated policy at most.
const EXTRA: usize = 2;

/// A plan whose deployment also lists up to [`EXTRA`] other instances of each deployed
/// situated policy: deployed policy of rank `r` gets rank `r·(1 + extra)`,
/// its situated policy's other instances the ranks just after.
struct WithDuplicates<'a> {
    plan: &'a Plan,
    entries: Vec<SourceEntry<'a>>,
}

impl<'a> WithDuplicates<'a> {
    fn new(plan: &'a Plan) -> Self {
        let deployed: HashSet<_> = plan.deployment.order.iter().copied().collect();
        let mut others: HashMap<SituatedId, Vec<_>> = HashMap::new();
        for (id, a) in &plan.instantiated {
            let o = others.entry(a.situated).or_default();
            if !deployed.contains(&id) && o.len() < EXTRA {
                o.push((id, a));
            }
        }
        let stride = 1 + EXTRA as u32;
        let mut entries = Vec::new();
        for &id in &plan.deployment.order {
            let a = &plan.instantiated[id];
            let rank = plan.deployment.rank[id] * stride;
            let entry = |policy, instantiated, rank| SourceEntry {
                policy,
                situated_id: a.situated,
                rank,
                cost: f64::from(rank),
                situated: &plan.situated[a.situated],
                instantiated,
            };
            entries.push(entry(id, a, rank));
            if plan.deployment.first_instance.get(a.situated) != Some(&id) {
                continue;
            }
            for (k, &(other, b)) in others.get(&a.situated).into_iter().flatten().enumerate() {
                entries.push(entry(other, b, rank + 1 + k as u32));
            }
        }
        WithDuplicates { plan, entries }
    }
}

impl ListSource for WithDuplicates<'_> {
    fn policy_definition(&self) -> &PolicyDefinition {
        &self.plan.config.policy
    }
    fn regions(&self) -> &[TemplateRegions] {
        &self.plan.regions
    }
    fn goal(&self) -> Apex {
        self.plan.goal
    }
    fn entries(&self) -> Box<dyn Iterator<Item = SourceEntry<'_>> + '_> {
        // Reversed: the builder must not rely on the source's order.
        Box::new(self.entries.iter().rev().copied())
    }
}

fn plan() -> Plan {
    let terrain = Terrain::builtin("rough-10m").expect("builtin course");
    Plan::build(PlanConfig::default(), terrain, Apex::new(9.5, 1.3, 0.0)).expect("plan")
}

#[test]
fn several_instances_of_a_situated_policy_lay_out_selectable_first_and_only_the_first_is_selected()
{
    let plan = plan();
    let src = WithDuplicates::new(&plan);
    let list = build_list(&src).expect("list");
    let controller = ListController::new(&plan.config.policy)
        .expect("controller")
        .with_terrain(plan.terrain.clone());
    let view = controller.view(&list.header, &list.entries).expect("view");
    let h = &list.header;
    let non_selectable = list.entries.iter().filter(|e| !e.is_selectable()).count();
    assert!(
        non_selectable > list.entries.len() / 4,
        "only {non_selectable} of {} entries are not selectable",
        list.entries.len()
    );
    assert_eq!(
        list.entries.len() - non_selectable,
        plan.deployment.first_instance.len(),
        "one selectable entry per situated policy"
    );

    // Layout: per slot, the selectable entries first, then the others, each by rank.
    for j in 0..h.segment_slots as usize {
        let (a, m, b) = (
            h.slot_start[j] as usize,
            h.slot_selectable_end[j] as usize,
            h.slot_start[j + 1] as usize,
        );
        let k = h.k0 + j as i64;
        assert!(list.entries[a..b].iter().all(|e| e.segment_index == k));
        assert!(list.entries[a..m].iter().all(PolicyEntry::is_selectable));
        assert!(list.entries[m..b].iter().all(|e| !e.is_selectable()));
        for part in [&list.entries[a..m], &list.entries[m..b]] {
            assert!(part.windows(2).all(|w| w[0].rank < w[1].rank), "slot {j}");
        }
    }
    // Each situated policy: exactly one selectable entry, its lowest rank, the
    // deployed instance.
    let first: HashSet<_> = plan.deployment.first_instance.values().copied().collect();
    let mut lowest: HashMap<u64, (&PolicyEntry, usize)> = HashMap::new();
    for e in &list.entries {
        let l = lowest.entry(e.situated_id).or_insert((e, 0));
        if e.rank < l.0.rank {
            l.0 = e;
        }
        l.1 += usize::from(e.is_selectable());
    }
    for (sid, (l, selectable)) in &lowest {
        assert!(
            l.is_selectable(),
            "situated {sid:#x}: its lowest rank is not selectable"
        );
        assert_eq!(
            *selectable, 1,
            "situated {sid:#x}: {selectable} selectable entries"
        );
        assert!(
            first.contains(&l.policy()),
            "not its first deployed instance"
        );
    }

    // Selection: never a non-selectable entry, and what the plan's controller
    // selects (the other instances share the domain but rank after it).
    let reference = StrideController::new(&plan);
    let shared = controller.on(view);
    let on_slice = StrideController::new(&shared);
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let mut hits = 0;
    for i in 0..10_000 {
        let z = if i % 2 == 0 {
            let e = &list.entries[rng.random_range(0..list.entries.len())];
            Apex::new(
                rng.random_range(e.domain_y_lo..=e.domain_y_hi),
                rng.random_range(e.domain_z_lo..=e.domain_z_hi),
                rng.random_range(e.domain_ydot_lo..=e.domain_ydot_hi),
            )
        } else {
            Apex::new(
                rng.random_range(-1.0..10.5),
                rng.random_range(0.9..2.6),
                rng.random_range(-2.6..2.6),
            )
        };
        let got = on_slice.select(z);
        if let Some(s) = got {
            let e = view.entries().iter().find(|e| e.policy() == s.policy);
            assert!(
                e.is_some_and(PolicyEntry::is_selectable),
                "apex {z:?} selected a non-selectable entry"
            );
            hits += 1;
        }
        assert_eq!(
            got.map(|s| s.policy),
            reference.select(z).map(|s| s.policy),
            "apex {z:?}"
        );
    }
    assert!(
        hits > 2_500,
        "only {hits} of 10 000 apexes selected a policy"
    );
}
