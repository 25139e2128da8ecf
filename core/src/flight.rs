//! Ballistic flight (17) over real terrain: where the contact point of a flying
//! hopper first meets the ground under it.
//!
//! The contact point is the BHop body's virtual foot `ρ0` below it, or a SLIP toe at
//! its touchdown angle: a fixed offset from the body, so it flies the same parabola.
//! A touchdown is the contact point descending onto the ground under it. Over
//! piecewise-constant terrain it can instead enter higher ground from the side: the
//! leg strikes a riser (a collision), or, coming out of a hole, its far wall (a fall
//! into the hole). Because `z(t)` is concave, the lowest point over any interval of
//! time is at one of its ends, so every check here is exact. A constant horizontal
//! acceleration (wind) is allowed: `y(t)` is then monotone on at most two pieces,
//! each walked region by region. Cost `O(log n + k)` for `k` regions passed over.

use crate::model::{Apex, Params};
use crate::terrain::Terrain;
use serde::Serialize;

/// A ballistic arc `y(t) = y0 + vy t + ½ ay t²`, `z(t) = z0 + vz t − ½ g t²`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallisticArc {
    /// Position at `t = 0`, m.
    pub y0: f64,
    /// Height at `t = 0`, m.
    pub z0: f64,
    /// Horizontal velocity at `t = 0`, m/s.
    pub vy: f64,
    /// Vertical velocity at `t = 0`, m/s.
    pub vz: f64,
    /// Constant horizontal acceleration (wind), m/s²; 0 for still air.
    pub ay: f64,
    /// Gravity, m/s².
    pub g: f64,
}

impl BallisticArc {
    /// An arc in still air.
    pub fn new(y0: f64, z0: f64, vy: f64, vz: f64, g: f64) -> Self {
        BallisticArc {
            y0,
            z0,
            vy,
            vz,
            ay: 0.0,
            g,
        }
    }

    /// The BHop's virtual foot, `ρ0` below the body, falling in still air from the
    /// apex `z`: the fall the domain test (41) and the collision-aware planner read.
    pub fn foot_fall(p: &Params, z: Apex) -> Self {
        BallisticArc::new(z.y, z.z, z.ydot, 0.0, p.g).shifted(0.0, -p.rho0)
    }

    /// The same motion, of a point offset by `(dy, dz)` from this one.
    pub fn shifted(&self, dy: f64, dz: f64) -> Self {
        BallisticArc {
            y0: self.y0 + dy,
            z0: self.z0 + dz,
            ..*self
        }
    }

    /// Position at time `t`.
    pub fn at(&self, t: f64) -> (f64, f64) {
        (
            self.y0 + self.vy * t + 0.5 * self.ay * t * t,
            self.z0 + self.vz * t - 0.5 * self.g * t * t,
        )
    }

    /// Velocity at time `t`.
    pub fn velocity(&self, t: f64) -> (f64, f64) {
        (self.vy + self.ay * t, self.vz - self.g * t)
    }

    /// The later time at which the arc is at height `z` (its descending crossing),
    /// if it ever reaches it.
    pub fn descending_time_at(&self, z: f64) -> Option<f64> {
        let disc = self.vz * self.vz + 2.0 * self.g * (self.z0 - z);
        (disc >= 0.0).then(|| (self.vz + disc.sqrt()) / self.g)
    }

    /// The time in `[ta, tb]` (where `y(t)` is monotone) at which `y(t) = y`.
    fn time_at_y(&self, y: f64, ta: f64, tb: f64) -> f64 {
        if self.ay == 0.0 {
            return (y - self.y0) / self.vy;
        }
        // ½ ay t² + vy t + (y0 − y) = 0, in the numerically stable form.
        let (a, b, c) = (0.5 * self.ay, self.vy, self.y0 - y);
        let disc = b * b - 4.0 * a * c;
        if disc < -1e-12 * (b * b + (4.0 * a * c).abs()) {
            return f64::INFINITY; // the arc turns back before reaching y
        }
        let disc = disc.max(0.0).sqrt();
        let q = -0.5 * (b + b.signum() * disc);
        let roots = [q / a, if q != 0.0 { c / q } else { f64::NAN }];
        let mid = 0.5 * (ta + tb.min(ta + 1e6));
        roots
            .into_iter()
            .filter(|t| t.is_finite())
            .min_by(|x, y| {
                let d = |t: f64| {
                    if t < ta {
                        ta - t
                    } else if t > tb {
                        t - tb
                    } else {
                        0.0
                    }
                };
                d(*x)
                    .total_cmp(&d(*y))
                    .then((x - mid).abs().total_cmp(&(y - mid).abs()))
            })
            .unwrap_or(f64::INFINITY)
    }
}

