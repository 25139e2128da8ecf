//! The iceoryx2 services between the planner and the controller.
//!
//! | service | pattern | direction | payload |
//! |---|---|---|---|
//! | `{prefix}/policies` | publish–subscribe, history 1 | planner → controller | `[PolicyEntry]`, user header [`PolicyListHeader`] |
//! | `{prefix}/policies/ready` | event | planner → controller | [`EVENT_LIST`], [`EVENT_HEARTBEAT`] |
//! | `{prefix}/apex` | publish–subscribe | controller → planner | [`ApexMsg`] |
//! | `{prefix}/terrain` | publish–subscribe | sensor → planner | [`TerrainPatchMsg`] |
//! | `{prefix}/planner/wake` | event | controller, sensor → planner | [`EVENT_HELLO`], [`EVENT_APEX`], [`EVENT_TERRAIN`] |
//!
//! Both sides block on their listener (alone, or attached to an iceoryx2
//! `WaitSet`) instead of polling.
//!
//! iceoryx2 delivers the history (the current list) to a subscriber that joins
//! late only when the *publisher* updates its connections. A new
//! [`PolicySubscriber`] therefore sends [`EVENT_HELLO`] on `{prefix}/planner/wake`;
//! the planner answers with [`PolicyPublisher::update_connections`], which
//! delivers the list and wakes the subscriber.
//!
//! List versions: [`PolicyPublisher::publish`] stamps `max(previous + 1, now in ns
//! since the UNIX epoch)`, so versions strictly increase within a planner's life
//! and a restarted planner continues above its predecessor (as long as the wall
//! clock does not step back and the predecessor published less than one list per
//! nanosecond on average). A subscriber drops a list whose version is not above
//! the one it holds from the same publisher; a list from a new publisher is
//! accepted whatever its version.
//!
//! Nodes are created with iceoryx2's default configuration (no configuration
//! file is looked up, so no "no config file" warning) unless the options carry
//! another. Nodes are named `{prefix}/{role}`; every node first removes the stale
//! resources of dead nodes (processes killed with SIGKILL) of its prefix
//! ([`IpcOptions::cleanup_dead_nodes`]); the default options leave other
//! applications' dead nodes alone.

use std::fmt::Debug;
use std::rc::Rc;
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use iceoryx2::config::Config;
use iceoryx2::node::{Node, NodeBuilder, NodeState, NodeView};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::port::{BackpressureAction, BackpressureInfo, SendError};
use iceoryx2::prelude::{
    AllocationStrategy, CallbackProgression, EventId, LogLevel, NodeName, PortFactory, ServiceName,
    ZeroCopySend,
};
use iceoryx2::sample::Sample;
use iceoryx2::service::ipc;
use stride_core::model::Apex;
use stride_core::terrain::Region;

mod error;
use error::ice;
pub use error::{IceoryxOp, IceoryxSource, IpcError};

use crate::wire::{check_header, ListView, PolicyEntry, PolicyList, PolicyListHeader, WireError};

/// The iceoryx2 service flavour used: inter-process, single-threaded ports.
pub type Ipc = ipc::Service;

/// The default service-name prefix.
pub const DEFAULT_PREFIX: &str = "stride";

/// Event on `{prefix}/policies/ready`: a new list was sent (or delivered as history).
pub const EVENT_LIST: usize = 1;
/// Event on `{prefix}/policies/ready`: the planner is alive (no new list).
pub const EVENT_HEARTBEAT: usize = 2;
/// Event on `{prefix}/planner/wake`: a controller joined and wants the current list.
pub const EVENT_HELLO: usize = 1;
/// Event on `{prefix}/planner/wake`: an apex state was sent.
pub const EVENT_APEX: usize = 2;
/// Event on `{prefix}/planner/wake`: a terrain patch was sent.
pub const EVENT_TERRAIN: usize = 3;

/// Regions a [`TerrainPatchMsg`] holds at most.
pub const PATCH_REGIONS: usize = 64;

/// Readers (`PolicySubscriber`s) the `{prefix}/policies` service admits unless
/// `IpcOptions::max_readers` says otherwise (`stride planner --max-readers`).
pub const DEFAULT_MAX_READERS: usize = 4;

/// Most readers `IpcOptions::max_readers` may ask for. The publisher
/// preallocates about three list samples per reader (its buffer and borrowed
/// samples) in shared memory, each as large as the longest list; 64 readers of a
/// 10 000-entry list (184 B an entry) need about 350 MB.
pub const MAX_READERS: usize = 64;

/// Patches `{prefix}/terrain` buffers for the planner. A sender whose patch finds
/// the buffer full waits for the planner to take some (back-pressure, nothing is
/// dropped), up to [`TERRAIN_SEND_PATIENCE`].
pub const TERRAIN_BUFFER: usize = 256;

