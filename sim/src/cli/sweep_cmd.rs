//! `stride sweep` and `stride merge`: domain-of-attraction sweeps.

use super::args::{counts, finite, range, PlanArgs};
use super::bounds::coordinate;
use super::experiment::ExperimentArgs;
use super::online_args::{OnlineArgs, PlannerKind};
use clap::Args;
use serde::Serialize;
use std::io::IsTerminal;
use std::path::PathBuf;
use stride_core::terrain::Terrain;
use stride_sim::experiment::{sweep_experiment, sweep_options};
use stride_sim::svg::{coverage_svg, CellOutcome, CoverageCell, CoveragePicture};
use stride_sim::sweep::{merge, terrain_digest, Grid, SweepReport, SweepSpec};

fn shard(s: &str) -> Result<(usize, usize), String> {
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| format!("expected K/N (e.g. 0/4), got '{s}'"))?;
    let k: usize = k
        .trim()
        .parse()
        .map_err(|_| format!("'{k}' is not a shard index"))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| format!("'{n}' is not a shard count"))?;
    if n == 0 || k >= n {
        return Err(format!("shard K/N needs 0 <= K < N, got '{s}'"));
    }
    Ok((k, n))
}

/// A `lo,hi` range of start coordinates, each within [`coordinate`]'s bound.
fn start_range(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = range(s)?;
    let max = stride_core::model::MAX_APEX_COMPONENT;
    if a.abs() > max || b.abs() > max {
        return Err(format!(
            "'{s}' is out of range: both ends must lie in [-{max}, {max}]"
        ));
    }
    Ok((a, b))
}

fn spacing(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(',')
        .ok_or_else(|| format!("expected 'dy,dz', got '{s}'"))?;
    let (a, b) = (finite(a)?, finite(b)?);
    if a < 0.005 || b < 0.005 {
        return Err(format!("grid spacing must be at least 0.005 m, got '{s}'"));
    }
    Ok((a, b))
}

/// Arguments of `stride sweep`.
#[derive(Debug, Args)]
pub struct SweepCmd {
    #[command(flatten)]
    plan: PlanArgs,
    #[command(flatten)]
    exp: ExperimentArgs,
    /// Horizontal speed of every start, m/s.
    #[arg(long, value_parser = coordinate, allow_hyphen_values = true, default_value = "0.5")]
    ydot0: f64,
    /// Spacing `dy,dz` of the grid over the whole course (the global domain), m.
    #[arg(long, allow_hyphen_values = true, value_parser = spacing, default_value = "0.05,0.05", conflicts_with_all = ["y", "z", "n"])]
    spacing: (f64, f64),
    /// Instead of the whole course, a box: range of start positions `lo,hi`, m.
    #[arg(long, value_parser = start_range, allow_hyphen_values = true, requires_all = ["z", "n"])]
    y: Option<(f64, f64)>,
    /// Box: range of start apex heights `lo,hi` (world), m.
    #[arg(long, value_parser = start_range, allow_hyphen_values = true, requires_all = ["y", "n"])]
    z: Option<(f64, f64)>,
    /// Box: grid points `ny,nz`.
    #[arg(long, allow_hyphen_values = true, value_parser = counts, requires_all = ["y", "z"])]
    n: Option<(usize, usize)>,
    /// Run only the K-th of N disjoint parts (`K/N`, 0-based); combine with `stride merge`.
    #[arg(long, allow_hyphen_values = true, value_parser = shard)]
    shard: Option<(usize, usize)>,
    /// Write a domain-of-attraction map to this SVG file.
    #[arg(long)]
    svg: Option<PathBuf>,
    #[command(flatten)]
    online: OnlineArgs,
}

/// Arguments of `stride merge`.
#[derive(Debug, Args)]
pub struct MergeCmd {
    /// The shards' `stride sweep --json` outputs.
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    /// The terrain, to draw the map (as given to `sweep`).
    #[arg(long)]
    svg: Option<PathBuf>,
}

#[derive(Serialize)]
struct SweepOut<'a> {
    #[serde(flatten)]
    report: &'a SweepReport,
    seconds: f64,
}

