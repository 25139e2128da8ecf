//! Stride prediction (`SimConfig::predict`, on by default, `--no-predict` off):
//! the controller flies the stride it is about to command on the planner's map
//! and skips policies whose stride would fail.

mod support;

use serde_json::Value;

use support::json as run;

/// `stride run` on `rough-10m` towards its standard goal, JSON out.
const ROUGH_RUN: [&str; 6] = [
    "run",
    "--terrain",
    "rough-10m",
    "--goal",
    "9.5,1.3,0",
    "--json",
];

const SLIP: [&str; 9] = [
    "run",
    "--terrain",
    "rough-10m",
    "--goal",
    "9.5,1.3,0",
    "--model",
    "slip",
    "--json",
    "--start",
];

/// A SLIP start moving towards the riser at 1.8 m, whose first-ranked policy
/// lands the toe at the riser's foot and asks for a reversal the SLIP cannot
/// make: Fig. 8's choice strikes the riser on the first stride; predicted, the
/// controller takes another candidate and reaches the goal.
#[test]
fn a_slip_stride_predicted_to_strike_a_riser_is_not_taken() {
    let start = "1.6,1.5,0.5";
    let plain = run(&[&SLIP[..], &[start, "--no-predict"]].concat());
    assert_eq!(plain["failure"], "collision", "{plain}");
    assert_eq!(plain["steps"], 1);
    let predicted = run(&[&SLIP[..], &[start]].concat());
    assert_eq!(predicted["reached_goal"], true, "{predicted}");
    assert_ne!(
        predicted["policies"][0], plain["policies"][0],
        "the first stride must use another policy"
    );
}

/// Where Fig. 8's policy is predicted to succeed and nothing has been learnt,
/// prediction changes nothing: BHop runs (whose plan guarantees the predicted
/// stride) are the same stride for stride with and without it, without
/// disturbance and under map errors (which the felt touchdown heights explain,
/// so no wind is learnt from them).
#[test]
fn prediction_leaves_guaranteed_strides_alone() {
    for noise in [&[][..], &["--ground-noise", "0.15", "--seed", "1"][..]] {
        let base = ROUGH_RUN;
        let on = run(&[&base[..], noise].concat());
        let off = run(&[&base[..], noise, &["--no-predict"]].concat());
        for key in ["apexes", "policies", "reached_goal", "failure"] {
            assert_eq!(on[key], off[key], "{key} differs with {noise:?}");
        }
        assert!(
            on["apexes"].as_array().unwrap().len() > 2,
            "{noise:?}: a run of strides"
        );
    }
}

fn estimates(r: &Value) -> Vec<f64> {
    (r["wind_estimates"].as_array().unwrap().iter())
        .map(|v| v.as_f64().unwrap())
        .collect()
}

/// The controller learns a steady wind from the strides it flies (it is never
/// told it): the estimate starts at 0 and, with an exact sensor, is within
/// 1 % of the true wind after one stride and 0.1 % after two, whatever its
/// sign. Without any disturbance there is nothing to learn: it stays 0 (to
/// rounding: the strides are flown again on level ground). Under map errors
/// it stays 0 too, because each stride is flown again onto the ground height
/// the foot felt; flown onto the map's height instead (`--no-feel-ground`), a
/// map error is taken for wind.
#[test]
fn the_wind_estimate_learns_a_steady_wind_and_nothing_else() {
    let base = ROUGH_RUN;
    for wind in [-0.2, 0.3] {
        let w = wind.to_string();
        let est = estimates(&run(&[&base[..], &["--wind", &w]].concat()));
        assert!(est.len() > 4, "{wind}: {est:?}");
        assert_eq!(est[0], 0.0, "nothing is known before the first stride");
        assert!((est[1] - wind).abs() < 0.01 * wind.abs(), "{wind}: {est:?}");
        for (k, e) in est.iter().enumerate().skip(2) {
            assert!((e - wind).abs() < 1e-3 * wind.abs(), "{wind}, {k}: {est:?}");
        }
    }
    let calm = estimates(&run(&base));
    assert!(
        calm.len() > 2 && calm.iter().all(|v| v.abs() < 1e-9),
        "{calm:?}"
    );
    let map = ["--ground-noise", "0.15", "--seed", "1"];
    let felt = estimates(&run(&[&base[..], &map].concat()));
    assert!(felt.iter().all(|v| v.abs() < 1e-6), "{felt:?}");
    let unfelt = estimates(&run(&[&base[..], &map, &["--no-feel-ground"]].concat()));
    assert!(unfelt.iter().any(|v| v.abs() > 1e-2), "{unfelt:?}");
}

/// Each stride's miss: its goal against the apex it ended at (largest
/// coordinate error, SI units).
fn misses(r: &Value) -> Vec<f64> {
    let (apexes, goals) = (
        r["apexes"].as_array().unwrap(),
        r["goals"].as_array().unwrap(),
    );
    let v = |x: &Value, i| x[i].as_f64().unwrap();
    (goals.iter().zip(&apexes[1..]))
        .map(|(g, a)| {
            (0..3)
                .map(|i| (v(g, i) - v(a, i)).abs())
                .fold(0.0, f64::max)
        })
        .collect()
}

