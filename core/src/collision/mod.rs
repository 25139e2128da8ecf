//! Body–ground and leg–ground collision on parry2d-f64 (issue 4).
//!
//! The paper's regions treat the hopper as a point (Section V-A); here the body is
//! a **ball** of radius `r` (default [`DEFAULT_BODY_RADIUS`] = 0.1 m) and the leg a
//! **segment** from the body to the toe, checked against the real terrain.
//!
//! # Geometry
//!
//! [`TerrainGeometry`] turns each [`Region`] `[from, to]` at `height` into a solid
//! parry [`Cuboid`] `[from, to] × [floor, height]`, with the floor
//! [`CollisionParams::floor_depth`] (default 5 m) below the lowest ground.
//! The union of the boxes is the ground: its top edges are the profile, its sides
//! are the risers between touching regions and the walls of the holes between
//! separated ones. Regions that touch within [`TOUCH_TOLERANCE`] are closed up so
//! no sliver of a gap opens between them. Being solid, a ball or a leg wholly
//! inside the ground counts as colliding too.
//!
//! The broad phase is the boxes' `y` extents, sorted and disjoint (as the regions
//! are): a query finds the boxes its own `y` range overlaps by binary search, then
//! skips any whose top lies below it, so only nearby ground reaches parry's narrow
//! phase (GJK). Cost `O(log n + k)` for `k` boxes passed over.
//!
//! # Flight
//!
//! [`TerrainGeometry::ball_arc_collides`] checks a ball flying a [`BallisticArc`].
//! The arc is split into chords of equal duration; the ball is shape-cast along each
//! chord with its radius **inflated by that chord's sagitta**. A chord of duration
//! `Δt` deviates from the arc, at equal times, by `½ |a| (t − ta)(tb − t) ≤ |a| Δt²/8`
//! with `a = (ay, −g)`, so the inflated ball moving along the chord contains the true
//! ball at every instant: the check never misses a contact. A chord whose inflated
//! cast hits is refined (bisected, from the inflated cast's time of impact on, which
//! the true ball cannot precede) down to [`CollisionParams::refine_levels`] levels, so
//! a false alarm from the inflation survives only when the arc passes within
//! `sagitta / 4^levels` of the ground, and the reported time is that of the finest
//! chord's cast: never after the true first contact, and close before it.
//!
//! # Bad input
//!
//! Queries do not fail: a non-finite coordinate, time or radius, or a negative
//! radius, is reported as a collision (the conservative answer, so a planner never
//! accepts it). Invalid parameters are refused by [`TerrainGeometry::new`] with a
//! [`CollisionError`].
//!
//! All quantities are in the world frame (`y` horizontal, `z` up), metres and
//! seconds, `f64`.

mod convert;

#[cfg(test)]
mod tests;

use std::ops::Range;

use parry2d_f64::math::Pose;
use parry2d_f64::query::{self, PointQuery, ShapeCastOptions};
use parry2d_f64::shape::{Ball, Cuboid, Segment};
use serde::Serialize;
use thiserror::Error;

use crate::flight::BallisticArc;
use crate::terrain::{Region, Terrain, TOUCH_TOLERANCE};

/// The default body radius, m.
pub const DEFAULT_BODY_RADIUS: f64 = 0.1;

/// Shorter segments or displacements than this (m) are treated as points.
const DEGENERATE_LENGTH: f64 = 1e-12;

/// Geometry and accuracy parameters of a [`TerrainGeometry`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CollisionParams {
    /// The body's radius, m (≥ 0); the radius callers pass for the body, and the one
    /// [`TerrainGeometry::body_arc_collides`] uses. Default 0.1 m.
    pub body_radius: f64,
    /// How far below the lowest ground the solid ground reaches, m (> 0). Default 5 m.
    pub floor_depth: f64,
    /// The chords' target sagitta as a fraction of the ball radius (> 0). Default 0.25.
    pub sagitta_fraction: f64,
    /// The most chords an arc is split into before refinement (≥ 1); a long arc gets
    /// larger (still conservative) sagittas. Default 64.
    pub max_chords: usize,
    /// How many times a chord whose inflated cast hits is bisected to confirm the hit
    /// and locate it; each level divides the inflation by at least 4. Default 6.
    pub refine_levels: u32,
    /// Length at the toe end of a leg that is not checked, m (≥ 0): the toe touches
    /// the ground by design. Default 0.01 m.
    pub toe_tolerance: f64,
}

