//! `semgrasp analyze`: the documented JSON, analytic values, and bad input naming the field.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use nalgebra::Vector6;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn write(name: &str, text: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("analyze");
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn run(p: &Path) -> (i32, String, String) {
    let out =
        Command::new(env!("CARGO_BIN_EXE_semgrasp")).arg("analyze").arg(p).arg("--json").output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const PINCH: &str = r#"{"center_of_mass": [0,0,0], "torque_radius": 0.05, "friction": 0.5, "mass": 0.4,
 "contacts": [{"point": [0.03,0,0], "normal": [-1,0,0]}, {"point": [-0.03,0,0], "normal": [1,0,0]}]}"#;

#[test]
fn pinch_reports_rank_deficiency_and_mg_over_two_mu() {
    let (code, out, err) = run(&write("pinch.json", PINCH));
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    for f in [
        "epsilon",
        "epsilon_upper",
        "volume",
        "force_closure",
        "torque_radius",
        "forces",
        "torsional_moments",
        "status",
        "seconds",
    ] {
        assert!(v.get(f).is_some(), "missing {f}");
    }
    assert_eq!(v["epsilon"], 0.0);
    assert_eq!(v["force_closure"], false);
    assert_eq!(v["status"], "solved");
    let f0 = v["forces"][0].as_array().unwrap();
    assert!((f0[0].as_f64().unwrap() + 0.4 * 9.81 / 1.0).abs() < 1e-6, "{f0:?}");
}

#[test]
fn torque_radius_from_a_mesh_and_soft_contacts() {
    write(
        "cube.obj",
        "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 1\nv 1 -1 1\nv 1 1 1\nv -1 1 1\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n",
    );
    let text = PINCH.replace(r#""torque_radius": 0.05"#, r#""mesh": "cube.obj", "contact_model": "soft""#);
    let (code, out, err) = run(&write("soft.json", &text));
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert!((v["torque_radius"].as_f64().unwrap() - 3f64.sqrt()).abs() < 1e-12);
    assert_eq!(v["torsional_moments"].as_array().unwrap().len(), 2);
}

#[test]
fn bad_fields_are_named() {
    for (name, text, field) in [
        ("nan.json", PINCH.replace("[0.03,0,0]", "[NaN,0,0]"), "not a grasp description"),
        ("zero_normal.json", PINCH.replace("[-1,0,0]", "[0,0,0]"), "contacts[0].normal has zero length"),
        ("no_contacts.json", r#"{"center_of_mass": [0,0,0], "torque_radius": 0.05, "friction": 0.5, "mass": 0.4, "contacts": []}"#.to_string(), "contacts is empty"),
        ("mu.json", PINCH.replace(r#""friction": 0.5"#, r#""friction": 0"#), "friction must be a positive"),
        ("mass.json", PINCH.replace(r#""mass": 0.4"#, r#""mass": -1"#), "mass must be"),
        ("rho.json", PINCH.replace(r#""torque_radius": 0.05, "#, ""), "give torque_radius or mesh"),
        ("unknown.json", PINCH.replace(r#""mass": 0.4"#, r#""mass": 0.4, "mas": 1"#), "unknown field"),
    ] {
        let p = write(name, &text);
        let (code, _, err) = run(&p);
        assert_eq!(code, 1, "{name}");
        assert!(err.contains(name) && err.contains(field), "{name}: {err}");
    }
}

#[test]
fn hull_volume_of_known_polytopes() {
    use semgrasp_core::grasp::analysis::hull_volume;
    // The 6-cube [−1, 1]^6 has volume 64; the cross-polytope ±e_i has 2^6 / 6!.
    let cube: Vec<Vector6<f64>> =
        (0..64u32).map(|b| Vector6::from_fn(|i, _| if b >> i & 1 == 1 { 1.0 } else { -1.0 })).collect();
    assert!((hull_volume(&cube).unwrap() - 64.0).abs() < 1e-9);
    let cross: Vec<Vector6<f64>> = (0..12)
        .map(|k| {
            let mut v = Vector6::zeros();
            v[k / 2] = if k % 2 == 0 { 1.0 } else { -1.0 };
            v
        })
        .collect();
    assert!((hull_volume(&cross).unwrap() - 64.0 / 720.0).abs() < 1e-12);
}
