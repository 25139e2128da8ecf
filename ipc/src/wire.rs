//! The policy list as it lies in shared memory: a [`PolicyListHeader`] (the
//! iceoryx2 user header) followed by a slice of [`PolicyEntry`] (the payload).
//!
//! Both types are `#[repr(C)]`, hold only fixed-size numbers, have no implicit
//! padding (explicit `reserved` fields instead) and carry an explicit iceoryx2
//! type name, so that any iceoryx2 language binding can read them. The byte layout
//! is documented in `docs/IPC.md`; a test keeps that document and these types in
//! step.
//!
//! Entries are sorted by segment grid index; within a segment the *selectable*
//! entries come first (the lowest-rank deployed instance of each situated policy,
//! [`FLAG_SELECTABLE`]: all instances of a situated policy share its domain, so
//! Fig. 8 can only ever pick that one), then the others, each part by rank. The
//! header's segment table gives, for every grid slot `k0 + j`, the range of
//! entries situated on that segment (`slot_start`) and where its selectable
//! entries end (`slot_selectable_end`), so the controller looks only at the
//! selectable entries of segments near the apex (positional locality) instead of
//! scanning the list.
//!
//! `#[derive(ZeroCopySend)]` expands to an `unsafe impl` inside iceoryx2's own
//! macro; the workspace's `unsafe_code = "forbid"` does not fire on it, so this
//! crate needs no `unsafe` of its own.

use iceoryx2::prelude::ZeroCopySend;
use stride_core::model::{Apex, Params};
use stride_core::plan::{Plan, PlanConfig};
use stride_core::policy::{InstantiatedPolicy, PolicyId, SituatedId, SituatedPolicy};
use stride_core::region::{Box3, TemplateRegions};
use stride_core::template::Interval;
use stride_core::terrain::{Segment, SegmentError};
use thiserror::Error;

/// `b"STRIDEPL"` read as a little-endian `u64`: the first 8 bytes of every header.
pub const MAGIC: u64 = u64::from_le_bytes(*b"STRIDEPL");

/// Version of the layout of [`PolicyListHeader`] and [`PolicyEntry`]. A reader
/// refuses any other.
pub const FORMAT_VERSION: u32 = 1;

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
    /// [`config_fingerprint`] of the planner's configuration.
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
    /// Zero; pads the header to a multiple of 8 bytes.
    pub reserved: u32,
}

impl Default for PolicyListHeader {
    /// A valid header of an empty list with no fingerprint.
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
            reserved: 0,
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
    /// Stable id of its situated policy ([`SituatedId::to_bits`]).
    pub situated_id: u64,
    /// The planner's cost to the goal (for a static [`Plan`], which has none, the rank).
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
    fn situated(&self, r: &TemplateRegions, region: usize) -> Option<SituatedPolicy> {
        self.segment(region).ok().map(|s| SituatedPolicy::new(r, s))
    }
}

/// Why a list cannot be built or is refused.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum WireError {
    /// The header does not start with [`MAGIC`].
    #[error("not a stride policy list: magic {found:#018x}, expected {expected:#018x}")]
    BadMagic {
        /// The magic found.
        found: u64,
        /// [`MAGIC`].
        expected: u64,
    },
    /// The list was written in another layout version.
    #[error("policy list format version {found}, this reader understands {expected}")]
    FormatVersion {
        /// The version found.
        found: u32,
        /// [`FORMAT_VERSION`].
        expected: u32,
    },
    /// The entry size differs from this build's.
    #[error("policy entries of {found} bytes, this reader expects {expected}")]
    EntrySize {
        /// The size found.
        found: u32,
        /// `size_of::<PolicyEntry>()`.
        expected: u32,
    },
    /// The list was planned with another configuration (parameters or templates).
    #[error(
        "policy list planned with configuration fingerprint {found:#018x}, this controller holds \
         {expected:#018x}: other parameters or templates"
    )]
    Fingerprint {
        /// The fingerprint found.
        found: u64,
        /// The controller's.
        expected: u64,
    },
    /// The header's count disagrees with the slice.
    #[error("header says {header} entries, the sample holds {slice}")]
    CountMismatch {
        /// `entry_count`.
        header: u32,
        /// The slice length.
        slice: usize,
    },
    /// The segment table is inconsistent.
    #[error("bad segment table: {0}")]
    SegmentTable(&'static str),
    /// A list spans more grid slots than the header's table holds.
    #[error("the list spans {slots} segment slots, the header holds at most {max}")]
    TooManySegments {
        /// Slots needed.
        slots: i64,
        /// [`SEGMENT_SLOTS`].
        max: usize,
    },
    /// More entries than a `u32` counts.
    #[error("{0} entries do not fit a u32 count")]
    TooManyEntries(usize),
    /// A source entry names a template the source has no regions for.
    #[error("entry names template {template}, the source has {count}")]
    UnknownTemplate {
        /// The template index.
        template: usize,
        /// Number of templates.
        count: usize,
    },
}

