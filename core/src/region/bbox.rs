//! Axis-aligned boxes in apex coordinates `[y, z, ẏ]`.

use crate::model::Apex;
use crate::template::Interval;
use serde::{Deserialize, Serialize};

/// An axis-aligned box in apex coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Box3 {
    /// Horizontal position range, m.
    pub y: Interval,
    /// World height range, m.
    pub z: Interval,
    /// Horizontal speed range, m/s.
    pub ydot: Interval,
}

impl Box3 {
    /// The cube of half-width `r` around apex `z` (max-norm ball).
    pub fn around(z: Apex, r: f64) -> Box3 {
        Box3 {
            y: Interval::new(z.y - r, z.y + r),
            z: Interval::new(z.z - r, z.z + r),
            ydot: Interval::new(z.ydot - r, z.ydot + r),
        }
    }

    /// Whether the box contains the apex.
    pub fn contains(&self, a: Apex) -> bool {
        self.y.contains(a.y) && self.z.contains(a.z) && self.ydot.contains(a.ydot)
    }

    /// Whether the two boxes share a point.
    pub fn intersects(&self, o: &Box3) -> bool {
        let ov = |a: Interval, b: Interval| a.lo <= b.hi && b.lo <= a.hi;
        ov(self.y, o.y) && ov(self.z, o.z) && ov(self.ydot, o.ydot)
    }

    /// The box shifted by `dy` in `y` and `dz` in `z`.
    pub fn translated(&self, dy: f64, dz: f64) -> Box3 {
        Box3 {
            y: Interval::new(self.y.lo + dy, self.y.hi + dy),
            z: Interval::new(self.z.lo + dz, self.z.hi + dz),
            ydot: self.ydot,
        }
    }
}
