//! The controller process's policy source: the planner's list in shared memory.
//!
//! At every apex the robot side sends what its sensor newly sees and the apex
//! state to the planner process (iceoryx2 `{prefix}/terrain`, `{prefix}/apex`),
//! waits (asleep on the list event, bounded by a deadline) for the list version
//! that answers it, and selects on the borrowed shared-memory slice: no copy, no
//! deserialisation. If the planner is gone the wait times out, the list is
//! flagged stale, and the controller keeps running on the last list.

use crate::runner::Policies;
use serde::Serialize;
use std::cell::RefCell;
use std::collections::BTreeSet;
use std::time::{Duration, Instant};
use stride_core::control::{Foothold, Selection, StrideController};
use stride_core::model::Apex;
use stride_core::terrain::Terrain;
use stride_ipc::service::{now_ns, ApexMsg, PlannerLink, PolicySubscriber, TerrainPatchMsg};
use stride_ipc::service::{IpcError, PATCH_REGIONS};
use stride_ipc::wire::ListController;
use stride_online::known::KnownTerrain;
use stride_online::limits::MAX_PATCH_LENGTH;
use stride_online::sensing::Sensor;
use stride_online::TerrainPatch;

/// How long the controller waits in silence before reporting its apex again.
const RESEND: Duration = Duration::from_millis(100);

/// What the controller saw of the planner.
#[derive(Debug, Clone, Default, Serialize)]
pub struct LinkStats {
    /// Distinct list versions received.
    pub list_versions: usize,
    /// Apexes at which no new list came before the deadline (planner slow or gone).
    pub stale_waits: usize,
    /// Lists refused (wrong format version or configuration).
    pub refused: u64,
    /// Wait for the answering list at each apex, ms.
    pub wait_ms: Vec<f64>,
    /// Time of each selection on the borrowed slice, µs.
    pub decision_us: Vec<f64>,
    /// Terrain patches the planner did not take within the send patience
    /// ([`stride_ipc::service::TERRAIN_SEND_PATIENCE`]): not delivered.
    pub undelivered_patches: u64,
    /// IPC errors (the run goes on with the last list).
    pub errors: Vec<String>,
}

/// The shared-memory list as the runner's policy source.
pub struct IpcPolicies {
    sub: PolicySubscriber,
    link: PlannerLink,
    sensor: Sensor,
    controller: ListController,
    /// The ground the planner was sent (what it knows, but for patches it
    /// refused or never got): the list does not carry it. Recovery and footholds
    /// read it, as the in-process online run reads the planner's.
    known: KnownTerrain,
    known_ground: Option<Terrain>,
    goal: Apex,
    deadline: Duration,
    versions: BTreeSet<u64>,
    decisions: RefCell<Vec<f64>>,
    /// Errors sending selection reports (from `select`, which has `&self`).
    report_errors: RefCell<Vec<String>>,
    /// Print each apex on stderr (`controller: apex y,z,ydot`), for supervisors.
    pub progress: bool,
    /// Recovery distance while waiting for a list that answers an apex
    /// ([`StrideController::select_with_recovery`]); 0: off. Set it to the
    /// runner's `SimConfig::recovery`, which the selection itself uses.
    pub recovery: f64,
    /// Counters.
    pub stats: LinkStats,
}

impl IpcPolicies {
    /// Links a controller to the planner's services.
    pub fn new(
        sub: PolicySubscriber,
        link: PlannerLink,
        sensor: Sensor,
        controller: ListController,
        goal: Apex,
        deadline: Duration,
    ) -> Self {
        IpcPolicies {
            sub,
            link,
            sensor,
            controller,
            known: KnownTerrain::new(),
            known_ground: None,
            goal,
            deadline,
            versions: BTreeSet::new(),
            decisions: RefCell::new(Vec::new()),
            report_errors: RefCell::new(Vec::new()),
            progress: false,
            recovery: 0.0,
            stats: LinkStats::default(),
        }
    }

