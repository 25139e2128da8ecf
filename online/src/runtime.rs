//! The event runtime: a crossbeam `select!` loop around an [`OnlinePlanner`].
//!
//! Producers hold a [`Handle`] and send [`Event`]s: terrain patches, apex states,
//! goal changes, shutdown. The loop wakes on an event, takes everything else that is
//! already waiting (a burst of many patches costs one planner update), updates the
//! planner, and publishes the new immutable [`PolicyList`] to its [`Sink`]s when the
//! list version changed.
//!
//! # When the queue is full
//! The event queue is bounded ([`RuntimeConfig::capacity`]). A producer never
//! blocks and nothing is lost: a patch that finds the queue full goes to an overflow
//! list that the loop merges with the next batch (terrain is merged, never
//! dropped); an apex state or goal replaces the one waiting in its overflow slot
//! (only the newest matters). Goal changes and shutdown travel on their own
//! unbounded control channel, so they are never stuck behind terrain.
//!
//! # Refusals
//! A batch's patches go through [`crate::batch::apply_patches`], the rule the
//! `stride planner` process follows too: a malformed patch, or one outside the
//! [`crate::limits`], is refused (its reason lands in [`RuntimeStats::errors`])
//! and the others are merged. A refused apex or goal is recorded the same way.
//!
//! # What is recorded
//! Every update's latency (from the first event of the batch being taken to the
//! list being published) and the batch sizes, in [`RuntimeStats`].

use crate::patch::TerrainPatch;
use crate::planner::{OnlineError, OnlinePlanner};
use crate::snapshot::PolicyList;
use crossbeam_channel::{bounded, select, unbounded, Receiver, Sender, TrySendError};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Instant;
use stride_core::model::Apex;

/// What the runtime reacts to.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// Terrain seen (by the sensor, or pushed by a mapping pipeline).
    Patch(TerrainPatch),
    /// The robot reached an apex: forward chaining and retirement.
    Apex(Apex),
    /// A new goal: re-chain every cost from it.
    Goal(Apex),
    /// Stop after the current batch.
    Shutdown,
}

/// Runtime settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RuntimeConfig {
    /// Capacity of the event queue (default 1024).
    pub capacity: usize,
}

impl Default for RuntimeConfig {
    fn default() -> Self {
        RuntimeConfig { capacity: 1024 }
    }
}

/// Receives every new list version.
pub trait Sink: Send {
    /// Called once per new version, in order.
    fn publish(&mut self, list: &Arc<PolicyList>);
}

/// An in-process subscriber: holds the newest list only (a slow reader skips
/// versions, never sees an old one after a newer one).
#[derive(Debug, Clone)]
pub struct Subscriber {
    rx: Receiver<Arc<PolicyList>>,
    latest: Option<Arc<PolicyList>>,
}

impl Subscriber {
    /// The newest list received so far, waiting for none.
    pub fn latest(&mut self) -> Option<&Arc<PolicyList>> {
        while let Ok(l) = self.rx.try_recv() {
            self.latest = Some(l);
        }
        self.latest.as_ref()
    }

    /// Waits for a list with a version of at least `version` (or the runtime to stop).
    pub fn wait_for(&mut self, version: u64) -> Option<&Arc<PolicyList>> {
        if self.latest().is_some_and(|l| l.version >= version) {
            return self.latest.as_ref();
        }
        while let Ok(l) = self.rx.recv() {
            let v = l.version;
            self.latest = Some(l);
            if v >= version {
                break;
            }
        }
        self.latest.as_ref().filter(|l| l.version >= version)
    }
}

struct ChannelSink {
    tx: Sender<Arc<PolicyList>>,
    /// A receiver of the same channel, to drop a stale list when the slot is full.
    drain: Receiver<Arc<PolicyList>>,
}

