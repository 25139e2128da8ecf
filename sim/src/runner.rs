//! The closed loop: at each apex the stride controller (Fig. 8) picks a policy from
//! the (possibly noisy) measured state, the model's deadbeat controller computes the
//! control, and the model flies and bounces over the **true** terrain.
//!
//! Flight is ballistic with optional wind; the hopper's contact point (the BHop
//! virtual foot, the SLIP toe) touches down on whatever ground is under it, or strikes
//! a riser, or falls into a hole (`stride_core::flight::first_contact`).

use crate::felt::FeltGround;
use crate::level::Level;
use crate::noise::{Noise, NoiseError};
use crate::outcome::{Failure, RunResult};
use crate::predict::{Ctx, Flown, Predictor, HORIZON};
use rand_chacha::ChaCha8Rng;
use std::cell::OnceCell;
use stride_core::collision::TerrainGeometry;
use stride_core::control::{ControlError, Selection, StrideController};
pub use stride_core::control::{Foothold, FOOTHOLD_MARGIN};
use stride_core::flight::{first_contact, BallisticArc, Contact};
use stride_core::model::{Apex, FlightState, Params};
use stride_core::plan::Plan;
use stride_core::terrain::Terrain;

/// Simulation settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Most strides before giving up.
    pub max_steps: usize,
    /// An apex within this distance (max-norm over `[y, z, ẏ]`) of the goal counts as
    /// reaching it. So does completing a stride of a goal policy, the last policy of
    /// the plan (see [`RunResult::final_error`]).
    pub goal_tolerance: f64,
    /// Points sampled per flight phase in the recorded path (0: record no path).
    pub path_samples: usize,
    /// How far outside every domain a measured apex may be and still be steered by
    /// the nearest one ([`StrideController::select_with_recovery`]); 0: off, as in
    /// the paper.
    pub recovery: f64,
    /// Gain of the disturbance compensation: after each stride the controller
    /// estimates the systematic part of the apex error (goal − measured apex, an
    /// exponential average with this weight on the newest stride) and aims that much
    /// beyond the next goal. 0: off, as in the paper.
    pub compensation: f64,
    /// Predict each stride before taking it (`crate::predict`): the controller
    /// flies the stride it is about to command on the terrain as the planner
    /// knows it (from the measured apex, with the horizontal disturbance it has
    /// learnt from its past strides) and, when that stride would strike the
    /// ground or end outside every deployed domain, takes the next policy of
    /// [`StrideController::ranked`] whose predicted stride does neither (the
    /// first one if none does). For the SLIP on BHop plans (Section VII), whose
    /// strides the plan only approximates, and for steady winds. `false`: Fig. 8's
    /// choice, always.
    pub predict: bool,
    /// Correct the map's ground height where the foot has touched down
    /// (`crate::felt`): each stride's control uses the height felt on its
    /// platform, if any, rather than the planner's. `false`: the map's, always.
    pub feel_ground: bool,
    /// With `predict`: break ties between candidates equally safe on the map by
    /// their safety with the platform each lands on moved this fraction of the
    /// map's rated height error (the ground noise's bound) up and down
    /// (`crate::predict`); 0: off. [`DEFAULT_MAP_BAND`] in the CLI's runs.
    pub map_band: f64,
}

/// [`SimConfig::map_band`] of the CLI's runs: about one standard deviation of
/// a height error uniform within the map's rating (0.58 of it).
pub const DEFAULT_MAP_BAND: f64 = 0.5;

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            max_steps: 200,
            goal_tolerance: 0.05,
            path_samples: 16,
            recovery: 0.0,
            compensation: 0.0,
            predict: false,
            feel_ground: false,
            map_band: 0.0,
        }
    }
}

/// Why a stance phase did not end in a liftoff.
#[derive(Debug, Clone, PartialEq)]
pub struct StanceFailure {
    /// The failure kind.
    pub kind: Failure,
    /// Where the body was, `[y, z]`.
    pub at: [f64; 2],
    /// What happened.
    pub detail: String,
}

