//! Keyword arguments to the library's option structs, refused with the CLI's
//! bounds (`stride_sim::limits`, the planner's, the sensor's and the noise's own)
//! and messages that name the argument.

use crate::errors::{invalid, OrInvalid};
use pyo3::prelude::*;
use stride_core::deploy::PickBest;
use stride_core::model::{Apex, MAX_APEX_COMPONENT};
use stride_core::plan::MAX_DISTURBANCE;
use stride_core::region::ShiftLimits;
use stride_core::robust::Disturbance;
use stride_online::sensing::MAX_RANGE;
use stride_online::FrontierMode;
use stride_sim::experiment::{ModelKind, OnlineOptions, PlanOptions, RunOptions};
use stride_sim::limits::{
    MAX_BODY_RADIUS, MAX_DEPTH_WEIGHT, MAX_SLIP_SLOPE, MAX_STEPS, MAX_TOLERANCE,
};
use stride_sim::noise::{Noise, MAX_GROUND, MAX_SENSOR_POSITION, MAX_SENSOR_VELOCITY, MAX_WIND};

/// `v` if it is a finite number in `[lo, hi]`, else an error naming `what`.
pub fn within(what: &str, v: f64, lo: f64, hi: f64) -> PyResult<f64> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(invalid(format!(
            "{what} = {v} is out of range: expected a finite number in [{lo}, {hi}]"
        )))
    }
}

/// An apex `(y, z, ydot)` (world frame: m, m, m/s), each component at most
/// `MAX_APEX_COMPONENT` in magnitude.
pub fn apex(what: &str, a: [f64; 3]) -> PyResult<Apex> {
    Apex::from_array(a)
        .check_bounded()
        .map_err(|e| invalid(format!("{what} {a:?}: {e}")))
}

/// A position, height or speed: at most `MAX_APEX_COMPONENT` in magnitude.
pub fn coordinate(what: &str, v: f64) -> PyResult<f64> {
    within(what, v, -MAX_APEX_COMPONENT, MAX_APEX_COMPONENT)
}

/// The model by name.
pub fn model(name: &str) -> PyResult<ModelKind> {
    match name {
        "bhop" => Ok(ModelKind::Bhop),
        "slip" => Ok(ModelKind::Slip),
        _ => Err(invalid(format!(
            "model = {name:?}: expected \"bhop\" or \"slip\""
        ))),
    }
}

/// The planning options of `stride plan`, as keyword arguments.
pub struct PlanKw<'a> {
    pub pick_best: &'a str,
    pub depth_weight: f64,
    pub disturbance: [f64; 3],
    pub body_radius: f64,
    pub collision_pruning: bool,
    pub min_goal_margin: f64,
    pub goal_box: f64,
    pub wind_bound: f64,
    pub all_pairs: bool,
}

impl PlanKw<'_> {
    /// The options, each checked against the CLI's bound.
    pub fn options(&self) -> PyResult<PlanOptions> {
        let w = within(
            "depth_weight",
            self.depth_weight,
            -MAX_DEPTH_WEIGHT,
            MAX_DEPTH_WEIGHT,
        )?;
        let pick_best = match self.pick_best {
            "robust" => PickBest::Robust,
            "safety" => PickBest::Safety,
            "depth" => PickBest::DepthThenSafety,
            "blend" => PickBest::SafetyLessDepth(w),
            other => {
                return Err(invalid(format!(
                    "pick_best = {other:?}: expected \"robust\", \"safety\", \"depth\" or \"blend\""
                )))
            }
        };
        let [y, z, ydot] = self.disturbance;
        for (name, v) in [("y", y), ("z", z), ("ydot", ydot)] {
            within(&format!("disturbance {name}"), v, 0.0, MAX_DISTURBANCE)?;
        }
        Ok(PlanOptions {
            all_pairs: self.all_pairs,
            pick_best,
            disturbance: Disturbance { y, z, ydot },
            body_radius: within("body_radius", self.body_radius, 0.0, MAX_BODY_RADIUS)?,
            collision_pruning: self.collision_pruning,
            min_goal_margin: within("min_goal_margin", self.min_goal_margin, 0.0, MAX_TOLERANCE)?,
            goal_box: within("goal_box", self.goal_box, 0.0, MAX_TOLERANCE)?,
            wind_bound: within(
                "wind_bound",
                self.wind_bound,
                0.0,
                stride_sim::noise::MAX_WIND,
            )?,
        })
    }
}

/// The options `stride run` and `stride sweep` share, as keyword arguments.
pub struct RunKw<'a> {
    pub model: &'a str,
    pub wind: f64,
    pub sensor_noise: Option<(f64, f64)>,
    pub ground_noise: f64,
    pub slip_limits: Option<[f64; 4]>,
    pub seed: u64,
    pub max_steps: usize,
    pub recovery: f64,
    pub compensation: f64,
    pub goal_tolerance: f64,
    pub predict: bool,
    pub feel_ground: bool,
}

