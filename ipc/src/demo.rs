//! Stand-ins for the planner and the controller processes, for fault tests and
//! demos: `cargo run -p stride-ipc --example list_publisher -- --prefix P` and
//! `cargo run -p stride-ipc --example list_controller -- --prefix P`. Each
//! writes one line per event to `out`, which the process tests parse.

use std::io::Write;
use std::time::{Duration, Instant};

use iceoryx2::prelude::{CallbackProgression, WaitSetBuilder};
use iceoryx2::waitset::WaitSetRunResult;
use stride_core::model::Apex;
use stride_core::plan::PolicyDefinition;

use crate::service::{
    quiet_logs, Ipc, IpcError, IpcOptions, PlannerInbox, PolicyPublisher, PolicySubscriber,
};
use crate::wire::{config_fingerprint, synthetic_list, ListController};
use stride_core::control::StrideController;

struct PublisherArgs {
    prefix: String,
    entries: usize,
    lists: u64,
    period: Duration,
    format_version: Option<u32>,
    exit_when_done: bool,
}

/// A stand-in's command line it cannot read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ArgError {
    /// A flag given without its value.
    #[error("{flag} needs a value")]
    MissingValue {
        /// The flag.
        flag: String,
    },
    /// A value that is not a whole number.
    #[error("{flag}: {source}")]
    Number {
        /// The flag.
        flag: String,
        /// Why it does not parse.
        #[source]
        source: std::num::ParseIntError,
    },
    /// A flag the stand-in does not know.
    #[error("unknown argument {flag}")]
    Unknown {
        /// The flag.
        flag: String,
    },
}

fn parse_publisher(args: &[String]) -> Result<PublisherArgs, ArgError> {
    let mut a = PublisherArgs {
        prefix: "stride".into(),
        entries: 1000,
        lists: 1,
        period: Duration::from_millis(20),
        format_version: None,
        exit_when_done: false,
    };
    let mut it = args.iter().cloned();
    while let Some(flag) = it.next() {
        let mut val = || {
            it.next()
                .ok_or_else(|| ArgError::MissingValue { flag: flag.clone() })
        };
        let num = |s: String| {
            s.parse::<u64>().map_err(|source| ArgError::Number {
                flag: flag.clone(),
                source,
            })
        };
        match flag.as_str() {
            "--prefix" => a.prefix = val()?,
            "--entries" => a.entries = num(val()?)? as usize,
            "--lists" => a.lists = num(val()?)?,
            "--period-ms" => a.period = Duration::from_millis(num(val()?)?),
            "--format-version" => a.format_version = Some(num(val()?)? as u32),
            "--exit-when-done" => a.exit_when_done = true,
            _ => return Err(ArgError::Unknown { flag }),
        }
    }
    Ok(a)
}

fn run_publisher(a: PublisherArgs, out: &mut dyn Write) -> Result<(), Box<dyn std::error::Error>> {
    quiet_logs();
    let o = IpcOptions::with_prefix(a.prefix);
    let mut list = synthetic_list(a.entries, &PolicyDefinition::default())?;
    if let Some(v) = a.format_version {
        list.header.format_version = v;
    }
    let inbox = PlannerInbox::new(&o)?;
    let mut publisher = PolicyPublisher::new(&o)?;
    let ws = WaitSetBuilder::new().create::<Ipc>()?;
    let wake = ws.attach_notification(inbox.listener())?;
    let tick = ws.attach_interval(a.period)?;
    writeln!(out, "ready")?;
    out.flush()?;
    let mut published = 0;
    loop {
        let (mut woke, mut ticked) = (false, false);
        let r = ws.wait_and_process_once_with_timeout(
            |id| {
                woke |= id.has_event_from(&wake);
                ticked |= id.has_event_from(&tick);
                CallbackProgression::Continue
            },
            a.period,
        )?;
        if !matches!(r, WaitSetRunResult::AllEventsHandled) {
            return Ok(()); // SIGTERM or SIGINT
        }
        if woke {
            let inb = inbox.take()?;
            if inb.hello {
                publisher.update_connections()?;
                writeln!(out, "hello")?;
            }
        }
        if ticked {
            if published < a.lists {
                let v = publisher.publish(&list)?;
                published += 1;
                writeln!(out, "published {v} {}", list.entries.len())?;
            } else if a.exit_when_done {
                return Ok(());
            } else {
                publisher.heartbeat()?;
                // Also catches a subscriber whose hello was missed.
                publisher.update_connections()?;
            }
        }
        out.flush()?;
    }
}

