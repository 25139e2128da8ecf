//! The safety measure (34) used by `pickbest` and to choose intermediate goals.

use serde::{Deserialize, Serialize};

/// Weights of (34); the paper's experiments use `w_e = 0.5`, `w_g = 1.0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SafetyWeights {
    /// Weight `w_e` of the cubed distance to the edge of the flat ground.
    pub edge: f64,
    /// Weight `w_g` of the goal's distance to the prepared domain's boundary.
    pub goal: f64,
}

impl Default for SafetyWeights {
    fn default() -> Self {
        SafetyWeights {
            edge: 0.5,
            goal: 1.0,
        }
    }
}

/// `h(Φ^p[Z_g]) = w_e d_e(p)³ + w_g d_g(Z_g, ∂D(Φ_n))` (34).
///
/// `edge_distance` is `d_e`, the distance of the policy's segment centre to the
/// nearer edge of the contiguous flat ground it lies on (m); `goal_margin` is
/// `d_g` (see [`crate::region::TemplateRegions::domain_margin`]).
pub fn safety(w: &SafetyWeights, edge_distance: f64, goal_margin: f64) -> f64 {
    w.edge * edge_distance.powi(3) + w.goal * goal_margin
}
