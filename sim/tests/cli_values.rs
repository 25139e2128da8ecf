//! Extreme and malformed numbers on the command line (issue 14): each is refused
//! with a non-zero exit code, nothing on stdout, and a first stderr line that
//! names the option and the limit; values at the limits still work.

mod support;

use proptest::prelude::*;

/// `args` is refused: exit code not 0, stdout empty, the first stderr line an
/// error that contains every one of `needles`.
fn refused(args: &[&str], needles: &[&str]) {
    let out = support::run(args);
    assert!(!out.status.success(), "stride {args:?} should fail");
    assert!(out.stdout.is_empty(), "stdout of refused {args:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    let first = err.lines().next().unwrap_or_default();
    assert!(first.starts_with("error:"), "{args:?}: {err}");
    for n in needles {
        assert!(
            first.contains(n),
            "first stderr line of {args:?} should name {n:?}: {err}"
        );
    }
}

use support::json as accepted;

/// The corpus: the cases, then one extreme value per numeric option of
/// every subcommand (the IPC commands' options are another part's).
#[test]
fn every_extreme_value_is_refused_naming_the_option() {
    let cases: &[(&[&str], &[&str])] = &[
        (
            &["run", "--sensor-noise", "1e308,1e308", "--json"],
            &["--sensor-noise", "[0, 10]"],
        ),
        (
            &["run", "--sensor-noise", "0,1e308"],
            &["--sensor-noise", "velocity"],
        ),
        (
            &["run", "--ground-noise", "1e308"],
            &["--ground-noise", "[0, 10]"],
        ),
        (
            &[
                "run",
                "--planner",
                "online",
                "--ground-noise",
                "1e308",
                "--json",
            ],
            &["--ground-noise"],
        ),
        (&["sweep", "--sensor-noise", "1e308,0"], &["--sensor-noise"]),
        (&["run", "--wind", "-1e308"], &["--wind", "[-10, 10]"]),
        (
            &["run", "--compensation", "5"],
            &["--compensation", "[0, 1]"],
        ),
        (&["run", "--recovery", "1e308"], &["--recovery"]),
        (
            &["run", "--goal-tolerance", "inf"],
            &["--goal-tolerance", "finite"],
        ),
        (&["run", "--max-steps", "0"], &["--max-steps", "1..=100000"]),
        (
            &["run", "--max-steps", "99999999999999999999999"],
            &["--max-steps"],
        ),
        (&["run", "--start", "1e308,1.5,0.5"], &["--start", "1e6"]),
        (
            &["run", "--planner", "online", "--goal", "1e308,1.3,0"],
            &["--goal", "1e6"],
        ),
        (
            &["run", "--planner", "online", "--range", "1e308"],
            &["--range", "100"],
        ),
        (
            &["run", "--planner", "online", "--range", "0"],
            &["--range"],
        ),
        (
            &["run", "--planner", "online", "--sensor-behind", "NaN"],
            &["--sensor-behind"],
        ),
        (
            &["run", "--planner", "online", "--keep-behind", "-1"],
            &["--keep-behind"],
        ),
        (&["run", "--slip-limits", "1e308,1,1,0"], &["--slip-limits"]),
        (
            &["plan", "--body-radius", "1e308"],
            &["--body-radius", "[0, 1]"],
        ),
        (&["plan", "--body-radius", "-0.1"], &["--body-radius"]),
        (
            &["plan", "--min-goal-margin", "NaN"],
            &["--min-goal-margin", "finite"],
        ),
        (&["plan", "--goal-box", "1e9"], &["--goal-box"]),
        (&["plan", "--depth-weight", "1e308"], &["--depth-weight"]),
        (&["plan", "--disturbance", "1e308,0,0"], &["--disturbance"]),
        (&["plan", "--goal", "9.5,1e308,0"], &["--goal"]),
        (&["sweep", "--ydot0", "1e308"], &["--ydot0"]),
        (&["sweep", "--spacing", "0,0.05"], &["--spacing", "0.005"]),
        (
            &["sweep", "--y", "0,1e308", "--z", "1,2", "--n", "3,3"],
            &["--y", "1000000"],
        ),
        (
            &["sweep", "--y", "0,1", "--z", "1,2", "--n", "3,0"],
            &["--n"],
        ),
        (&["sweep", "--shard", "0/0"], &["--shard"]),
        (
            &["bench", "online", "--range", "1e308"],
            &["--range", "100"],
        ),
        (
            &["bench", "online", "--known", "1e308"],
            &["--known", "5000"],
        ),
        (&["bench", "online", "--known", "20,nan"], &["--known"]),
        (&["demo", "--length", "1e12"], &["--length", "[5, 1000000]"]),
        (&["demo", "--range", "1e308"], &["--range"]),
        (&["demo", "--difficulty", "2"], &["--difficulty"]),
        (
            &["controller", "--deadline-ms", "18446744073709551615"],
            &["--deadline-ms", "3600000"],
        ),
        (&["controller", "--startup-s", "1e9"], &["--startup-s"]),
        (&["controller", "--max-steps", "0"], &["--max-steps"]),
        (&["planner", "--heartbeat-ms", "0"], &["--heartbeat-ms"]),
        (&["planner", "--max-idle-s", "99999999"], &["--max-idle-s"]),
        (&["bench", "online", "--step", "0"], &["--step"]),
        (&["bench", "online", "--samples", "0"], &["--samples"]),
        (
            &["bench", "online", "--rebuild-at", "1e12"],
            &["--rebuild-at"],
        ),
        (&["bench", "online", "--difficulty", "2"], &["--difficulty"]),
        (&["course", "--length", "1e12"], &["--length", "1000000"]),
        (&["course", "--length", "NaN"], &["--length"]),
        (&["course", "--difficulty", "-1"], &["--difficulty"]),
        (
            &[
                "deadbeat",
                "--from",
                "0,1.3,0",
                "--to",
                "0.5,1.3,0",
                "--ground",
                "1e308",
            ],
            &["--ground"],
        ),
        (
            &["return-map", "--from", "0,1.3,0.5", "--u", "0,0,1e308"],
            &["not finite"],
        ),
        (
            &[
                "deadbeat", "--model", "slip", "--from", "0,1.3,0", "--to", "0.5,-1,0",
            ],
            &["target", "ground"],
        ),
    ];
    for (args, needles) in cases {
        refused(args, needles);
    }
}

#[test]
fn values_at_the_limits_still_work() {
    let d = accepted(&[
        "deadbeat",
        "--from",
        "0,1.5,0.5",
        "--to",
        "0.4,1.5,0.5",
        "--model",
        "slip",
        "--json",
    ]);
    assert!(d["error"].as_f64().unwrap() < 1e-5);
    let r = accepted(&[
        "return-map",
        "--from",
        "0,1.3,0.5",
        "--u",
        "0,0,1",
        "--json",
    ]);
    assert!(r["apex"].as_array().unwrap().iter().all(|v| v.is_f64()));
    let run = accepted(&[
        "run",
        "--compensation",
        "1",
        "--sensor-noise",
        "10,10",
        "--wind",
        "10",
        "--max-steps",
        "3",
        "--json",
    ]);
    // Noise this large makes the run fail, but as a run, not as a refusal.
    assert_eq!(run["reached_goal"], false);
}

/// Numeric options and their accepted interval: any finite value outside it,
/// and NaN or an infinity, is refused with the option's name.
const BOUNDED: &[(&str, &str, f64, f64)] = &[
    ("run", "--wind", -10.0, 10.0),
    ("run", "--ground-noise", 0.0, 10.0),
    ("run", "--recovery", 0.0, 10.0),
    ("run", "--compensation", 0.0, 1.0),
    ("plan", "--body-radius", 0.0, 1.0),
    ("plan", "--goal-box", 0.0, 10.0),
    ("bench", "--range", 0.0, 100.0),
    ("course", "--length", 5.0, 1e6),
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn values_outside_an_options_interval_are_refused(
        which in 0..BOUNDED.len(),
        v in prop_oneof![
            prop::num::f64::NORMAL.prop_filter("large", |v| v.abs() > 1e6),
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
        ],
    ) {
        let (cmd, opt, lo, hi) = BOUNDED[which];
        prop_assume!(!(lo..=hi).contains(&v));
        let value = format!("{v:e}");
        let mut args: Vec<&str> = if cmd == "bench" { vec!["bench", "online"] } else { vec![cmd] };
        let arg = format!("{opt}={value}");
        args.push(&arg);
        refused(&args, &[opt]);
    }
}
