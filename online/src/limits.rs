//! Bounds on what a sensor, a mapping pipeline or an IPC peer may send the
//! online planner. Each bound keeps a message from costing memory or time out of
//! proportion to the ground it describes; a message outside them is refused with
//! a reason naming the bound, and the planner keeps serving.
//!
//! The limits are checked by [`crate::batch`] (terrain patches) and
//! [`crate::OnlinePlanner::apex`] (apex states). A planner driven directly through
//! [`crate::OnlinePlanner::update`] (the simulator's in-process runs) is bound
//! only by the patch's own validity, so long simulated sensor ranges stay open.

/// Largest `|y|` of a patch window or an apex, m. At 10⁶ m an `f64` still
/// resolves 10⁻¹⁰ m, far below the millimetre the geometry works at; at 10¹²
/// (a 10⁻⁴ m step) the planner's slot arithmetic degenerates and it spins.
pub const MAX_COORDINATE: f64 = 1.0e6;

/// Longest patch window, m. A sensor reports a few metres ahead of the robot; a
/// mapping pipeline may push more. The planner's work and memory follow the
/// ground a patch reveals: one flat patch of 50 m took 3.3 s and 310 MB peak
/// (release build, this 2-core machine), 100 m 6.9 s and 550 MB. 50 m keeps one
/// update within a few seconds; longer stretches go in several patches.
pub const MAX_PATCH_LENGTH: f64 = 50.0;

/// How far a patch may lie from what the planner already knows (the hull of the
/// known ground and the robot's last apex), m. Ground further away cannot be
/// reached before much nearer ground is sensed; a patch far off is a bad frame
/// or a unit error, and merging it would stretch the known span across the gap
/// (a 3 m patch 97 m beyond the known ground merged in 0.1 s).
pub const MAX_PATCH_REACH: f64 = 100.0;

/// Largest `|height|` of a patch region, m. The hopper's apex is about 1.5 m
/// above the ground; a step of 100 m is no terrain it could plan on, and huge
/// heights blow up the collision geometry's bounds.
pub const MAX_PATCH_HEIGHT: f64 = 100.0;

/// Most regions in one patch. A 100 m window of 1 cm regions holds 10⁴; a sensor
/// reports tens. The merge is linear in the regions, so this bounds one patch's
/// merge to milliseconds.
pub const MAX_PATCH_REGIONS: usize = 10_000;

/// How much further than the templates' longest stride an apex may lie from the
/// last accepted one before it needs confirming, m: room for apex measurement
/// noise and a recovery stride.
pub const APEX_JUMP_SLACK: f64 = 1.0;
