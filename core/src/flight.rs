//! Ballistic flight (17) over real terrain: where an arc first meets the virtual
//! ground `h + ρ0` of the ground under it.
//!
//! The BHop model touches down when the body reaches the virtual ground of the
//! ground below it. Over piecewise-constant terrain an arc can instead enter a
//! higher region from the side, below that region's virtual ground: the leg strikes
//! the riser (a collision), or, coming out of a hole, its far wall (a fall into the
//! hole). Because `z(t)` is concave, the lowest point of an arc over any interval of
//! time is at one of its ends, so every check here is exact and costs `O(log n + k)`
//! for `k` regions passed over.

use crate::terrain::Terrain;
use serde::Serialize;

/// A ballistic arc `y(t) = y0 + vy t`, `z(t) = z0 + vz t − g t²/2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallisticArc {
    /// Position at `t = 0`, m.
    pub y0: f64,
    /// Height at `t = 0`, m.
    pub z0: f64,
    /// Horizontal velocity, m/s.
    pub vy: f64,
    /// Vertical velocity at `t = 0`, m/s.
    pub vz: f64,
    /// Gravity, m/s².
    pub g: f64,
}

impl BallisticArc {
    /// Position at time `t`.
    pub fn at(&self, t: f64) -> (f64, f64) {
        (
            self.y0 + self.vy * t,
            self.z0 + self.vz * t - 0.5 * self.g * t * t,
        )
    }

    /// The later time at which the arc is at height `z` (its descending crossing),
    /// if it ever reaches it.
    pub fn descending_time_at(&self, z: f64) -> Option<f64> {
        let disc = self.vz * self.vz + 2.0 * self.g * (self.z0 - z);
        (disc >= 0.0).then(|| (self.vz + disc.sqrt()) / self.g)
    }
}

/// How a flight ends.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Contact {
    /// The body reached the virtual ground from above: a touchdown.
    Touchdown {
        /// Time since the arc's origin, s.
        t: f64,
        /// Foot (and body) position, m.
        y: f64,
        /// Ground height there, m.
        height: f64,
    },
    /// The leg struck a riser: the body entered ground whose virtual ground is above it.
    Collision {
        /// Time, s.
        t: f64,
        /// Position, m.
        y: f64,
        /// Body height, m.
        z: f64,
    },
    /// The body fell into a hole: below the ground on both sides, or off the terrain.
    Hole {
        /// Time, s.
        t: f64,
        /// Position, m.
        y: f64,
        /// Body height, m.
        z: f64,
    },
}

/// Tolerance on heights, m: touching the virtual ground to within this is not a crossing.
pub const HEIGHT_TOL: f64 = 1e-9;

/// The first contact of `arc` with the terrain after time `t0`.
///
/// `t0` is where the flight starts (liftoff: the body sits exactly on its virtual
/// ground, which does not count as a contact; or an apex).
pub fn first_contact(terrain: &Terrain, rho0: f64, arc: &BallisticArc, t0: f64) -> Contact {
    let (y_start, _) = arc.at(t0);
    let regions = terrain.regions();
    let fall_off = |t_from: f64| {
        // Nothing ahead to land on: report where the body drops one leg length below
        // its height at `t_from` (an arbitrary but finite place to say it fell).
        let (_, z_from) = arc.at(t_from);
        let t = arc.descending_time_at(z_from - rho0).unwrap_or(t_from);
        let (y, z) = arc.at(t);
        Contact::Hole { t, y, z }
    };
    if arc.vy == 0.0 {
        return match terrain.height_at(y_start) {
            Some(h) => {
                touchdown_in(arc, rho0, h, t0, f64::INFINITY).unwrap_or_else(|| fall_off(t0))
            }
            None => fall_off(t0),
        };
    }
    // Walk the regions in the direction of travel, starting with the one under us.
    let forward = arc.vy > 0.0;
    let time_at = |y: f64| (y - arc.y0) / arc.vy;
    let mut prev_was_ground = terrain.height_at(y_start).is_some();
    let n = regions.len();
    let first = if forward {
        regions.partition_point(|r| r.to <= y_start)
    } else {
        regions.partition_point(|r| r.from < y_start)
    };
    let mut k = first as isize;
    if !forward {
        k -= 1;
    }
    let mut t_last = t0;
    while k >= 0 && (k as usize) < n {
        let r = regions[k as usize];
        let (ta, tb) = if forward {
            (time_at(r.from), time_at(r.to))
        } else {
            (time_at(r.to), time_at(r.from))
        };
        let ta = ta.max(t0);
        if tb >= ta {
            let vg = r.height + rho0;
            // Entering sideways below the virtual ground: a wall.
            let gap_before =
                (ta - t_last) > 0.0 && terrain.height_at(arc.at((ta + t_last) / 2.0).0).is_none();
            if ta > t0 {
                let (y, z) = arc.at(ta);
                if z < vg - HEIGHT_TOL {
                    return if gap_before || !prev_was_ground {
                        Contact::Hole { t: ta, y, z }
                    } else {
                        Contact::Collision { t: ta, y, z }
                    };
                }
            }
            if let Some(c) = touchdown_in(arc, rho0, r.height, ta, tb) {
                return c;
            }
            prev_was_ground = true;
            t_last = tb;
        }
        k += if forward { 1 } else { -1 };
    }
    fall_off(t_last)
}

