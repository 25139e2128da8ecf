//! Argument types shared by the subcommands.

use clap::{Args, ValueEnum};
use stride_core::deploy::PickBest;
use stride_core::model::Apex;
use stride_core::robust::Disturbance;
use stride_core::terrain::Terrain;
use stride_sim::experiment::PlanOptions;

use super::bounds::{body_radius, depth_weight, tolerance, wind_bound};

/// Parses `a,b,c` into three finite numbers.
pub fn triple(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected three comma-separated numbers, got {} in '{s}'",
            parts.len()
        ));
    }
    let mut out = [0.0; 3];
    for (o, p) in out.iter_mut().zip(&parts) {
        let v: f64 = p
            .parse()
            .map_err(|_| format!("'{p}' is not a number (in '{s}')"))?;
        if !v.is_finite() {
            return Err(format!(
                "'{p}' is not a finite number (in '{s}'): NaN and infinities are refused"
            ));
        }
        *o = v;
    }
    Ok(out)
}

/// Parses an apex `y,z,ydot`, each component at most
/// [`stride_core::model::MAX_APEX_COMPONENT`] in magnitude.
pub fn apex(s: &str) -> Result<Apex, String> {
    Apex::from_array(triple(s)?)
        .check_bounded()
        .map_err(|e| format!("'{s}': {e}"))
}

/// Parses a disturbance bound `dy,dz,dydot`: three numbers in
/// `[0, stride_core::plan::MAX_DISTURBANCE]`.
pub fn disturbance(s: &str) -> Result<Disturbance, String> {
    let [y, z, ydot] = triple(s)?;
    let d = Disturbance { y, z, ydot };
    let max = stride_core::plan::MAX_DISTURBANCE;
    if d.is_valid() && [y, z, ydot].iter().all(|v| *v <= max) {
        Ok(d)
    } else {
        Err(format!(
            "'{s}': the disturbance bound must be three numbers in [0, {max}]"
        ))
    }
}

/// Parses one finite number.
pub fn finite(s: &str) -> Result<f64, String> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number"))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!(
            "'{s}' is not a finite number: NaN and infinities are refused"
        ))
    }
}

/// Parses `a,b` into an increasing pair of finite numbers.
pub fn range(s: &str) -> Result<(f64, f64), String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 2 {
        return Err(format!("expected 'lo,hi', got '{s}'"));
    }
    let (a, b) = (finite(parts[0])?, finite(parts[1])?);
    if a > b {
        return Err(format!("expected lo <= hi, got '{s}'"));
    }
    Ok((a, b))
}

/// Parses `n,m` into two positive counts.
pub fn counts(s: &str) -> Result<(usize, usize), String> {
    let parts: Vec<&str> = s.split(',').collect();
    let one = |p: &str| -> Result<usize, String> {
        let n: usize = p
            .trim()
            .parse()
            .map_err(|_| format!("'{p}' is not a positive whole number"))?;
        if n == 0 || n > 2000 {
            return Err(format!("'{p}': expected 1..=2000 points"));
        }
        Ok(n)
    };
    match parts.as_slice() {
        [a, b] => Ok((one(a)?, one(b)?)),
        _ => Err(format!("expected 'ny,nz', got '{s}'")),
    }
}

/// The running model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ModelKind {
    /// The ball-hopper of Section IV-B.
    Bhop,
    /// The spring-loaded inverted pendulum of Section IV-A, on BHop plans adjusted as in Section VII-A.
    Slip,
}