/// One entry of a [`ListSource`].
#[derive(Debug, Clone, Copy)]
pub struct SourceEntry<'a> {
    /// Stable id of the instantiated policy.
    pub policy: PolicyId,
    /// Stable id of its situated policy.
    pub situated_id: SituatedId,
    /// Position in the deployment.
    pub rank: u32,
    /// Cost to the goal.
    pub cost: f64,
    /// The situated policy.
    pub situated: &'a SituatedPolicy,
    /// The instantiated policy.
    pub instantiated: &'a InstantiatedPolicy,
}

/// What a policy list is built from: a static [`Plan`] now, the online planner
/// later.
pub trait ListSource {
    /// The configuration planned with (for [`config_fingerprint`]).
    fn config(&self) -> &PlanConfig;
    /// Regions of each template, indexed by `SituatedPolicy::template`.
    fn regions(&self) -> &[TemplateRegions];
    /// The global goal.
    fn goal(&self) -> Apex;
    /// The deployed policies, in any order.
    fn entries(&self) -> Box<dyn Iterator<Item = SourceEntry<'_>> + '_>;
}

impl ListSource for Plan {
    fn config(&self) -> &PlanConfig {
        &self.config
    }
    fn regions(&self) -> &[TemplateRegions] {
        &self.regions
    }
    fn goal(&self) -> Apex {
        self.goal
    }
    /// The deployment's order; the cost is the rank (a static plan has no
    /// cost-to-goal).
    fn entries(&self) -> Box<dyn Iterator<Item = SourceEntry<'_>> + '_> {
        Box::new(self.deployment.order.iter().map(move |&id| {
            let a = &self.instantiated[id];
            let rank = self.deployment.rank[id];
            SourceEntry {
                policy: id,
                situated_id: a.situated,
                rank,
                cost: f64::from(rank),
                situated: &self.situated[a.situated],
                instantiated: a,
            }
        }))
    }
}

