//! A planner stand-in for fault tests and demos: publishes made-up policy lists
//! on `{prefix}/policies` and answers controllers' hellos.
//!
//! ```text
//! stride-ipc-publisher [--prefix P] [--entries N] [--lists N] [--period-ms M]
//!                      [--format-version V] [--exit-when-done]
//! ```
//!
//! Every `--period-ms` (default 20) it publishes the next list until `--lists`
//! (default 1) are out, then sends heartbeats. It waits in an iceoryx2 `WaitSet`
//! on the planner's wake-up event and the period's interval. Prints
//! `published <version> <entries>` for every list and `hello` for every
//! controller that asked for the current list. `--format-version` overrides the
//! header's format version (to test refusals).

use std::io::Write;
use std::process::ExitCode;
use std::time::Duration;

use iceoryx2::prelude::{CallbackProgression, WaitSetBuilder};
use iceoryx2::waitset::WaitSetRunResult;
use stride_core::plan::PlanConfig;
use stride_ipc::service::{quiet_logs, Ipc, IpcOptions, PlannerInbox, PolicyPublisher};
use stride_ipc::wire::synthetic_list;

struct Args {
    prefix: String,
    entries: usize,
    lists: u64,
    period: Duration,
    format_version: Option<u32>,
    exit_when_done: bool,
}

fn parse() -> Result<Args, String> {
    let mut a = Args {
        prefix: "stride".into(),
        entries: 1000,
        lists: 1,
        period: Duration::from_millis(20),
        format_version: None,
        exit_when_done: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut val = || it.next().ok_or(format!("{flag} needs a value"));
        let num = |s: String| s.parse::<u64>().map_err(|e| format!("{flag}: {e}"));
        match flag.as_str() {
            "--prefix" => a.prefix = val()?,
            "--entries" => a.entries = num(val()?)? as usize,
            "--lists" => a.lists = num(val()?)?,
            "--period-ms" => a.period = Duration::from_millis(num(val()?)?),
            "--format-version" => a.format_version = Some(num(val()?)? as u32),
            "--exit-when-done" => a.exit_when_done = true,
            _ => return Err(format!("unknown argument {flag}")),
        }
    }
    Ok(a)
}

fn run(a: Args) -> Result<(), Box<dyn std::error::Error>> {
    quiet_logs();
    let o = IpcOptions::with_prefix(a.prefix);
    let mut list = synthetic_list(a.entries, &PlanConfig::default())?;
    if let Some(v) = a.format_version {
        list.header.format_version = v;
    }
    let inbox = PlannerInbox::new(&o)?;
    let mut publisher = PolicyPublisher::new(&o)?;
    let ws = WaitSetBuilder::new().create::<Ipc>()?;
    let wake = ws.attach_notification(inbox.listener())?;
    let tick = ws.attach_interval(a.period)?;
    let mut out = std::io::stdout();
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

fn main() -> ExitCode {
    match parse().map_err(Into::into).and_then(run) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("stride-ipc-publisher: {e}");
            ExitCode::FAILURE
        }
    }
}
