//! `stride run`.

use super::args::{apex, PlanArgs};
use super::experiment::ExperimentArgs;
use super::online_args::{peak_rss_mb, OnlineArgs, PlannerKind};
use clap::Args;
use serde::Serialize;
use stride_core::model::Apex;
use stride_core::plan::Plan;
use stride_core::policy::PolicyId;
use stride_core::terrain::Terrain;
use stride_sim::experiment::run_online;
use stride_sim::noise::run_rng;
use stride_sim::online::OnlinePolicies;
use stride_sim::outcome::RunResult;
use stride_sim::runner::run;
use stride_sim::svg::{run_svg, ApexBox, BoxKind, RunPicture};

/// Cross sections of the chosen policies' regions at each stride (like Fig. 13):
/// the domain at the apex's speed, the goal region at the goal's speed.
fn policy_boxes(plan: &Plan, r: &RunResult) -> Vec<ApexBox> {
    let mut out = Vec::new();
    for (k, bits) in r.policies.iter().enumerate() {
        let Some(a) = plan.instantiated.get(PolicyId::from_bits(*bits)) else {
            continue;
        };
        let s = &plan.situated[a.situated];
        let reg = &plan.regions[s.template()];
        let (dy, dz) = (s.segment().center(), s.segment().height());
        let shift = |((y0, y1), (z0, z1)): ((f64, f64), (f64, f64)), kind| ApexBox {
            y: (y0 + dy, y1 + dy),
            z: (z0 + dz, z1 + dz),
            kind,
        };
        if let Some(sec) = reg.domain_section(r.apexes[k][2]) {
            out.push(shift(sec, BoxKind::Domain));
        }
        if let Some(sec) = reg.goal_section(a.goal.ydot) {
            out.push(shift(sec, BoxKind::Goal));
        }
    }
    out
}

/// One line on how a run ended.
fn summary(r: &RunResult) -> String {
    match r.failure {
        None => format!("reached the goal in {} strides", r.steps),
        Some(f) => format!("failed after {} strides: {}", r.steps, f.as_str()),
    }
}

/// The start, the summary, and why it failed if it did.
fn print_outcome(start: Apex, summary: &str, r: &RunResult) {
    outln!("from [{}, {}, {}]: {summary}", start.y, start.z, start.ydot);
    if let Some(d) = &r.failure_detail {
        outln!("  {d}");
    }
}

fn write_svg(path: &std::path::Path, pic: &RunPicture) -> anyhow::Result<()> {
    std::fs::write(path, run_svg(pic))
        .map_err(|err| anyhow::anyhow!("cannot write the SVG to {}: {err}", path.display()))
}

/// The picture of run `r` on the true terrain, titled; without legs or boxes
/// (set `rho0` and `boxes` to draw them).
fn picture<'a>(
    truth: &'a Terrain,
    r: &'a RunResult,
    goal: Apex,
    title: &'a str,
    subtitle: &'a str,
) -> RunPicture<'a> {
    RunPicture {
        terrain: truth,
        rho0: 0.0,
        path: &r.path,
        apexes: &r.apexes,
        footholds: &r.footholds,
        goal: goal.to_array(),
        failure: r.failure.zip(r.failure_at).map(|(f, at)| (f.as_str(), at)),
        title,
        subtitle,
        boxes: &[],
    }
}

/// Arguments of `stride run`.
#[derive(Debug, Args)]
pub struct RunCmd {
    #[command(flatten)]
    plan: PlanArgs,
    #[command(flatten)]
    exp: ExperimentArgs,
    /// Start apex `y,z,ydot` (world).
    #[arg(long, value_parser = apex, allow_hyphen_values = true, default_value = "0.3,1.5,0.5")]
    start: Apex,
    /// Write a picture of the run to this SVG file.
    #[arg(long)]
    svg: Option<std::path::PathBuf>,
    /// The random stream of the run: a sweep's start `index` (its `outcomes`
    /// entry) replays that start's run exactly with the sweep's `--seed`.
    #[arg(long, default_value_t = 0)]
    stream: u64,
    #[command(flatten)]
    online: OnlineArgs,
}

#[derive(Serialize)]
struct RunOut<'a> {
    terrain: &'a str,
    model: &'a str,
    goal: [f64; 3],
    start: [f64; 3],
    seed: u64,
    #[serde(flatten)]
    run: &'a RunResult,
    deployed: usize,
    /// Whether the start's first descent stays on its platform under every push
    /// within the plan's wind bound ([`stride_core::plan::Plan::descent_is_robust`]).
    robust_start: bool,
    build_seconds: f64,
    svg: Option<String>,
}

