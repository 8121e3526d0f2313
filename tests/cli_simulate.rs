//! `semgrasp simulate`: the documented JSON for a grasp on the default mug, and clear errors.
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

#[test]
fn simulate_json_reports_contacts_within_the_threshold() {
    for hand in ["sah_right", "franka_hand"] {
        let (code, out, err) = run(&["simulate", "--hand", hand, "--json"]);
        assert_eq!(code, 0, "{err}");
        let v: Value = serde_json::from_str(&out).unwrap();
        assert_eq!(v["hand"], hand);
        assert!(v["failure"].is_null(), "{hand}: {}", v["failure"]);
        let contacts = v["contacts"].as_array().unwrap();
        assert!(!contacts.is_empty(), "{hand}: no contact");
        for c in contacts {
            let n: Vec<f64> = c["normal"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
            assert!(((n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt() - 1.0).abs() < 1e-9);
            let d = c["distance"].as_f64().unwrap();
            assert!((0.0..1e-4).contains(&d), "{hand}: gap {d}");
            assert!(c["link"].as_str().is_some_and(|l| !l.is_empty()));
        }
        let m = v["palm_pose"].as_array().unwrap();
        assert_eq!(m.len(), 4);
        assert_eq!(m[3], serde_json::json!([0.0, 0.0, 0.0, 1.0]));
        assert!(v["iterations"].as_u64().unwrap() >= v["toc_queries"].as_u64().unwrap());
    }
}

#[test]
fn simulate_rejects_bad_input_with_a_clear_error() {
    let (code, _, err) = run(&["simulate", "--palm", "{\"translation\": [0, 0]}"]);
    assert_eq!(code, 1);
    assert!(err.contains("--palm"), "{err}");
    let (code, _, err) = run(&["simulate", "--threshold=-1"]);
    assert_eq!(code, 1);
    assert!(err.contains("--threshold"), "{err}");
    let (code, _, err) = run(&["simulate", "no/such/object.obj"]);
    assert_eq!(code, 1);
    assert!(err.contains("no/such/object.obj"), "{err}");
    let (code, _, err) = run(&["simulate", "--preshape", "nonexistent"]);
    assert_eq!(code, 1);
    assert!(err.contains("nonexistent"), "{err}");
}
