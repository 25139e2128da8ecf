//! [`IpcError`]: why an IPC operation failed; iceoryx2's own errors kept as
//! sources.
//!
//! iceoryx2 has one error type per call (about fifteen are reached here, over
//! thirty calls). Rather than a variant per call and type, a failed call is one
//! variant, [`IpcError::Iceoryx`], naming the operation ([`IceoryxOp`], typed,
//! so a caller can branch on it) and holding iceoryx2's error boxed as its
//! `source` (typed too: `downcast_ref::<PublisherCreateError>()` and so on).
//! No caller in the workspace branches on iceoryx2's reasons; they branch on the
//! stride-level variants ([`IpcError::Refused`], [`IpcError::TooManyReaders`],
//! [`IpcError::TerrainUndelivered`], …), which stay separate. As elsewhere in
//! the workspace (`Refused` shows its [`WireError`]), the message ends with the
//! source's, so a binary that prints only the top error still says why.

use std::time::Duration;

use thiserror::Error;

use super::{DEFAULT_MAX_READERS, MAX_READERS};
use crate::wire::WireError;

/// iceoryx2's error for a failed call, boxed (every iceoryx2 error type is a
/// plain `Send + Sync` enum implementing `Error`).
pub type IceoryxSource = Box<dyn std::error::Error + Send + Sync + 'static>;

/// The iceoryx2 operation an [`IpcError::Iceoryx`] failed in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum IceoryxOp {
    /// Creating a node.
    CreateNode,
    /// Listing nodes.
    ListNodes,
    /// Listing services.
    ListServices,
    /// Opening the policies service.
    OpenPolicies,
    /// Opening an event service.
    OpenEvent,
    /// Opening the apex service.
    OpenApex,
    /// Opening the terrain service.
    OpenTerrain,
    /// Notifying.
    Notify,
    /// Creating the policies publisher.
    CreatePoliciesPublisher,
    /// Creating the list notifier.
    CreateListNotifier,
    /// Loaning a list sample.
    LoanList,
    /// Sending a list.
    SendList,
    /// Updating connections.
    UpdateConnections,
    /// Creating the policies subscriber.
    CreatePoliciesSubscriber,
    /// Creating the list listener.
    CreateListListener,
    /// Creating the hello notifier.
    CreateHelloNotifier,
    /// Reading list events.
    ReadListEvents,
    /// Waiting for list events.
    WaitListEvents,
    /// Receiving a list.
    ReceiveList,
    /// Creating the apex publisher.
    CreateApexPublisher,
    /// Creating the terrain publisher.
    CreateTerrainPublisher,
    /// Creating the wake notifier.
    CreateWakeNotifier,
    /// Sending an apex.
    SendApex,
    /// Sending a terrain patch.
    SendTerrain,
    /// Creating the apex subscriber.
    CreateApexSubscriber,
    /// Creating the terrain subscriber.
    CreateTerrainSubscriber,
    /// Creating the wake listener.
    CreateWakeListener,
    /// Reading wake events.
    ReadWakeEvents,
    /// Waiting for wake events.
    WaitWakeEvents,
    /// Receiving an apex.
    ReceiveApex,
    /// Receiving a terrain patch.
    ReceiveTerrain,
}

impl std::fmt::Display for IceoryxOp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            IceoryxOp::CreateNode => "creating a node",
            IceoryxOp::ListNodes => "listing nodes",
            IceoryxOp::ListServices => "listing services",
            IceoryxOp::OpenPolicies => "opening the policies service",
            IceoryxOp::OpenEvent => "opening an event service",
            IceoryxOp::OpenApex => "opening the apex service",
            IceoryxOp::OpenTerrain => "opening the terrain service",
            IceoryxOp::Notify => "notifying",
            IceoryxOp::CreatePoliciesPublisher => "creating the policies publisher",
            IceoryxOp::CreateListNotifier => "creating the list notifier",
            IceoryxOp::LoanList => "loaning a list sample",
            IceoryxOp::SendList => "sending a list",
            IceoryxOp::UpdateConnections => "updating connections",
            IceoryxOp::CreatePoliciesSubscriber => "creating the policies subscriber",
            IceoryxOp::CreateListListener => "creating the list listener",
            IceoryxOp::CreateHelloNotifier => "creating the hello notifier",
            IceoryxOp::ReadListEvents => "reading list events",
            IceoryxOp::WaitListEvents => "waiting for list events",
            IceoryxOp::ReceiveList => "receiving a list",
            IceoryxOp::CreateApexPublisher => "creating the apex publisher",
            IceoryxOp::CreateTerrainPublisher => "creating the terrain publisher",
            IceoryxOp::CreateWakeNotifier => "creating the wake notifier",
            IceoryxOp::SendApex => "sending an apex",
            IceoryxOp::SendTerrain => "sending a terrain patch",
            IceoryxOp::CreateApexSubscriber => "creating the apex subscriber",
            IceoryxOp::CreateTerrainSubscriber => "creating the terrain subscriber",
            IceoryxOp::CreateWakeListener => "creating the wake listener",
            IceoryxOp::ReadWakeEvents => "reading wake events",
            IceoryxOp::WaitWakeEvents => "waiting for wake events",
            IceoryxOp::ReceiveApex => "receiving an apex",
            IceoryxOp::ReceiveTerrain => "receiving a terrain patch",
        })
    }
}

