//! The robot's question: which stored grasps can be made on the object in this pose, among
//! these obstacles, for this task.
//!
//! In: stored grasps, the hands (from the database), the object's pose in the world, world
//! obstacles, primitive tags to avoid, optional place pose and regrasp pair. Out: the grasps
//! whose hand at the grasp (contact DOFs), in the preshape at the start, and the approach sweep
//! between them (a translation: a linear shape cast per link piece) come within the threshold of
//! no obstacle, sorted by epsilon, with world-frame palm poses and the forces that hold the
//! weight under world gravity.

use crate::grasp::analysis::Contact;
use crate::grasp::analysis::forces::hold_weight;
use crate::grasp::hand::kinematics::link_poses;
use crate::grasp::hand::{Hand, Side};
use crate::grasp::sim::convert;
use crate::grasp::sim::{HandBody, Obstacle};
use crate::grasp::stored::StoredGrasp;
use crate::semantics::annotation::Annotation;
use nalgebra::{Isometry3, Point3, Unit, Vector3};
use parry3d_f64::query::ShapeCastOptions;

/// What the robot asks.
#[derive(Debug, Clone)]
pub struct Query<'a> {
    /// Object frame → world.
    pub pose: Isometry3<f64>,
    /// World obstacles.
    pub obstacles: &'a [Obstacle],
    /// The object's primitives whose tags are to be avoided (object frame).
    pub avoid: Vec<&'a Annotation>,
    /// Also collision-free with the object put down here.
    pub place: Option<Isometry3<f64>>,
    /// Only grasps feasible on both stable planes.
    pub regrasp: Option<[usize; 2]>,
    /// Only this hand (name).
    pub hand: Option<String>,
    /// Only this side.
    pub side: Option<Side>,
    /// Only grasps whose physics check passed both tests (`semgrasp validate --db`).
    pub validated: bool,
    /// At most this many answers.
    pub limit: usize,
    /// World gravity (m/s²).
    pub gravity: Vector3<f64>,
    /// Object mass (kg).
    pub mass: f64,
    /// Its centre of mass (object frame).
    pub center_of_mass: Point3<f64>,
    /// Friction for the forces.
    pub friction: f64,
    /// Clearance (m) an obstacle must keep from the hand.
    pub threshold: f64,
}

/// One answer.
#[derive(Debug, Clone)]
pub struct Answer {
    /// The stored grasp's rank.
    pub rank: usize,
    /// Palm at the grasp, world frame.
    pub palm_pose: Isometry3<f64>,
    /// Palm at the start, world frame.
    pub start_pose: Isometry3<f64>,
    /// Forces (N, world frame) holding the weight; empty when infeasible.
    pub forces: Vec<[f64; 3]>,
}

/// Every link piece's pose (world frame) with the palm at `palm` (object frame), DOFs `q`.
fn piece_poses(
    hand: &Hand,
    body: &HandBody,
    pose: &Isometry3<f64>,
    palm: &Isometry3<f64>,
    q: &[f64],
) -> Vec<Isometry3<f64>> {
    let root = pose * palm * hand.palm.inverse();
    let poses = link_poses(hand, q);
    body.geoms.iter().map(|g| root * poses[g.link]).collect()
}