/// What the closed loop needs of a running model.
pub trait Hopper {
    /// Model parameters.
    fn params(&self) -> &Params;
    /// The control for the stride from (measured) apex `from` to the policy's goal `to`,
    /// landing on the planned foothold.
    fn control(&self, from: Apex, to: Apex, foothold: &Foothold) -> Result<[f64; 3], ControlError>;
    /// Offset `(dy, dz)` of the contact point from the body while descending with `u`.
    fn touchdown_offset(&self, u: &[f64; 3]) -> (f64, f64);
    /// The stance phase from touchdown of the body (`td`) with its contact point on
    /// ground of height `h`: the liftoff state and the contact point's offset from the
    /// body while rising.
    fn stance(
        &self,
        td: FlightState,
        u: &[f64; 3],
        h: f64,
    ) -> Result<(FlightState, (f64, f64)), StanceFailure>;
}

/// Everything one run needs besides the start.
#[derive(Debug, Clone, Copy)]
pub struct Setup<'a> {
    /// The deployment (built on the planner's picture of the terrain).
    pub plan: &'a Plan,
    /// The true terrain the hopper runs on.
    pub terrain: &'a Terrain,
    /// Its solid geometry: the body (a ball) and the leg must not touch it.
    pub geometry: &'a TerrainGeometry,
    /// Disturbances.
    pub noise: Noise,
    /// Settings.
    pub config: SimConfig,
}

/// Where the controller's policies come from: a static [`Plan`], or an online
/// planner that learns the terrain as the robot goes (`crate::online`).
pub trait Policies {
    /// The global goal.
    fn goal(&self) -> Apex;
    /// Called at every apex before the controller selects, with the true and the
    /// measured apex: an online planner senses and updates here.
    fn at_apex(&mut self, _truth: Apex, _measured: Apex) {}
    /// The policy for measured apex `z` (Fig. 8), with nearest-domain recovery
    /// within `recovery`.
    fn select(&self, z: Apex, recovery: f64) -> Option<Selection>;
    /// Where the selected policy's foot is meant to land: its segment on the
    /// flat ground around it as the planner knows it
    /// ([`StrideController::foothold`]).
    fn foothold(&self, sel: &Selection) -> Foothold;
    /// Every policy for `z` in the controller's order of preference
    /// ([`StrideController::ranked`]); the first is [`Policies::select`]'s.
    fn candidates(&self, z: Apex, recovery: f64) -> Vec<Selection> {
        self.select(z, recovery).into_iter().collect()
    }
    /// The terrain as the planner knows it and its solid geometry, where a
    /// stride can be predicted ([`SimConfig::predict`]); `None`: no prediction.
    /// A source that returns `Some` is asked to [`Policies::select`] at predicted
    /// apexes too, so its `select` must have no side effects (the controller
    /// process's, which reports each selection to the planner, returns `None`).
    fn known_world(&self) -> Option<(&Terrain, &TerrainGeometry)> {
        None
    }
}

/// A static plan's stride controller.
#[derive(Debug, Clone, Copy)]
pub struct StaticPolicies<'a>(pub &'a Plan);

impl Policies for StaticPolicies<'_> {
    fn goal(&self) -> Apex {
        self.0.goal
    }
    fn select(&self, z: Apex, recovery: f64) -> Option<Selection> {
        StrideController::new(self.0).select_with_recovery(z, recovery)
    }
    fn foothold(&self, sel: &Selection) -> Foothold {
        StrideController::new(self.0).foothold(sel)
    }
    fn candidates(&self, z: Apex, recovery: f64) -> Vec<Selection> {
        StrideController::new(self.0).ranked(z, recovery)
    }
    fn known_world(&self) -> Option<(&Terrain, &TerrainGeometry)> {
        (self.0.geometry.as_ref()).map(|g| (&self.0.terrain, g))
    }
}

/// The world a run happens in.
#[derive(Debug, Clone, Copy)]
pub struct World<'a> {
    /// The true terrain.
    pub terrain: &'a Terrain,
    /// Its solid geometry.
    pub geometry: &'a TerrainGeometry,
    /// Disturbances.
    pub noise: Noise,
    /// Settings.
    pub config: SimConfig,
}

impl<'a> Setup<'a> {
    /// The world of this setup.
    pub fn world(&self) -> World<'a> {
        World {
            terrain: self.terrain,
            geometry: self.geometry,
            noise: self.noise,
            config: self.config,
        }
    }
}