impl Default for CollisionParams {
    fn default() -> Self {
        CollisionParams {
            body_radius: DEFAULT_BODY_RADIUS,
            floor_depth: 5.0,
            sagitta_fraction: 0.25,
            max_chords: 64,
            refine_levels: 6,
            toe_tolerance: 0.01,
        }
    }
}

impl CollisionParams {
    /// The same parameters with another body radius, m.
    pub fn with_body_radius(self, body_radius: f64) -> Self {
        CollisionParams {
            body_radius,
            ..self
        }
    }

    /// Checks every field; the first invalid one is reported.
    pub fn validate(&self) -> Result<(), CollisionError> {
        let checks: [(&'static str, f64, bool, &'static str); 5] = [
            (
                "body_radius",
                self.body_radius,
                self.body_radius >= 0.0,
                "finite and ≥ 0",
            ),
            (
                "floor_depth",
                self.floor_depth,
                self.floor_depth > 0.0,
                "finite and > 0",
            ),
            (
                "sagitta_fraction",
                self.sagitta_fraction,
                self.sagitta_fraction > 0.0,
                "finite and > 0",
            ),
            (
                "max_chords",
                self.max_chords as f64,
                self.max_chords >= 1,
                "at least 1",
            ),
            (
                "toe_tolerance",
                self.toe_tolerance,
                self.toe_tolerance >= 0.0,
                "finite and ≥ 0",
            ),
        ];
        for (name, value, ok, requirement) in checks {
            if !(ok && value.is_finite()) {
                return Err(CollisionError::InvalidParam {
                    name,
                    value,
                    requirement,
                });
            }
        }
        Ok(())
    }
}

/// Why a [`TerrainGeometry`] could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum CollisionError {
    /// A [`CollisionParams`] field is out of range.
    #[error("collision parameter `{name}` must be {requirement}, got {value}")]
    InvalidParam {
        /// The field.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        requirement: &'static str,
    },
}

/// Where a flying ball first touches the ground.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CollisionHit {
    /// Time on the arc's clock, s: at or (by at most a finest chord's worth) before
    /// the true first contact.
    pub t: f64,
    /// The ball centre's horizontal position on the arc at `t`, m.
    pub y: f64,
    /// The ball centre's height on the arc at `t`, m.
    pub z: f64,
}

impl CollisionHit {
    fn on(arc: &BallisticArc, t: f64) -> Self {
        let (y, z) = arc.at(t);
        CollisionHit { t, y, z }
    }
}

/// One region's solid: `[from, to] × [floor, top]`.
#[derive(Debug, Clone, Copy)]
struct GroundBox {
    from: f64,
    to: f64,
    top: f64,
    shape: Cuboid,
    pose: Pose,
}

/// The terrain as parry geometry, with a broad phase along `y`; see the
/// [module docs](self).
#[derive(Debug, Clone)]
pub struct TerrainGeometry {
    boxes: Vec<GroundBox>,
    floor: f64,
    params: CollisionParams,
}