/// How long a terrain sender waits for room in a full [`TERRAIN_BUFFER`] before
/// the send fails with [`IpcError::TerrainUndelivered`]: longer than the
/// planner's longest update of one batch (a 50 m patch, the online crate's
/// `limits::MAX_PATCH_LENGTH`, takes about 3 s), short enough that a planner that
/// died without cleaning up does not stop the robot side for long.
pub const TERRAIN_SEND_PATIENCE: Duration = Duration::from_secs(5);

/// Where the services live and how nodes are made.
#[derive(Debug, Clone)]
pub struct IpcOptions {
    /// Service-name prefix (default [`DEFAULT_PREFIX`]); distinct prefixes are
    /// independent sets of services.
    pub prefix: String,
    /// iceoryx2 configuration of the nodes (default: iceoryx2's defaults, with no
    /// configuration file looked up).
    pub config: Config,
    /// Readers the policies service admits when this side creates it (default
    /// [`DEFAULT_MAX_READERS`], at most [`MAX_READERS`]); a planner also requires
    /// it of an existing service.
    pub max_readers: usize,
}

impl Default for IpcOptions {
    /// Prefix [`DEFAULT_PREFIX`]; iceoryx2's default configuration except that
    /// creating or dropping a node does not clean up *every* dead node on the
    /// machine: nodes clean up the dead nodes of their own prefix
    /// ([`IpcOptions::node`]), so a stride deployment does not remove other
    /// applications' iceoryx2 resources. (Opening a service still cleans up the
    /// dead nodes registered with that service, iceoryx2's
    /// `cleanup_dead_nodes_on_open`.)
    fn default() -> Self {
        let mut config = Config::default();
        config.global.node.cleanup_dead_nodes_on_creation = false;
        config.global.node.cleanup_dead_nodes_on_destruction = false;
        IpcOptions {
            prefix: DEFAULT_PREFIX.to_string(),
            config,
            max_readers: DEFAULT_MAX_READERS,
        }
    }
}

impl IpcOptions {
    /// Options with service prefix `prefix`.
    pub fn with_prefix(prefix: impl Into<String>) -> Self {
        IpcOptions {
            prefix: prefix.into(),
            ..IpcOptions::default()
        }
    }

    fn name(&self, suffix: &str) -> Result<ServiceName, IpcError> {
        let s = format!("{}/{suffix}", self.prefix);
        ServiceName::new(&s).map_err(|e| IpcError::Name {
            name: s.clone(),
            source: Box::new(e),
        })
    }

    /// `{prefix}/policies`.
    pub fn policies(&self) -> String {
        format!("{}/policies", self.prefix)
    }

    /// Creates a node named `{prefix}/{role}`, after removing the stale resources
    /// of dead nodes of this prefix ([`Self::cleanup_dead_nodes`]). Returns the
    /// node and how many dead nodes of this prefix were removed.
    pub fn node(&self, role: &str) -> Result<(Node<Ipc>, usize), IpcError> {
        let removed = self.cleanup_dead_nodes()?.removed;
        let name = format!("{}/{role}", self.prefix);
        let node_name = NodeName::new(&name).map_err(|e| IpcError::Name {
            name: name.clone(),
            source: Box::new(e),
        })?;
        let node = NodeBuilder::new()
            .name(&node_name)
            .config(&self.config)
            .create::<Ipc>()
            .map_err(ice(IceoryxOp::CreateNode))?;
        Ok((node, removed))
    }

    fn is_ours(&self, details: &Option<iceoryx2::node::NodeDetails>) -> bool {
        details.as_ref().is_some_and(|d| {
            d.name()
                .as_str()
                .strip_prefix(self.prefix.as_str())
                .is_some_and(|rest| rest.starts_with('/'))
        })
    }

    /// Names of the nodes of this prefix whose process died without cleaning up
    /// (e.g. killed with SIGKILL).
    pub fn dead_nodes(&self) -> Result<Vec<String>, IpcError> {
        let mut out = Vec::new();
        Node::<Ipc>::list(&self.config, |state| {
            if let NodeState::Dead(view) = &state {
                if self.is_ours(view.details()) {
                    let name = view.details().as_ref().map(|d| d.name().to_string());
                    out.push(name.unwrap_or_default());
                }
            }
            CallbackProgression::Continue
        })
        .map_err(ice(IceoryxOp::ListNodes))?;
        Ok(out)
    }

    /// Names of the services of this prefix that exist (none once every
    /// process using them has left cleanly).
    pub fn services(&self) -> Result<Vec<String>, IpcError> {
        use iceoryx2::prelude::Service as _;
        let mut out = Vec::new();
        let mine = format!("{}/", self.prefix);
        Ipc::list(&self.config, |d| {
            let name = d.static_details.name().as_str().to_string();
            if name.starts_with(&mine) {
                out.push(name);
            }
            CallbackProgression::Continue
        })
        .map_err(ice(IceoryxOp::ListServices))?;
        Ok(out)
    }

