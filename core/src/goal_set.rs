//! `findGoalPolicies` of Fig. 7 with a success box: the goal set `P_G`.
//!
//! The paper's goal policies are the situated policies whose feasible goal region
//! (6) contains `Z_g`. A run succeeds when it ends within the goal tolerance of
//! `Z_g`, so every situated policy whose feasible goal region meets the **success
//! box** `Z_g ± tol` can end a run: its goal is the feasible point of the box
//! nearest to `Z_g`. With ẏ = 0 at the goal, (49)–(50) confine a template's
//! liftoff to 0.1 m per segment and direction, so with the point test only one
//! segment can hold the goal, and a goal platform mis-mapped by a few centimetres
//! leaves no way in; the box gives the neighbouring segments and both directions.

use crate::model::{Apex, Params};
use crate::policy::SituatedPolicy;
use crate::region::{Box3, TemplateRegions};
use crate::robust::Disturbance;
use crate::template::Interval;
use crate::terrain::Terrain;

/// Points per axis of the coarse search of the box.
const GRID: usize = 5;

/// The success box `goal ± tol` in every coordinate.
pub fn success_box(goal: Apex, tol: f64) -> Box3 {
    Disturbance {
        y: tol,
        z: tol,
        ydot: tol,
    }
    .box_around(goal)
}

/// The goal of `s` as a goal policy: `goal` itself if its feasible goal region
/// holds it, else the feasible point of the success box `goal ± tol` nearest to
/// `goal` (in the max norm the runner's tolerance uses, to about `tol / 40`), or
/// `None`. With `terrain` (collision pruning), the ascent from liftoff to the
/// chosen goal must clear the ground.
///
/// # Complexity
/// One feasibility test when the region holds `goal`; else a `5³` grid over the box
/// and a bisection towards `goal`.
pub fn goal_in_box(
    s: &SituatedPolicy,
    r: &TemplateRegions,
    params: &Params,
    terrain: Option<&Terrain>,
    goal: Apex,
    tol: f64,
) -> Option<Apex> {
    let ok =
        |z: Apex| s.goal_contains(r, z) && terrain.is_none_or(|t| s.ascent_is_clear(params, t, z));
    if ok(goal) {
        return Some(goal);
    }
    let b = success_box(goal, tol);
    if tol.is_nan() || tol <= 0.0 || !s.goal_box.intersects(&b) {
        return None;
    }
    let at = |i: usize, iv: Interval| iv.lo + iv.width() * i as f64 / (GRID - 1) as f64;
    let mut best: Option<(f64, Apex)> = None;
    for i in 0..GRID {
        for j in 0..GRID {
            for k in 0..GRID {
                let z = Apex::new(at(i, b.y), at(j, b.z), at(k, b.ydot));
                let d = z.max_abs_diff(goal);
                if best.is_none_or(|(bd, _)| d < bd) && ok(z) {
                    best = Some((d, z));
                }
            }
        }
    }
    let (_, mut inside) = best?;
    // Bisect between the feasible point and the (infeasible) goal.
    let mut outside = goal;
    for _ in 0..6 {
        let mid = Apex::new(
            0.5 * (inside.y + outside.y),
            0.5 * (inside.z + outside.z),
            0.5 * (inside.ydot + outside.ydot),
        );
        if ok(mid) {
            inside = mid;
        } else {
            outside = mid;
        }
    }
    Some(inside)
}
