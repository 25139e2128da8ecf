//! An experiment's settings as plain values, and what they build: the plans, the
//! world the hopper runs in, the online planner and its sensor, a sweep.
//!
//! The `stride` CLI's `plan`, `run` and `sweep` parse their options into these, and
//! the Python bindings build them from keyword arguments, so both plan and run the
//! same for the same settings. The defaults are the CLI's.

use crate::bhop::Bhop;
use crate::noise::{Noise, NoiseError};
use crate::online::OnlinePolicies;
use crate::outcome::RunResult;
use crate::runner::{
    run_with, Hopper, Policies, Setup, SimConfig, StaticPolicies, World, DEFAULT_MAP_BAND,
};
use crate::slip::Slip;
use crate::sweep::{sweep_with, SweepError, SweepOptions, SweepReport, SweepSpec};
use stride_core::collision::{CollisionError, CollisionParams, TerrainGeometry};
use stride_core::deploy::PickBest;
use stride_core::model::slip::SlipLimits;
use stride_core::model::Apex;
use stride_core::plan::{BroadPhase, Plan, PlanConfig, PlanError, PolicyDefinition};
use stride_core::region::{ShiftLimits, SlipAdjust};
use stride_core::robust::Disturbance;
use stride_core::terrain::Terrain;
use stride_online::sensing::{Sensor, SensorConfig, SensorError};
use stride_online::{FrontierMode, OnlineConfig, OnlineError, OnlinePlanner};
use thiserror::Error;

/// How to plan: the options of `stride plan` besides the terrain and the goal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanOptions {
    /// Plan without the bounding-box broad phase (quadratic; for comparison).
    pub all_pairs: bool,
    /// Fig. 7's `pickbest`.
    pub pick_best: PickBest,
    /// The robust order's bound `δ` on one stride's arrival error.
    pub disturbance: Disturbance,
    /// Body radius of the collision checks, m.
    pub body_radius: f64,
    /// Whether the planner prunes with collision checks.
    pub collision_pruning: bool,
    /// Smallest goal margin `d_g` (34) of an instantiated pair.
    pub min_goal_margin: f64,
    /// Half-width of the goal policies' success box (max-norm).
    pub goal_box: f64,
    /// Bound on a horizontal push in flight, m/s²: starts whose first descent it
    /// can move off its stretch are outside the robust domain
    /// ([`PlanConfig::wind_bound`]).
    pub wind_bound: f64,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            all_pairs: false,
            pick_best: PickBest::Robust,
            disturbance: Disturbance::default(),
            body_radius: 0.1,
            collision_pruning: true,
            min_goal_margin: 0.01,
            goal_box: 0.05,
            wind_bound: PlanConfig::default().wind_bound,
        }
    }
}

/// The default goal on `terrain`: at rest `GOAL_HEIGHT` (1.3 m) above the last
/// ground, 1 m before the terrain's end (`9.5, 1.3, 0` on `rough-10m`).
pub fn default_goal(terrain: &Terrain) -> Apex {
    let (_, end) = terrain.span();
    let h = terrain.regions().last().map_or(0.0, |r| r.height);
    Apex::new(
        end - 1.0,
        h + stride_core::terrain::generate::GOAL_HEIGHT,
        0.0,
    )
}

impl PlanOptions {
    /// The planner configuration, with `slip`'s adjustments for the SLIP model.
    pub fn config(&self, slip: Option<SlipAdjust>) -> PlanConfig {
        PlanConfig {
            broad_phase: if self.all_pairs {
                BroadPhase::AllPairs
            } else {
                BroadPhase::Indexed
            },
            pick_best: self.pick_best,
            disturbance: self.disturbance,
            goal_tolerance: self.goal_box,
            wind_bound: self.wind_bound,
            min_goal_margin: self.min_goal_margin,
            policy: self.policy(slip),
            ..PlanConfig::default()
        }
    }

    /// The policy definition of [`PlanOptions::config`]: what a controller
    /// checks lists against and builds its regions from.
    pub fn policy(&self, slip: Option<SlipAdjust>) -> PolicyDefinition {
        PolicyDefinition {
            slip,
            collision: self
                .collision_pruning
                .then(|| CollisionParams::default().with_body_radius(self.body_radius)),
            ..PolicyDefinition::default()
        }
    }

    /// [`PlanOptions::config`] with the online planner's `d_e` cap: what the
    /// planner process plans with. Its policy definition is
    /// [`PlanOptions::policy`], what the controller process checks lists against.
    pub fn online_config(&self, slip: Option<SlipAdjust>) -> PlanConfig {
        PlanConfig {
            edge_distance_cap: OnlineConfig::default().plan.edge_distance_cap,
            ..self.config(slip)
        }
    }

