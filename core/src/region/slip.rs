//! Running the SLIP model on BHop plans (Section VII-A): velocity-dependent limits
//! on the horizontal shift (35), the touchdown-kinematics adjustment of the domain
//! (36)–(37), and the mapping `k ↔ k_d/k_c`.
//!
//! # The shift limits (35), reconstructed
//! As printed, (35) keeps `h(v)` in (−1.78, −0.67) for every `v` (ERRATA), against
//! the text. We keep its shape, `Δy ∈ [h(ẏ_avg), −h(−ẏ_avg)]` with an arctangent `h`
//! whose slope differs on the two sides of zero,
//!
//! `h(v) = (2M/π) atan(C(v)·v) − w0`, `C(v) = C_b` for `v ≥ 0`, `C_a` for `v < 0`,
//!
//! and fit it to what this crate's SLIP deadbeat controller actually reaches. For
//! pairs of apex speeds and heights over the templates' ranges, the deadbeat
//! controller was asked for every equivalent BHop shift (liftoff point minus
//! touchdown point, both extrapolated to the virtual ground) from −0.8 to 1 m; it
//! reaches (to 2 mm, with `k_c ∈ [5, 80] kN/m`, `k_d/k_c ∈ [0.5, 2]`) a band through
//! the origin, about `Δy ∈ [0.10 v, 0.39 v]` at average speed `v > 0` and mirrored
//! for `v < 0`: a stance lasts a spring's half period whatever the control, so the
//! body moves about `v` times it (Fig. 18's "much smaller range for low
//! velocities"). The band narrows for high apexes (at 2.2 m, `v = 0.5`, it ends
//! near `0.15`). The defaults (`M = 1`, `C_a = 0.45`, `C_b = 0.19`, `w0 = 0`) give
//! `[0.12 v, 0.29 v]` near zero, saturating gently, inside that band for apex
//! heights up to 2.2 m (`tests/slip.rs` checks it against the controller). The limits replace the BHop
//! templates' `[d_l, d_u]`.
//!
//! # The domain adjustment (36)–(37)
//! The SLIP toe lands `ρ0 sin θ_td` ahead of the body, not under it. (36) shifts the
//! domain's position range by `Y = ρ0 ẏ sin(θ_avg)/|ẏ_max|` (37) (ERRATA: `Y`
//! carries an implicit `ρ0`; `ẏ_max` is the largest template speed), `θ_avg = 0.2`:
//! the BHop touchdown point `y + ẏ√(2ζ/g)` must lie in `[−l − Y, l − Y]`.
//!
//! # The goal region, adjusted accordingly
//! "Reachable from every domain point" cannot hold for the SLIP: at low speed its
//! shift band is narrower than the 15 cm segment, so no liftoff point suits every
//! foothold on it, and across a template's speed range the toe offset `Y` alone
//! varies by up to 12 cm. Like the paper ("not, by any means, an exact
//! representation"), we take the adjustments at the domain's centre: its central
//! speed `ẏ_c` and a foothold at the segment centre. A goal with speed `ẏ*` then
//! lifts off in `[L − Y(ẏ_c), U − Y(ẏ_c)]`, with `[L, U]` the shift limits at
//! `ẏ_avg = (ẏ_c + ẏ*)/2`. (Requiring the limits for every domain speed instead
//! leaves too few goal regions: 10 % of SLIP runs reach the goal on `rough-10m`
//! against 44 % this way, without recovery.) The SLIP runs on these plans
//! approximately, and the reactive controller absorbs the rest (Section VII).

use crate::template::{Interval, PolicyTemplate};
use serde::{Deserialize, Serialize};

/// The reconstructed velocity-dependent shift limits (35).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ShiftLimits {
    /// Saturation `M`, m.
    pub magnitude: f64,
    /// Slope `C_a` for negative speeds, s/m (the wider side).
    pub slope_a: f64,
    /// Slope `C_b` for positive speeds, s/m (the narrower side).
    pub slope_b: f64,
    /// Width `w0` at zero speed, m.
    pub w0: f64,
}

