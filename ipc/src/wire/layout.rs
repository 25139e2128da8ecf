//! The byte layout: [`PolicyListHeader`] (the iceoryx2 user header), [`PolicyEntry`]
//! (one element of the payload slice), their constants and flags.
//!
//! Both types are `#[repr(C)]`, hold only fixed-size numbers, have no implicit
//! padding (explicit `reserved` fields instead) and carry an explicit iceoryx2
//! type name, so that any iceoryx2 language binding can read them. The byte layout
//! is documented in `docs/IPC.md`; `tests/layout.rs` keeps that document and these
//! types in step.
//!
//! `#[derive(ZeroCopySend)]` expands to an `unsafe impl` inside iceoryx2's own
//! macro; the workspace's `unsafe_code = "forbid"` does not fire on it, so this
//! crate needs no `unsafe` of its own.

use iceoryx2::prelude::ZeroCopySend;
use stride_core::model::Apex;
use stride_core::policy::{PolicyId, SituatedPolicy};
use stride_core::region::Box3;
use stride_core::region::TemplateRegions;
use stride_core::template::Interval;
use stride_core::terrain::{Segment, SegmentError};

/// `b"STRIDEPL"` read as a little-endian `u64`: the first 8 bytes of every header.
pub const MAGIC: u64 = u64::from_le_bytes(*b"STRIDEPL");

/// Version of the layout of [`PolicyListHeader`] and [`PolicyEntry`]. A reader
/// refuses any other.
/// Version 2 added the model block (the parameters, SLIP adjustments, collision
/// radius and template ranges the fingerprint covers) to the header.
pub const FORMAT_VERSION: u32 = 2;

/// Templates the header's model block holds at most (the paper uses 20).
pub const MAX_TEMPLATES: usize = 64;

/// Grid slots in the header's segment table: lists may span at most this many
/// consecutive segments (1024 × 0.15 m ≈ 154 m of course).
pub const SEGMENT_SLOTS: usize = 1024;

/// Bit of [`PolicyEntry::flags`]: the policy is a goal policy (its goal is the
/// global goal, it prepares nothing).
pub const FLAG_GOAL_POLICY: u32 = 1;

/// Bit of [`PolicyEntry::flags`]: the lowest-rank deployed instance of its
/// situated policy, the only one the controller can select.
pub const FLAG_SELECTABLE: u32 = 2;

/// The user header of a policy list sample.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("stride::PolicyListHeader")]
pub struct PolicyListHeader {
    /// [`MAGIC`].
    pub magic: u64,
    /// [`FORMAT_VERSION`].
    pub format_version: u32,
    /// `size_of::<PolicyEntry>()` in bytes, for readers in other languages.
    pub entry_size: u32,
    /// Version of this list; strictly increases with every list a planner
    /// publishes, and across planner restarts (see [`crate::service`]).
    pub list_version: u64,
    /// When the planner built the list, ns since the UNIX epoch.
    pub stamp_ns: u64,
    /// [`config_fingerprint`](super::config_fingerprint) of the planner's configuration.
    pub config_fingerprint: u64,
    /// Global goal apex `y`, m.
    pub goal_y: f64,
    /// Global goal apex `z` (world height), m.
    pub goal_z: f64,
    /// Global goal apex `ẏ`, m/s.
    pub goal_ydot: f64,
    /// Half segment length `l`, m: segment `k` spans `[k·2l, (k+1)·2l]`.
    pub half_length: f64,
    /// Smallest `domain_y_lo − segment_center` over the entries, m.
    pub reach_lo: f64,
    /// Largest `domain_y_hi − segment_center` over the entries, m.
    pub reach_hi: f64,
    /// Grid index of the first slot of the segment table.
    pub k0: i64,
    /// Number of entries in the payload slice.
    pub entry_count: u32,
    /// Slots of the segment table in use (`≤ SEGMENT_SLOTS`).
    pub segment_slots: u32,
    /// Entries of segment `k0 + j` are `entries[slot_start[j]..slot_start[j + 1]]`
    /// for `j < segment_slots`; slots beyond hold `entry_count`.
    pub slot_start: [u32; SEGMENT_SLOTS + 1],
    /// The selectable entries of segment `k0 + j` are
    /// `entries[slot_start[j]..slot_selectable_end[j]]`.
    pub slot_selectable_end: [u32; SEGMENT_SLOTS],
    /// Templates in use in [`Self::templates`] (`≤ MAX_TEMPLATES`).
    pub template_count: u32,
    /// Body mass `m`, kg (the energy of (41)).
    pub mass: f64,
    /// Rest leg length `ρ0`, m: the BHop virtual ground is `ρ0` above a segment.
    pub rho0: f64,
    /// Gravitational acceleration `g`, m/s².
    pub g: f64,
    /// 1 if the planner used the SLIP adjustments of Section VII-A ([`Self::slip`]), else 0.
    pub slip_enabled: u32,
    /// 1 if the planner pruned by collision ([`Self::body_radius`]), else 0.
    pub collision_enabled: u32,
    /// SLIP adjustments, zero when off: shift limits (35) `M`, `C_a`, `C_b`,
    /// `w0`, then `θ_avg` (rad), `|ẏ_max|` (m/s), `ρ0` (m).
    pub slip: [f64; 7],
    /// Body radius of the collision test, m (0 when off).
    pub body_radius: f64,
    /// The templates (4), indexed by [`PolicyEntry::template`]; the first
    /// `template_count` are meaningful, the rest zero.
    pub templates: [TemplateRanges; MAX_TEMPLATES],
}

