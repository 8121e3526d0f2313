//! Runs the `semgrasp` binary: exit code, stdout, stderr. Included by the CLI tests with
//! `#[path]` (they need nothing else from `common`).
#![allow(
    dead_code,
    clippy::unwrap_used,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use std::process::Command;

/// Runs `semgrasp ARGS`.
pub fn run(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_semgrasp")).args(args).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