/// The deadbeat control under a learnt wind, checked on the return map: once
/// the wind is learnt (from the second stride on), every stride the steered
/// controller flies ends within 1 mm (and 1 mm/s) of the goal it aimed at,
/// where the unsteered deadbeat control (`--no-predict`) misses every goal by
/// more than a centimetre.
#[test]
fn a_learnt_wind_is_steered_against_and_strides_end_at_their_goals() {
    let args = [
        &ROUGH_RUN[..],
        &["--wind", "-0.2", "--start", "0.3,1.5,0.5"],
    ]
    .concat();
    let steered = run(&args);
    assert_eq!(steered["reached_goal"], true, "{steered}");
    let m = misses(&steered);
    assert!(m.len() > 3, "{m:?}");
    assert!(m[1..].iter().all(|&e| e < 1e-3), "{m:?}");
    let plain = misses(&run(&[&args[..], &["--no-predict"]].concat()));
    assert!(plain.iter().all(|&e| e > 1e-2), "{plain:?}");
}

/// On narrow islands a headwind shortens every arrival, and Fig. 8's policy
/// often ends in the hole in front of an island or outside every domain; flown
/// with the learnt wind, those strides are seen to fail and another candidate is
/// taken. Over the whole global domain prediction must gain over 5 points.
#[test]
fn a_learnt_headwind_steers_clear_of_a_short_arrival() {
    let course = support::course("islands-12m");
    let args = ["sweep", "--terrain", &course, "--wind", "-0.2", "--json"];
    let on = run(&args);
    let off = run(&[&args[..], &["--no-predict"]].concat());
    let rate = |v: &Value| v["success_rate"].as_f64().unwrap();
    assert_eq!(on["runs"], off["runs"], "the same starts");
    assert!(
        rate(&on) > rate(&off) + 0.05,
        "{} against {}",
        rate(&on),
        rate(&off)
    );
}

/// Two strides ahead: from the start platform of `islands-12m` under a
/// headwind, Fig. 8's choice falls into the hole in front of the island at
/// 1.65 m after five strides (and so did a one-stride lookahead, measured while
/// writing this). Looking two strides ahead, the controller changes a stride
/// before the fatal one and reaches the goal.
#[test]
fn looking_two_strides_ahead_avoids_an_apex_every_next_stride_fails_from() {
    let course = support::course("islands-12m");
    let args = [
        "run",
        "--terrain",
        &course,
        "--goal",
        "10.4,1.3,0",
        "--wind",
        "-0.2",
        "--start",
        "-1.05,1.5,0.5",
        "--json",
    ];
    let on = run(&args);
    let off = run(&[&args[..], &["--no-predict"]].concat());
    assert_eq!(off["failure"], "hole", "{off}");
    assert_eq!(on["reached_goal"], true, "{on}");
    let (a, b) = (
        on["policies"].as_array().unwrap(),
        off["policies"].as_array().unwrap(),
    );
    let first_change = a.iter().zip(b).position(|(x, y)| x != y);
    assert!(
        first_change.is_some_and(|k| k + 1 < b.len()),
        "the lookahead changes a stride before the fatal one: {first_change:?} of {}",
        b.len()
    );
}

/// The tie-break on the map's error (`SimConfig::map_band`): on ground-noise
/// map 3 of `rough-10m`, the SLIP from `[-1.0, 1.3, 0.5]` reaches `[5.285,
/// 2.257, 1.269]` after eleven strides, where the first candidate's stride onto
/// the platform at 5.5–6.7 m (mapped off, not yet touched) is predicted safe on
/// the map but not with that platform 7.5 cm up or down; it ends outside every
/// domain. With the band the controller takes a later candidate, ranked before
/// the last stride's policy and as safe on the map, that stays safe in the
/// band, and reaches the goal; with the band off it stops there.
#[test]
fn a_stride_a_map_error_would_strand_gives_way_to_one_safe_within_the_error() {
    use rand::SeedableRng;
    use stride_core::model::Apex;
    use stride_core::terrain::Terrain;
    use stride_sim::experiment::{ModelKind, PlanOptions, RunOptions};
    use stride_sim::noise::Noise;

    let opts = RunOptions {
        model: ModelKind::Slip,
        noise: Noise {
            ground: 0.15,
            ..Noise::default()
        },
        seed: 3,
        ..RunOptions::default()
    };
    let truth = Terrain::builtin("rough-10m").unwrap();
    let goal = Apex::new(9.5, 1.3, 0.0);
    let exp = (opts.prepare(&PlanOptions::default(), truth, Some(goal), 0)).unwrap();
    let start = Apex::new(-1.0, 1.3, 0.5);
    let run = |band: f64| {
        let mut setup = exp.setup();
        setup.config.map_band = band;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        stride_sim::runner::run(&*exp.base.model, &setup, start, &mut rng)
    };
    let with = run(stride_sim::runner::DEFAULT_MAP_BAND);
    let without = run(0.0);
    assert!(with.reached_goal, "{:?}", with.failure);
    assert!(!without.reached_goal, "the band off: {:?}", without.steps);
    let first_change = (with.policies.iter().zip(&without.policies)).position(|(a, b)| a != b);
    assert_eq!(first_change, Some(11), "the twelfth stride, from that apex");
}
