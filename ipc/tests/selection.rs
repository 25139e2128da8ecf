//! The wire list's layout and its refusals. (That selection on it conforms, and
//! selects what the plan it was built from selects: `tests/conformance.rs`.)

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use stride_core::control::StrideController;
use stride_core::model::Apex;
use stride_core::plan::{Plan, PlanConfig, PolicyDefinition};
use stride_core::terrain::Terrain;
use stride_ipc::wire::{build_list, ListController, ListView, WireError, FORMAT_VERSION};

fn plan(collision: bool) -> Plan {
    let mut config = PlanConfig::default();
    if !collision {
        config.policy.collision = None;
    }
    let terrain = Terrain::builtin("rough-10m").expect("builtin course");
    Plan::build(config, terrain, Apex::new(9.5, 1.3, 0.0)).expect("plan")
}

#[test]
fn entries_are_sorted_and_the_segment_table_finds_them() {
    let plan = plan(false);
    let list = build_list(&plan).expect("list");
    let view = ListView::new(&list.header, &list.entries, None).expect("view");
    let key = |e: &stride_ipc::wire::PolicyEntry| (e.segment_index, !e.is_selectable(), e.rank);
    assert!(list.entries.windows(2).all(|w| key(&w[0]) < key(&w[1])));
    // Exactly the plan's first instances are selectable.
    let selectable = list.entries.iter().filter(|e| e.is_selectable()).count();
    assert_eq!(selectable, plan.deployment.first_instance.len());
    for e in list.entries.iter().filter(|e| e.is_selectable()) {
        let id = e.policy();
        let s = plan.instantiated[id].situated;
        assert_eq!(plan.deployment.first_instance[s], id);
    }
    let mut total = 0;
    for j in 0..list.header.segment_slots {
        let k = list.header.k0 + i64::from(j);
        let seg = view.segment(k);
        assert!(seg.iter().all(|e| e.segment_index == k));
        total += seg.len();
    }
    assert_eq!(total, list.entries.len());
    assert!(view.segment(list.header.k0 - 1).is_empty());
    for y in [0.0, 3.3, 9.9] {
        let near = view.near(y);
        assert!(view
            .selectable_near(y)
            .all(|e| e.is_selectable() && near.contains(e)));
    }
    assert!(view.near(f64::NAN).is_empty());
}

#[test]
fn a_list_from_other_templates_or_format_is_refused() {
    let plan = plan(false);
    let list = build_list(&plan).expect("list");
    let mut other = plan.config.policy.clone();
    other.templates.truncate(19);
    let controller = ListController::new(&other).expect("regions");
    let err = controller.view(&list.header, &list.entries).unwrap_err();
    assert!(matches!(err, WireError::Fingerprint { .. }), "{err}");

    let controller = ListController::new(&plan.config.policy).expect("regions");
    let mut h = list.header;
    h.format_version = FORMAT_VERSION + 1;
    let err = controller.view(&h, &list.entries).unwrap_err();
    assert!(matches!(err, WireError::FormatVersion { .. }), "{err}");
    assert!(err.to_string().contains("format version"));
    let mut h = list.header;
    h.magic = 0;
    assert!(matches!(
        controller.view(&h, &list.entries),
        Err(WireError::BadMagic { .. })
    ));
    assert!(matches!(
        controller.view(&list.header, &list.entries[1..]),
        Err(WireError::CountMismatch { .. })
    ));
    let mut h = list.header;
    h.slot_start[1] = u32::MAX;
    assert!(matches!(
        controller.view(&h, &list.entries),
        Err(WireError::SegmentTable(_))
    ));
}

#[test]
fn corrupted_headers_are_refused_or_select_without_panicking() {
    let config = PolicyDefinition::default();
    let list = stride_ipc::wire::synthetic_list(5_000, &config).expect("list");
    let controller = ListController::new(&config).expect("regions");
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let (mut refused, mut accepted) = (0, 0);
    for _ in 0..3_000 {
        let mut h = list.header;
        for _ in 0..rng.random_range(1..4) {
            match rng.random_range(0..8) {
                0 => h.k0 = rng.random_range(-2_000..2_000),
                1 => h.segment_slots = rng.random_range(0..1_100),
                2 => {
                    h.half_length =
                        [0.0, -1.0, 1e-300, 1e300, f64::NAN, 0.2][rng.random_range(0..6)]
                }
                3 => h.reach_lo = [f64::NAN, -1e300, 0.0, 3.0][rng.random_range(0..4)],
                4 => h.reach_hi = [f64::INFINITY, 1e300, -3.0, 0.5][rng.random_range(0..4)],
                5 => {
                    let j = rng.random_range(0..h.slot_start.len());
                    h.slot_start[j] = rng.random_range(0..6_000);
                }
                6 => {
                    let j = rng.random_range(0..h.slot_selectable_end.len());
                    h.slot_selectable_end[j] = rng.random_range(0..6_000);
                }
                _ => h.entry_count = rng.random_range(0..6_000),
            }
        }
        match controller.view(&h, &list.entries) {
            Err(_) => refused += 1,
            Ok(view) => {
                accepted += 1;
                for _ in 0..5 {
                    let z = Apex::new(
                        rng.random_range(-200.0..200.0),
                        rng.random_range(0.0..3.0),
                        rng.random_range(-3.0..3.0),
                    );
                    let shared = controller.on(view);
                    let ctl = StrideController::new(&shared);
                    let _ = (ctl.select(z), ctl.select_with_recovery(z, 0.1));
                }
            }
        }
    }
    assert!(
        refused > 0 && accepted > 0,
        "{refused} refused, {accepted} accepted"
    );
}

/// The list laid out for writing in place (what `build_list` and
/// `publish_prepared` write) has the header and order `index_entries` gives the
/// same entries in another order, for a static plan and for an online planner.
#[test]
fn a_prepared_list_matches_an_independent_indexing() {
    use stride_ipc::wire::{index_entries, prepare_list, PolicyListHeader, FLAG_SELECTABLE};
    let p = plan(true);
    let check = |src: &dyn stride_ipc::wire::ListSource| {
        let prepared = prepare_list(src).expect("prepare");
        let entries: Vec<_> = (0..prepared.len()).map(|i| prepared.entry(i)).collect();
        assert!(!entries.is_empty());
        let mut shuffled: Vec<_> = entries
            .iter()
            .rev()
            .map(|e| {
                let mut e = *e;
                e.flags &= !FLAG_SELECTABLE;
                e
            })
            .collect();
        // The model block as the prepared list has it; the table rebuilt.
        let mut header = PolicyListHeader {
            entry_count: 0,
            segment_slots: 0,
            k0: 0,
            reach_lo: 0.0,
            reach_hi: 0.0,
            slot_start: [0; stride_ipc::wire::SEGMENT_SLOTS + 1],
            slot_selectable_end: [0; stride_ipc::wire::SEGMENT_SLOTS],
            ..prepared.header
        };
        index_entries(&mut header, &mut shuffled).expect("index");
        assert_eq!(prepared.header, header);
        assert_eq!(entries, shuffled);
    };
    check(&p);
    let t = Terrain::builtin("rough-10m").expect("course");
    let mut o = stride_online::OnlinePlanner::new(
        stride_online::OnlineConfig::default(),
        Apex::new(9.5, 1.3, 0.0),
    )
    .expect("planner");
    o.update(&[stride_online::sensing::patch_of(&t, 0.0, 4.0, 1)])
        .expect("update");
    check(&o);
}
