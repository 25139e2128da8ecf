//! `stride bench online`: the online planner's incremental update against the
//! known-terrain length, and against rebuilding from scratch, in one run.

use super::bounds::{count, positive_up_to, unit, within};
use super::online_args::{peak_rss_mb, sensor_range};
use super::steal::CpuTicks;
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use std::io::IsTerminal;
use std::time::Instant;
use stride_core::model::Apex;
use stride_core::plan::Plan;
use stride_core::terrain::generate::{Course, CourseSpec};
use stride_core::terrain::Terrain;
use stride_online::sensing::{patch_of, placed_robot};
use stride_online::{OnlineConfig, OnlinePlanner};

/// Arguments of `stride bench`.
#[derive(Debug, Args)]
pub struct BenchCmd {
    #[command(subcommand)]
    what: BenchWhat,
}

#[derive(Debug, Subcommand)]
enum BenchWhat {
    /// Incremental update cost of the online planner.
    Online(OnlineBench),
}

/// Arguments of `stride bench online`.
#[derive(Debug, Args)]
struct OnlineBench {
    /// Known-terrain lengths to measure at, m (comma-separated, each in [5, 5000]).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = known_length, default_value = "20,100,500")]
    known: Vec<f64>,
    /// Ground newly sensed per update, m (a stride's worth at range 3), in (0, 10].
    #[arg(long, allow_hyphen_values = true, value_parser = step, default_value = "0.5")]
    step: f64,
    /// Updates measured at each length (1..=10000).
    #[arg(long, allow_hyphen_values = true, value_parser = samples, default_value = "40")]
    samples: usize,
    /// Known length at which the rebuild from scratch is timed, m (in [5, 5000]).
    #[arg(long, allow_hyphen_values = true, value_parser = known_length, default_value = "100")]
    rebuild_at: f64,
    /// Seed of the generated course.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Difficulty of the generated course, in [0, 1].
    #[arg(long, allow_hyphen_values = true, value_parser = unit, default_value = "0.5")]
    difficulty: f64,
    /// How far behind the sensed edge the robot is, m (the sensor range).
    #[arg(long, allow_hyphen_values = true, value_parser = sensor_range, default_value = "3")]
    range: f64,
}

/// Longest known terrain the benchmark reveals, m. Nothing is retired in the
/// benchmark, so the planner holds every policy of the course; 5 km is ten times
/// the default's longest length.
const MAX_KNOWN: f64 = 5000.0;

/// Most ground sensed per update, m: more than any sensor range the experiments use.
const MAX_STEP: f64 = 10.0;

/// Most updates timed per length.
const MAX_SAMPLES: usize = 10_000;

fn known_length(s: &str) -> Result<f64, String> {
    within(s, 5.0, MAX_KNOWN)
}

fn step(s: &str) -> Result<f64, String> {
    positive_up_to(s, MAX_STEP)
}

fn samples(s: &str) -> Result<usize, String> {
    count(s, 1, MAX_SAMPLES)
}

#[derive(Debug, Serialize)]
struct AtLength {
    known_m: f64,
    live_policies: usize,
    update_ms_p50: f64,
    update_ms_p90: f64,
    update_ms_per_metre_p50: f64,
    /// Share of the machine's CPU time stolen by the hypervisor while these
    /// updates ran (Linux only): timings rise with it.
    steal_share: Option<f64>,
}

#[derive(Debug, Serialize)]
struct OnlineBenchOut {
    course: String,
    step_m: f64,
    samples: usize,
    lengths: Vec<AtLength>,
    rebuild_at_m: f64,
    /// `Plan::build` (segments → policies → graph → deployment) on the known terrain.
    rebuild_static_ms: f64,
    /// Policies the static plan deployed.
    rebuild_static_deployed: usize,
    /// A fresh online planner fed the known terrain in one patch.
    rebuild_online_ms: f64,
    /// rebuild_static_ms / the median update at `rebuild_at`.
    speedup_vs_static_rebuild: f64,
    /// rebuild_online_ms / the median update at `rebuild_at`.
    speedup_vs_online_rebuild: f64,
    /// Median per-metre update at the longest length over that at the shortest.
    flatness_ratio: f64,
    peak_rss_mb: Option<f64>,
}

fn quantile(v: &[f64], q: f64) -> f64 {
    stride_sim::stats::quantile(v, q).unwrap_or(f64::NAN)
}