/// Runs `model` from the true apex `start` under the plan's controller.
pub fn run(model: &dyn Hopper, setup: &Setup, start: Apex, rng: &mut ChaCha8Rng) -> RunResult {
    run_with(
        model,
        &mut StaticPolicies(setup.plan),
        &setup.world(),
        start,
        rng,
    )
}

/// Runs `model` from the true apex `start` under the controller over `policies`.
pub fn run_with(
    model: &dyn Hopper,
    policies: &mut dyn Policies,
    setup: &World,
    start: Apex,
    rng: &mut ChaCha8Rng,
) -> RunResult {
    let goal = policies.goal();
    let mut run = Loop {
        model,
        policies,
        world: *setup,
        goal,
        res: started_at(start),
        aim: Compensation::new(setup.config.compensation),
        predictor: Predictor::default(),
        felt: FeltGround::default(),
        touchdown: None,
        last_rank: None,
        level: OnceCell::new(),
    };
    let mut z = start;
    loop {
        match run.apex(z, rng) {
            Ok(next) => z = next,
            Err(End::Reached(at)) => {
                run.res.reached_goal = true;
                run.res.final_error = at.max_abs_diff(goal);
                return run.res;
            }
            Err(End::Failed(f)) => {
                run.res.failure = Some(f.kind);
                run.res.failure_at = Some(f.at);
                run.res.failure_detail = Some(f.detail);
                return run.res;
            }
        }
    }
}

/// A run's record before its first stride: the start as apex and path.
pub(crate) fn started_at(start: Apex) -> RunResult {
    RunResult {
        reached_goal: false,
        steps: 0,
        failure: None,
        failure_at: None,
        failure_detail: None,
        apexes: vec![start.to_array()],
        controls: Vec::new(),
        policies: Vec::new(),
        goals: Vec::new(),
        footholds: Vec::new(),
        wind_estimates: Vec::new(),
        path: vec![[start.y, start.z]],
        final_error: f64::NAN,
    }
}

/// How a run ends.
enum End {
    /// At this apex, the goal: within the tolerance, or after a goal policy's stride.
    Reached(Apex),
    /// Short of it.
    Failed(StanceFailure),
}

/// The closed loop's state between apexes.
struct Loop<'a> {
    model: &'a dyn Hopper,
    policies: &'a mut dyn Policies,
    world: World<'a>,
    goal: Apex,
    res: RunResult,
    aim: Compensation,
    predictor: Predictor,
    felt: FeltGround,
    /// The ground height felt under the last stride's touchdown, for the
    /// predictor (`None` without `feel_ground`).
    touchdown: Option<f64>,
    /// The list position of the last stride's policy.
    last_rank: Option<u32>,
    /// Level ground for prediction, built once the policies have a map.
    level: OnceCell<Option<Level>>,
}

impl Loop<'_> {
    /// The stride from the true apex `z`: measure, select (Fig. 8), control,
    /// fly; the next apex, or how the run ends.
    fn apex(&mut self, z: Apex, rng: &mut ChaCha8Rng) -> Result<Apex, End> {
        let cfg = self.world.config;
        let failed = |kind, detail| {
            End::Failed(StanceFailure {
                kind,
                at: [z.y, z.z],
                detail,
            })
        };
        if z.max_abs_diff(self.goal) <= cfg.goal_tolerance {
            return Err(End::Reached(z));
        }
        if self.res.steps >= cfg.max_steps {
            let why = format!("{} strides without reaching the goal", cfg.max_steps);
            return Err(failed(Failure::StepLimit, why));
        }
        let measured = (self.world.noise.measure(z, rng))
            .map_err(|e| failed(Failure::Setup, e.to_string()))?;
        self.aim.learn(measured);
        self.policies.at_apex(z, measured);
        let flown = Flown {
            touchdown: self.touchdown.take(),
            sensor: self.world.noise.sensor,
        };
        if let (true, Some(cx)) = (cfg.predict, self.ctx()) {
            let mut p = self.predictor;
            p.learn(&cx, measured, flown);
            self.predictor = p;
        }
        let Some((sel, u)) = self.choose(measured) else {
            let why = format!(
                "measured apex [{:.3}, {:.3}, {:.3}] is outside every deployed policy's domain",
                measured.y, measured.z, measured.ydot
            );
            return Err(failed(Failure::NoPolicy, why));
        };
        let u =
            u.map_err(|e| failed(Failure::NoPolicy, format!("deadbeat control failed: {e}")))?;
        self.res.controls.push(u);
        self.res.policies.push(sel.policy.to_bits());
        self.res.goals.push(sel.goal.to_array());
        self.res.steps += 1;
        let next =
            stride(self.model, &self.world, &mut self.res, z, &u, &sel).map_err(End::Failed)?;
        self.res.apexes.push(next.to_array());
        if cfg.feel_ground {
            self.feel(&sel, rng)
                .map_err(|e| failed(Failure::Setup, e.to_string()))?;
        }
        if sel.is_goal_policy {
            // The plan's last policy has been executed: with no disturbance
            // this apex is the goal itself; otherwise it is off by what the
            // last stride's disturbance did (reported as `final_error`).
            return Err(End::Reached(next));
        }
        Ok(next)
    }
}

