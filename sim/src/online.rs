//! Rolling-horizon runs: the controller's policies come from an
//! [`OnlinePlanner`] that knows only what a limited-range [`Sensor`] has seen.
//!
//! At every apex the sensor reports the ground newly in range (around the robot's
//! true position), the planner merges it and updates in place, retires what the
//! robot has left behind, and the controller selects from the new list snapshot.
//! This runs the planner on the simulation's thread, so a run is deterministic; the
//! threaded runtime (`stride_online::runtime`) and the controller process (IPC) run
//! the same updates behind an event queue.

use crate::runner::Policies;
use serde::Serialize;
use std::time::Instant;
use stride_core::collision::TerrainGeometry;
use stride_core::control::{Foothold, Selection, StrideController};
use stride_core::model::Apex;
use stride_core::terrain::Terrain;
use stride_online::sensing::Sensor;
use stride_online::snapshot::PolicyList;
use stride_online::{OnlineError, OnlinePlanner};

/// One planner update of a run.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct UpdateRecord {
    /// Ground newly sensed, m.
    pub sensed_metres: f64,
    /// Time to merge, update, retire and snapshot, s.
    pub seconds: f64,
    /// Live policies afterwards.
    pub policies: usize,
}

/// The online planner and its sensor, as the controller's policy source.
pub struct OnlinePolicies {
    planner: OnlinePlanner,
    sensor: Sensor,
    list: PolicyList,
    /// Every update, in order.
    pub updates: Vec<UpdateRecord>,
    /// The first planner error, if any (the run then goes on with the last list).
    pub error: Option<OnlineError>,
}

impl OnlinePolicies {
    /// A planner and a sensor; nothing is known until the first apex.
    pub fn new(planner: OnlinePlanner, sensor: Sensor) -> Self {
        let list = planner.snapshot();
        OnlinePolicies {
            planner,
            sensor,
            list,
            updates: Vec::new(),
            error: None,
        }
    }

    /// The planner.
    pub fn planner(&self) -> &OnlinePlanner {
        &self.planner
    }

    /// The current list.
    pub fn list(&self) -> &PolicyList {
        &self.list
    }

    /// Update latencies, ms: `(p50, p99, max)` (zeros without updates).
    pub fn latency_ms(&self) -> (f64, f64, f64) {
        let v: Vec<f64> = self.updates.iter().map(|u| u.seconds * 1e3).collect();
        let q = |f: f64| crate::stats::quantile(&v, f).unwrap_or(0.0);
        (q(0.5), q(0.99), q(1.0))
    }
}

impl Policies for OnlinePolicies {
    fn goal(&self) -> Apex {
        self.planner.goal()
    }

    fn at_apex(&mut self, truth: Apex, measured: Apex) {
        let t = Instant::now();
        let patches = self.sensor.sense(truth.y);
        let sensed: f64 = patches.iter().map(|p| p.to - p.from).sum();
        // The stride's ground and its apex in one repair.
        let r = self.planner.update_at(&patches, measured);
        if let Err(e) = r {
            self.error.get_or_insert(e);
        }
        if self.planner.version() != self.list.version {
            self.list = self.planner.snapshot();
        }
        self.updates.push(UpdateRecord {
            sensed_metres: sensed,
            seconds: t.elapsed().as_secs_f64(),
            policies: self.planner.live_policies(),
        });
    }

    fn select(&self, z: Apex, recovery: f64) -> Option<Selection> {
        StrideController::new(&self.list).select_with_recovery(z, recovery)
    }

    fn foothold(&self, sel: &Selection) -> Foothold {
        StrideController::new(&self.list).foothold(sel)
    }

    fn candidates(&self, z: Apex, recovery: f64) -> Vec<Selection> {
        StrideController::new(&self.list).ranked(z, recovery)
    }

    fn known_world(&self) -> Option<(&Terrain, &TerrainGeometry)> {
        Some((self.planner.terrain()?.as_ref(), self.planner.geometry()?))
    }
}