/// One template's ranges and control limits, as the header carries them.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("stride::TemplateRanges")]
pub struct TemplateRanges {
    /// Energy range `R_E` lower end, J.
    pub energy_lo: f64,
    /// `R_E` upper end, J.
    pub energy_hi: f64,
    /// Speed range `R_V` lower end, m/s.
    pub velocity_lo: f64,
    /// `R_V` upper end, m/s.
    pub velocity_hi: f64,
    /// Leg-sweep control `Δy` lower limit, m.
    pub dy_lo: f64,
    /// `Δy` upper limit, m.
    pub dy_hi: f64,
    /// Touchdown angle `θ` lower limit, rad.
    pub theta_lo: f64,
    /// `θ` upper limit, rad.
    pub theta_hi: f64,
    /// Spring constant `k` lower limit.
    pub k_lo: f64,
    /// `k` upper limit.
    pub k_hi: f64,
}

impl TemplateRanges {
    /// The ten ranges in their field order, the order the fingerprint hashes them
    /// in (`docs/IPC.md`).
    pub fn numbers(&self) -> [f64; 10] {
        [
            self.energy_lo,
            self.energy_hi,
            self.velocity_lo,
            self.velocity_hi,
            self.dy_lo,
            self.dy_hi,
            self.theta_lo,
            self.theta_hi,
            self.k_lo,
            self.k_hi,
        ]
    }
}

impl Default for PolicyListHeader {
    /// The header of an empty list with no model and fingerprint 0 (not
    /// one [`check_header`](super::check_header) accepts: write a model with
    /// [`write_model`](super::write_model)).
    fn default() -> Self {
        PolicyListHeader {
            magic: MAGIC,
            format_version: FORMAT_VERSION,
            entry_size: std::mem::size_of::<PolicyEntry>() as u32,
            list_version: 0,
            stamp_ns: 0,
            config_fingerprint: 0,
            goal_y: 0.0,
            goal_z: 0.0,
            goal_ydot: 0.0,
            half_length: 0.0,
            reach_lo: 0.0,
            reach_hi: 0.0,
            k0: 0,
            entry_count: 0,
            segment_slots: 0,
            slot_start: [0; SEGMENT_SLOTS + 1],
            slot_selectable_end: [0; SEGMENT_SLOTS],
            template_count: 0,
            mass: 0.0,
            rho0: 0.0,
            g: 0.0,
            slip_enabled: 0,
            collision_enabled: 0,
            slip: [0.0; 7],
            body_radius: 0.0,
            templates: [TemplateRanges::default(); MAX_TEMPLATES],
        }
    }
}

impl PolicyListHeader {
    /// The global goal.
    pub fn goal(&self) -> Apex {
        Apex::new(self.goal_y, self.goal_z, self.goal_ydot)
    }
}

