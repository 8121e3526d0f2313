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

/// The half of the middle plane (`positive`, `negative`) a bimanual grasp of `plan --json`, or
/// an answer of `query --json`, says it holds, asserted to be its hand's: left hands hold the
/// positive half, right hands the negative one (`docs/conventions.md`, "Bimanual").
pub fn checked_half(g: &serde_json::Value) -> &str {
    let (side, half) = (g["side"].as_str().unwrap(), g["half"].as_str().unwrap());
    assert_eq!(half, if side == "left" { "positive" } else { "negative" }, "{side}");
    half
}
