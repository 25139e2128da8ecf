//! A controller stand-in for fault tests and demos: subscribes to
//! `{prefix}/policies`, holds the newest list in shared memory, and reports what
//! it sees.
//!
//! ```text
//! stride-ipc-controller [--prefix P] [--stale-ms S] [--run-ms R] [--select]
//! ```
//!
//! Waits in an iceoryx2 `WaitSet` on the list event and a 10 ms interval.
//! Prints `list <version> <entries>` for every accepted list, `refused <error>`
//! for a refused one, `stale <version> <entries>` when nothing was heard from the planner
//! for `--stale-ms` (default 200) and `fresh <version> <entries>` when it is heard again.
//! With `--select` it also runs the stride controller on the borrowed list for
//! one apex per list and prints `selected <policy id or none>`. Exits after
//! `--run-ms` (default: never).

use std::io::Write;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use iceoryx2::prelude::{CallbackProgression, WaitSetBuilder};
use iceoryx2::waitset::WaitSetRunResult;
use stride_core::model::Apex;
use stride_core::plan::PlanConfig;
use stride_ipc::service::{quiet_logs, Ipc, IpcError, IpcOptions, PolicySubscriber};
use stride_ipc::wire::{config_fingerprint, ListController};

struct Args {
    prefix: String,
    stale: Duration,
    run: Option<Duration>,
    select: bool,
}

fn parse() -> Result<Args, String> {
    let mut a = Args {
        prefix: "stride".into(),
        stale: Duration::from_millis(200),
        run: None,
        select: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut val = || it.next().ok_or(format!("{flag} needs a value"));
        let ms = |s: String| {
            s.parse::<u64>()
                .map(Duration::from_millis)
                .map_err(|e| format!("{flag}: {e}"))
        };
        match flag.as_str() {
            "--prefix" => a.prefix = val()?,
            "--stale-ms" => a.stale = ms(val()?)?,
            "--run-ms" => a.run = Some(ms(val()?)?),
            "--select" => a.select = true,
            _ => return Err(format!("unknown argument {flag}")),
        }
    }
    Ok(a)
}

fn run(a: Args) -> Result<(), Box<dyn std::error::Error>> {
    quiet_logs();
    let config = PlanConfig::default();
    let controller = if a.select {
        Some(ListController::new(&config)?)
    } else {
        None
    };
    let o = IpcOptions::with_prefix(a.prefix);
    let mut sub = PolicySubscriber::new(&o, Some(config_fingerprint(&config)), a.stale)?;
    let ws = WaitSetBuilder::new().create::<Ipc>()?;
    let listener = sub.listener();
    let _list_guard = ws.attach_notification(&*listener)?;
    let _tick = ws.attach_interval(Duration::from_millis(10))?;
    let mut out = std::io::stdout();
    writeln!(out, "ready")?;
    out.flush()?;
    let start = Instant::now();
    let mut stale = false;
    loop {
        let r = ws.wait_and_process_once_with_timeout(
            |_| CallbackProgression::Continue,
            Duration::from_millis(10),
        )?;
        if !matches!(r, WaitSetRunResult::AllEventsHandled) {
            return Ok(());
        }
        match sub.poll() {
            Ok(Some(v)) => {
                let n = sub.latest().map_or(0, |(_, e)| e.len());
                writeln!(out, "list {v} {n}")?;
                if let (Some(c), Some(view)) = (&controller, sub.view()) {
                    let sel = c.select(&view, Apex::new(1.0, 1.6, 0.5));
                    match sel {
                        Some(e) => writeln!(out, "selected {}", e.policy_id)?,
                        None => writeln!(out, "selected none")?,
                    }
                }
            }
            Ok(None) => {}
            Err(IpcError::Refused(e)) => writeln!(out, "refused {e}")?,
            Err(e) => return Err(e.into()),
        }
        let now_stale = sub.is_stale();
        if now_stale != stale && sub.version().is_some() {
            // Read from the held shared-memory sample: it outlives its publisher.
            let (v, n) = sub
                .latest()
                .map_or((0, 0), |(h, e)| (h.list_version, e.len()));
            writeln!(out, "{} {v} {n}", if now_stale { "stale" } else { "fresh" })?;
            stale = now_stale;
        }
        out.flush()?;
        if a.run.is_some_and(|d| start.elapsed() > d) {
            return Ok(());
        }
    }
}

fn main() -> ExitCode {
    match parse().map_err(Into::into).and_then(run) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("stride-ipc-controller: {e}");
            ExitCode::FAILURE
        }
    }
}