    /// Removes the stale resources (shared memory, ports, node records) of the
    /// dead nodes of this prefix.
    pub fn cleanup_dead_nodes(&self) -> Result<Cleanup, IpcError> {
        let mut dead = Vec::new();
        Node::<Ipc>::list(&self.config, |state| {
            if let NodeState::Dead(view) = state {
                if self.is_ours(view.details()) {
                    dead.push(view);
                }
            }
            CallbackProgression::Continue
        })
        .map_err(ice(IceoryxOp::ListNodes))?;
        let mut c = Cleanup::default();
        for view in dead {
            match view.try_remove_stale_resources() {
                Ok(()) => c.removed += 1,
                Err(_) => c.failed += 1,
            }
        }
        Ok(c)
    }
}

/// What [`IpcOptions::cleanup_dead_nodes`] did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Cleanup {
    /// Dead nodes whose resources were removed.
    pub removed: usize,
    /// Dead nodes that could not be removed (permissions, or another process is
    /// removing them).
    pub failed: usize,
}

/// Sets iceoryx2's log level to `Error` unless `IOX2_LOG_LEVEL` says otherwise:
/// keeps iceoryx2's warnings (e.g. a dead node seen before its cleanup) off the
/// console of a controller process.
pub fn quiet_logs() {
    iceoryx2::prelude::set_log_level_from_env_or(LogLevel::Error);
}

/// Nanoseconds since the UNIX epoch (0 if the clock is before it).
pub fn now_ns() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX))
}

type PoliciesFactory = iceoryx2::service::port_factory::publish_subscribe::PortFactory<
    Ipc,
    [PolicyEntry],
    PolicyListHeader,
>;
type EventFactory = iceoryx2::service::port_factory::event::PortFactory<Ipc>;

/// Opens `{prefix}/policies`. A reader opens whatever exists (admitting however
/// many readers its creator chose) and creates it only if it does not exist; the
/// planner opens or creates it and requires room for `o.max_readers` readers.
fn policies_service(
    node: &Node<Ipc>,
    o: &IpcOptions,
    reader: bool,
) -> Result<PoliciesFactory, IpcError> {
    use iceoryx2::service::builder::publish_subscribe::PublishSubscribeOpenError as Open;
    use iceoryx2::service::builder::publish_subscribe::PublishSubscribeOpenOrCreateError as OpenOrCreate;
    if !(1..=MAX_READERS).contains(&o.max_readers) {
        return Err(IpcError::ReadersOutOfRange {
            got: o.max_readers,
            max: MAX_READERS,
        });
    }
    let name = o.name("policies")?;
    let base = || {
        node.service_builder(&name)
            .publish_subscribe::<[PolicyEntry]>()
            .user_header::<PolicyListHeader>()
            .history_size(1)
            .subscriber_max_buffer_size(1)
            .subscriber_max_borrowed_samples(2)
            .enable_safe_overflow(true)
            .max_publishers(2)
    };
    if reader {
        match base().open() {
            Ok(f) => return Ok(f),
            Err(Open::DoesNotExist) => {}
            Err(Open::ExceedsMaxNumberOfNodes) => {
                return Err(IpcError::TooManyNodes {
                    service: o.policies(),
                })
            }
            Err(e) => return Err(ice(IceoryxOp::OpenPolicies)(e)),
        }
    }
    base()
        .max_subscribers(o.max_readers)
        // The planner, a restarted one while the dead one is cleaned up, the
        // readers, and readers turned away (a node counts before its port is
        // refused): twice the readers plus 4, so a reader too many is told so.
        .max_nodes(2 * o.max_readers + 4)
        .open_or_create()
        .map_err(|e| match e {
            OpenOrCreate::PublishSubscribeOpenError(
                Open::DoesNotSupportRequestedAmountOfSubscribers
                | Open::DoesNotSupportRequestedAmountOfNodes,
            ) if !reader => IpcError::ReadersUnavailable {
                service: o.policies(),
                asked: o.max_readers,
            },
            e => ice(IceoryxOp::OpenPolicies)(e),
        })
}

fn event_service(node: &Node<Ipc>, o: &IpcOptions, suffix: &str) -> Result<EventFactory, IpcError> {
    node.service_builder(&o.name(suffix)?)
        .event()
        .open_or_create()
        .map_err(ice(IceoryxOp::OpenEvent))
}

fn notify(n: &Notifier<Ipc>, id: usize) -> Result<(), IpcError> {
    n.notify_with_custom_event_id(EventId::new(id))
        .map(|_| ())
        .map_err(ice(IceoryxOp::Notify))
}

/// The planner's end of `{prefix}/policies`.
pub struct PolicyPublisher {
    publisher: Publisher<Ipc, [PolicyEntry], PolicyListHeader>,
    ready: Notifier<Ipc>,
    last_version: u64,
    terminated: bool,
    _services: (PoliciesFactory, EventFactory),
    node: Node<Ipc>,
}

