//! The BHop policy domain, Appendix A (38)–(41), template-local.
//!
//! `D(Φ) = { Z | ẏ ∈ R_V, E ∈ R_E, y + ẏ √(2ζ/g) ∈ [−l, l] }` with `ζ = z − ρ0 ≥ 0`
//! the apex height above the virtual ground: (39) bounds the height by the energy
//! range and (40) the position by where the foot touches down. The BHop touchdown
//! position does not depend on the control, so "for all u" in (5) is automatic.

use super::Box3;
use crate::model::{Apex, Params};
use crate::template::{Interval, PolicyTemplate};

/// Membership test (41) for a template-local apex.
/// `toe` is how far ahead of the BHop touchdown point the foot lands (0 for BHop,
/// `Y` of (36)–(37) for SLIP).
pub fn contains(t: &PolicyTemplate, p: &Params, l: f64, toe: f64, z: Apex) -> bool {
    let zeta = z.z - p.rho0;
    if zeta < 0.0 || !t.velocity.contains(z.ydot) {
        return false;
    }
    let e = p.mass * p.g * zeta + 0.5 * p.mass * z.ydot * z.ydot;
    if !t.energy.contains(e) {
        return false;
    }
    let y_td = z.y + z.ydot * (2.0 * zeta / p.g).sqrt() + toe;
    (-l..=l).contains(&y_td)
}

/// Distance from a template-local apex to the domain boundary, the `d_g` term of
/// the safety measure (34); positive inside, negative outside.
///
/// Apex coordinates mix metres and metres per second; like the paper we measure
/// the Euclidean distance in `[y, z, ẏ]`. The domain is the intersection of seven
/// constraints `c_i(Z) ≥ 0` (velocity bounds, energy bounds, `ζ ≥ 0`, touchdown
/// inside the segment); we take `min_i c_i(Z)/|∇c_i(Z)|`, the first-order (Sampson)
/// distance to each bounding surface. It is exact for the planar bounds; for the
/// energy surfaces (parabolic cylinders of curvature `1/g`) and the touchdown
/// surfaces its error is second order in the distance, below a millimetre for the
/// margins that occur here. Taking the minimum over surfaces (rather than the
/// nearest point on the boundary) can only under-estimate the distance.
pub fn margin(
    t: &PolicyTemplate,
    p: &Params,
    l: f64,
    slip: Option<&super::SlipAdjust>,
    z: Apex,
) -> f64 {
    let zeta = z.z - p.rho0;
    let v = z.ydot;
    let mut m = t.velocity.margin(v).min(zeta);
    let e = p.mass * p.g * zeta + 0.5 * p.mass * v * v;
    let grad_e = p.mass * (p.g * p.g + v * v).sqrt();
    m = m.min(t.energy.margin(e) / grad_e);
    let zeta_c = zeta.max(0.0);
    let t_fall = (2.0 * zeta_c / p.g).sqrt();
    let toe = slip.map_or(0.0, |s| s.toe_offset(v));
    let dtoe = slip.map_or(0.0, |s| s.toe_offset(1.0));
    let y_td = z.y + v * t_fall + toe;
    // ∂y_td/∂ζ = ẏ/√(2gζ) diverges at ζ = 0, where the margin is zero anyway.
    let d_zeta = if zeta_c > 1e-12 {
        v / (2.0 * p.g * zeta_c).sqrt()
    } else {
        f64::INFINITY
    };
    let d_v = t_fall + dtoe;
    let grad_y = (1.0 + d_zeta * d_zeta + d_v * d_v).sqrt();
    let my = Interval::new(-l, l).margin(y_td) / grad_y;
    m.min(if my.is_nan() { 0.0 } else { my })
}

/// The tight axis-aligned bounding box of the domain.
///
/// Height range from (39) over the velocity range; position range from (40): the
/// extremes of the fall distance `ẏ·t(ẏ, E)` with `t = √(2(E − ½mẏ²)/(m g²))`, over
/// `E ∈ {E_l, E_u}` and the candidate speeds where those are extremal (the ends of
/// `R_V`, `0`, and the stationary points `ẏ² = E/m`).
pub fn bounding_box(t: &PolicyTemplate, p: &Params, l: f64) -> Box3 {
    let (m, g) = (p.mass, p.g);
    let vmax_e = (2.0 * t.energy.hi / m).sqrt();
    let vel = Interval::new(t.velocity.lo.max(-vmax_e), t.velocity.hi.min(vmax_e));
    let max_v2 = vel.lo.powi(2).max(vel.hi.powi(2));
    let min_v2 = if vel.contains(0.0) {
        0.0
    } else {
        vel.lo.powi(2).min(vel.hi.powi(2))
    };
    let zeta_lo = ((t.energy.lo - 0.5 * m * max_v2) / (m * g)).max(0.0);
    let zeta_hi = (t.energy.hi - 0.5 * m * min_v2) / (m * g);
    let fall = |v: f64, e: f64| v * ((2.0 * (e - 0.5 * m * v * v)).max(0.0) / (m * g * g)).sqrt();
    let mut cands = vec![vel.lo, vel.hi, 0.0];
    for e in [t.energy.lo, t.energy.hi] {
        let s = (e / m).sqrt();
        cands.extend([s, -s]);
    }
    let (mut fmin, mut fmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in cands.into_iter().filter(|v| vel.contains(*v)) {
        for e in [t.energy.lo, t.energy.hi] {
            let f = fall(v, e);
            fmin = fmin.min(f);
            fmax = fmax.max(f);
        }
    }
    Box3 {
        y: Interval::new(-l - fmax, l - fmin),
        z: Interval::new(p.rho0 + zeta_lo, p.rho0 + zeta_hi),
        ydot: vel,
    }
}
