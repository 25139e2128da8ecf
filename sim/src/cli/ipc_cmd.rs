//! `stride planner`, `stride controller` and `stride demo`: the online planner and
//! the stride controller as separate processes over iceoryx2 shared memory.

use super::args::{apex, ModelKind, PlanArgs};
use super::bounds::{steps, tolerance, unit, within};
use super::online_args::{sensor_range, OnlineArgs};
use anyhow::Context;
use clap::Args;
use serde::Serialize;
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use stride_core::model::slip::SlipLimits;
use stride_core::model::Apex;
use stride_core::plan::PolicyDefinition;
use stride_core::region::SlipAdjust;
use stride_core::terrain::generate::CourseSpec;
use stride_core::terrain::Terrain;
use stride_ipc::service::{
    quiet_logs, Inbound, IpcOptions, PlannerInbox, PlannerLink, PolicyPublisher, PolicySubscriber,
};
use stride_ipc::wire::{config_fingerprint, prepare_list, ListController};
use stride_online::OnlineError;
use stride_online::{OnlinePlanner, TerrainPatch};
use stride_sim::bhop::Bhop;
use stride_sim::ipc_link::{IpcPolicies, LinkStats};
use stride_sim::noise::{run_rng, Noise};
use stride_sim::outcome::RunResult;
use stride_sim::runner::{run_with, Hopper, SimConfig, World};
use stride_sim::slip::Slip;

/// The plans' SLIP adjustments (Section VII-A) for `model`, as `stride run` makes them.
fn slip_adjust(model: ModelKind) -> Option<SlipAdjust> {
    (model == ModelKind::Slip).then(SlipAdjust::default)
}

fn stderr_line(msg: std::fmt::Arguments) {
    use std::io::Write as _;
    let _ = writeln!(std::io::stderr(), "{msg}");
}

/// Arguments of `stride planner`.
/// The longest wait any process option asks for, ms: a heartbeat or an apex's
/// deadline of an hour is already no controller; larger values overflowed a
/// deadline's `Instant`.
const MAX_WAIT_MS: u64 = 3_600_000;
/// The longest start-up or idle wait, s: a day.
const MAX_WAIT_S: u64 = 86_400;

/// `demo --length`: the generators' range.
fn course_length(s: &str) -> Result<f64, String> {
    within(s, 5.0, stride_core::terrain::generate::MAX_LENGTH)
}

#[derive(Debug, Args)]
pub struct PlannerCmd {
    #[command(flatten)]
    plan: PlanArgs,
    #[command(flatten)]
    online: OnlineArgs,
    /// The model the controller runs: `slip` plans with the SLIP adjustments of
    /// Section VII-A (the controller must say the same, or it refuses the lists).
    #[arg(long, value_enum, default_value = "bhop")]
    model: ModelKind,
    /// Service-name prefix, so several robots can share a machine.
    #[arg(long, default_value = "stride")]
    prefix: String,
    /// Heartbeat period, ms: the controller flags the list stale when it hears
    /// nothing for its deadline.
    #[arg(long, default_value_t = 100, value_parser = clap::value_parser!(u64).range(1..=MAX_WAIT_MS))]
    heartbeat_ms: u64,
    /// Exit (cleanly, releasing the shared memory) after this long without a
    /// message from the robot side, s (0: never). SIGTERM and SIGINT also end it
    /// cleanly, idle or not.
    #[arg(long, default_value_t = 0, value_parser = clap::value_parser!(u64).range(0..=MAX_WAIT_S))]
    max_idle_s: u64,
    /// Readers (controllers, monitors) the policies service admits, 1 to 64; one
    /// more is refused with an error naming this option.
    #[arg(long, default_value_t = stride_ipc::service::DEFAULT_MAX_READERS)]
    max_readers: usize,
}