impl Debug for PolicyPublisher {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PolicyPublisher")
            .field("last_version", &self.last_version)
            .finish_non_exhaustive()
    }
}

impl PolicyPublisher {
    /// Opens (or creates) the services and a publisher on them, in a new node
    /// named `{prefix}/planner`.
    pub fn new(o: &IpcOptions) -> Result<Self, IpcError> {
        let (node, _) = o.node("planner")?;
        let policies = policies_service(&node, o, false)?;
        let ready_service = event_service(&node, o, "policies/ready")?;
        let publisher = policies
            .publisher_builder()
            .initial_max_slice_len(1024)
            .allocation_strategy(AllocationStrategy::PowerOfTwo)
            .create()
            .map_err(ice(IceoryxOp::CreatePoliciesPublisher))?;
        let ready = ready_service
            .notifier_builder()
            .create()
            .map_err(ice(IceoryxOp::CreateListNotifier))?;
        Ok(PolicyPublisher {
            publisher,
            ready,
            last_version: 0,
            terminated: false,
            _services: (policies, ready_service),
            node,
        })
    }

    /// Whether SIGTERM or SIGINT arrived, now or at an earlier call, as
    /// iceoryx2's signal handler reports it (`Node::wait`). iceoryx2 installs its
    /// handler on the first check and *consumes* a signal when it reports it, so
    /// the answer is kept: a check after a signal interrupted a wait, then
    /// another, both say so. Call it once before announcing readiness.
    pub fn termination_requested(&mut self) -> bool {
        self.terminated = self.terminated || self.node.wait(Duration::ZERO).is_err();
        self.terminated
    }

    /// Publishes `list` with the next version and the current time, wakes the
    /// subscribers, and returns the version.
    pub fn publish(&mut self, list: &PolicyList) -> Result<u64, IpcError> {
        let version = self.last_version.saturating_add(1).max(now_ns());
        let mut header = list.header;
        header.list_version = version;
        header.stamp_ns = now_ns();
        header.entry_count = u32::try_from(list.entries.len())
            .map_err(|_| WireError::TooManyEntries(list.entries.len()))?;
        let sample = self
            .publisher
            .loan_slice_uninit(list.entries.len())
            .map_err(ice(IceoryxOp::LoanList))?;
        let mut sample = sample.write_from_slice(&list.entries);
        *sample.user_header_mut() = header;
        sample.send().map_err(ice(IceoryxOp::SendList))?;
        self.last_version = version;
        notify(&self.ready, EVENT_LIST)?;
        Ok(version)
    }

    /// Publishes a list of `n` entries built directly in the loaned shared-memory
    /// sample: `entry(i)` is called once for every `i < n`, in order, and writes
    /// straight into the sample, so no list exists in process memory and nothing
    /// is copied afterwards. The header's version and stamp are set after the
    /// entries are written (the stamp is when the list became ready), then the
    /// sample is sent and the subscribers woken. Returns the version.
    pub fn publish_from_fn(
        &mut self,
        header: &PolicyListHeader,
        n: usize,
        entry: impl FnMut(usize) -> PolicyEntry,
    ) -> Result<u64, IpcError> {
        let count = u32::try_from(n).map_err(|_| WireError::TooManyEntries(n))?;
        let sample = self
            .publisher
            .loan_slice_uninit(n)
            .map_err(ice(IceoryxOp::LoanList))?;
        let mut sample = sample.write_from_fn(entry);
        let version = self.last_version.saturating_add(1).max(now_ns());
        let h = sample.user_header_mut();
        *h = *header;
        h.list_version = version;
        h.entry_count = count;
        h.stamp_ns = now_ns();
        sample.send().map_err(ice(IceoryxOp::SendList))?;
        self.last_version = version;
        notify(&self.ready, EVENT_LIST)?;
        Ok(version)
    }

    /// Publishes a [`crate::wire::PreparedList`], writing its entries straight into
    /// the loaned sample ([`PolicyPublisher::publish_from_fn`]).
    pub fn publish_prepared(
        &mut self,
        list: &crate::wire::PreparedList<'_>,
    ) -> Result<u64, IpcError> {
        self.publish_from_fn(&list.header, list.len(), |i| list.entry(i))
    }

    /// Connects subscribers that joined since the last send and delivers them the
    /// current list (history 1), then wakes them. Call on [`EVENT_HELLO`].
    pub fn update_connections(&self) -> Result<(), IpcError> {
        self.publisher
            .update_connections()
            .map_err(ice(IceoryxOp::UpdateConnections))?;
        notify(&self.ready, EVENT_LIST)
    }

    /// Tells the subscribers the planner is alive without a new list; call it
    /// more often than the controllers' staleness deadline.
    pub fn heartbeat(&self) -> Result<(), IpcError> {
        notify(&self.ready, EVENT_HEARTBEAT)
    }

