//! # stride-ipc
//!
//! Sharing the policy list with a controller process (see `docs/ARCHITECTURE.md`).
