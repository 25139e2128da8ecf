//! What the tests of the `stride` binary share: the binary as a command, a run
//! of it to its end (and its JSON), a test course's path, and a child's stderr
//! line by line.
//!
//! Each test binary includes this module and uses a part of it.
#![allow(dead_code)]

use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Output};
use std::sync::mpsc;

/// The `stride` binary these tests were built with, as a command to add
/// arguments and pipes to.
pub fn stride() -> Command {
    Command::new(env!("CARGO_BIN_EXE_stride"))
}

/// `stride args`, run to its end (stdout and stderr captured).
pub fn run(args: &[&str]) -> Output {
    stride()
        .args(args)
        .output()
        .expect("the stride binary runs")
}

/// `stride args`, which must succeed, and the one JSON object it prints.
pub fn json(args: &[&str]) -> serde_json::Value {
    let out = run(args);
    assert!(
        out.status.success(),
        "stride {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

/// The path of the test course `name` in `scripts/courses/` (`islands-12m`, …).
pub fn course(name: &str) -> String {
    format!(
        "{}/../scripts/courses/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// The child's stderr, line by line, on a channel (read on a thread of its own,
/// so the child never blocks on a full pipe).
pub fn stderr_lines(child: &mut Child) -> mpsc::Receiver<String> {
    let (tx, rx) = mpsc::channel();
    let err = child.stderr.take().expect("stderr piped");
    std::thread::spawn(move || {
        for l in BufReader::new(err).lines().map_while(Result::ok) {
            let _ = tx.send(l);
        }
    });
    rx
}
