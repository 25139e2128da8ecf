//! The static planner: terrain → segments → situated → instantiated → prepares
//! graph → deployment (the data flow of `docs/ARCHITECTURE.md`), for a goal known
//! in advance and a terrain known in full.

use crate::collision::{CollisionError, CollisionParams, TerrainGeometry};
use crate::deploy::{Deployment, PickBest, Robustness};
use crate::goal_set::goal_in_box;
use crate::index::BoxIndex;
use crate::instantiate::{choose_goal_with, ChoiceTable, ChoiceWork};
use crate::model::{Apex, ModelError, Params};
use crate::policy::{InstantiatedPolicy, PolicyId, SituatedId, SituatedPolicy};
use crate::prepares::PreparesGraph;
use crate::region::{RegionError, SlipAdjust, TemplateRegions};
use crate::robust::{CoverageMap, Disturbance};
use crate::safety::{safety, SafetyWeights};
use crate::template::{paper_templates, PolicyTemplate};
use crate::terrain::{Segment, Terrain};
use serde::Serialize;
use slotmap::SlotMap;
use thiserror::Error;

/// Largest component of the disturbance bound `δ` (m, m, m/s): every instance's
/// robust cost looks up the cells its goal's δ-box can meet, so their number grows
/// with `δ`. At 10 (ten leg lengths) `stride plan` on `rough-10m` took 2.8 s
/// against 1.6 s at the default `δ`; a bound that large already covers the course.
pub const MAX_DISTURBANCE: f64 = 10.0;

pub use crate::plan_limits::{MAX_STATIC_REGIONS, MAX_STATIC_SPAN};

/// What the planner is built from.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanConfig {
    /// The hopper.
    pub params: Params,
    /// Half segment length `l` (the paper's `2l = 0.15 m`).
    pub half_length: f64,
    /// The templates (4); default the paper's twenty (33).
    pub templates: Vec<PolicyTemplate>,
    /// Weights of the safety measure (34).
    pub weights: SafetyWeights,
    /// How candidate pairs of regions are found.
    pub broad_phase: BroadPhase,
    /// How the deployment orders policies.
    pub pick_best: PickBest,
    /// Plan BHop policies for a SLIP runner, with the adjustments of Section VII-A.
    pub slip: Option<SlipAdjust>,
    /// Pairs whose best intermediate goal lies closer than this to the prepared
    /// domain's boundary (`d_g` of (34)) are not instantiated: such a goal is missed
    /// by any disturbance. 0 keeps every pair, as the paper; the default, 1 cm,
    /// drops 8 % of the instances on `rough-10m` but only 3 of its 4 870
    /// global-domain starts, and on `well-14m` lifts BHop success under sensor
    /// noise from 5 % to 98 %.
    pub min_goal_margin: f64,
    /// Body–ground collision pruning (issue 4): the nominal flight of every
    /// intermediate goal, and the fall from any apex the controller accepts, must
    /// clear the terrain with the body of this radius and the leg. `None` plans for
    /// the paper's point hopper that passes through walls.
    pub collision: Option<CollisionParams>,
    /// Saturate `d_e` of (34) at this distance, m. `None` (the default) is the
    /// paper's measure. The online planner needs a cap: without one, revealing the
    /// far end of a long platform changes `d_e`, hence the safety, of every policy
    /// on it, and an update's cost would follow the platform's length instead of
    /// the change. Past a metre of flat ground on both sides no stride can tell.
    pub edge_distance_cap: Option<f64>,
    /// The bound `δ` on one stride's arrival error that the robust `pickbest`
    /// ([`PickBest::Robust`]) orders by.
    pub disturbance: Disturbance,
    /// Half-width of the success box around the goal, in every apex coordinate
    /// (the runner's goal tolerance): situated policies whose feasible goal region
    /// meets it are goal policies ([`crate::goal_set`]). 0 is the paper's test.
    pub goal_tolerance: f64,
}

/// How the planner finds the pairs of regions to compare.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BroadPhase {
    /// Through the bounding-box index (Section V-A): linear in terrain length.
    #[default]
    Indexed,
    /// Every pair of situated policies goes to the exact comparison, and every
    /// goal is tested against every domain: quadratic. The baseline the index is
    /// measured against.
    AllPairs,
}

