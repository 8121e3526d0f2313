//! Joint torques against finite-difference virtual work, and impedance references.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::needless_range_loop,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use nalgebra::{Point3, Vector3};
use semgrasp_core::grasp::analysis::torques::{
    LinkForce, gravity_torques, impedance_reference, joint_torques,
};
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::hand::kinematics::link_poses;
use semgrasp_core::grasp::hand::urdf::UrdfOptions;

/// The work Σ f·p − Σ m g·p_com as a function of q (points fixed in their links).
fn work(
    hand: &semgrasp_core::grasp::hand::Hand,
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

/// Torque limits built from the hand's Jacobians: the optimal forces' joint torques stay within
/// them, and limits below what the weight needs make the problem infeasible.
#[test]
fn joint_torque_limits_bound_the_optimal_forces() {
    use nalgebra::{Rotation3, Vector6};
    use semgrasp_core::grasp::analysis::Contact;
    use semgrasp_core::grasp::analysis::ContactModel;
    use semgrasp_core::grasp::analysis::forces::{ConeForm, ForceProblem, ForceStatus, Objective, solve};
    use semgrasp_core::grasp::analysis::torques::torque_limit_rows;
    let hand = builtin::load("sah_right", &UrdfOptions { meshes: false }).unwrap();
    let q = hand.preshape("precision").unwrap().dofs.clone();
    let poses = link_poses(&hand, &q);
    // Contacts at the thumb and index tips, normals facing each other; object frame = root.
    let (lt, li) = (hand.fingers[0].tip_link, hand.fingers[1].tip_link);
    let (pt, pi) = (poses[lt] * Point3::origin(), poses[li] * Point3::origin());
    let axis = (pi - pt).normalize();
    let contacts = [
        Contact::new(pt.coords.into(), axis.into(), "thumb").unwrap(),
        Contact::new(pi.coords.into(), (-axis).into(), "index").unwrap(),
    ];
    let com = nalgebra::center(&pt, &pi);
    let base = |rows: Vec<(Vec<f64>, f64)>| ForceProblem {
        contacts: &contacts,
        center_of_mass: com,
        friction: 1.0,
        model: ContactModel::Point,
        torsional_friction: 0.0,
        external: Vector6::new(0.0, 0.0, -0.1 * 9.81, 0.0, 0.0, 0.0),
        min_normal_force: 0.5,
        max_normal_force: 100.0,
        torque_rows: rows,
        objective: Objective::MinTotalNormal,
    };
    let free = solve(&base(Vec::new()), ConeForm::SecondOrder);
    assert_eq!(free.status, ForceStatus::Solved);
    let limit_rows = |limit: f64| {
        torque_limit_rows(
            &hand,
            &q,
            &contacts,
            &[lt, li],
            &[pt, pi],
            &Rotation3::identity(),
            &vec![limit; hand.dofs.len()],
        )
    };
    let rows = limit_rows(0.3);
    let limited = solve(&base(rows.clone()), ConeForm::SecondOrder);
    assert_eq!(limited.status, ForceStatus::Solved);
    let x: Vec<f64> = limited.local.iter().flatten().copied().collect();
    // The rows are the hand's Jacobians: they reproduce joint_torques for the solved forces,
    // and those torques stay within the limits.
    let forces: Vec<LinkForce> = [(lt, pt), (li, pi)]
        .iter()
        .zip(&limited.forces)
        .map(|((l, p), f)| LinkForce { link: *l, point: *p, force: Vector3::from(*f) })
        .collect();
    let tau = joint_torques(&hand, &q, &forces, None);
    for (k, (a, l)) in rows.iter().enumerate() {
        let from_rows: f64 = a.iter().zip(&x).map(|(p, v)| p * v).sum();
        assert!(from_rows.abs() <= l + 1e-6, "{from_rows} > {l}");
        assert!((from_rows - tau[k]).abs() < 1e-9, "dof {k}");
    }
    let tiny = limit_rows(1e-4);
    assert_eq!(solve(&base(tiny), ConeForm::SecondOrder).status, ForceStatus::Infeasible);
}
