//! The event runtime: bursts coalesce, nothing is lost when the queue is full,
//! shutdown is clean, a goal change re-chains, contradicting patches resolve as
//! documented (the later stamp wins, whatever the arrival order).

use stride_core::model::Apex;
use stride_core::terrain::{Region, Terrain};
use stride_online::runtime::{Event, Runtime, RuntimeConfig};
use stride_online::sensing::patch_of;
use stride_online::{OnlineConfig, OnlinePlanner, TerrainPatch};

const GOAL: Apex = Apex::new(2.9, 1.55, 0.0);

fn course() -> Terrain {
    let t = Terrain::builtin("rough-10m").unwrap();
    Terrain::new(patch_of(&t, -1.0, 5.0, 0).regions).unwrap()
}

fn planner(goal: Apex) -> OnlinePlanner {
    OnlinePlanner::new(
        OnlineConfig {
            retire: false,
            ..OnlineConfig::default()
        },
        goal,
    )
    .unwrap()
}

/// The deployed list by content: (segment, template, cost).
fn list_content(l: &stride_online::snapshot::PolicyList) -> Vec<(i64, usize, u64)> {
    l.entries
        .iter()
        .map(|e| {
            (
                e.situated.segment().index(),
                e.situated.template(),
                e.cost.to_bits(),
            )
        })
        .collect()
}

fn slices(t: &Terrain, n: usize) -> Vec<TerrainPatch> {
    let (a, b) = t.span();
    (0..n)
        .map(|i| {
            let w = (b - a) / n as f64;
            patch_of(t, a + i as f64 * w, a + (i + 1) as f64 * w, 1)
        })
        .collect()
}

#[test]
fn a_burst_is_one_update_and_overflow_loses_nothing() {
    let t = course();
    let mut rt = Runtime::new(planner(GOAL), RuntimeConfig { capacity: 8 });
    let mut sub = rt.subscribe();
    let h = rt.handle();
    for p in slices(&t, 40) {
        assert!(h.send(Event::Patch(p)));
    }
    let running = rt.start();
    let (planner, stats) = running.stop();
    assert_eq!(stats.terrain_updates, 1, "{stats:?}");
    assert_eq!(stats.overflowed, 32);
    assert_eq!(stats.events, 41); // 40 patches and the shutdown
    let known = planner.known().terrain().unwrap().unwrap();
    assert_eq!(known.regions(), t.regions());
    // The subscriber sees the final list, built from all 40 patches.
    let l = sub.latest().unwrap();
    assert_eq!(l.version, planner.version());
    let mut whole = self::planner(GOAL);
    whole.update(&[patch_of(&t, -1.0, 5.0, 1)]).unwrap();
    assert_eq!(list_content(l), list_content(&whole.snapshot()));
}

#[test]
fn shutdown_is_clean_and_later_sends_are_refused() {
    let rt = Runtime::new(planner(GOAL), RuntimeConfig::default());
    let h = rt.handle();
    let running = rt.start();
    let (_, stats) = running.stop();
    assert!(stats.errors.is_empty());
    assert!(!h.send(Event::Apex(GOAL)));
}

#[test]
fn a_goal_change_mid_run_rechains_from_the_new_goal() {
    let t = course();
    let mut rt = Runtime::new(planner(GOAL), RuntimeConfig::default());
    let mut sub = rt.subscribe();
    let h = rt.handle();
    let running = rt.start();
    h.send(Event::Patch(patch_of(&t, -1.0, 5.0, 1)));
    let v = sub.wait_for(1).unwrap().version;
    // A goal on the first platform.
    let new_goal = Apex::new(0.6, 1.3, 0.0);
    h.send(Event::Goal(new_goal));
    let l = sub.wait_for(v + 1).unwrap().clone();
    let (_, stats) = running.stop();
    assert!(stats.errors.is_empty(), "{:?}", stats.errors);
    assert_eq!(l.goal, new_goal);
    let goal_entries: Vec<_> = l.entries.iter().filter(|e| e.is_goal_policy).collect();
    assert!(!goal_entries.is_empty());
    // Goal policies end in the success box around the new goal.
    let tol = stride_core::plan::PlanConfig::default().goal_tolerance;
    assert!(goal_entries
        .iter()
        .all(|e| e.goal.max_abs_diff(new_goal) <= tol + 1e-12 && e.cost == 0.0));
    let mut fresh = planner(new_goal);
    fresh.update(&[patch_of(&t, -1.0, 5.0, 1)]).unwrap();
    assert_eq!(list_content(&l), list_content(&fresh.snapshot()));
}

#[test]
fn contradicting_patches_resolve_to_the_later_stamp_in_any_arrival_order() {
    let t = course();
    let mut newer = patch_of(&t, 1.0, 2.0, 5);
    for r in &mut newer.regions {
        r.height += 0.05;
    }
    let older = patch_of(&t, 1.0, 2.0, 3);
    let run = |first: &TerrainPatch, second: &TerrainPatch| {
        let mut rt = Runtime::new(planner(GOAL), RuntimeConfig::default());
        let h = rt.handle();
        let _ = rt.subscribe();
        let running = rt.start();
        h.send(Event::Patch(patch_of(&t, -1.0, 5.0, 1)));
        h.send(Event::Patch(first.clone()));
        h.send(Event::Patch(second.clone()));
        let (p, _) = running.stop();
        p.known().terrain().unwrap().unwrap()
    };
    let a = run(&newer, &older);
    let b = run(&older, &newer);
    assert_eq!(a.regions(), b.regions());
    let in_patch: Vec<&Region> = a
        .regions()
        .iter()
        .filter(|r| r.from >= 1.0 && r.to <= 2.0)
        .collect();
    assert!(!in_patch.is_empty());
    for r in in_patch {
        let truth = t.height_at(0.5 * (r.from + r.to)).unwrap();
        assert!((r.height - truth - 0.05).abs() < 1e-12, "{r:?}");
    }
}

#[test]
fn a_malformed_patch_is_reported_and_the_rest_of_its_batch_is_kept() {
    let t = course();
    let rt = Runtime::new(planner(GOAL), RuntimeConfig::default());
    let h = rt.handle();
    h.send(Event::Patch(TerrainPatch {
        from: 3.0,
        to: f64::NAN,
        stamp: 1,
        regions: vec![],
    }));
    h.send(Event::Patch(patch_of(&t, -1.0, 5.0, 1)));
    let (p, stats) = rt.start().stop();
    assert_eq!(stats.errors.len(), 1, "{:?}", stats.errors);
    assert!(stats.errors[0].contains("interval"), "{:?}", stats.errors);
    assert_eq!(p.known().terrain().unwrap().unwrap().regions(), t.regions());
}