impl TerrainGeometry {
    /// Builds the geometry of `terrain`: one solid box per region, down to
    /// `params.floor_depth` below the lowest ground.
    pub fn new(terrain: &Terrain, params: CollisionParams) -> Result<Self, CollisionError> {
        params.validate()?;
        let regions = terrain.regions();
        let lowest = regions
            .iter()
            .map(|r| r.height)
            .fold(f64::INFINITY, f64::min);
        let floor = lowest - params.floor_depth;
        let boxes = regions
            .iter()
            .enumerate()
            .map(|(i, r)| {
                // Close a sub-tolerance gap to the next region: they touch.
                let to = match regions.get(i + 1) {
                    Some(next) if next.from - r.to <= TOUCH_TOLERANCE => next.from,
                    _ => r.to,
                };
                ground_box(
                    &Region {
                        from: r.from,
                        to,
                        height: r.height,
                    },
                    floor,
                )
            })
            .collect();
        Ok(TerrainGeometry {
            boxes,
            floor,
            params,
        })
    }

    /// The parameters it was built with.
    pub fn params(&self) -> &CollisionParams {
        &self.params
    }

    /// The bottom of the solid ground, m.
    pub fn floor(&self) -> f64 {
        self.floor
    }

    /// Whether a ball of `radius` (m) centred at `center` touches or overlaps the ground.
    pub fn ball_intersects(&self, center: (f64, f64), radius: f64) -> bool {
        if !(finite2(center) && radius.is_finite() && radius >= 0.0) {
            return true;
        }
        let (y, z) = center;
        let point = convert::vector(center);
        self.nearby(y - radius, y + radius, z - radius, z + radius)
            .any(|b| b.shape.distance_to_point(&b.pose, point, true) <= radius)
    }

    /// Whether the segment from `a` to `b` (m) touches or overlaps the ground.
    pub fn segment_intersects(&self, a: (f64, f64), b: (f64, f64)) -> bool {
        if !(finite2(a) && finite2(b)) {
            return true;
        }
        let length = (b.0 - a.0).hypot(b.1 - a.1);
        if length <= DEGENERATE_LENGTH {
            return self.ball_intersects(a, length);
        }
        let segment = Segment::new(convert::vector(a), convert::vector(b));
        let world = convert::world();
        self.nearby(a.0.min(b.0), a.0.max(b.0), a.1.min(b.1), a.1.max(b.1))
            .any(|g| {
                query::intersection_test(&world, &segment, &g.pose, &g.shape)
                    .map_or(true, |i| i.intersecting)
            })
    }

    /// Whether the leg, the segment from the body at `body` to the toe at `toe` (m),
    /// touches the ground anywhere but its last [`CollisionParams::toe_tolerance`]
    /// at the toe (which rests on the ground at touchdown and liftoff).
    pub fn leg_collides(&self, body: (f64, f64), toe: (f64, f64)) -> bool {
        if !(finite2(body) && finite2(toe)) {
            return true;
        }
        let length = (toe.0 - body.0).hypot(toe.1 - body.1);
        let keep = length - self.params.toe_tolerance;
        if keep <= 0.0 {
            return false;
        }
        let s = keep / length;
        let end = (body.0 + s * (toe.0 - body.0), body.1 + s * (toe.1 - body.1));
        self.segment_intersects(body, end)
    }

    /// The first contact of a ball of `radius` (m) moving in a straight line from `a`
    /// to `b` (m), as the fraction of the way in `[0, 1]` (0 when it already touches
    /// at `a`), or `None` if it stays clear. Exact up to parry's GJK tolerance.
    pub fn ball_cast(&self, a: (f64, f64), b: (f64, f64), radius: f64) -> Option<f64> {
        if !(finite2(a) && finite2(b) && radius.is_finite() && radius >= 0.0) {
            return Some(0.0);
        }
        self.sweep(a, b, radius)
    }

