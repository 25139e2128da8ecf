//! Issue 14 over IPC, against a real `stride planner` process: bad messages are
//! refused with a reason while the planner keeps serving and loses no valid
//! ground; a burst of patches arrives whole; SIGTERM ends an idle planner cleanly;
//! a reader beyond `--max-readers` is told the limit. Every test uses its own
//! service prefix.

mod support;

use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};
use stride_core::terrain::Region;
use stride_ipc::service::{
    now_ns, ApexMsg, IpcError, IpcOptions, PatchRegion, PlannerLink, PolicySubscriber,
    TerrainPatchMsg, PATCH_REGIONS,
};

const GOAL: &str = "11.5,1.3,0";

fn prefix(test: &str) -> String {
    format!("stride-lim-{}-{test}", std::process::id())
}

/// A planner whose stderr lines arrive on a channel.
struct Planner {
    child: Child,
    lines: mpsc::Receiver<String>,
    /// Lines seen since the last list line.
    log: Vec<String>,
}

impl Planner {
    fn start(prefix: &str, extra: &[&str]) -> Planner {
        let mut child = support::stride()
            .args(["planner", "--goal", GOAL, "--prefix", prefix])
            .args(["--max-idle-s", "30"])
            .args(extra)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let lines = support::stderr_lines(&mut child);
        let mut p = Planner {
            child,
            lines,
            log: Vec::new(),
        };
        p.until(|l| l.contains(": ready on prefix"));
        p
    }

    /// Waits (up to a minute) for a line that `want`s; returns it.
    fn until(&mut self, want: impl Fn(&str) -> bool) -> String {
        let end = Instant::now() + Duration::from_secs(60);
        while Instant::now() < end {
            if let Ok(l) = self.lines.recv_timeout(Duration::from_millis(100)) {
                if want(&l) {
                    return l;
                }
                self.log.push(l);
            }
            assert!(
                self.child.try_wait().unwrap().is_none(),
                "the planner died: {:?}",
                self.log
            );
        }
        panic!("no such line from the planner; saw {:?}", self.log);
    }

    /// The next list: (entries, ground regions, ground metres).
    fn list(&mut self) -> (usize, usize, f64) {
        let l = self.until(|l| l.contains(": list "));
        let num = |after: &str| -> f64 {
            let rest = &l[l.find(after).unwrap_or_else(|| panic!("{l}")) + after.len()..];
            rest.split_whitespace().next().unwrap().parse().unwrap()
        };
        let words: Vec<&str> = l.split_whitespace().collect();
        let entries = words[3].parse().unwrap();
        (entries, num("ground ") as usize, num("regions "))
    }

    /// Lines seen so far saying `what`.
    fn count(&self, what: &str) -> usize {
        self.log.iter().filter(|l| l.contains(what)).count()
    }

    /// Sends SIGTERM and waits (up to ten seconds) for the exit.
    fn terminate(self) -> ExitStatus {
        self.signal("-TERM")
    }