    /// Waits until a list newer than `after` arrives or `timeout` passes; returns
    /// whether one did.
    pub fn wait_for_newer(&mut self, after: Option<u64>, timeout: Duration) -> bool {
        let end = Instant::now() + timeout;
        loop {
            match self.sub.wait(end.saturating_duration_since(Instant::now())) {
                Ok(Some(v)) => {
                    self.versions.insert(v);
                    self.stats.list_versions = self.versions.len();
                    if after.is_none_or(|a| v > a) {
                        return true;
                    }
                }
                Ok(None) => {}
                Err(IpcError::Refused(e)) => {
                    self.stats.refused += 1;
                    self.stats.errors.push(e.to_string());
                }
                Err(e) => self.stats.errors.push(e.to_string()),
            }
            if Instant::now() >= end {
                return false;
            }
        }
    }

    /// The counters, with the decision times.
    pub fn finish(&self) -> LinkStats {
        let mut errors = self.stats.errors.clone();
        errors.extend(self.report_errors.borrow().iter().cloned());
        LinkStats {
            decision_us: self.decisions.borrow().clone(),
            errors,
            ..self.stats.clone()
        }
    }

    /// Fig. 8 on the borrowed shared-memory slice, with recovery within `eps`
    /// over the ground the planner was sent.
    fn select_on_slice(&self, z: Apex, eps: f64) -> Option<Selection> {
        let view = self.sub.view()?;
        let list = self
            .controller
            .on(view)
            .with_known_ground(self.known_ground.as_ref());
        StrideController::new(&list).select_with_recovery(z, eps)
    }

    /// Whether the held list is stale (nothing heard for the deadline).
    pub fn is_stale(&self) -> bool {
        self.sub.is_stale()
    }

    /// Sends the sensor's whole window and the apex (a request: no selection
    /// yet) to the planner. The whole window every time: a planner restarted
    /// since the last apex has lost what it was sent; one that has it merges
    /// nothing new.
    fn report(&mut self, truth: Apex, measured: Apex) {
        if let Some(p) = self.sensor.window(truth.y) {
            self.send_patch(&p);
            self.learn(&p);
        }
        let m = ApexMsg {
            stamp_ns: now_ns(),
            list_version: 0,
            policy_id: 0,
            y: measured.y,
            z: measured.z,
            ydot: measured.ydot,
        };
        if let Err(e) = self.link.send_apex(&m) {
            self.stats.errors.push(e.to_string());
        }
    }

    /// Tells the planner which policy was selected at apex `z`, from which list
    /// (`ApexMsg` as a selection report).
    fn report_selection(&self, z: Apex, s: &Selection, version: u64) {
        let m = ApexMsg {
            stamp_ns: now_ns(),
            list_version: version,
            policy_id: s.policy.to_bits(),
            y: z.y,
            z: z.z,
            ydot: z.ydot,
        };
        if let Err(e) = self.link.send_apex(&m) {
            self.report_errors.borrow_mut().push(e.to_string());
        }
    }

    /// Merges a window sent to the planner into the ground it knows, as the
    /// planner does.
    fn learn(&mut self, p: &TerrainPatch) {
        match self.known.merge(p) {
            Ok(m) if m.changed.is_empty() && !m.span_changed => {}
            Ok(_) => match self.known.terrain() {
                Some(Ok(t)) => self.known_ground = Some(t),
                Some(Err(e)) => self.stats.errors.push(e.to_string()),
                None => self.known_ground = None,
            },
            Err(e) => self.stats.errors.push(e.to_string()),
        }
    }

    fn send_patch(&mut self, p: &TerrainPatch) {
        // A window longer than the planner takes goes in several.
        for piece in split(p, MAX_PATCH_LENGTH) {
            self.send_window(&piece);
        }
    }

    fn send_window(&mut self, p: &TerrainPatch) {
        // A patch travels in pieces of at most PATCH_REGIONS regions.
        let mut from = p.from;
        for chunk in p.regions.chunks(PATCH_REGIONS) {
            let to = if chunk.len() == PATCH_REGIONS {
                chunk.last().map_or(p.to, |r| r.to)
            } else {
                p.to
            };
            match TerrainPatchMsg::new(from, to, chunk) {
                Ok(m) => self.send_one(&m),
                Err(e) => self.stats.errors.push(e.to_string()),
            }
            from = to;
        }
        if p.regions.is_empty() {
            if let Ok(m) = TerrainPatchMsg::new(p.from, p.to, &[]) {
                self.send_one(&m);
            }
        }
    }

