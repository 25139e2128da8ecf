use stride_core::model::Apex;
use stride_core::terrain::Terrain;
use stride_online::sensing::{Sensor, SensorConfig};
use stride_online::{OnlineConfig, OnlinePlanner};
fn main() {
    let t = Terrain::builtin("rough-10m").unwrap();
    let mut o = OnlinePlanner::new(OnlineConfig::default(), Apex::new(9.5, 1.3, 0.0)).unwrap();
    for r in o.regions().iter().take(0) {
        println!(
            "t{} dom y [{:.2},{:.2}] v [{:.2},{:.2}] goal y [{:.2},{:.2}] v [{:.2},{:.2}]",
            r.index,
            r.domain_box.y.lo,
            r.domain_box.y.hi,
            r.domain_box.ydot.lo,
            r.domain_box.ydot.hi,
            r.goal_box.y.lo,
            r.goal_box.y.hi,
            r.goal_box.ydot.lo,
            r.goal_box.ydot.hi
        );
    }
    let mut s = Sensor::new(SensorConfig::default(), &t);
    let zs: Vec<Apex> = std::env::args()
        .skip(1)
        .map(|a| {
            let v: Vec<f64> = a.split(',').map(|x| x.parse().unwrap()).collect();
            Apex::new(v[0], v[1], v[2])
        })
        .collect();
    for z in zs {
        let p = s.sense(z.y);
        o.update(&p).unwrap();
        o.apex(z).unwrap();
        let l = o.snapshot();
        println!(
            "z {:?} span {:?} stats {:?} pending {}",
            z,
            o.known().span(),
            o.stats(),
            o.pending_costs()
        );
        let mut n = 0;
        let mut fin = 0;
        for (sid, sp) in o.situated() {
            if sp.domain_contains(&o.regions()[sp.template], z) {
                n += 1;
                if o.situated_cost(sid).is_finite() {
                    fin += 1;
                }
            }
        }
        println!(
            "  containing {n} finite {fin}; list {} select {:?}",
            l.len(),
            l.select(z).map(|s| (s.goal, s.segment.index))
        );
        let mut costs: Vec<(i64, f64, Option<f64>)> = o
            .situated()
            .iter()
            .filter(|(_, s)| s.template == 10)
            .map(|(id, s)| (s.segment.index, o.situated_cost(id), o.provisional(id)))
            .collect();
        costs.sort_by_key(|c| c.0);
        println!("  {:?}", costs);
    }
}
#[allow(dead_code)]
fn reach() {}
