//! `stride run`.

use super::args::{apex, PlanArgs};
use super::plan_cmd::build;
use clap::Args;
use serde::Serialize;
use stride_core::model::Apex;
use stride_sim::bhop::{run_bhop, SimConfig};
use stride_sim::outcome::RunResult;
use stride_sim::svg::{run_svg, RunPicture};

/// Arguments of `stride run`.
#[derive(Debug, Args)]
pub struct RunCmd {
    #[command(flatten)]
    plan: PlanArgs,
    /// Start apex `y,z,ydot` (world).
    #[arg(long, value_parser = apex, allow_hyphen_values = true, default_value = "0.3,1.5,0.5")]
    start: Apex,
    /// Most strides before the run counts as failed.
    #[arg(long, default_value_t = 200)]
    max_steps: usize,
    /// Max-norm distance to the goal apex that counts as reaching it.
    #[arg(long, value_parser = super::args::finite, default_value = "0.05")]
    goal_tolerance: f64,
    /// Write a picture of the run to this SVG file.
    #[arg(long)]
    svg: Option<std::path::PathBuf>,
}

#[derive(Serialize)]
struct RunOut<'a> {
    terrain: &'a str,
    goal: [f64; 3],
    start: [f64; 3],
    #[serde(flatten)]
    run: &'a RunResult,
    deployed: usize,
    build_seconds: f64,
    svg: Option<String>,
}

impl RunCmd {
    pub fn run(self, json: bool) -> anyhow::Result<()> {
        anyhow::ensure!(
            self.goal_tolerance > 0.0,
            "--goal-tolerance must be positive"
        );
        let plan = build(&self.plan)?;
        let cfg = SimConfig {
            max_steps: self.max_steps,
            goal_tolerance: self.goal_tolerance,
            ..SimConfig::default()
        };
        let r = run_bhop(&plan, self.start, &cfg);
        let summary = match r.failure {
            None => format!("reached the goal in {} strides", r.steps),
            Some(f) => format!("failed after {} strides: {}", r.steps, f.as_str()),
        };
        if let Some(path) = &self.svg {
            let title = format!(
                "BHop on {} towards [{}, {}, {}]",
                self.plan.terrain, plan.goal.y, plan.goal.z, plan.goal.ydot
            );
            let failure = r.failure.zip(r.failure_at).map(|(f, at)| (f.as_str(), at));
            let pic = RunPicture {
                terrain: &plan.terrain,
                rho0: plan.config.params.rho0,
                path: &r.path,
                apexes: &r.apexes,
                footholds: &r.footholds,
                goal: plan.goal.to_array(),
                failure,
                title: &title,
                subtitle: &summary,
                boxes: &[],
            };
            std::fs::write(path, run_svg(&pic))
                .map_err(|e| anyhow::anyhow!("cannot write the SVG to {}: {e}", path.display()))?;
        }
        if json {
            return super::print_json(&RunOut {
                terrain: &self.plan.terrain,
                goal: plan.goal.to_array(),
                start: self.start.to_array(),
                run: &r,
                deployed: plan.stats.deployed,
                build_seconds: plan.stats.build_seconds,
                svg: self.svg.as_ref().map(|p| p.display().to_string()),
            });
        }
        println!(
            "planned {} policies on {} ({} segments) in {:.3} s",
            plan.stats.deployed, self.plan.terrain, plan.stats.segments, plan.stats.build_seconds
        );
        println!(
            "from [{}, {}, {}]: {summary}",
            self.start.y, self.start.z, self.start.ydot
        );
        if let Some(d) = &r.failure_detail {
            println!("  {d}");
        }
        if let Some(a) = r.apexes.last() {
            println!("  last apex [{:.3}, {:.3}, {:.3}]", a[0], a[1], a[2]);
        }
        if let Some(p) = &self.svg {
            println!("  picture: {}", p.display());
        }
        Ok(())
    }
}
