//! `stride sweep`: a grid of start states.

use super::args::{counts, finite, range, PlanArgs};
use super::plan_cmd::build;
use clap::Args;
use serde::Serialize;
use stride_sim::bhop::SimConfig;
use stride_sim::svg::{coverage_svg, CellOutcome, CoverageCell, CoveragePicture};
use stride_sim::sweep::{sweep, StartGrid, SweepReport};

/// Arguments of `stride sweep`.
#[derive(Debug, Args)]
pub struct SweepCmd {
    #[command(flatten)]
    plan: PlanArgs,
    /// Horizontal speed of every start, m/s.
    #[arg(long, value_parser = finite, allow_hyphen_values = true, default_value = "0.5")]
    ydot0: f64,
    /// Range of start positions `lo,hi`, m.
    #[arg(long, value_parser = range, allow_hyphen_values = true, default_value = "0,1")]
    y: (f64, f64),
    /// Range of start apex heights `lo,hi` (world), m.
    #[arg(long, value_parser = range, allow_hyphen_values = true, default_value = "1.1,1.9")]
    z: (f64, f64),
    /// Grid points `ny,nz`.
    #[arg(long, value_parser = counts, default_value = "21,17")]
    n: (usize, usize),
    /// Most strides per run.
    #[arg(long, default_value_t = 200)]
    max_steps: usize,
    /// Include every start's outcome in the JSON output.
    #[arg(long)]
    outcomes: bool,
    /// Write a domain-of-attraction map to this SVG file.
    #[arg(long)]
    svg: Option<std::path::PathBuf>,
}

#[derive(Serialize)]
struct SweepOut<'a> {
    terrain: &'a str,
    goal: [f64; 3],
    ydot0: f64,
    #[serde(flatten)]
    report: &'a SweepReport,
    seconds: f64,
}

impl SweepCmd {
    pub fn run(self, json: bool) -> anyhow::Result<()> {
        let t0 = std::time::Instant::now();
        let plan = build(&self.plan)?;
        let grid = StartGrid {
            y: self.y,
            z: self.z,
            n: self.n,
            ydot: self.ydot0,
        };
        let cfg = SimConfig {
            max_steps: self.max_steps,
            ..SimConfig::default()
        };
        let mut report = sweep(&plan, &grid, &cfg);
        let seconds = t0.elapsed().as_secs_f64();
        if let Some(path) = &self.svg {
            let cells: Vec<CoverageCell> = report
                .outcomes
                .iter()
                .map(|o| CoverageCell {
                    y: o.start[0],
                    z: o.start[1],
                    outcome: match (o.in_domain, o.reached, o.failure) {
                        (false, _, _) => CellOutcome::OutsideDomain,
                        (true, true, _) => CellOutcome::Reached { steps: o.steps },
                        (true, false, f) => CellOutcome::Failed {
                            kind: f.map_or("unknown", |f| f.as_str()).to_string(),
                        },
                    },
                })
                .collect();
            let title = format!(
                "Domain of attraction on {}, ẏ0 = {} m/s",
                self.plan.terrain, self.ydot0
            );
            let sub = format!(
                "{} of {} starts in the domain; {} reached the goal",
                report.in_domain, report.initial_conditions, report.reached
            );
            let pic = CoveragePicture {
                terrain: &plan.terrain,
                cells: &cells,
                cell: grid.cell(),
                goal: plan.goal.to_array(),
                title: &title,
                subtitle: &sub,
            };
            std::fs::write(path, coverage_svg(&pic))
                .map_err(|e| anyhow::anyhow!("cannot write the SVG to {}: {e}", path.display()))?;
        }
        if !self.outcomes {
            report.outcomes.clear();
        }
        if json {
            return super::print_json(&SweepOut {
                terrain: &self.plan.terrain,
                goal: plan.goal.to_array(),
                ydot0: self.ydot0,
                report: &report,
                seconds,
            });
        }
        println!(
            "{} starts, {} in the deployment's domain ({:.1} %), {} reached the goal ({:.1} % of those) in {:.2} s",
            report.initial_conditions,
            report.in_domain,
            100.0 * report.coverage,
            report.reached,
            100.0 * report.success_rate,
            seconds
        );
        for (k, n) in &report.failures {
            println!("  {k}: {n}");
        }
        Ok(())
    }
}
