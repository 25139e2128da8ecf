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

/// Where Fig. 8's policy is predicted to succeed, prediction changes nothing:
/// BHop runs (whose plan guarantees the predicted stride) are the same stride
/// for stride, with and without disturbance.
#[test]
fn prediction_leaves_guaranteed_strides_alone() {
    for noise in [
        &[][..],
        &["--wind", "-0.2"][..],
        &["--sensor-noise", "0.05,0.05", "--seed", "4"][..],
    ] {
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

/// The controller learns a steady wind from the strides it flies (it is never
/// told it): the estimate starts at 0, closes half the gap each stride, and is
/// within 1 cm/s² of the true wind after eight strides, whatever its sign.
/// Without any disturbance there is nothing to learn: it stays exactly 0.
#[test]
fn the_wind_estimate_learns_a_steady_wind_and_stays_zero_without_one() {
    let base = ROUGH_RUN;
    for wind in [-0.2, 0.3] {
        let w = wind.to_string();
        let r = run(&[&base[..], &["--wind", &w]].concat());
        let est: Vec<f64> = (r["wind_estimates"].as_array().unwrap().iter())
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert!(est.len() > 8, "{wind}: {est:?}");
        assert_eq!(est[0], 0.0, "nothing is known before the first stride");
        for k in 1..est.len() {
            let (before, now) = ((est[k - 1] - wind).abs(), (est[k] - wind).abs());
            assert!(
                now < before || now < 1e-3,
                "{wind}: not closing at stride {k}: {est:?}"
            );
            assert!(
                (before / 2.0 - now).abs() < 1e-3,
                "{wind}: not half the gap at {k}: {est:?}"
            );
        }
        assert!((est[8] - wind).abs() < 0.01, "{wind}: {est:?}");
    }
    let calm = run(&base);
    let est = calm["wind_estimates"].as_array().unwrap();
    assert!(
        est.len() > 2 && est.iter().all(|v| v.as_f64() == Some(0.0)),
        "{est:?}"
    );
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
