//! [`OnlinePlanner`]: the prepares graph and the deployment, updated in place as
//! terrain streams in.
//!
//! # What an update does
//! A patch merges into the [`KnownTerrain`], which reports the intervals where
//! the ground changed. Every cached result of the planner records the `y`-interval
//! of ground it read, and exactly the results whose interval meets a change are
//! recomputed ([`situate`](self) module docs list them): segments and their
//! situated policies, the intermediate goal of each pair (31) (whose nominal
//! flights read the ground between the two segments), the prepares facts (Def. 2,
//! whose falls read the ground below the goal), the goal policies. New segments are
//! situated and connected only to policies whose bounding boxes meet theirs
//! (Section V-A). The cost-to-goal is then repaired ([`crate::cost`]), and the
//! deployment follows the costs. The work is proportional to the policies near the
//! change, not to the known terrain.
//!
//! # The deployment order
//! The key of an instance is `(robust cost, cost, −safety (34), content)`: the
//! robust cost of [`robust`](self) first (off with [`OnlineConfig::robust`]),
//! fewest strides to the goal next, the safest of those next, and then the
//! (segment, template, target segment, target template) tuple so the order never
//! depends on id allocation. While the goal is not sensed, the frontier and the
//! holds of [`viable`](self) stand in for it. The deployed list holds each situated
//! policy's first instance, the only one the stride controller (Fig. 8) can select,
//! since all instances of a situated policy share its domain.
//!
//! # Equivalence
//! Given the same terrain, an [`OnlinePlanner`] fed any sequence of patches ends
//! with the policies, prepares facts and goal policies of
//! [`stride_core::plan::Plan::build`] on that terrain (with the same
//! [`PlanConfig`]), and with the costs of a planner fed the whole terrain at once.
//! `tests/online.rs` checks both.

mod chain;
mod choose;
mod deploy;
mod par;
mod retire;
mod robust;
mod rows;
mod situate;
mod viable;

use crate::cost::Costs;
use crate::known::KnownTerrain;
use crate::patch::{PatchError, TerrainPatch};
use crate::snapshot::{ListEntry, PolicyList};
use par::on_pool;
use serde::Serialize;
use slotmap::{SecondaryMap, SlotMap};
use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Instant;
use stride_core::collision::{CollisionError, TerrainGeometry};
use stride_core::index::{BandIndex, BoxIndex, PointIndex, DEFAULT_BUCKET, POINT_YDOT_BUCKET};
use stride_core::instantiate::ChoiceTable;
use stride_core::model::{Apex, ModelError};
use stride_core::plan::{ConfigError, PlanConfig, PlanError, PolicyDefinition};
use stride_core::policy::{InstantiatedPolicy, PolicyId, SituatedId, SituatedPolicy};
use stride_core::prepares::PreparesGraph;
use stride_core::region::TemplateRegions;
use stride_core::step_bands::StepBands;
use stride_core::template::Interval;
use stride_core::terrain::{Segment, Terrain, TerrainError};
use thiserror::Error;

pub use chain::DeployKey;
pub use viable::{HOLD, WALL_HEIGHT};

/// How the frontier stands in for the goal while the goal window is open.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[non_exhaustive]
pub enum FrontierMode {
    /// Only viable policies get provisional costs, and viable policies away from
    /// the frontier hold ([`viable`](self) module docs): the robot never runs into a
    /// dead end on ground it has not seen.
    #[default]
    Viable,
    /// Every frontier policy is a provisional goal and unsensed ground is free: the
    /// optimistic frontier of earlier versions, for comparison.
    Optimistic,
}

