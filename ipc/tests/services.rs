//! The services in one process: refusals by the subscriber, the way back to the
//! planner, patches.

use std::time::Duration;

use stride_core::model::Apex;
use stride_core::plan::{PlanConfig, PolicyDefinition};
use stride_core::terrain::Region;
use stride_ipc::service::{
    now_ns, ApexMsg, IpcError, IpcOptions, PlannerInbox, PlannerLink, PolicyPublisher,
    PolicySubscriber, TerrainPatchMsg, PATCH_REGIONS,
};
use stride_ipc::wire::{config_fingerprint, synthetic_list, WireError};

fn options(test: &str) -> IpcOptions {
    IpcOptions::with_prefix(format!("s{}-{test}", std::process::id()))
}

const WAIT: Duration = Duration::from_secs(10);

fn wait_for_list(sub: &mut PolicySubscriber) -> Result<u64, IpcError> {
    for _ in 0..100 {
        if let Some(v) = sub.wait(WAIT / 100)? {
            return Ok(v);
        }
    }
    panic!("no list arrived");
}

#[test]
fn a_list_planned_with_other_templates_is_refused_and_the_held_list_kept() {
    let o = options("fingerprint");
    let config = PolicyDefinition::default();
    let mut other = config.clone();
    other.templates.pop();
    let mut publisher = PolicyPublisher::new(&o).expect("publisher");
    let mut sub =
        PolicySubscriber::new(&o, Some(config_fingerprint(&config)), WAIT).expect("subscriber");
    assert!(sub.is_stale(), "stale before anything was heard");
    let good = synthetic_list(500, &config).expect("list");
    let v = publisher.publish(&good).expect("publish");
    assert_eq!(wait_for_list(&mut sub).expect("accepted"), v);
    assert!(!sub.is_stale());
    let bad = synthetic_list(10, &other).expect("list");
    publisher.publish(&bad).expect("publish");
    let err = loop {
        match sub.wait(WAIT / 100) {
            Err(e) => break e,
            Ok(None) => continue,
            Ok(Some(v)) => panic!("accepted {v}"),
        }
    };
    assert!(
        matches!(err, IpcError::Refused(WireError::Fingerprint { .. })),
        "{err}"
    );
    assert!(err.to_string().contains("other parameters or templates"));
    assert_eq!(sub.version(), Some(v));
    let (h, e) = sub.latest().expect("held");
    assert_eq!((h.entry_count, e.len()), (500, 500));
    assert_eq!(e, &good.entries[..]);
    assert_eq!(sub.refused(), 1);
}

#[test]
fn versions_increase_and_a_late_subscriber_gets_the_history_after_update_connections() {
    let o = options("history");
    let config = PolicyDefinition::default();
    let mut publisher = PolicyPublisher::new(&o).expect("publisher");
    let list = synthetic_list(40_000, &config).expect("list");
    let mut last = 0;
    for _ in 0..5 {
        let v = publisher.publish(&list).expect("publish");
        assert!(v > last);
        last = v;
    }
    let mut sub = PolicySubscriber::new(&o, None, WAIT).expect("subscriber");
    publisher.update_connections().expect("update");
    assert_eq!(wait_for_list(&mut sub).expect("history"), last);
    let view = sub.view().expect("view");
    assert_eq!(view.entries().len(), 40_000);
    assert_eq!(view.header().list_version, last);
}

#[test]
fn apexes_and_terrain_patches_reach_the_planner_with_a_hello_first() {
    let o = options("inbox");
    let inbox = PlannerInbox::new(&o).expect("inbox");
    let _sub = PolicySubscriber::new(&o, None, WAIT).expect("subscriber");
    let link = PlannerLink::new(&o).expect("link");
    // A request, then the report of what was selected there.
    let a = ApexMsg {
        stamp_ns: now_ns(),
        list_version: 0,
        policy_id: 0,
        y: 1.0,
        z: 1.5,
        ydot: 0.5,
    };
    let report = ApexMsg {
        list_version: 7,
        policy_id: 42,
        ..a
    };
    link.send_apex(&a).expect("apex");
    link.send_apex(&report).expect("selection report");
    let regions = [
        Region {
            from: 0.0,
            to: 1.0,
            height: 0.0,
        },
        Region {
            from: 1.2,
            to: 2.0,
            height: 0.1,
        },
    ];
    let patch = TerrainPatchMsg::new(0.0, 2.0, &regions).expect("patch");
    link.send_terrain(&patch).expect("terrain");
    let mut got = inbox.wait(WAIT).expect("wait");
    for _ in 0..100 {
        if got.hello
            && !got.apexes.is_empty()
            && !got.selections.is_empty()
            && !got.patches.is_empty()
        {
            break;
        }
        let more = inbox.wait(WAIT / 100).expect("wait");
        got.hello |= more.hello;
        got.apexes.extend(more.apexes);
        got.selections.extend(more.selections);
        got.patches.extend(more.patches);
    }
    assert!(got.hello);
    assert_eq!(got.apexes, [a], "the request alone is planned on");
    assert_eq!(got.selections, [report], "the report kept apart");
    assert_eq!(got.apexes[0].apex(), Apex::new(1.0, 1.5, 0.5));
    assert_eq!(got.patches.len(), 1);
    assert_eq!(got.patches[0].regions(), regions);
    let too_many = vec![regions[0]; PATCH_REGIONS + 1];
    assert!(matches!(
        TerrainPatchMsg::new(0.0, 1.0, &too_many),
        Err(IpcError::PatchTooLarge { .. })
    ));
    assert!(inbox.take().expect("take").is_empty());
}

