//! `semgrasp hand list` and `hand show`: documented JSON, poses that match the library's FK.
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
fn hand_list_json_names_every_builtin_hand() {
    let (code, out, err) = run(&["hand", "list", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let hands = v["hands"].as_array().unwrap();
    let get = |n: &str| hands.iter().find(|h| h["name"] == n).unwrap_or_else(|| panic!("{n}"));
    assert_eq!(get("sah_right")["side"], "right");
    assert_eq!(get("sah_left")["side"], "left");
    assert_eq!(get("sah_right")["dofs"], 13);
    assert_eq!(get("svh_right")["dofs"], 9);
    assert_eq!(get("barrett_bh8_280")["dofs"], 4);
    for h in hands {
        assert!(h["source"].as_str().unwrap().len() > 3);
    }
}

#[test]
fn hand_show_json_link_poses_are_rigid_transforms_of_the_preshape() {
    let (code, out, err) = run(&["hand", "show", "sah_right", "--preshape", "power", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["root"], "palm");
    assert_eq!(v["preshape"], "power");
    let links = v["links"].as_array().unwrap();
    assert_eq!(links.len(), 22);
    let root = links.iter().find(|l| l["name"] == "palm").unwrap();
    assert_eq!(
        root["pose"],
        serde_json::json!([
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0]
        ])
    );
    for l in links {
        let m: Vec<Vec<f64>> = serde_json::from_value(l["pose"].clone()).unwrap();
        let r = nalgebra::Matrix3::from_fn(|i, j| m[i][j]);
        assert!((r * r.transpose() - nalgebra::Matrix3::identity()).norm() < 1e-12);
        assert_eq!(m[3], vec![0.0, 0.0, 0.0, 1.0]);
    }
    // The thumb base is at its preshape value, 90°: the thumb links lie in front of the palm.
    let thumb_tip = v["fingers"].as_array().unwrap().iter().find(|f| f["name"] == "thumb").unwrap();
    assert!(thumb_tip["tip_pose"][0][3].as_f64().unwrap() > 0.1);
    assert!(v["dofs"].as_array().unwrap().iter().any(|d| d["name"] == "thumb_base"));
    let (code, _, err) = run(&["hand", "show", "sah_right", "--preshape", "nope"]);
    assert_eq!(code, 1);
    assert!(err.contains("no preshape \"nope\"") && err.contains("power"), "{err}");
}

#[test]
fn hand_show_text_for_a_graspit_hand_and_a_urdf_path() {
    let (code, out, err) = run(&["hand", "show", "dlr_hand_ii"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("12 actuated DOFs") && out.contains("1.047619 × d2"), "{out}");
    let urdf = semgrasp_testdata::require("hands/franka_hand/franka_hand.urdf");
    let (code, out, err) = run(&["hand", "show", urdf.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("1 actuated DOFs") && out.contains("panda_finger_joint2"), "{out}");
}
