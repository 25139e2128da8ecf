//! # stride-ipc
//!
//! Sharing the policy list with a controller process over iceoryx2 shared memory
//! (see `docs/ARCHITECTURE.md` and `docs/IPC.md`).
//!
//! - [`wire`]: the `#[repr(C)]` header and entry types, building a list from a
//!   plan, checking a received list, and the stride controller (Fig. 8) run
//!   directly on the borrowed slice.
//! - [`service`]: the iceoryx2 services (`{prefix}/policies`, `{prefix}/apex`,
//!   `{prefix}/terrain` and their wake-up events), the publisher and the
//!   subscriber with staleness tracking.
//! - [`demo`]: stand-ins for the planner and controller processes
//!   (`examples/list_publisher.rs`, `examples/list_controller.rs`), used by the
//!   fault tests in `tests/processes.rs`.

pub mod demo;
pub mod service;
pub mod wire;
