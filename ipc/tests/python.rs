//! The Python controller of `examples/ipc/controller.py`, written from
//! `docs/IPC.md` alone, against a real list publisher: it refuses a list whose
//! model block does not match its fingerprint, accepts the real one, and
//! selects exactly what core's `StrideController` selects over the same shared
//! list for the same apexes, with collision pruning off ((41) alone) and on
//! ((41) and the fall check over the terrain). Skipped (with a printed reason) when `python3 -c "import iceoryx2"`
//! fails; CI installs the binding (`.ci/run`).

use std::io::{BufRead, BufReader, Write};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::Duration;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use stride_core::model::Apex;
use stride_core::plan::{Plan, PlanConfig};
use stride_core::terrain::Terrain;
use stride_ipc::service::{quiet_logs, IpcOptions, PlannerInbox, PolicyPublisher};
use stride_ipc::wire::{build_list, ListController, PolicyList};

/// How long to wait for one line from the Python process before failing (a
/// bound on a hang, not a timing claim).
const PATIENCE: Duration = Duration::from_secs(120);

fn python_binding() -> Result<(), String> {
    let out = Command::new("python3")
        .args(["-c", "import iceoryx2"])
        .output()
        .map_err(|e| format!("python3 not runnable: {e}"))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "python3 cannot import iceoryx2 ({}); `python3 -m pip install iceoryx2==0.10.0`",
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
}

/// The Python process and its stdout, line by line.
struct Python {
    child: Child,
    lines: Receiver<String>,
}

impl Python {
    fn spawn(args: &[&str]) -> Self {
        let script =
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../examples/ipc/controller.py");
        let mut child = Command::new("python3")
            .arg(script)
            .args(args)
            .stdout(Stdio::piped())
            .spawn()
            .expect("spawn python3");
        let out = child.stdout.take().expect("stdout");
        let (tx, lines) = channel();
        std::thread::spawn(move || {
            for l in BufReader::new(out).lines().map_while(Result::ok) {
                if tx.send(l).is_err() {
                    break;
                }
            }
        });
        Python { child, lines }
    }

    fn line(&self) -> String {
        self.lines
            .recv_timeout(PATIENCE)
            .expect("a line from the Python controller")
    }

    fn expect(&self, prefix: &str) -> String {
        loop {
            let l = self.line();
            if l.starts_with(prefix) {
                return l;
            }
            assert!(
                !l.starts_with("refused") && !l.starts_with("timeout"),
                "expected {prefix:?}, got {l:?}"
            );
        }
    }
}