impl PlannerCmd {
    pub fn run(self, _json: bool) -> anyhow::Result<()> {
        quiet_logs();
        let goal = self
            .plan
            .goal
            .context("the planner needs --goal: it knows no terrain to put a default on")?;
        let mut planner = self
            .online
            .planner(&self.plan, slip_adjust(self.model), goal)?;
        let o = IpcOptions {
            max_readers: self.max_readers,
            ..IpcOptions::with_prefix(self.prefix.clone())
        };
        let inbox = PlannerInbox::new(&o)?;
        let mut publisher = PolicyPublisher::new(&o)?;
        let mut updates = 0usize;
        let bye = |updates: usize| {
            stderr_line(format_args!(
                "planner: termination requested, exiting after {updates} updates"
            ));
        };
        // The first check installs iceoryx2's handler: before "ready", so a signal
        // sent once the planner says it is ready is caught.
        if publisher.termination_requested() {
            bye(updates);
            return Ok(());
        }
        let v = publisher.publish_prepared(&prepare_list(&planner)?)?;
        stderr_line(format_args!(
            "planner: ready on prefix '{}', list version {v}",
            self.prefix
        ));
        let mut last_heard = Instant::now();
        loop {
            // SIGTERM / SIGINT: leave cleanly, so the nodes' shared memory is
            // released. A signal also interrupts the wait below.
            if publisher.termination_requested() {
                bye(updates);
                return Ok(());
            }
            let inb = match inbox.wait(Duration::from_millis(self.heartbeat_ms)) {
                Ok(inb) => inb,
                Err(_) if publisher.termination_requested() => continue,
                Err(e) => return Err(e.into()),
            };
            if inb.hello {
                publisher.update_connections()?;
            }
            if inb.apexes.is_empty() && inb.patches.is_empty() {
                publisher.heartbeat()?;
                if self.max_idle_s > 0 && last_heard.elapsed().as_secs() >= self.max_idle_s {
                    stderr_line(format_args!(
                        "planner: idle for {} s, exiting after {updates} updates",
                        self.max_idle_s
                    ));
                    return Ok(());
                }
                continue;
            }
            last_heard = Instant::now();
            let t = Instant::now();
            apply_burst(&mut planner, &inb);
            // Written straight into the loaned shared-memory sample.
            if inb.apexes.is_empty() {
                // Terrain without the apex that follows it: wait for the apex, so
                // the list answers where the robot is (the cost repair stops at
                // the robot's domains).
                continue;
            }
            let list = prepare_list(&planner)?;
            let v = publisher.publish_prepared(&list)?;
            updates += 1;
            log_list(v, list.len(), &planner, t);
        }
    }
}

/// One burst from the robot side is one update: every patch that arrived (a
/// refused one costs only itself, the rule of the in-process runtime), then
/// the newest apex. Refusals and failures go to stderr; the planner goes on.
fn apply_burst(planner: &mut OnlinePlanner, inb: &Inbound) {
    let mut patches: Vec<TerrainPatch> = Vec::with_capacity(inb.patches.len());
    for m in &inb.patches {
        match m.checked_regions() {
            Ok(regions) => patches.push(TerrainPatch {
                from: m.from,
                to: m.to,
                stamp: m.stamp_ns,
                regions,
            }),
            Err(e) => stderr_line(format_args!("planner: refused a terrain patch: {e}")),
        }
    }
    // One rule with the in-process runtime: a refused patch costs only itself;
    // the patches and the newest apex are one update.
    let out = match inb.apexes.last() {
        Some(a) => stride_online::batch::apply_patches_at(planner, &patches, a.apex()),
        None => stride_online::batch::apply_patches(planner, &patches),
    };
    for (_, e) in &out.refused {
        stderr_line(format_args!("planner: refused a terrain patch: {e}"));
    }
    match out.update {
        Some(Err(
            e @ (OnlineError::Apex(_)
            | OnlineError::ApexJump { .. }
            | OnlineError::ApexRange { .. }),
        )) => stderr_line(format_args!("planner: bad apex: {e}")),
        Some(Err(e)) => stderr_line(format_args!(
            "planner: update of {} patches failed: {e}",
            out.applied
        )),
        _ => {}
    }
}

/// The planner's line for list version `v` of `entries` entries, the update
/// having started at `t`.
fn log_list(v: u64, entries: usize, planner: &OnlinePlanner, t: Instant) {
    let (regions, metres) = planner.terrain().map_or((0, 0.0), |g| {
        let r = g.regions();
        (r.len(), r.iter().map(|r| r.to - r.from).sum::<f64>())
    });
    stderr_line(format_args!(
        "planner: list {v}: {entries} entries, {} live policies, ground {regions} regions {metres:.4} m, update {:.1} ms",
        planner.live_policies(),
        t.elapsed().as_secs_f64() * 1e3
    ));
}