impl Loop<'_> {
    /// The policy and control for the measured apex: Fig. 8's selection, or with
    /// [`SimConfig::predict`] the first candidate whose predicted stride lands in
    /// a deployed domain (or completes a goal policy) without a collision.
    fn choose(&mut self, measured: Apex) -> Option<(Selection, Result<[f64; 3], ControlError>)> {
        let cfg = self.world.config;
        // Empty unless `feel_ground`: nothing is learnt without it.
        let foothold = |l: &Self, sel: &Selection| l.felt.correct(l.policies.foothold(sel));
        let cx = cfg.predict.then(|| self.ctx()).flatten();
        let control = |l: &Self, sel: &Selection| {
            let aim = l.aim.peek(sel.goal);
            let f = foothold(l, sel);
            match &cx {
                Some(cx) => l.predictor.steer(cx, measured, aim, &f, sel),
                None => l.model.control(measured, aim, &f),
            }
        };
        let predicting = cx.is_some();
        let chosen = match &cx {
            Some(cx) => {
                let all = self.policies.candidates(measured, cfg.recovery);
                self.pick(cx, measured, &all, &|s| control(self, s))
            }
            None => (self.policies.select(measured, cfg.recovery)).map(|s| (s, control(self, &s))),
        };
        let height = (chosen.as_ref()).map(|(sel, _)| foothold(self, sel).height);
        if predicting {
            self.res.wind_estimates.push(self.predictor.wind());
        }
        let chosen = chosen?;
        self.last_rank = Some(chosen.0.rank);
        self.aim.aim_at(chosen.0.goal);
        if let (true, Ok(u), Some(h)) = (predicting, &chosen.1, height) {
            self.predictor.remember(measured, *u, chosen.0, h);
        }
        Some(chosen)
    }

    /// With prediction: the first of the candidates `all` predicted safe
    /// furthest ahead (Fig. 8's choice where none is safe even for one stride).
    /// Where that one is not safe within the map's error band
    /// ([`Predictor::reach_in_band`]), a later candidate as safe ahead and
    /// safer in the band may replace it, but only one ranked before the last
    /// stride's policy: the list position then still falls at every stride, so
    /// the tie-break cannot cycle.
    fn pick(
        &self,
        cx: &Ctx,
        measured: Apex,
        all: &[Selection],
        control: &dyn Fn(&Selection) -> Result<[f64; 3], ControlError>,
    ) -> Option<(Selection, Result<[f64; 3], ControlError>)> {
        let p = &self.predictor;
        let reach = |s: &Selection, u: &Result<[f64; 3], ControlError>| {
            (u.as_ref()).map_or(0, |u| p.reach(cx, measured, u, s))
        };
        let band = |s: &Selection, u: &Result<[f64; 3], ControlError>| {
            (u.as_ref()).map_or(0, |u| p.reach_in_band(cx, measured, u, s))
        };
        // Each candidate's control is computed once: steering flies strides.
        let mut tried = Vec::new();
        let mut nominal: Option<(usize, usize)> = None;
        for (k, s) in all.iter().enumerate() {
            let u = control(s);
            let r = reach(s, &u);
            tried.push(u);
            if r > 0 && nominal.is_none_or(|(best, _)| r > best) {
                nominal = Some((r, k));
                if r == HORIZON {
                    break;
                }
            }
        }
        let Some((r, k)) = nominal else {
            return all
                .first()
                .zip(tried.into_iter().next())
                .map(|(s, u)| (*s, u));
        };
        let mut best = (band(&all[k], &tried[k]), k, None);
        let ratchet = |s: &Selection| self.last_rank.is_none_or(|last| s.rank < last);
        for (j, s) in all.iter().enumerate().skip(k + 1) {
            if best.0 == HORIZON {
                break;
            }
            if !ratchet(s) {
                continue;
            }
            let u = control(s);
            if reach(s, &u) == r {
                let b = band(s, &u);
                if b > best.0 {
                    best = (b, j, Some(u));
                }
            }
        }
        let (_, j, u) = best;
        Some((all[j], u.unwrap_or_else(|| tried.swap_remove(k))))
    }

    /// Learns the ground height under the stride's touchdown (the last foothold),
    /// as the robot feels it: the true height with the sensor's position error,
    /// whose bound (the sensor's rating, `--sensor-noise`) it is told.
    fn feel(&mut self, sel: &Selection, rng: &mut ChaCha8Rng) -> Result<(), NoiseError> {
        let Some(&[y, h]) = self.res.footholds.last() else {
            return Ok(());
        };
        let felt = self.world.noise.measure(Apex::new(y, h, 0.0), rng)?;
        let rated = self.world.noise.sensor.map_or(0.0, |(p, _)| p);
        // Off the platform aimed at nothing is learnt for it, but the stride
        // still touched down on what the foot felt.
        let held = (self.felt).learn(&self.policies.foothold(sel), y, felt.z, rated);
        self.touchdown = Some(held.unwrap_or(felt.z));
        Ok(())
    }

    /// What the predictor needs of the loop; `None` where the policies have no
    /// map to predict on.
    fn ctx(&self) -> Option<Ctx<'_>> {
        let w = &self.world;
        let band = w.noise.ground * w.config.map_band;
        // The map's collision settings do not change; only whether there is a
        // map yet (an online planner's may come later).
        let level = match self.level.get() {
            Some(l) => l.as_ref(),
            None => {
                let (_, g) = self.policies.known_world()?;
                self.level.get_or_init(|| Level::new(*g.params())).as_ref()
            }
        };
        Ctx::new(
            self.model,
            &*self.policies,
            w.config,
            self.goal,
            band,
            level,
        )
    }
}

