//! The `stride` binary: JSON outputs carry the documented fields, and bad input
//! is refused on stderr with a non-zero exit code and a message naming the fault.

use serde_json::Value;
use std::process::{Command, Output};

fn stride(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_stride"))
        .args(args)
        .output()
        .expect("the stride binary runs")
}

fn json(args: &[&str]) -> Value {
    let out = stride(args);
    assert!(
        out.status.success(),
        "stride {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("utf-8");
    assert_eq!(
        text.trim().lines().count(),
        1,
        "expected one JSON line, got {text}"
    );
    serde_json::from_str(&text).expect("valid JSON")
}

fn refused(args: &[&str], needle: &str) {
    let out = stride(args);
    assert!(!out.status.success(), "stride {args:?} should fail");
    assert!(
        out.stdout.is_empty(),
        "nothing on stdout for a refused command"
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(needle),
        "stderr of {args:?} should mention {needle:?}: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

fn temp_file(name: &str, contents: &str) -> String {
    let p = std::env::temp_dir().join(format!("stride-cli-test-{}-{name}", std::process::id()));
    std::fs::write(&p, contents).unwrap();
    p.display().to_string()
}

#[test]
fn plan_reports_the_counts() {
    let v = json(&[
        "plan",
        "--terrain",
        "rough-10m",
        "--goal",
        "9.5,1.3,0",
        "--json",
    ]);
    for k in [
        "segments",
        "situated",
        "instantiated",
        "edges",
        "goal_policies",
        "deployed",
        "build_seconds",
    ] {
        assert!(v[k].is_number(), "missing {k}: {v}");
    }
    assert_eq!(
        v["situated"].as_u64().unwrap(),
        20 * v["segments"].as_u64().unwrap()
    );
    assert!(v["deployed"].as_u64().unwrap() <= v["instantiated"].as_u64().unwrap());
}

#[test]
fn run_reaches_the_goal_and_reports_the_trajectory() {
    let svg = std::env::temp_dir().join(format!("stride-cli-test-{}.svg", std::process::id()));
    let svg_s = svg.display().to_string();
    let v = json(&["--json", "run", "--start", "0.3,1.5,0.5", "--svg", &svg_s]);
    assert_eq!(v["reached_goal"], Value::Bool(true), "{v}");
    assert!(v["failure"].is_null());
    let steps = v["steps"].as_u64().unwrap() as usize;
    assert_eq!(v["controls"].as_array().unwrap().len(), steps);
    assert_eq!(v["apexes"].as_array().unwrap().len(), steps + 1);
    let last = &v["apexes"][steps];
    assert!((last[0].as_f64().unwrap() - 9.5).abs() < 0.05);
    let pic = std::fs::read_to_string(&svg).expect("svg written");
    assert!(pic.trim_start().starts_with("<svg") && pic.trim_end().ends_with("</svg>"));
    let _ = std::fs::remove_file(svg);
}

#[test]
fn run_from_outside_every_domain_is_no_policy() {
    let v = json(&["run", "--start", "0.5,6,0.5", "--json"]);
    assert_eq!(v["reached_goal"], Value::Bool(false));
    assert_eq!(v["failure"], Value::String("no_policy".into()));
    assert_eq!(v["steps"], 0);
}

#[test]
fn deadbeat_output_reaches_the_target_through_return_map() {
    let v = json(&[
        "deadbeat",
        "--model",
        "bhop",
        "--from",
        "0.3,1.7,0.6",
        "--to",
        "0.9,1.55,0.8",
        "--ground",
        "0.2",
        "--json",
    ]);
    let u: Vec<String> = v["u"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap().to_string())
        .collect();
    let back = json(&[
        "return-map",
        "--model",
        "bhop",
        "--from",
        "0.3,1.7,0.6",
        "--u",
        &u.join(","),
        "--ground",
        "0.2",
        "--json",
    ]);
    for (i, want) in [0.9, 1.55, 0.8].iter().enumerate() {
        assert!(
            (back["apex"][i].as_f64().unwrap() - want).abs() < 1e-9,
            "{back}"
        );
        assert!(
            (v["reached"][i].as_f64().unwrap() - want).abs() < 1e-9,
            "{v}"
        );
    }
}

#[test]
fn negative_numbers_are_accepted_in_triples() {
    use stride_core::model::{bhop, Apex, Params};
    let v = json(&[
        "return-map",
        "--from",
        "0,1.6,-0.5",
        "--u",
        "-0.1,-0.2,1.0",
        "--json",
    ]);
    let u = bhop::BhopControl::from_array([-0.1, -0.2, 1.0]);
    let want =
        bhop::apex_return_map(&Params::default(), Apex::new(0.0, 1.6, -0.5), u, 0.0).unwrap();
    for (i, w) in want.to_array().iter().enumerate() {
        assert_eq!(v["apex"][i].as_f64().unwrap(), *w);
    }
}

#[test]
fn non_finite_numbers_are_refused_everywhere() {
    refused(&["run", "--goal", "nan,1.3,0"], "finite");
    refused(&["run", "--start", "0.3,inf,0.5"], "finite");
    refused(&["plan", "--goal", "9.5,1.3"], "three");
    refused(
        &[
            "deadbeat", "--from", "0,1.5,0", "--to", "1,1.5,0", "--ground", "NaN",
        ],
        "finite",
    );
    refused(
        &["return-map", "--from", "0,1.5,0", "--u", "0,0,-inf"],
        "finite",
    );
    refused(&["sweep", "--ydot0", "inf"], "finite");
}

#[test]
fn a_goal_outside_every_feasible_region_is_refused() {
    refused(
        &["plan", "--goal", "9.5,5,0"],
        "outside every feasible goal region",
    );
    // Over the gap of rough-10m.
    refused(
        &["plan", "--goal", "3.6,1.3,0"],
        "outside every feasible goal region",
    );
}

#[test]
fn unreachable_deadbeat_and_below_ground_states_are_refused() {
    refused(
        &["deadbeat", "--from", "0,0.5,0", "--to", "0,1.5,0"],
        "below the virtual ground",
    );
    refused(
        &["return-map", "--from", "0,1.5,0", "--u", "0,0,-3"],
        "liftoff",
    );
}

#[test]
fn malformed_terrain_files_are_refused_with_the_reason() {
    let cases = [
        (
            "overlap.json",
            r#"{"regions":[{"from":0,"to":1,"height":0},{"from":0.5,"to":2,"height":0}]}"#,
            "overlaps",
        ),
        (
            "order.json",
            r#"{"regions":[{"from":2,"to":3,"height":0},{"from":0,"to":1,"height":0}]}"#,
            "region 1",
        ),
        (
            "empty.json",
            r#"{"regions":[{"from":1,"to":1,"height":0}]}"#,
            "region 0",
        ),
        ("none.json", r#"{"regions":[]}"#, "no regions"),
        (
            "field.json",
            r#"{"regions":[{"from":0,"to":1,"height":0,"colour":"red"}]}"#,
            "unknown field",
        ),
        (
            "syntax.json",
            r#"{"regions":[{"from":0,"to":1,"height":0}"#,
            "line 1",
        ),
        (
            "huge.json",
            r#"{"regions":[{"from":0,"to":1e999,"height":0}]}"#,
            "out of range",
        ),
    ];
    for (name, body, needle) in cases {
        let path = temp_file(name, body);
        refused(&["plan", "--terrain", &path], needle);
        let _ = std::fs::remove_file(path);
    }
    refused(&["plan", "--terrain", "no-such-course"], "rough-10m");
}

#[test]
fn bad_noise_arguments_are_refused() {
    refused(&["run", "--wind", "nan"], "finite");
    refused(&["run", "--sensor-noise", "0.05"], "position,velocity");
    refused(&["run", "--sensor-noise", "-0.05,0.05"], "≥ 0");
    refused(&["sweep", "--ground-noise", "-1"], "≥ 0");
    refused(&["sweep", "--shard", "3/3"], "0 <= K < N");
    refused(&["sweep", "--shard", "x"], "K/N");
}

#[test]
fn sweep_reports_outcomes_and_merge_recombines_shards() {
    let base = [
        "sweep",
        "--y",
        "0,1",
        "--z",
        "1.2,1.8",
        "--n",
        "5,4",
        "--sensor-noise",
        "0.05,0.05",
        "--seed",
        "3",
        "--json",
    ];
    let whole = json(&base);
    for k in [
        "initial_conditions",
        "reached",
        "success_rate",
        "failures",
        "outcomes",
        "seconds",
    ] {
        assert!(!whole[k].is_null(), "missing {k}");
    }
    let mut files = vec![];
    for k in 0..2 {
        let shard = format!("{k}/2");
        let mut args = base.to_vec();
        args.extend(["--shard", &shard]);
        let v = json(&args);
        files.push(temp_file(&format!("shard{k}.json"), &v.to_string()));
    }
    let mut margs = vec!["merge", "--json"];
    margs.extend(files.iter().map(String::as_str));
    let merged = json(&margs);
    assert_eq!(merged["outcomes"], whole["outcomes"]);
    assert_eq!(merged["reached"], whole["reached"]);
    for f in files {
        let _ = std::fs::remove_file(f);
    }
}
