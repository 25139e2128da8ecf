//! Accuracy of the SLIP deadbeat controller (12)–(16): apex error of the true
//! dynamics after one stride, for start apexes in BHop policy domains and targets
//! in their feasible goal regions (both with the SLIP adjustments of Section VII-A),
//! every template, seeded. Also the wall-clock cost per call.
//!
//! `cargo run --release -p stride-core --example slip_deadbeat_accuracy`

use rand::{Rng, SeedableRng};
use stride_core::model::slip::{self, SlipLimits};
use stride_core::model::{Apex, Params};
use stride_core::region::{Box3, SlipAdjust, TemplateRegions};
use stride_core::template::paper_templates;

fn sample(
    rng: &mut rand_chacha::ChaCha8Rng,
    b: &Box3,
    inside: impl Fn(Apex) -> bool,
) -> Option<Apex> {
    (0..20_000).find_map(|_| {
        let a = Apex::new(
            rng.random_range(b.y.lo..=b.y.hi),
            rng.random_range(b.z.lo..=b.z.hi),
            rng.random_range(b.ydot.lo..=b.ydot.hi),
        );
        inside(a).then_some(a)
    })
}

fn main() {
    let p = Params::default();
    let lim = SlipLimits::default();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2012);
    let (mut errs, mut micros, mut strides) = (vec![], vec![], vec![]);
    for (i, t) in paper_templates().into_iter().enumerate() {
        let Ok(r) = TemplateRegions::with_adjustment(i, t, p, 0.075, Some(SlipAdjust::default()))
        else {
            continue;
        };
        for _ in 0..50 {
            let (Some(from), Some(to)) = (
                sample(&mut rng, &r.domain_box, |a| r.domain_contains(a)),
                sample(&mut rng, &r.goal_box, |a| r.goal_contains(a)),
            ) else {
                continue;
            };
            let t0 = std::time::Instant::now();
            let d = slip::deadbeat(&p, from, to, 0.0, &lim);
            micros.push(t0.elapsed().as_secs_f64() * 1e6);
            if let Ok(d) = d {
                // The error of the true dynamics, recomputed.
                let got = slip::apex_return_map(&p, from, d.u, 0.0).map(|a| a.max_abs_diff(to));
                errs.push(got.unwrap_or(f64::INFINITY));
                strides.push(d.strides as f64);
            } else {
                errs.push(f64::INFINITY);
            }
        }
    }
    let q = |v: &mut Vec<f64>, f: f64| {
        v.sort_by(|a, b| a.total_cmp(b));
        v[((v.len() - 1) as f64 * f) as usize]
    };
    let n = errs.len();
    let frac = |e: &[f64], x: f64| e.iter().filter(|v| **v <= x).count() as f64 / e.len() as f64;
    println!("{n} (domain point, goal point) pairs over the 20 templates");
    println!(
        "apex error after one true stride: median {:.1e}, p90 {:.1e}; within 1 mm: {:.1} %, within 1 cm: {:.1} %, within 5 cm: {:.1} %",
        q(&mut errs, 0.5),
        q(&mut errs, 0.9),
        100.0 * frac(&errs, 1e-3),
        100.0 * frac(&errs, 1e-2),
        100.0 * frac(&errs, 5e-2)
    );
    println!(
        "cost per call: median {:.0} µs, p90 {:.0} µs, max {:.0} µs; strides per call: median {:.0}",
        q(&mut micros, 0.5),
        q(&mut micros, 0.9),
        q(&mut micros, 1.0),
        q(&mut strides, 0.5)
    );
}