/// Whether the grasp is free of the obstacles (world frame) with the object at `pose`: the
/// hand at the grasp, and the preshape swept from the start to the touch (a translation: an
/// exact linear shape cast per piece). Bounding spheres cull first.
pub fn free(
    hand: &Hand,
    body: &HandBody,
    g: &StoredGrasp,
    pose: &Isometry3<f64>,
    obstacles: &[Obstacle],
    tol: f64,
) -> bool {
    let at_grasp = piece_poses(hand, body, pose, &g.palm_pose, &g.dofs);
    let start = piece_poses(hand, body, pose, &g.start_pose, &g.start_dofs);
    let touch = (pose * g.palm_pose).translation.vector - (pose * g.start_pose).translation.vector;
    let opts = ShapeCastOptions {
        max_time_of_impact: 1.0,
        target_distance: tol,
        stop_at_penetration: true,
        compute_impact_geometry_on_penetration: false,
    };
    for (k, geom) in body.geoms.iter().enumerate() {
        let r = geom.sphere.radius;
        let (cg, cs) = (at_grasp[k] * geom.sphere.center, start[k] * geom.sphere.center);
        for o in obstacles {
            let near = |c: &Point3<f64>, extra: f64| {
                o.sphere.as_ref().is_none_or(|s| (s.center - c).norm() <= s.radius + r + extra + tol)
            };
            if near(&cg, 0.0)
                && parry3d_f64::query::distance(
                    &convert::pose(&at_grasp[k]),
                    &geom.shape,
                    &o.pose,
                    o.shape.as_ref(),
                )
                .is_ok_and(|d| d.distance <= tol)
            {
                return false;
            }
            let mid = cs + touch / 2.0;
            if near(&mid, touch.norm() / 2.0)
                && parry3d_f64::query::cast_shapes(
                    &convert::pose(&start[k]),
                    convert::vec(&touch),
                    &geom.shape,
                    &o.pose,
                    parry3d_f64::math::Vector::ZERO,
                    o.shape.as_ref(),
                    opts,
                )
                .is_ok_and(|hit| hit.is_some())
            {
                return false;
            }
        }
    }
    true
}

/// Answers the query; `hands[i]` goes with the hand names in the grasps.
pub fn answer(q: &Query, grasps: &[StoredGrasp], hands: &[(Hand, HandBody)]) -> Vec<Answer> {
    let avoid: Vec<Obstacle> =
        q.avoid.iter().filter_map(|a| Obstacle::primitive(&a.name, &a.shape, &a.pose).ok()).collect();
    let g_obj = q.pose.rotation.inverse() * q.gravity;
    let mut out: Vec<(f64, usize, Answer)> = Vec::new();
    for g in grasps {
        if q.hand.as_ref().is_some_and(|h| *h != g.hand) || q.side.is_some_and(|s| s != g.side) {
            continue;
        }
        if q.validated && !g.validation.as_ref().is_some_and(|v| v.passed()) {
            continue;
        }
        if let Some([k, l]) = q.regrasp
            && !(g.stable_planes.contains(&k) && g.stable_planes.contains(&l))
        {
            continue;
        }
        let Some((hand, body)) = hands.iter().find(|(h, _)| h.name == g.hand) else { continue };
        // Tags to avoid: no contact in the primitive, no link near it (object frame).
        if !avoid.is_empty()
            && (!free(hand, body, g, &Isometry3::identity(), &avoid, q.threshold)
                || g.contacts.iter().any(|c| {
                    avoid.iter().any(|o| {
                        let p = convert::point(&c.point);
                        o.shape.distance_to_point(&o.pose, p, true) <= q.threshold
                    })
                }))
        {
            continue;
        }
        if !free(hand, body, g, &q.pose, q.obstacles, q.threshold) {
            continue;
        }
        if let Some(place) = &q.place
            && !free(hand, body, g, place, q.obstacles, q.threshold)
        {
            continue;
        }
        out.push((
            g.epsilon,
            g.rank,
            Answer {
                rank: g.rank,
                palm_pose: q.pose * g.palm_pose,
                start_pose: q.pose * g.start_pose,
                forces: Vec::new(),
            },
        ));
    }
    out.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    out.truncate(q.limit);
    // Forces for the answers only.
    for (_, rank, a) in &mut out {
        let Some(g) = grasps.iter().find(|g| g.rank == *rank) else { continue };
        let contacts: Vec<Contact> = g
            .contacts
            .iter()
            .filter_map(|c| Unit::try_new(c.normal, 1e-12).map(|n| Contact { point: c.point, normal: n }))
            .collect();
        if let Some(f) = hold_weight(&contacts, q.center_of_mass, q.friction, g_obj * q.mass) {
            a.forces = f.iter().map(|f| (q.pose.rotation * Vector3::from(*f)).into()).collect();
        }
    }
    out.into_iter().map(|x| x.2).collect()
}
