//! `semgrasp plan`: the documented JSON on the default mug, annotations honoured, clear errors.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use serde_json::Value;

#[path = "common/cli.rs"]
mod cli;
use cli::run;

fn nums(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn plan_json_has_the_documented_fields_and_the_same_grasps_for_any_thread_count() {
    let args = ["plan", "--candidates", "96", "--side", "both", "--stable-planes", "--json"];
    let (code, out, err) = run(&[&args[..], &["--threads", "1"]].concat());
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["hands"], serde_json::json!(["sah_left", "sah_right"]));
    // Per resting pose (both hands): the budget spread by probability, each at least a quarter
    // of an even share, so at least 96 per hand in all; the poses' counts add up.
    let per_plane = v["stats"]["per_plane"].as_array().unwrap();
    let total = v["candidates"].as_u64().unwrap();
    assert!(total >= 192, "{total} candidates");
    let sum = |k: &str| per_plane.iter().map(|p| p[k].as_u64().unwrap()).sum::<u64>();
    assert_eq!(sum("candidates"), total);
    assert_eq!(sum("force_closure"), v["force_closure"].as_u64().unwrap());
    assert_eq!(sum("kept"), v["grasps"].as_array().unwrap().len() as u64);
    for p in per_plane {
        assert!(p["plane"].is_u64() && p["roll_deg"].is_number() && p["rejections"].is_object());
    }
    for k in ["force_closure", "seconds", "torque_radius"] {
        assert!(v[k].is_number(), "{k}");
    }
    for k in ["per_candidate_ms", "toc_queries", "ca_iterations_mean"] {
        assert!(v["stats"][k].is_number(), "stats.{k}");
    }
    let rejected: u64 =
        v["stats"]["rejections"].as_object().unwrap().values().map(|x| x.as_u64().unwrap()).sum();
    assert_eq!(rejected + v["force_closure"].as_u64().unwrap(), total);
    let grasps = v["grasps"].as_array().unwrap();
    assert!(!grasps.is_empty());
    for g in grasps {
        for k in [
            "hand",
            "side",
            "preshape",
            "palm_pose",
            "approach",
            "dofs",
            "contacts",
            "epsilon",
            "epsilon_upper",
            "volume",
            "forces",
            "torques",
            "theta_ref",
            "stable_planes",
            "regrasp_pairs",
            "bimanual_pairs",
            "rest",
        ] {
            assert!(!g[k].is_null(), "grasp field {k}");
        }
        let plane = g["rest"]["plane"].as_u64().unwrap();
        assert!(g["stable_planes"].as_array().unwrap().contains(&serde_json::json!(plane)));
        assert_eq!(g["palm_pose"][3], serde_json::json!([0.0, 0.0, 0.0, 1.0]));
        assert!(g["epsilon"].as_f64().unwrap() > 1e-3);
        let n = g["dofs"].as_array().unwrap().len();
        assert_eq!(g["torques"].as_array().unwrap().len(), n);
        assert_eq!(g["theta_ref"].as_array().unwrap().len(), n);
        for c in g["contacts"].as_array().unwrap() {
            let nrm = nums(&c["normal"]);
            assert!((nrm.iter().map(|x| x * x).sum::<f64>().sqrt() - 1.0).abs() < 1e-9);
            assert!(c["link"].as_str().is_some_and(|l| !l.is_empty()));
        }
    }
    let (code, out2, err) = run(&[&args[..], &["--threads", "2"]].concat());
    assert_eq!(code, 0, "{err}");
    let w: Value = serde_json::from_str(&out2).unwrap();
    assert_eq!(v["grasps"], w["grasps"], "the grasps depend on the seed, not the thread count");
}

#[test]
fn a_bimanual_plan_names_each_grasps_half_and_its_contacts_lie_on_it() {
    let (code, out, err) = run(&["inspect", "--json"]);
    assert_eq!(code, 0, "{err}");
    let plane = &serde_json::from_str::<Value>(&out).unwrap()["middle_planes"][0];
    let (point, normal) = (nums(&plane["point"]), nums(&plane["normal"]));
    let (code, out, err) = run(&["plan", "--bimanual", "--candidates", "800", "--seed", "3", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let grasps = v["grasps"].as_array().unwrap();
    let mut halves = std::collections::BTreeSet::new();
    for g in grasps {
        let half = cli::checked_half(g);
        halves.insert(half);
        let sign = if half == "positive" { 1.0 } else { -1.0 };
        for c in g["contacts"].as_array().unwrap() {
            let p = nums(&c["point"]);
            let s: f64 = (0..3).map(|i| (p[i] - point[i]) * normal[i]).sum();
            // A contact lies within the contact threshold (0.1 mm) of its link, which stays on
            // its half.
            assert!(sign * s > -2e-4, "a {half} grasp's contact {s} m beyond the middle plane");
        }
    }
    assert_eq!(halves.len(), 2, "grasps on both halves");
    // Without --bimanual there is no half.
    let (code, out, err) = run(&["plan", "--candidates", "24", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert!(v["grasps"].as_array().unwrap().iter().all(|g| g.get("half").is_none()));
}

#[test]
fn plan_honours_an_obstacle_annotation_and_rejects_bad_files() {
    let dir = std::env::temp_dir().join(format!("semgrasp-cli-plan-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A box enclosing the whole default mug: every candidate must be rejected.
    let all = dir.join("all.json");
    std::fs::write(
        &all,
        r#"{"primitives": [{"name": "everything", "shape": {"type": "box", "half_extents": [0.3, 0.3, 0.3]},
            "pose": {"translation": [0, 0, 0], "rotation": [1, 0, 0, 0]}, "role": "obstacle", "tag": "hot"}]}"#,
    )
    .unwrap();
    let (code, out, err) =
        run(&["plan", "--candidates", "48", "--annotations", all.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["grasps"].as_array().unwrap().len(), 0);
    assert_eq!(v["force_closure"], 0);
    let bad = dir.join("bad.json");
    std::fs::write(
        &bad,
        r#"{"primitives": [{"name": "x", "shape": {"type": "sphere", "radius": -1},
        "pose": {"translation": [0, 0, 0], "rotation": [1, 0, 0, 0]}, "role": "obstacle"}]}"#,
    )
    .unwrap();
    let (code, _, err) = run(&["plan", "--annotations", bad.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("bad.json") && err.contains("primitives[0]") && err.contains("radius"), "{err}");
    let (code, _, err) = run(&["plan", "--annotations", "no/such/file.json"]);
    assert_eq!(code, 1);
    assert!(err.contains("no/such/file.json"), "{err}");
    let (code, _, err) = run(&["plan", "--preshapes", "nonexistent", "--candidates", "8"]);
    assert_eq!(code, 1);
    assert!(err.contains("nonexistent"), "{err}");
    let (code, _, err) = run(&["plan", "--hand", "shadow_right", "--side", "both", "--candidates", "8"]);
    assert_eq!(code, 1);
    assert!(err.contains("--side both"), "{err}");
}