    /// Plans `terrain` towards `goal` ([`default_goal`] if `None`).
    pub fn build(
        &self,
        terrain: Terrain,
        goal: Option<Apex>,
        slip: Option<SlipAdjust>,
    ) -> Result<Plan, PlanError> {
        let goal = goal.unwrap_or_else(|| default_goal(&terrain));
        Plan::build(self.config(slip), terrain, goal)
    }

    /// The name of `pickbest` in a sweep's spec (`blend` with its weight).
    pub fn pick_best_name(&self) -> String {
        match self.pick_best {
            PickBest::Robust => "robust".into(),
            PickBest::Safety => "safety".into(),
            PickBest::DepthThenSafety => "depth".into(),
            PickBest::SafetyLessDepth(w) => format!("blend {w}"),
        }
    }
}

/// The running model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ModelKind {
    /// The ball-hopper of Section IV-B.
    #[default]
    Bhop,
    /// The SLIP of Section IV-A, on BHop plans adjusted as in Section VII-A.
    Slip,
}

impl ModelKind {
    /// The model's name in JSON outputs.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Bhop => "bhop",
            ModelKind::Slip => "slip",
        }
    }
}

/// The model, the disturbances and the limits of runs: the options `stride run`
/// and `stride sweep` share.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// The model simulated.
    pub model: ModelKind,
    /// Wind, sensor and ground-map noise.
    pub noise: Noise,
    /// SLIP only: the shift limits (35) (`None`: the fitted ones).
    pub slip_limits: Option<ShiftLimits>,
    /// Seed of every random draw.
    pub seed: u64,
    /// Most strides per run.
    pub max_steps: usize,
    /// Nearest-domain recovery radius of the controller (0: off, as the paper).
    pub recovery: f64,
    /// Disturbance compensation gain in `[0, 1]` (0: off, as the paper).
    pub compensation: f64,
    /// Max-norm distance to the goal that counts as reaching it.
    pub goal_tolerance: f64,
    /// Predict each stride on the planner's map and skip policies whose stride
    /// would fail ([`SimConfig::predict`]); `false` is Fig. 8's choice.
    pub predict: bool,
    /// Control with the ground height felt where the foot has touched down
    /// ([`SimConfig::feel_ground`]); `false` is the map's height, always.
    pub feel_ground: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            model: ModelKind::Bhop,
            noise: Noise::default(),
            slip_limits: None,
            seed: 1,
            max_steps: 200,
            recovery: 0.1,
            compensation: 0.0,
            goal_tolerance: 0.05,
            predict: true,
            feel_ground: true,
        }
    }
}