struct ControllerArgs {
    prefix: String,
    stale: Duration,
    run: Option<Duration>,
    select: bool,
}

fn parse_controller(args: &[String]) -> Result<ControllerArgs, ArgError> {
    let mut a = ControllerArgs {
        prefix: "stride".into(),
        stale: Duration::from_millis(200),
        run: None,
        select: false,
    };
    let mut it = args.iter().cloned();
    while let Some(flag) = it.next() {
        let mut val = || {
            it.next()
                .ok_or_else(|| ArgError::MissingValue { flag: flag.clone() })
        };
        let ms = |s: String| {
            s.parse::<u64>()
                .map(Duration::from_millis)
                .map_err(|source| ArgError::Number {
                    flag: flag.clone(),
                    source,
                })
        };
        match flag.as_str() {
            "--prefix" => a.prefix = val()?,
            "--stale-ms" => a.stale = ms(val()?)?,
            "--run-ms" => a.run = Some(ms(val()?)?),
            "--select" => a.select = true,
            _ => return Err(ArgError::Unknown { flag }),
        }
    }
    Ok(a)
}

fn run_controller(
    a: ControllerArgs,
    out: &mut dyn Write,
) -> Result<(), Box<dyn std::error::Error>> {
    quiet_logs();
    let policy = PolicyDefinition::default();
    let controller = if a.select {
        Some(ListController::new(&policy)?)
    } else {
        None
    };
    let o = IpcOptions::with_prefix(a.prefix);
    let mut sub = PolicySubscriber::new(&o, Some(config_fingerprint(&policy)), a.stale)?;
    let ws = WaitSetBuilder::new().create::<Ipc>()?;
    let listener = sub.listener();
    let _list_guard = ws.attach_notification(&*listener)?;
    let _tick = ws.attach_interval(Duration::from_millis(10))?;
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
                    let list = c.on(view);
                    let sel = StrideController::new(&list).select(Apex::new(1.0, 1.6, 0.5));
                    match sel {
                        Some(s) => writeln!(out, "selected {}", s.policy.to_bits())?,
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

/// The planner stand-in for fault tests and demos: publishes made-up policy lists
/// on `{prefix}/policies` and answers controllers' hellos.
///
/// ```text
/// list_publisher [--prefix P] [--entries N] [--lists N] [--period-ms M]
///                      [--format-version V] [--exit-when-done]
/// ```
///
/// Every `--period-ms` (default 20) it publishes the next list until `--lists`
/// (default 1) are out, then sends heartbeats. It waits in an iceoryx2 `WaitSet`
/// on the planner's wake-up event and the period's interval. Prints
/// `published <version> <entries>` for every list and `hello` for every
/// controller that asked for the current list. `--format-version` overrides the
/// header's format version (to test refusals).
pub fn publisher(args: &[String], out: &mut dyn Write) -> Result<(), Box<dyn std::error::Error>> {
    run_publisher(parse_publisher(args)?, out)
}

/// The controller stand-in for fault tests and demos: subscribes to
/// `{prefix}/policies`, holds the newest list in shared memory, and reports what
/// it sees.
///
/// ```text
/// list_controller [--prefix P] [--stale-ms S] [--run-ms R] [--select]
/// ```
///
/// Waits in an iceoryx2 `WaitSet` on the list event and a 10 ms interval.
/// Prints `list <version> <entries>` for every accepted list, `refused <error>`
/// for a refused one, `stale <version> <entries>` when nothing was heard from the planner
/// for `--stale-ms` (default 200) and `fresh <version> <entries>` when it is heard again.
/// With `--select` it also runs the stride controller on the borrowed list for
/// one apex per list and prints `selected <policy id or none>`. Exits after
/// `--run-ms` (default: never).
pub fn controller(args: &[String], out: &mut dyn Write) -> Result<(), Box<dyn std::error::Error>> {
    run_controller(parse_controller(args)?, out)
}