/// Where and towards what to plan.
#[derive(Debug, Clone, Args)]
pub struct PlanArgs {
    /// Terrain: a built-in course (flat-10m, rough-10m, well-14m, risers-12m, deadend-40m)
    /// or a JSON file.
    #[arg(long, default_value = "rough-10m")]
    pub terrain: String,
    /// Global goal apex `y,z,ydot` (m, m, m/s; z is world height). Default: at rest
    /// 1.3 m above the last ground, 1 m before the terrain's end (`9.5,1.3,0` on
    /// rough-10m).
    #[arg(long, value_parser = apex, allow_hyphen_values = true)]
    pub goal: Option<Apex>,
    /// Plan without the bounding-box broad phase (quadratic; for comparison).
    #[arg(long)]
    pub all_pairs: bool,
    /// How the deployment orders policies (Fig. 7's pickbest).
    #[arg(long, value_enum, default_value = "robust")]
    pub pick_best: PickBestArg,
    /// With `--pick-best robust`: the bound `δ` on one stride's arrival error,
    /// `dy,dz,dydot` (m, m, m/s; half-widths of the box around each goal).
    #[arg(long, allow_hyphen_values = true, value_parser = disturbance, default_value = "0.1,0.05,0.15")]
    pub disturbance: Disturbance,
    /// Body radius for collision checks, m (the body is a ball; the leg a segment).
    #[arg(long, allow_hyphen_values = true, value_parser = body_radius, default_value = "0.1")]
    pub body_radius: f64,
    /// Plan for the paper's point hopper that passes through walls: no body–ground
    /// collision pruning (the simulator still detects collisions).
    #[arg(long)]
    pub no_collision_pruning: bool,
    /// Do not instantiate pairs whose best goal is nearer than this to the prepared
    /// domain's boundary (`d_g` of (34), in apex coordinates); 0 keeps all, as the paper.
    #[arg(long, allow_hyphen_values = true, value_parser = tolerance, default_value = "0.01")]
    pub min_goal_margin: f64,
    /// Half-width of the success box around the goal (max-norm): the situated
    /// policies whose feasible goal region meets it are the goal policies; 0 is the
    /// paper's test (the region contains the goal). Keep it at most the runner's
    /// `--goal-tolerance`.
    #[arg(long, allow_hyphen_values = true, value_parser = tolerance, default_value = "0.05")]
    pub goal_box: f64,
    /// Bound on a horizontal push in flight (m/s², either way; the paper's wind is
    /// 0.2): a start whose first descent such a push moves off its platform is
    /// outside the robust domain, and sweeps do not count it. 0: every start in a
    /// deployed domain.
    #[arg(long, allow_hyphen_values = true, value_parser = wind_bound, default_value = "0.2")]
    pub wind_bound: f64,
    /// With `--pick-best blend`: safety (34) lost per stride to the goal.
    #[arg(long, value_parser = depth_weight, allow_hyphen_values = true, default_value = "0.02")]
    pub depth_weight: f64,
}

/// `pickbest` of Fig. 7.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PickBestArg {
    /// Robust coverage of each goal's δ-box by earlier policies first, then fewest
    /// strides, then safest: holds up under wind, sensor and map errors.
    Robust,
    /// Safest first, by (34): the paper's choice.
    Safety,
    /// Fewest strides to the goal first, then safest.
    Depth,
    /// Safest first after subtracting `--depth-weight` per stride to the goal.
    Blend,
}

impl PlanArgs {
    /// The goal: `--goal`, or the default on `terrain`.
    pub fn goal_on(&self, terrain: &Terrain) -> Apex {
        self.goal
            .unwrap_or_else(|| stride_sim::experiment::default_goal(terrain))
    }

    /// These options as the library's.
    pub fn options(&self) -> PlanOptions {
        PlanOptions {
            all_pairs: self.all_pairs,
            pick_best: match self.pick_best {
                PickBestArg::Robust => PickBest::Robust,
                PickBestArg::Safety => PickBest::Safety,
                PickBestArg::Depth => PickBest::DepthThenSafety,
                PickBestArg::Blend => PickBest::SafetyLessDepth(self.depth_weight),
            },
            disturbance: self.disturbance,
            body_radius: self.body_radius,
            collision_pruning: !self.no_collision_pruning,
            min_goal_margin: self.min_goal_margin,
            goal_box: self.goal_box,
            wind_bound: self.wind_bound,
        }
    }

    /// Loads the terrain.
    pub fn load_terrain(&self) -> anyhow::Result<Terrain> {
        Ok(Terrain::load(&self.terrain)?)
    }
}

/// Output options.
#[derive(Debug, Clone, Args)]
pub struct OutputArgs {
    /// Print one JSON object on stdout instead of a summary.
    #[arg(long, global = true)]
    pub json: bool,
}