impl Default for PlanConfig {
    fn default() -> Self {
        PlanConfig {
            params: Params::default(),
            half_length: 0.075,
            templates: paper_templates(),
            weights: SafetyWeights::default(),
            broad_phase: BroadPhase::default(),
            pick_best: PickBest::default(),
            slip: None,
            min_goal_margin: 0.01,
            collision: Some(CollisionParams::default()),
            edge_distance_cap: None,
            disturbance: Disturbance::default(),
            goal_tolerance: 0.05,
        }
    }
}

impl PlanConfig {
    /// `segment` with its `d_e` saturated at [`PlanConfig::edge_distance_cap`].
    pub fn capped(&self, mut segment: Segment) -> Segment {
        if let Some(cap) = self.edge_distance_cap {
            segment.edge_distance = segment.edge_distance.min(cap);
        }
        segment
    }

    /// Refuses a configuration the planner cannot plan with: parameters that are
    /// not positive, NaN or negative margins, weights, tolerances and bounds (a NaN
    /// margin would silently drop every pair). [`Plan::build`] and the online
    /// planner call it, through [`PlanConfig::template_regions`].
    pub fn validate(&self) -> Result<(), PlanError> {
        self.params.validate().map_err(PlanError::Params)?;
        let nonneg = |what: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(PlanError::Config(format!(
                    "{what} must be a finite number ≥ 0, got {v}"
                )))
            }
        };
        nonneg("the minimum goal margin", self.min_goal_margin)?;
        nonneg("the safety weight w_e", self.weights.edge)?;
        nonneg("the safety weight w_g", self.weights.goal)?;
        if let PickBest::SafetyLessDepth(w) = self.pick_best {
            if !w.is_finite() {
                return Err(PlanError::Config(format!(
                    "the depth weight must be a finite number, got {w}"
                )));
            }
        }
        if self.templates.is_empty() {
            return Err(PlanError::Config("no policy templates".to_string()));
        }
        if !(self.half_length > 0.0 && self.half_length.is_finite()) {
            return Err(PlanError::Config(format!(
                "half segment length must be positive, got {}",
                self.half_length
            )));
        }
        let d = self.disturbance;
        if !(d.is_valid() && [d.y, d.z, d.ydot].iter().all(|v| *v <= MAX_DISTURBANCE)) {
            return Err(PlanError::Config(format!(
                "the disturbance bound must be finite, non-negative and at most \
                 {MAX_DISTURBANCE}, got {d:?}"
            )));
        }
        if !(self.goal_tolerance.is_finite() && self.goal_tolerance >= 0.0) {
            return Err(PlanError::Config(format!(
                "the goal tolerance must be finite and non-negative, got {}",
                self.goal_tolerance
            )));
        }
        if let Some(cap) = self.edge_distance_cap {
            if cap.is_nan() || cap <= 0.0 {
                return Err(PlanError::Config(format!(
                    "edge distance cap must be positive, got {cap}"
                )));
            }
        }
        Ok(())
    }

    /// Builds the regions of every template, in order, after [`PlanConfig::validate`].
    pub fn template_regions(&self) -> Result<Vec<TemplateRegions>, PlanError> {
        self.validate()?;
        Ok(self
            .templates
            .iter()
            .enumerate()
            .map(|(i, t)| {
                TemplateRegions::with_adjustment(i, *t, self.params, self.half_length, self.slip)
            })
            .collect::<Result<Vec<_>, _>>()?)
    }
}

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
    /// Bad configuration.
    #[error("invalid planner configuration: {0}")]
    Config(String),
    /// Bad hopper parameters.
    #[error("invalid hopper parameters: {0}")]
    Params(#[source] ModelError),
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
        let geometry = match config.collision {
            Some(c) => Some(TerrainGeometry::new(&terrain, c)?),
            None => None,
        };
        let segments = terrain.segments(config.half_length);
        if segments.is_empty() {
            return Err(PlanError::NoSegments(2.0 * config.half_length));
        }
        let mut stats = PlanStats {
            segments: segments.len(),
            ..PlanStats::default()
        };

        // P_S (8), with an index over their domains.
        let mut situated = SlotMap::with_key();
        let mut domains: BoxIndex<SituatedId> = BoxIndex::default();
        let mut graph = PreparesGraph::new();
        for seg in &segments {
            let seg = config.capped(*seg);
            for r in &regions {
                let s = SituatedPolicy::new(r, seg);
                let id = situated.insert(s);
                domains.insert(id, s.domain_box);
                graph.add_situated(id);
            }
        }
        stats.situated = situated.len();

        let mut instantiated: SlotMap<PolicyId, InstantiatedPolicy> = SlotMap::with_key();
        let w = config.weights;

        // findGoalPolicies: situated policies whose goal region meets the success
        // box around Z_g and whose ascent to their goal clears the terrain.
        let mut goal_policies = Vec::new();
        let ground = geometry.as_ref().map(|_| &terrain);
        for (sid, s) in &situated {
            let r = &regions[s.template];
            let Some(g) = goal_in_box(s, r, &config.params, ground, goal, config.goal_tolerance)
            else {
                if ground.is_some() && s.goal_contains(r, goal) {
                    stats.pruned.goal_policies += 1;
                }
                continue;
            };
            let id = instantiated.insert(InstantiatedPolicy {
                situated: sid,
                goal: g,
                target: None,
                goal_margin: 0.0,
                safety: safety(&w, s.segment.edge_distance, 0.0),
            });
            goal_policies.push(id);
        }
        if goal_policies.is_empty() {
            return Err(PlanError::GoalUnreachable { goal });
        }
        stats.goal_policies = goal_policies.len();

        // instantiatePolicies (31): one instance per pair i ⪰_c j (Def. 1).
        let mut work = ChoiceWork::default();
        let mut table = ChoiceTable::new();
        let ids: Vec<SituatedId> = situated.keys().collect();
        for &i in &ids {
            let si = situated[i];
            let ri = &regions[si.template];
            let mut cands = Vec::new();
            match config.broad_phase {
                BroadPhase::Indexed => {
                    domains.for_each_intersecting(&si.goal_box, |j, _| cands.push(j))
                }
                BroadPhase::AllPairs => cands.extend(ids.iter().copied()),
            }
            stats.comparisons_max = stats.comparisons_max.max(cands.len());
            stats.comparisons_mean += cands.len() as f64;
            for j in cands {
                let sj = situated[j];
                let rj = &regions[sj.template];
                let mut wk = ChoiceWork::default();
                let shape = table.entry(ri, &si, rj, &sj);
                let choice = choose_goal_with(
                    &shape,
                    ri,
                    &si,
                    rj,
                    &sj,
                    &terrain,
                    geometry.as_ref(),
                    &mut wk,
                );
                stats.pruned.pairs += usize::from(wk.pruned);
                if let Some(c) = choice.filter(|c| c.margin >= config.min_goal_margin) {
                    instantiated.insert(InstantiatedPolicy {
                        situated: i,
                        goal: c.goal,
                        target: Some(j),
                        goal_margin: c.margin,
                        safety: safety(&w, si.segment.edge_distance, c.margin),
                    });
                }
                work.candidates += wk.candidates;
                stats.blocked_choices += usize::from(wk.blocked);
            }
        }
        stats.comparisons_mean /= ids.len().max(1) as f64;
        stats.candidates_scored = work.candidates;
        stats.instantiated = instantiated.len();

        // buildPreparesGraph (Def. 2).
        let mut pruned_prepares = 0;
        for (a, inst) in &instantiated {
            graph.add_instantiated(a, inst.situated);
        }
        for (a, inst) in &instantiated {
            if inst.target.is_none() {
                continue; // a goal policy ends the run; its goal prepares nothing
            }
            let mut add = |s: SituatedId| {
                let sp = &situated[s];
                let r = &regions[sp.template];
                if r.domain_contains(sp.to_local(inst.goal)) {
                    if geometry.is_none()
                        || sp.descent_is_clear(&config.params, &terrain, inst.goal)
                    {
                        graph.add_prepares(a, s);
                    } else {
                        pruned_prepares += 1;
                    }
                }
            };
            match config.broad_phase {
                BroadPhase::Indexed => domains.for_each_containing(inst.goal, |s, _| add(s)),
                BroadPhase::AllPairs => ids.iter().for_each(|&s| add(s)),
            }
        }
        stats.pruned.prepares = pruned_prepares;
        stats.edges = graph.prepares_pairs();
        stats.stored_edges = graph.edge_count();

        let cover = CoverageMap::new(&terrain, &regions, &situated);
        let robust = Robustness {
            map: &cover,
            delta: config.disturbance,
        };
        let deployment = Deployment::build(
            config.pick_best,
            Some(robust),
            &goal_policies,
            &situated,
            &instantiated,
            &graph,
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
            situated,
            instantiated,
            goal_policies,
            graph,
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
}
