//! Situated (8) and instantiated (9)(31) stride policies, with stable identities.
//!
//! Identities are generational keys (index + generation, via `slotmap`): an online
//! planner inserts and retires policies in place, and an id that outlives its policy
//! never aliases a newer one. Ids are what cross module and process boundaries
//! ([`PolicyId::to_bits`]); graph node indices never do.

use crate::flight::{first_contact, BallisticArc, Contact};
use crate::model::{Apex, Params};
use crate::region::{Box3, TemplateRegions};
use crate::terrain::{Segment, Terrain};
use serde::Serialize;
use slotmap::{Key, KeyData};

slotmap::new_key_type! {
    /// Stable identity of a situated policy `Φ_i^{p_j}`.
    pub struct SituatedId;
    /// Stable identity of an instantiated policy `Φ_i^{p_j}[Z_g]`.
    pub struct PolicyId;
}

macro_rules! id_bits {
    ($t:ty) => {
        impl $t {
            /// The id as 64 bits (generation and index), stable for the id's lifetime.
            pub fn to_bits(self) -> u64 {
                self.data().as_ffi()
            }
            /// The id from [`Self::to_bits`].
            pub fn from_bits(bits: u64) -> Self {
                KeyData::from_ffi(bits).into()
            }
        }
    };
}
id_bits!(SituatedId);
id_bits!(PolicyId);

/// A template situated on a ground segment (8): its regions shifted to the segment.
///
/// Built only by [`SituatedPolicy::new`], so its boxes are always its template's
/// shifted to its segment; the fields are read through methods of the same names.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SituatedPolicy {
    /// Index of the template in the planner's template list.
    pub(crate) template: usize,
    /// The segment it is situated on.
    pub(crate) segment: Segment,
    /// World bounding box of the domain.
    pub(crate) domain_box: Box3,
    /// World bounding box of the feasible goal region.
    pub(crate) goal_box: Box3,
}

impl SituatedPolicy {
    /// Situates template `r` on `segment`.
    pub fn new(r: &TemplateRegions, segment: Segment) -> Self {
        SituatedPolicy {
            template: r.index,
            segment,
            domain_box: r.domain_box.translated(segment.center, segment.height),
            goal_box: r.goal_box.translated(segment.center, segment.height),
        }
    }

    /// Index of the template in the planner's template list.
    pub fn template(&self) -> usize {
        self.template
    }

    /// The segment it is situated on.
    pub fn segment(&self) -> Segment {
        self.segment
    }

    /// Takes the `d_e` (34) of `segment`, the same grid slot re-read from more
    /// ground: sensing beside a segment changes its edge distance without moving
    /// it, so the policy stays situated where it is. Returns `false`, and changes
    /// nothing, if `segment` is another slot (index, length or height differ).
    pub fn update_edge_distance(&mut self, segment: &Segment) -> bool {
        let s = &mut self.segment;
        let same = s.index == segment.index
            && s.half_length == segment.half_length
            && s.height == segment.height;
        if same {
            s.edge_distance = segment.edge_distance;
        }
        same
    }

    /// World bounding box of the domain.
    pub fn domain_box(&self) -> Box3 {
        self.domain_box
    }

    /// World bounding box of the feasible goal region.
    pub fn goal_box(&self) -> Box3 {
        self.goal_box
    }

    /// A world apex in the template's local frame.
    pub fn to_local(&self, z: Apex) -> Apex {
        Apex::new(z.y - self.segment.center, z.z - self.segment.height, z.ydot)
    }

    /// Analytic domain membership (41), world apex.
    pub fn domain_contains(&self, r: &TemplateRegions, z: Apex) -> bool {
        self.domain_box.contains(z) && r.domain_contains(self.to_local(z))
    }

    /// Domain membership on real terrain: analytic membership, and the fall from
    /// the apex really reaches this segment (it is not intercepted by other
    /// ground on the way down, [`first_contact`]).
    pub fn domain_contains_on(&self, r: &TemplateRegions, terrain: &Terrain, z: Apex) -> bool {
        self.domain_contains(r, z) && self.descent_is_clear(&r.params, terrain, z)
    }

    /// The controller's domain test: (41), and over `descent_ground` (the ground
    /// of collision-aware planning) also the fall reaching this segment first
    /// ([`Self::domain_contains_on`]).
    pub fn domain_holds(
        &self,
        r: &TemplateRegions,
        descent_ground: Option<&Terrain>,
        z: Apex,
    ) -> bool {
        match descent_ground {
            Some(t) => self.domain_contains_on(r, t, z),
            None => self.domain_contains(r, z),
        }
    }

    /// Whether the fall from apex `z` touches down on this segment first.
    pub fn descent_is_clear(&self, p: &Params, terrain: &Terrain, z: Apex) -> bool {
        self.descent_touchdown(p, terrain, z)
            .is_some_and(|y| self.segment.contains(y))
    }

    /// Whether the fall from apex `z` touches down first on the flat ground this
    /// segment lies on (anywhere on it, not necessarily on the segment).
    pub fn descent_reaches_its_ground(&self, p: &Params, terrain: &Terrain, z: Apex) -> bool {
        let extent = terrain.flat_extent(self.segment.center);
        self.descent_touchdown(p, terrain, z)
            .is_some_and(|y| extent.is_some_and(|(a, b)| a <= y && y <= b))
    }