/// One deployed policy of the list.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("stride::PolicyEntry")]
pub struct PolicyEntry {
    /// Stable id of the instantiated policy ([`PolicyId::to_bits`]).
    pub policy_id: u64,
    /// Stable id of its situated policy ([`SituatedId::to_bits`](stride_core::policy::SituatedId::to_bits)).
    pub situated_id: u64,
    /// The planner's cost to the goal (for a static [`Plan`](stride_core::plan::Plan), which has none, the rank).
    pub cost: f64,
    /// Segment grid index `k`.
    pub segment_index: i64,
    /// Segment centre `p_y`, m.
    pub segment_center: f64,
    /// Ground height `h` under the segment, m.
    pub segment_height: f64,
    /// Half segment length `l`, m.
    pub segment_half_length: f64,
    /// `d_e` of (34): distance of the centre to the end of its flat ground, m.
    pub segment_edge_distance: f64,
    /// Goal apex `y`, m.
    pub goal_y: f64,
    /// Goal apex `z` (world height), m.
    pub goal_z: f64,
    /// Goal apex `ẏ`, m/s.
    pub goal_ydot: f64,
    /// Template energy range `R_E` lower end, J.
    pub energy_lo: f64,
    /// Template energy range `R_E` upper end, J.
    pub energy_hi: f64,
    /// Template speed range `R_V` lower end, m/s.
    pub velocity_lo: f64,
    /// Template speed range `R_V` upper end, m/s.
    pub velocity_hi: f64,
    /// Domain bounding box, world `y` lower end, m.
    pub domain_y_lo: f64,
    /// Domain bounding box, world `y` upper end, m.
    pub domain_y_hi: f64,
    /// Domain bounding box, world `z` lower end, m.
    pub domain_z_lo: f64,
    /// Domain bounding box, world `z` upper end, m.
    pub domain_z_hi: f64,
    /// Domain bounding box, `ẏ` lower end, m/s.
    pub domain_ydot_lo: f64,
    /// Domain bounding box, `ẏ` upper end, m/s.
    pub domain_ydot_hi: f64,
    /// Position in the deployment (Fig. 7); the controller prefers the lowest.
    pub rank: u32,
    /// Index of the template in the planner's template list.
    pub template: u32,
    /// Bit set: [`FLAG_GOAL_POLICY`], [`FLAG_SELECTABLE`].
    pub flags: u32,
    /// Zero.
    pub reserved: u32,
}

impl PolicyEntry {
    /// The goal apex.
    pub fn goal(&self) -> Apex {
        Apex::new(self.goal_y, self.goal_z, self.goal_ydot)
    }

    /// Whether the entry is the lowest-rank instance of its situated policy.
    pub fn is_selectable(&self) -> bool {
        self.flags & FLAG_SELECTABLE != 0
    }

    /// Whether the policy is a goal policy.
    pub fn is_goal_policy(&self) -> bool {
        self.flags & FLAG_GOAL_POLICY != 0
    }

    /// The stable policy id.
    pub fn policy(&self) -> PolicyId {
        PolicyId::from_bits(self.policy_id)
    }

    /// The domain bounding box.
    pub fn domain_box(&self) -> Box3 {
        Box3 {
            y: Interval::new(self.domain_y_lo, self.domain_y_hi),
            z: Interval::new(self.domain_z_lo, self.domain_z_hi),
            ydot: Interval::new(self.domain_ydot_lo, self.domain_ydot_hi),
        }
    }

    /// The segment; `region` (the terrain region index) is not on the wire and is
    /// given by the caller. Refused ([`Segment::new`]) if the entry's half length,
    /// height or edge distance cannot be a segment's.
    pub fn segment(&self, region: usize) -> Result<Segment, SegmentError> {
        Segment::new(
            self.segment_index,
            self.segment_half_length,
            self.segment_height,
            self.segment_edge_distance,
            region,
        )
    }

    /// The situated policy of this entry on template regions `r`, if its segment
    /// is one. Its boxes are `r`'s shifted to the segment, as the planner made them.
    pub(crate) fn situated(&self, r: &TemplateRegions, region: usize) -> Option<SituatedPolicy> {
        self.segment(region).ok().map(|s| SituatedPolicy::new(r, s))
    }
}

/// A policy list in process memory, ready to publish.
#[derive(Debug, Clone, PartialEq)]
pub struct PolicyList {
    /// The header; `list_version` and `stamp_ns` are set by the publisher.
    pub header: PolicyListHeader,
    /// The entries, sorted by segment grid index, selectable first, then rank.
    pub entries: Vec<PolicyEntry>,
}
