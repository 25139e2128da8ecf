//! A user's mapping pipeline streaming terrain into a running planner.
//!
//! ```sh
//! cargo run --release -- planner --goal 9.5,1.3,0 --prefix mine &
//! cargo run --release -p stride-ipc --example mapping_pipeline -- rough-10m mine
//! ```
//!
//! Reads a terrain (a built-in name or a JSON file), then sweeps a 3 m window along
//! it in 0.5 m steps, sending each newly seen stretch as a terrain patch
//! (`{prefix}/terrain`) and a robot apex under the window's start
//! (`{prefix}/apex`), and prints the list version the planner answers with. Your
//! pipeline would send what its own sensors fused instead.

use std::process::ExitCode;
use std::time::Duration;
use stride_core::terrain::{Region, Terrain};
use stride_ipc::service::{
    now_ns, quiet_logs, ApexMsg, IpcOptions, PlannerLink, PolicySubscriber, TerrainPatchMsg,
    PATCH_REGIONS,
};

fn run(terrain: &str, prefix: &str) -> Result<(), Box<dyn std::error::Error>> {
    quiet_logs();
    let t = Terrain::load(terrain)?;
    let o = IpcOptions::with_prefix(prefix);
    let link = PlannerLink::new(&o)?;
    // Only to print what the planner answers; a mapping pipeline needs no list.
    let mut sub = PolicySubscriber::new(&o, None, Duration::from_secs(2))?;
    let (start, end) = t.span();
    let mut seen = start;
    let mut y = start + 0.5;
    while seen < end {
        let to = (y + 3.0).min(end);
        let regions: Vec<Region> = t
            .regions_overlapping(seen, to)
            .iter()
            .map(|r| Region {
                from: r.from.max(seen),
                to: r.to.min(to),
                height: r.height,
            })
            .filter(|r| r.from < r.to)
            .take(PATCH_REGIONS)
            .collect();
        link.send_terrain(&TerrainPatchMsg::new(seen, to, &regions)?)?;
        let z = t.height_at(y).map_or(1.5, |h| h + 1.3);
        link.send_apex(&ApexMsg {
            stamp_ns: now_ns(),
            list_version: 0,
            policy_id: 0,
            y,
            z,
            ydot: 0.5,
        })?;
        match sub.wait(Duration::from_secs(2))? {
            Some(v) => {
                let n = sub.latest().map_or(0, |(_, e)| e.len());
                println!("sent [{seen:.2}, {to:.2}] → list {v} with {n} entries");
            }
            None => println!("sent [{seen:.2}, {to:.2}] → no answer (is the planner running?)"),
        }
        seen = to;
        y += 0.5;
    }
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let terrain = args.first().map_or("rough-10m", String::as_str);
    let prefix = args.get(1).map_or("stride", String::as_str);
    match run(terrain, prefix) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("mapping_pipeline: {e}");
            ExitCode::FAILURE
        }
    }
}
