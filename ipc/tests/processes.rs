//! Fault tests with real processes: the planner stand-in
//! ([`stride_ipc::demo::publisher`]) and the controller stand-in
//! ([`stride_ipc::demo::controller`]), killed and restarted. Every test uses its
//! own service prefix (pid + test name) and removes its dead nodes at the end.
//!
//! The processes are this test binary re-executed with `STRIDE_IPC_CHILD` set,
//! running only the `child` test (which is a no-op otherwise): no binary target
//! is needed, so the workspace keeps a single `cargo run` binary.
//!
//! No timing is asserted: waits have a generous deadline only so that a broken
//! build fails instead of hanging.

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

use stride_ipc::service::IpcOptions;

const PUBLISHER: &str = "publisher";
const CONTROLLER: &str = "controller";
const CHILD_ROLE: &str = "STRIDE_IPC_CHILD";
const CHILD_ARGS: &str = "STRIDE_IPC_CHILD_ARGS";

/// In a re-executed child: runs the stand-in named by `STRIDE_IPC_CHILD` and
/// exits. In the normal test run: does nothing.
#[test]
fn child() {
    let Ok(role) = std::env::var(CHILD_ROLE) else {
        return;
    };
    let args: Vec<String> = std::env::var(CHILD_ARGS)
        .unwrap_or_default()
        .split('\u{1f}')
        .filter(|a| !a.is_empty())
        .map(String::from)
        .collect();
    let mut out = std::io::stdout();
    // Ends the harness's unterminated "test child ... " line.
    println!();
    let r = match role.as_str() {
        PUBLISHER => stride_ipc::demo::publisher(&args, &mut out),
        CONTROLLER => stride_ipc::demo::controller(&args, &mut out),
        _ => Err(format!("unknown role {role}").into()),
    };
    if let Err(e) = r {
        eprintln!("{role}: {e}");
        std::process::exit(1);
    }
    std::process::exit(0);
}
const DEADLINE: Duration = Duration::from_secs(60);

fn prefix(test: &str) -> String {
    format!("t{}-{test}", std::process::id())
}

struct Proc {
    name: &'static str,
    child: Child,
    lines: Receiver<String>,
    seen: Vec<String>,
}

