//! # stride-online
//!
//! The incremental planner and its event runtime (see `docs/ARCHITECTURE.md`,
//! section *online*): terrain arrives as [`TerrainPatch`]es, from a limited-range
//! [`sensing::Sensor`] or from a user's own mapping pipeline; the
//! [`OnlinePlanner`] merges them into the [`known::KnownTerrain`] and updates its
//! policies, prepares graph, costs and deployment **in place**; the
//! [`runtime`] runs it behind a crossbeam event loop and publishes versioned
//! [`snapshot::PolicyList`]s.

pub mod batch;
pub mod cost;
pub mod known;
pub mod limits;
pub mod list_source;
pub mod patch;
pub mod planner;
pub mod runtime;
pub mod sensing;
pub mod snapshot;

pub use patch::{PatchError, TerrainPatch};
pub use planner::{
    FrontierMode, OnlineConfig, OnlineError, OnlinePlanner, OnlineStats, UpdateReport,
};