impl Sink for ChannelSink {
    fn publish(&mut self, list: &Arc<PolicyList>) {
        let mut l = list.clone();
        loop {
            match self.tx.try_send(l) {
                Ok(()) | Err(TrySendError::Disconnected(_)) => return,
                Err(TrySendError::Full(back)) => {
                    let _ = self.drain.try_recv();
                    l = back;
                }
            }
        }
    }
}

#[derive(Debug, Default)]
struct Overflow {
    patches: Vec<TerrainPatch>,
    apex: Option<Apex>,
}

/// The producers' side: cheap to clone, never blocks.
#[derive(Debug, Clone)]
pub struct Handle {
    events: Sender<Event>,
    control: Sender<Event>,
    overflow: Arc<Mutex<Overflow>>,
}

impl Handle {
    /// Sends an event; see the [module docs](self) for what happens when the queue is full.
    /// Returns `false` once the runtime has stopped.
    pub fn send(&self, ev: Event) -> bool {
        match ev {
            Event::Goal(_) | Event::Shutdown => self.control.send(ev).is_ok(),
            ev => match self.events.try_send(ev) {
                Ok(()) => true,
                Err(TrySendError::Disconnected(_)) => false,
                Err(TrySendError::Full(ev)) => {
                    let mut o = self.overflow.lock().unwrap_or_else(|e| e.into_inner());
                    match ev {
                        Event::Patch(p) => o.patches.push(p),
                        Event::Apex(z) => o.apex = Some(z),
                        _ => unreachable!("control events take the control channel"),
                    }
                    true
                }
            },
        }
    }

    /// Asks the runtime to stop after its current batch.
    pub fn shutdown(&self) {
        let _ = self.control.send(Event::Shutdown);
    }
}

/// Counters and latencies of a run.
#[derive(Debug, Clone, Default)]
pub struct RuntimeStats {
    /// Events taken.
    pub events: usize,
    /// Batches (planner updates with at least one event).
    pub batches: usize,
    /// Planner updates with terrain (one per batch holding patches).
    pub terrain_updates: usize,
    /// Patches that found the queue full and were merged from the overflow.
    pub overflowed: usize,
    /// Lists published.
    pub published: usize,
    /// Latency of each batch, s: first event taken → list published.
    pub latencies: Vec<f64>,
    /// Errors (malformed patches, bad states): reported, the batch's other work kept.
    pub errors: Vec<String>,
}

/// A runtime that has not started yet: events sent now are waiting for it.
pub struct Runtime {
    planner: OnlinePlanner,
    events: Receiver<Event>,
    control: Receiver<Event>,
    handle: Handle,
    sinks: Vec<Box<dyn Sink>>,
    published: Option<u64>,
}

fn record(stats: &mut RuntimeStats, r: Result<crate::planner::UpdateReport, OnlineError>) {
    if let Err(e) = r {
        stats.errors.push(e.to_string());
    }
}

/// A running runtime.
pub struct Running {
    handle: Handle,
    thread: JoinHandle<(OnlinePlanner, RuntimeStats)>,
}

impl Runtime {
    /// A runtime around `planner`.
    pub fn new(planner: OnlinePlanner, config: RuntimeConfig) -> Self {
        let (etx, erx) = bounded(config.capacity.max(1));
        let (ctx, crx) = unbounded();
        Runtime {
            planner,
            events: erx,
            control: crx,
            handle: Handle {
                events: etx,
                control: ctx,
                overflow: Arc::default(),
            },
            sinks: Vec::new(),
            published: None,
        }
    }

    /// A handle to send events with.
    pub fn handle(&self) -> Handle {
        self.handle.clone()
    }

    /// Adds a sink for every new list.
    pub fn add_sink(&mut self, sink: Box<dyn Sink>) {
        self.sinks.push(sink);
    }

    /// An in-process subscriber.
    pub fn subscribe(&mut self) -> Subscriber {
        let (tx, rx) = bounded(1);
        self.sinks.push(Box::new(ChannelSink {
            tx,
            drain: rx.clone(),
        }));
        Subscriber { rx, latest: None }
    }

