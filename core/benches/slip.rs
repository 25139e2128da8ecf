//! The SLIP deadbeat controller's cost per call (target: under 1 ms median),
//! beside one stride of the numerical return map it is built from, in one run.
//!
//! `cargo bench -p stride-core --bench slip`

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use stride_core::model::slip::{self, SlipControl, SlipLimits};
use stride_core::model::{Apex, Params};

/// Representative strides: forward, backward, in place, up and down in height.
fn pairs() -> Vec<(Apex, Apex)> {
    vec![
        (Apex::new(0.0, 1.5, 0.5), Apex::new(0.6, 1.45, 0.7)),
        (Apex::new(0.0, 1.8, 1.5), Apex::new(1.2, 1.9, 1.7)),
        (Apex::new(0.0, 1.4, -0.6), Apex::new(-0.45, 1.5, -0.5)),
        (Apex::new(0.0, 1.6, 0.2), Apex::new(0.1, 1.6, 0.15)),
        (Apex::new(0.0, 2.0, 1.0), Apex::new(0.9, 1.6, 1.1)),
    ]
}

fn bench(c: &mut Criterion) {
    let p = Params::default();
    let lim = SlipLimits::default();
    let mut g = c.benchmark_group("slip");
    let ps = pairs();
    let mut i = 0;
    g.bench_function("deadbeat", |b| {
        b.iter(|| {
            i = (i + 1) % ps.len();
            black_box(slip::deadbeat(&p, ps[i].0, ps[i].1, 0.0, &lim))
        })
    });
    let u = SlipControl::new(0.1, 20_000.0, 22_000.0);
    g.bench_function("one_stride", |b| {
        b.iter(|| black_box(slip::apex_return_map(&p, black_box(ps[0].0), u, 0.0)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
