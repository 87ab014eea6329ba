//! Output into a closed pipe ends the process quietly (SIGPIPE's default action), never with a
//! panic and a backtrace: `spikenav protocol … | head -1`.

mod common;
use common::*;
use std::os::unix::process::ExitStatusExt;

/// SIGPIPE's number on Linux.
const SIGPIPE: i32 = 13;

#[test]
fn a_closed_pipe_ends_the_output_without_a_panic() {
    let proto = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("protocols/window.toml");
    // A pipe whose reader is gone before the child starts: its first line of output meets a
    // broken pipe, whenever it comes (no race with a reader that closes "in time").
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = spikenav().args(["protocol", s(&proto)]).stdout(writer).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "a broken pipe must not panic: {err}");
    assert_eq!(out.status.signal(), Some(SIGPIPE), "ends by SIGPIPE, not exit {:?}: {err}", out.status.code());
}
