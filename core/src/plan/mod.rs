//! The static planner: terrain → segments → situated → instantiated → prepares
//! graph → deployment (the data flow of `docs/ARCHITECTURE.md`), for a goal known
//! in advance and a terrain known in full.

mod build;
mod config;
mod policy_definition;

pub use crate::plan_limits::{MAX_STATIC_REGIONS, MAX_STATIC_SPAN};
pub use config::{BroadPhase, ConfigError, PlanConfig, MAX_DISTURBANCE};
pub use policy_definition::{PolicyDefinition, PolicyDefinitionError};

use crate::collision::{CollisionError, TerrainGeometry};
use crate::deploy::{Deployment, Robustness};
use crate::model::{Apex, ModelError};
use crate::policy::{InstantiatedPolicy, PolicyId, SituatedId, SituatedPolicy};
use crate::prepares::PreparesGraph;
use crate::region::{RegionError, TemplateRegions};
use crate::robust::CoverageMap;
use crate::terrain::Terrain;
use serde::Serialize;
use slotmap::SlotMap;
use thiserror::Error;

/// Why a plan cannot be built.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PlanError {
    /// A template is malformed or has empty regions.
    #[error(transparent)]
    Region(#[from] RegionError),
    /// The goal has a NaN or infinite component.
    #[error("goal: {0}")]
    Goal(#[from] ModelError),
    /// No situated policy's feasible goal region contains the goal.
    #[error(
        "the goal [{:.3}, {:.3}, {:.3}] lies outside every feasible goal region on this terrain: \
         no stride of any template can end there",
        goal.y, goal.z, goal.ydot
    )]
    GoalUnreachable {
        /// The goal.
        goal: Apex,
    },
    /// The terrain has no segment of length `2l` anywhere.
    #[error("the terrain has no flat stretch of at least 2l = {0} m: no foothold")]
    NoSegments(f64),
    /// Bad configuration (hopper parameters included).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// Bad collision parameters.
    #[error(transparent)]
    Collision(#[from] CollisionError),
    /// The terrain is longer than [`MAX_STATIC_SPAN`].
    #[error(
        "the terrain spans {span} m, longer than the static planner's limit of {max} m \
         (its plan would not fit in memory): plan it with the online planner (`--planner online`)"
    )]
    TerrainTooLong {
        /// The terrain's span, m.
        span: f64,
        /// The limit, m.
        max: f64,
    },
    /// The terrain has more regions than [`MAX_STATIC_REGIONS`].
    #[error(
        "the terrain has {regions} regions, more than the static planner's limit of {max}: \
         plan it with the online planner (`--planner online`)"
    )]
    TooManyRegions {
        /// The terrain's region count.
        regions: usize,
        /// The limit.
        max: usize,
    },
}

/// Counters of a build, comparable with Section VI-B.
#[derive(Debug, Clone, Default, Serialize)]
pub struct PlanStats {
    /// Ground segments in the cover.
    pub segments: usize,
    /// Situated policies (segments × templates).
    pub situated: usize,
    /// Instantiated policies, goal policies included.
    pub instantiated: usize,
    /// Goal policies (situated policies whose goal region contains the goal).
    pub goal_policies: usize,
    /// Pairs `(a, b)` with `a ⪰ b` (Def. 2), expanded.
    pub edges: usize,
    /// Edges stored in the factored graph.
    pub stored_edges: usize,
    /// Deployed instances (Fig. 7's PolicyList).
    pub deployed: usize,
    /// Situated policies with a deployed instance.
    pub deployed_situated: usize,
    /// Of those, the ones whose first instance's goal δ-box is fully covered by
    /// earlier policies (robust `pickbest` only; 0 otherwise).
    pub robust_situated: usize,
    /// Domain/goal region comparisons after the bounding-box check, per situated policy: mean.
    pub comparisons_mean: f64,
    /// … and maximum.
    pub comparisons_max: usize,
    /// Situated pairs whose best intermediate goal's flight hit terrain.
    pub blocked_choices: usize,
    /// Candidate intermediate goals scored while instantiating.
    pub candidates_scored: usize,
    /// What collision pruning removed (all zero without it).
    pub pruned: PrunedStats,
    /// Wall-clock build time, s.
    pub build_seconds: f64,
}

/// What collision pruning removed from a plan.
#[derive(Debug, Clone, Default, Serialize)]
pub struct PrunedStats {
    /// Pairs whose regions met but whose every candidate goal's flight collided.
    pub pairs: usize,
    /// Situated policies whose goal region holds the goal but whose ascent to it collides.
    pub goal_policies: usize,
    /// Goal-in-domain facts (Def. 2) whose fall from the goal to the domain's segment collides.
    pub prepares: usize,
}

