//! `stride plan`.

use super::args::PlanArgs;
use clap::Args;
use serde::Serialize;
use stride_core::plan::{Plan, PlanStats};

/// Arguments of `stride plan`.
#[derive(Debug, Args)]
pub struct PlanCmd {
    #[command(flatten)]
    plan: PlanArgs,
}

#[derive(Serialize)]
struct PlanOut<'a> {
    terrain: &'a str,
    goal: [f64; 3],
    #[serde(flatten)]
    stats: &'a PlanStats,
}

/// Builds the plan for `a`.
pub fn build(a: &PlanArgs) -> anyhow::Result<Plan> {
    build_on(a, a.load_terrain()?, None)
}

/// Builds the plan for `a` on `terrain`.
pub fn build_on(
    a: &PlanArgs,
    terrain: stride_core::terrain::Terrain,
    slip: Option<stride_core::region::SlipAdjust>,
) -> anyhow::Result<Plan> {
    Ok(a.options().build(terrain, a.goal, slip)?)
}

impl PlanCmd {
    pub fn run(self, json: bool) -> anyhow::Result<()> {
        let plan = build(&self.plan)?;
        let s = &plan.stats;
        if json {
            return super::print_json(&PlanOut {
                terrain: &self.plan.terrain,
                goal: plan.goal.to_array(),
                stats: s,
            });
        }
        outln!(
            "terrain {}  goal [{}, {}, {}]",
            self.plan.terrain,
            plan.goal.y,
            plan.goal.z,
            plan.goal.ydot
        );
        outln!("  segments        {:>9}", s.segments);
        outln!("  situated        {:>9}", s.situated);
        outln!("  instantiated    {:>9}", s.instantiated);
        outln!("  goal policies   {:>9}", s.goal_policies);
        outln!(
            "  prepares pairs  {:>9}   (Def. 2, expanded; {} edges stored)",
            s.edges,
            s.stored_edges
        );
        outln!(
            "  comparisons     {:>9.1}   per situated policy after the box check (max {})",
            s.comparisons_mean,
            s.comparisons_max
        );
        outln!(
            "  deployed        {:>9}   ({} situated policies)",
            s.deployed,
            s.deployed_situated
        );
        outln!(
            "  fully covered   {:>9}   situated policies whose goal's δ-box lies in earlier domains",
            s.robust_situated
        );
        outln!(
            "  pruned          {:>9}   pairs, {} goal policies, {} goal-in-domain facts (collision pruning)",
            s.pruned.pairs, s.pruned.goal_policies, s.pruned.prepares
        );
        outln!("  build           {:>9.3} s", s.build_seconds);
        Ok(())
    }
}