/// Configuration of the online planner.
#[derive(Debug, Clone, PartialEq)]
pub struct OnlineConfig {
    /// The planner's templates, parameters, weights, collision pruning and minimum
    /// goal margin, as for the static planner (its `pick_best` and `broad_phase`
    /// are not used). The default caps `d_e` at 1 m
    /// ([`PlanConfig::edge_distance_cap`]) so that updates stay local.
    pub plan: PlanConfig,
    /// Frontier policies act as provisional goals when the goal lies beyond the
    /// known ground (default on).
    pub provisional_goals: bool,
    /// Only policies on segments this close to the edge of the sensed ground act as
    /// provisional goals, m (default 1). Deeper policies could, by their boxes,
    /// also jump onto unsensed ground (the fastest templates reach 1.6 m ahead),
    /// but planning through them commits the robot to fast, narrow strides towards
    /// ground it has not seen; from the last metre it still can, and the robot
    /// must reach it on sensed ground first.
    pub frontier_depth: f64,
    /// Retire policies behind the robot (default on): those whose segment lies more
    /// than [`OnlineConfig::keep_behind`] behind its apex.
    pub retire: bool,
    /// How far behind the robot's apex policies are kept, m (default 1).
    pub keep_behind: f64,
    /// Which policies may stand in for the goal while it is not sensed (default
    /// [`FrontierMode::Viable`]).
    pub frontier: FrontierMode,
    /// With [`FrontierMode::Viable`], a wall over unsensed ground beyond the open
    /// edge in the collision geometry (default off; see the
    /// [`viable`](self) module docs).
    pub wall_unsensed: bool,
    /// Deploy by the robust cost first ([`robust`](self) module docs), with the
    /// static planner's δ ([`PlanConfig::disturbance`]); default on. Off: by
    /// strides to the goal alone.
    pub robust: bool,
}

impl Default for OnlineConfig {
    fn default() -> Self {
        OnlineConfig {
            plan: PlanConfig {
                edge_distance_cap: Some(1.0),
                ..PlanConfig::default()
            },
            provisional_goals: true,
            frontier_depth: 1.0,
            retire: true,
            keep_behind: 1.0,
            frontier: FrontierMode::default(),
            wall_unsensed: false,
            robust: true,
        }
    }
}

/// Why an update is refused. A refused update changes nothing.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum OnlineError {
    /// A malformed terrain patch.
    #[error(transparent)]
    Patch(#[from] PatchError),
    /// The merged terrain is invalid (cannot happen for validated patches).
    #[error(transparent)]
    Terrain(#[from] TerrainError),
    /// Bad configuration or templates.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// Bad collision parameters.
    #[error(transparent)]
    Collision(#[from] CollisionError),
    /// The goal has a NaN or infinite component.
    #[error("goal: {0}")]
    Goal(ModelError),
    /// The apex state has a NaN or infinite component.
    #[error("apex state: {0}")]
    Apex(ModelError),
    /// The apex lies beyond [`crate::limits::MAX_COORDINATE`].
    #[error("apex state at y = {y} m: |y| must be at most {max} m")]
    ApexRange {
        /// The apex's `y`, m.
        y: f64,
        /// [`crate::limits::MAX_COORDINATE`].
        max: f64,
    },
    /// The apex lies further from the last accepted one (or, for the first, from
    /// the known ground) than a stride can take the robot; refused until the next
    /// apex confirms it ([`OnlinePlanner::apex`]).
    #[error("apex state at y = {y} m lies {distance} m from the robot's last position [{lo}, {hi}], more than a stride can take it ({limit} m); ignored unless the next apex confirms it")]
    ApexJump {
        /// The apex's `y`, m.
        y: f64,
        /// Where the robot was known to be (the last apex, or the known ground), m.
        lo: f64,
        /// …
        hi: f64,
        /// How far the apex lies from it, m.
        distance: f64,
        /// The longest stride of the templates plus [`crate::limits::APEX_JUMP_SLACK`], m.
        limit: f64,
    },
}

/// What one update did.
#[derive(Debug, Clone, Default, Serialize)]
pub struct UpdateReport {
    /// Length of ground that changed (newly seen or corrected), m.
    pub changed_metres: f64,
    /// Situated policies added and removed.
    pub situated_added: usize,
    /// …
    pub situated_removed: usize,
    /// Instantiated policies added and removed (goal policies included).
    pub instances_added: usize,
    /// …
    pub instances_removed: usize,
    /// Pairs whose intermediate goal was (re)computed.
    pub pairs_evaluated: usize,
    /// Nodes the cost repair settled.
    pub settled: usize,
    /// Wall-clock time, s.
    pub seconds: f64,
    /// … of which choosing intermediate goals (31), s.
    pub choose_seconds: f64,
    /// … setting prepares facts (Def. 2), s.
    pub facts_seconds: f64,
    /// … repairing costs and the deployment, s.
    pub repair_seconds: f64,
}

/// Live counts.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct OnlineStats {
    /// Segments.
    pub segments: usize,
    /// Situated policies.
    pub situated: usize,
    /// Instantiated policies (goal policies included).
    pub instantiated: usize,
    /// Goal policies.
    pub goal_policies: usize,
    /// Stored prepares facts (`a → s` edges).
    pub facts: usize,
    /// Deployed entries (situated policies with a finite-cost instance).
    pub deployed: usize,
    /// Frontier policies holding a provisional cost.
    pub provisional: usize,
    /// Pieces of known terrain held.
    pub known_pieces: usize,
    /// Situated policies in the viable set (0 once the goal window is closed).
    pub viable: usize,
}

/// A segment slot of the global grid and the policies situated on it.
#[derive(Debug, Clone)]
struct Slot {
    segment: Segment,
    situated: Vec<SituatedId>,
}

/// A policy whose cost's inputs changed: a situated policy (its instances or
/// provisional cost), or an instance (its facts, or itself new); the repair
/// touches the instance's situated policy and refreshes the instance's cost.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Touched {
    Situated(SituatedId),
    Instance(PolicyId),
}