impl SweepCmd {
    pub fn run(self, json: bool) -> anyhow::Result<()> {
        let t0 = std::time::Instant::now();
        let e = self.exp.prepare(&self.plan, 0)?;
        let grid = match (self.y, self.z, self.n) {
            (Some(y), Some(z), Some(n)) => Grid::Box { y, z, n },
            _ => Grid::Global {
                dy: self.spacing.0,
                dz: self.spacing.1,
            },
        };
        let online = (self.online.planner == PlannerKind::Online).then(|| self.online.options());
        let plan = self.plan.options();
        let spec = SweepSpec {
            terrain: self.plan.terrain.clone(),
            terrain_digest: terrain_digest(&e.base.truth),
            goal: e.plan.goal.to_array(),
            model: self.exp.model_name().to_string(),
            ydot0: self.ydot0,
            grid,
            noise: e.base.noise,
            seed: self.exp.seed,
            max_steps: e.base.config.max_steps,
            goal_tolerance: e.base.config.goal_tolerance,
            online_range: online.map(|o| o.range),
            options: sweep_options(&plan, &self.exp.options(), online.as_ref(), &e.base),
        };
        let progress = std::io::stderr().is_terminal();
        let online = online.as_ref().map(|o| (o, &plan));
        let report = sweep_experiment(
            &e.ideal, &e.plan, &e.base, spec, self.shard, progress, online,
        )?;
        let seconds = t0.elapsed().as_secs_f64();
        if let Some(path) = &self.svg {
            write_map(path, &e.base.truth, &report)?;
        }
        if json {
            return super::print_json(&SweepOut {
                report: &report,
                seconds,
            });
        }
        print_summary(&report, seconds);
        Ok(())
    }
}

impl MergeCmd {
    pub fn run(self, json: bool) -> anyhow::Result<()> {
        let mut parts = Vec::new();
        for p in &self.parts {
            let text = std::fs::read_to_string(p)
                .map_err(|e| anyhow::anyhow!("cannot read {}: {e}", p.display()))?;
            let r: SweepReport = serde_json::from_str(&text).map_err(|e| {
                anyhow::anyhow!("{} is not a `stride sweep --json` output: {e}", p.display())
            })?;
            parts.push(r);
        }
        let report = merge(parts)?;
        if let Some(path) = &self.svg {
            let terrain = Terrain::load(&report.spec.terrain)?;
            write_map(path, &terrain, &report)?;
        }
        if json {
            return super::print_json(&report);
        }
        print_summary(&report, f64::NAN);
        Ok(())
    }
}

fn print_summary(r: &SweepReport, seconds: f64) {
    let part = r
        .shard
        .map(|(k, n)| format!(" (shard {k}/{n}: {} runs)", r.runs))
        .unwrap_or_default();
    outln!(
        "{} of {} grid points lie in the deployment's robust domain ({} in its domain){part}; {} of {} runs reached the goal ({:.2} %), mean {:.1} strides, final error ≤ {:.3}",
        r.initial_conditions,
        r.grid_points,
        r.domain_points,
        r.reached,
        r.runs,
        100.0 * r.success_rate,
        r.mean_steps,
        r.max_final_error
    );
    for (k, n) in &r.failures {
        outln!("  {}: {n}", k.as_str());
    }
    if seconds.is_finite() {
        outln!("  {seconds:.2} s");
    }
}

fn write_map(path: &PathBuf, terrain: &Terrain, r: &SweepReport) -> anyhow::Result<()> {
    let cells: Vec<CoverageCell> = r
        .outcomes
        .iter()
        .map(|o| CoverageCell {
            y: o.start[0],
            z: o.start[1],
            outcome: match (o.reached, o.failure) {
                (true, _) => CellOutcome::Reached { steps: o.steps },
                (false, f) => CellOutcome::Failed {
                    kind: f.map_or("unknown", |f| f.as_str()).to_string(),
                },
            },
        })
        .collect();
    let s = &r.spec;
    let title = format!(
        "Domain of attraction: {} on {}, ẏ0 = {} m/s",
        s.model, s.terrain, s.ydot0
    );
    let sub = format!(
        "{} of {} starts reached the goal [{}, {}, {}] ({:.1} %)",
        r.reached,
        r.runs,
        s.goal[0],
        s.goal[1],
        s.goal[2],
        100.0 * r.success_rate
    );
    let pic = CoveragePicture {
        terrain,
        cells: &cells,
        cell: r.cell,
        goal: s.goal,
        title: &title,
        subtitle: &sub,
    };
    std::fs::write(path, coverage_svg(&pic))
        .map_err(|e| anyhow::anyhow!("cannot write the SVG to {}: {e}", path.display()))
}
