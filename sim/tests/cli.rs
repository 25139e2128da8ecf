//! The `stride` binary: JSON outputs carry the documented fields, and bad input
//! is refused on stderr with a non-zero exit code and a message naming the fault.

mod support;

use serde_json::Value;

fn json(args: &[&str]) -> Value {
    let out = support::run(args);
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
    let out = support::run(args);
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
    refused(&["run", "--sensor-noise", "-0.05,0.05"], "in [0, 10]");
    refused(&["sweep", "--ground-noise", "-1"], "in [0, 10]");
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

#[test]
fn merge_refuses_shards_run_with_other_planning_or_control_options() {
    let base = [
        "sweep", "--y", "0,1", "--z", "1.2,1.8", "--n", "4,3", "--json",
    ];
    let part = |k: usize, extra: &[&str]| {
        let shard = format!("{k}/2");
        let mut args = base.to_vec();
        args.extend(["--shard", &shard]);
        args.extend(extra);
        temp_file(
            &format!("opt{k}{}.json", extra.join("")),
            &json(&args).to_string(),
        )
    };
    let first = part(0, &[]);
    for extra in [
        &["--recovery", "0"][..],
        &["--pick-best", "safety"],
        &["--disturbance", "0.05,0.05,0.1"],
        &["--goal-box", "0"],
        &["--compensation", "0.5"],
        &["--body-radius", "0.08"],
    ] {
        let second = part(1, extra);
        refused(&["merge", "--json", &first, &second], "part 1");
        // The message names the option that differs.
        refused(&["merge", "--json", &first, &second], extra[0]);
        let _ = std::fs::remove_file(second);
    }
    let second = part(1, &[]);
    assert!(json(&["merge", "--json", &first, &second])["runs"].as_u64() > Some(0));
    for f in [first, second] {
        let _ = std::fs::remove_file(f);
    }
}

/// The three numbers of a JSON array, for passing back on the command line.
fn triple_arg(v: &Value) -> String {
    let a = v.as_array().expect("an array");
    assert_eq!(a.len(), 3, "three numbers: {v}");
    a.iter()
        .map(|x| x.as_f64().expect("a number").to_string())
        .collect::<Vec<_>>()
        .join(",")
}

#[test]
fn slip_return_map_and_deadbeat_round_trip() {
    // (0.45, 1.45, 0.6) is within one SLIP stride of (0, 1.5, 0.5); 0.9 m is not
    // (the longest stride there, at k_c = 5 kN/m, reaches y ≈ 0.62): that target is
    // answered with the best effort and its residual.
    let target = [0.45, 1.45, 0.6];
    let v = json(&[
        "deadbeat",
        "--model",
        "slip",
        "--from",
        "0,1.5,0.5",
        "--to",
        "0.45,1.45,0.6",
        "--ground",
        "0",
        "--json",
    ]);
    assert_eq!(v["model"], Value::String("slip".into()), "{v}");
    let u = triple_arg(&v["u"]);
    let error = v["error"].as_f64().expect("error");
    assert!(error < 1e-6, "{v}");
    let back = json(&[
        "return-map",
        "--model",
        "slip",
        "--from",
        "0,1.5,0.5",
        "--u",
        &u,
        "--ground",
        "0",
        "--json",
    ]);
    for (i, want) in target.iter().enumerate() {
        let got = back["apex"][i].as_f64().expect("apex component");
        assert!((got - want).abs() < 1e-6, "{back} vs {target:?}");
        let reached = v["reached"][i].as_f64().expect("reached component");
        assert!((reached - got).abs() < 1e-9, "{v} vs {back}");
    }
    let far = json(&[
        "deadbeat",
        "--model",
        "slip",
        "--from",
        "0,1.5,0.5",
        "--to",
        "0.9,1.45,0.6",
        "--ground",
        "0",
        "--json",
    ]);
    let far_error = far["error"].as_f64().expect("error");
    assert!(far_error > 0.1, "0.9 m is out of reach: {far}");
    let far_back = json(&[
        "return-map",
        "--model",
        "slip",
        "--from",
        "0,1.5,0.5",
        "--u",
        &triple_arg(&far["u"]),
        "--json",
    ]);
    let dist = [0.9, 1.45, 0.6]
        .iter()
        .enumerate()
        .map(|(i, w)| (far_back["apex"][i].as_f64().unwrap() - w).abs())
        .fold(0.0_f64, f64::max);
    assert!(
        (dist - far_error).abs() < 1e-9,
        "`error` is the true residual: {far} vs {far_back}"
    );
}

#[test]
fn degenerate_slip_controls_are_refused_with_a_reason() {
    let slip = |from: &str, u: &str, needle: &str| {
        refused(
            &[
                "return-map",
                "--model",
                "slip",
                "--from",
                from,
                "--u",
                u,
                "--ground",
                "0",
                "--json",
            ],
            needle,
        );
    };
    slip(
        "0,1.5,0.5",
        "0.1,0,20000",
        "spring stiffness k_c = 0 N/m is not positive",
    );
    slip("0,1.5,0.5", "0.1,20000,-5", "spring stiffness k_d = -5 N/m");
    slip("0,1.5,0.5", "1.6,20000,20000", "at or above the horizontal");
    slip("0,1.5,0.5", "-1.6,20000,20000", "|θ_td| ≥ π/2");
    // A decompression spring far too weak to carry the body (500 N/m against
    // m g = 785 N): the body sinks to the ground before the leg regains ρ0.
    slip("0,1.5,0.5", "0.1,20000,500", "the body reaches the ground");
    // Strong enough to hold the body up but not to push it back out to ρ0 (a
    // vertical bounce: 3 kN/m < 2 m g / (ρ0 − ρ_b) ≈ 6.5 kN/m): no liftoff.
    slip(
        "0,1.5,0",
        "0,20000,3000",
        "the leg does not return to its rest length",
    );
    slip("0,1.5,0.5", "0.1,20000,3000", "liftoff velocity");
    // Below the touchdown height h + ρ0 cos θ_td.
    slip("0,0.9,0.5", "0.1,20000,20000", "below the touchdown height");
}

#[test]
fn slip_sweep_runs_a_small_grid() {
    let v = json(&[
        "sweep", "--model", "slip", "--y", "0,1", "--z", "1.3,1.7", "--n", "3,3", "--json",
    ]);
    assert_eq!(v["spec"]["model"], Value::String("slip".into()), "{v}");
    assert_eq!(v["grid_points"].as_u64(), Some(9), "{v}");
    let runs = v["runs"].as_u64().expect("runs");
    let reached = v["reached"].as_u64().expect("reached");
    assert!(
        runs > 0,
        "some starts of the box lie in the SLIP plan's domain: {v}"
    );
    assert!(reached <= runs, "{v}");
    assert_eq!(
        v["outcomes"].as_array().expect("outcomes").len() as u64,
        runs,
        "{v}"
    );
    let failed: u64 = v["failures"]
        .as_object()
        .expect("failures")
        .values()
        .map(|n| n.as_u64().expect("a count"))
        .sum();
    assert_eq!(reached + failed, runs, "{v}");
}

#[test]
fn collision_pruning_is_reported_and_can_be_switched_off() {
    let with = json(&[
        "plan",
        "--terrain",
        "risers-12m",
        "--goal",
        "11,1.5,0",
        "--json",
    ]);
    let without = json(&[
        "plan",
        "--terrain",
        "risers-12m",
        "--goal",
        "11,1.5,0",
        "--no-collision-pruning",
        "--json",
    ]);
    assert!(with["pruned"]["pairs"].as_u64().unwrap() > 0, "{with}");
    assert_eq!(without["pruned"]["pairs"].as_u64().unwrap(), 0);
    assert!(with["instantiated"].as_u64().unwrap() < without["instantiated"].as_u64().unwrap());
    refused(&["plan", "--body-radius", "-1"], "--body-radius");
}

#[test]
fn on_the_risers_course_pruning_removes_every_collision() {
    let grid = [
        "sweep",
        "--terrain",
        "risers-12m",
        "--goal",
        "11,1.5,0",
        "--spacing",
        "0.1,0.1",
        "--json",
    ];
    let with = json(&grid);
    assert_eq!(
        with["failures"]["collision"],
        Value::Null,
        "{}",
        with["failures"]
    );
    assert_eq!(with["reached"], with["runs"]);
    let mut off = grid.to_vec();
    off.push("--no-collision-pruning");
    let without = json(&off);
    assert!(
        without["failures"]["collision"].as_u64().unwrap_or(0) > 0,
        "{}",
        without["failures"]
    );
}

#[test]
fn a_generated_course_is_reproducible_and_the_online_planner_crosses_it() {
    let a = temp_file("course-a.json", "");
    let b = temp_file("course-b.json", "");
    let c = temp_file("course-c.json", "");
    let info = json(&[
        "--json", "course", "--length", "30", "--seed", "4", "--out", &a,
    ]);
    assert!(info["regions"].as_u64().unwrap() > 5);
    json(&[
        "--json", "course", "--length", "30", "--seed", "4", "--out", &b,
    ]);
    json(&[
        "--json", "course", "--length", "30", "--seed", "5", "--out", &c,
    ]);
    let (ta, tb, tc) = (
        std::fs::read_to_string(&a).unwrap(),
        std::fs::read_to_string(&b).unwrap(),
        std::fs::read_to_string(&c).unwrap(),
    );
    assert_eq!(ta, tb);
    assert_ne!(ta, tc);
    let online_run = [
        "--json",
        "run",
        "--terrain",
        &a,
        "--planner",
        "online",
        "--range",
        "3",
        "--max-steps",
        "400",
    ];
    let r = json(&online_run);
    assert_eq!(r["reached_goal"], true, "{r}");
    assert_eq!(r["goal"], info["goal"]);
    let updates = r["planner_updates"].as_u64().unwrap();
    assert_eq!(
        updates,
        r["steps"].as_u64().unwrap(),
        "one update per stride"
    );
    let ms = &r["update_ms"];
    let (p50, p99, max) = (
        ms["p50"].as_f64().unwrap(),
        ms["p99"].as_f64().unwrap(),
        ms["max"].as_f64().unwrap(),
    );
    assert!(0.0 < p50 && p50 <= p99 && p99 <= max, "{ms}");
    assert!(r["peak_policies"].as_u64().unwrap() > 1000);
    // The same run again takes the same strides (timings aside).
    let again = json(&online_run);
    assert_eq!(r["apexes"], again["apexes"]);
    for f in [a, b, c] {
        let _ = std::fs::remove_file(f);
    }
}

#[test]
fn a_hazard_course_is_reproducible_and_the_planner_accepts_it() {
    let a = temp_file("hazards-a.json", "");
    let b = temp_file("hazards-b.json", "");
    let course = |out: &str| {
        json(&[
            "--json", "course", "--kind", "hazards", "--length", "30", "--seed", "3", "--out", out,
        ])
    };
    let info = course(&a);
    assert!(info["regions"].as_u64().unwrap() > 5, "{info}");
    assert_eq!(info["name"], "hazards-30m-s3");
    course(&b);
    let (ta, tb) = (
        std::fs::read_to_string(&a).unwrap(),
        std::fs::read_to_string(&b).unwrap(),
    );
    assert_eq!(ta, tb);
    assert!(
        ta.contains("stride course --kind hazards --length 30 --seed 3"),
        "the description says how to regenerate the course: {ta}"
    );
    let plan = json(&["--json", "plan", "--terrain", &a]);
    assert!(plan["segments"].as_u64().unwrap() > 0, "{plan}");
    assert!(plan["goal_policies"].as_u64().unwrap() > 0, "{plan}");
    for f in [a, b] {
        let _ = std::fs::remove_file(f);
    }
}

#[test]
fn bad_course_and_online_arguments_are_refused() {
    refused(&["course", "--length", "2"], "length");
    refused(&["course", "--difficulty", "1.5"], "difficulty");
    refused(
        &["course", "--kind", "hazards", "--difficulty", "0.5"],
        "--kind rough",
    );
    refused(
        &["course", "--kind", "hazards", "--length", "2e6"],
        "[5, 1000000]",
    );
    refused(
        &["course", "--kind", "hazards", "--length", "nan"],
        "length",
    );
    refused(&["course", "--kind", "bumpy"], "hazards");
    refused(&["run", "--planner", "online", "--range", "0"], "positive");
    refused(&["run", "--planner", "online", "--range", "nan"], "nan");
}