    /// The first contact of a ball of `radius` (m) whose centre flies `arc` during
    /// `[t0, t1]` (s), or `None` if it stays clear; `None` for an empty interval
    /// (`t1 < t0`). Conservative (see the [module docs](self)): a real contact is
    /// never missed, and a clear flight is reported as colliding only when it passes
    /// within a refined chord's sagitta of the ground.
    pub fn ball_arc_collides(
        &self,
        arc: &BallisticArc,
        t0: f64,
        t1: f64,
        radius: f64,
    ) -> Option<CollisionHit> {
        let inputs = [
            arc.y0, arc.z0, arc.vy, arc.vz, arc.ay, arc.g, t0, t1, radius,
        ];
        if !(inputs.iter().all(|v| v.is_finite()) && radius >= 0.0) {
            return Some(CollisionHit::on(arc, t0));
        }
        if t1 < t0 {
            return None;
        }
        let accel = arc.ay.hypot(arc.g);
        let n = self.chord_count(t1 - t0, accel, radius);
        if self.arc_is_far(arc, t0, t1, radius, accel, n) {
            return None;
        }
        self.sweep_chords(arc, t0, t1, radius, accel, n)
    }

    /// Whether no ground box lies near the whole arc, its ball inflated by the
    /// sagitta of `n` equal chords. Every chord's sweep (and every refinement of
    /// it) reads the boxes near a piece of the arc with at most that inflation, so
    /// then none can hit and the chords need not be swept.
    fn arc_is_far(
        &self,
        arc: &BallisticArc,
        t0: f64,
        t1: f64,
        radius: f64,
        accel: f64,
        n: usize,
    ) -> bool {
        let dt = (t1 - t0) / n as f64;
        let pad = radius + accel * dt * dt / 8.0 + DEGENERATE_LENGTH + 1e-9;
        let (y_lo, y_hi, z_lo, z_hi) = arc_bounds(arc, t0, t1);
        self.nearby(y_lo - pad, y_hi + pad, z_lo - pad, z_hi + pad)
            .next()
            .is_none()
    }

    /// The first hit of a ball along `n` equal chords of `arc` over `[t0, t1]`.
    fn sweep_chords(
        &self,
        arc: &BallisticArc,
        t0: f64,
        t1: f64,
        radius: f64,
        accel: f64,
        n: usize,
    ) -> Option<CollisionHit> {
        let dt = (t1 - t0) / n as f64;
        (0..n).find_map(|k| {
            let ta = t0 + k as f64 * dt;
            let tb = if k + 1 == n {
                t1
            } else {
                t0 + (k + 1) as f64 * dt
            };
            self.refine(arc, ta, tb, radius, accel, 0)
        })
    }

    /// [`Self::ball_arc_collides`] with the body radius of the parameters.
    pub fn body_arc_collides(&self, arc: &BallisticArc, t0: f64, t1: f64) -> Option<CollisionHit> {
        self.ball_arc_collides(arc, t0, t1, self.params.body_radius)
    }

    /// How many equal chords make each one's sagitta at most the target.
    fn chord_count(&self, span: f64, accel: f64, radius: f64) -> usize {
        let max = self.params.max_chords;
        if accel == 0.0 || span == 0.0 {
            return 1;
        }
        let target = self.params.sagitta_fraction * radius;
        if target <= 0.0 {
            return max;
        }
        // A chord of duration Δt has sagitta |a| Δt² / 8.
        let n = span * (accel / (8.0 * target)).sqrt();
        if n.is_finite() {
            (n.ceil() as usize).clamp(1, max)
        } else {
            max
        }
    }

    /// The first hit on the chord `[ta, tb]` of `arc`, confirmed by bisection.
    fn refine(
        &self,
        arc: &BallisticArc,
        ta: f64,
        tb: f64,
        radius: f64,
        accel: f64,
        level: u32,
    ) -> Option<CollisionHit> {
        let dt = tb - ta;
        let sagitta = accel * dt * dt / 8.0;
        let fraction = self.sweep(arc.at(ta), arc.at(tb), radius + sagitta)?;
        // The inflated ball contains the true one, so nothing touches before this.
        let t_first = (ta + fraction * dt).min(tb);
        if sagitta == 0.0 || level >= self.params.refine_levels {
            return Some(CollisionHit::on(arc, t_first));
        }
        let tm = 0.5 * (t_first + tb);
        self.refine(arc, t_first, tm, radius, accel, level + 1)
            .or_else(|| self.refine(arc, tm, tb, radius, accel, level + 1))
    }