/// Where the choices of the pairs `(i, j)` of one `i` read the ground.
#[derive(Debug, Clone, Default)]
struct PairReads {
    /// `(j, lo, hi)` for each pair whose choice read ground.
    pairs: Vec<(SituatedId, f64, f64)>,
    /// Hull of the intervals: a change outside it concerns none of them.
    hull: (f64, f64),
}

/// Distances, derived from the templates' boxes, that bound what a result reads.
#[derive(Debug, Clone, Copy)]
struct Reach {
    /// Extremes of the domain boxes' `y`, relative to the segment centre.
    dom_lo: f64,
    dom_hi: f64,
    /// Extremes of the goal boxes' `y`, relative to the segment centre.
    goal_lo: f64,
    goal_hi: f64,
    /// Longest stride: goal-box front less domain-box back, over templates.
    stride: f64,
    /// From a segment centre, how far the terrain read by its pairs can reach.
    pair: f64,
}

impl Reach {
    /// The reach of `regions`' boxes, for segments of `policy`'s length.
    fn of(regions: &[TemplateRegions], policy: &PolicyDefinition) -> Reach {
        let l = policy.half_length;
        let fold = |f: &dyn Fn(&TemplateRegions) -> f64, min: bool| {
            regions.iter().map(f).fold(
                if min {
                    f64::INFINITY
                } else {
                    f64::NEG_INFINITY
                },
                |a, b| if min { a.min(b) } else { a.max(b) },
            )
        };
        let dom_lo = fold(&|r| r.domain_box.y.lo, true);
        let dom_hi = fold(&|r| r.domain_box.y.hi, false);
        let goal_lo = fold(&|r| r.goal_box.y.lo, true);
        let goal_hi = fold(&|r| r.goal_box.y.hi, false);
        let stride = fold(&|r| r.goal_box.y.hi - r.domain_box.y.lo, false)
            .max(fold(&|r| r.domain_box.y.hi - r.goal_box.y.lo, false));
        let body = policy.collision.map_or(0.0, |c| c.body_radius);
        // A pair's flights run from liftoff near segment i to touchdown on a segment
        // j whose domain meets i's goal box; half a metre covers the stance shift.
        let pair = (goal_hi - dom_lo).max(dom_hi - goal_lo) + 2.0 * l + body + 0.5;
        Reach {
            dom_lo,
            dom_hi,
            goal_lo,
            goal_hi,
            stride,
            pair,
        }
    }
}

/// The templates' domain-box velocity bands (33), each once, and each
/// template's band.
fn velocity_bands(regions: &[TemplateRegions]) -> (Vec<Interval>, Vec<usize>) {
    let mut bands: Vec<Interval> = Vec::new();
    let template_band = regions
        .iter()
        .map(|r| {
            let v = r.domain_box.ydot;
            bands.iter().position(|b| *b == v).unwrap_or_else(|| {
                bands.push(v);
                bands.len() - 1
            })
        })
        .collect();
    (bands, template_band)
}