    /// Sends `signal` (`kill`'s spelling) and waits (up to ten seconds) for the exit.
    fn signal(mut self, signal: &str) -> ExitStatus {
        let pid = self.child.id().to_string();
        assert!(Command::new("kill")
            .args([signal, &pid])
            .status()
            .unwrap()
            .success());
        let end = Instant::now() + Duration::from_secs(10);
        while Instant::now() < end {
            if let Some(s) = self.child.try_wait().unwrap() {
                return s;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        panic!("the planner ignored {signal}");
    }
}

fn msg(from: f64, to: f64, regions: &[Region]) -> TerrainPatchMsg {
    let mut m = TerrainPatchMsg::new(from, to, &[]).unwrap();
    m.count = regions.len() as u32;
    for (slot, r) in m.regions.iter_mut().zip(regions) {
        *slot = PatchRegion {
            from: r.from,
            to: r.to,
            height: r.height,
        };
    }
    m
}

fn apex(y: f64) -> ApexMsg {
    ApexMsg {
        stamp_ns: now_ns(),
        y,
        z: 1.5,
        ydot: 0.5,
        ..ApexMsg::default()
    }
}

/// The ground `regions` clipped to `[a, b]`, as one patch.
fn window(regions: &[Region], a: f64, b: f64) -> TerrainPatchMsg {
    let inside: Vec<Region> = regions
        .iter()
        .filter(|r| r.to > a && r.from < b)
        .map(|r| Region::new(r.from.max(a), r.to.min(b), r.height))
        .collect();
    msg(a, b, &inside)
}

fn total(regions: &[Region]) -> f64 {
    regions.iter().map(|r| r.to - r.from).sum()
}

/// 350 patches back to back (the burst: 3–4 of 21 segments arrived):
/// every one reaches the planner.
#[test]
fn a_burst_of_350_patches_arrives_whole() {
    let p = prefix("burst");
    let mut pl = Planner::start(&p, &[]);
    let link = PlannerLink::new(&IpcOptions::with_prefix(p.as_str())).unwrap();
    // 22 regions of 0.6 m, 0.2 m apart, over [0, 17.5].
    let regions: Vec<Region> = (0..22)
        .map(|i| Region::new(i as f64 * 0.8, i as f64 * 0.8 + 0.6, 0.01 * (i % 3) as f64))
        .collect();
    for i in 0..350 {
        let (a, b) = (i as f64 * 0.05, (i + 1) as f64 * 0.05);
        link.send_terrain(&window(&regions, a, b)).unwrap();
    }
    link.send_apex(&apex(0.3)).unwrap();
    let (_, n, metres) = pl.list();
    assert_eq!(n, regions.len(), "{:?}", pl.log);
    assert!((metres - total(&regions)).abs() < 1e-3, "{metres}");
    assert!(pl.terminate().success());
}

/// SIGTERM and SIGINT end an idle planner at once, with status 0, and nothing of
/// its services is left behind.
#[test]
fn sigterm_and_sigint_end_an_idle_planner_cleanly() {
    for signal in ["-TERM", "-INT"] {
        let p = prefix(&format!("signal{signal}"));
        let pl = Planner::start(&p, &[]);
        std::thread::sleep(Duration::from_millis(300));
        let o = IpcOptions::with_prefix(p.as_str());
        assert!(!o.services().unwrap().is_empty());
        let status = pl.signal(signal);
        assert!(status.success(), "{signal}: {status:?}");
        assert_eq!(o.dead_nodes().unwrap(), Vec::<String>::new());
        assert_eq!(o.services().unwrap(), Vec::<String>::new(), "{signal}");
    }
}

/// A reader beyond `--max-readers` is refused with an error naming the limit and
/// the option; the readers admitted keep theirs.
#[test]
fn a_reader_beyond_max_readers_is_told_the_limit() {
    let p = prefix("readers");
    let pl = Planner::start(&p, &["--max-readers", "2"]);
    let o = IpcOptions::with_prefix(p.as_str());
    let d = Duration::from_secs(1);
    let first = PolicySubscriber::new(&o, None, d).unwrap();
    let second = PolicySubscriber::new(&o, None, d).unwrap();
    let e = PolicySubscriber::new(&o, None, d).unwrap_err();
    assert!(matches!(e, IpcError::TooManyReaders { max: 2, .. }), "{e}");
    assert!(e.to_string().contains("--max-readers"), "{e}");
    drop((first, second));
    assert!(pl.terminate().success());
}

/// The apex sequences (10¹², then 5 and back to 0.3) against a real
/// planner: refused, and the lists after them still hold the ground and policies.
#[test]
fn a_glitching_apex_leaves_the_lists_whole() {
    let p = prefix("apex");
    let mut pl = Planner::start(&p, &[]);
    let link = PlannerLink::new(&IpcOptions::with_prefix(p.as_str())).unwrap();
    let ground = [Region::new(0.0, 12.0, 0.0)];
    for a in 0..4 {
        link.send_terrain(&window(&ground, 3.0 * a as f64, 3.0 * (a + 1) as f64))
            .unwrap();
    }
    link.send_apex(&apex(0.3)).unwrap();
    let (entries, n, m) = pl.list();
    assert!(entries > 0 && n == 1 && m == 12.0, "{entries} {n} {m}");
    for y in [1e12, 0.3, 5.0, 0.3] {
        link.send_apex(&apex(y)).unwrap();
        pl.log.clear();
        let (e, n2, m2) = pl.list();
        assert_eq!(pl.count("bad apex"), usize::from(y != 0.3), "apex {y}");
        assert_eq!((n2, m2), (n, m), "apex {y}");
        assert!(e > 0, "apex {y}: an empty list");
    }
    assert!(pl.terminate().success());
}

/// A small seeded generator, so the corpus is the same on every run.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// Malformed or out-of-limit patch messages: each, if merged, would change the
/// known ground (add ground, split a region, or hide one).
fn bad_patches(rng: &mut Rng) -> Vec<TerrainPatchMsg> {
    let flat = |a: f64, b: f64, h: f64| msg(a, b, &[Region::new(a, b, h)]);
    let mut too_many = flat(1.0, 2.0, 0.0);
    too_many.count = PATCH_REGIONS as u32 + 1 + rng.below(1000) as u32;
    let y = 1.0 + rng.below(8) as f64;
    vec![
        flat(f64::NAN, 3.0, 0.0),
        flat(0.0, f64::INFINITY, 0.0),
        flat(4.0, 2.0, 0.0),
        msg(y, y, &[]),
        msg(y, y + 1.0, &[Region::new(y, y + 0.5, f64::NAN)]),
        msg(
            y,
            y + 2.0,
            &[
                Region::new(y, y + 1.0, 0.3),
                Region::new(y + 0.5, y + 2.0, 0.3),
            ],
        ),
        too_many,
        flat(1e12, 1e12 + 3.0, 0.0),
        flat(0.0, 1e12, 0.0),
        flat(-1e12, 1e12, 0.0),
        flat(0.0, 60.0, 0.0),
        flat(500.0, 503.0, 0.0),
        flat(y, y + 0.5, 1e6),
    ]
}

/// The fuzz suite: a seeded corpus of malformed and extreme patches and apexes,
/// interleaved with valid ones, to a real planner. Every bad message is refused
/// with a logged reason, the process stays up, every valid patch's ground reaches
/// the map, and every list has policies.
#[test]
fn a_seeded_corpus_of_bad_messages_costs_no_valid_ground() {
    let p = prefix("fuzz");
    let mut pl = Planner::start(&p, &[]);
    let link = PlannerLink::new(&IpcOptions::with_prefix(p.as_str())).unwrap();
    let mut rng = Rng(14);
    // Ground over [0, 12] in steps of seeded heights, with two gaps.
    let mut regions = Vec::new();
    let mut at = 0.0;
    while at < 12.0 {
        let len = 1.0 + rng.below(3) as f64 * 0.5;
        let to = f64::min(at + len, 12.0);
        regions.push(Region::new(at, to, 0.02 * rng.below(5) as f64));
        at = to + if rng.below(3) == 0 { 0.2 } else { 0.0 };
    }
    // What the planner's map must hold: touching regions of one height are one.
    let mut expected: Vec<Region> = Vec::new();
    for r in &regions {
        match expected.last_mut() {
            Some(q) if q.to == r.from && q.height == r.height => q.to = r.to,
            _ => expected.push(*r),
        }
    }
    let mut windows: Vec<(f64, f64)> = (1..10).map(|a| (a as f64, a as f64 + 3.0)).collect();
    // Random order; the planner must end up with all of it.
    for i in (1..windows.len()).rev() {
        windows.swap(i, rng.below(i + 1));
    }
    // The robot announces itself with its first window: until then a planner
    // that knows nothing has nothing to measure a patch's distance from.
    link.send_terrain(&window(&regions, 0.0, 3.0)).unwrap();
    link.send_apex(&apex(0.3)).unwrap();
    pl.list();
    let bad_apexes = [f64::NAN, f64::INFINITY, 1e12, -1e12, 5.0, 9.0];
    for &(a, b) in &windows {
        let mut bad = bad_patches(&mut rng);
        let n_bad = 1 + rng.below(bad.len());
        for _ in 0..n_bad {
            let m = bad.swap_remove(rng.below(bad.len()));
            link.send_terrain(&m).unwrap();
        }
        link.send_terrain(&window(&regions, a, b)).unwrap();
        link.send_apex(&apex(0.3)).unwrap();
        pl.log.clear();
        let (entries, _, _) = pl.list();
        assert_eq!(pl.count("refused a terrain patch"), n_bad, "{:?}", pl.log);
        assert_eq!(pl.count("refused"), n_bad, "{:?}", pl.log);
        assert!(entries > 0, "window [{a}, {b}]: an empty list");
        // A bad apex, answered with a list that keeps its policies.
        let y = bad_apexes[rng.below(bad_apexes.len())];
        let mut m = apex(y);
        if y.is_nan() {
            m.ydot = f64::NAN;
        }
        link.send_apex(&m).unwrap();
        pl.log.clear();
        let (entries, _, _) = pl.list();
        assert_eq!(pl.count("bad apex"), 1, "apex {y}: {:?}", pl.log);
        assert!(entries > 0, "apex {y}: an empty list");
        link.send_apex(&apex(0.3)).unwrap();
        pl.log.clear();
        pl.list();
        assert_eq!(pl.count("bad apex"), 0, "{:?}", pl.log);
    }
    link.send_apex(&apex(0.3)).unwrap();
    let (entries, n, metres) = pl.list();
    assert!(entries > 0);
    assert_eq!(n, expected.len(), "{expected:?}");
    assert!((metres - total(&regions)).abs() < 1e-3, "{metres}");
    assert!(pl.terminate().success());
}
