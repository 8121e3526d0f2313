//! Joint torques and impedance references.
//!
//! In: a hand, its DOF values, the forces its links apply to the object (points and forces in
//! the hand's root frame), gravity in the root frame. Out: `τ_act = Σ J_iᵀ(θ) f_i + g(θ)` per
//! actuated DOF (couplings folded into the Jacobians), with `g(θ) = −Σ_l m_l J_lᵀ g` the torque
//! that holds the hand's own links against gravity, and the impedance reference
//! `θ_ref = θ + K⁻¹ τ_act`.

use crate::grasp::hand::Hand;
use crate::grasp::hand::kinematics::{link_poses, point_jacobian};
use nalgebra::{Point3, Vector3};

/// A force a link applies to the object.
#[derive(Debug, Clone, Copy)]
pub struct LinkForce {
    /// The link.
    pub link: usize,
    /// Application point (hand root frame).
    pub point: Point3<f64>,
    /// Force applied to the object (hand root frame, N).
    pub force: Vector3<f64>,
}

fn add_jt(tau: &mut [f64], jac: &nalgebra::DMatrix<f64>, f: &Vector3<f64>, scale: f64) {
    for (k, t) in tau.iter_mut().enumerate() {
        *t += scale * (jac[(0, k)] * f.x + jac[(1, k)] * f.y + jac[(2, k)] * f.z);
    }
}

/// `g(θ)`: the joint torques that hold the links against gravity `gravity` (m/s², root frame).
pub fn gravity_torques(hand: &Hand, q: &[f64], gravity: &Vector3<f64>) -> Vec<f64> {
    let poses = link_poses(hand, q);
    let mut tau = vec![0.0; hand.dofs.len()];
    for (l, link) in hand.links.iter().enumerate() {
        if link.mass > 0.0 {
            let p = poses[l] * link.center_of_mass;
            let jac = point_jacobian(hand, &poses, l, &p);
            add_jt(&mut tau, &jac, &(gravity * link.mass), -1.0);
        }
    }
    tau
}

/// `τ_act` for the contact forces, plus gravity compensation when `gravity` is given.
pub fn joint_torques(
    hand: &Hand,
    q: &[f64],
    forces: &[LinkForce],
    gravity: Option<&Vector3<f64>>,
) -> Vec<f64> {
    let poses = link_poses(hand, q);
    let mut tau = vec![0.0; hand.dofs.len()];
    for f in forces {
        let jac = point_jacobian(hand, &poses, f.link, &f.point);
        add_jt(&mut tau, &jac, &f.force, 1.0);
    }
    if let Some(g) = gravity {
        for (t, gk) in tau.iter_mut().zip(gravity_torques(hand, q, g)) {
            *t += gk;
        }
    }
    tau
}

/// `θ_ref = θ + K⁻¹ τ`, per actuated DOF, with the hand's stiffness.
pub fn impedance_reference(hand: &Hand, q: &[f64], tau: &[f64]) -> Vec<f64> {
    q.iter().zip(tau).zip(&hand.dofs).map(|((qk, tk), d)| qk + tk / d.stiffness).collect()
}

/// Joint-torque limit rows for [`super::forces::ForceProblem::torque_rows`]: contact `i` is
/// made by `links[i]` at `points[i]` (hand root frame) with the contact's tangent basis
/// rotated by `to_root` (object frame → hand root frame). Row k gives
/// `τ_k = Σ_i J_i,kᵀ (n_i f_n + t1_i f_t1 + t2_i f_t2)` over the stacked local force variables;
/// `limits[k]` bounds `|τ_k|`. Point and frictionless contacts (three variables per contact).
pub fn torque_limit_rows(
    hand: &Hand,
    q: &[f64],
    contacts: &[super::Contact],
    links: &[usize],
    points: &[Point3<f64>],
    to_root: &nalgebra::Rotation3<f64>,
    limits: &[f64],
) -> Vec<(Vec<f64>, f64)> {
    let poses = link_poses(hand, q);
    let mut rows = vec![vec![0.0; 3 * contacts.len()]; hand.dofs.len()];
    for (i, c) in contacts.iter().enumerate() {
        let jac = point_jacobian(hand, &poses, links[i], &points[i]);
        let n = c.normal.into_inner();
        let (t1, t2) = super::wrench::tangent_basis(&n);
        for (a, dir) in [n, t1, t2].iter().enumerate() {
            let d = to_root * dir;
            for (k, row) in rows.iter_mut().enumerate() {
                row[3 * i + a] = jac[(0, k)] * d.x + jac[(1, k)] * d.y + jac[(2, k)] * d.z;
            }
        }
    }
    rows.into_iter().zip(limits).map(|(r, l)| (r, *l)).collect()
}