    /// Starts the loop on its own thread.
    pub fn start(self) -> Running {
        let handle = self.handle.clone();
        let thread = std::thread::Builder::new()
            .name("stride-planner".into())
            .spawn(move || self.run())
            .expect("spawn the planner thread");
        Running { handle, thread }
    }

    /// Runs the loop on this thread until shutdown (or every handle is dropped).
    pub fn run(mut self) -> (OnlinePlanner, RuntimeStats) {
        let mut stats = RuntimeStats::default();
        // Publish the initial list so late subscribers have one.
        self.publish(&mut stats);
        let mut stop = false;
        while !stop {
            let first = select! {
                recv(self.control) -> ev => ev.ok(),
                recv(self.events) -> ev => ev.ok(),
            };
            let Some(first) = first else { break };
            let t0 = Instant::now();
            let mut batch = vec![first];
            batch.extend(self.control.try_iter());
            batch.extend(self.events.try_iter());
            {
                let mut o = self
                    .handle
                    .overflow
                    .lock()
                    .unwrap_or_else(|e| e.into_inner());
                stats.overflowed += o.patches.len();
                batch.extend(o.patches.drain(..).map(Event::Patch));
                batch.extend(o.apex.take().map(Event::Apex));
            }
            stats.events += batch.len();
            stop = self.apply(batch, &mut stats);
            stats.batches += 1;
            if self.publish(&mut stats) {
                stats.latencies.push(t0.elapsed().as_secs_f64());
            }
        }
        (self.planner, stats)
    }

    /// Applies a batch: every patch in one update, then the newest goal, then the
    /// newest apex; without a goal, the patches and the apex in one update
    /// ([`OnlinePlanner::update_at`]). Returns whether a shutdown was asked for.
    fn apply(&mut self, batch: Vec<Event>, stats: &mut RuntimeStats) -> bool {
        let mut patches = Vec::new();
        let (mut goal, mut apex, mut stop) = (None, None, false);
        for ev in batch {
            match ev {
                Event::Patch(p) => patches.push(p),
                Event::Apex(z) => apex = Some(z),
                Event::Goal(g) => goal = Some(g),
                Event::Shutdown => stop = true,
            }
        }
        // Ground and apex without a goal change between them: one repair for both.
        let together = if goal.is_none() { apex.take() } else { None };
        if !patches.is_empty() {
            stats.terrain_updates += 1;
            // One malformed patch must not cost the others (crate::batch).
            let out = match together {
                Some(z) => crate::batch::apply_patches_at(&mut self.planner, &patches, z),
                None => crate::batch::apply_patches(&mut self.planner, &patches),
            };
            stats
                .errors
                .extend(out.refused.iter().map(|(_, e)| e.to_string()));
            if let Some(r) = out.update {
                record(stats, r);
            }
        } else if let Some(z) = together {
            record(stats, self.planner.apex(z));
        }
        if let Some(g) = goal {
            record(stats, self.planner.set_goal(g));
        }
        if let Some(z) = apex {
            record(stats, self.planner.apex(z));
        }
        stop
    }

    /// Publishes the planner's list if its version is new. Returns whether it did.
    fn publish(&mut self, stats: &mut RuntimeStats) -> bool {
        let v = self.planner.version();
        if self.published == Some(v) {
            return false;
        }
        self.published = Some(v);
        let list = Arc::new(self.planner.snapshot());
        for s in &mut self.sinks {
            s.publish(&list);
        }
        stats.published += 1;
        true
    }
}

impl Running {
    /// A handle to send events with.
    pub fn handle(&self) -> Handle {
        self.handle.clone()
    }

    /// Asks the loop to stop and waits for it: the planner (nothing is lost) and
    /// the run's statistics.
    pub fn stop(self) -> (OnlinePlanner, RuntimeStats) {
        self.handle.shutdown();
        self.thread.join().expect("the planner thread panicked")
    }
}