/// How a flight ends.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Contact {
    /// The contact point reached the ground from above: a touchdown.
    Touchdown {
        /// Time since the arc's origin, s.
        t: f64,
        /// Contact point position, m.
        y: f64,
        /// Ground height there, m.
        height: f64,
    },
    /// The contact point struck a riser: it entered ground from the side, below its top.
    Collision {
        /// Time, s.
        t: f64,
        /// Contact point position, m.
        y: f64,
        /// Contact point height, m.
        z: f64,
    },
    /// The hopper fell into a hole: it struck a hole's wall from inside, or left the terrain.
    Hole {
        /// Time, s.
        t: f64,
        /// Contact point position, m.
        y: f64,
        /// Contact point height, m.
        z: f64,
    },
}

impl Contact {
    /// When the contact happens, s.
    pub fn time(&self) -> f64 {
        match *self {
            Contact::Touchdown { t, .. }
            | Contact::Collision { t, .. }
            | Contact::Hole { t, .. } => t,
        }
    }
}

/// Tolerance on heights, m: touching the ground to within this is not a crossing.
pub const HEIGHT_TOL: f64 = 1e-9;

/// The first contact of the contact point flying `arc` with the terrain after `t0`.
///
/// `t0` is where the flight starts: a liftoff, where the contact point sits on the
/// ground (which does not count as a contact), or an apex.
pub fn first_contact(terrain: &Terrain, arc: &BallisticArc, t0: f64) -> Contact {
    let mut walk = Walk {
        terrain,
        arc,
        t0,
        t_last: t0,
    };
    // Monotone pieces of y(t): a reversal at t* = −vy/ay splits the flight in two.
    let t_rev = if arc.ay != 0.0 {
        -arc.vy / arc.ay
    } else {
        f64::NAN
    };
    if t_rev > t0 {
        if let Some(c) = walk.piece(t0, t_rev) {
            return c;
        }
        if let Some(c) = walk.piece(t_rev, f64::INFINITY) {
            return c;
        }
    } else if let Some(c) = walk.piece(t0, f64::INFINITY) {
        return c;
    }
    walk.fall_off()
}

struct Walk<'a> {
    terrain: &'a Terrain,
    arc: &'a BallisticArc,
    t0: f64,
    t_last: f64,
}

impl Walk<'_> {
    /// Nothing ahead to land on: report where the point drops a metre below its
    /// height at the last region left (an arbitrary, finite place to say it fell).
    fn fall_off(&self) -> Contact {
        let (_, z_from) = self.arc.at(self.t_last);
        let t = self
            .arc
            .descending_time_at(z_from - 1.0)
            .unwrap_or(self.t_last)
            .max(self.t_last);
        let (y, z) = self.arc.at(t);
        Contact::Hole { t, y, z }
    }

    /// Walks the regions passed over during `[ta, tb]`, on which `y(t)` is monotone.
    fn piece(&mut self, ta: f64, tb: f64) -> Option<Contact> {
        let arc = self.arc;
        let (y_start, _) = arc.at(ta);
        let (vy_mid, _) = arc.velocity(if tb.is_finite() {
            0.5 * (ta + tb)
        } else {
            ta + 1.0
        });
        let regions = self.terrain.regions();
        if vy_mid == 0.0 {
            // Vertical flight: only the ground directly below matters.
            return match self.terrain.height_at(y_start) {
                Some(h) => touchdown_in(arc, h, self.t0.max(ta), tb),
                None => None,
            };
        }
        let forward = vy_mid > 0.0;
        let first = if forward {
            regions.partition_point(|r| r.to <= y_start)
        } else {
            regions.partition_point(|r| r.from < y_start) as isize as usize
        };
        let mut k = first as isize - isize::from(!forward);
        self.t_last = self.t_last.max(ta);
        while k >= 0 && (k as usize) < regions.len() {
            let r = regions[k as usize];
            let (ya, yb) = if forward {
                (r.from, r.to)
            } else {
                (r.to, r.from)
            };
            let t_in = if (forward && ya <= y_start) || (!forward && ya >= y_start) {
                ta
            } else {
                arc.time_at_y(ya, ta, tb)
            };
            if t_in > tb {
                return None; // the rest lies beyond this piece
            }
            let t_out = arc.time_at_y(yb, ta, tb).min(tb);
            let t_in = t_in.max(self.t0);
            if t_out >= t_in {
                // Entering sideways below the top: a wall.
                if t_in > self.t0 && t_in > ta {
                    let (y, z) = arc.at(t_in);
                    if z < r.height - HEIGHT_TOL {
                        let gap_before = t_in > self.t_last
                            && self
                                .terrain
                                .height_at(arc.at(0.5 * (t_in + self.t_last)).0)
                                .is_none();
                        return Some(if gap_before {
                            Contact::Hole { t: t_in, y, z }
                        } else {
                            Contact::Collision { t: t_in, y, z }
                        });
                    }
                }
                if let Some(c) = touchdown_in(arc, r.height, t_in, t_out) {
                    return Some(c);
                }
                self.t_last = t_out;
            }
            k += if forward { 1 } else { -1 };
        }
        None
    }
}

