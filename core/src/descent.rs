//! Robust descents: whether the fall from an apex lands where it would in still
//! air under every horizontal push up to a bound.
//!
//! The BHop's touchdown does not depend on the control (Appendix A, (40)): from an
//! apex `Z = [y, z, ẏ]` the foot, `ρ0` below the body, falls on `y(t) = y + ẏt`
//! onto the ground. A horizontal acceleration `a` in flight (the paper's wind,
//! Section VI-C) moves the touchdown by `½at² = aζ/g` for a fall of height `ζ`,
//! and no controller can act on that first descent: a start whose touchdown lies
//! within that distance of a hole's edge or a riser fails whatever is deployed.
//! [`descent_is_robust`] tells those starts apart; [`crate::plan::Plan::descent_is_robust`]
//! is the planner's robust domain: deployed domains minus those starts.
//!
//! Why testing the two extreme pushes is exact. The height `z(t)` of the foot does
//! not depend on `a`, and `y_a(t) = y + ẏt + ½at²` increases with `a` at every
//! `t > 0`. Suppose the arcs pushed by `−a_max` and `+a_max` both touch down first
//! on the flat stretch `S` (height `h`) that the still-air fall reaches, at the
//! common time `T`, and both `y_±(t)` are monotone on `[0, T]` (`|ẏ| ≥ a_max T`).
//! Take `ẏ > 0`. An arc pushed by `a` in between is at `y_-(t) ≤ y_a(t) ≤ y_+(t)`.
//! Ground at some `p = y_a(t)` with height `≥ z(t)` would either lie before
//! `y_-(T)`, where `y_-` passes `p` later, hence lower, and would have struck it;
//! or in `[y_-(T), y_+(T)] ⊂ S`, whose height `h` is below `z(t)` for `t < T`. So
//! every push in between touches down on `S` too. Slow falls (`|ẏ| < a_max T`) are
//! robust only if everything any push can reach, `[y − |ẏ|T − ½a_max T², y + |ẏ|T +
//! ½a_max T²]`, lies on `S`. The test is of the contact point (the domain test's
//! own, (41) with the fall of [`crate::flight`]); the body's clearance along the
//! pushed fall is not checked.

use crate::flight::{first_contact, BallisticArc, Contact};
use crate::model::{Apex, Params};
use crate::terrain::Terrain;

/// Whether the fall from `apex` touches down on the flat stretch the still-air
/// fall reaches for every horizontal acceleration in `[−accel, accel]` (m/s²).
/// `false` when the still-air fall itself meets no flat ground (a hole, a riser).
/// `accel = 0` asks only that.
pub fn descent_is_robust(terrain: &Terrain, p: &Params, apex: Apex, accel: f64) -> bool {
    let foot = |ay: f64| BallisticArc {
        ay,
        ..BallisticArc::foot_fall(p, apex)
    };
    // The flat stretch touched down on (one extent is one height), and when.
    let landing = |ay: f64| match first_contact(terrain, &foot(ay), 0.0) {
        Contact::Touchdown { y, t, .. } => Some((terrain.flat_extent(y), t)),
        _ => None,
    };
    let Some((Some(stretch), t)) = landing(0.0) else {
        return false;
    };
    let a = accel.abs();
    if a == 0.0 {
        return true;
    }
    if apex.ydot.abs() >= a * t {
        return [-a, a]
            .iter()
            .all(|&ay| landing(ay).is_some_and(|(s, _)| s == Some(stretch)));
    }
    let reach = apex.ydot.abs() * t + 0.5 * a * t * t;
    let (lo, hi) = (apex.y - reach, apex.y + reach);
    stretch.0 <= lo && hi <= stretch.1
}

#[cfg(test)]
mod tests {
    use super::*;

    fn islands() -> Terrain {
        Terrain::builder()
            .flat(-1.0..0.45, 0.0)
            .flat(0.75..1.2, 0.0)
            .build()
            .unwrap()
    }

    /// The pushed falls, sampled densely, against the two-sided test: a start is
    /// robust exactly when no sampled push lands off its stretch (sampling finds
    /// every failure the test reports, and the test misses none it finds).
    #[test]
    fn agrees_with_sampled_pushes() {
        let (t, p) = (islands(), Params::default());
        let mut robust_seen = 0;
        let mut fragile_seen = 0;
        for i in 0..60 {
            for j in 0..8 {
                let z = Apex::new(0.30 + 0.01 * i as f64, 1.4 + 0.1 * j as f64, 0.5);
                let still = descent_is_robust(&t, &p, z, 0.0);
                let robust = descent_is_robust(&t, &p, z, 0.2);
                let sampled = still
                    && (0..=40).all(|k| {
                        let ay = -0.2 + 0.01 * k as f64;
                        let arc = BallisticArc {
                            ay,
                            ..BallisticArc::foot_fall(&p, z)
                        };
                        matches!(first_contact(&t, &arc, 0.0),
                            Contact::Touchdown { y, .. } if t.flat_extent(y) == t.flat_extent(z.y + z.ydot * (2.0 * (z.z - p.rho0) / p.g).sqrt()))
                    });
                assert_eq!(robust, sampled, "apex {z:?}");
                robust_seen += usize::from(robust);
                fragile_seen += usize::from(still && !robust);
            }
        }
        assert!(robust_seen > 0 && fragile_seen > 0);
    }

    #[test]
    fn a_fall_just_past_an_edge_is_not_robust_to_a_headwind() {
        let (t, p) = (islands(), Params::default());
        // ζ = 1.25: t = 0.505 s, touchdown at 0.752, 2 mm past the edge at 0.75;
        // a push of 0.2 m/s² moves it by 2.5 cm.
        let z = Apex::new(0.5, 2.25, 0.5);
        assert!(descent_is_robust(&t, &p, z, 0.0));
        assert!(descent_is_robust(&t, &p, z, 0.005));
        assert!(!descent_is_robust(&t, &p, z, 0.2));
        // A fall into the hole is not robust at any bound.
        assert!(!descent_is_robust(&t, &p, Apex::new(0.5, 1.5, 0.5), 0.0));
    }

    #[test]
    fn a_slow_fall_needs_its_whole_reach_on_the_stretch() {
        let (t, p) = (islands(), Params::default());
        assert!(descent_is_robust(&t, &p, Apex::new(1.0, 2.0, 0.0), 0.2));
        // 1 cm from the edge, falling 1 m: a push reaches 2 cm.
        assert!(!descent_is_robust(&t, &p, Apex::new(1.19, 2.0, 0.0), 0.2));
    }
}