impl BenchCmd {
    pub fn run(self, json: bool) -> anyhow::Result<()> {
        match self.what {
            BenchWhat::Online(b) => b.run(json),
        }
    }
}

impl OnlineBench {
    fn run(self, json: bool) -> anyhow::Result<()> {
        let mut lengths = self.known.clone();
        lengths.sort_by(f64::total_cmp);
        let longest = lengths.last().copied().unwrap_or(20.0).max(self.rebuild_at);
        let course = self.course(longest)?;
        let t = &course.terrain;
        // The goal beyond everything sensed: every cost rests on the frontier, the
        // rolling-horizon situation.
        let cfg = OnlineConfig {
            retire: false,
            ..OnlineConfig::default()
        };
        let mut reveal = Reveal::new(
            OnlinePlanner::new(cfg.clone(), course.goal)?,
            t,
            self.step,
            self.range,
        );
        let bar = progress_bar(longest);
        let mut out_lengths = Vec::new();
        let mut rebuild = None;
        let mut marks: Vec<f64> = lengths.clone();
        if !marks.contains(&self.rebuild_at) {
            marks.push(self.rebuild_at);
            marks.sort_by(f64::total_cmp);
        }
        for &len in &marks {
            while reveal.known() < len {
                reveal.update()?;
                bar.set_position(reveal.known() as u64);
            }
            let ticks = CpuTicks::now();
            let times: Vec<f64> = (0..self.samples)
                .map(|_| reveal.update().map(|s| s * 1e3))
                .collect::<anyhow::Result<_>>()?;
            let steal_share = ticks.and_then(CpuTicks::steal_share_since);
            let p50 = quantile(&times, 0.5);
            if len == self.rebuild_at {
                rebuild = Some((
                    p50,
                    Rebuild::time(&cfg, t, reveal.known_span(), course.goal)?,
                ));
            }
            if lengths.contains(&len) {
                out_lengths.push(AtLength {
                    known_m: len,
                    live_policies: reveal.planner.live_policies(),
                    update_ms_p50: p50,
                    update_ms_p90: quantile(&times, 0.9),
                    update_ms_per_metre_p50: p50 / self.step,
                    steal_share,
                });
            }
        }
        bar.finish_and_clear();
        let out = self.summary(t, out_lengths, rebuild);
        if json {
            return super::print_json(&out);
        }
        print_text(&out);
        Ok(())
    }

    /// A generated course long enough for every length, the samples after the
    /// longest, and the sensor range beyond them.
    fn course(&self, longest: f64) -> anyhow::Result<Course> {
        let extra = self.step * (self.samples as f64 + 2.0) + self.range + 5.0;
        Ok(CourseSpec {
            length: longest + extra,
            seed: self.seed,
            difficulty: self.difficulty,
        }
        .generate()?)
    }

    /// The output: the lengths as measured, and the rebuild against the median
    /// update at `rebuild_at` (`(p50, rebuild)`).
    fn summary(
        &self,
        t: &Terrain,
        lengths: Vec<AtLength>,
        rebuild: Option<(f64, Rebuild)>,
    ) -> OnlineBenchOut {
        let flat = match (lengths.first(), lengths.last()) {
            (Some(a), Some(b)) => b.update_ms_per_metre_p50 / a.update_ms_per_metre_p50,
            _ => f64::NAN,
        };
        let (at_rebuild, r) = rebuild.unwrap_or((f64::NAN, Rebuild::NONE));
        OnlineBenchOut {
            course: t.name().unwrap_or("generated").to_string(),
            step_m: self.step,
            samples: self.samples,
            lengths,
            rebuild_at_m: self.rebuild_at,
            rebuild_static_ms: r.static_ms,
            rebuild_static_deployed: r.static_deployed,
            rebuild_online_ms: r.online_ms,
            speedup_vs_static_rebuild: r.static_ms / at_rebuild,
            speedup_vs_online_rebuild: r.online_ms / at_rebuild,
            flatness_ratio: flat,
            peak_rss_mb: peak_rss_mb(),
        }
    }
}

/// The benchmark's situation: the course revealed `step` metres per update,
/// the robot `range` behind the sensed edge.
struct Reveal<'a> {
    planner: OnlinePlanner,
    terrain: &'a Terrain,
    start: f64,
    edge: f64,
    step: f64,
    range: f64,
}