    /// Whether the fall from some apex within `eps` of `z` (in each coordinate
    /// `eps/√3`: the box inside the ball of radius `eps`) touches down first on
    /// the flat ground this segment lies on: recovery from a measured apex
    /// ([`crate::control`]) asks whether the true apex, within the sensor's
    /// error of it, can land there. Sampled, not proven: the 27 apexes of the
    /// box's 3 × 3 × 3 grid are tried (`z` first, then the two corners whose
    /// touchdowns are the farthest apart), so a landing region narrower than
    /// the grid's spacing can be missed (the sampling test in
    /// `tests/conformance.rs` measures how often). Apexes below the virtual
    /// ground (the foot already in it) fall nowhere; the lowest that still
    /// falls takes their place.
    pub fn descent_may_reach_its_ground(
        &self,
        p: &Params,
        terrain: &Terrain,
        z: Apex,
        eps: f64,
    ) -> bool {
        let e = eps.max(0.0) / 3f64.sqrt();
        let floor = self.segment.height + p.rho0 + 1e-9;
        if z.z + e < floor {
            return false;
        }
        // Touchdown moves forward with y and ẏ, and with z where ẏ > 0.
        let sz = if z.ydot >= 0.0 { 1.0 } else { -1.0 };
        let first = [(0.0, 0.0, 0.0), (-1.0, -sz, -1.0), (1.0, sz, 1.0)];
        let grid = (0..27).map(|i| (i % 3, i / 3 % 3, i / 9)).map(|(a, b, c)| {
            let k = |v: i32| f64::from(v - 1);
            (k(a), k(b), k(c))
        });
        let rest = grid.filter(|k| !first.contains(k));
        first.into_iter().chain(rest).any(|(ky, kz, kv)| {
            let c = Apex::new(z.y + ky * e, (z.z + kz * e).max(floor), z.ydot + kv * e);
            self.descent_reaches_its_ground(p, terrain, c)
        })
    }

    /// Where the virtual foot falling from apex `z` first touches down, if that is
    /// on ground of this segment's height.
    fn descent_touchdown(&self, p: &Params, terrain: &Terrain, z: Apex) -> Option<f64> {
        match first_contact(terrain, &BallisticArc::foot_fall(p, z), 0.0) {
            Contact::Touchdown { y, height, .. }
                if (height - self.segment.height).abs() < 1e-12 =>
            {
                Some(y)
            }
            _ => None,
        }
    }

    /// The flight of the virtual foot that lifts off this segment's ground and peaks
    /// at the world apex `goal` (`ż` at liftoff `√(2g ζ)`, `ζ` clamped at 0), with
    /// `t = 0` at liftoff.
    pub fn liftoff_foot_arc(&self, p: &Params, goal: Apex) -> BallisticArc {
        let vz = (2.0 * p.g * (goal.z - self.segment.height - p.rho0))
            .max(0.0)
            .sqrt();
        BallisticArc::new(
            goal.y - goal.ydot * vz / p.g,
            self.segment.height,
            goal.ydot,
            vz,
            p.g,
        )
    }

    /// Whether the ascent from liftoff on this segment to apex `goal` meets no
    /// ground on the way up (a goal policy's last stride).
    pub fn ascent_is_clear(&self, p: &Params, terrain: &Terrain, goal: Apex) -> bool {
        if goal.z - self.segment.height - p.rho0 < 0.0 {
            return false;
        }
        let arc = self.liftoff_foot_arc(p, goal);
        // The first contact must come after the apex (at t = vz/g).
        first_contact(terrain, &arc, 0.0).time() >= arc.vz / p.g - 1e-12
    }

    /// Feasible-goal membership (6), world apex.
    pub fn goal_contains(&self, r: &TemplateRegions, z: Apex) -> bool {
        self.goal_box.contains(z) && r.goal_contains(self.to_local(z))
    }

    /// `d_g` of (34): distance of a world apex to this domain's boundary.
    pub fn domain_margin(&self, r: &TemplateRegions, z: Apex) -> f64 {
        r.domain_margin(self.to_local(z))
    }
}

/// An instantiated policy `Φ^p[Z_g]` (9)(31): a situated policy with a chosen goal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct InstantiatedPolicy {
    /// The situated policy it instantiates.
    #[serde(skip)]
    pub situated: SituatedId,
    /// The goal apex, world frame.
    pub goal: Apex,
    /// The situated policy whose domain the goal was chosen in (31), or `None` for
    /// a goal policy, whose goal is the global goal.
    #[serde(skip)]
    pub target: Option<SituatedId>,
    /// `d_g`: distance of the goal to the boundary of the target's domain (0 for
    /// goal policies).
    pub goal_margin: f64,
    /// The safety measure `h` of (34).
    pub safety: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::PlanConfig;

    #[test]
    fn an_edge_distance_update_takes_only_the_same_slot() {
        let regions = PlanConfig::default().template_regions().unwrap();
        let cover = Terrain::builtin("rough-10m").unwrap().segments(0.075);
        let (a, b) = (cover[0], cover[1]);
        let mut p = SituatedPolicy::new(&regions[0], a);
        let before = p;
        assert!(!p.update_edge_distance(&b), "another slot");
        assert_eq!(p, before);
        let wider = Segment::new(
            a.index(),
            0.075,
            a.height(),
            a.edge_distance() + 0.5,
            a.region(),
        )
        .unwrap();
        assert!(p.update_edge_distance(&wider));
        assert_eq!(p.segment().edge_distance(), a.edge_distance() + 0.5);
        // The policy did not move: same boxes as before.
        assert_eq!(
            (p.domain_box(), p.goal_box()),
            (before.domain_box(), before.goal_box())
        );
    }
}
