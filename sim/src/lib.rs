//! # stride-sim
//!
//! Simulators, experiments, figures and the `stride` command-line tool.

pub mod bhop;
pub mod experiment;
mod felt;
pub mod ipc_link;
mod level;
pub mod limits;
pub mod noise;
pub mod online;
pub mod outcome;
mod predict;
pub mod runner;
pub mod slip;
pub mod stats;
pub mod svg;
pub mod sweep;
mod wind;
