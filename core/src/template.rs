//! Stride policy templates `Φ = [R_E, R_V, U]` (4) and the paper's twenty (33).

use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_3};

/// A closed interval `[lo, hi]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl Interval {
    /// `[lo, hi]`.
    pub const fn new(lo: f64, hi: f64) -> Self {
        Interval { lo, hi }
    }

    /// `lo ≤ x ≤ hi`.
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// Signed distance inside: positive inside, negative outside.
    pub fn margin(&self, x: f64) -> f64 {
        (x - self.lo).min(self.hi - x)
    }

    /// `hi − lo`.
    pub fn width(&self) -> f64 {
        self.hi - self.lo
    }

    /// `x` clamped into the interval.
    pub fn clamp(&self, x: f64) -> f64 {
        x.max(self.lo).min(self.hi)
    }
}

/// Admissible BHop controls `U` (42): interval limits on `Δy` (m), `θ` (rad), `k`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ControlLimits {
    /// Horizontal shift `Δy ∈ [d_l, d_u]`, m.
    pub dy: Interval,
    /// Touchdown angle `θ ∈ [θ_l, θ_u]`, rad.
    pub theta: Interval,
    /// Velocity gain `k ∈ [k_l, k_u]`.
    pub k: Interval,
}

/// A stride policy template `Φ = [R_E, R_V, U]` (4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PolicyTemplate {
    /// Apex energy range `R_E`, J, with the apex height measured above the virtual
    /// ground `h + ρ0` of the segment the template is situated on.
    pub energy: Interval,
    /// Apex horizontal speed range `R_V`, m/s.
    pub velocity: Interval,
    /// Admissible controls `U`.
    pub controls: ControlLimits,
}

/// The energy bands of (33), J.
pub const PAPER_ENERGY_BANDS: [(f64, f64); 5] = [
    (120.0, 160.0),
    (160.0, 240.0),
    (240.0, 400.0),
    (400.0, 640.0),
    (640.0, 1120.0),
];

/// The velocity bands of (33), m/s.
pub const PAPER_VELOCITY_BANDS: [(f64, f64); 4] =
    [(-2.5, -1.0), (-1.0, 0.0), (0.0, 1.0), (1.0, 2.5)];

/// The twenty templates of (33) with the control limits of Section VI-A:
/// `k ∈ [0.7, 1.4]`; for `R_V < 0`, `θ ∈ [−π/2, π/3]` and `Δy ∈ [−0.25, 0]`; for
/// `R_V > 0`, `θ ∈ [−π/3, π/2]` and `Δy ∈ [0, 0.25]`. Ordered velocity-major.
pub fn paper_templates() -> Vec<PolicyTemplate> {
    let mut out = Vec::with_capacity(20);
    for &(vl, vu) in &PAPER_VELOCITY_BANDS {
        let backward = vu <= 0.0;
        let controls = if backward {
            ControlLimits {
                dy: Interval::new(-0.25, 0.0),
                theta: Interval::new(-FRAC_PI_2, FRAC_PI_3),
                k: Interval::new(0.7, 1.4),
            }
        } else {
            ControlLimits {
                dy: Interval::new(0.0, 0.25),
                theta: Interval::new(-FRAC_PI_3, FRAC_PI_2),
                k: Interval::new(0.7, 1.4),
            }
        };
        for &(el, eu) in &PAPER_ENERGY_BANDS {
            out.push(PolicyTemplate {
                energy: Interval::new(el, eu),
                velocity: Interval::new(vl, vu),
                controls,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twenty_templates_with_signed_shift_limits() {
        let t = paper_templates();
        assert_eq!(t.len(), 20);
        for tpl in &t {
            if tpl.velocity.hi <= 0.0 {
                assert!(tpl.controls.dy.hi <= 0.0);
            } else {
                assert!(tpl.controls.dy.lo >= 0.0);
            }
        }
    }
}
