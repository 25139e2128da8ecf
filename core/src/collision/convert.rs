//! The one place where our plain `(y, z)` pairs (metres, world frame) become
//! parry's math types and back.
//!
//! parry2d-f64 0.31 uses glam-based types (via `glamx`): `math::Vector` is a
//! `DVec2` (also used for points; there is no separate point type) and
//! `math::Pose` a `DPose2` (rotation + translation). The world's `y` maps to
//! parry's `x` and the world's `z` to parry's `y`.

use parry2d_f64::math::{Pose, Vector};

/// The vector (or point) `(y, z)`.
pub(super) fn vector((y, z): (f64, f64)) -> Vector {
    Vector::new(y, z)
}

/// A pure translation to `(y, z)`.
pub(super) fn pose((y, z): (f64, f64)) -> Pose {
    Pose::translation(y, z)
}

/// The identity pose (the world frame).
pub(super) fn world() -> Pose {
    Pose::IDENTITY
}

/// The zero vector (a shape at rest).
pub(super) fn zero() -> Vector {
    Vector::ZERO
}