/// Why an experiment cannot be set up.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum PrepareError {
    /// The noise settings are refused, or the noisy map is not a terrain.
    #[error(transparent)]
    Noise(#[from] NoiseError),
    /// The true terrain's collision geometry cannot be built.
    #[error(transparent)]
    Geometry(#[from] CollisionError),
    /// The planner refused the terrain, the goal or the settings.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The online planner refused its settings or the goal.
    #[error(transparent)]
    Online(#[from] OnlineError),
    /// The online sensor refused its settings.
    #[error(transparent)]
    Sensor(#[from] SensorError),
}

/// An experiment's world, before any planning.
pub struct Base {
    /// The true terrain.
    pub truth: Terrain,
    /// The planners' map of it: the truth with the ground noise of the run's seed
    /// ([`Noise::planner_terrain`]); the static controller plan is built on it and
    /// the online sensor reads it, so both meet the same map errors.
    pub map: Terrain,
    /// Its solid geometry, for the simulator's collision checks.
    pub geometry: TerrainGeometry,
    /// Disturbances.
    pub noise: Noise,
    /// Simulation settings.
    pub config: SimConfig,
    /// The model.
    pub model: Box<dyn Hopper + Sync>,
    /// The SLIP adjustments of the plans, for the SLIP model.
    pub slip: Option<SlipAdjust>,
}

impl Base {
    /// The world the hopper runs in.
    pub fn world(&self) -> World<'_> {
        World {
            terrain: &self.truth,
            geometry: &self.geometry,
            noise: self.noise,
            config: self.config,
        }
    }
}

/// An experiment ready to run.
pub struct Experiment {
    /// The plan on the true terrain: its domain defines the starts of a sweep.
    pub ideal: Plan,
    /// The plan the controller uses (on the planner's noisy map, if any).
    pub plan: Plan,
    /// The world.
    pub base: Base,
}

impl Experiment {
    /// The setup of a static run.
    pub fn setup(&self) -> Setup<'_> {
        Setup {
            plan: &self.plan,
            terrain: &self.base.truth,
            geometry: &self.base.geometry,
            noise: self.base.noise,
            config: self.base.config,
        }
    }
}

impl RunOptions {
    /// Everything but the plans: the true terrain `truth`, the model, the settings
    /// (`path_samples` points per flight phase recorded, 0 for none).
    pub fn prepare_world(
        &self,
        plan: &PlanOptions,
        truth: Terrain,
        path_samples: usize,
    ) -> Result<Base, PrepareError> {
        let noise = self.noise;
        noise.validate()?;
        let mut slip = (self.model == ModelKind::Slip).then(SlipAdjust::default);
        if let (Some(s), Some(l)) = (slip.as_mut(), self.slip_limits) {
            s.limits = l;
        }
        let params = PolicyDefinition::default().params;
        let model: Box<dyn Hopper + Sync> = match self.model {
            ModelKind::Bhop => Box::new(Bhop { params }),
            ModelKind::Slip => Box::new(Slip {
                params,
                limits: SlipLimits::default(),
            }),
        };
        let config = SimConfig {
            max_steps: self.max_steps,
            goal_tolerance: self.goal_tolerance,
            path_samples,
            recovery: self.recovery,
            compensation: self.compensation,
            predict: self.predict,
            feel_ground: self.feel_ground,
            map_band: DEFAULT_MAP_BAND,
        };
        let collision = CollisionParams::default().with_body_radius(plan.body_radius);
        let geometry = TerrainGeometry::new(&truth, collision)?;
        let map = noise.planner_terrain(&truth, self.seed)?;
        Ok(Base {
            truth,
            map,
            geometry,
            noise,
            config,
            model,
            slip,
        })
    }

    /// The world and its plans towards `goal` ([`default_goal`] if `None`): the
    /// ideal plan on the truth, and the controller's on the map the ground noise
    /// gives (the same plan without ground noise).
    pub fn prepare(
        &self,
        plan: &PlanOptions,
        truth: Terrain,
        goal: Option<Apex>,
        path_samples: usize,
    ) -> Result<Experiment, PrepareError> {
        let base = self.prepare_world(plan, truth, path_samples)?;
        let ideal = plan.build(base.truth.clone(), goal, base.slip)?;
        let controller = if base.noise.ground > 0.0 {
            plan.build(base.map.clone(), goal, base.slip)?
        } else {
            ideal.clone()
        };
        Ok(Experiment {
            ideal,
            plan: controller,
            base,
        })
    }
}

/// The online planner's and its sensor's options (`stride run --planner online`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnlineOptions {
    /// How far ahead of the apex the sensor sees, m.
    pub range: f64,
    /// How far behind the apex the sensor sees, m.
    pub sensor_behind: f64,
    /// Policies further than this behind the robot are retired, m.
    pub keep_behind: f64,
    /// Which policies stand in for a goal not yet sensed.
    pub frontier: FrontierMode,
    /// A wall over unsensed ground in the collision geometry (slower updates).
    pub wall_unsensed: bool,
    /// Deploy by the robust cost first (`false`: by strides alone).
    pub robust: bool,
}

impl Default for OnlineOptions {
    fn default() -> Self {
        OnlineOptions {
            range: 3.0,
            sensor_behind: 0.5,
            keep_behind: 1.0,
            frontier: FrontierMode::Viable,
            wall_unsensed: false,
            robust: true,
        }
    }
}

impl OnlineOptions {
    /// The online planner's configuration for `plan`'s options.
    pub fn config(&self, plan: &PlanOptions, slip: Option<SlipAdjust>) -> OnlineConfig {
        OnlineConfig {
            plan: plan.online_config(slip),
            keep_behind: self.keep_behind,
            frontier: self.frontier,
            wall_unsensed: self.wall_unsensed,
            robust: self.robust,
            ..OnlineConfig::default()
        }
    }

    /// An online planner towards `goal` that knows nothing yet.
    pub fn planner(
        &self,
        plan: &PlanOptions,
        slip: Option<SlipAdjust>,
        goal: Apex,
    ) -> Result<OnlinePlanner, OnlineError> {
        OnlinePlanner::new(self.config(plan, slip), goal)
    }

    /// The sensor over the true terrain; `height_noise` is the ground-map noise.
    pub fn sensor(
        &self,
        truth: &Terrain,
        height_noise: f64,
        seed: u64,
    ) -> Result<Sensor, SensorError> {
        let config = SensorConfig {
            range: self.range,
            behind: self.sensor_behind,
            height_noise,
            seed,
        };
        Sensor::new(config, truth)
    }

