//! Joint torques against finite-difference virtual work, and impedance references.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::needless_range_loop, clippy::panic, missing_docs)]

use nalgebra::{Point3, Vector3};
use semgrasp::grasp::analysis::torques::{LinkForce, gravity_torques, impedance_reference, joint_torques};
use semgrasp::grasp::hand::builtin;
use semgrasp::grasp::hand::kinematics::link_poses;
use semgrasp::grasp::hand::urdf::UrdfOptions;

/// The work Σ f·p − Σ m g·p_com as a function of q (points fixed in their links).
fn work(
    hand: &semgrasp::grasp::hand::Hand,
    q: &[f64],
    locals: &[(usize, Point3<f64>, Vector3<f64>)],
    g: &Vector3<f64>,
) -> f64 {
    let poses = link_poses(hand, q);
    let contact: f64 = locals.iter().map(|(l, p, f)| f.dot(&(poses[*l] * p).coords)).sum();
    let grav: f64 = hand
        .links
        .iter()
        .enumerate()
        .map(|(l, link)| link.mass * g.dot(&(poses[l] * link.center_of_mass).coords))
        .sum();
    contact - grav
}

#[test]
fn torques_are_the_virtual_work_of_the_forces_and_gravity() {
    for name in ["sah_right", "barrett_bh8_280", "svh_right"] {
        let hand = builtin::load(name, &UrdfOptions { meshes: false }).unwrap();
        let q: Vec<f64> = hand.dofs.iter().map(|d| 0.4 * d.lower + 0.6 * d.upper).collect();
        let poses = link_poses(&hand, &q);
        let g = Vector3::new(0.3, -1.2, -9.7);
        let locals: Vec<(usize, Point3<f64>, Vector3<f64>)> = hand
            .fingers
            .iter()
            .enumerate()
            .map(|(i, f)| {
                (
                    f.tip_link,
                    Point3::new(0.003, -0.002, 0.008),
                    Vector3::new(1.0 + i as f64, -0.5, 2.0 - i as f64),
                )
            })
            .collect();
        let applied: Vec<LinkForce> =
            locals.iter().map(|(l, p, f)| LinkForce { link: *l, point: poses[*l] * p, force: *f }).collect();
        let tau = joint_torques(&hand, &q, &applied, Some(&g));
        for k in 0..hand.dofs.len() {
            let h = 1e-6;
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[k] += h;
            qm[k] -= h;
            let fd = (work(&hand, &qp, &locals, &g) - work(&hand, &qm, &locals, &g)) / (2.0 * h);
            assert!(
                (tau[k] - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                "{name} dof {}: {} vs {fd}",
                hand.dofs[k].name,
                tau[k]
            );
        }
        let masses: f64 = hand.links.iter().map(|l| l.mass).sum();
        assert!(masses > 0.0, "{name}: no link masses");
        // With no contact forces, the torques are gravity compensation alone.
        let gt = gravity_torques(&hand, &q, &g);
        assert_eq!(joint_torques(&hand, &q, &[], Some(&g)), gt);
        // θ_ref = θ + τ/K.
        let r = impedance_reference(&hand, &q, &tau);
        for k in 0..hand.dofs.len() {
            assert!((r[k] - (q[k] + tau[k] / hand.dofs[k].stiffness)).abs() < 1e-15);
        }
    }
}