/// Arguments of `stride controller`.
#[derive(Debug, Args)]
pub struct ControllerCmd {
    #[command(flatten)]
    plan: PlanArgs,
    #[command(flatten)]
    online: OnlineArgs,
    /// The running model (as the planner's `--model`).
    #[arg(long, value_enum, default_value = "bhop")]
    model: ModelKind,
    /// Steer a measured apex outside every domain by less than this (by the
    /// domain margin of (34)) with the nearest domain's policy whose ground the
    /// fall from some apex within this of it reaches, on the ground the planner
    /// was sent; 0 stops there (as
    /// `stride run --recovery`).
    #[arg(long, allow_hyphen_values = true, value_parser = tolerance, default_value = "0.1")]
    recovery: f64,
    /// Service-name prefix (as the planner's).
    #[arg(long, default_value = "stride")]
    prefix: String,
    /// Start apex `y,z,ydot`.
    #[arg(long, value_parser = apex, allow_hyphen_values = true, default_value = "0.3,1.5,0.5")]
    start: Apex,
    /// Most strides.
    #[arg(long, default_value_t = 2000, value_parser = steps)]
    max_steps: usize,
    /// How long to wait at each apex for the planner's answer before going on with
    /// the last list (flagged stale), ms (1 to an hour).
    #[arg(long, default_value_t = 2000, value_parser = clap::value_parser!(u64).range(1..=MAX_WAIT_MS))]
    deadline_ms: u64,
    /// How long to wait for a first list at start, s (up to a day).
    #[arg(long, default_value_t = 60, value_parser = clap::value_parser!(u64).range(0..=MAX_WAIT_S))]
    startup_s: u64,
    /// Print every apex on stderr (`controller: apex y,z,ydot`).
    #[arg(long)]
    progress: bool,
}

#[derive(Serialize)]
struct ControllerOut {
    reached_goal: bool,
    steps: usize,
    failure: Option<&'static str>,
    failure_detail: Option<String>,
    list_versions: usize,
    stale_waits: usize,
    refused: u64,
    /// Terrain patches the planner did not take in time (not delivered).
    undelivered_patches: u64,
    wait_ms_p50: f64,
    decision_us_p50: f64,
    decision_us_p99: f64,
    errors: Vec<String>,
    /// From subscribing to holding the first list, ms.
    first_list_ms: f64,
}

fn quantile(v: &[f64], q: f64) -> f64 {
    stride_sim::stats::quantile(v, q).unwrap_or(0.0)
}

impl ControllerOut {
    /// The summary of run `r`, with the link's statistics `s`.
    fn new(r: &RunResult, s: LinkStats, first_list_ms: f64) -> Self {
        ControllerOut {
            reached_goal: r.reached_goal,
            steps: r.steps,
            failure: r.failure.map(|f| f.as_str()),
            failure_detail: r.failure_detail.clone(),
            list_versions: s.list_versions,
            stale_waits: s.stale_waits,
            refused: s.refused,
            undelivered_patches: s.undelivered_patches,
            wait_ms_p50: quantile(&s.wait_ms, 0.5),
            decision_us_p50: quantile(&s.decision_us, 0.5),
            decision_us_p99: quantile(&s.decision_us, 0.99),
            errors: s.errors.iter().take(5).cloned().collect(),
            first_list_ms,
        }
    }
}

impl ControllerCmd {
    pub fn run(self, json: bool) -> anyhow::Result<()> {
        quiet_logs();
        let truth = self.plan.load_terrain()?;
        let goal = self.plan.goal_on(&truth);
        // All the controller needs of the planner's configuration.
        let policy = self.plan.options().policy(slip_adjust(self.model));
        let mut pol = self.connect(&policy, &truth, goal)?;
        let geometry = stride_core::collision::TerrainGeometry::new(
            &truth,
            policy.collision.unwrap_or_default(),
        )?;
        let first_list_ms = self.wait_for_planner(&mut pol)?;
        let world = World {
            terrain: &truth,
            geometry: &geometry,
            noise: Noise::default(),
            config: SimConfig {
                max_steps: self.max_steps,
                path_samples: 0,
                recovery: self.recovery,
                ..SimConfig::default()
            },
        };
        let model: Box<dyn Hopper> = match self.model {
            ModelKind::Bhop => Box::new(Bhop {
                params: policy.params,
            }),
            ModelKind::Slip => Box::new(Slip {
                params: policy.params,
                limits: SlipLimits::default(),
            }),
        };
        let r = run_with(&*model, &mut pol, &world, self.start, &mut run_rng(0, 0));
        let out = ControllerOut::new(&r, pol.finish(), first_list_ms);
        if json {
            return super::print_json(&out);
        }
        outln!(
            "{} in {} strides; {} list versions received, {} stale waits; decision on the shared slice p50 {:.1} µs",
            if r.reached_goal { "reached the goal" } else { "did not reach the goal" },
            r.steps,
            out.list_versions,
            out.stale_waits,
            out.decision_us_p50
        );
        if let Some(d) = &r.failure_detail {
            outln!("  {d}");
        }
        Ok(())
    }

