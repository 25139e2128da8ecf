//! Profiling harness for the incremental update: reveals a generated course in
//! 0.5 m steps with the robot `range` (3 m) behind the sensed edge (each step
//! one `update_at`, the robot's apex and the new ground), and prints where the
//! time of the last `samples` updates went, phase by phase.
//!
//! `cargo run --release -p stride-online --example update_profile -- [known_m] [samples] [range_m]`
//!
//! Instruction counts, which do not drift with the machine's load: the course is
//! the same for every `samples` up to 200, so the difference of two totals,
//! `RAYON_NUM_THREADS=1 valgrind --tool=callgrind ... update_profile 30 20` less
//! the same with `30 0`, is the cost of 20 updates.

use std::time::Instant;
use stride_core::model::Apex;
use stride_core::terrain::generate::CourseSpec;
use stride_online::sensing::{patch_of, placed_robot};
use stride_online::{OnlineConfig, OnlinePlanner};

/// `println!` that ignores a closed stdout (piped into `head`) instead of panicking.
macro_rules! outln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

/// One measured update, apart so that a profiler can name it (the update itself
/// runs on rayon's pool, so callgrind's per-thread `--toggle-collect` misses it).
#[inline(never)]
fn measured_step(
    o: &mut OnlinePlanner,
    robot: Apex,
    patch: &stride_online::TerrainPatch,
) -> Result<stride_online::UpdateReport, stride_online::OnlineError> {
    o.update_at(std::slice::from_ref(patch), robot)
}

/// The measured updates: each one's wall time and its phases, ms.
#[derive(Default)]
struct Profile {
    /// choose, facts, repair, other, and `settled` (a count, /1e3).
    phases: [Vec<f64>; 5],
    totals: Vec<f64>,
}

impl Profile {
    /// Records one update of `all` seconds in all.
    fn record(&mut self, all: f64, r: &stride_online::UpdateReport) {
        self.totals.push(all * 1e3);
        let other = r.seconds - r.choose_seconds - r.facts_seconds - r.repair_seconds;
        for (v, x) in self.phases.iter_mut().zip([
            r.choose_seconds,
            r.facts_seconds,
            r.repair_seconds,
            other,
            r.settled as f64 / 1e3,
        ]) {
            v.push(x * 1e3);
        }
    }

    /// Prints the median and mean of the totals and each phase's median, mean
    /// and maximum.
    fn print(mut self, known: f64, o: &OnlinePlanner) {
        let median = |v: &mut Vec<f64>| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        };
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        outln!(
            "{} updates at {known} m known, {} live policies: total median {:.2} ms, mean {:.2} ms",
            self.totals.len(),
            o.live_policies(),
            median(&mut self.totals),
            mean(&self.totals)
        );
        for (name, v) in ["choose", "facts", "repair", "other", "settled"]
            .iter()
            .zip(self.phases.iter_mut())
        {
            let m = mean(v);
            outln!(
                "  {name:>7}: median {:8.2}  mean {:8.2}  max {:8.2}",
                median(v),
                m,
                v[v.len() - 1]
            );
        }
        outln!("  stats: {:?}", o.stats());
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let known: f64 = args.next().map_or(Ok(100.0), |s| s.parse())?;
    let samples: usize = args.next().map_or(Ok(100), |s| s.parse())?;
    let range: f64 = args.next().map_or(Ok(3.0), |s| s.parse())?;
    let step = 0.5;
    let course = CourseSpec {
        length: known + step * samples.max(200) as f64 + 10.0,
        seed: 1,
        difficulty: 0.5,
    }
    .generate()?;
    let t = &course.terrain;
    let cfg = OnlineConfig {
        retire: false,
        ..OnlineConfig::default()
    };
    let mut o = OnlinePlanner::new(cfg, course.goal)?;
    let (start, _) = t.span();
    let mut edge = start;
    let mut profile = Profile::default();
    while edge - start < known + step * samples as f64 {
        let measuring = edge - start >= known;
        let z = placed_robot(&o, t, edge - range);
        let t0 = Instant::now();
        let patch = patch_of(t, edge, edge + step, 1);
        let r = if measuring {
            measured_step(&mut o, z, &patch)?
        } else {
            o.update_at(&[patch], z)?
        };
        edge += step;
        if measuring {
            profile.record(t0.elapsed().as_secs_f64(), &r);
            if std::env::var_os("STRIDE_PROFILE_REPORTS").is_some() {
                eprintln!("{r:?}");
            }
        }
    }
    if profile.totals.is_empty() {
        outln!("{} live policies at {known} m known", o.live_policies());
        return Ok(());
    }
    profile.print(known, &o);
    Ok(())
}
