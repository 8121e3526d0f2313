//! `semgrasp render`: a PNG of the requested size showing the object, a plan's hand at its grasp,
//! and clear errors for bad arguments and files. Needs an adapter (the software one in CI).
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

#[path = "common/cli.rs"]
mod cli;
use cli::run;

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("semgrasp-cli-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Pixels that are not the background colour (sRGB 242, 242, 245).
fn drawn(img: &image::RgbaImage) -> usize {
    img.pixels()
        .filter(|p| p[0].abs_diff(242) > 3 || p[1].abs_diff(242) > 3 || p[2].abs_diff(245) > 3)
        .count()
}

#[test]
fn renders_the_default_mug_and_a_planned_grasp_at_the_requested_size() {
    let out = tmp("mug.png");
    let (code, stdout, err) =
        run(&["render", "--out", out.to_str().unwrap(), "--size", "200x150", "--show", ""]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("200×150") && stdout.contains("mug.png"), "{stdout}");
    let bare = image::open(&out).unwrap().to_rgba8();
    assert_eq!(bare.dimensions(), (200, 150));
    let object = drawn(&bare);
    assert!(object > 2000, "the mug covers {object} pixels");
    // The framed mug sits in the middle.
    let p = bare.get_pixel(100, 75);
    assert!(p[0].abs_diff(242) > 3 || p[2].abs_diff(245) > 3, "centre pixel {p:?} is background");

    let plan = tmp("plan.json");
    let (code, json, err) = run(&["plan", "--candidates", "96", "--json"]);
    assert_eq!(code, 0, "{err}");
    std::fs::write(&plan, json).unwrap();
    let with = tmp("grasp.png");
    let (code, _, err) = run(&[
        "render",
        "--out",
        with.to_str().unwrap(),
        "--size",
        "200x150",
        "--plan",
        plan.to_str().unwrap(),
        "--show",
        "contacts,cones",
    ]);
    assert_eq!(code, 0, "{err}");
    let img = image::open(&with).unwrap().to_rgba8();
    // The hand adds pixels; the camera frames both, so the picture changes a lot.
    let changed =
        img.pixels().zip(bare.pixels()).filter(|(a, b)| (0..3).any(|k| a[k].abs_diff(b[k]) > 8)).count();
    assert!(changed > 3000, "the grasp changed only {changed} pixels");
}

#[test]
fn bad_arguments_and_files_are_named() {
    let out = tmp("bad.png");
    let o = out.to_str().unwrap();
    let (code, _, err) = run(&["render", "--out", o, "--size", "0x10"]);
    assert_eq!(code, 1);
    assert!(err.contains("--size 0x10"), "{err}");
    let (code, _, err) = run(&["render", "--out", o, "--view", "bottom"]);
    assert_eq!(code, 1);
    assert!(err.contains("--view bottom"), "{err}");
    let (code, _, err) = run(&["render", "--out", o, "--show", "planes"]);
    assert_eq!(code, 1);
    assert!(err.contains("unknown overlay 'planes'"), "{err}");
    let missing = tmp("missing.json");
    let (code, _, err) = run(&["render", "--out", o, "--plan", missing.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("missing.json"), "{err}");
    let foreign = tmp("foreign.json");
    std::fs::write(&foreign, "{\"grasps\": 3}").unwrap();
    let (code, _, err) = run(&["render", "--out", o, "--plan", foreign.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("foreign.json") && err.contains("not a plan"), "{err}");
    let empty = tmp("empty.json");
    std::fs::write(&empty, "{\"grasps\": []}").unwrap();
    let (code, _, err) = run(&["render", "--out", o, "--plan", empty.to_str().unwrap(), "--grasp", "2"]);
    assert_eq!(code, 1);
    assert!(err.contains("--grasp 2") && err.contains("0 grasps"), "{err}");
    let unwritable = tmp("no-such-dir").join("x.png");
    let (code, _, err) = run(&["render", "--out", unwritable.to_str().unwrap(), "--size", "8x8"]);
    assert_eq!(code, 1);
    assert!(err.contains("x.png"), "{err}");
    assert!(!out.exists(), "nothing written for failed runs");
}

/// Issue 23, row 16: on a headless machine without `XDG_RUNTIME_DIR`, a render that succeeds
/// prints no errors (mesa's device-select layer used to make libwayland print two).
#[test]
fn headless_render_prints_no_wayland_errors() {
    let out = tmp("quiet.png");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_semgrasp"))
        .args(["render", "--out", out.to_str().unwrap(), "--size", "64x48"])
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("NODEVICE_SELECT")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(!err.contains("error"), "a successful render printed: {err}");
    assert!(image::open(&out).is_ok());
}