/// The online planner's deployment: its order and costs-to-goal.
impl ListSource for stride_online::OnlinePlanner {
    fn config(&self) -> &PlanConfig {
        &self.config().plan
    }
    fn regions(&self) -> &[TemplateRegions] {
        self.regions()
    }
    fn goal(&self) -> Apex {
        self.goal()
    }
    fn entries(&self) -> Box<dyn Iterator<Item = SourceEntry<'_>> + '_> {
        Box::new(self.deployed().enumerate().map(move |(rank, (key, id))| {
            let a = &self.instantiated()[id];
            SourceEntry {
                policy: id,
                situated_id: a.situated,
                rank: rank as u32,
                cost: key.cost(),
                situated: &self.situated()[a.situated],
                instantiated: a,
            }
        }))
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

/// 64-bit FNV-1a, byte-exact and the same in every language.
#[derive(Debug, Clone, Copy)]
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn bytes(&mut self, b: &[u8]) {
        for &x in b {
            self.0 ^= u64::from(x);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn f(&mut self, v: f64) {
        self.bytes(&v.to_bits().to_le_bytes());
    }
    fn u(&mut self, v: u64) {
        self.bytes(&v.to_le_bytes());
    }
    fn interval(&mut self, i: Interval) {
        self.f(i.lo);
        self.f(i.hi);
    }
}

/// The fingerprint of what the controller's domain test depends on: the hopper's
/// parameters, the half segment length, every template (ranges and control
/// limits), the SLIP adjustments, and whether (and with which body radius)
/// collision pruning is on. FNV-1a 64 over the little-endian bytes of these
/// numbers, in this order (`docs/IPC.md`).
pub fn config_fingerprint(c: &PlanConfig) -> u64 {
    let mut h = Fnv::new();
    h.bytes(b"stride-config-v1");
    params_into(&mut h, &c.params);
    h.f(c.half_length);
    h.u(c.templates.len() as u64);
    for t in &c.templates {
        h.interval(t.energy);
        h.interval(t.velocity);
        h.interval(t.controls.dy);
        h.interval(t.controls.theta);
        h.interval(t.controls.k);
    }
    match &c.slip {
        None => h.u(0),
        Some(s) => {
            h.u(1);
            for v in [
                s.limits.magnitude,
                s.limits.slope_a,
                s.limits.slope_b,
                s.limits.w0,
                s.theta_avg,
                s.ydot_max,
                s.rho0,
            ] {
                h.f(v);
            }
        }
    }
    match &c.collision {
        None => h.u(0),
        Some(cp) => {
            h.u(1);
            h.f(cp.body_radius);
        }
    }
    h.0
}

fn params_into(h: &mut Fnv, p: &Params) {
    h.f(p.mass);
    h.f(p.rho0);
    h.f(p.g);
}

fn make_entry(e: &SourceEntry<'_>, t: &stride_core::template::PolicyTemplate) -> PolicyEntry {
    let s = e.situated;
    let g = e.instantiated.goal;
    let b = s.domain_box();
    PolicyEntry {
        policy_id: e.policy.to_bits(),
        situated_id: e.situated_id.to_bits(),
        cost: e.cost,
        segment_index: s.segment().index(),
        segment_center: s.segment().center(),
        segment_height: s.segment().height(),
        segment_half_length: s.segment().half_length(),
        segment_edge_distance: s.segment().edge_distance(),
        goal_y: g.y,
        goal_z: g.z,
        goal_ydot: g.ydot,
        energy_lo: t.energy.lo,
        energy_hi: t.energy.hi,
        velocity_lo: t.velocity.lo,
        velocity_hi: t.velocity.hi,
        domain_y_lo: b.y.lo,
        domain_y_hi: b.y.hi,
        domain_z_lo: b.z.lo,
        domain_z_hi: b.z.hi,
        domain_ydot_lo: b.ydot.lo,
        domain_ydot_hi: b.ydot.hi,
        rank: e.rank,
        template: s.template() as u32,
        flags: if e.instantiated.target.is_none() {
            FLAG_GOAL_POLICY
        } else {
            0
        },
        reserved: 0,
    }
}

/// A list laid out but not yet written: its header, and how to make entry `i` of
/// the sorted payload from the source. [`crate::service::PolicyPublisher::publish_prepared`]
/// writes the entries straight into the loaned shared-memory sample, so the list
/// never exists in process memory; [`build_list`] collects them into a `Vec`.
pub struct PreparedList<'a> {
    /// The header (`list_version` and `stamp_ns` left for the publisher).
    pub header: PolicyListHeader,
    items: Vec<SourceEntry<'a>>,
    templates: Vec<&'a stride_core::template::PolicyTemplate>,
    /// `(item index, selectable)` in payload order.
    order: Vec<(u32, bool)>,
}

impl PreparedList<'_> {
    /// Number of entries.
    pub fn len(&self) -> usize {
        self.order.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// Entry `i` of the payload.
    pub fn entry(&self, i: usize) -> PolicyEntry {
        let (k, selectable) = self.order[i];
        let e = &self.items[k as usize];
        let mut out = make_entry(e, self.templates[k as usize]);
        if selectable {
            out.flags |= FLAG_SELECTABLE;
        }
        out
    }
}

/// Lays out the list of `src` (see [`build_list`]) without writing its entries.
pub fn prepare_list<'a>(src: &'a dyn ListSource) -> Result<PreparedList<'a>, WireError> {
    let regions = src.regions();
    let items: Vec<SourceEntry<'a>> = src.entries().collect();
    let templates = items
        .iter()
        .map(|e| {
            regions
                .get(e.situated.template())
                .map(|r| &r.template)
                .ok_or(WireError::UnknownTemplate {
                    template: e.situated.template(),
                    count: regions.len(),
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    // Each situated policy's lowest rank is selectable (as `index_entries`).
    let mut by_situated: Vec<u32> = (0..items.len() as u32).collect();
    by_situated.sort_by_key(|&k| {
        let e = &items[k as usize];
        (e.situated_id.to_bits(), e.rank)
    });
    let mut selectable = vec![false; items.len()];
    let mut prev = None;
    for &k in &by_situated {
        let sid = items[k as usize].situated_id.to_bits();
        selectable[k as usize] = prev != Some(sid);
        prev = Some(sid);
    }
    let mut order: Vec<(u32, bool)> = (0..items.len() as u32)
        .map(|k| (k, selectable[k as usize]))
        .collect();
    order.sort_by_key(|&(k, sel)| {
        let e = &items[k as usize];
        (e.situated.segment().index(), !sel, e.rank)
    });
    let goal = src.goal();
    let config = src.config();
    let mut header = PolicyListHeader {
        config_fingerprint: config_fingerprint(config),
        goal_y: goal.y,
        goal_z: goal.z,
        goal_ydot: goal.ydot,
        half_length: config.half_length,
        ..PolicyListHeader::default()
    };
    fill_table(&mut header, order.len(), |i| {
        let (k, sel) = order[i];
        let s = items[k as usize].situated;
        TableKey {
            segment: s.segment().index(),
            selectable: sel,
            reach: (
                s.domain_box().y.lo - s.segment().center(),
                s.domain_box().y.hi - s.segment().center(),
            ),
        }
    })?;
    Ok(PreparedList {
        header,
        items,
        templates,
        order,
    })
}

/// Builds the list of `src`: one entry per deployed policy, sorted by segment,
/// then rank, with the segment table filled. `list_version` and `stamp_ns` are
/// left 0 for the publisher to set. The entries of [`prepare_list`], collected.
pub fn build_list(src: &dyn ListSource) -> Result<PolicyList, WireError> {
    let p = prepare_list(src)?;
    Ok(PolicyList {
        header: p.header,
        entries: (0..p.len()).map(|i| p.entry(i)).collect(),
    })
}

/// Marks the lowest-rank entry of each situated policy [`FLAG_SELECTABLE`] (and
/// clears the flag on the others), sorts `entries` by segment, selectable first,
/// then rank, and fills the header's count, reach and segment table. Fails if the
/// entries span more than [`SEGMENT_SLOTS`] slots.
pub fn index_entries(
    header: &mut PolicyListHeader,
    entries: &mut [PolicyEntry],
) -> Result<(), WireError> {
    entries.sort_by_key(|e| (e.situated_id, e.rank));
    let mut prev = None;
    for e in entries.iter_mut() {
        if prev == Some(e.situated_id) {
            e.flags &= !FLAG_SELECTABLE;
        } else {
            e.flags |= FLAG_SELECTABLE;
        }
        prev = Some(e.situated_id);
    }
    entries.sort_by_key(|e| (e.segment_index, !e.is_selectable(), e.rank));
    fill_table(header, entries.len(), |i| {
        let e = &entries[i];
        TableKey {
            segment: e.segment_index,
            selectable: e.is_selectable(),
            reach: (
                e.domain_y_lo - e.segment_center,
                e.domain_y_hi - e.segment_center,
            ),
        }
    })
}

/// What the segment table needs of payload entry `i`.
struct TableKey {
    segment: i64,
    selectable: bool,
    /// Its domain box's `y` extent relative to its segment centre.
    reach: (f64, f64),
}

/// Fills the header's count, reach and segment table for `n` entries already in
/// payload order (by segment, selectable first, then rank). Fails if they span
/// more than [`SEGMENT_SLOTS`] slots.
fn fill_table(
    header: &mut PolicyListHeader,
    n: usize,
    key: impl Fn(usize) -> TableKey,
) -> Result<(), WireError> {
    let count = u32::try_from(n).map_err(|_| WireError::TooManyEntries(n))?;
    header.entry_count = count;
    header.slot_start = [count; SEGMENT_SLOTS + 1];
    header.slot_selectable_end = [count; SEGMENT_SLOTS];
    if n == 0 {
        header.k0 = 0;
        header.segment_slots = 0;
        header.reach_lo = 0.0;
        header.reach_hi = 0.0;
        return Ok(());
    }
    let k0 = key(0).segment;
    let slots = key(n - 1).segment.saturating_sub(k0).saturating_add(1);
    if slots > SEGMENT_SLOTS as i64 {
        return Err(WireError::TooManySegments {
            slots,
            max: SEGMENT_SLOTS,
        });
    }
    header.k0 = k0;
    header.segment_slots = slots as u32;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut next = 0usize; // next slot whose start is still to be written
    for i in 0..n {
        let e = key(i);
        let j = (e.segment - k0) as usize;
        while next <= j {
            header.slot_start[next] = i as u32;
            header.slot_selectable_end[next] = i as u32;
            next += 1;
        }
        if e.selectable {
            header.slot_selectable_end[j] = i as u32 + 1;
        }
        lo = lo.min(e.reach.0);
        hi = hi.max(e.reach.1);
    }
    header.reach_lo = lo;
    header.reach_hi = hi;
    Ok(())
}

/// A list of `n` made-up entries for tests and benchmarks of the transport: 50
/// entries a segment (at most [`SEGMENT_SLOTS`] segments), templates cycling
/// through `config`'s, stamped with `config`'s fingerprint. Their domain boxes
/// are not those of real policies.
pub fn synthetic_list(n: usize, config: &PlanConfig) -> Result<PolicyList, WireError> {
    let per = n.div_ceil(SEGMENT_SLOTS).max(50);
    let l = config.half_length;
    let nt = config.templates.len().max(1);
    let mut entries: Vec<PolicyEntry> = (0..n)
        .map(|i| {
            let k = (i / per) as i64;
            let c = (k as f64 + 0.5) * 2.0 * l;
            let t = i % nt;
            let (e, v) = config
                .templates
                .get(t)
                .map_or(((0.0, 0.0), (0.0, 0.0)), |t| {
                    ((t.energy.lo, t.energy.hi), (t.velocity.lo, t.velocity.hi))
                });
            PolicyEntry {
                policy_id: i as u64 + 1,
                situated_id: (i / 3) as u64 + 1,
                cost: i as f64,
                segment_index: k,
                segment_center: c,
                segment_height: 0.0,
                segment_half_length: l,
                segment_edge_distance: 1.0,
                goal_y: c + 0.5,
                goal_z: 1.3,
                goal_ydot: 0.5,
                energy_lo: e.0,
                energy_hi: e.1,
                velocity_lo: v.0,
                velocity_hi: v.1,
                domain_y_lo: c - 1.0,
                domain_y_hi: c + 1.0,
                domain_z_lo: 1.0,
                domain_z_hi: 2.5,
                domain_ydot_lo: v.0,
                domain_ydot_hi: v.1,
                rank: i as u32,
                template: t as u32,
                flags: 0,
                reserved: 0,
            }
        })
        .collect();
    let mut header = PolicyListHeader {
        config_fingerprint: config_fingerprint(config),
        goal_y: 9.5,
        goal_z: 1.3,
        half_length: l,
        ..PolicyListHeader::default()
    };
    index_entries(&mut header, &mut entries)?;
    Ok(PolicyList { header, entries })
}

/// A header and its entries, checked: what the controller selects on. Borrowed
/// from shared memory; nothing is copied.
#[derive(Debug, Clone, Copy)]
pub struct ListView<'a> {
    header: &'a PolicyListHeader,
    entries: &'a [PolicyEntry],
}

/// Checks what a reader must check before trusting a list: magic, format version,
/// entry size, the fingerprint against `expected_fingerprint` (`None` skips it),
/// the count, and the segment table (so that lookups cannot index out of range).
pub fn check_header(
    header: &PolicyListHeader,
    entries_len: usize,
    expected_fingerprint: Option<u64>,
) -> Result<(), WireError> {
    if header.magic != MAGIC {
        return Err(WireError::BadMagic {
            found: header.magic,
            expected: MAGIC,
        });
    }
    if header.format_version != FORMAT_VERSION {
        return Err(WireError::FormatVersion {
            found: header.format_version,
            expected: FORMAT_VERSION,
        });
    }
    let size = std::mem::size_of::<PolicyEntry>() as u32;
    if header.entry_size != size {
        return Err(WireError::EntrySize {
            found: header.entry_size,
            expected: size,
        });
    }
    if let Some(f) = expected_fingerprint {
        if header.config_fingerprint != f {
            return Err(WireError::Fingerprint {
                found: header.config_fingerprint,
                expected: f,
            });
        }
    }
    if header.entry_count as usize != entries_len {
        return Err(WireError::CountMismatch {
            header: header.entry_count,
            slice: entries_len,
        });
    }
    let slots = header.segment_slots as usize;
    if slots > SEGMENT_SLOTS {
        return Err(WireError::SegmentTable("more slots than the table holds"));
    }
    if entries_len > 0 && slots == 0 {
        return Err(WireError::SegmentTable("entries but no slots"));
    }
    if entries_len > 0 && !(header.half_length > 0.0 && header.half_length.is_finite()) {
        return Err(WireError::SegmentTable(
            "half length not positive and finite",
        ));
    }
    if !(header.reach_lo.is_finite() && header.reach_hi.is_finite()) {
        return Err(WireError::SegmentTable("reach not finite"));
    }
    let table = &header.slot_start[..=slots];
    if table[0] != 0 || table[slots] != header.entry_count {
        return Err(WireError::SegmentTable(
            "slot table must start at 0 and end at the count",
        ));
    }
    if table.windows(2).any(|w| w[0] > w[1]) {
        return Err(WireError::SegmentTable("slot starts decrease"));
    }
    let sel = &header.slot_selectable_end[..slots];
    if sel
        .iter()
        .zip(table.windows(2))
        .any(|(&e, w)| e < w[0] || e > w[1])
    {
        return Err(WireError::SegmentTable(
            "a selectable end lies outside its slot",
        ));
    }
    Ok(())
}

impl<'a> ListView<'a> {
    /// Checks the list ([`check_header`]) and borrows it.
    pub fn new(
        header: &'a PolicyListHeader,
        entries: &'a [PolicyEntry],
        expected_fingerprint: Option<u64>,
    ) -> Result<Self, WireError> {
        check_header(header, entries.len(), expected_fingerprint)?;
        Ok(ListView { header, entries })
    }

    /// A list already checked by [`check_header`] (with the same slice).
    pub(crate) fn checked(header: &'a PolicyListHeader, entries: &'a [PolicyEntry]) -> Self {
        ListView { header, entries }
    }

    /// The header.
    pub fn header(&self) -> &'a PolicyListHeader {
        self.header
    }

    /// All entries, sorted by segment, selectable first, then rank.
    pub fn entries(&self) -> &'a [PolicyEntry] {
        self.entries
    }

    /// The entries on segment grid index `k` (empty if none).
    pub fn segment(&self, k: i64) -> &'a [PolicyEntry] {
        let h = self.header;
        let Some(j) = k.checked_sub(h.k0) else {
            return &[];
        };
        if j < 0 || j >= i64::from(h.segment_slots) {
            return &[];
        }
        let j = j as usize;
        let (a, b) = (h.slot_start[j] as usize, h.slot_start[j + 1] as usize);
        self.entries.get(a..b).unwrap_or(&[])
    }