/// Why an IPC operation failed.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum IpcError {
    /// A service or node name iceoryx2 refuses (the prefix makes it too long
    /// or gives it characters iceoryx2 does not allow).
    #[error("invalid iceoryx2 name {name:?}: {source}")]
    Name {
        /// The name.
        name: String,
        /// iceoryx2's `ServiceNameError` or `SemanticStringError`.
        #[source]
        source: IceoryxSource,
    },
    /// An iceoryx2 call failed.
    #[error("iceoryx2: {op} failed: {source}")]
    Iceoryx {
        /// What was attempted.
        op: IceoryxOp,
        /// iceoryx2's own error for that call (`NodeCreationFailure`,
        /// `PublisherCreateError`, `LoanError`, `SendError`, …), kept whole:
        /// downcast it to branch on iceoryx2's reason.
        #[source]
        source: IceoryxSource,
    },
    /// A received list was refused; the previously held list (if any) is kept.
    #[error("policy list refused: {0}")]
    Refused(#[from] WireError),
    /// A terrain patch with more regions than [`PATCH_REGIONS`](super::PATCH_REGIONS).
    #[error("a terrain patch holds at most {max} regions, got {got}")]
    PatchTooLarge {
        /// Regions given.
        got: usize,
        /// [`PATCH_REGIONS`](super::PATCH_REGIONS).
        max: usize,
    },
    /// The policies service has all the readers it admits.
    #[error("the policies service '{service}' admits at most {max} readers and has them all; start `stride planner` with a larger --max-readers (at most {limit})", limit = MAX_READERS)]
    TooManyReaders {
        /// The service.
        service: String,
        /// Readers it admits.
        max: usize,
    },
    /// The policies service has all the nodes it admits (readers, planners).
    #[error("the policies service '{service}' has all the processes it admits (twice its readers, plus 4); start `stride planner` with a larger --max-readers (at most {limit})", limit = MAX_READERS)]
    TooManyNodes {
        /// The service.
        service: String,
    },
    /// The policies service exists (opened first by a reader) with room for
    /// fewer readers than asked for.
    #[error("the policies service '{service}' already exists with room for fewer than {asked} readers (a controller started before the planner creates it for {default}); start the planner first, or with --max-readers {default}", default = DEFAULT_MAX_READERS)]
    ReadersUnavailable {
        /// The service.
        service: String,
        /// Readers asked for.
        asked: usize,
    },
    /// `IpcOptions::max_readers` out of range.
    #[error("max readers must be in 1..={max}, got {got}")]
    ReadersOutOfRange {
        /// Asked for.
        got: usize,
        /// [`MAX_READERS`].
        max: usize,
    },
    /// The planner did not take a terrain patch for [`TERRAIN_SEND_PATIENCE`](super::TERRAIN_SEND_PATIENCE)
    /// (its buffer of [`TERRAIN_BUFFER`](super::TERRAIN_BUFFER) stayed full): the patch is not delivered.
    #[error("a terrain patch was not delivered: the planner's buffer of {buffer} patches stayed full for {patience:?} (planner busy or gone)")]
    TerrainUndelivered {
        /// [`TERRAIN_BUFFER`](super::TERRAIN_BUFFER).
        buffer: usize,
        /// [`TERRAIN_SEND_PATIENCE`](super::TERRAIN_SEND_PATIENCE).
        patience: Duration,
    },
}

/// Wraps iceoryx2's error `e` of operation `op`.
pub(super) fn ice<E: std::error::Error + Send + Sync + 'static>(
    op: IceoryxOp,
) -> impl FnOnce(E) -> IpcError {
    move |e| IpcError::Iceoryx {
        op,
        source: Box::new(e),
    }
}
