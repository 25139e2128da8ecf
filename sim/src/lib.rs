//! # stride-sim
//!
//! Simulators, experiments, figures and the `stride` command-line tool.
