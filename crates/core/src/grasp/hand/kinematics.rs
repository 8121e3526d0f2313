//! Forward kinematics and point Jacobians.
//!
//! In: a [`Hand`] and a DOF vector. Out: every link's pose in the root frame, and the geometric
//! Jacobian of a point on a link with respect to the actuated DOFs (couplings folded in): rows
//! 0–2 the point's linear velocity, rows 3–5 the link's angular velocity, both in the root
//! frame, per unit DOF velocity.

use super::model::{Hand, Joint, JointKind};
use nalgebra::{DMatrix, Isometry3, Point3, Translation3, UnitQuaternion};

/// The motion of a joint at value `v`, in its own frame.
pub fn joint_motion(j: &Joint, v: f64) -> Isometry3<f64> {
    match j.kind {
        JointKind::Revolute | JointKind::Continuous => {
            Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&j.axis, v))
        }
        JointKind::Prismatic => {
            Isometry3::from_parts(Translation3::from(j.axis.into_inner() * v), UnitQuaternion::identity())
        }
        JointKind::Fixed => Isometry3::identity(),
    }
}

/// Link poses (root frame) for DOF values `q`, written into `out` (resized to the link count).
pub fn link_poses_into(hand: &Hand, q: &[f64], out: &mut Vec<Isometry3<f64>>) {
    out.clear();
    out.resize(hand.links.len(), Isometry3::identity());
    for j in &hand.joints {
        let v = j.coupling.value(q);
        out[j.child] = out[j.parent] * j.origin * joint_motion(j, v);
    }
}

/// [`link_poses_into`] for the links marked in `needed` only, which must include every
/// marked link's ancestors; the other entries of `out` are left as they were (`out` already
/// holds one pose per link).
pub fn link_poses_of(hand: &Hand, q: &[f64], needed: &[bool], out: &mut [Isometry3<f64>]) {
    for (l, link) in hand.links.iter().enumerate() {
        if needed[l] && link.parent_joint.is_none() {
            out[l] = Isometry3::identity();
        }
    }
    for j in hand.joints.iter().filter(|j| needed[j.child]) {
        let v = j.coupling.value(q);
        out[j.child] = out[j.parent] * j.origin * joint_motion(j, v);
    }
}

/// Link poses (root frame) for DOF values `q`.
pub fn link_poses(hand: &Hand, q: &[f64]) -> Vec<Isometry3<f64>> {
    let mut out = Vec::with_capacity(hand.links.len());
    link_poses_into(hand, q, &mut out);
    out
}

/// The joints from the root down to `link`, root first.
pub fn joint_path(hand: &Hand, link: usize) -> Vec<usize> {
    let mut path = Vec::new();
    let mut l = link;
    while let Some(j) = hand.links[l].parent_joint {
        path.push(j);
        l = hand.joints[j].parent;
    }
    path.reverse();
    path
}

/// Geometric Jacobian (6 × DOFs) of the point `p` (root frame) carried by `link`, at the poses
/// `poses` (from [`link_poses`] for the same DOF values).
pub fn point_jacobian(hand: &Hand, poses: &[Isometry3<f64>], link: usize, p: &Point3<f64>) -> DMatrix<f64> {
    let mut jac = DMatrix::zeros(6, hand.dofs.len());
    for ji in joint_path(hand, link) {
        let j = &hand.joints[ji];
        if !j.moves() {
            continue;
        }
        // The joint frame in the root frame (the axis is fixed in it during the joint's motion).
        let frame = poses[j.parent] * j.origin;
        let axis = frame.rotation * j.axis.into_inner();
        let (lin, ang) = match j.kind {
            JointKind::Prismatic => (axis, nalgebra::Vector3::zeros()),
            _ => (axis.cross(&(p - Point3::from(frame.translation.vector))), axis),
        };
        for &(k, m) in &j.coupling.terms {
            for r in 0..3 {
                jac[(r, k)] += m * lin[r];
                jac[(r + 3, k)] += m * ang[r];
            }
        }
    }
    jac
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The poses of a marked finger (and its ancestors) are the full pass's; the rest stay.
    #[test]
    fn marked_link_poses_match_the_full_pass() {
        let hand = crate::grasp::hand::builtin::load("sah_right", &Default::default()).unwrap();
        let q: Vec<f64> = (0..hand.dofs.len()).map(|k| 0.1 + 0.07 * k as f64).collect();
        let full = link_poses(&hand, &q);
        let tip = hand.links.len() - 1;
        let mut needed = vec![false; hand.links.len()];
        for ji in joint_path(&hand, tip) {
            needed[hand.joints[ji].parent] = true;
            needed[hand.joints[ji].child] = true;
        }
        let stale = Isometry3::translation(1.0, 2.0, 3.0);
        let mut out = vec![stale; hand.links.len()];
        link_poses_of(&hand, &q, &needed, &mut out);
        assert!(needed.iter().filter(|n| **n).count() >= 3);
        for (l, (got, want)) in out.iter().zip(&full).enumerate() {
            assert_eq!(*got, if needed[l] { *want } else { stale }, "link {l}");
        }
    }
}