impl Proc {
    fn spawn(role: &str, name: &'static str, args: &[&str]) -> Proc {
        let exe = std::env::current_exe().expect("test executable");
        let mut child = Command::new(exe)
            .args(["--exact", "child", "--nocapture", "--test-threads", "1"])
            .env(CHILD_ROLE, role)
            .env(CHILD_ARGS, args.join("\u{1f}"))
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .unwrap_or_else(|e| panic!("spawning the {role}: {e}"));
        let out = child.stdout.take().expect("piped stdout");
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            for line in BufReader::new(out).lines() {
                let Ok(line) = line else { break };
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        let mut p = Proc {
            name,
            child,
            lines: rx,
            seen: Vec::new(),
        };
        p.expect(|l| l == "ready");
        p
    }

    /// The next line satisfying `pred` (earlier lines are kept in `seen`).
    fn expect(&mut self, pred: impl Fn(&str) -> bool) -> String {
        let start = Instant::now();
        loop {
            let left = DEADLINE.saturating_sub(start.elapsed());
            match self.lines.recv_timeout(left) {
                Ok(l) => {
                    self.seen.push(l.clone());
                    if pred(&l) {
                        return l;
                    }
                }
                Err(RecvTimeoutError::Timeout) | Err(RecvTimeoutError::Disconnected) => panic!(
                    "{}: expected line not seen; output so far:\n{}",
                    self.name,
                    self.seen.join("\n")
                ),
            }
        }
    }

    /// Collects lines until the process exits.
    fn finish(&mut self) -> Vec<String> {
        while let Ok(l) = self.lines.recv_timeout(DEADLINE) {
            self.seen.push(l);
        }
        let _ = self.child.wait();
        self.seen.clone()
    }

    fn kill9(&mut self) {
        let _ = self.child.kill(); // SIGKILL on Unix
        let _ = self.child.wait();
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        self.kill9();
    }
}

fn field(line: &str, i: usize) -> u64 {
    line.split(' ')
        .nth(i)
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no number {i} in {line:?}"))
}

fn starts(p: &'static str) -> impl Fn(&str) -> bool {
    move |l: &str| l.starts_with(p)
}

/// Removes what the processes of a prefix left behind when dropped, also when
/// the test fails; create it before the processes so it is dropped after them.
struct Janitor(String);

impl Drop for Janitor {
    fn drop(&mut self) {
        let _ = IpcOptions::with_prefix(&self.0).cleanup_dead_nodes();
    }
}

/// Removes what the killed processes of `prefix` left behind and checks nothing is left.
/// Removes the dead nodes of `prefix` and asserts none is left. A removal can
/// fail while another test's process is tearing down its own nodes at the same
/// moment (`Cleanup::failed`), so a failed pass is retried a few times.
fn clean(prefix: &str) {
    let o = IpcOptions::with_prefix(prefix);
    for _ in 0..20 {
        let c = o.cleanup_dead_nodes().expect("cleanup");
        if c.failed == 0 && o.dead_nodes().expect("list").is_empty() {
            break;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    assert_eq!(o.dead_nodes().expect("list"), Vec::<String>::new());
}

#[test]
fn a_controller_started_first_waits_then_receives() {
    let p = prefix("first");
    let _janitor = Janitor(p.clone());
    let mut c = Proc::spawn(CONTROLLER, "controller", &["--prefix", &p]);
    let mut pb = Proc::spawn(PUBLISHER, "publisher", &["--prefix", &p, "--lists", "1"]);
    let v = field(&pb.expect(starts("published ")), 1);
    let got = c.expect(starts("list "));
    assert_eq!(field(&got, 1), v);
    assert_eq!(field(&got, 2), 1000);
    c.kill9();
    pb.kill9();
    clean(&p);
}

#[test]
fn a_restarted_controller_gets_the_current_list_at_once() {
    let p = prefix("restart");
    let _janitor = Janitor(p.clone());
    let mut pb = Proc::spawn(PUBLISHER, "publisher", &["--prefix", &p, "--lists", "3"]);
    let mut last = 0;
    for _ in 0..3 {
        last = field(&pb.expect(starts("published ")), 1);
    }
    let mut c = Proc::spawn(CONTROLLER, "controller", &["--prefix", &p]);
    assert_eq!(field(&c.expect(starts("list ")), 1), last);
    c.kill9();
    // The publisher publishes nothing new: what the new controller gets is the history.
    let mut c2 = Proc::spawn(CONTROLLER, "controller 2", &["--prefix", &p]);
    assert_eq!(field(&c2.expect(starts("list ")), 1), last);
    c2.kill9();
    pb.kill9();
    clean(&p);
}

#[test]
fn a_killed_publisher_leaves_the_last_list_which_goes_stale_and_a_restarted_one_resumes() {
    let p = prefix("stale");
    let _janitor = Janitor(p.clone());
    let mut c = Proc::spawn(
        CONTROLLER,
        "controller",
        &["--prefix", &p, "--stale-ms", "300", "--select"],
    );
    let mut pb = Proc::spawn(PUBLISHER, "publisher", &["--prefix", &p, "--lists", "2"]);
    field(&pb.expect(starts("published ")), 1);
    let v1 = field(&pb.expect(starts("published ")), 1);
    let l = c.expect(|l| l.starts_with("list ") && field(l, 1) == v1);
    assert_eq!(field(&l, 2), 1000);
    pb.kill9();
    // Stale, and the held list (read from the dead publisher's shared memory) is intact.
    let s = c.expect(starts("stale "));
    assert_eq!((field(&s, 1), field(&s, 2)), (v1, 1000));
    let mut pb2 = Proc::spawn(PUBLISHER, "publisher 2", &["--prefix", &p, "--lists", "1"]);
    let v2 = field(&pb2.expect(starts("published ")), 1);
    assert!(v2 > v1, "restarted planner's version {v2} not above {v1}");
    let l2 = c.expect(starts("list "));
    assert_eq!(field(&l2, 1), v2);
    let f = c.expect(starts("fresh "));
    assert_eq!(field(&f, 1), v2);
    assert!(!c.seen.iter().any(|l| l.starts_with("refused")));
    c.kill9();
    pb2.kill9();
    clean(&p);
}

#[test]
fn stale_resources_of_killed_processes_are_removed_at_start() {
    let p = prefix("dead");
    let _janitor = Janitor(p.clone());
    let o = IpcOptions::with_prefix(&p);
    let mut pb = Proc::spawn(PUBLISHER, "publisher", &["--prefix", &p]);
    let mut c = Proc::spawn(CONTROLLER, "controller", &["--prefix", &p]);
    c.expect(starts("list "));
    pb.kill9();
    c.kill9();
    let mut dead = o.dead_nodes().expect("list nodes");
    dead.sort();
    assert_eq!(
        dead,
        [
            format!("{p}/controller"),
            format!("{p}/inbox"),
            format!("{p}/planner")
        ]
    );
    // A new publisher cleans them up when it starts, and works.
    let mut pb2 = Proc::spawn(PUBLISHER, "publisher 2", &["--prefix", &p]);
    assert_eq!(o.dead_nodes().expect("list nodes"), Vec::<String>::new());
    let v = field(&pb2.expect(starts("published ")), 1);
    let mut c2 = Proc::spawn(CONTROLLER, "controller 2", &["--prefix", &p]);
    assert_eq!(field(&c2.expect(starts("list ")), 1), v);
    c2.kill9();
    pb2.kill9();
    clean(&p);
}

#[test]
fn an_incompatible_format_version_is_refused_with_a_clear_error() {
    let p = prefix("format");
    let _janitor = Janitor(p.clone());
    let mut c = Proc::spawn(CONTROLLER, "controller", &["--prefix", &p]);
    let mut pb = Proc::spawn(
        PUBLISHER,
        "publisher",
        &["--prefix", &p, "--format-version", "99"],
    );
    pb.expect(starts("published "));
    let r = c.expect(starts("refused "));
    assert!(
        r.contains("format version 99")
            && r.contains(&format!("understands {}", stride_ipc::wire::FORMAT_VERSION)),
        "{r}"
    );
    assert!(!c.seen.iter().any(|l| l.starts_with("list ")));
    c.kill9();
    pb.kill9();
    clean(&p);
}

#[test]
fn versions_seen_by_the_controller_only_increase_over_thousands_of_lists() {
    let p = prefix("long");
    let _janitor = Janitor(p.clone());
    let n = 3000;
    let mut c = Proc::spawn(CONTROLLER, "controller", &["--prefix", &p]);
    let mut pb = Proc::spawn(
        PUBLISHER,
        "publisher",
        &[
            "--prefix",
            &p,
            "--lists",
            &n.to_string(),
            "--period-ms",
            "1",
            "--entries",
            "200",
            "--exit-when-done",
        ],
    );
    let published: Vec<u64> = pb
        .finish()
        .iter()
        .filter(|l| l.starts_with("published "))
        .map(|l| field(l, 1))
        .collect();
    assert_eq!(published.len(), n);
    assert!(published.windows(2).all(|w| w[0] < w[1]));
    let last = *published.last().expect("published");
    c.expect(|l| l.starts_with("list ") && field(l, 1) == last);
    let seen: Vec<u64> = c
        .seen
        .iter()
        .filter(|l| l.starts_with("list "))
        .map(|l| field(l, 1))
        .collect();
    assert!(seen.windows(2).all(|w| w[0] < w[1]), "versions went back");
    assert!(seen.iter().all(|v| published.binary_search(v).is_ok()));
    eprintln!("controller saw {} of {n} versions", seen.len());
    c.kill9();
    clean(&p);
}
