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
use nalgebra::{Isometry3, Point3, Translation3, Vector3};

/// The hand's collision hull vertices (object frame), the palm at `palm_pose`, DOFs `dofs`.
pub fn hull_vertices(
    hand: &Hand,
    body: &HandBody,
    palm_pose: &Isometry3<f64>,
    dofs: &[f64],
) -> Vec<Point3<f64>> {
    let root = palm_pose * hand.palm.inverse();
    let poses = link_poses(hand, dofs);
    body.geoms
        .iter()
        .flat_map(|g| {
            let pose = root * poses[g.link];
            g.points.iter().map(move |p| pose * p)
        })
        .collect()
}

/// The lowest clearance (m) of `vertices` above the table through `point` whose outward
/// normal (object → table) is `normal` (negative: through it).
pub fn clearance(vertices: &[Point3<f64>], point: &Point3<f64>, normal: &Vector3<f64>) -> f64 {
    vertices.iter().map(|v| -(v - point).dot(normal)).fold(f64::INFINITY, f64::min)
}

/// Whether the grasp is feasible on `plane`, simulated again in `scene` (the run's scene with the
/// table as its last obstacle).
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
    let clear = |pose: &Isometry3<f64>, q: &[f64]| {
        clearance(&hull_vertices(hand, body, pose, q), &plane.point, &plane.normal) > tau
    };
    if !(clear(&began, &start.dofs)
        && clear(&grasp.palm_pose, &start.dofs)
        && clear(&grasp.palm_pose, &grasp.dofs))
    {
        return false;
    }
    match simulate(hand, body, scene, start, opts) {
        Ok(g) => {
            // The table is the scene's last obstacle; the run's own stops (a half's middle
            // plane) may hold a finger as they did in the grasp itself.
            let table = scene.obstacles.len().saturating_sub(1);
            g.failure.is_none()
                && g.obstacle_contacts.iter().all(|c| c.obstacle != table)
                && g.dofs.iter().zip(&grasp.dofs).all(|(a, b)| (a - b).abs() <= 1e-9)
                && (g.palm_pose.translation.vector - grasp.palm_pose.translation.vector).norm() <= 1e-9
        }
        Err(_) => false,
    }
}
