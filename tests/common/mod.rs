//! Helpers shared by the integration tests.
#![allow(
    dead_code,
    clippy::unwrap_used,
    clippy::panic,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use nalgebra::{Isometry3, Point3, Vector3};
use semgrasp_core::grasp::analysis::Contact;
use semgrasp_core::grasp::hand::Hand;
use semgrasp_core::grasp::hand::kinematics::{link_poses, point_jacobian};

/// Every hull vertex of the hand model's links, object frame, palm at `palm` with `q`.
pub fn hand_vertices(hand: &Hand, palm: &Isometry3<f64>, q: &[f64]) -> Vec<Point3<f64>> {
    let root = palm * hand.palm.inverse();
    let poses = link_poses(hand, q);
    hand.links
        .iter()
        .enumerate()
        .flat_map(|(l, link)| link.convex.iter().flatten().map(move |p| (l, *p)))
        .map(|(l, p)| root * (poses[l] * p))
        .collect()
}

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
pub mod render;
pub mod sim;
pub mod snapshot;

/// A small deterministic generator (splitmix64) for seeded random tests.
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// A uniformly distributed unit vector.
    pub fn unit(&mut self) -> Vector3<f64> {
        loop {
            let v = Vector3::new(2.0 * self.next() - 1.0, 2.0 * self.next() - 1.0, 2.0 * self.next() - 1.0);
            if v.norm() > 0.1 && v.norm() <= 1.0 {
                return v.normalize();
            }
        }
    }
}

/// `k` contacts on a sphere of radius 4 cm with inward normals tilted by up to ~40°.
pub fn random_grasp(rng: &mut Rng, k: usize) -> Vec<Contact> {
    (0..k)
        .map(|_| {
            let d = rng.unit();
            let p = d * 0.04;
            let n = (-d + rng.unit() * 0.6).normalize();
            Contact::new([p.x, p.y, p.z], [n.x, n.y, n.z], "c").unwrap()
        })
        .collect()
}
