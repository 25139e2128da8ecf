//! The policy list as it lies in shared memory: a [`PolicyListHeader`] (the
//! iceoryx2 user header) followed by a slice of [`PolicyEntry`] (the payload).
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
//! - [`layout`] — the `#[repr(C)]` types, constants and flags;
//! - [`model`] — [`write_model`]: the header's model block (parameters,
//!   template ranges) a reader in another language needs;
//! - [`fingerprint`] — [`config_fingerprint`], [`header_fingerprint`];
//! - [`build`] — lists from a planner ([`ListSource`], [`prepare_list`],
//!   [`build_list`], [`index_entries`]);
//! - [`synthetic`] — [`synthetic_list`], the transport's test fixture;
//! - [`view`] — [`ListView`], [`check_header`];
//! - [`controller`] — [`ListController`] and [`SharedList`]: the borrowed slice as
//!   core's `DeployedList`, so Fig. 8 and recovery run on it unchanged;
//! - [`error`] — [`WireError`].

pub mod build;
pub mod controller;
pub mod error;
pub mod fingerprint;
pub mod layout;
pub mod model;
pub mod synthetic;
pub mod view;

pub use build::{build_list, index_entries, prepare_list, ListSource, PreparedList, SourceEntry};
pub use controller::{ListController, SharedList};
pub use error::{TableFault, WireError};
pub use fingerprint::{config_fingerprint, header_fingerprint};
pub use layout::{
    PolicyEntry, PolicyList, PolicyListHeader, TemplateRanges, FLAG_GOAL_POLICY, FLAG_SELECTABLE,
    FORMAT_VERSION, MAGIC, MAX_TEMPLATES, SEGMENT_SLOTS,
};
pub use model::write_model;
pub use synthetic::synthetic_list;
pub use view::{check_header, ListView};
