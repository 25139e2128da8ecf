//! # stride-sim
//!
//! Simulators, experiments, figures and the `stride` command-line tool.

pub mod bhop;
pub mod outcome;
pub mod svg;
pub mod sweep;
