//! Arguments shared by `run` and `sweep`: the model, the disturbances, the seed.

use super::args::{finite, ModelKind, PlanArgs};
use super::bounds::{steps, tolerance, unit, within, MAX_SLIP_SLOPE, MAX_TOLERANCE};
use clap::Args;
use stride_core::region::ShiftLimits;
use stride_sim::experiment::RunOptions;
use stride_sim::noise::{Noise, MAX_GROUND, MAX_SENSOR_POSITION, MAX_SENSOR_VELOCITY, MAX_WIND};

/// Parses `P,V` sensor-noise magnitudes, within [`MAX_SENSOR_POSITION`] and
/// [`MAX_SENSOR_VELOCITY`].
fn sensor(s: &str) -> Result<(f64, f64), String> {
    let parts: Vec<&str> = s.split(',').collect();
    match parts.as_slice() {
        [p, v] => Ok((
            within(p, 0.0, MAX_SENSOR_POSITION).map_err(|e| format!("position noise {e}"))?,
            within(v, 0.0, MAX_SENSOR_VELOCITY).map_err(|e| format!("velocity noise {e}"))?,
        )),
        _ => Err(format!("expected 'position,velocity' (m, m/s), got '{s}'")),
    }
}

/// `--wind`: within ±[`MAX_WIND`].
fn wind(s: &str) -> Result<f64, String> {
    within(s, -MAX_WIND, MAX_WIND)
}

/// `--ground-noise`: within `[0, MAX_GROUND]`.
fn ground_noise(s: &str) -> Result<f64, String> {
    within(s, 0.0, MAX_GROUND)
}

fn shift_limits(s: &str) -> Result<ShiftLimits, String> {
    let v: Vec<f64> = s.split(',').map(finite).collect::<Result<_, _>>()?;
    let dist = |x: f64| x.abs() <= MAX_TOLERANCE;
    let slope = |x: f64| x > 0.0 && x <= MAX_SLIP_SLOPE;
    match v.as_slice() {
        [m, a, b, w] if *m > 0.0 && dist(*m) && slope(*a) && slope(*b) && dist(*w) => {
            Ok(ShiftLimits {
                magnitude: *m,
                slope_a: *a,
                slope_b: *b,
                w0: *w,
            })
        }
        _ => Err(format!(
            "expected four numbers M,C_a,C_b,w0 with M in (0, {MAX_TOLERANCE}] m, C_a and C_b \
             in (0, {MAX_SLIP_SLOPE}] s/m and |w0| ≤ {MAX_TOLERANCE} m, got '{s}'"
        )),
    }
}

/// Model, disturbances and limits of an experiment.
#[derive(Debug, Clone, Args)]
pub struct ExperimentArgs {
    /// Running model simulated.
    #[arg(long, value_enum, default_value = "bhop")]
    pub model: ModelKind,
    /// Wind: constant horizontal acceleration during flight, m/s² (the paper: -0.2).
    #[arg(long, value_parser = wind, allow_hyphen_values = true, default_value = "0")]
    pub wind: f64,
    /// Apex sensor noise `P,V`: uniform ±P m on y and z, ±V m/s on ẏ (the paper: 0.05,0.05).
    #[arg(long, value_parser = sensor, allow_hyphen_values = true)]
    pub sensor_noise: Option<(f64, f64)>,
    /// Ground-map noise: the planner sees each region's height off by up to ±H m (the paper: 0.15).
    #[arg(long, value_parser = ground_noise, allow_hyphen_values = true, default_value = "0")]
    pub ground_noise: f64,
    /// SLIP only: the shift limits (35) as `M,C_a,C_b,w0` (see `stride_core::region::slip`).
    #[arg(long, value_parser = shift_limits, allow_hyphen_values = true)]
    pub slip_limits: Option<ShiftLimits>,
    /// Seed of every random draw.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Most strides per run.
    #[arg(long, allow_hyphen_values = true, value_parser = steps, default_value = "200")]
    pub max_steps: usize,
    /// Steer a measured apex that is outside every domain by less than this (by the
    /// domain margin of (34)) with the nearest domain's policy onto whose ground the
    /// fall from some apex within this of the measurement lands; 0 stops there, as
    /// the paper's controller does. The default, 0.1, is the largest distance a sensor
    /// error of ±5 cm, ±5 cm/s puts between a true apex and its measurement (8.7 cm).
    #[arg(long, allow_hyphen_values = true, value_parser = tolerance, default_value = "0.1")]
    pub recovery: f64,
    /// Disturbance compensation gain in [0, 1]: aim past each goal by the running
    /// average of past strides' apex errors; 0 is off, as the paper.
    #[arg(long, allow_hyphen_values = true, value_parser = unit, default_value = "0")]
    pub compensation: f64,
    /// Max-norm distance to the goal apex that counts as reaching it.
    #[arg(long, allow_hyphen_values = true, value_parser = tolerance, default_value = "0.05")]
    pub goal_tolerance: f64,
    /// Take Fig. 8's policy and its deadbeat control as they are. By default the
    /// controller of a static or online plan first flies the stride on the
    /// planner's map (from the measured apex, with the wind it has learnt from its
    /// strides) and, if it would strike the ground or end outside every domain,
    /// takes the next candidate policy whose stride would not, and steers against
    /// the learnt wind: the SLIP on BHop plans, headwinds and map errors need it.
    #[arg(long)]
    pub no_predict: bool,
    /// Control with the map's ground height, always. By default, once the foot
    /// has touched down on a platform, the controller's later strides onto it use
    /// the height felt there (body height at touchdown less the leg, with the
    /// sensor's error): ground-map errors then no longer shift every apex.
    #[arg(long)]
    pub no_feel_ground: bool,
}

/// An experiment ready to run (the library's: the Python bindings build the same).
pub use stride_sim::experiment::{Base, Experiment};

impl ExperimentArgs {
    /// The disturbances.
    pub fn noise(&self) -> Noise {
        Noise {
            wind: self.wind,
            sensor: self.sensor_noise,
            ground: self.ground_noise,
        }
    }

    /// These options as the library's.
    pub fn options(&self) -> RunOptions {
        RunOptions {
            model: match self.model {
                ModelKind::Bhop => stride_sim::experiment::ModelKind::Bhop,
                ModelKind::Slip => stride_sim::experiment::ModelKind::Slip,
            },
            noise: self.noise(),
            slip_limits: self.slip_limits,
            seed: self.seed,
            max_steps: self.max_steps,
            recovery: self.recovery,
            compensation: self.compensation,
            goal_tolerance: self.goal_tolerance,
            predict: !self.no_predict,
            feel_ground: !self.no_feel_ground,
        }
    }

    /// Builds the plans and the model.
    pub fn prepare(&self, p: &PlanArgs, path_samples: usize) -> anyhow::Result<Experiment> {
        let truth = p.load_terrain()?;
        Ok(self
            .options()
            .prepare(&p.options(), truth, p.goal, path_samples)?)
    }

    /// Everything but the plans: the true terrain, the model, the settings.
    pub fn prepare_world(&self, p: &PlanArgs, path_samples: usize) -> anyhow::Result<Base> {
        let truth = p.load_terrain()?;
        Ok(self
            .options()
            .prepare_world(&p.options(), truth, path_samples)?)
    }

    /// The model's name.
    pub fn model_name(&self) -> &'static str {
        match self.model {
            ModelKind::Bhop => "bhop",
            ModelKind::Slip => "slip",
        }
    }
}