impl Default for ShiftLimits {
    /// Fitted to the SLIP model (`m = 80 kg`, `ρ0 = 1 m`, `k_c ∈ [5, 80] kN/m`,
    /// `k_d/k_c ∈ [0.5, 2]`); see the module docs.
    fn default() -> Self {
        ShiftLimits {
            magnitude: 1.0,
            slope_a: 0.45,
            slope_b: 0.19,
            w0: 0.0,
        }
    }
}

impl ShiftLimits {
    /// `h(v)` of (35), as reconstructed.
    pub fn h(&self, v: f64) -> f64 {
        let c = if v >= 0.0 { self.slope_b } else { self.slope_a };
        2.0 * self.magnitude / std::f64::consts::PI * (c * v).atan() - self.w0
    }

    /// `[h(v), −h(−v)]`: the admissible `Δy` at average speed `v`.
    pub fn range(&self, v: f64) -> (f64, f64) {
        (self.h(v), -self.h(-v))
    }
}

/// How BHop regions are adjusted for SLIP running (Section VII-A).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SlipAdjust {
    /// Shift limits (35).
    pub limits: ShiftLimits,
    /// `θ_avg` of (37), rad.
    pub theta_avg: f64,
    /// `|ẏ_max|` of (37), m/s: the largest template speed.
    pub ydot_max: f64,
    /// Leg length `ρ0`, m (the implicit factor of `Y`).
    pub rho0: f64,
}

impl Default for SlipAdjust {
    fn default() -> Self {
        SlipAdjust {
            limits: ShiftLimits::default(),
            theta_avg: 0.2,
            ydot_max: 2.5,
            rho0: 1.0,
        }
    }
}

impl SlipAdjust {
    /// `Y(ẏ)` of (37): how far ahead of the BHop touchdown point the SLIP toe lands.
    pub fn toe_offset(&self, ydot: f64) -> f64 {
        self.rho0 * ydot * self.theta_avg.sin() / self.ydot_max
    }
}

impl SlipAdjust {
    /// The liftoff interval of goals with speed `ydot` for template `t` (see the
    /// module docs), template-local.
    pub fn liftoff_interval(&self, t: &PolicyTemplate, l: f64, ydot: f64) -> (f64, f64) {
        let _ = l;
        let vc = 0.5 * (t.velocity.lo + t.velocity.hi);
        let (a, b) = self.limits.range(0.5 * (vc + ydot));
        let y = self.toe_offset(vc);
        (a - y, b - y)
    }

    /// The widest liftoff interval over goal speeds in `speeds`.
    pub fn liftoff_hull(&self, t: &PolicyTemplate, l: f64, speeds: Interval) -> (f64, f64) {
        // Both ends increase with the goal speed.
        (
            self.liftoff_interval(t, l, speeds.lo).0,
            self.liftoff_interval(t, l, speeds.hi).1,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn limits_are_narrow_at_rest_and_saturate_at_speed() {
        let s = ShiftLimits::default();
        let (a0, b0) = s.range(0.0);
        assert!((b0 - a0 - 2.0 * s.w0).abs() < 1e-12);
        let (a, b) = s.range(2.5);
        assert!(a > 0.0 && b > a && b < s.magnitude + s.w0);
        assert!(b - a > 0.15, "wider than a segment at speed");
        assert!(
            s.range(0.5).0 > 0.0,
            "forward at speed: the band moves with v"
        );
        let (c, d) = s.range(-2.5);
        assert!(
            (c + b).abs() < 1e-12 && (d + a).abs() < 1e-12,
            "mirror symmetry"
        );
        // Widens with speed.
        assert!(s.range(1.0).1 - s.range(1.0).0 > b0 - a0);
    }
}
