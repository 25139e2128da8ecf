//! The `stride` command-line tool. Every subcommand takes `--json` to print one
//! JSON object on stdout; errors go to stderr with a non-zero exit code.

mod cli;

fn main() -> std::process::ExitCode {
    match cli::run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}
