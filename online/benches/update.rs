//! Benchmarks for the README's online-update claims, each beside its baseline in
//! the same run:
//!
//! * `update/20m` and `update/100m`: one incremental update, the robot's apex and
//!   then 0.5 m of newly sensed ground, with 20 m and 100 m of the course known;
//! * `rebuild/static/100m` vs `rebuild/online/100m`: planning the same 100 m from
//!   scratch, with `Plan::build` and with a fresh online planner fed it in one
//!   patch — what the update saves.
//!
//! The situation is `stride bench online`'s with its defaults: the course it
//! generates (seed 1, difficulty 0.5, 529 m), the robot 3 m behind the sensed
//! edge, retirement off so the planner holds all the known ground. An update
//! senses new ground, so the known length grows while criterion samples: the
//! planner is revealed afresh (untimed) whenever a sample would take it more
//! than [`DRIFT`] past the length named.
//!
//! Run with `cargo bench -p stride-online --bench update`. Instruction counts of
//! the same update, which do not drift with the machine: `scripts/instructions.sh`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode};
use std::time::{Duration, Instant};
use stride_core::model::Apex;
use stride_core::plan::Plan;
use stride_core::terrain::generate::{Course, CourseSpec};
use stride_core::terrain::Terrain;
use stride_online::sensing::{patch_of, placed_robot};
use stride_online::{OnlineConfig, OnlinePlanner};

/// Ground sensed per update, m (`stride bench online --step`).
const STEP: f64 = 0.5;
/// The robot's distance behind the sensed edge, m (`--range`).
const RANGE: f64 = 3.0;
/// How far past the named known length a sample may reveal, m.
const DRIFT: f64 = 10.0;

/// `stride bench online`'s default course: long enough for 500 m known, 42
/// updates more, the range and 5 m.
fn course() -> Course {
    CourseSpec {
        length: 500.0 + STEP * 42.0 + RANGE + 5.0,
        seed: 1,
        difficulty: 0.5,
    }
    .generate()
    .expect("generated course")
}

fn config() -> OnlineConfig {
    OnlineConfig {
        retire: false,
        ..OnlineConfig::default()
    }
}

/// An online planner with the course revealed up to a sensed edge.
struct Reveal<'a> {
    planner: OnlinePlanner,
    course: &'a Course,
    edge: f64,
}

impl<'a> Reveal<'a> {
    /// A fresh planner with `known` metres of the course sensed, update by update.
    fn to(course: &'a Course, known: f64) -> Reveal<'a> {
        let planner = OnlinePlanner::new(config(), course.goal).expect("planner");
        let start = course.terrain.span().0;
        let mut r = Reveal {
            planner,
            course,
            edge: start,
        };
        while r.edge - start < known {
            r.update();
        }
        r
    }

    fn known(&self) -> f64 {
        self.edge - self.course.terrain.span().0
    }

    /// The robot's apex `RANGE` behind the edge and the next `STEP` of ground, in
    /// one update (`update_at`, as the runs take a stride); the time of the
    /// update alone. The robot is where a run could be ([`placed_robot`], as in
    /// `stride bench online`).
    fn update(&mut self) -> Duration {
        let t = &self.course.terrain;
        let y = self.edge - RANGE;
        let robot = placed_robot(&self.planner, t, y);
        let patch = patch_of(t, self.edge, self.edge + STEP, 1);
        let t0 = Instant::now();
        self.planner.update_at(&[patch], robot).expect("update");
        let took = t0.elapsed();
        self.edge += STEP;
        took
    }
}

fn update(c: &mut Criterion) {
    let course = course();
    let mut g = c.benchmark_group("update");
    g.sampling_mode(SamplingMode::Flat);
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(4));
    for known in [20.0, 100.0] {
        let mut r = Reveal::to(&course, known);
        g.bench_function(BenchmarkId::from_parameter(format!("{known}m")), |b| {
            b.iter_custom(|iters| {
                if r.known() + iters as f64 * STEP > known + DRIFT {
                    r = Reveal::to(&course, known);
                }
                (0..iters).map(|_| r.update()).sum()
            })
        });
    }
    g.finish();
}

/// The baselines: the first 100 m of the course planned from scratch.
fn rebuild(c: &mut Criterion) {
    let course = course();
    let t = &course.terrain;
    let start = t.span().0;
    let edge = Reveal::to(&course, 100.0).edge;
    let known = Terrain::new(patch_of(t, start, edge, 1).regions).expect("known terrain");
    // The static planner needs a goal on known ground: at rest over the last
    // platform long enough to stand on (as `stride bench online`).
    let last = *known
        .regions()
        .iter()
        .rev()
        .find(|r| r.to - r.from >= 0.5)
        .expect("a platform");
    let static_goal = Apex::new(0.5 * (last.from + last.to), last.height + 1.3, 0.0);
    let mut g = c.benchmark_group("rebuild");
    g.sample_size(10);
    g.bench_function(BenchmarkId::new("static", "100m"), |b| {
        b.iter_with_large_drop(|| {
            Plan::build(config().plan, known.clone(), static_goal).expect("plan")
        })
    });
    g.bench_function(BenchmarkId::new("online", "100m"), |b| {
        // The planner is dropped outside the timing, as in `stride bench online`.
        b.iter_with_large_drop(|| {
            let mut fresh = OnlinePlanner::new(config(), course.goal).expect("planner");
            fresh
                .update(&[patch_of(t, start, edge, 1)])
                .expect("update");
            fresh.settle_all();
            fresh
        })
    });
    g.finish();
}

criterion_group!(benches, update, rebuild);
criterion_main!(benches);
