//! [`ListView`]: a received list, checked ([`check_header`]), with the lookups by
//! segment the controller reads.

use super::{
    header_fingerprint, PolicyEntry, PolicyListHeader, TableFault, WireError, FORMAT_VERSION,
    MAGIC, MAX_TEMPLATES, SEGMENT_SLOTS,
};

/// A header and its entries, checked: what the controller selects on. Borrowed
/// from shared memory; nothing is copied.
#[derive(Debug, Clone, Copy)]
pub struct ListView<'a> {
    header: &'a PolicyListHeader,
    entries: &'a [PolicyEntry],
}

/// Checks what a reader must check before trusting a list: magic, format version,
/// entry size, the fingerprint against `expected_fingerprint` (`None` skips it),
/// that the model block hashes to the fingerprint ([`header_fingerprint`]),
/// the count, and the segment table (so that lookups cannot index out of range).
pub fn check_header(
    header: &PolicyListHeader,
    entries_len: usize,
    expected_fingerprint: Option<u64>,
) -> Result<(), WireError> {
    check_format(header)?;
    check_fingerprint(header, expected_fingerprint)?;
    if header.template_count as usize > MAX_TEMPLATES {
        return Err(WireError::TooManyTemplates {
            count: header.template_count as usize,
            max: MAX_TEMPLATES,
        });
    }
    if header.entry_count as usize != entries_len {
        return Err(WireError::CountMismatch {
            header: header.entry_count,
            slice: entries_len,
        });
    }
    check_segment_table(header, entries_len)
}

/// The magic, the format version and the entry size: that this is a list of
/// the layout this reader knows.
fn check_format(header: &PolicyListHeader) -> Result<(), WireError> {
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
    Ok(())
}

/// The fingerprint against `expected` (`None` skips it), then the model block
/// against the fingerprint ([`header_fingerprint`]).
fn check_fingerprint(header: &PolicyListHeader, expected: Option<u64>) -> Result<(), WireError> {
    if let Some(f) = expected {
        if header.config_fingerprint != f {
            return Err(WireError::Fingerprint {
                found: header.config_fingerprint,
                expected: f,
            });
        }
    }
    let computed = header_fingerprint(header);
    if computed != header.config_fingerprint {
        return Err(WireError::ModelMismatch {
            header: header.config_fingerprint,
            computed,
        });
    }
    Ok(())
}

/// The segment table of a list of `entries_len` entries: slot count, half
/// length, reach, and the slot starts and selectable ends nested in order, so
/// that lookups by segment cannot index out of range.
fn check_segment_table(header: &PolicyListHeader, entries_len: usize) -> Result<(), WireError> {
    let slots = header.segment_slots as usize;
    if slots > SEGMENT_SLOTS {
        return Err(WireError::SegmentTable(TableFault::TooManySlots));
    }
    if entries_len > 0 && slots == 0 {
        return Err(WireError::SegmentTable(TableFault::NoSlots));
    }
    if entries_len > 0 && !(header.half_length > 0.0 && header.half_length.is_finite()) {
        return Err(WireError::SegmentTable(TableFault::HalfLength));
    }
    if !(header.reach_lo.is_finite() && header.reach_hi.is_finite()) {
        return Err(WireError::SegmentTable(TableFault::Reach));
    }
    let table = &header.slot_start[..=slots];
    if table[0] != 0 || table[slots] != header.entry_count {
        return Err(WireError::SegmentTable(TableFault::Ends));
    }
    if table.windows(2).any(|w| w[0] > w[1]) {
        return Err(WireError::SegmentTable(TableFault::Decreasing));
    }
    let sel = &header.slot_selectable_end[..slots];
    if sel
        .iter()
        .zip(table.windows(2))
        .any(|(&e, w)| e < w[0] || e > w[1])
    {
        return Err(WireError::SegmentTable(TableFault::SelectableEnd));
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
        self.slots_within(y, y)
    }

    /// The slots `jl..=jh` of the segments whose domains can reach some world
    /// position in `[y_lo, y_hi]` (by the header's reach), if any.
    fn slots_within(&self, y_lo: f64, y_hi: f64) -> Option<(usize, usize)> {
        let h = self.header;
        if h.segment_slots == 0 || !y_lo.is_finite() || !y_hi.is_finite() {
            return None;
        }
        let two_l = 2.0 * h.half_length;
        // Segment k is centred at (k + ½)·2l; its domains span centre + [reach_lo, reach_hi].
        let lo = ((y_lo - h.reach_hi) / two_l - 0.5).floor() - 1.0;
        let hi = ((y_hi - h.reach_lo) / two_l - 0.5).ceil() + 1.0;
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

    /// The selectable entries ([`FLAG_SELECTABLE`](super::FLAG_SELECTABLE)) of [`Self::near`]: what the
    /// controller tests for an apex at `y`.
    pub fn selectable_near(&self, y: f64) -> impl Iterator<Item = &'a PolicyEntry> + 'a {
        self.selectable_within(y, y)
    }

    /// The selectable entries of the segments whose domains can reach some
    /// world position in `[y_lo, y_hi]`: what recovery tests for a box.
    pub fn selectable_within(
        &self,
        y_lo: f64,
        y_hi: f64,
    ) -> impl Iterator<Item = &'a PolicyEntry> + 'a {
        let h = self.header;
        let entries = self.entries;
        self.slots_within(y_lo, y_hi)
            .into_iter()
            .flat_map(|(jl, jh)| jl..=jh)
            .flat_map(move |j| {
                let (a, b) = (h.slot_start[j] as usize, h.slot_selectable_end[j] as usize);
                entries.get(a..b).unwrap_or(&[])
            })
    }
}