#[test]
fn the_controller_selects_on_the_shared_memory_slice_as_on_the_plan() {
    use stride_core::control::StrideController;
    use stride_core::plan::Plan;
    use stride_core::terrain::Terrain;
    use stride_ipc::wire::{build_list, ListController};

    let terrain = Terrain::builtin("rough-10m").expect("course");
    let plan = Plan::build(PlanConfig::default(), terrain, Apex::new(9.5, 1.3, 0.0)).expect("plan");
    let o = options("e2e");
    let mut publisher = PolicyPublisher::new(&o).expect("publisher");
    let controller = ListController::new(&plan.config.policy)
        .expect("regions")
        .with_terrain(plan.terrain.clone());
    let mut sub = PolicySubscriber::new(&o, Some(controller.fingerprint()), WAIT).expect("sub");
    let v = publisher
        .publish(&build_list(&plan).expect("list"))
        .expect("publish");
    assert_eq!(wait_for_list(&mut sub).expect("list"), v);
    let view = sub.view().expect("view");
    assert_eq!(view.entries().len(), plan.deployment.len());
    let reference = StrideController::new(&plan);
    let shared = controller.on(view);
    let on_slice = StrideController::new(&shared);
    let mut hits = 0;
    for i in 0..2_000 {
        let z = Apex::new(
            f64::from(i % 100) * 0.095,
            1.1 + f64::from(i / 100) * 0.04,
            0.5,
        );
        let got = on_slice.select(z).map(|s| s.policy);
        assert_eq!(got, reference.select(z).map(|s| s.policy), "{z:?}");
        hits += usize::from(got.is_some());
    }
    assert!(hits > 100, "{hits}");
}

#[test]
fn an_empty_list_goes_through() {
    let o = options("empty");
    let config = PolicyDefinition::default();
    let mut publisher = PolicyPublisher::new(&o).expect("publisher");
    let mut sub =
        PolicySubscriber::new(&o, Some(config_fingerprint(&config)), WAIT).expect("subscriber");
    let list = synthetic_list(0, &config).expect("list");
    let v = publisher.publish(&list).expect("publish");
    assert_eq!(wait_for_list(&mut sub).expect("accepted"), v);
    let view = sub.view().expect("view");
    assert!(view.entries().is_empty());
    let controller = stride_ipc::wire::ListController::new(&config).expect("regions");
    let shared = controller.on(view);
    let ctl = stride_core::control::StrideController::new(&shared);
    assert!(ctl.select(Apex::new(1.0, 1.5, 0.5)).is_none());
    assert!(ctl.select_by_scan(Apex::new(1.0, 1.5, 0.5)).is_none());
}

/// A burst longer than the terrain buffer is held back, not dropped: the
/// sender waits while the planner takes patches (here a thread draining slowly).
#[test]
fn a_burst_longer_than_the_terrain_buffer_loses_nothing() {
    use stride_ipc::service::TERRAIN_BUFFER;
    let o = options("burst");
    let inbox = PlannerInbox::new(&o).expect("inbox");
    let n = TERRAIN_BUFFER + 100;
    let o2 = o.clone();
    let sender = std::thread::spawn(move || {
        let link = PlannerLink::new(&o2).expect("link");
        for i in 0..n {
            let m = TerrainPatchMsg::new(i as f64, i as f64 + 1.0, &[]).unwrap();
            link.send_terrain(&m).expect("delivered");
        }
    });
    // Let the sender fill the buffer and wait, then drain.
    std::thread::sleep(Duration::from_millis(300));
    let mut got = Vec::new();
    let end = std::time::Instant::now() + WAIT;
    while got.len() < n && std::time::Instant::now() < end {
        let inb = inbox.wait(Duration::from_millis(50)).expect("inbox");
        got.extend(inb.patches.iter().map(|p| p.from));
    }
    sender.join().unwrap();
    let want: Vec<f64> = (0..n).map(|i| i as f64).collect();
    assert_eq!(got, want);
}

#[test]
fn a_name_iceoryx2_refuses_keeps_iceoryx2s_error_as_its_source() {
    // iceoryx2 reserves service names starting with "iox2://"; node names may.
    let o = IpcOptions::with_prefix(format!("iox2://{}", std::process::id()));
    let err = PolicyPublisher::new(&o).expect_err("a reserved service name");
    let IpcError::Name { name, .. } = &err else {
        panic!("expected IpcError::Name, got {err:?}");
    };
    assert!(name.ends_with("/policies"), "{name}");
    let source = std::error::Error::source(&err).expect("iceoryx2's error as the source");
    assert!(
        source
            .downcast_ref::<iceoryx2::service::service_name::ServiceNameError>()
            .is_some(),
        "source is not iceoryx2's ServiceNameError: {source:?}"
    );
}