/// The incremental planner; see the [module docs](self).
#[derive(Debug)]
pub struct OnlinePlanner {
    config: OnlineConfig,
    regions: Arc<Vec<TemplateRegions>>,
    reach: Reach,
    goal: Apex,
    known: KnownTerrain,
    terrain: Option<Arc<Terrain>>,
    /// Shared with the pipelined goal choice ([`choose::ChooseJob`]).
    geometry: Option<Arc<TerrainGeometry>>,
    slots: BTreeMap<i64, Slot>,
    /// Shared with the pipelined goal choice ([`choose::ChooseJob`]), which
    /// only reads; written through `Arc::make_mut` when no job holds it.
    situated: Arc<SlotMap<SituatedId, SituatedPolicy>>,
    instantiated: SlotMap<PolicyId, InstantiatedPolicy>,
    graph: PreparesGraph,
    domains: BoxIndex<SituatedId>,
    /// The domain boxes again, by `ẏ` band, for point queries.
    domain_points: BandIndex<SituatedId>,
    /// Each template's band in `domain_points`.
    template_band: Vec<usize>,
    goal_boxes: BoxIndex<SituatedId>,
    goal_points: PointIndex<PolicyId>,
    /// Instances whose goal was chosen in the key's domain (31).
    targeted_by: SecondaryMap<SituatedId, Vec<PolicyId>>,
    /// The instance of each pair `(i, j)`.
    /// (Per `i`, as `(j, instance)`: pairs are chosen sorted by `i`, so an update
    /// reads and writes one short list at a time, not a map of every pair.)
    pair_instance: SecondaryMap<SituatedId, Vec<(SituatedId, PolicyId)>>,
    /// For each `i`, the pairs `(i, j)` whose choice read terrain, and where.
    pair_reads: SecondaryMap<SituatedId, PairReads>,
    goal_instance: SecondaryMap<SituatedId, PolicyId>,
    costs: Costs,
    /// Each instance's deployment key: its cost `1 + min c(domain)`, refreshed
    /// after each repair for the instances whose domains' costs or facts changed,
    /// with its safety and content, kept so that a key costs one lookup.
    inst_key: SecondaryMap<PolicyId, DeployKey>,
    /// The terrain-free part of (31), per pair shape.
    table: ChoiceTable,
    /// The height steps at which each template pair can have a goal at all:
    /// pairs outside them are never enumerated.
    step_bands: StepBands,
    /// Provisional cost-to-go of frontier and hold policies.
    frontier: SecondaryMap<SituatedId, f64>,
    /// Each instance's cells ([`robust`](self) module docs), and what to refresh.
    inst_cells: SecondaryMap<PolicyId, stride_core::robust::Cells>,
    cells_stale: Vec<(f64, f64)>,
    cells_fresh: Vec<PolicyId>,
    /// The robust cost of the instances of finite one, as last solved.
    inst_robust: robust::Solved,
    /// The viable set ([`viable`](self) module docs), while it applies.
    viable: SecondaryMap<SituatedId, ()>,
    /// The walls over unsensed ground in the collision geometry.
    walls: viable::Walls,
    /// Each situated policy's first instance, in deployed order.
    deployment: deploy::Deployment,
    /// Policies whose costs' inputs may have changed, to touch before the repair.
    touched: Vec<Touched>,
    robot: Option<Apex>,
    /// An apex refused as a jump, which the next apex may confirm ([`OnlinePlanner::apex`]).
    pending_apex: Option<Apex>,
    /// Stop the cost repair at the robot (LPA*'s termination); off: settle all.
    focus: bool,
    version: u64,
    peak_policies: usize,
}

