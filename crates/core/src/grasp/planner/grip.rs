//! The hand's side of a grip: what [`crate::grasp::analysis::grip`] needs of a simulated grasp.
//!
//! In: the hand, the simulated grasp (contacts with their links, DOFs, palm pose), the
//! problem's gravity and mass, friction and the grip settings. Out: the [`Grip`] (commanded
//! forces, torques within the limits, resisted disturbance) or why none exists.

use super::{PlanOptions, Problem};
use crate::grasp::analysis::Contact;
use crate::grasp::analysis::grip::{Grip, GripError, GripHand, GripOptions, GripProblem, grip};
use crate::grasp::analysis::torques::gravity_torques;
use crate::grasp::hand::Hand;
use crate::grasp::hand::kinematics::{link_poses, point_jacobian};
use crate::grasp::sim::SimulatedGrasp;
use nalgebra::{DMatrix, Isometry3, Point3};

/// The hand at the grasp: each contact's linear Jacobian in the object frame, K, the effort
/// limits and the gravity torques.
pub fn grip_hand(hand: &Hand, sim: &SimulatedGrasp, gravity: &nalgebra::Vector3<f64>) -> GripHand {
    let contacts: Vec<(usize, Point3<f64>)> = sim.contacts.iter().map(|c| (c.link, c.point)).collect();
    grip_hand_at(hand, &sim.palm_pose, &sim.dofs, &contacts, gravity)
}

/// [`grip_hand`] for the palm at `palm_pose` (object frame), DOFs `dofs`, contacts as (link,
/// point in the object frame) and gravity in the object frame.
pub fn grip_hand_at(
    hand: &Hand,
    palm_pose: &Isometry3<f64>,
    dofs: &[f64],
    contacts: &[(usize, Point3<f64>)],
    gravity: &nalgebra::Vector3<f64>,
) -> GripHand {
    let root = palm_pose * hand.palm.inverse();
    let inv = root.inverse();
    let poses = link_poses(hand, dofs);
    let n = hand.dofs.len();
    let r = root.rotation.to_rotation_matrix();
    let jacobians = contacts
        .iter()
        .map(|(link, point)| {
            let full = point_jacobian(hand, &poses, *link, &(inv * point));
            let lin: DMatrix<f64> = full.rows(0, 3).into_owned();
            DMatrix::from_fn(3, n, |i, k| (0..3).map(|a| r[(i, a)] * lin[(a, k)]).sum())
        })
        .collect();
    GripHand {
        jacobians,
        stiffness: hand.dofs.iter().map(|d| d.stiffness).collect(),
        effort: hand.dofs.iter().map(|d| d.effort).collect(),
        gravity_torque: gravity_torques(hand, dofs, &(inv.rotation * gravity)),
    }
}

/// The grip settings of a plan for an object of `mass`.
pub fn grip_options(opts: &PlanOptions, mass: f64) -> GripOptions {
    let weight = mass * opts.gravity.norm();
    GripOptions {
        disturbance: opts.disturbance.unwrap_or(weight),
        cone_margin: opts.cone_margin,
        ..GripOptions::for_weight(weight)
    }
}

/// The grip of a simulated grasp under `gravity` (object frame; [`super::runs::run_gravity`]).
pub fn grasp_grip(
    problem: &Problem,
    hand: &Hand,
    (sim, contacts): (&SimulatedGrasp, &[Contact]),
    friction: f64,
    gravity: &nalgebra::Vector3<f64>,
) -> Result<Grip, GripError> {
    let opts = &problem.options;
    let mass = opts.mass.unwrap_or(problem.object.mass);
    let gh = grip_hand(hand, sim, gravity);
    grip(&GripProblem {
        contacts,
        center_of_mass: problem.object.center_of_mass,
        friction,
        weight: gravity * mass,
        hand: &gh,
        options: grip_options(opts, mass),
    })
}