    fn send_one(&mut self, m: &TerrainPatchMsg) {
        match self.link.send_terrain(m) {
            Ok(()) => {}
            Err(e @ IpcError::TerrainUndelivered { .. }) => {
                self.stats.undelivered_patches += 1;
                eprintln!(
                    "controller: warning: {e} ({} so far)",
                    self.stats.undelivered_patches
                );
                self.stats.errors.push(e.to_string());
            }
            Err(e) => self.stats.errors.push(e.to_string()),
        }
    }
}

/// `p` as windows of at most `max` m, each with its regions clipped to it.
fn split(p: &TerrainPatch, max: f64) -> Vec<TerrainPatch> {
    let n = ((p.to - p.from) / max).ceil().max(1.0) as usize;
    let w = (p.to - p.from) / n as f64;
    (0..n)
        .map(|i| {
            let a = p.from + i as f64 * w;
            let b = if i + 1 == n { p.to } else { a + w };
            TerrainPatch {
                from: a,
                to: b,
                stamp: p.stamp,
                regions: p
                    .regions
                    .iter()
                    .filter(|r| r.to > a && r.from < b)
                    .map(|r| stride_core::terrain::Region {
                        from: r.from.max(a),
                        to: r.to.min(b),
                        height: r.height,
                    })
                    .collect(),
            }
        })
        .collect()
}

impl Policies for IpcPolicies {
    fn goal(&self) -> Apex {
        self.goal
    }

    fn at_apex(&mut self, truth: Apex, measured: Apex) {
        if self.progress {
            eprintln!("controller: apex {},{},{}", truth.y, truth.z, truth.ydot);
        }
        let mut before = self.sub.version();
        self.report(truth, measured);
        // Wait for a list that answers this apex: a newer version that has a
        // policy for it (a restarted planner's first list is empty). Past the
        // deadline the held list is used if it covers the apex (flagged stale);
        // if it does not, nothing can be done but wait for a planner, up to five
        // deadlines.
        let t = Instant::now();
        let (end, give_up) = (t + self.deadline, t + 5 * self.deadline);
        let mut late = false;
        loop {
            let now = Instant::now();
            if now >= end && !late {
                late = true;
                self.stats.stale_waits += 1;
            }
            if late && (self.select_on_slice(measured, self.recovery).is_some() || now >= give_up) {
                break;
            }
            let until = if late { give_up } else { end };
            // In slices: a planner that (re)starts meanwhile missed the report,
            // which is sent again after every silent slice.
            let left = until.saturating_duration_since(now).min(RESEND);
            if self.wait_for_newer(before, left) {
                if self.select_on_slice(measured, self.recovery).is_some() {
                    break;
                }
                before = self.sub.version();
            } else {
                self.report(truth, measured);
            }
        }
        self.stats.wait_ms.push(t.elapsed().as_secs_f64() * 1e3);
    }

    fn select(&self, z: Apex, recovery: f64) -> Option<Selection> {
        let t = Instant::now();
        let sel = self.select_on_slice(z, recovery);
        self.decisions
            .borrow_mut()
            .push(t.elapsed().as_secs_f64() * 1e6);
        if let (Some(s), Some(version)) = (&sel, self.sub.version()) {
            self.report_selection(z, s, version);
        }
        sel
    }

    fn foothold(&self, sel: &Selection) -> Foothold {
        Foothold::on_ground(&sel.segment, self.known_ground.as_ref())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use stride_core::terrain::Region;

    #[test]
    fn a_long_window_splits_into_pieces_the_planner_takes() {
        let r = |from, to| Region {
            from,
            to,
            height: 0.1,
        };
        let p = TerrainPatch {
            from: 0.0,
            to: 120.0,
            stamp: 3,
            regions: vec![r(0.0, 60.0), r(70.0, 120.0)],
        };
        let parts = split(&p, 50.0);
        assert_eq!(parts.len(), 3);
        assert!(parts
            .iter()
            .all(|q| q.to - q.from <= 50.0 && q.validate().is_ok()));
        assert_eq!(parts[0].from, 0.0);
        assert_eq!(parts[2].to, 120.0);
        let ground: f64 = parts
            .iter()
            .flat_map(|q| &q.regions)
            .map(|r| r.to - r.from)
            .sum();
        assert!((ground - 110.0).abs() < 1e-9);
    }
}