    /// The slots `jl..=jh` of the segments whose domains can reach world
    /// position `y` (by the header's reach), if any.
    fn slots_near(&self, y: f64) -> Option<(usize, usize)> {
        let h = self.header;
        if h.segment_slots == 0 || !y.is_finite() {
            return None;
        }
        let two_l = 2.0 * h.half_length;
        // Segment k is centred at (k + ½)·2l; its domains span centre + [reach_lo, reach_hi].
        let lo = ((y - h.reach_hi) / two_l - 0.5).floor() - 1.0;
        let hi = ((y - h.reach_lo) / two_l - 0.5).ceil() + 1.0;
        let last = h.k0 as f64 + f64::from(h.segment_slots) - 1.0;
        let lo = lo.max(h.k0 as f64);
        let hi = hi.min(last);
        if lo > hi {
            return None;
        }
        Some(((lo - h.k0 as f64) as usize, (hi - h.k0 as f64) as usize))
    }

    /// The entries of every segment whose domains can reach world position `y`
    /// (by the header's reach), in segment order; a superset of the entries
    /// whose domain boxes contain `y`.
    pub fn near(&self, y: f64) -> &'a [PolicyEntry] {
        let Some((jl, jh)) = self.slots_near(y) else {
            return &[];
        };
        let h = self.header;
        let (a, b) = (h.slot_start[jl] as usize, h.slot_start[jh + 1] as usize);
        self.entries.get(a..b).unwrap_or(&[])
    }

    /// The selectable entries ([`FLAG_SELECTABLE`]) of [`Self::near`]: what the
    /// controller tests for an apex at `y`.
    pub fn selectable_near(&self, y: f64) -> impl Iterator<Item = &'a PolicyEntry> + 'a {
        let h = self.header;
        let entries = self.entries;
        self.slots_near(y)
            .into_iter()
            .flat_map(|(jl, jh)| jl..=jh)
            .flat_map(move |j| {
                let (a, b) = (h.slot_start[j] as usize, h.slot_selectable_end[j] as usize);
                entries.get(a..b).unwrap_or(&[])
            })
    }
}

