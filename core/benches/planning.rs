//! Benchmarks for the README's planning claims, each beside its baseline in the
//! same run:
//!
//! * `build/indexed` vs `build/all_pairs`: the full prepares graph + deployment for
//!   `rough-10m` with the bounding-box broad phase, against comparing all pairs;
//! * `lookup/indexed` vs `lookup/scan`: one stride-controller selection at the full
//!   deployment, through the domain index, against Fig. 8's in-order scan.
//!
//! * `scaling/*`: build time for `rough-10m` repeated 1, 2 and 4 times;
//! * `pruning/with` vs `pruning/without`: the build with and without collision pruning.
//! * `order/robust` vs `order/paper`: the default build (robust `pickbest`, success-box
//!   goal policies) against the paper's order (34) with the point goal test.
//!
//! Run with `cargo bench -p stride-core --bench planning`.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;
use stride_core::control::StrideController;
use stride_core::deploy::PickBest;
use stride_core::model::Apex;
use stride_core::plan::{BroadPhase, Plan, PlanConfig};
use stride_core::terrain::{Region, Terrain};

fn goal() -> Apex {
    Apex::new(9.5, 1.3, 0.0)
}

fn build(c: &mut Criterion) {
    let terrain = Terrain::builtin("rough-10m").expect("built-in course");
    let mut g = c.benchmark_group("build");
    g.sample_size(10);
    for (name, bp) in [
        ("indexed", BroadPhase::Indexed),
        ("all_pairs", BroadPhase::AllPairs),
    ] {
        let cfg = PlanConfig {
            broad_phase: bp,
            ..PlanConfig::default()
        };
        g.bench_function(BenchmarkId::new(name, "rough-10m"), |b| {
            b.iter(|| Plan::build(cfg.clone(), terrain.clone(), goal()).expect("plan"))
        });
    }
    g.finish();
}

fn order(c: &mut Criterion) {
    let terrain = Terrain::builtin("rough-10m").expect("built-in course");
    let mut g = c.benchmark_group("order");
    g.sample_size(10);
    let paper = PlanConfig {
        pick_best: PickBest::Safety,
        goal_tolerance: 0.0,
        ..PlanConfig::default()
    };
    for (name, cfg) in [("robust", PlanConfig::default()), ("paper", paper)] {
        g.bench_function(BenchmarkId::new(name, "rough-10m"), |b| {
            b.iter(|| Plan::build(cfg.clone(), terrain.clone(), goal()).expect("plan"))
        });
    }
    g.finish();
}

/// `rough-10m` repeated `k` times end to end (11.5 m per copy), and its goal on the last copy.
fn tiled(k: usize) -> (Terrain, Apex) {
    let t = Terrain::builtin("rough-10m").expect("built-in course");
    let (a, b) = t.span();
    let regions = (0..k)
        .flat_map(|i| {
            let shift = i as f64 * (b - a);
            t.regions().iter().map(move |r| Region {
                from: r.from + shift,
                to: r.to + shift,
                height: r.height,
            })
        })
        .collect();
    let g = goal();
    (
        Terrain::new(regions).expect("tiled course"),
        Apex::new(g.y + (k - 1) as f64 * (b - a), g.z, g.ydot),
    )
}

/// Build time against course length: linear with the index, quadratic without.
fn scaling(c: &mut Criterion) {
    let mut g = c.benchmark_group("scaling");
    g.sample_size(10);
    for k in [1, 2, 4] {
        let (terrain, goal) = tiled(k);
        let metres = (terrain.span().1 - terrain.span().0).round() as u64;
        for (name, bp) in [
            ("indexed", BroadPhase::Indexed),
            ("all_pairs", BroadPhase::AllPairs),
        ] {
            if bp == BroadPhase::AllPairs && k > 2 {
                continue; // quadratic: 16x the 1-copy time, too slow to sample
            }
            let cfg = PlanConfig {
                broad_phase: bp,
                ..PlanConfig::default()
            };
            g.bench_function(BenchmarkId::new(name, format!("{metres}m")), |b| {
                b.iter(|| Plan::build(cfg.clone(), terrain.clone(), goal).expect("plan"))
            });
        }
    }
    g.finish();
}

fn lookup(c: &mut Criterion) {
    let terrain = Terrain::builtin("rough-10m").expect("built-in course");
    let plan = Plan::build(PlanConfig::default(), terrain, goal()).expect("plan");
    let ctl = StrideController::new(&plan);
    // The deployed goals: apex states the controller meets in a run, spread over
    // the whole course and the whole deployment.
    let states: Vec<Apex> = plan
        .deployment
        .order
        .iter()
        .step_by(37)
        .map(|&id| plan.instantiated[id].goal)
        .collect();
    let mut g = c.benchmark_group("lookup");
    let mut i = 0;
    g.bench_function(BenchmarkId::new("indexed", plan.stats.deployed), |b| {
        b.iter(|| {
            i = (i + 1) % states.len();
            black_box(ctl.select(black_box(states[i])))
        })
    });
    g.bench_function(BenchmarkId::new("scan", plan.stats.deployed), |b| {
        b.iter(|| {
            i = (i + 1) % states.len();
            black_box(ctl.select_by_scan(black_box(states[i])))
        })
    });
    g.finish();
}

/// Collision pruning's cost: the same build with and without it.
fn pruning(c: &mut Criterion) {
    let terrain = Terrain::builtin("rough-10m").expect("built-in course");
    let mut g = c.benchmark_group("pruning");
    g.sample_size(10);
    for (name, collision) in [
        (
            "with",
            Some(stride_core::collision::CollisionParams::default()),
        ),
        ("without", None),
    ] {
        let mut cfg = PlanConfig::default();
        cfg.policy.collision = collision;
        g.bench_function(BenchmarkId::new(name, "rough-10m"), |b| {
            b.iter(|| Plan::build(cfg.clone(), terrain.clone(), goal()).expect("plan"))
        });
    }
    g.finish();
}

criterion_group!(benches, build, order, pruning, scaling, lookup);
criterion_main!(benches);