/// A complete static plan: policies, prepares graph and deployment.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Configuration used.
    pub config: PlanConfig,
    /// Regions of each template.
    pub regions: Vec<TemplateRegions>,
    /// The terrain planned on.
    pub terrain: Terrain,
    /// The global goal `Z_g`.
    pub goal: Apex,
    /// Situated policies `P_S` (8).
    pub situated: SlotMap<SituatedId, SituatedPolicy>,
    /// Instantiated policies `P_I` (31), goal policies included.
    pub instantiated: SlotMap<PolicyId, InstantiatedPolicy>,
    /// Goal policies `P_G`.
    pub goal_policies: Vec<PolicyId>,
    /// The prepares graph.
    pub graph: PreparesGraph,
    /// The deployment.
    pub deployment: Deployment,
    /// Counters.
    pub stats: PlanStats,
    /// The terrain's solid geometry, when planning with collision pruning.
    pub geometry: Option<TerrainGeometry>,
}

impl Plan {
    /// Plans on `terrain` towards `goal`.
    ///
    /// Refuses a terrain longer than [`MAX_STATIC_SPAN`] or with more than
    /// [`MAX_STATIC_REGIONS`] regions: its plan would not fit in memory.
    ///
    /// # Complexity
    /// Linear in the terrain length: every region query goes through a bounding-box
    /// index bucketed along `y`, so each policy is compared only with its neighbours.
    pub fn build(config: PlanConfig, terrain: Terrain, goal: Apex) -> Result<Plan, PlanError> {
        let start = std::time::Instant::now();
        goal.check_finite()?;
        crate::plan_limits::check_size(&terrain)?;
        let regions = config.template_regions()?;
        let geometry = match config.policy.collision {
            Some(c) => Some(TerrainGeometry::new(&terrain, c)?),
            None => None,
        };
        let segments = terrain.segments(config.policy.half_length);
        if segments.is_empty() {
            return Err(PlanError::NoSegments(2.0 * config.policy.half_length));
        }
        let mut stats = PlanStats {
            segments: segments.len(),
            ..PlanStats::default()
        };
        let ctx = build::Context {
            config: &config,
            regions: &regions,
            terrain: &terrain,
            geometry: geometry.as_ref(),
        };
        let mut p = ctx.situate_policies(&segments);
        stats.situated = p.situated.len();
        let goal_policies = ctx.find_goal_policies(&mut p, goal, &mut stats);
        if goal_policies.is_empty() {
            return Err(PlanError::GoalUnreachable { goal });
        }
        stats.goal_policies = goal_policies.len();
        ctx.instantiate_policies(&mut p, &mut stats);
        stats.instantiated = p.instantiated.len();
        ctx.build_prepares_graph(&mut p, &mut stats);

        let cover = CoverageMap::new(&terrain, &regions, &p.situated);
        let robust = Robustness {
            map: &cover,
            delta: config.disturbance,
        };
        let deployment = Deployment::build(
            config.pick_best,
            Some(robust),
            &goal_policies,
            &p.situated,
            &p.instantiated,
            &p.graph,
        );
        stats.deployed = deployment.len();
        stats.deployed_situated = deployment.first_instance.len();
        stats.robust_situated = deployment.fully_covered();
        stats.build_seconds = start.elapsed().as_secs_f64();
        Ok(Plan {
            config,
            regions,
            terrain,
            goal,
            situated: p.situated,
            instantiated: p.instantiated,
            goal_policies,
            graph: p.graph,
            deployment,
            stats,
            geometry,
        })
    }
}

impl Plan {
    /// Whether the controller accepts apex `z` in the domain of situated policy `s`:
    /// the analytic domain (41), and with collision pruning also a fall that reaches
    /// the segment first.
    pub fn domain_holds(&self, s: &SituatedPolicy, z: Apex) -> bool {
        use crate::control::DeployedList;
        s.domain_holds(&self.regions[s.template], self.descent_ground(), z)
    }

    /// Whether the fall from `z` lands on the flat stretch it lands on in still air
    /// under every horizontal push up to [`PlanConfig::wind_bound`]
    /// ([`crate::descent`]). The robust domain is the deployed domains' apexes for
    /// which this holds: no controller acts on the first descent, so a start
    /// outside it is lost to a gust within the bound whatever is deployed.
    pub fn descent_is_robust(&self, z: Apex) -> bool {
        crate::descent::descent_is_robust(
            &self.terrain,
            &self.config.policy.params,
            z,
            self.config.wind_bound,
        )
    }
}
