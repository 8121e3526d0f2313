//! Hand kinematics against an independent URDF implementation (yourdfpy) and finite
//! differences.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::needless_range_loop,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use nalgebra::{Matrix4, Point3};
mod common;

use semgrasp_core::grasp::hand::kinematics::link_poses;
use semgrasp_core::grasp::hand::urdf::{UrdfOptions, load};
use std::collections::HashMap;

#[derive(serde::Deserialize)]
struct Config {
    joints: HashMap<String, f64>,
    links: HashMap<String, [[f64; 4]; 4]>,
}
#[derive(serde::Deserialize)]
struct HandRef {
    urdf: String,
    root: String,
    actuated: Vec<String>,
    configs: Vec<Config>,
}
#[derive(serde::Deserialize)]
struct Doc {
    hands: Vec<HandRef>,
}

#[test]
fn fk_matches_yourdfpy_on_random_configurations() {
    // tests/data/fk_reference.json: scripts/fk_reference.py (yourdfpy 0.0.60), see its header.
    let doc: Doc = serde_json::from_str(include_str!("data/fk_reference.json")).unwrap();
    assert_eq!(doc.hands.len(), 9);
    for h in &doc.hands {
        let path = semgrasp_testdata::require(&format!("hands/{}", h.urdf));
        let hand = load(&path, &UrdfOptions { meshes: false }).unwrap();
        assert_eq!(hand.links[hand.root].name, h.root, "{}", h.urdf);
        let names: Vec<&str> = hand.dofs.iter().map(|d| d.name.as_str()).collect();
        assert_eq!(names, h.actuated.iter().map(String::as_str).collect::<Vec<_>>(), "{}", h.urdf);
        for c in &h.configs {
            let q: Vec<f64> = hand.dofs.iter().map(|d| c.joints[&d.name]).collect();
            let poses = link_poses(&hand, &q);
            assert_eq!(c.links.len(), hand.links.len());
            for (li, l) in hand.links.iter().enumerate() {
                let want = Matrix4::from_fn(|r, k| c.links[&l.name][r][k]);
                let got = poses[li].to_homogeneous();
                let err = (got - want).abs().max();
                assert!(err < 1e-6, "{} link {}: error {err}", h.urdf, l.name);
            }
        }
    }
}

#[test]
fn jacobians_match_finite_differences() {
    for rel in [
        "schunk_svh/svh_right.urdf",
        "robotiq_2f85/robotiq_arg2f_85.urdf",
        "franka_hand/franka_hand.urdf",
        "shadow_hand_dexurdf/shadow_hand_right.urdf",
        "allegro_hand_dexurdf/allegro_hand_right.urdf",
    ] {
        let hand = load(&semgrasp_testdata::require(&format!("hands/{rel}")), &UrdfOptions { meshes: false })
            .unwrap();
        let q: Vec<f64> = hand.dofs.iter().map(|d| 0.3 * d.lower + 0.7 * d.upper).collect();
        for link in 0..hand.links.len() {
            common::assert_jacobian_matches_fd(&hand, &q, link, Point3::new(0.01, -0.02, 0.015), true);
        }
    }
}
