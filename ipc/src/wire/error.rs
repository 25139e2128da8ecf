//! [`WireError`]: why a list cannot be built or is refused.

use thiserror::Error;

/// Why a list cannot be built or is refused.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum WireError {
    /// The header does not start with [`MAGIC`](super::MAGIC).
    #[error("not a stride policy list: magic {found:#018x}, expected {expected:#018x}")]
    BadMagic {
        /// The magic found.
        found: u64,
        /// [`MAGIC`](super::MAGIC).
        expected: u64,
    },
    /// The list was written in another layout version.
    #[error("policy list format version {found}, this reader understands {expected}")]
    FormatVersion {
        /// The version found.
        found: u32,
        /// [`FORMAT_VERSION`](super::FORMAT_VERSION).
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
    /// The header's model block does not hash to its fingerprint: the block
    /// cannot be trusted.
    #[error(
        "the header's model block hashes to {computed:#018x}, its fingerprint says {header:#018x}"
    )]
    ModelMismatch {
        /// `config_fingerprint`.
        header: u64,
        /// [`header_fingerprint`](super::header_fingerprint) of the block.
        computed: u64,
    },
    /// More templates than the header's model block holds.
    #[error("{count} templates, the header holds at most {max}")]
    TooManyTemplates {
        /// Templates given.
        count: usize,
        /// [`MAX_TEMPLATES`](super::MAX_TEMPLATES).
        max: usize,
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
    SegmentTable(TableFault),
    /// A list spans more grid slots than the header's table holds.
    #[error("the list spans {slots} segment slots, the header holds at most {max}")]
    TooManySegments {
        /// Slots needed.
        slots: i64,
        /// [`SEGMENT_SLOTS`](super::SEGMENT_SLOTS).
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

/// What is wrong with a header's segment table ([`WireError::SegmentTable`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[non_exhaustive]
pub enum TableFault {
    /// `segment_slots` above [`SEGMENT_SLOTS`](super::SEGMENT_SLOTS).
    #[error("more slots than the table holds")]
    TooManySlots,
    /// Entries, but `segment_slots` is 0.
    #[error("entries but no slots")]
    NoSlots,
    /// `half_length` is not positive and finite (with entries).
    #[error("half length not positive and finite")]
    HalfLength,
    /// `reach_lo` or `reach_hi` is not finite.
    #[error("reach not finite")]
    Reach,
    /// `slot_start[0] ≠ 0` or `slot_start[segment_slots] ≠ entry_count`.
    #[error("slot table must start at 0 and end at the count")]
    Ends,
    /// Some `slot_start[j] > slot_start[j + 1]`.
    #[error("slot starts decrease")]
    Decreasing,
    /// Some `slot_selectable_end[j]` outside `[slot_start[j], slot_start[j + 1]]`.
    #[error("a selectable end lies outside its slot")]
    SelectableEnd,
}