impl RunKw<'_> {
    /// The options, each checked against the CLI's bound.
    pub fn options(&self) -> PyResult<RunOptions> {
        let sensor = match self.sensor_noise {
            Some((p, v)) => Some((
                within("sensor_noise position", p, 0.0, MAX_SENSOR_POSITION)?,
                within("sensor_noise velocity", v, 0.0, MAX_SENSOR_VELOCITY)?,
            )),
            None => None,
        };
        let noise = Noise {
            wind: within("wind", self.wind, -MAX_WIND, MAX_WIND)?,
            sensor,
            ground: within("ground_noise", self.ground_noise, 0.0, MAX_GROUND)?,
        };
        noise.validate().or_invalid()?;
        if !(1..=MAX_STEPS).contains(&self.max_steps) {
            return Err(invalid(format!(
                "max_steps = {} is out of range: expected 1..={MAX_STEPS}",
                self.max_steps
            )));
        }
        Ok(RunOptions {
            model: model(self.model)?,
            noise,
            slip_limits: self.slip_limits.map(shift_limits).transpose()?,
            seed: self.seed,
            max_steps: self.max_steps,
            recovery: within("recovery", self.recovery, 0.0, MAX_TOLERANCE)?,
            compensation: within("compensation", self.compensation, 0.0, 1.0)?,
            goal_tolerance: within("goal_tolerance", self.goal_tolerance, 0.0, MAX_TOLERANCE)?,
            predict: self.predict,
            feel_ground: self.feel_ground,
        })
    }
}

/// `(M, C_a, C_b, w0)` as the CLI's `--slip-limits`.
fn shift_limits([m, a, b, w]: [f64; 4]) -> PyResult<ShiftLimits> {
    let dist = |x: f64| x.abs() <= MAX_TOLERANCE;
    let slope = |x: f64| x > 0.0 && x <= MAX_SLIP_SLOPE;
    if m > 0.0 && dist(m) && slope(a) && slope(b) && dist(w) {
        Ok(ShiftLimits {
            magnitude: m,
            slope_a: a,
            slope_b: b,
            w0: w,
        })
    } else {
        Err(invalid(format!(
            "slip_limits = ({m}, {a}, {b}, {w}): expected M in (0, {MAX_TOLERANCE}] m, C_a and \
             C_b in (0, {MAX_SLIP_SLOPE}] s/m and |w0| ≤ {MAX_TOLERANCE} m"
        )))
    }
}

/// The online planner's and its sensor's options, as keyword arguments.
pub struct OnlineKw<'a> {
    pub range: f64,
    pub sensor_behind: f64,
    pub keep_behind: f64,
    pub frontier: &'a str,
    pub wall_unsensed: bool,
    pub online_order: &'a str,
}

impl OnlineKw<'_> {
    /// The options, each checked against the CLI's bound.
    pub fn options(&self) -> PyResult<OnlineOptions> {
        let range = within("range", self.range, 0.0, MAX_RANGE)?;
        if range == 0.0 {
            return Err(invalid(format!(
                "range = 0 is out of range: expected a positive number, in (0, {MAX_RANGE}]"
            )));
        }
        let frontier = match self.frontier {
            "viable" => FrontierMode::Viable,
            "optimistic" => FrontierMode::Optimistic,
            other => {
                return Err(invalid(format!(
                    "frontier = {other:?}: expected \"viable\" or \"optimistic\""
                )))
            }
        };
        let robust = match self.online_order {
            "robust" => true,
            "strides" => false,
            other => {
                return Err(invalid(format!(
                    "online_order = {other:?}: expected \"robust\" or \"strides\""
                )))
            }
        };
        Ok(OnlineOptions {
            range,
            sensor_behind: within("sensor_behind", self.sensor_behind, 0.0, MAX_RANGE)?,
            keep_behind: within("keep_behind", self.keep_behind, 0.0, MAX_APEX_COMPONENT)?,
            frontier,
            wall_unsensed: self.wall_unsensed,
            robust,
        })
    }
}

/// Whether the runs plan online.
pub fn online_planner(name: &str) -> PyResult<bool> {
    match name {
        "static" => Ok(false),
        "online" => Ok(true),
        other => Err(invalid(format!(
            "planner = {other:?}: expected \"static\" or \"online\""
        ))),
    }
}

/// The keyword arguments `stride.run` and `stride.sweep` share: the run's, the
/// planner's kind, and the online planner's.
pub struct ExperimentKw<'a> {
    pub run: RunKw<'a>,
    pub planner: &'a str,
    pub online: OnlineKw<'a>,
}

/// The checked options of a run or sweep.
pub struct ExperimentOptions {
    pub run: RunOptions,
    /// The online planner's options; `None` plans the whole terrain first.
    pub online: Option<OnlineOptions>,
}

impl ExperimentKw<'_> {
    /// The options, checked in the order of the arguments: the run's, the
    /// planner's kind, the online planner's (checked for a static run too).
    pub fn options(&self) -> PyResult<ExperimentOptions> {
        let run = self.run.options()?;
        let online = online_planner(self.planner)?;
        let online_opts = self.online.options()?;
        Ok(ExperimentOptions {
            run,
            online: online.then_some(online_opts),
        })
    }
}