impl OnlinePlanner {
    /// A planner that knows no terrain yet, planning towards `goal`.
    pub fn new(config: OnlineConfig, goal: Apex) -> Result<Self, OnlineError> {
        goal.check_bounded().map_err(OnlineError::Goal)?;
        for (what, v) in [
            ("keep_behind", config.keep_behind),
            ("frontier_depth", config.frontier_depth),
        ] {
            if v.is_nan() || v < 0.0 {
                return Err(PlanError::Config(ConfigError::Negative { what, value: v }).into());
            }
        }
        if let Some(c) = &config.plan.policy.collision {
            c.validate()?;
        }
        let regions = config.plan.template_regions()?;
        let reach = Reach::of(&regions, &config.plan.policy);
        let step_bands = StepBands::new(&regions, config.plan.policy.half_length);
        let (bands, template_band) = velocity_bands(&regions);
        Ok(OnlinePlanner {
            domain_points: BandIndex::new(DEFAULT_BUCKET, bands),
            template_band,
            reach,
            regions: Arc::new(regions),
            config,
            goal,
            known: KnownTerrain::new(),
            terrain: None,
            geometry: None,
            slots: BTreeMap::new(),
            situated: Arc::new(SlotMap::with_key()),
            instantiated: SlotMap::with_key(),
            graph: PreparesGraph::new(),
            domains: BoxIndex::default(),
            goal_boxes: BoxIndex::default(),
            goal_points: PointIndex::new(DEFAULT_BUCKET, POINT_YDOT_BUCKET),
            targeted_by: SecondaryMap::new(),
            pair_instance: SecondaryMap::new(),
            pair_reads: SecondaryMap::new(),
            goal_instance: SecondaryMap::new(),
            costs: Costs::default(),
            inst_key: SecondaryMap::new(),
            table: ChoiceTable::new(),
            step_bands,
            frontier: SecondaryMap::new(),
            inst_cells: SecondaryMap::new(),
            cells_stale: Vec::new(),
            cells_fresh: Vec::new(),
            inst_robust: robust::Solved::default(),
            viable: SecondaryMap::new(),
            walls: viable::Walls::default(),
            deployment: deploy::Deployment::default(),
            touched: Vec::new(),
            robot: None,
            pending_apex: None,
            focus: true,
            version: 0,
            peak_policies: 0,
        })
    }

    /// Merges `patches` (all validated first: one malformed patch refuses the whole
    /// batch) and updates the policies, the graph, the costs and the deployment in
    /// place. Many patches in one call cost one update: the runtime coalesces
    /// bursts this way.
    pub fn update(&mut self, patches: &[TerrainPatch]) -> Result<UpdateReport, OnlineError> {
        on_pool(|| self.update_here(patches))
    }

    fn update_here(&mut self, patches: &[TerrainPatch]) -> Result<UpdateReport, OnlineError> {
        let start = Instant::now();
        for p in patches {
            p.validate()?;
        }
        let mut report = UpdateReport::default();
        if self.merge_patches(patches, &mut report)? {
            self.finish(&mut report);
        }
        report.seconds = start.elapsed().as_secs_f64();
        Ok(report)
    }

    /// [`OnlinePlanner::update`] and then [`OnlinePlanner::apex`] in one update:
    /// the policies behind `z` are retired, the patches merged, and the costs,
    /// robust costs and deployment repaired once for both, where the two calls
    /// repair twice. A stride's sensing and its apex arrive together; the
    /// rolling-horizon runs, the runtime and the planner process take them so.
    ///
    /// A malformed patch refuses the whole call before anything changes. A
    /// refused apex ([`OnlineError::ApexJump`], a non-finite state) is returned
    /// after the patches are merged and repaired, with the robot left where it
    /// was: the ground is not lost to a glitch.
    pub fn update_at(
        &mut self,
        patches: &[TerrainPatch],
        z: Apex,
    ) -> Result<UpdateReport, OnlineError> {
        on_pool(|| self.update_at_here(patches, z))
    }

    fn update_at_here(
        &mut self,
        patches: &[TerrainPatch],
        z: Apex,
    ) -> Result<UpdateReport, OnlineError> {
        let start = Instant::now();
        for p in patches {
            p.validate()?;
        }
        let mut report = UpdateReport::default();
        let apex = self.take_apex(z, &mut report);
        let retired = apex.as_ref().is_ok_and(|&r| r);
        let merged = self.merge_patches(patches, &mut report);
        self.finish_or_settle(retired || merged.as_ref().is_ok_and(|&m| m), &mut report);
        report.seconds = start.elapsed().as_secs_f64();
        merged?;
        apex.map(|_| report)
    }

    /// Merges validated `patches` and recomputes what the change reaches, up to
    /// the repair ([`OnlinePlanner::finish`]). Returns whether anything changed.
    fn merge_patches(
        &mut self,
        patches: &[TerrainPatch],
        report: &mut UpdateReport,
    ) -> Result<bool, OnlineError> {
        let mut changed: Vec<(f64, f64)> = Vec::new();
        let mut span_changed = false;
        let span_before = self.known.span();
        for p in patches {
            let m = self.known.merge(p)?;
            changed.extend(m.changed);
            span_changed |= m.span_changed;
        }
        if changed.is_empty() && !span_changed {
            return Ok(false);
        }
        changed = union(changed);
        report.changed_metres = changed.iter().map(|(a, b)| b - a).sum();
        // Cells that reached past the old span's ends read them as unknown.
        if let (Some((a0, b0)), Some((a1, b1))) = (span_before, self.known.span()) {
            if a0 != a1 {
                self.cells_stale_around(a0.min(a1), a0.max(a1));
            }
            if b0 != b1 {
                self.cells_stale_around(b0.min(b1), b0.max(b1));
            }
        }
        let moved = self.move_walls();
        if !moved.is_empty() {
            changed.extend(moved);
            changed = union(changed);
        }
        self.rebuild_terrain()?;
        self.apply_changes(&changed, report);
        self.refresh_frontier(span_before);
        Ok(true)
    }

