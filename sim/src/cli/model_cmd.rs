//! `stride deadbeat` and `stride return-map`: one stride of a model.

use super::args::{apex, triple, ModelKind};
use super::bounds::coordinate;
use clap::Args;
use serde::Serialize;
use stride_core::model::bhop::{self, BhopControl};
use stride_core::model::slip::{self, SlipControl, SlipLimits};
use stride_core::model::{Apex, Params};

/// Arguments of `stride deadbeat`.
#[derive(Debug, Args)]
pub struct DeadbeatCmd {
    /// Model.
    #[arg(long, value_enum, default_value = "bhop")]
    model: ModelKind,
    /// Initial apex `y,z,ydot` (world).
    #[arg(long, value_parser = apex, allow_hyphen_values = true)]
    from: Apex,
    /// Target apex `y,z,ydot` (world).
    #[arg(long, value_parser = apex, allow_hyphen_values = true)]
    to: Apex,
    /// Height of the flat ground the stride touches down and lifts off on, m.
    #[arg(long, value_parser = coordinate, allow_hyphen_values = true, default_value = "0")]
    ground: f64,
}

/// Arguments of `stride return-map`.
#[derive(Debug, Args)]
pub struct ReturnMapCmd {
    /// Model.
    #[arg(long, value_enum, default_value = "bhop")]
    model: ModelKind,
    /// Initial apex `y,z,ydot` (world).
    #[arg(long, value_parser = apex, allow_hyphen_values = true)]
    from: Apex,
    /// Control: `dy,theta,k` for BHop (m, rad, -); `theta_td,k_c,k_d` for SLIP (rad, N/m, N/m).
    #[arg(long, value_parser = triple, allow_hyphen_values = true)]
    u: [f64; 3],
    /// Ground height, m.
    #[arg(long, value_parser = coordinate, allow_hyphen_values = true, default_value = "0")]
    ground: f64,
}

#[derive(Serialize)]
struct DeadbeatOut {
    model: &'static str,
    u: [f64; 3],
    reached: [f64; 3],
    /// Max-norm distance from `reached` to the target (0 for BHop; the residual of
    /// the numerical solve for SLIP).
    error: f64,
}

#[derive(Serialize)]
struct ReturnMapOut {
    model: &'static str,
    apex: [f64; 3],
}

impl DeadbeatCmd {
    pub fn run(self, json: bool) -> anyhow::Result<()> {
        let p = Params::default();
        let (name, u, reached) = match self.model {
            ModelKind::Bhop => {
                let u = bhop::deadbeat(&p, self.from, self.to, self.ground)?;
                (
                    "bhop",
                    u.to_array(),
                    bhop::apex_return_map(&p, self.from, u, self.ground)?,
                )
            }
            ModelKind::Slip => {
                let d =
                    slip::deadbeat(&p, self.from, self.to, self.ground, &SlipLimits::default())?;
                ("slip", d.u.to_array(), d.reached)
            }
        };
        let error = reached.max_abs_diff(self.to);
        if json {
            return super::print_json(&DeadbeatOut {
                model: name,
                u,
                reached: reached.to_array(),
                error,
            });
        }
        match self.model {
            ModelKind::Bhop => outln!(
                "u = [dy {:.6} m, theta {:.6} rad, k {:.6}]",
                u[0],
                u[1],
                u[2]
            ),
            ModelKind::Slip => outln!(
                "u = [theta_td {:.6} rad, k_c {:.1} N/m, k_d {:.1} N/m]",
                u[0],
                u[1],
                u[2]
            ),
        }
        outln!(
            "reached apex [{:.6}, {:.6}, {:.6}] (error {:.2e})",
            reached.y,
            reached.z,
            reached.ydot,
            error
        );
        Ok(())
    }
}

impl ReturnMapCmd {
    pub fn run(self, json: bool) -> anyhow::Result<()> {
        let p = Params::default();
        let (name, next) = match self.model {
            ModelKind::Bhop => (
                "bhop",
                bhop::apex_return_map(&p, self.from, BhopControl::from_array(self.u), self.ground)?,
            ),
            ModelKind::Slip => (
                "slip",
                slip::apex_return_map(&p, self.from, SlipControl::from_array(self.u), self.ground)?,
            ),
        };
        if json {
            return super::print_json(&ReturnMapOut {
                model: name,
                apex: next.to_array(),
            });
        }
        outln!("apex [{:.6}, {:.6}, {:.6}]", next.y, next.z, next.ydot);
        Ok(())
    }
}
