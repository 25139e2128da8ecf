//! What the process tests share.

use std::io::{BufRead, BufReader};
use std::process::Child;
use std::sync::mpsc;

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
