//! The touchdown-velocity set of a domain.
//!
//! A domain point with speed `ẏ` and energy `E` touches down with velocity
//! `w = (ẏ, −√(2gζ))`, and `|w|² = 2E/m`. So the touchdown velocities of a domain
//! form `V_td = { w | w_y ∈ R_V, w_z ≤ 0, |w|² ∈ [2E_l/m, 2E_u/m] }`: the velocity
//! strip times the energy annulus (ERRATA, on (43)–(48)). Its boundary is the outer
//! arc below, the inner arc above where `|w_y| < r_l`, the line `w_z = 0` above where
//! `|w_y| ≥ r_l`, and the vertical sides of the strip.

use crate::model::Params;
use crate::template::PolicyTemplate;

/// `V_td` for one template, with its extreme points.
#[derive(Debug, Clone)]
pub struct TouchdownVelocitySet {
    /// Strip clipped to the outer circle: `w_y ∈ [ya, yb]`.
    pub ya: f64,
    /// Upper end of the clipped strip.
    pub yb: f64,
    /// Inner radius `√(2E_l/m)`.
    pub r_inner: f64,
    /// Outer radius `√(2E_u/m)`.
    pub r_outer: f64,
    /// The corner points of the set: ends of the sides on both arcs and the points
    /// `(±r_l, 0)` where the upper boundary turns from the inner arc to `w_z = 0`.
    pub vertices: Vec<[f64; 2]>,
    /// The `w_y` ranges of the boundary pieces on `w_z = 0`.
    pub flat_pieces: Vec<(f64, f64)>,
}

impl TouchdownVelocitySet {
    /// `None` when the set (and so the domain) is empty.
    pub fn new(t: &PolicyTemplate, p: &Params) -> Option<Self> {
        let r_inner = (2.0 * t.energy.lo / p.mass).sqrt();
        let r_outer = (2.0 * t.energy.hi / p.mass).sqrt();
        let ya = t.velocity.lo.max(-r_outer);
        let yb = t.velocity.hi.min(r_outer);
        if ya > yb {
            return None;
        }
        let z_lo = |y: f64| -(r_outer * r_outer - y * y).max(0.0).sqrt();
        let z_hi = |y: f64| -(r_inner * r_inner - y * y).max(0.0).sqrt();
        let mut vertices = vec![
            [ya, z_lo(ya)],
            [ya, z_hi(ya)],
            [yb, z_lo(yb)],
            [yb, z_hi(yb)],
        ];
        for s in [-r_inner, r_inner] {
            if ya < s && s < yb {
                vertices.push([s, 0.0]);
            }
        }
        let mut flat_pieces = Vec::new();
        if ya <= -r_inner {
            flat_pieces.push((ya, yb.min(-r_inner)));
        }
        if yb >= r_inner {
            flat_pieces.push((ya.max(r_inner), yb));
        }
        Some(TouchdownVelocitySet {
            ya,
            yb,
            r_inner,
            r_outer,
            vertices,
            flat_pieces,
        })
    }

    /// Whether `w` is a touchdown velocity of some domain point.
    pub fn contains(&self, w: [f64; 2]) -> bool {
        let r2 = w[0] * w[0] + w[1] * w[1];
        self.ya <= w[0]
            && w[0] <= self.yb
            && w[1] <= 0.0
            && self.r_inner * self.r_inner <= r2
            && r2 <= self.r_outer * self.r_outer
    }

    /// `max_{w ∈ V_td} n·w`: a linear function is extremal at a corner or where the
    /// convex outer arc is tangent to its level line, `w = r_u n̂`. (The inner arc
    /// bounds the set from the concave side and the straight pieces end at corners.)
    pub fn max_linear(&self, n: [f64; 2]) -> f64 {
        let mut best = f64::NEG_INFINITY;
        for w in &self.vertices {
            best = best.max(n[0] * w[0] + n[1] * w[1]);
        }
        let norm = (n[0] * n[0] + n[1] * n[1]).sqrt();
        if norm > 0.0 {
            let w = [self.r_outer * n[0] / norm, self.r_outer * n[1] / norm];
            if w[1] <= 0.0 && self.ya <= w[0] && w[0] <= self.yb {
                best = best.max(self.r_outer * norm);
            }
        }
        best
    }

    /// Smallest and largest `|w|` over the set.
    pub fn speed_range(&self) -> (f64, f64) {
        let lo = if self.ya < self.r_inner && self.yb > -self.r_inner {
            self.r_inner
        } else {
            self.ya.abs().min(self.yb.abs())
        };
        (lo.max(self.r_inner), self.r_outer)
    }
}