    /// The controller's side of the link: the list subscriber (refusing lists of
    /// another policy definition), the link to the planner, the robot's sensor
    /// on the true terrain `truth`, and the list controller.
    fn connect(
        &self,
        policy: &PolicyDefinition,
        truth: &Terrain,
        goal: Apex,
    ) -> anyhow::Result<IpcPolicies> {
        let o = IpcOptions::with_prefix(self.prefix.clone());
        let deadline = Duration::from_millis(self.deadline_ms);
        let sub = PolicySubscriber::new(&o, Some(config_fingerprint(policy)), deadline)?;
        let link = PlannerLink::new(&o)?;
        let controller = ListController::new(policy)?.with_terrain(truth.clone());
        let mut pol = IpcPolicies::new(
            sub,
            link,
            self.online.sensor(truth, 0.0, 0)?,
            controller,
            goal,
            deadline,
        );
        pol.progress = self.progress;
        pol.recovery = self.recovery;
        Ok(pol)
    }

    /// Waits up to `--startup-s` for the planner's first list; returns how long
    /// that took, ms.
    fn wait_for_planner(&self, pol: &mut IpcPolicies) -> anyhow::Result<f64> {
        stderr_line(format_args!(
            "controller: waiting for the planner on prefix '{}'",
            self.prefix
        ));
        let t_first = Instant::now();
        if !pol.wait_for_newer(None, Duration::from_secs(self.startup_s)) {
            anyhow::bail!(
                "no policy list on prefix '{}' within {} s: is `stride planner` running?",
                self.prefix,
                self.startup_s
            );
        }
        let first_list_ms = t_first.elapsed().as_secs_f64() * 1e3;
        stderr_line(format_args!(
            "controller: planner found, running from [{}, {}, {}]",
            self.start.y, self.start.z, self.start.ydot
        ));
        Ok(first_list_ms)
    }
}