    /// Changes the goal: goal policies and frontier costs are recomputed for all
    /// policies and the costs re-chained from the new goal. `O(policies)`.
    pub fn set_goal(&mut self, goal: Apex) -> Result<UpdateReport, OnlineError> {
        on_pool(|| self.set_goal_here(goal))
    }

    fn set_goal_here(&mut self, goal: Apex) -> Result<UpdateReport, OnlineError> {
        let start = Instant::now();
        goal.check_bounded().map_err(OnlineError::Goal)?;
        self.goal = goal;
        let mut report = UpdateReport::default();
        // The goal window, and with it the walls, may move with the goal.
        let moved = self.move_walls();
        if !moved.is_empty() {
            self.rebuild_terrain()?;
            self.apply_changes(&union(moved), &mut report);
        }
        let all: Vec<SituatedId> = self.situated.keys().collect();
        for s in &all {
            self.check_goal_policy(*s, &mut report);
        }
        self.refresh_frontier_all();
        self.finish(&mut report);
        report.seconds = start.elapsed().as_secs_f64();
        Ok(report)
    }

    fn rebuild_terrain(&mut self) -> Result<(), OnlineError> {
        self.terrain = match self.known.terrain() {
            Some(t) => Some(Arc::new(t?)),
            None => None,
        };
        self.geometry = match (&self.terrain, self.config.plan.policy.collision) {
            (Some(t), Some(c)) if self.walls == viable::Walls::default() => {
                Some(Arc::new(TerrainGeometry::new(t, c)?))
            }
            (Some(t), Some(c)) => Some(Arc::new(TerrainGeometry::new(&self.walls.on(t)?, c)?)),
            _ => None,
        };
        Ok(())
    }

    /// The slot of the global grid holding `y`, clamped so that its neighbours'
    /// indices stay in range (an infinite `y` gives the first or last slot).
    fn slot_of(&self, y: f64) -> i64 {
        let w = 2.0 * self.config.plan.policy.half_length;
        (y / w)
            .floor()
            .clamp(i64::MIN as f64 / 2.0, i64::MAX as f64 / 2.0) as i64
    }