    /// The planner and the sensor of one rolling-horizon run on `base`. The
    /// sensor reads `base.map`, the map the static planner is given, so that the
    /// two planners are compared on the same map errors.
    pub fn policies(
        &self,
        plan: &PlanOptions,
        base: &Base,
        goal: Apex,
        seed: u64,
    ) -> Result<OnlinePolicies, PrepareError> {
        Ok(OnlinePolicies::new(
            self.planner(plan, base.slip, goal)?,
            self.sensor(&base.map, 0.0, seed)?,
        ))
    }

    /// The frontier and order in a sweep's spec (`viable robust`, `… wall`).
    pub fn spec_name(&self) -> String {
        // The mode's own name, as the CLI's `--frontier` value spells it.
        let frontier = format!("{:?}", self.frontier).to_lowercase();
        let order = if self.robust { "robust" } else { "strides" };
        let wall = if self.wall_unsensed { " wall" } else { "" };
        format!("{frontier} {order}{wall}")
    }
}

/// One rolling-horizon run from `start` with the random stream `rng`: the
/// planner knows only what the sensor has seen. Returns the run and the policy
/// source (its updates, latencies and first planner error).
pub fn run_online(
    online: &OnlineOptions,
    plan: &PlanOptions,
    run: &RunOptions,
    base: &Base,
    goal: Apex,
    start: Apex,
    rng: &mut rand_chacha::ChaCha8Rng,
) -> Result<(RunResult, OnlinePolicies), PrepareError> {
    let mut pol = online.policies(plan, base, goal, run.seed)?;
    let r = run_with(base.model.as_ref(), &mut pol, &base.world(), start, rng);
    Ok((r, pol))
}

/// The options of a sweep that change its outcomes, for its spec; `base` is the
/// world [`RunOptions::prepare_world`] made of `run`.
pub fn sweep_options(
    plan: &PlanOptions,
    run: &RunOptions,
    online: Option<&OnlineOptions>,
    base: &Base,
) -> SweepOptions {
    let d = plan.disturbance;
    SweepOptions {
        pick_best: plan.pick_best_name(),
        disturbance: [d.y, d.z, d.ydot],
        goal_box: plan.goal_box,
        min_goal_margin: plan.min_goal_margin,
        body_radius: plan.body_radius,
        collision_pruning: plan.collision_pruning,
        recovery: base.config.recovery,
        compensation: base.config.compensation,
        frontier: online.map(OnlineOptions::spec_name).unwrap_or_default(),
        slip_limits: (run.model == ModelKind::Slip).then(|| {
            let l = base.slip.unwrap_or_default().limits;
            [l.magnitude, l.slope_a, l.slope_b, l.w0]
        }),
        sensor_behind: online.map(|o| o.sensor_behind),
        keep_behind: online.map(|o| o.keep_behind),
        predict: base.config.predict,
        feel_ground: base.config.feel_ground,
        wind_bound: plan.wind_bound,
    }
}

/// Why a sweep of an experiment cannot run.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum ExperimentSweepError {
    /// The online planner or sensor of the runs is refused.
    #[error(transparent)]
    Prepare(#[from] PrepareError),
    /// The grid or the shard is refused.
    #[error(transparent)]
    Sweep(#[from] SweepError),
}

/// Sweeps the starts of `spec`'s grid in `ideal`'s domain in the world `base`:
/// under `plan` (the controller's plan, `ideal` itself without ground noise), or,
/// with `online = Some((o, options))`, a fresh online planner and sensor per start.
/// `shard = Some((k, n))` runs only the starts `≡ k (mod n)`. Runs on rayon's
/// global pool.
pub fn sweep_experiment(
    ideal: &Plan,
    plan: &Plan,
    base: &Base,
    spec: SweepSpec,
    shard: Option<(usize, usize)>,
    progress: bool,
    online: Option<(&OnlineOptions, &PlanOptions)>,
) -> Result<SweepReport, ExperimentSweepError> {
    let model = base.model.as_ref();
    let world = base.world();
    let Some((o, p)) = online else {
        let make = || -> Box<dyn Policies> { Box::new(StaticPolicies(plan)) };
        return Ok(sweep_with(
            model, ideal, &world, spec, shard, progress, &make,
        )?);
    };
    // Every run starts with a planner that knows nothing, on the truth seen
    // through the sensor (with the ground noise as height error).
    let goal = plan.goal;
    let seed = spec.seed;
    o.policies(p, base, goal, seed)?;
    let make = || -> Box<dyn Policies> {
        Box::new(
            o.policies(p, base, goal, seed)
                .expect("the same settings were accepted above"),
        )
    };
    Ok(sweep_with(
        model, ideal, &world, spec, shard, progress, &make,
    )?)
}