/// The disturbance compensation ([`SimConfig::compensation`]): the estimated
/// systematic apex error of a stride, and the goal aimed at last.
struct Compensation {
    gain: f64,
    bias: [f64; 3],
    last_goal: Option<Apex>,
}

impl Compensation {
    fn new(gain: f64) -> Compensation {
        Compensation {
            gain,
            bias: [0.0; 3],
            last_goal: None,
        }
    }

    /// Folds in the error of the last stride, which ended at `measured`.
    fn learn(&mut self, measured: Apex) {
        if let (Some(g), true) = (self.last_goal, self.gain > 0.0) {
            let e = [g.y - measured.y, g.z - measured.z, g.ydot - measured.ydot];
            for (b, e) in self.bias.iter_mut().zip(e) {
                *b += self.gain * (e - *b);
            }
        }
    }

    /// Where to aim for the policy goal `goal`: the goal plus the bias.
    fn peek(&self, goal: Apex) -> Apex {
        let b = self.bias;
        Apex::new(goal.y + b[0], goal.z + b[1], goal.ydot + b[2])
    }

    /// [`Compensation::peek`], remembering `goal` as the one aimed at.
    fn aim_at(&mut self, goal: Apex) -> Apex {
        self.last_goal = Some(goal);
        self.peek(goal)
    }
}

/// The apex the stride `u` from `from` towards `sel` ends at in `world` with
/// horizontal disturbance `wind`, nothing recorded; `None` if it strikes the
/// ground or falls. What prediction, the wind estimate and steering fly.
pub(crate) fn fly(
    model: &dyn Hopper,
    world: &World,
    wind: f64,
    from: Apex,
    u: &[f64; 3],
    sel: &Selection,
) -> Option<Apex> {
    let world = World {
        noise: Noise {
            wind,
            ..world.noise
        },
        ..*world
    };
    stride(model, &world, &mut started_at(from), from, u, sel).ok()
}

