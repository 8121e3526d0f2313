//! Stable-plane feasibility: on which resting poses a grasp can be made, the table under the
//! object being an obstacle.
//!
//! In: a kept grasp (its start, the simulated result), the hand, and one scene per stable plane
//! (the run's scene plus that table). Out: the stable planes on which the grasp is feasible.
//!
//! A table only rejects (obstacles stop a link and reject the grasp; they never change a
//! motion that does not touch them), so a grasp is feasible with the table exactly when the
//! same simulation with the table added ends the same way without touching it. A cheap test
//! first: the links' hull vertices must clear the table by the contact threshold at the start
//! (after any back-off), at the end of the approach (still in the preshape; the approach is a
//! translation, so the heights between are in between) and at the grasp; only grasps that
//! pass are simulated again with the table.

use crate::grasp::hand::Hand;
use crate::grasp::hand::kinematics::link_poses;
use crate::grasp::sim::{GraspStart, HandBody, Scene, SimOptions, SimulatedGrasp, simulate};
use crate::semantics::stable::StablePlane;
use nalgebra::{Isometry3, Translation3};

/// The lowest clearance (m) of the hand's hull vertices above the plane (negative: through it).
pub fn clearance(
    hand: &Hand,
    body: &HandBody,
    palm_pose: &Isometry3<f64>,
    dofs: &[f64],
    plane: &StablePlane,
) -> f64 {
    let root = palm_pose * hand.palm.inverse();
    let poses = link_poses(hand, dofs);
    let mut low = f64::INFINITY;
    for g in &body.geoms {
        let pose = root * poses[g.link];
        for p in &g.points {
            low = low.min(-(pose * p - plane.point).dot(&plane.normal));
        }
    }
    low
}

/// Whether the grasp is feasible on `plane`, simulated again in `scene` (which holds the table).
pub fn feasible(
    hand: &Hand,
    body: &HandBody,
    start: &GraspStart,
    grasp: &SimulatedGrasp,
    plane: &StablePlane,
    scene: &Scene,
    opts: &SimOptions,
) -> bool {
    let u = start.approach.unwrap_or(start.palm_pose.rotation * hand.approach);
    // The approach began at the start, or `began_behind` behind it when the start collided
    // (the palm then touched `backoff` behind the start).
    let behind = grasp.stats.began_behind;
    let began = Translation3::from(-u.normalize() * behind) * start.palm_pose;
    let tau = opts.threshold;
    let clear = |pose: &Isometry3<f64>, q: &[f64]| clearance(hand, body, pose, q, plane) > tau;
    if !(clear(&began, &start.dofs)
        && clear(&grasp.palm_pose, &start.dofs)
        && clear(&grasp.palm_pose, &grasp.dofs))
    {
        return false;
    }
    match simulate(hand, body, scene, start, opts) {
        Ok(g) => {
            g.failure.is_none()
                && g.obstacle_contacts.is_empty()
                && g.dofs.iter().zip(&grasp.dofs).all(|(a, b)| (a - b).abs() <= 1e-9)
                && (g.palm_pose.translation.vector - grasp.palm_pose.translation.vector).norm() <= 1e-9
        }
        Err(_) => false,
    }
}
