//! # stride-online
//!
//! The incremental planner and its event runtime (see `docs/ARCHITECTURE.md`).