impl Drop for Python {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Apexes: half inside random selectable entries' domain boxes, half uniform.
fn apexes(list: &PolicyList, n: usize) -> Vec<Apex> {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let selectable: Vec<_> = list.entries.iter().filter(|e| e.is_selectable()).collect();
    (0..n)
        .map(|i| {
            if i % 2 == 0 {
                let e = selectable[rng.random_range(0..selectable.len())];
                Apex::new(
                    rng.random_range(e.domain_y_lo..=e.domain_y_hi),
                    rng.random_range(e.domain_z_lo..=e.domain_z_hi),
                    rng.random_range(e.domain_ydot_lo..=e.domain_ydot_hi),
                )
            } else {
                Apex::new(
                    rng.random_range(-1.0..10.5),
                    rng.random_range(0.9..2.6),
                    rng.random_range(-2.6..2.6),
                )
            }
        })
        .collect()
}

/// What one comparison saw: apexes compared, and how many had a selection.
struct Agreement {
    apexes: usize,
    selected: usize,
    /// Apexes where (41) alone would have selected otherwise: the fall check's work.
    fall_decided: usize,
}

/// Plans `rough-10m` with `config`, publishes the list (after a forged one the
/// Python controller must refuse), and asserts that for 1 000 apexes it selects
/// exactly what core's `StrideController` selects over the shared list — with
/// the terrain for the fall check when `config` prunes collisions.
fn compare(config: PlanConfig, tag: &str) -> Agreement {
    let terrain = Terrain::builtin("rough-10m").expect("course");
    let plan =
        Plan::build(config.clone(), terrain.clone(), Apex::new(9.5, 1.3, 0.0)).expect("plan");
    let list = build_list(&plan).expect("list");
    let mut controller = ListController::new(&config.policy).expect("controller");
    if config.policy.collision.is_some() {
        controller = controller.with_terrain(terrain.clone());
    }
    let zs = apexes(&list, 1_000);

    let dir = std::env::temp_dir().join(format!("stride-python-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let file = dir.join("apexes.txt");
    let mut f = std::fs::File::create(&file).expect("apex file");
    for z in &zs {
        writeln!(f, "{} {} {}", z.y, z.z, z.ydot).expect("write");
    }
    drop(f);
    // The same terrain the Rust controller holds, as the terrain JSON format.
    let terrain_file = dir.join("terrain.json");
    std::fs::write(&terrain_file, terrain.to_json_string()).expect("terrain file");

    let o = IpcOptions::with_prefix(format!("py{tag}{}", std::process::id()));
    let inbox = PlannerInbox::new(&o).expect("inbox");
    let mut publisher = PolicyPublisher::new(&o).expect("publisher");
    let fingerprint = format!("{:x}", controller.fingerprint());
    let py = Python::spawn(&[
        "--prefix",
        &o.prefix,
        "--apexes",
        file.to_str().expect("utf-8 path"),
        "--terrain",
        terrain_file.to_str().expect("utf-8 path"),
        "--fingerprint",
        &fingerprint,
    ]);
    py.expect("ready");
    let mut hello = false;
    for _ in 0..1_000 {
        hello |= inbox.wait(PATIENCE / 1_000).expect("inbox").hello;
        if hello {
            break;
        }
    }
    assert!(hello, "the Python controller said no hello");
    publisher.update_connections().expect("update connections");

    // A list whose model block was altered after fingerprinting.
    let mut forged = list.clone();
    forged.header.mass += 1.0;
    publisher.publish(&forged).expect("publish");
    let r = py.line();
    assert!(r.starts_with("refused model block"), "{r}");

    let version = publisher.publish(&list).expect("publish");
    let l = py.expect("list ");
    assert_eq!(l, format!("list {version} {}", list.entries.len()));

    let view = controller.view(&list.header, &list.entries).expect("view");
    let shared = controller.on(view);
    let ctl = stride_core::control::StrideController::new(&shared);
    let analytic = ListController::new(&config.policy).expect("controller");
    let analytic_list = analytic.on(analytic.view(&list.header, &list.entries).expect("view"));
    let analytic_ctl = stride_core::control::StrideController::new(&analytic_list);
    let (mut selected, mut fall_decided) = (0, 0);
    for (i, z) in zs.iter().enumerate() {
        let want = ctl.select(*z).map_or(0, |s| s.policy.to_bits());
        let got = py.line();
        assert_eq!(got, format!("select {i} {want}"), "apex {i}: {z:?}");
        selected += usize::from(want != 0);
        let by_41 = analytic_ctl.select(*z).map_or(0, |s| s.policy.to_bits());
        fall_decided += usize::from(by_41 != want);
    }
    std::fs::remove_dir_all(&dir).ok();
    Agreement {
        apexes: zs.len(),
        selected,
        fall_decided,
    }
}

#[test]
fn the_python_controller_validates_lists_and_selects_what_the_rust_controller_selects() {
    if let Err(why) = python_binding() {
        println!("skipped: {why}");
        return;
    }
    quiet_logs();
    // Without collision pruning: the domain test is (41) alone (the terrain
    // given to the Python controller is not used for such a list).
    let mut config = PlanConfig::default();
    config.policy.collision = None;
    let a = compare(config, "analytic");
    println!(
        "analytic: {} of {} apexes selected, all agree",
        a.selected, a.apexes
    );
    assert!(
        a.selected > a.apexes / 4,
        "only {} apexes selected",
        a.selected
    );
    assert_eq!(a.fall_decided, 0, "no terrain, no fall check");
}

#[test]
fn with_collision_pruning_the_python_fall_check_selects_what_the_rust_controller_selects() {
    if let Err(why) = python_binding() {
        println!("skipped: {why}");
        return;
    }
    quiet_logs();
    // The default configuration prunes collisions: (41) and the fall check.
    let config = PlanConfig::default();
    assert!(
        config.policy.collision.is_some(),
        "the default prunes collisions"
    );
    let a = compare(config, "fall");
    println!(
        "fall check: {} of {} apexes selected, all agree; the fall check decided {}",
        a.selected, a.apexes, a.fall_decided
    );
    assert!(
        a.selected > a.apexes / 4,
        "only {} apexes selected",
        a.selected
    );
    // The comparison must exercise the fall check, not (41) alone.
    assert!(a.fall_decided > 0, "no apex where the fall check mattered");
}