/// A descending crossing of the virtual ground `h + ρ0` within `(t_a, t_b]`.
fn touchdown_in(arc: &BallisticArc, rho0: f64, h: f64, t_a: f64, t_b: f64) -> Option<Contact> {
    let t = arc.descending_time_at(h + rho0)?;
    // The crossing must be strictly after the start (a liftoff sits on it at t_a).
    let slack = 1e-12 * (1.0 + t.abs());
    if t > t_a + slack && t <= t_b + slack {
        let (y, _) = arc.at(t);
        Some(Contact::Touchdown { t, y, height: h })
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::{Region, Terrain};

    fn steps() -> Terrain {
        Terrain::new(vec![
            Region {
                from: 0.0,
                to: 1.0,
                height: 0.0,
            },
            Region {
                from: 1.0,
                to: 2.0,
                height: 0.5,
            },
            Region {
                from: 2.5,
                to: 4.0,
                height: 0.0,
            },
        ])
        .unwrap()
    }

    fn arc(y0: f64, z0: f64, vy: f64, vz: f64) -> BallisticArc {
        BallisticArc {
            y0,
            z0,
            vy,
            vz,
            g: 9.81,
        }
    }

    #[test]
    fn lands_where_the_parabola_meets_the_virtual_ground() {
        let a = arc(0.2, 1.3, 0.5, 0.0);
        match first_contact(&steps(), 1.0, &a, 0.0) {
            Contact::Touchdown { t, y, height } => {
                assert_eq!(height, 0.0);
                let (_, z) = a.at(t);
                assert!((z - 1.0).abs() < 1e-12);
                assert!((y - (0.2 + 0.5 * (0.6_f64 / 9.81).sqrt())).abs() < 1e-12);
            }
            c => panic!("expected touchdown, got {c:?}"),
        }
    }

    #[test]
    fn low_arc_into_a_riser_collides() {
        // Starts at y = 0.9, height 1.1, moving right into the 0.5 m step at y = 1.
        let c = first_contact(&steps(), 1.0, &arc(0.9, 1.1, 2.0, 0.0), 0.0);
        assert!(
            matches!(c, Contact::Collision { y, .. } if (y - 1.0).abs() < 1e-12),
            "{c:?}"
        );
    }

    #[test]
    fn high_arc_lands_on_the_step() {
        let c = first_contact(&steps(), 1.0, &arc(0.9, 2.0, 1.0, 0.0), 0.0);
        assert!(
            matches!(c, Contact::Touchdown { height, .. } if height == 0.5),
            "{c:?}"
        );
    }

    #[test]
    fn falling_into_the_gap_is_a_hole() {
        // From the step, slowly over the gap [2, 2.5]: drops below the far side's virtual ground.
        let c = first_contact(&steps(), 1.0, &arc(1.9, 1.6, 1.0, 0.0), 0.0);
        assert!(matches!(c, Contact::Hole { .. }), "{c:?}");
        // Off the end of the terrain.
        let c = first_contact(&steps(), 1.0, &arc(3.9, 1.5, 3.0, 0.0), 0.0);
        assert!(matches!(c, Contact::Hole { .. }), "{c:?}");
    }

    #[test]
    fn liftoff_point_is_not_a_contact() {
        // Lift off from the virtual ground and come back down on the same region.
        let c = first_contact(&steps(), 1.0, &arc(0.1, 1.0, 0.3, 2.0), 0.0);
        match c {
            Contact::Touchdown { t, .. } => assert!((t - 2.0 * 2.0 / 9.81).abs() < 1e-12),
            c => panic!("{c:?}"),
        }
    }

    #[test]
    fn backward_flight_walks_regions_leftwards() {
        let c = first_contact(&steps(), 1.0, &arc(2.7, 1.2, -2.0, 0.0), 0.0);
        // Crosses the gap leftwards and hits the step's wall at y = 2 from the hole.
        assert!(
            matches!(c, Contact::Hole { y, .. } if (y - 2.0).abs() < 1e-12),
            "{c:?}"
        );
    }
}