/// The controller's side of the list: the template regions built from the same
/// [`PlanConfig`] as the planner's, and optionally the terrain for the
/// collision-aware domain test ([`SituatedPolicy::domain_contains_on`]).
#[derive(Debug, Clone)]
pub struct ListController {
    params: Params,
    regions: Vec<TemplateRegions>,
    fingerprint: u64,
    terrain: Option<stride_core::terrain::Terrain>,
}

impl ListController {
    /// Builds the template regions of `config` exactly as [`Plan::build`] does.
    pub fn new(config: &PlanConfig) -> Result<Self, stride_core::region::RegionError> {
        let regions = config
            .templates
            .iter()
            .enumerate()
            .map(|(i, t)| {
                TemplateRegions::with_adjustment(
                    i,
                    *t,
                    config.params,
                    config.half_length,
                    config.slip,
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(ListController {
            params: config.params,
            regions,
            fingerprint: config_fingerprint(config),
            terrain: None,
        })
    }

    /// Also require that the fall from the apex reaches the entry's segment
    /// before any other ground, as [`Plan::domain_holds`] does with collision
    /// pruning on.
    pub fn with_terrain(mut self, terrain: stride_core::terrain::Terrain) -> Self {
        self.terrain = Some(terrain);
        self
    }

    /// The fingerprint lists must carry.
    pub fn fingerprint(&self) -> u64 {
        self.fingerprint
    }

    /// The template regions.
    pub fn regions(&self) -> &[TemplateRegions] {
        &self.regions
    }

    /// Checks a borrowed list against this controller's configuration.
    pub fn view<'a>(
        &self,
        header: &'a PolicyListHeader,
        entries: &'a [PolicyEntry],
    ) -> Result<ListView<'a>, WireError> {
        ListView::new(header, entries, Some(self.fingerprint))
    }

    /// Whether the domain of `e` contains `z`: the domain box, then (41) on the
    /// local apex through the entry's template regions, and with a terrain also
    /// the fall to the segment. An entry naming an unknown template contains
    /// nothing.
    pub fn domain_holds(&self, e: &PolicyEntry, z: Apex) -> bool {
        let Some(r) = self.regions.get(e.template as usize) else {
            return false;
        };
        match &self.terrain {
            None => {
                e.domain_box().contains(z)
                    && e.situated(r, 0).is_some_and(|s| s.domain_contains(r, z))
            }
            Some(t) => {
                e.domain_box().contains(z) && {
                    let region = t.region_index_at(e.segment_center).unwrap_or(0);
                    e.situated(r, region)
                        .is_some_and(|s| s.domain_contains_on(r, t, z))
                }
            }
        }
    }

    /// Fig. 8 on the borrowed list: among the selectable entries of segments
    /// near `z.y` whose domain contains `z`, the lowest rank. `None` for
    /// non-finite apexes or when no domain contains `z`.
    ///
    /// # Complexity
    /// The selectable entries of the segments within the header's reach of
    /// `z.y`: at most (templates × segments in reach), independent of the list's
    /// length.
    pub fn select<'a>(&self, list: &ListView<'a>, z: Apex) -> Option<&'a PolicyEntry> {
        z.check_finite().ok()?;
        let mut best: Option<&'a PolicyEntry> = None;
        for e in list.selectable_near(z.y) {
            if best.is_some_and(|b| b.rank <= e.rank) {
                continue;
            }
            if self.domain_holds(e, z) {
                best = Some(e);
            }
        }
        best
    }

    /// The selected entry and the BHop deadbeat control (25)–(29) from `z` to its
    /// goal on its segment's ground.
    pub fn bhop_control<'a>(
        &self,
        list: &ListView<'a>,
        z: Apex,
    ) -> Option<
        Result<
            (&'a PolicyEntry, stride_core::model::bhop::BhopControl),
            stride_core::model::ModelError,
        >,
    > {
        let e = self.select(list, z)?;
        Some(
            stride_core::model::bhop::deadbeat(&self.params, z, e.goal(), e.segment_height)
                .map(|u| (e, u)),
        )
    }
}