    /// The situated policies on the slots `k0..=k1`, slot by slot.
    fn situated_on_slots(&self, k0: i64, k1: i64) -> impl Iterator<Item = SituatedId> + '_ {
        (k0 <= k1)
            .then(|| self.slots.range(k0..=k1))
            .into_iter()
            .flatten()
            .flat_map(|(_, s)| s.situated.iter().copied())
    }

    /// Repairs the costs, then the deployment of every situated policy whose
    /// instances changed cost, and bumps the version.
    fn finish(&mut self, report: &mut UpdateReport) {
        let t = Instant::now();
        let changes = self.take_cell_changes();
        let (viable, stale) = rayon::join(
            || self.viable_now(),
            || changes.map(|c| self.stale_cells(c)),
        );
        self.set_viable(viable);
        let cells = stale.and_then(|ids| self.cells_job(ids));
        let window = self.config.robust.then(|| self.robust_window());
        let (settled, changed, table) = self.repair_costs_beside(cells, window.as_deref());
        report.settled += settled;
        match (window, table) {
            (Some(members), Some(table)) => self.refresh_robust(members, table, changed),
            _ => self.redeploy(changed, None),
        }
        report.repair_seconds += t.elapsed().as_secs_f64();
        self.version += 1;
        self.peak_policies = self.peak_policies.max(self.live_policies());
    }

    /// Settles every queued cost, not only those the robot's apex needs: afterwards
    /// every policy's cost is exact, as after planning the known terrain at once.
    pub fn settle_all(&mut self) -> usize {
        self.focus = false;
        let n = self.repair_costs();
        self.focus = true;
        n
    }

    /// Cost nodes still waiting for the repair (behind the robot).
    pub fn pending_costs(&self) -> usize {
        self.costs.inconsistent()
    }

    /// The goal.
    pub fn goal(&self) -> Apex {
        self.goal
    }

    /// The configuration.
    pub fn config(&self) -> &OnlineConfig {
        &self.config
    }

    /// The regions of each template.
    pub fn regions(&self) -> &Arc<Vec<TemplateRegions>> {
        &self.regions
    }

    /// The known terrain as planned on (`None` before any ground is known).
    pub fn terrain(&self) -> Option<&Arc<Terrain>> {
        self.terrain.as_ref()
    }

    /// The collision geometry of the known terrain as planned on (`None` before
    /// any ground is known, or without collision pruning).
    pub fn geometry(&self) -> Option<&TerrainGeometry> {
        self.geometry.as_deref()
    }

    /// The known terrain's merged patches.
    pub fn known(&self) -> &KnownTerrain {
        &self.known
    }

    /// Situated policies.
    pub fn situated(&self) -> &SlotMap<SituatedId, SituatedPolicy> {
        &self.situated
    }

    /// Instantiated policies, goal policies included.
    pub fn instantiated(&self) -> &SlotMap<PolicyId, InstantiatedPolicy> {
        &self.instantiated
    }

    /// The prepares graph.
    pub fn graph(&self) -> &PreparesGraph {
        &self.graph
    }

    /// Goal policies.
    pub fn goal_policies(&self) -> impl Iterator<Item = PolicyId> + '_ {
        self.goal_instance.values().copied()
    }

    /// The cost-to-goal of an instance (strides; `INFINITY` when it leads nowhere).
    pub fn cost(&self, a: PolicyId) -> f64 {
        self.instance_cost(a)
    }

    /// The cost-to-goal of a situated policy.
    pub fn situated_cost(&self, s: SituatedId) -> f64 {
        self.costs.g(s)
    }

    /// The provisional cost-to-go of a frontier policy, if it is one.
    pub fn provisional(&self, s: SituatedId) -> Option<f64> {
        self.frontier.get(s).copied()
    }

    /// Deployed instances in deployed order (each situated policy's first instance).
    pub fn deployed(&self) -> impl Iterator<Item = (&DeployKey, PolicyId)> + '_ {
        self.deployment.iter()
    }

    /// The list version: one more after every update that changed something.
    pub fn version(&self) -> u64 {
        self.version
    }

    /// Live situated plus instantiated policies.
    pub fn live_policies(&self) -> usize {
        self.situated.len() + self.instantiated.len()
    }

    /// The most live policies seen so far.
    pub fn peak_policies(&self) -> usize {
        self.peak_policies
    }

    /// Live counts.
    pub fn stats(&self) -> OnlineStats {
        OnlineStats {
            segments: self.slots.len(),
            situated: self.situated.len(),
            instantiated: self.instantiated.len(),
            goal_policies: self.goal_instance.len(),
            facts: self.graph.goal_in_domain_count(),
            deployed: self.deployment.len(),
            provisional: self.frontier.len(),
            known_pieces: self.known.pieces(),
            viable: self.viable.len(),
        }
    }

    /// An immutable snapshot of the deployed list, for the controller.
    ///
    /// # Complexity
    /// `O(deployed)`: one entry per deployed situated policy.
    pub fn snapshot(&self) -> PolicyList {
        let entries = self
            .deployment
            .iter()
            .map(|(k, a)| {
                let inst = &self.instantiated[a];
                ListEntry {
                    policy: a,
                    situated_id: inst.situated,
                    situated: self.situated[inst.situated],
                    goal: inst.goal,
                    cost: k.cost(),
                    safety: inst.safety,
                    is_goal_policy: inst.target.is_none(),
                }
            })
            .collect();
        PolicyList::new(
            self.version,
            self.goal,
            entries,
            self.terrain.clone(),
            self.regions.clone(),
            self.config.plan.policy.params,
            self.geometry.is_some(),
        )
    }
}

/// Sorts and joins overlapping or touching intervals.
fn union(mut v: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(v.len());
    for (a, b) in v {
        match out.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => out.push((a, b)),
        }
    }
    out
}