    /// The version of the last list published (0 before the first).
    pub fn last_version(&self) -> u64 {
        self.last_version
    }

    /// The node the publisher lives in.
    pub fn node(&self) -> &Node<Ipc> {
        &self.node
    }
}

/// The controller's end of `{prefix}/policies`: holds the newest accepted list
/// (the shared-memory sample itself, borrowed, never copied) and tracks how long
/// the planner has been silent.
pub struct PolicySubscriber {
    current: Option<Sample<Ipc, [PolicyEntry], PolicyListHeader>>,
    subscriber: Subscriber<Ipc, [PolicyEntry], PolicyListHeader>,
    listener: Rc<Listener<Ipc>>,
    hello: Notifier<Ipc>,
    fingerprint: Option<u64>,
    stale_after: Duration,
    last_heard: Option<Instant>,
    refused: u64,
    _services: (PoliciesFactory, EventFactory, EventFactory),
    node: Node<Ipc>,
}

impl Debug for PolicySubscriber {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PolicySubscriber")
            .field("version", &self.version())
            .field("fingerprint", &self.fingerprint)
            .field("stale_after", &self.stale_after)
            .finish_non_exhaustive()
    }
}

impl PolicySubscriber {
    /// Subscribes (in a new node named `{prefix}/controller`) and asks the planner,
    /// if one runs, for the current list. Lists whose fingerprint differs from
    /// `fingerprint` are refused (`None` accepts any); the list is stale when
    /// nothing was heard from the planner for `stale_after`.
    pub fn new(
        o: &IpcOptions,
        fingerprint: Option<u64>,
        stale_after: Duration,
    ) -> Result<Self, IpcError> {
        let (node, _) = o.node("controller")?;
        let policies = policies_service(&node, o, true)?;
        let ready_service = event_service(&node, o, "policies/ready")?;
        let wake_service = event_service(&node, o, "planner/wake")?;
        let subscriber =
            policies.subscriber_builder().create().map_err(|e| {
                match e {
            iceoryx2::port::subscriber::SubscriberCreateError::ExceedsMaxSupportedSubscribers => {
                IpcError::TooManyReaders {
                    service: o.policies(),
                    max: policies.static_config().max_subscribers(),
                }
            }
            e => ice(IceoryxOp::CreatePoliciesSubscriber)(e),
        }
            })?;
        let listener = ready_service
            .listener_builder()
            .create()
            .map_err(ice(IceoryxOp::CreateListListener))?;
        let hello = wake_service
            .notifier_builder()
            .create()
            .map_err(ice(IceoryxOp::CreateHelloNotifier))?;
        notify(&hello, EVENT_HELLO)?;
        Ok(PolicySubscriber {
            current: None,
            subscriber,
            listener: Rc::new(listener),
            hello,
            fingerprint,
            stale_after,
            last_heard: None,
            refused: 0,
            _services: (policies, ready_service, wake_service),
            node,
        })
    }

    /// Asks the planner again for the current list ([`EVENT_HELLO`]).
    pub fn request_current(&self) -> Result<(), IpcError> {
        notify(&self.hello, EVENT_HELLO)
    }

    /// Takes what has arrived without blocking. Returns the version of a newly
    /// accepted list, `None` if there is none; a refused list gives
    /// [`IpcError::Refused`] and leaves the held list in place.
    pub fn poll(&mut self) -> Result<Option<u64>, IpcError> {
        let mut heard = false;
        self.listener
            .try_wait(|_| heard = true)
            .map_err(ice(IceoryxOp::ReadListEvents))?;
        if heard {
            self.last_heard = Some(Instant::now());
        }
        self.take_samples()
    }

    /// Waits up to `timeout` for a list or a heartbeat, then [`Self::poll`]s.
    pub fn wait(&mut self, timeout: Duration) -> Result<Option<u64>, IpcError> {
        if let Some(v) = self.poll()? {
            return Ok(Some(v));
        }
        let mut heard = false;
        self.listener
            .timed_wait(|_| heard = true, timeout)
            .map_err(ice(IceoryxOp::WaitListEvents))?;
        if heard {
            self.last_heard = Some(Instant::now());
        }
        self.take_samples()
    }

    fn take_samples(&mut self) -> Result<Option<u64>, IpcError> {
        let mut accepted = None;
        let mut refused = None;
        while let Some(sample) = self
            .subscriber
            .receive()
            .map_err(ice(IceoryxOp::ReceiveList))?
        {
            let h = sample.user_header();
            if let Err(e) = check_header(h, sample.payload().len(), self.fingerprint) {
                self.refused += 1;
                refused = Some(e);
                continue;
            }
            let v = h.list_version;
            if let Some(cur) = &self.current {
                if cur.origin() == sample.origin() && v <= cur.user_header().list_version {
                    continue;
                }
            }
            self.current = Some(sample);
            self.last_heard = Some(Instant::now());
            accepted = Some(v);
        }
        match (accepted, refused) {
            (None, Some(e)) => Err(IpcError::Refused(e)),
            (a, _) => Ok(a),
        }
    }

