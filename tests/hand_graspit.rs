//! The GraspIt! DLR Hand II: its XML loads with its DH chains and coupled distal joints.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::needless_range_loop,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

mod common;

use semgrasp_core::grasp::hand::graspit;
use semgrasp_core::grasp::hand::kinematics::link_poses;
use semgrasp_core::grasp::hand::urdf::UrdfOptions;
use semgrasp_core::grasp::hand::{JointKind, Shape};

#[test]
fn dlr_hand_loads_with_its_coupled_chains() {
    let hand = graspit::load(
        &semgrasp_testdata::require("hands/dlr_hand_ii_graspit/DLR.xml"),
        &UrdfOptions::default(),
    )
    .unwrap();
    assert_eq!(hand.dofs.len(), 12);
    assert_eq!(hand.joints.len(), 16);
    assert!(hand.joints.iter().all(|j| j.kind == JointKind::Revolute));
    // The distal joint of each chain follows its DOF with 1.047619 and a 90° offset.
    let distal = &hand.joints[3];
    assert_eq!(distal.coupling.terms[0].0, 2);
    assert!((distal.coupling.terms[0].1 - 1.047619).abs() < 1e-9);
    assert!((distal.coupling.offset - 90f64.to_radians()).abs() < 1e-12);
    assert!((hand.dofs[2].upper - 100f64.to_radians()).abs() < 1e-12);
}

#[test]
fn dlr_links_join_end_to_end_and_jacobians_match_finite_differences() {
    let hand = graspit::load(
        &semgrasp_testdata::require("hands/dlr_hand_ii_graspit/DLR.xml"),
        &UrdfOptions::default(),
    )
    .unwrap();
    let q: Vec<f64> = hand.dofs.iter().map(|d| 0.6 * d.lower + 0.4 * d.upper).collect();
    let poses = link_poses(&hand, &q);
    // Each phalanx mesh reaches the next joint: consecutive links' meshes overlap or touch.
    for c in 0..4 {
        for (a, b) in [("link1", "link2"), ("link2", "link3")] {
            let (la, lb) = (
                hand.link_index(&format!("chain{c}_{a}")).unwrap(),
                hand.link_index(&format!("chain{c}_{b}")).unwrap(),
            );
            let pts = |l: usize| -> Vec<nalgebra::Point3<f64>> {
                let g = &hand.links[l].collisions[0];
                let Shape::Mesh { mesh, .. } = &g.shape else { panic!("mesh") };
                mesh.positions.iter().map(|v| poses[l] * g.origin * v).collect()
            };
            let (pa, pb) = (pts(la), pts(lb));
            let gap =
                pa.iter().flat_map(|x| pb.iter().map(move |y| (x - y).norm())).fold(f64::INFINITY, f64::min);
            assert!(gap < 3e-3, "chain {c}: {a}–{b} vertices {:.1} mm apart", gap * 1e3);
        }
    }
    for link in 0..hand.links.len() {
        common::assert_jacobian_matches_fd(&hand, &q, link, nalgebra::Point3::new(0.01, 0.0, 0.02), true);
    }
}
