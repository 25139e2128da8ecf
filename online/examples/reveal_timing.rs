//! Scratch timing: reveal a generated course in steps and time each update.
use std::time::Instant;
use stride_core::terrain::generate::CourseSpec;
use stride_online::sensing::patch_of;
use stride_online::{OnlineConfig, OnlinePlanner};

fn main() {
    let len: f64 = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(40.0);
    let step: f64 = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0.5);
    let c = CourseSpec {
        length: len,
        seed: 1,
        difficulty: 0.5,
    }
    .generate()
    .unwrap();
    let cfg = OnlineConfig {
        retire: false,
        ..OnlineConfig::default()
    };
    let mut o = OnlinePlanner::new(cfg, c.goal).unwrap();
    let (a, b) = c.terrain.span();
    let mut y = a;
    let mut per_m = vec![];
    let mut ph = [0.0f64; 4];
    let mut settled = 0;
    let t0 = Instant::now();
    while y < b {
        let ry = y - 3.0;
        if let Some(h) = c.terrain.height_at(ry) {
            o.apex(stride_core::model::Apex::new(ry, h + 1.3, 0.5))
                .unwrap();
        }
        let p = patch_of(&c.terrain, y, y + step, 1);
        let r = o.update(&[p]).unwrap();
        per_m.push(r.seconds * 1e3 / step);
        settled += r.settled;
        ph[0] += r.seconds;
        ph[1] += r.choose_seconds;
        ph[2] += r.facts_seconds;
        ph[3] += r.repair_seconds;
        if std::env::var("V").is_ok() {
            println!("{y:.1} {r:?}");
        }
        y += step;
    }
    let total = t0.elapsed().as_secs_f64();
    per_m.sort_by(f64::total_cmp);
    println!("settled {settled} pending {}", o.pending_costs());
    println!(
        "phases total {:.3} choose {:.3} facts {:.3} repair {:.3}",
        ph[0], ph[1], ph[2], ph[3]
    );
    println!(
        "updates {} total {:.2}s median {:.2} ms/m p90 {:.2} max {:.2}; stats {:?}",
        per_m.len(),
        total,
        per_m[per_m.len() / 2],
        per_m[per_m.len() * 9 / 10],
        per_m[per_m.len() - 1],
        o.stats()
    );
}
