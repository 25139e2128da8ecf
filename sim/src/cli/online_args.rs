//! Options of the online planner and its sensor, shared by the commands that run it.

use super::args::PlanArgs;
use super::bounds::{coordinate, positive_up_to, within};
use clap::{Args, ValueEnum};
use stride_core::model::Apex;
use stride_core::region::SlipAdjust;
use stride_core::terrain::Terrain;
use stride_online::sensing::{Sensor, MAX_RANGE};
use stride_online::{FrontierMode, OnlinePlanner};
use stride_sim::experiment::OnlineOptions;

/// `--range`: in `(0, MAX_RANGE]`.
pub fn sensor_range(s: &str) -> Result<f64, String> {
    positive_up_to(s, MAX_RANGE)
}

/// `--sensor-behind`: in `[0, MAX_RANGE]`.
fn sensor_behind(s: &str) -> Result<f64, String> {
    within(s, 0.0, MAX_RANGE)
}

/// `--keep-behind`: a distance ≥ 0 on the course.
fn keep_behind(s: &str) -> Result<f64, String> {
    coordinate(s).and_then(|v| {
        if v < 0.0 {
            Err(format!("'{s}': expected a distance ≥ 0"))
        } else {
            Ok(v)
        }
    })
}

/// Where the controller's policies come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PlannerKind {
    /// Plan the whole known terrain once, before the run (the paper).
    Static,
    /// Plan online, from what a limited-range sensor has seen (rolling horizon).
    Online,
}

/// The online planner's options.
#[derive(Debug, Clone, Args)]
pub struct OnlineArgs {
    /// Which planner: `static` plans the whole terrain first; `online` plans as the
    /// sensor reveals it.
    #[arg(long, value_enum, default_value = "static")]
    pub planner: PlannerKind,
    /// Online: how far ahead of the apex the sensor sees, m.
    #[arg(long, allow_hyphen_values = true, value_parser = sensor_range, default_value = "3")]
    pub range: f64,
    /// Online: how far behind the apex the sensor sees, m.
    #[arg(long, allow_hyphen_values = true, value_parser = sensor_behind, default_value = "0.5")]
    pub sensor_behind: f64,
    /// Online: policies further than this behind the robot are retired, m.
    #[arg(long, allow_hyphen_values = true, value_parser = keep_behind, default_value = "1")]
    pub keep_behind: f64,
    /// Online: which policies stand in for a goal not yet sensed. `viable`: only
    /// those from which the robot can go on hopping on sensed ground, with unsensed
    /// ground a wall; `optimistic`: every policy at the sensed edge, unsensed ground
    /// free (earlier versions; it runs into dead ends).
    #[arg(long, value_enum, default_value = "viable")]
    pub frontier: Frontier,
    /// Online, viable frontier: also a wall over unsensed ground beyond the sensed
    /// edge in the collision geometry (slower updates).
    #[arg(long)]
    pub wall_unsensed: bool,
    /// Online: the deployment order. `robust`: by the robust cost first (the static
    /// robust order's criterion, δ from `--disturbance`), then strides; `strides`:
    /// by strides to the goal alone (earlier versions).
    #[arg(long, value_enum, default_value = "robust")]
    pub online_order: OnlineOrder,
}

/// `--online-order`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OnlineOrder {
    /// Robust cost first.
    Robust,
    /// Strides to the goal alone.
    Strides,
}

/// `--frontier`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Frontier {
    /// [`FrontierMode::Viable`].
    Viable,
    /// [`FrontierMode::Optimistic`].
    Optimistic,
}

impl OnlineArgs {
    /// These options as the library's.
    pub fn options(&self) -> OnlineOptions {
        OnlineOptions {
            range: self.range,
            sensor_behind: self.sensor_behind,
            keep_behind: self.keep_behind,
            frontier: match self.frontier {
                Frontier::Viable => FrontierMode::Viable,
                Frontier::Optimistic => FrontierMode::Optimistic,
            },
            wall_unsensed: self.wall_unsensed,
            robust: self.online_order == OnlineOrder::Robust,
        }
    }

    /// An online planner for `p`'s options.
    pub fn planner(
        &self,
        p: &PlanArgs,
        slip: Option<SlipAdjust>,
        goal: Apex,
    ) -> anyhow::Result<OnlinePlanner> {
        Ok(self.options().planner(&p.options(), slip, goal)?)
    }

    /// The sensor over the true terrain; `height_noise` is the ground-map noise.
    pub fn sensor(&self, truth: &Terrain, height_noise: f64, seed: u64) -> anyhow::Result<Sensor> {
        Ok(self.options().sensor(truth, height_noise, seed)?)
    }
}

/// This process's peak resident memory, MB (Linux `VmHWM`), if known.
pub fn peak_rss_mb() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb / 1024.0)
}