/// One stride from the true apex `z`: descent, stance, ascent.
pub(crate) fn stride(
    model: &dyn Hopper,
    setup: &World,
    res: &mut RunResult,
    z: Apex,
    u: &[f64; 3],
    sel: &Selection,
) -> Result<Apex, StanceFailure> {
    let p = model.params();
    let n = setup.config.path_samples;
    let body = BallisticArc {
        ay: setup.noise.wind,
        ..BallisticArc::new(z.y, z.z, z.ydot, 0.0, p.g)
    };
    let (dy, dz) = model.touchdown_offset(u);
    let c = first_contact(setup.terrain, &body.shifted(dy, dz), 0.0);
    sample(&mut res.path, &body, 0.0, c.time(), n);
    let (t_td, h_td) = match c {
        Contact::Touchdown { t, height, .. } => (t, height),
        c => return Err(flight_failure(&c, (dy, dz), "descending towards", sel)),
    };
    let g = setup.geometry;
    if let Some(hit) = g.body_arc_collides(&body, 0.0, t_td) {
        return Err(body_failure(hit.y, hit.z, "descending towards", sel));
    }
    let (y, zb) = body.at(t_td);
    let (vy, vz) = body.velocity(t_td);
    if g.leg_collides((y, zb), (y + dy, zb + dz)) {
        return Err(leg_failure(y, zb, "touchdown on", sel));
    }
    res.footholds.push([y + dy, h_td]);
    let (lo, (uy, uz)) = model.stance(
        FlightState {
            y,
            z: zb,
            ydot: vy,
            zdot: vz,
        },
        u,
        h_td,
    )?;
    res.path.push([lo.y, lo.z]);
    if g.leg_collides((lo.y, lo.z), (lo.y + uy, lo.z + uz)) {
        return Err(leg_failure(lo.y, lo.z, "liftoff from", sel));
    }
    // Ascent: nothing may be struck before the apex.
    let up = BallisticArc {
        ay: setup.noise.wind,
        ..BallisticArc::new(lo.y, lo.z, lo.ydot, lo.zdot, p.g)
    };
    let t_apex = lo.zdot / p.g;
    let c = first_contact(setup.terrain, &up.shifted(uy, uz), 0.0);
    if c.time() < t_apex {
        sample(&mut res.path, &up, 0.0, c.time(), n);
        return Err(flight_failure(&c, (uy, uz), "rising from", sel));
    }
    sample(&mut res.path, &up, 0.0, t_apex, n);
    if let Some(hit) = g.body_arc_collides(&up, 0.0, t_apex) {
        return Err(body_failure(hit.y, hit.z, "rising from", sel));
    }
    let (ya, za) = up.at(t_apex);
    let (va, _) = up.velocity(t_apex);
    Ok(Apex::new(ya, za, va))
}

fn body_failure(y: f64, z: f64, phase: &str, sel: &Selection) -> StanceFailure {
    StanceFailure {
        kind: Failure::Collision,
        at: [y, z],
        detail: format!(
            "the body struck the ground while {phase} segment {}",
            sel.segment.index()
        ),
    }
}

fn leg_failure(y: f64, z: f64, phase: &str, sel: &Selection) -> StanceFailure {
    StanceFailure {
        kind: Failure::Collision,
        at: [y, z],
        detail: format!(
            "the leg struck the ground at {phase} segment {}",
            sel.segment.index()
        ),
    }
}

fn flight_failure(c: &Contact, offset: (f64, f64), phase: &str, sel: &Selection) -> StanceFailure {
    let (kind, y, z, what) = match *c {
        Contact::Collision { y, z, .. } => (Failure::Collision, y, z, "the leg struck a riser"),
        Contact::Hole { y, z, .. } => (Failure::Hole, y, z, "fell into a hole"),
        Contact::Touchdown { y, height, .. } => (
            Failure::Collision,
            y,
            height,
            "touched down before the apex",
        ),
    };
    StanceFailure {
        kind,
        at: [y - offset.0, z - offset.1],
        detail: format!(
            "{what} while {phase} segment {} (contact at y = {y:.3} m)",
            sel.segment.index()
        ),
    }
}

fn sample(path: &mut Vec<[f64; 2]>, arc: &BallisticArc, t0: f64, t1: f64, n: usize) {
    for i in 1..=n {
        let (y, z) = arc.at(t0 + (t1 - t0) * i as f64 / n as f64);
        path.push([y, z]);
    }
}