    /// The held list, borrowed from shared memory.
    pub fn latest(&self) -> Option<(&PolicyListHeader, &[PolicyEntry])> {
        self.current
            .as_ref()
            .map(|s| (s.user_header(), s.payload()))
    }

    /// The held list as a [`ListView`], for selection (checked once, when it
    /// was accepted; this costs nothing).
    pub fn view(&self) -> Option<ListView<'_>> {
        let (h, e) = self.latest()?;
        Some(ListView::checked(h, e))
    }

    /// Version of the held list.
    pub fn version(&self) -> Option<u64> {
        self.latest().map(|(h, _)| h.list_version)
    }

    /// Time since the planner was last heard from (a list or a heartbeat).
    pub fn silence(&self) -> Option<Duration> {
        self.last_heard.map(|t| t.elapsed())
    }

    /// Whether the planner has been silent for longer than the deadline (or was
    /// never heard from).
    pub fn is_stale(&self) -> bool {
        self.silence().is_none_or(|d| d > self.stale_after)
    }

    /// How many received lists were refused.
    pub fn refused(&self) -> u64 {
        self.refused
    }

    /// The listener woken by new lists and heartbeats, to attach to a `WaitSet`
    /// (shared, so that the subscriber stays free to [`Self::poll`] while the
    /// `WaitSet` borrows the listener). Events the `WaitSet` reports are left in
    /// the listener for [`Self::poll`] to consume.
    pub fn listener(&self) -> Rc<Listener<Ipc>> {
        Rc::clone(&self.listener)
    }

    /// The node the subscriber lives in.
    pub fn node(&self) -> &Node<Ipc> {
        &self.node
    }
}

/// An apex state the controller reports to the planner, in one of two kinds:
///
/// - a **request** (`policy_id` 0, `list_version` 0), sent on reaching the apex
///   and again after every silent wait, before the controller selects: the
///   planner plans for it and answers with a list;
/// - a **selection report** (`policy_id` ≠ 0), sent once the controller has
///   selected at that apex: the policy selected and the version of the list it
///   was selected from. The planner does not plan on it
///   ([`Inbound::selections`]). An apex where nothing was selected has no report.
///
/// `PolicyId::to_bits` is never 0 (slotmap versions of live keys are odd), so
/// 0 means none.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("stride::ApexMsg")]
pub struct ApexMsg {
    /// When the apex was reached, ns since the UNIX epoch.
    pub stamp_ns: u64,
    /// Version of the list the policy was selected from (0 in a request).
    pub list_version: u64,
    /// `PolicyId::to_bits` of the policy selected at this apex (0: a request,
    /// nothing selected yet).
    pub policy_id: u64,
    /// Apex `y`, m.
    pub y: f64,
    /// Apex `z` (world height), m.
    pub z: f64,
    /// Apex `ẏ`, m/s.
    pub ydot: f64,
}

impl ApexMsg {
    /// Whether this is a selection report rather than a request.
    pub fn is_selection(&self) -> bool {
        self.policy_id != 0
    }

    /// The apex.
    pub fn apex(&self) -> Apex {
        Apex::new(self.y, self.z, self.ydot)
    }
}

/// One flat region of a terrain patch.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[type_name("stride::PatchRegion")]
pub struct PatchRegion {
    /// Left end, m.
    pub from: f64,
    /// Right end, m.
    pub to: f64,
    /// Ground height, m.
    pub height: f64,
}

/// Terrain revealed over `[from, to]`: up to [`PATCH_REGIONS`] regions.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("stride::TerrainPatchMsg")]
pub struct TerrainPatchMsg {
    /// When sensed, ns since the UNIX epoch.
    pub stamp_ns: u64,
    /// Left end of the sensed window, m.
    pub from: f64,
    /// Right end of the sensed window, m.
    pub to: f64,
    /// Regions in use.
    pub count: u32,
    /// Zero.
    pub reserved: u32,
    /// The regions; only the first `count` are meaningful.
    pub regions: [PatchRegion; PATCH_REGIONS],
}

impl Default for TerrainPatchMsg {
    fn default() -> Self {
        TerrainPatchMsg {
            stamp_ns: 0,
            from: 0.0,
            to: 0.0,
            count: 0,
            reserved: 0,
            regions: [PatchRegion::default(); PATCH_REGIONS],
        }
    }
}

