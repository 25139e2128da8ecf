//! The `stride` command line.

/// `println!` that ignores a closed stdout (e.g. piped into `head`) instead of panicking.
macro_rules! outln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

mod args;
mod bench_cmd;
mod bounds;
mod course_cmd;
mod experiment;
mod ipc_cmd;
mod model_cmd;
mod online_args;
mod plan_cmd;
mod run_cmd;
mod steal;
mod sweep_cmd;

use clap::{Parser, Subcommand};

/// Reactive footstep planning and control of a planar spring–mass hopper on rough terrain.
#[derive(Debug, Parser)]
#[command(name = "stride", version, about, long_about = None)]
pub struct Cli {
    #[command(flatten)]
    out: args::OutputArgs,
    #[command(subcommand)]
    cmd: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Build the prepares graph and deployment and report their sizes.
    Plan(plan_cmd::PlanCmd),
    /// Plan, then run the hopper from a start apex under the stride controller.
    Run(run_cmd::RunCmd),
    /// Run every start of a grid that lies in the deployed domain; report how many reach the goal.
    Sweep(sweep_cmd::SweepCmd),
    /// A rolling-horizon run across two processes: planner and controller over iceoryx2.
    Demo(ipc_cmd::DemoCmd),
    /// The online planner as a process: takes terrain and apex states over iceoryx2, publishes policy lists.
    Planner(ipc_cmd::PlannerCmd),
    /// The stride controller as a process: runs the simulated hopper on the planner's shared-memory list.
    Controller(ipc_cmd::ControllerCmd),
    /// Benchmarks: `stride bench online` times the online planner's updates.
    Bench(bench_cmd::BenchCmd),
    /// Generate a long course as a terrain file: rough (steps, gaps, platforms) or `--kind hazards`.
    Course(course_cmd::CourseCmd),
    /// Combine the JSON outputs of `sweep --shard K/N` into the result of one sweep.
    Merge(sweep_cmd::MergeCmd),
    /// The one-stride deadbeat control from one apex to another (25)–(29).
    Deadbeat(model_cmd::DeadbeatCmd),
    /// The apex return map (22) for one stride with a given control.
    ReturnMap(model_cmd::ReturnMapCmd),
}

/// Parses the command line and runs the command.
pub fn run() -> anyhow::Result<()> {
    let cli = Cli::parse();
    let json = cli.out.json;
    match cli.cmd {
        Command::Plan(c) => c.run(json),
        Command::Run(c) => c.run(json),
        Command::Sweep(c) => c.run(json),
        Command::Merge(c) => c.run(json),
        Command::Course(c) => c.run(json),
        Command::Bench(c) => c.run(json),
        Command::Demo(c) => c.run(json),
        Command::Planner(c) => c.run(json),
        Command::Controller(c) => c.run(json),
        Command::Deadbeat(c) => c.run(json),
        Command::ReturnMap(c) => c.run(json),
    }
}

/// Prints `v` as one JSON object on stdout.
fn print_json(v: &impl serde::Serialize) -> anyhow::Result<()> {
    outln!("{}", serde_json::to_string(v)?);
    Ok(())
}
