//! The publisher stand-in of [`stride_ipc::demo::publisher`]: see there for the arguments
//! and what it prints.

use std::process::ExitCode;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match stride_ipc::demo::publisher(&args, &mut std::io::stdout()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("list_publisher: {e}");
            ExitCode::FAILURE
        }
    }
}