impl TerrainPatchMsg {
    /// A patch of the window `[from, to]` holding `regions`.
    pub fn new(from: f64, to: f64, regions: &[Region]) -> Result<Self, IpcError> {
        if regions.len() > PATCH_REGIONS {
            return Err(IpcError::PatchTooLarge {
                got: regions.len(),
                max: PATCH_REGIONS,
            });
        }
        let mut m = TerrainPatchMsg {
            stamp_ns: now_ns(),
            from,
            to,
            count: regions.len() as u32,
            ..TerrainPatchMsg::default()
        };
        for (slot, r) in m.regions.iter_mut().zip(regions) {
            *slot = PatchRegion {
                from: r.from,
                to: r.to,
                height: r.height,
            };
        }
        Ok(m)
    }

    /// The regions in use, or [`IpcError::PatchTooLarge`] if `count` says more
    /// than [`PATCH_REGIONS`] (a malformed message: the receiver refuses it
    /// rather than guess which regions were meant).
    pub fn checked_regions(&self) -> Result<Vec<Region>, IpcError> {
        let got = self.count as usize;
        if got > PATCH_REGIONS {
            return Err(IpcError::PatchTooLarge {
                got,
                max: PATCH_REGIONS,
            });
        }
        Ok(self.regions())
    }

    /// The regions in use (at most [`PATCH_REGIONS`] whatever `count` says).
    pub fn regions(&self) -> Vec<Region> {
        let n = (self.count as usize).min(PATCH_REGIONS);
        self.regions[..n]
            .iter()
            .map(|r| Region {
                from: r.from,
                to: r.to,
                height: r.height,
            })
            .collect()
    }
}

type ApexFactory =
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<Ipc, ApexMsg, ()>;
type TerrainFactory =
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<Ipc, TerrainPatchMsg, ()>;

fn apex_service(node: &Node<Ipc>, o: &IpcOptions) -> Result<ApexFactory, IpcError> {
    node.service_builder(&o.name("apex")?)
        .publish_subscribe::<ApexMsg>()
        .subscriber_max_buffer_size(16)
        .enable_safe_overflow(true)
        .max_publishers(4)
        .max_subscribers(4)
        .max_nodes(8)
        .open_or_create()
        .map_err(ice(IceoryxOp::OpenApex))
}

fn terrain_service(node: &Node<Ipc>, o: &IpcOptions) -> Result<TerrainFactory, IpcError> {
    node.service_builder(&o.name("terrain")?)
        .publish_subscribe::<TerrainPatchMsg>()
        .subscriber_max_buffer_size(TERRAIN_BUFFER)
        // No patch is overwritten: a full buffer holds the sender back.
        .enable_safe_overflow(false)
        .max_publishers(4)
        .max_subscribers(4)
        .max_nodes(8)
        .open_or_create()
        .map_err(ice(IceoryxOp::OpenTerrain))
}

/// The controller's (or sensor's) way back to the planner: apex states and
/// terrain patches, each followed by a wake-up on `{prefix}/planner/wake`.
pub struct PlannerLink {
    apex: iceoryx2::port::publisher::Publisher<Ipc, ApexMsg, ()>,
    terrain: iceoryx2::port::publisher::Publisher<Ipc, TerrainPatchMsg, ()>,
    wake: Notifier<Ipc>,
    _services: (ApexFactory, TerrainFactory, EventFactory),
    _node: Node<Ipc>,
}

impl Debug for PlannerLink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlannerLink").finish_non_exhaustive()
    }
}

impl PlannerLink {
    /// Opens the services in a new node named `{prefix}/link`.
    pub fn new(o: &IpcOptions) -> Result<Self, IpcError> {
        let (node, _) = o.node("link")?;
        let apex_s = apex_service(&node, o)?;
        let terrain_s = terrain_service(&node, o)?;
        let wake_s = event_service(&node, o, "planner/wake")?;
        Ok(PlannerLink {
            apex: apex_s
                .publisher_builder()
                .create()
                .map_err(ice(IceoryxOp::CreateApexPublisher))?,
            terrain: terrain_s
                .publisher_builder()
                .set_backpressure_handler(|info: &BackpressureInfo| {
                    if info.elapsed_time < TERRAIN_SEND_PATIENCE {
                        BackpressureAction::Retry
                    } else {
                        BackpressureAction::DiscardDataAndFail
                    }
                })
                .create()
                .map_err(ice(IceoryxOp::CreateTerrainPublisher))?,
            wake: wake_s
                .notifier_builder()
                .create()
                .map_err(ice(IceoryxOp::CreateWakeNotifier))?,
            _services: (apex_s, terrain_s, wake_s),
            _node: node,
        })
    }

    /// Sends an apex state and wakes the planner.
    pub fn send_apex(&self, m: &ApexMsg) -> Result<(), IpcError> {
        self.apex.send_copy(*m).map_err(ice(IceoryxOp::SendApex))?;
        notify(&self.wake, EVENT_APEX)
    }

