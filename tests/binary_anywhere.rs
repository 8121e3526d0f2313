//! The binary runs anywhere: copied to an empty folder, started there with a clean environment
//! and the checkout and the shared data hidden (a private mount namespace lays empty folders
//! over them), it lists the built-in hands (the SAH from its embedded assets; the others named
//! with the file they need on the hand search path) and plans with `sah_right`.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A fresh folder under the system's temporary folder (not under `target/`, which is hidden).
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("semgrasp-anywhere-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Whether this machine lets the test hide folders (root and `unshare`).
fn can_hide() -> bool {
    Command::new("unshare")
        .args(["--mount", "sh", "-c", "mount -t tmpfs none /mnt"])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Runs the copied binary in `dir` with only PATH and HOME set and `hidden` folders emptied.
fn run_hidden(
    bin: &Path,
    dir: &Path,
    home: &Path,
    hidden: &[PathBuf],
    args: &[&str],
) -> (i32, String, String) {
    let mut script = String::new();
    for h in hidden {
        script.push_str(&format!("mount -t tmpfs none '{}' && ", h.display()));
    }
    script.push_str("exec \"$0\" \"$@\"");
    let mut cmd = if hidden.is_empty() {
        Command::new(bin)
    } else {
        let mut c = Command::new("unshare");
        c.args(["--mount", "sh", "-c", &script]).arg(bin);
        c
    };
    let out = cmd
        .args(args)
        .current_dir(dir)
        .env_clear()
        .env("PATH", std::env::var_os("PATH").unwrap_or_default())
        .env("HOME", home)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn copied_binary_lists_and_plans_with_sah_right_away_from_the_checkout() {
    let dir = scratch("run");
    let home = scratch("home");
    let bin = dir.join("semgrasp");
    std::fs::copy(env!("CARGO_BIN_EXE_semgrasp"), &bin).unwrap();
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).canonicalize().unwrap();
    let data = semgrasp_testdata::shared_data_dir().unwrap().canonicalize().unwrap();
    let hidden = if can_hide() {
        vec![workspace.clone(), data.clone()]
    } else {
        assert!(
            std::env::var_os("CI").is_none(),
            "under CI the checkout must be hidden (unshare --mount as root)"
        );
        eprintln!(
            "note: cannot hide the checkout here (needs root and unshare); running with a clean environment only"
        );
        Vec::new()
    };

    let (code, out, err) = run_hidden(&bin, &dir, &home, &hidden, &["hand", "list", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let hands = v["hands"].as_array().unwrap();
    let names: Vec<&str> = hands.iter().map(|h| h["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["sah_left", "sah_right"], "only the embedded hands load: {out}");
    for h in hands {
        let source = h["source"].as_str().unwrap();
        assert!(source.starts_with(home.to_str().unwrap()), "{source} is not in the user's cache");
        assert!(!source.starts_with(workspace.to_str().unwrap()), "{source}");
    }
    // The others say which file they need on the hand search path.
    let missing = v["unavailable"].as_array().unwrap();
    let franka =
        missing.iter().find(|m| m["name"] == "franka_hand").expect("franka_hand listed as unavailable");
    let reason = franka["reason"].as_str().unwrap();
    assert!(
        reason.contains("search:franka_hand/franka_hand.urdf") && reason.contains("SEMGRASP_HANDS"),
        "{reason}"
    );
    assert_eq!(hands.len() + missing.len(), 12, "{out}");

    let (code, out, err) = run_hidden(
        &bin,
        &dir,
        &home,
        &hidden,
        &["plan", "--hand", "sah", "--side", "right", "--candidates", "300", "--max-grasps", "10", "--json"],
    );
    assert_eq!(code, 0, "{err}");
    let plan: Value = serde_json::from_str(&out).unwrap();
    let grasps = plan["grasps"].as_array().unwrap();
    assert!(!grasps.is_empty(), "no grasp planned: {}", &out[..out.len().min(2000)]);
    assert!(grasps.iter().all(|g| g["hand"] == "sah_right"), "{}", grasps[0]);
    assert!(std::fs::read_dir(&dir).unwrap().count() == 1, "the run left files in its folder");
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&home);
}
