//! # stride-core
//!
//! The mathematics of reactive footstep planning and control for a planar
//! spring–mass runner, after Arslan & Saranli, *Reactive Planning and Control of
//! Planar Spring–Mass Running on Rough Terrain*, IEEE T-RO 2012 ("the paper").
//! Equation numbers in these docs are the paper's.
//!
//! Pure mathematics: no I/O beyond parsing, no threads.

pub mod model;
pub mod region;
pub mod template;
pub mod terrain;
pub mod flight;
pub mod index;
pub mod policy;
pub mod instantiate;
pub mod safety;
pub mod deploy;
pub mod prepares;
pub mod control;
pub mod plan;