/// The smallest vertical clearance of the contact point over the ground edges it
/// passes during `(t0, t1)`, in still air: at every region boundary crossed where
/// the height changes or a hole begins, its height above the higher side (a hole
/// side counts as infinitely low). `+∞` when it crosses no such edge; negative when the arc strikes an edge. Used as a safety
/// margin: a perturbed flight needs this much room not to clip a riser.
pub fn edge_clearance(terrain: &Terrain, arc: &BallisticArc, t0: f64, t1: f64) -> f64 {
    debug_assert!(arc.ay == 0.0, "edge clearance is for still-air arcs");
    if arc.vy == 0.0 {
        return f64::INFINITY;
    }
    let (ya, _) = arc.at(t0);
    let (yb, _) = arc.at(t1);
    let (lo, hi) = (ya.min(yb), ya.max(yb));
    // A level boundary (touching ground of one height) is no edge: the flight's
    // clearance over it is its height over flat ground, which the touchdown sets.
    ground_edges(terrain.regions_overlapping(lo, hi))
        .filter(|e| !e.level && lo < e.y && e.y < hi)
        .map(|e| arc.at((e.y - arc.y0) / arc.vy).1 - e.height)
        .fold(f64::INFINITY, f64::min)
}

/// A region boundary: where the ground's height changes, or a hole begins.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundEdge {
    /// Position, m.
    pub y: f64,
    /// The higher side's height (a hole side counts as infinitely low), m.
    pub height: f64,
    /// Whether both sides are ground of one height: a boundary, but no edge.
    pub level: bool,
}

/// Each boundary of `regions` (sorted, as [`Terrain::regions_overlapping`] gives
/// them) once: a region's start, with the previous region's height if they touch,
/// and its end if nothing touches it on the right.
pub fn ground_edges(regions: &[crate::terrain::Region]) -> impl Iterator<Item = GroundEdge> + '_ {
    regions.iter().enumerate().flat_map(move |(k, r)| {
        let prev = k
            .checked_sub(1)
            .map(|i| regions[i])
            .filter(|p| (p.to - r.from).abs() < 1e-9);
        let start = GroundEdge {
            y: r.from,
            height: prev.map_or(r.height, |p| p.height.max(r.height)),
            level: prev.is_some_and(|p| (p.height - r.height).abs() < 1e-9),
        };
        let touches_next = regions
            .get(k + 1)
            .is_some_and(|n| (n.from - r.to).abs() < 1e-9);
        let end = (!touches_next).then_some(GroundEdge {
            y: r.to,
            height: r.height,
            level: false,
        });
        std::iter::once(start).chain(end)
    })
}

