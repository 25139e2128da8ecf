//! `stride deadbeat` and `stride return-map`: one stride of a model.

use super::args::{apex, finite, triple, ModelKind};
use clap::Args;
use serde::Serialize;
use stride_core::model::bhop::{self, BhopControl};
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
    #[arg(long, value_parser = finite, allow_hyphen_values = true, default_value = "0")]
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
    /// Control `dy,theta,k` for BHop (m, rad, -).
    #[arg(long, value_parser = triple, allow_hyphen_values = true)]
    u: [f64; 3],
    /// Ground height, m.
    #[arg(long, value_parser = finite, allow_hyphen_values = true, default_value = "0")]
    ground: f64,
}

#[derive(Serialize)]
struct DeadbeatOut {
    model: &'static str,
    u: [f64; 3],
    reached: [f64; 3],
}

#[derive(Serialize)]
struct ReturnMapOut {
    model: &'static str,
    apex: [f64; 3],
}

impl DeadbeatCmd {
    pub fn run(self, json: bool) -> anyhow::Result<()> {
        let ModelKind::Bhop = self.model;
        let p = Params::default();
        let u = bhop::deadbeat(&p, self.from, self.to, self.ground)?;
        let reached = bhop::apex_return_map(&p, self.from, u, self.ground)?;
        if json {
            return super::print_json(&DeadbeatOut {
                model: "bhop",
                u: u.to_array(),
                reached: reached.to_array(),
            });
        }
        println!(
            "u = [dy {:.6} m, theta {:.6} rad, k {:.6}]",
            u.dy, u.theta, u.k
        );
        println!(
            "reached apex [{:.6}, {:.6}, {:.6}]",
            reached.y, reached.z, reached.ydot
        );
        Ok(())
    }
}

impl ReturnMapCmd {
    pub fn run(self, json: bool) -> anyhow::Result<()> {
        let ModelKind::Bhop = self.model;
        let p = Params::default();
        let next =
            bhop::apex_return_map(&p, self.from, BhopControl::from_array(self.u), self.ground)?;
        if json {
            return super::print_json(&ReturnMapOut {
                model: "bhop",
                apex: next.to_array(),
            });
        }
        println!("apex [{:.6}, {:.6}, {:.6}]", next.y, next.z, next.ydot);
        Ok(())
    }
}