    /// Sends a terrain patch and wakes the planner. If the planner's buffer
    /// ([`TERRAIN_BUFFER`]) is full, waits for room up to
    /// [`TERRAIN_SEND_PATIENCE`], then fails with [`IpcError::TerrainUndelivered`]:
    /// a patch is delivered or reported, never dropped silently.
    pub fn send_terrain(&self, m: &TerrainPatchMsg) -> Result<(), IpcError> {
        let undelivered = || IpcError::TerrainUndelivered {
            buffer: TERRAIN_BUFFER,
            patience: TERRAIN_SEND_PATIENCE,
        };
        let end = Instant::now() + TERRAIN_SEND_PATIENCE;
        loop {
            let delivered = self.terrain.send_copy(*m).map_err(|e| match e {
                SendError::UnableToDeliver => undelivered(),
                e => ice(IceoryxOp::SendTerrain)(e),
            })?;
            // iceoryx2 holds the sender back only on a connection both ends have
            // established; a subscriber that has not taken a sample since this
            // publisher appeared is not connected yet, and a full buffer there
            // drops the sample (0 recipients). Try again until it is.
            let readers = self._services.1.dynamic_config().number_of_subscribers();
            if delivered > 0 || readers == 0 {
                break;
            }
            if Instant::now() >= end {
                return Err(undelivered());
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        notify(&self.wake, EVENT_TERRAIN)
    }
}

/// What reached the planner.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Inbound {
    /// A controller joined: call [`PolicyPublisher::update_connections`].
    pub hello: bool,
    /// Apex requests ([`ApexMsg`] with `policy_id` 0), oldest first: what the
    /// planner plans for.
    pub apexes: Vec<ApexMsg>,
    /// Selection reports (`policy_id` ≠ 0), oldest first: what the controller
    /// selected, from which list; for monitoring, not planned on.
    pub selections: Vec<ApexMsg>,
    /// Terrain patches, oldest first.
    pub patches: Vec<TerrainPatchMsg>,
}

impl Inbound {
    /// Whether nothing arrived.
    pub fn is_empty(&self) -> bool {
        !self.hello
            && self.apexes.is_empty()
            && self.selections.is_empty()
            && self.patches.is_empty()
    }
}

/// The planner's inbox: apex states, terrain patches and hellos.
pub struct PlannerInbox {
    apex: Subscriber<Ipc, ApexMsg, ()>,
    terrain: Subscriber<Ipc, TerrainPatchMsg, ()>,
    wake: Listener<Ipc>,
    _services: (ApexFactory, TerrainFactory, EventFactory),
    _node: Node<Ipc>,
}

impl Debug for PlannerInbox {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlannerInbox").finish_non_exhaustive()
    }
}

impl PlannerInbox {
    /// Opens the services in a new node named `{prefix}/inbox`.
    pub fn new(o: &IpcOptions) -> Result<Self, IpcError> {
        let (node, _) = o.node("inbox")?;
        let apex_s = apex_service(&node, o)?;
        let terrain_s = terrain_service(&node, o)?;
        let wake_s = event_service(&node, o, "planner/wake")?;
        Ok(PlannerInbox {
            apex: apex_s
                .subscriber_builder()
                .create()
                .map_err(ice(IceoryxOp::CreateApexSubscriber))?,
            terrain: terrain_s
                .subscriber_builder()
                .create()
                .map_err(ice(IceoryxOp::CreateTerrainSubscriber))?,
            wake: wake_s
                .listener_builder()
                .create()
                .map_err(ice(IceoryxOp::CreateWakeListener))?,
            _services: (apex_s, terrain_s, wake_s),
            _node: node,
        })
    }

    /// The listener woken by hellos, apexes and patches, to attach to a `WaitSet`.
    pub fn listener(&self) -> &Listener<Ipc> {
        &self.wake
    }

    /// Takes everything that arrived, without blocking.
    pub fn take(&self) -> Result<Inbound, IpcError> {
        let mut inb = Inbound::default();
        self.wake
            .try_wait(|a| inb.hello |= a.id.as_value() == EVENT_HELLO)
            .map_err(ice(IceoryxOp::ReadWakeEvents))?;
        self.drain(inb)
    }

    /// Waits up to `timeout` for something to arrive, then takes it.
    pub fn wait(&self, timeout: Duration) -> Result<Inbound, IpcError> {
        let mut inb = Inbound::default();
        self.wake
            .timed_wait(|a| inb.hello |= a.id.as_value() == EVENT_HELLO, timeout)
            .map_err(ice(IceoryxOp::WaitWakeEvents))?;
        self.drain(inb)
    }

    fn drain(&self, mut inb: Inbound) -> Result<Inbound, IpcError> {
        while let Some(s) = self.apex.receive().map_err(ice(IceoryxOp::ReceiveApex))? {
            let m = *s.payload();
            if m.is_selection() {
                inb.selections.push(m);
            } else {
                inb.apexes.push(m);
            }
        }
        while let Some(s) = self
            .terrain
            .receive()
            .map_err(ice(IceoryxOp::ReceiveTerrain))?
        {
            inb.patches.push(*s.payload());
        }
        Ok(inb)
    }
}
