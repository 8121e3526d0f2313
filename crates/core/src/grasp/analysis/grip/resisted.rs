//! From the solved servo torques to the [`Grip`]: the contact forces they make and the
//! disturbance they resist in every direction (exact line searches from the commanded state).

use super::{DIRECTIONS, Grip, GripProblem, Response, sphere_directions};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3, Vector6};

/// The largest step `s ≥ 0` along `b` from `x` that stays in the cone `‖x_t‖ ≤ μ x_n`.
pub(super) fn cone_step(mu: f64, x: [f64; 3], b: [f64; 3]) -> f64 {
    // h(s) = μ²(x_n + s b_n)² − (x_t1 + s b_t1)² − (x_t2 + s b_t2)² ≥ 0 and x_n + s b_n ≥ 0.
    let qa = mu * mu * b[0] * b[0] - b[1] * b[1] - b[2] * b[2];
    let qb = 2.0 * (mu * mu * x[0] * b[0] - x[1] * b[1] - x[2] * b[2]);
    let qc = (mu * mu * x[0] * x[0] - x[1] * x[1] - x[2] * x[2]).max(0.0);
    let mut s = f64::INFINITY;
    if b[0] < 0.0 {
        s = s.min(-x[0].max(0.0) / b[0]);
    }
    // The first positive root of h.
    if qa.abs() < 1e-15 {
        if qb < 0.0 {
            s = s.min(-qc / qb);
        }
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let r = disc.sqrt();
            let roots = [(-qb - r) / (2.0 * qa), (-qb + r) / (2.0 * qa)];
            if let Some(first) = roots.iter().copied().filter(|t| *t > 0.0).reduce(f64::min) {
                s = s.min(first);
            }
        }
    }
    s.max(0.0)
}

/// The servo torques deflect a finger at most this far from its simulated value (rad or m).
pub const MAX_DEFLECTION: f64 = 0.01;
/// ... and move the object at most this far (m) ...
pub const MAX_SHIFT: f64 = 0.001;
/// ... and turn it at most this much (rad).
pub const MAX_TURN: f64 = 0.01;

pub(super) fn finish(
    p: &GripProblem,
    basis: &[Matrix3<f64>],
    resp: &Response,
    tmap: &DMatrix<f64>,
    y: &DVector<f64>,
) -> Grip {
    let k = p.contacts.len();
    let nf = resp.free.len();
    // The servo torques: solved for the DOFs that move a contact, g(θ) for the rest.
    let mut tau0 = DVector::from_column_slice(&p.hand.gravity_torque);
    for (v, &d) in resp.free.iter().enumerate() {
        tau0[d] = y[v];
    }
    let beyond = DVector::from_iterator(nf, resp.free.iter().map(|&d| tau0[d] - p.hand.gravity_torque[d]));
    let local = &resp.torque * beyond + &resp.rest;
    let resisted = |wrench: &dyn Fn(&Vector3<f64>) -> Vector6<f64>| {
        sphere_directions(DIRECTIONS)
            .iter()
            .map(|u| {
                let dx = &resp.local * wrench(u);
                let mut s = f64::INFINITY;
                for i in 0..k {
                    let xi = [local[3 * i], local[3 * i + 1], local[3 * i + 2]];
                    let bi = [dx[3 * i], dx[3 * i + 1], dx[3 * i + 2]];
                    s = s.min(cone_step(p.friction, xi, bi));
                }
                let dtau = tmap * &dx;
                for (d, e) in p.hand.effort.iter().enumerate() {
                    if let Some(e) = e {
                        let (t, dt) = (tau0[d], dtau[d]);
                        if dt > 1e-15 {
                            s = s.min(((e - t) / dt).max(0.0));
                        } else if dt < -1e-15 {
                            s = s.min(((-e - t) / dt).max(0.0));
                        }
                    }
                }
                s
            })
            .fold(f64::INFINITY, f64::min)
    };
    let resisted_force = resisted(&|u| Vector6::new(u.x, u.y, u.z, 0.0, 0.0, 0.0));
    let resisted_torque = resisted(&|u| Vector6::new(0.0, 0.0, 0.0, u.x, u.y, u.z));
    let forces = basis
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let f = b * Vector3::new(local[3 * i], local[3 * i + 1], local[3 * i + 2]);
            [f.x, f.y, f.z]
        })
        .collect();
    Grip {
        forces,
        torques: tau0.iter().copied().collect(),
        planned: y[nf].clamp(0.0, 1.0),
        resisted_force,
        resisted_torque,
    }
}
