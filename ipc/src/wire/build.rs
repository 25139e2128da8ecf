//! Building a list from a planner: [`ListSource`] (a `Plan` or an
//! `OnlinePlanner`; the trait is core's, re-exported here), [`prepare_list`] (the layout, entries made on demand),
//! [`build_list`] (collected), [`index_entries`] (the same layout for entries
//! made by hand), and the segment table they share.
//!
//! Entries are sorted by segment grid index; within a segment the *selectable*
//! entries come first (the lowest-rank deployed instance of each situated policy,
//! [`FLAG_SELECTABLE`]: all instances of a situated policy share its domain, so
//! Fig. 8 can only ever pick that one), then the others, each part by rank.

use super::{
    write_model, PolicyEntry, PolicyList, PolicyListHeader, WireError, FLAG_GOAL_POLICY,
    FLAG_SELECTABLE, SEGMENT_SLOTS,
};
pub use stride_core::list_source::{ListSource, SourceEntry};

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
    let policy = src.policy_definition();
    let mut header = PolicyListHeader {
        goal_y: goal.y,
        goal_z: goal.z,
        goal_ydot: goal.ydot,
        ..PolicyListHeader::default()
    };
    write_model(&mut header, policy)?;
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
