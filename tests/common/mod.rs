//! Helpers shared by the integration tests.
#![allow(dead_code, clippy::unwrap_used, clippy::panic)]

use nalgebra::Point3;
use semgrasp::grasp::hand::Hand;
use semgrasp::grasp::hand::kinematics::{link_poses, point_jacobian};

/// Checks the point Jacobian of `local` (in `link`'s frame) at `q` against central finite
/// differences of FK, linear rows and, when `angular`, the angular rows, to 1e-6.
pub fn assert_jacobian_matches_fd(hand: &Hand, q: &[f64], link: usize, local: Point3<f64>, angular: bool) {
    let poses = link_poses(hand, q);
    let p = poses[link] * local;
    let jac = point_jacobian(hand, &poses, link, &p);
    let h = 1e-6;
    for k in 0..hand.dofs.len() {
        let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
        qp[k] += h;
        qm[k] -= h;
        let (tp, tm) = (link_poses(hand, &qp)[link], link_poses(hand, &qm)[link]);
        let fd = (tp * local - tm * local) / (2.0 * h);
        let w = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
        for r in 0..3 {
            assert!(
                (jac[(r, k)] - fd[r]).abs() < 1e-6,
                "{} link {} dof {}: {} vs {}",
                hand.name,
                hand.links[link].name,
                hand.dofs[k].name,
                jac[(r, k)],
                fd[r]
            );
            if angular {
                assert!(
                    (jac[(r + 3, k)] - w[r]).abs() < 1e-6,
                    "{} link {} dof {}: angular",
                    hand.name,
                    hand.links[link].name,
                    hand.dofs[k].name
                );
            }
        }
    }
}

pub mod qhull_ref;