impl<'a> Reveal<'a> {
    fn new(planner: OnlinePlanner, terrain: &'a Terrain, step: f64, range: f64) -> Reveal<'a> {
        let (start, _) = terrain.span();
        Reveal {
            planner,
            terrain,
            start,
            edge: start,
            step,
            range,
        }
    }

    /// Metres of the course sensed so far.
    fn known(&self) -> f64 {
        self.edge - self.start
    }

    /// `(start, sensed edge)` of the course.
    fn known_span(&self) -> (f64, f64) {
        (self.start, self.edge)
    }

    /// One timed update: the robot's apex and the next `step` of ground, taken
    /// together as the runs take a stride (`update_at`); seconds.
    fn update(&mut self) -> anyhow::Result<f64> {
        let z = placed_robot(&self.planner, self.terrain, self.edge - self.range);
        let t0 = Instant::now();
        let patch = patch_of(self.terrain, self.edge, self.edge + self.step, 1);
        self.planner.update_at(&[patch], z)?;
        self.edge += self.step;
        Ok(t0.elapsed().as_secs_f64())
    }
}

/// A progress bar over the metres revealed, shown only on a terminal.
fn progress_bar(longest: f64) -> ProgressBar {
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new(longest.ceil() as u64)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{spinner} revealing [{bar:40}] {pos}/{len} m, {elapsed}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// Planning the known ground from scratch, the baseline of an update.
struct Rebuild {
    /// `Plan::build` on the known terrain, ms.
    static_ms: f64,
    /// Policies that plan deployed.
    static_deployed: usize,
    /// A fresh online planner fed the known terrain in one patch, ms.
    online_ms: f64,
}

impl Rebuild {
    /// No rebuild measured.
    const NONE: Rebuild = Rebuild {
        static_ms: f64::NAN,
        static_deployed: 0,
        online_ms: f64::NAN,
    };

    /// Times both rebuilds of the ground `span` of `t`.
    fn time(
        cfg: &OnlineConfig,
        t: &Terrain,
        span: (f64, f64),
        goal: Apex,
    ) -> anyhow::Result<Rebuild> {
        let (start, edge) = span;
        let known = Terrain::new(patch_of(t, start, edge, 1).regions)?;
        // The static planner needs a goal on known ground: at rest over
        // the last platform long enough to stand on.
        let last = known
            .regions()
            .iter()
            .rev()
            .find(|r| r.to - r.from >= 0.5)
            .copied()
            .ok_or_else(|| anyhow::anyhow!("no platform in the known terrain"))?;
        let static_goal = Apex::new(0.5 * (last.from + last.to), last.height + 1.3, 0.0);
        let t0 = Instant::now();
        let plan = Plan::build(cfg.plan.clone(), known, static_goal)?;
        let static_ms = t0.elapsed().as_secs_f64() * 1e3;
        let t0 = Instant::now();
        let mut fresh = OnlinePlanner::new(cfg.clone(), goal)?;
        fresh.update(&[patch_of(t, start, edge, 1)])?;
        fresh.settle_all();
        Ok(Rebuild {
            static_ms,
            static_deployed: plan.stats.deployed,
            online_ms: t0.elapsed().as_secs_f64() * 1e3,
        })
    }
}

fn print_text(out: &OnlineBenchOut) {
    outln!(
        "online planner on {}, {} m sensed per update, {} updates measured per length",
        out.course,
        out.step_m,
        out.samples
    );
    outln!("  known (m)   live policies   update p50 (ms)   p90 (ms)   per sensed metre p50 (ms)   steal");
    for l in &out.lengths {
        let steal = l
            .steal_share
            .map_or_else(|| "-".to_string(), |s| format!("{:.0} %", 100.0 * s));
        outln!(
            "  {:>9.0}   {:>13}   {:>15.2}   {:>8.2}   {:>25.2}   {:>5}",
            l.known_m,
            l.live_policies,
            l.update_ms_p50,
            l.update_ms_p90,
            l.update_ms_per_metre_p50,
            steal
        );
    }
    outln!(
        "  rebuild at {} m known: static plan {:.0} ms ({:.0}× the median update), fresh online planner {:.0} ms ({:.0}×)",
        out.rebuild_at_m,
        out.rebuild_static_ms,
        out.speedup_vs_static_rebuild,
        out.rebuild_online_ms,
        out.speedup_vs_online_rebuild
    );
    outln!(
        "  per-metre update at {} m over at {} m: {:.2}×",
        out.lengths.last().map_or(0.0, |l| l.known_m),
        out.lengths.first().map_or(0.0, |l| l.known_m),
        out.flatness_ratio
    );
}
