//! Stride prediction (`SimConfig::predict`, on by default, `--no-predict` off):
//! the controller flies the stride it is about to command on the planner's map
//! and skips policies whose stride would fail.

mod support;

use serde_json::Value;

fn run(args: &[&str]) -> Value {
    let out = support::run(args);
    assert!(
        out.status.success(),
        "stride {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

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
        let base = [
            "run",
            "--terrain",
            "rough-10m",
            "--goal",
            "9.5,1.3,0",
            "--json",
        ];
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
