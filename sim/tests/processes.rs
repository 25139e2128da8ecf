//! The planner and the controller as real processes over iceoryx2 (issue 6's
//! faults): a controller that starts first waits; a planner killed mid-course
//! leaves the controller running on the last list, flagged stale, and a restarted
//! planner is accepted; a controller killed and restarted gets the current list at
//! once and the run continues. Every test uses its own service prefix.

mod support;

use serde_json::Value;
use std::process::{Child, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

fn prefix(test: &str) -> String {
    format!("stride-test-{}-{test}", std::process::id())
}

fn course(name: &str, length: u32) -> (String, String) {
    let path = std::env::temp_dir().join(format!("stride-proc-{}-{name}.json", std::process::id()));
    let path = path.display().to_string();
    let out = support::stride()
        .args([
            "--json",
            "course",
            "--length",
            &length.to_string(),
            "--seed",
            "3",
            "--out",
            &path,
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let g = &v["goal"];
    let goal = format!("{},{},{}", g[0], g[1], g[2]);
    (path, goal)
}

fn planner(prefix: &str, goal: &str) -> Child {
    support::stride()
        .args([
            "planner",
            "--goal",
            goal,
            "--prefix",
            prefix,
            "--max-idle-s",
            "2",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap()
}

/// A controller whose stderr lines arrive on the returned channel.
fn controller(
    prefix: &str,
    course: &str,
    goal: &str,
    start: &str,
) -> (Child, mpsc::Receiver<String>) {
    let mut c = support::stride()
        .args([
            "--json",
            "controller",
            "--terrain",
            course,
            "--goal",
            goal,
            "--prefix",
            prefix,
        ])
        .args(["--start", start, "--deadline-ms", "300", "--progress"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let rx = support::stderr_lines(&mut c);
    (c, rx)
}

fn summary(c: Child) -> Value {
    let out = c.wait_with_output().unwrap();
    assert!(out.status.success(), "controller failed");
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Waits for the `n`-th apex line; returns the last apex seen.
fn apexes(rx: &mpsc::Receiver<String>, n: usize) -> String {
    let end = Instant::now() + Duration::from_secs(60);
    let (mut seen, mut last) = (0, String::new());
    while seen < n && Instant::now() < end {
        if let Ok(l) = rx.recv_timeout(Duration::from_millis(100)) {
            if let Some(a) = l.strip_prefix("controller: apex ") {
                seen += 1;
                last = a.to_string();
            }
        }
    }
    assert_eq!(seen, n, "the controller did not get to apex {n}");
    last
}

fn kill9(c: &mut Child) {
    c.kill().unwrap();
    c.wait().unwrap();
}

/// Lets a planner leave by itself (two idle seconds), so its shared memory is
/// released; kills it if it does not.
fn stop(mut c: Child) {
    let end = Instant::now() + Duration::from_secs(6);
    while Instant::now() < end {
        if matches!(c.try_wait(), Ok(Some(_))) {
            return;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    kill9(&mut c);
    panic!("the planner did not leave after going idle");
}

#[test]
fn the_demo_runs_a_course_across_two_processes() {
    let out = support::stride()
        .args([
            "--json",
            "demo",
            "--length",
            "30",
            "--prefix",
            &prefix("demo"),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["reached_goal"], true, "{v}");
    assert_eq!(v["processes"], 2);
    // One list answering every apex, and the first; an apex whose answer missed
    // its deadline (a loaded machine) went on with the last list, counted as a
    // stale wait, so each apex is one or the other.
    assert!(
        v["list_versions"].as_u64().unwrap() + v["stale_waits"].as_u64().unwrap()
            > v["steps"].as_u64().unwrap(),
        "{v}"
    );
}

#[test]
fn the_slip_demo_reaches_the_goal_on_the_shared_list() {
    // The planner plans with the SLIP adjustments, the controller process runs
    // the SLIP with its foothold-aware deadbeat: a controller without the
    // adjustments would refuse the lists (another fingerprint) and never start.
    let out = support::stride()
        .args(["--json", "demo", "--length", "20", "--model", "slip"])
        .args(["--prefix", &prefix("demo-slip")])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["reached_goal"], true, "{v}");
    assert!(v["steps"].as_u64().unwrap() > 5, "{v}");
}

#[test]
fn a_controller_started_before_the_planner_waits_then_runs() {
    let p = prefix("early");
    let (course, goal) = course("early", 20);
    let (c, rx) = controller(&p, &course, &goal, "0.3,1.5,0.5");
    // From the moment it waits (subscribed), so a controller slow to start on a
    // loaded machine still waits the full 800 ms.
    let end = Instant::now() + Duration::from_secs(60);
    while Instant::now() < end {
        if let Ok(l) = rx.recv_timeout(Duration::from_millis(100)) {
            if l.contains("waiting for the planner") {
                break;
            }
        }
    }
    std::thread::sleep(Duration::from_millis(800));
    let pl = planner(&p, &goal);
    let v = summary(c);
    stop(pl);
    assert_eq!(v["reached_goal"], true, "{v}");
    assert!(v["first_list_ms"].as_f64().unwrap() >= 700.0, "{v}");
    let _ = std::fs::remove_file(course);
}

#[test]
fn a_killed_planner_leaves_the_controller_on_its_last_list_and_a_restarted_one_is_accepted() {
    let p = prefix("planner-kill");
    let (course, goal) = course("planner-kill", 40);
    let mut pl = planner(&p, &goal);
    let (c, rx) = controller(&p, &course, &goal, "0.3,1.5,0.5");
    apexes(&rx, 5);
    kill9(&mut pl);
    // The controller goes on with the last list while it covers the robot (each
    // apex now waits out its deadline); then a new planner takes over.
    apexes(&rx, 1);
    let pl = planner(&p, &goal);
    let v = summary(c);
    stop(pl);
    assert_eq!(v["reached_goal"], true, "{v}");
    assert!(v["stale_waits"].as_u64().unwrap() >= 1, "{v}");
    let _ = std::fs::remove_file(course);
}

#[test]
fn a_killed_controller_restarted_gets_the_current_list_at_once() {
    let p = prefix("controller-kill");
    let (course, goal) = course("controller-kill", 30);
    let pl = planner(&p, &goal);
    let (mut c, rx) = controller(&p, &course, &goal, "0.3,1.5,0.5");
    let at = apexes(&rx, 8);
    kill9(&mut c);
    // Restarted where the robot is: the planner's list is there at once (history).
    let (c, _rx) = controller(&p, &course, &goal, &at);
    let v = summary(c);
    stop(pl);
    // The restarted controller sends no apex and no patch before it has a list,
    // so the planner publishes nothing new for it: only the service's history can
    // have given it one, and without it the run would fail after --startup-s.
    assert_eq!(v["reached_goal"], true, "{v}");
    let _ = std::fs::remove_file(course);
}