    /// Shape-casts a ball of `radius` from `a` to `b`: the first contact as a
    /// fraction of the way, over the nearby boxes.
    fn sweep(&self, a: (f64, f64), b: (f64, f64), radius: f64) -> Option<f64> {
        let delta = (b.0 - a.0, b.1 - a.1);
        let length = delta.0.hypot(delta.1);
        if length <= DEGENERATE_LENGTH {
            return self.ball_intersects(a, radius + length).then_some(0.0);
        }
        let ball = Ball::new(radius);
        let start = convert::pose(a);
        let velocity = convert::vector(delta);
        let mut best: Option<f64> = None;
        let nearby = self.nearby(
            a.0.min(b.0) - radius,
            a.0.max(b.0) + radius,
            a.1.min(b.1) - radius,
            a.1.max(b.1) + radius,
        );
        for g in nearby {
            let options = ShapeCastOptions {
                max_time_of_impact: best.unwrap_or(1.0),
                target_distance: 0.0,
                stop_at_penetration: true,
                compute_impact_geometry_on_penetration: false,
            };
            let toi = match query::cast_shapes(
                &start,
                velocity,
                &ball,
                &g.pose,
                convert::zero(),
                &g.shape,
                options,
            ) {
                Ok(Some(hit)) => hit.time_of_impact.clamp(0.0, 1.0),
                Ok(None) => continue,
                // Not expected for ball against box; count it as touching.
                Err(_) => 0.0,
            };
            best = Some(best.map_or(toi, |b| b.min(toi)));
            if toi == 0.0 {
                break;
            }
        }
        best
    }

    /// The boxes whose extent meets `[y_lo, y_hi] × [z_lo, z_hi]`, in order of `y`.
    fn nearby(
        &self,
        y_lo: f64,
        y_hi: f64,
        z_lo: f64,
        z_hi: f64,
    ) -> impl Iterator<Item = &GroundBox> + '_ {
        let below_floor = z_hi < self.floor;
        self.boxes[self.range(y_lo, y_hi)]
            .iter()
            .filter(move |b| !below_floor && z_lo <= b.top)
    }

    /// The indices of the boxes whose closed `y` extent meets `[y_lo, y_hi]`.
    fn range(&self, y_lo: f64, y_hi: f64) -> Range<usize> {
        if y_lo.is_nan() || y_hi.is_nan() {
            return 0..0;
        }
        // The boxes are disjoint and sorted, so both predicates partition them.
        let start = self.boxes.partition_point(|b| b.to < y_lo);
        let end = self.boxes.partition_point(|b| b.from <= y_hi);
        start..end.max(start)
    }
}

/// The extremes of `arc`'s position over `[t0, t1]`: at the ends, or where a
/// coordinate turns inside the interval.
fn arc_bounds(arc: &BallisticArc, t0: f64, t1: f64) -> (f64, f64, f64, f64) {
    let mut ts = [t0, t1, t0, t0];
    if arc.ay != 0.0 {
        ts[2] = (-arc.vy / arc.ay).clamp(t0, t1);
    }
    if arc.g != 0.0 {
        ts[3] = (arc.vz / arc.g).clamp(t0, t1);
    }
    ts.iter().fold(
        (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ),
        |(a, b, c, d), &t| {
            let (y, z) = arc.at(t);
            (a.min(y), b.max(y), c.min(z), d.max(z))
        },
    )
}

fn ground_box(r: &Region, floor: f64) -> GroundBox {
    let half = (0.5 * (r.to - r.from), 0.5 * (r.height - floor));
    let center = (0.5 * (r.from + r.to), 0.5 * (r.height + floor));
    GroundBox {
        from: r.from,
        to: r.to,
        top: r.height,
        shape: Cuboid::new(convert::vector(half)),
        pose: convert::pose(center),
    }
}

fn finite2((y, z): (f64, f64)) -> bool {
    y.is_finite() && z.is_finite()
}
