//! The bounds of the numeric options of runs and plans that the library itself
//! does not impose: the CLI refuses values beyond them at parsing, and the Python
//! bindings with the same limits.

/// Largest distance-like tolerance, m (or m/s in apex coordinates): the recovery
/// radius, the goal box and tolerance, the goal margin (`δ` has the planner's own
/// bound, `stride_core::plan::MAX_DISTURBANCE`). Ten leg lengths: the templates'
/// domains are about half a metre wide, so a tolerance this large already accepts
/// any apex near the course.
pub const MAX_TOLERANCE: f64 = 10.0;

/// Most strides of one run. Each stride records its apex, control, goal, policy
/// and 16 path points of 16 B (a few hundred bytes), so even a run that uses them
/// all stays within tens of MB; the default is 200, and the runs of a small
/// `rough-10m` sweep take 16 on average.
pub const MAX_STEPS: usize = 100_000;

/// Largest body radius, m: the leg's rest length `ρ0`. A body wider than its leg
/// touches the ground it stands on.
pub const MAX_BODY_RADIUS: f64 = 1.0;

/// Largest magnitude of `--depth-weight` (safety lost per stride): the blend
/// score `h − λ·depth` must stay finite for every depth a plan can have.
pub const MAX_DEPTH_WEIGHT: f64 = 1e6;

/// Largest `--slip-limits` slope `C_a`, `C_b`, s/m (the fitted ones are below 1).
pub const MAX_SLIP_SLOPE: f64 = 100.0;
