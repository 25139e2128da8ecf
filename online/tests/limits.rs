//! Issue 14 (over IPC, in-process half): a bad patch never costs the good ones
//! beside it, patches outside the limits are refused with their reason, and an
//! apex the robot cannot have reached (a glitch) never costs known ground.

use stride_core::control::StrideController;
use stride_core::model::Apex;
use stride_core::terrain::{Region, Terrain};
use stride_online::batch::{apply_patches, PatchRefusal};
use stride_online::runtime::{Event, Runtime, RuntimeConfig};
use stride_online::sensing::patch_of;
use stride_online::{OnlineConfig, OnlineError, OnlinePlanner, PatchError, TerrainPatch};

const GOAL: Apex = Apex::new(9.5, 1.3, 0.0);

fn course() -> Terrain {
    Terrain::builtin("rough-10m").unwrap()
}

fn planner() -> OnlinePlanner {
    OnlinePlanner::new(OnlineConfig::default(), GOAL).unwrap()
}

fn ground(p: &OnlinePlanner) -> Vec<(u64, u64, u64)> {
    p.terrain()
        .map(|t| {
            t.regions()
                .iter()
                .map(|r| (r.from.to_bits(), r.to.to_bits(), r.height.to_bits()))
                .collect()
        })
        .unwrap_or_default()
}

fn malformed() -> TerrainPatch {
    TerrainPatch {
        from: 2.0,
        to: 3.0,
        stamp: 1,
        regions: vec![Region::new(2.0, f64::NAN, 0.0)],
    }
}

/// Whether the deployed list has a policy for `z` (Fig. 8's selection).
fn answers(p: &OnlinePlanner, z: Apex) -> bool {
    StrideController::new(&p.snapshot()).select(z).is_some()
}

#[test]
fn a_good_patch_beside_a_bad_one_reaches_the_map() {
    let t = course();
    let good = patch_of(&t, 0.0, 3.0, 1);
    let far = patch_of(&t, 0.0, 3.0, 1);
    let far = TerrainPatch {
        from: far.from + 1e12,
        to: far.to + 1e12,
        ..far
    };
    let long = TerrainPatch {
        from: 0.0,
        to: 1e5,
        stamp: 1,
        regions: vec![],
    };
    let batch = vec![malformed(), good.clone(), far, long];
    let mut p = planner();
    let out = apply_patches(&mut p, &batch);
    assert_eq!(out.applied, 1);
    let reasons: Vec<_> = out.refused.iter().map(|(i, e)| (*i, e.clone())).collect();
    assert!(matches!(
        reasons[0],
        (0, PatchRefusal::Malformed(PatchError::Region { .. }))
    ));
    assert!(matches!(reasons[1], (2, PatchRefusal::Coordinate { .. })));
    assert!(matches!(reasons[2], (3, PatchRefusal::Length { .. })));
    let mut alone = planner();
    alone.update(std::slice::from_ref(&good)).unwrap();
    assert_eq!(ground(&p), ground(&alone));
    assert!(!ground(&p).is_empty());

    // The in-process runtime follows the same rule.
    let rt = Runtime::new(planner(), RuntimeConfig::default());
    let h = rt.handle();
    assert!(h.send(Event::Patch(malformed())));
    assert!(h.send(Event::Patch(good)));
    let running = rt.start();
    let (q, stats) = running.stop();
    assert_eq!(ground(&q), ground(&alone));
    assert_eq!(stats.errors.len(), 1, "{:?}", stats.errors);
}

#[test]
fn a_patch_far_from_what_the_planner_knows_is_refused() {
    let t = course();
    let mut p = planner();
    assert_eq!(
        apply_patches(&mut p, &[patch_of(&t, 0.0, 3.0, 1)]).applied,
        1
    );
    let far = TerrainPatch {
        from: 500.0,
        to: 503.0,
        stamp: 2,
        regions: vec![Region::new(500.0, 503.0, 0.0)],
    };
    let out = apply_patches(&mut p, &[far]);
    assert!(
        matches!(out.refused[..], [(0, PatchRefusal::Reach { .. })]),
        "{:?}",
        out.refused
    );
    // Ground next to the known ground is taken.
    assert_eq!(
        apply_patches(&mut p, &[patch_of(&t, 3.0, 6.0, 1)]).applied,
        1
    );
}

/// The sequences: an apex at 10¹², or at 5 then back at 0.3, left every
/// later list empty. Now the glitch is refused and nothing known is lost.
#[test]
fn a_glitching_apex_costs_no_ground() {
    let t = course();
    let mut p = planner();
    let start = Apex::new(0.3, 1.5, 0.5);
    p.update(&[patch_of(&t, -1.0, 10.5, 1)]).unwrap();
    p.apex(start).unwrap();
    let known = ground(&p);
    assert!(answers(&p, start));
    assert!(matches!(
        p.apex(Apex::new(1e12, 1.5, 0.5)),
        Err(OnlineError::ApexRange { .. })
    ));
    assert!(matches!(
        p.apex(Apex::new(5.0, 1.5, 0.5)),
        Err(OnlineError::ApexJump { .. })
    ));
    p.apex(start).unwrap();
    p.update(&[patch_of(&t, 0.0, 3.0, 2)]).unwrap();
    assert_eq!(ground(&p), known);
    assert!(answers(&p, start));
}

/// A robot really moved (two apexes agree) is followed, and ground behind it
/// sent again is taken, even behind where the planner had retired.
#[test]
fn a_confirmed_relocation_is_followed_both_ways() {
    let t = course();
    let mut p = planner();
    p.update(&[patch_of(&t, -1.0, 10.5, 1)]).unwrap();
    p.apex(Apex::new(0.3, 1.5, 0.5)).unwrap();
    let far = Apex::new(7.0, 1.5, 0.5);
    assert!(p.apex(far).is_err());
    p.apex(far).unwrap();
    assert_eq!(p.robot(), Some(far));
    assert!(p.known().floor() > 0.3, "ground behind 7 m was retired");
    let back = Apex::new(0.3, 1.5, 0.5);
    assert!(p.apex(back).is_err());
    p.apex(back).unwrap();
    p.update(&[patch_of(&t, -1.0, 4.0, 2)]).unwrap();
    assert!(answers(&p, back));
}