/// A descending crossing of height `h` within `(t_a, t_b]`.
fn touchdown_in(arc: &BallisticArc, h: f64, t_a: f64, t_b: f64) -> Option<Contact> {
    let t = arc.descending_time_at(h)?;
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
    use crate::terrain::Terrain;

    fn steps() -> Terrain {
        Terrain::builder()
            .flat(0.0..1.0, 0.0)
            .flat(1.0..2.0, 0.5)
            .flat(2.5..4.0, 0.0)
            .build()
            .unwrap()
    }

    /// The virtual foot, 1 m below a body at (y0, z0).
    fn arc(y0: f64, z0: f64, vy: f64, vz: f64) -> BallisticArc {
        BallisticArc::new(y0, z0 - 1.0, vy, vz, 9.81)
    }

    #[test]
    fn wind_that_reverses_the_flight_walks_back() {
        // Slow forward, strong headwind, a long fall: y turns back at t = 0.5 s and
        // the foot lands behind the start, on the same region, after 1.01 s.
        let a = BallisticArc {
            ay: -1.0,
            ..arc(0.5, 6.0, 0.5, 0.0)
        };
        match first_contact(&steps(), &a, 0.0) {
            Contact::Touchdown { t, y, height } => {
                assert_eq!(height, 0.0);
                assert!((t - (2.0 * 5.0 / 9.81_f64).sqrt()).abs() < 1e-12);
                assert!((y - a.at(t).0).abs() < 1e-12 && y < 0.5);
            }
            c => panic!("{c:?}"),
        }
        // A tailwind carries a flight onto the step it would otherwise miss.
        let still = first_contact(&steps(), &arc(0.5, 1.6, 0.6, 0.0), 0.0);
        let windy = first_contact(
            &steps(),
            &BallisticArc {
                ay: 8.0,
                ..arc(0.5, 1.6, 0.6, 0.0)
            },
            0.0,
        );
        assert!(
            matches!(still, Contact::Touchdown { height, .. } if height == 0.0),
            "{still:?}"
        );
        assert!(
            !matches!(windy, Contact::Touchdown { height, .. } if height == 0.0),
            "{windy:?}"
        );
    }

    #[test]
    fn edge_clearance_is_the_height_over_the_highest_edge_crossed() {
        // From y = 0.5 at foot height 1.0, level and fast: crosses the step up at
        // y = 1 (height 0.5) and the step's far edge at y = 2 (into the gap).
        let a = arc(0.5, 2.0, 5.0, 0.0);
        let t_end = 0.3; // y = 2.0 exactly: the far edge is not inside (0, t_end)
        let c = edge_clearance(&steps(), &a, 0.0, t_end);
        let z_at_1 = a.at(0.1).1;
        assert!((c - (z_at_1 - 0.5)).abs() < 1e-12, "{c}");
        let c2 = edge_clearance(&steps(), &a, 0.0, 0.35);
        assert!(c2 <= c && (c2 - c.min(a.at(0.3).1 - 0.5)).abs() < 1e-12);
        // No edge crossed.
        assert_eq!(edge_clearance(&steps(), &a, 0.0, 0.05), f64::INFINITY);
        // A seam between touching regions of one height (within 1e-9 m) is no edge.
        let seam = Terrain::builder()
            .flat(0.0..1.0, 0.0)
            .flat(1.0..2.0, 1e-10)
            .build()
            .unwrap();
        assert_eq!(seam.regions().len(), 2);
        assert_eq!(edge_clearance(&seam, &a, 0.0, 0.25), f64::INFINITY);
    }

    #[test]
    fn lands_where_the_parabola_meets_the_virtual_ground() {
        let a = arc(0.2, 1.3, 0.5, 0.0);
        match first_contact(&steps(), &a, 0.0) {
            Contact::Touchdown { t, y, height } => {
                assert_eq!(height, 0.0);
                let (_, z) = a.at(t);
                assert!(z.abs() < 1e-12);
                assert!((y - (0.2 + 0.5 * (0.6_f64 / 9.81).sqrt())).abs() < 1e-12);
            }
            c => panic!("expected touchdown, got {c:?}"),
        }
    }

    #[test]
    fn low_arc_into_a_riser_collides() {
        // Starts at y = 0.9, height 1.1, moving right into the 0.5 m step at y = 1.
        let c = first_contact(&steps(), &arc(0.9, 1.1, 2.0, 0.0), 0.0);
        assert!(
            matches!(c, Contact::Collision { y, .. } if (y - 1.0).abs() < 1e-12),
            "{c:?}"
        );
    }

    #[test]
    fn high_arc_lands_on_the_step() {
        let c = first_contact(&steps(), &arc(0.9, 2.0, 1.0, 0.0), 0.0);
        assert!(
            matches!(c, Contact::Touchdown { height, .. } if height == 0.5),
            "{c:?}"
        );
    }

    #[test]
    fn falling_into_the_gap_is_a_hole() {
        // From the step, slowly over the gap [2, 2.5]: drops below the far side's virtual ground.
        let c = first_contact(&steps(), &arc(1.9, 1.6, 1.0, 0.0), 0.0);
        assert!(matches!(c, Contact::Hole { .. }), "{c:?}");
        // Off the end of the terrain.
        let c = first_contact(&steps(), &arc(3.9, 1.5, 3.0, 0.0), 0.0);
        assert!(matches!(c, Contact::Hole { .. }), "{c:?}");
    }

    #[test]
    fn liftoff_point_is_not_a_contact() {
        // Lift off from the virtual ground and come back down on the same region.
        let c = first_contact(&steps(), &arc(0.1, 1.0, 0.3, 2.0), 0.0);
        match c {
            Contact::Touchdown { t, .. } => assert!((t - 2.0 * 2.0 / 9.81).abs() < 1e-12),
            c => panic!("{c:?}"),
        }
    }

    #[test]
    fn backward_flight_walks_regions_leftwards() {
        let c = first_contact(&steps(), &arc(2.7, 1.2, -2.0, 0.0), 0.0);
        // Crosses the gap leftwards and hits the step's wall at y = 2 from the hole.
        assert!(
            matches!(c, Contact::Hole { y, .. } if (y - 2.0).abs() < 1e-12),
            "{c:?}"
        );
    }
}