/// Waits for the planner to leave by itself (it exits after two idle seconds,
/// releasing its shared memory), and kills it if it has not within five.
fn stop_gently(child: &mut std::process::Child) {
    let end = Instant::now() + Duration::from_secs(5);
    while Instant::now() < end {
        if matches!(child.try_wait(), Ok(Some(_))) {
            return;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
}

/// Arguments of `stride demo`.
#[derive(Debug, Args)]
pub struct DemoCmd {
    /// Length of the generated course, m (as `stride course --length`).
    #[arg(long, default_value = "30", allow_hyphen_values = true, value_parser = course_length)]
    length: f64,
    /// Seed of the course.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Difficulty of the course in [0, 1].
    #[arg(long, default_value = "0.5", allow_hyphen_values = true, value_parser = unit)]
    difficulty: f64,
    /// Sensor range, m (as `stride run --range`).
    #[arg(long, default_value = "3", allow_hyphen_values = true, value_parser = sensor_range)]
    range: f64,
    /// The running model, given to both processes.
    #[arg(long, value_enum, default_value = "bhop")]
    model: ModelKind,
    /// Service-name prefix (default: one of this process's own).
    #[arg(long)]
    prefix: Option<String>,
}

#[derive(Serialize)]
struct DemoOut {
    reached_goal: bool,
    steps: usize,
    processes: usize,
    list_versions: usize,
    stale_waits: usize,
    decision_us_p50: f64,
    wait_ms_p50: f64,
    course: String,
    seconds: f64,
}

/// The arguments both demo processes are given, as command-line text.
struct DemoArgs {
    exe: std::path::PathBuf,
    goal: String,
    range: String,
    prefix: String,
    model: &'static str,
}

impl DemoCmd {
    pub fn run(self, json: bool) -> anyhow::Result<()> {
        let t0 = Instant::now();
        let c = CourseSpec {
            length: self.length,
            seed: self.seed,
            difficulty: self.difficulty,
        }
        .generate()?;
        let dir = std::env::temp_dir().join(format!("stride-demo-{}", std::process::id()));
        std::fs::create_dir_all(&dir)?;
        let course = dir.join("course.json");
        std::fs::write(&course, c.terrain.to_json_string())?;
        let args = self.process_args(c.goal)?;
        if !json {
            outln!(
                "demo: a {} m course (seed {}), planner and controller in two processes on prefix '{}'",
                self.length,
                self.seed,
                args.prefix
            );
        }
        let (mut planner, relay) = spawn_planner(&args, json)?;
        let out = run_controller(&args, &course, json)?;
        stop_gently(&mut planner);
        let _ = relay.join();
        let _ = std::fs::remove_dir_all(&dir);
        if !out.status.success() {
            anyhow::bail!(
                "the controller process failed: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        let v: serde_json::Value =
            serde_json::from_slice(&out.stdout).context("reading the controller's summary")?;
        let d = DemoOut::from_summary(&v, c.terrain.name(), t0);
        if json {
            return super::print_json(&d);
        }
        outln!(
            "demo: {} in {} strides across 2 processes; the controller received {} list versions ({} stale waits), decided in {:.1} µs per apex (p50) on the shared slice, waited {:.1} ms per apex for the planner (p50); {:.1} s in all",
            if d.reached_goal { "reached the goal" } else { "did NOT reach the goal" },
            d.steps,
            d.list_versions,
            d.stale_waits,
            d.decision_us_p50,
            d.wait_ms_p50,
            d.seconds
        );
        Ok(())
    }

    /// The processes' shared arguments for the goal `g`.
    fn process_args(&self, g: Apex) -> anyhow::Result<DemoArgs> {
        Ok(DemoArgs {
            exe: std::env::current_exe()?,
            goal: format!("{},{},{}", g.y, g.z, g.ydot),
            range: self.range.to_string(),
            prefix: self
                .prefix
                .clone()
                .unwrap_or_else(|| format!("stride-demo-{}", std::process::id())),
            model: match self.model {
                ModelKind::Bhop => "bhop",
                ModelKind::Slip => "slip",
            },
        })
    }
}

/// Starts `stride planner` (exiting after two idle seconds) and a thread that
/// relays its progress to stderr, one list line in ten (nothing when `quiet`).
fn spawn_planner(
    a: &DemoArgs,
    quiet: bool,
) -> anyhow::Result<(std::process::Child, std::thread::JoinHandle<()>)> {
    let mut planner = Command::new(&a.exe)
        .args([
            "planner", "--goal", &a.goal, "--range", &a.range, "--prefix", &a.prefix,
        ])
        .args(["--model", a.model])
        .args(["--max-idle-s", "2"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .context("starting the planner process")?;
    let perr = planner.stderr.take();
    let relay = std::thread::spawn(move || {
        let Some(e) = perr else { return };
        for (i, line) in BufReader::new(e).lines().map_while(Result::ok).enumerate() {
            if !quiet && (i % 10 == 0 || !line.contains(": list ")) {
                stderr_line(format_args!("  {line}"));
            }
        }
    });
    Ok((planner, relay))
}

/// Runs `stride --json controller` on the course file to its end; its stderr
/// is shown unless `json`.
fn run_controller(
    a: &DemoArgs,
    course: &std::path::Path,
    json: bool,
) -> anyhow::Result<std::process::Output> {
    Command::new(&a.exe)
        .args(["--json", "controller", "--terrain"])
        .arg(course)
        .args([
            "--goal", &a.goal, "--range", &a.range, "--prefix", &a.prefix,
        ])
        .args(["--deadline-ms", "1000", "--model", a.model])
        .stderr(if json {
            Stdio::null()
        } else {
            Stdio::inherit()
        })
        .output()
        .context("running the controller process")
}

impl DemoOut {
    /// The demo's summary from the controller's JSON summary `v`, on the course
    /// named `course`, the demo having started at `t0`.
    fn from_summary(v: &serde_json::Value, course: Option<&str>, t0: Instant) -> Self {
        let f = |k: &str| v[k].as_f64().unwrap_or(0.0);
        DemoOut {
            reached_goal: v["reached_goal"].as_bool().unwrap_or(false),
            steps: f("steps") as usize,
            processes: 2,
            list_versions: f("list_versions") as usize,
            stale_waits: f("stale_waits") as usize,
            decision_us_p50: f("decision_us_p50"),
            wait_ms_p50: f("wait_ms_p50"),
            course: course.unwrap_or("generated").to_string(),
            seconds: t0.elapsed().as_secs_f64(),
        }
    }
}