impl RunCmd {
    pub fn run(self, json: bool) -> anyhow::Result<()> {
        if self.online.planner == PlannerKind::Online {
            return self.run_online(json);
        }
        let e = self.exp.prepare(&self.plan, 16)?;
        let setup = e.setup();
        let r = run(
            e.base.model.as_ref(),
            &setup,
            self.start,
            &mut run_rng(self.exp.seed, self.stream),
        );
        let summary = summary(&r);
        let robust_start = e.plan.descent_is_robust(self.start);
        if let Some(path) = &self.svg {
            let g = e.plan.goal;
            let title = format!(
                "{} on {} towards [{}, {}, {}]",
                self.exp.model_name(),
                self.plan.terrain,
                g.y,
                g.z,
                g.ydot
            );
            let boxes = policy_boxes(&e.plan, &r);
            let pic = RunPicture {
                rho0: e.plan.config.policy.params.rho0,
                boxes: &boxes,
                ..picture(&e.base.truth, &r, g, &title, &summary)
            };
            write_svg(path, &pic)?;
        }
        if json {
            return super::print_json(&RunOut {
                terrain: &self.plan.terrain,
                model: self.exp.model_name(),
                goal: e.plan.goal.to_array(),
                start: self.start.to_array(),
                seed: self.exp.seed,
                run: &r,
                deployed: e.plan.stats.deployed,
                robust_start,
                build_seconds: e.plan.stats.build_seconds,
                svg: self.svg.as_ref().map(|p| p.display().to_string()),
            });
        }
        if !robust_start {
            outln!(
                "note: the start is outside the robust domain: a push of {} m/s² in its first descent can move its touchdown off its platform (--wind-bound)",
                e.plan.config.wind_bound
            );
        }
        outln!(
            "planned {} policies on {} ({} segments) in {:.3} s",
            e.plan.stats.deployed,
            self.plan.terrain,
            e.plan.stats.segments,
            e.plan.stats.build_seconds
        );
        print_outcome(self.start, &summary, &r);
        if let Some(a) = r.apexes.last() {
            outln!("  last apex [{:.3}, {:.3}, {:.3}]", a[0], a[1], a[2]);
        }
        if let Some(p) = &self.svg {
            outln!("  picture: {}", p.display());
        }
        Ok(())
    }
}

#[derive(Debug, Clone, Copy, Serialize)]
struct LatencyMs {
    p50: f64,
    p99: f64,
    max: f64,
}

#[derive(Serialize)]
struct OnlineRunOut<'a> {
    terrain: &'a str,
    model: &'a str,
    planner: &'static str,
    range: f64,
    goal: [f64; 3],
    start: [f64; 3],
    seed: u64,
    #[serde(flatten)]
    run: &'a RunResult,
    planner_updates: usize,
    update_ms: LatencyMs,
    /// Update time per metre of newly sensed ground, ms: the median over updates
    /// that sensed ground.
    update_ms_per_metre_p50: f64,
    peak_policies: usize,
    peak_rss_mb: Option<f64>,
    planner_error: Option<String>,
    svg: Option<String>,
}

impl RunCmd {
    /// A rolling-horizon run: the planner knows only what the sensor has seen.
    fn run_online(self, json: bool) -> anyhow::Result<()> {
        let b = self.exp.prepare_world(&self.plan, 16)?;
        let goal = self.plan.goal_on(&b.truth);
        let (r, pol) = run_online(
            &self.online.options(),
            &self.plan.options(),
            &self.exp.options(),
            &b,
            goal,
            self.start,
            &mut run_rng(self.exp.seed, self.stream),
        )?;
        let updates = UpdateStats::of(&pol);
        let summary = summary(&r);
        if let Some(path) = &self.svg {
            let title = format!(
                "{} on {}, online planner, sensor range {} m",
                self.exp.model_name(),
                self.plan.terrain,
                self.online.range
            );
            let pic = RunPicture {
                rho0: stride_core::model::Params::default().rho0,
                ..picture(&b.truth, &r, goal, &title, &summary)
            };
            write_svg(path, &pic)?;
        }
        if json {
            return super::print_json(&OnlineRunOut {
                terrain: &self.plan.terrain,
                model: self.exp.model_name(),
                planner: "online",
                range: self.online.range,
                goal: goal.to_array(),
                start: self.start.to_array(),
                seed: self.exp.seed,
                run: &r,
                planner_updates: pol.updates.len(),
                update_ms: updates.latency,
                update_ms_per_metre_p50: updates.per_metre_p50,
                peak_policies: updates.peak_policies,
                peak_rss_mb: peak_rss_mb(),
                planner_error: pol.error.as_ref().map(|e| e.to_string()),
                svg: self.svg.as_ref().map(|p| p.display().to_string()),
            });
        }
        self.print_online(&b.truth, goal, &summary, &r, &pol, &updates);
        Ok(())
    }

    /// The text output of a rolling-horizon run.
    fn print_online(
        &self,
        truth: &Terrain,
        goal: Apex,
        summary: &str,
        r: &RunResult,
        pol: &OnlinePolicies,
        updates: &UpdateStats,
    ) {
        outln!(
            "online planner, sensor range {} m, on {} ({:.0} m) towards [{}, {}, {}]",
            self.online.range,
            self.plan.terrain,
            truth.span().1 - truth.span().0,
            goal.y,
            goal.z,
            goal.ydot
        );
        print_outcome(self.start, summary, r);
        let LatencyMs { p50, p99, max } = updates.latency;
        outln!(
            "  {} planner updates: p50 {p50:.2} ms, p99 {p99:.2} ms, max {max:.2} ms ({:.2} ms per sensed metre, median)",
            pol.updates.len(),
            updates.per_metre_p50
        );
        outln!("  peak live policies {}", updates.peak_policies);
        if let Some(e) = &pol.error {
            outln!("  planner error: {e}");
        }
        if let Some(p) = &self.svg {
            outln!("  picture: {}", p.display());
        }
    }
}

/// What the online planner's updates cost over a run.
struct UpdateStats {
    latency: LatencyMs,
    /// Update time per metre of newly sensed ground, ms: the median over the
    /// updates that sensed ground (0 if none did).
    per_metre_p50: f64,
    peak_policies: usize,
}

impl UpdateStats {
    fn of(pol: &OnlinePolicies) -> UpdateStats {
        let (p50, p99, max) = pol.latency_ms();
        let per_m: Vec<f64> = pol
            .updates
            .iter()
            .filter(|u| u.sensed_metres > 0.0)
            .map(|u| u.seconds * 1e3 / u.sensed_metres)
            .collect();
        UpdateStats {
            latency: LatencyMs { p50, p99, max },
            per_metre_p50: stride_sim::stats::quantile(&per_m, 0.5).unwrap_or(0.0),
            peak_policies: pol.planner().peak_policies(),
        }
    }
}
