//! Grip forces with margin: the contact forces a hand commands so that the grasp keeps holding
//! when the object is pushed, within the hand's joint-torque limits.
//!
//! In: contacts (object frame), friction μ, the weight, the hand at the grasp (each contact's
//! point Jacobian in the object frame, the DOFs' stiffness K and effort limits, the gravity
//! torques g(θ)) and [`GripOptions`]. Out: a [`Grip`] — the servo torques τ (θ_ref = θ + K⁻¹τ),
//! the contact forces they make, the fraction of the disturbance set they were planned for, and
//! the disturbance force and torque they resist in every direction — or why none exist.
//!
//! The model (`docs/conventions.md`, "Grip"): the contacts are stiff springs (c₀ per contact) in
//! series with the fingers' joint stiffness, sticking. The design variables are the servo
//! torques of the DOFs that move a contact, not the contact forces: the forces that *emerge*
//! from torques τ are linear in τ and the weight (a statically indeterminate grasp cannot be
//! commanded any balancing force set, only those the mechanism's compliance distributes). A
//! disturbance wrench d moves the object by a small twist δx; every contact point moves with it
//! and its finger deflects, so the forces change by Δf = −K_c Gᵀ δx with
//! K_c = (J K⁻¹ Jᵀ + c₀ I)⁻¹ and δx = (G K_c Gᵀ)⁻¹ d. The forces f₀(τ) stay inside the cones
//! narrowed by the margin, and f₀ + Δf(d) stays inside the cones (and the torque limits) for
//! every d of the disturbance set: a ball of radius D about no load and about the weight
//! removed (the object still on the table, or pushed up) — its hull's vertices suffice because
//! the cones and limits are convex. One conic program maximises the planned fraction s ≤ 1 of
//! that set, then least total normal force.

use super::contact::Contact;
use super::wrench::tangent_basis;
use nalgebra::{DMatrix, DVector, Matrix3, Point3, Vector3, Vector6};

/// Grip settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripOptions {
    /// Disturbance force magnitude D (N) the grip must resist in any direction.
    pub disturbance: f64,
    /// The commanded forces stay inside cones of friction μ·(1 − margin).
    pub cone_margin: f64,
    /// Compliance of a contact in series with its finger (m/N); it also stands for the palm
    /// and the links no DOF moves.
    pub contact_compliance: f64,
    /// Joint torques stay within effort·(1 − margin), commanded and disturbed.
    pub torque_margin: f64,
}

impl GripOptions {
    /// The defaults for an object of weight `weight` (N): D = the weight, cone margin 0.2,
    /// 10 µm/N, torque margin 0.2.
    pub fn for_weight(weight: f64) -> Self {
        GripOptions { disturbance: weight, cone_margin: 0.2, contact_compliance: 1e-6, torque_margin: 0.2 }
    }
}

/// The hand at the grasp, as the grip needs it.
#[derive(Debug, Clone)]
pub struct GripHand {
    /// Per contact: the 3 × n linear Jacobian of the contact point on its link (object frame).
    pub jacobians: Vec<DMatrix<f64>>,
    /// Per DOF: stiffness K.
    pub stiffness: Vec<f64>,
    /// Per DOF: effort limit, if any.
    pub effort: Vec<Option<f64>>,
    /// Per DOF: the torque that holds the links against gravity.
    pub gravity_torque: Vec<f64>,
}

/// A grip problem.
#[derive(Debug, Clone)]
pub struct GripProblem<'a> {
    /// The contacts.
    pub contacts: &'a [Contact],
    /// Centre of mass.
    pub center_of_mass: Point3<f64>,
    /// Friction μ.
    pub friction: f64,
    /// The weight (N, object frame): mass × gravity.
    pub weight: Vector3<f64>,
    /// The hand.
    pub hand: &'a GripHand,
    /// Settings.
    pub options: GripOptions,
}

/// A grip.
#[derive(Debug, Clone)]
pub struct Grip {
    /// The commanded force each contact applies to the object (object frame, N).
    pub forces: Vec<[f64; 3]>,
    /// Joint torques τ = Σ Jᵢᵀfᵢ + g(θ) per DOF.
    pub torques: Vec<f64>,
    /// The fraction of the disturbance set the forces were planned for (1: all of it).
    pub planned: f64,
    /// The largest disturbance force (N) resisted in every direction from the held state.
    pub resisted_force: f64,
    /// The largest disturbance torque (N·m) about the centre of mass resisted in every
    /// direction.
    pub resisted_torque: f64,
}

/// Why no grip exists.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum GripError {
    /// Even the weight alone needs a joint torque above its limit.
    #[error("the weight needs a joint torque above the hand's limit")]
    TorqueLimit,
    /// The contacts cannot balance the weight, or the solver failed.
    #[error("no contact forces balance the weight")]
    Unbalanced,
}

/// The linear response of the contact forces (local `(f_n, f_t1, f_t2)` per contact, stacked)
/// to a disturbance wrench at the centre of mass, and the forces that emerge from the servo
/// torques.
struct Response {
    /// 3k × 6: the change under a disturbance wrench.
    local: DMatrix<f64>,
    /// The DOFs that move a contact (the design variables), in order.
    free: Vec<usize>,
    /// 3k × free: the forces per unit servo torque beyond gravity compensation.
    torque: DMatrix<f64>,
    /// 3k: the forces at gravity compensation alone (the weight on the contacts' stiffness).
    rest: DVector<f64>,
    /// free × free and free: the fingers' deflection δθ = D·T + d₀ under torques T beyond g(θ).
    deflect: (DMatrix<f64>, DVector<f64>),
    /// 6 × free and 6: the object's displacement δx = X·T + x₀ (translation, rotation).
    shift: (DMatrix<f64>, DVector<f64>),
}

/// Contact bases `[n t1 t2]`.
fn bases(contacts: &[Contact]) -> Vec<Matrix3<f64>> {
    contacts
        .iter()
        .map(|c| {
            let n = c.normal.into_inner();
            let (t1, t2) = tangent_basis(&n);
            Matrix3::from_columns(&[n, t1, t2])
        })
        .collect()
}

/// The grasp map G (6 × 3k, object-frame forces) about the centre of mass.
fn grasp_map(contacts: &[Contact], com: &Point3<f64>) -> DMatrix<f64> {
    let mut g = DMatrix::zeros(6, 3 * contacts.len());
    for (i, c) in contacts.iter().enumerate() {
        let r = c.point - com;
        for a in 0..3 {
            let mut e = Vector3::zeros();
            e[a] = 1.0;
            let t = r.cross(&e);
            g[(a, 3 * i + a)] = 1.0;
            for b in 0..3 {
                g[(3 + b, 3 * i + a)] = t[b];
            }
        }
    }
    g
}

fn response(p: &GripProblem, basis: &[Matrix3<f64>]) -> Option<Response> {
    let k = p.contacts.len();
    let n = p.hand.stiffness.len();
    let mut jac = DMatrix::zeros(3 * k, n);
    for (i, j) in p.hand.jacobians.iter().enumerate() {
        jac.view_mut((3 * i, 0), (3, n)).copy_from(j);
    }
    // K_c = (c₀ I + J K⁻¹ Jᵀ)⁻¹ by Woodbury, (I − J (c₀ K + JᵀJ)⁻¹ Jᵀ) / c₀: an n × n inverse
    // (the DOFs) instead of a 3k × 3k one (the contacts; a finger on a fine scan makes a hundred).
    let c0 = p.options.contact_compliance;
    let kmat = DMatrix::from_diagonal(&DVector::from_iterator(n, p.hand.stiffness.iter().copied()));
    let inner = (kmat * c0 + jac.transpose() * &jac).try_inverse()?;
    let kc = (DMatrix::identity(3 * k, 3 * k) - &jac * inner * jac.transpose()) / c0;
    let g = grasp_map(p.contacts, &p.center_of_mass);
    let m = &g * &kc * g.transpose();
    let minv = m.try_inverse()?;
    // Δf = −K_c Gᵀ (G K_c Gᵀ)⁻¹ d, then into each contact's basis.
    let world = -(&kc * g.transpose() * &minv);
    // The forces the servos make: with contact springs k₀ = 1/c₀ in series, a torque T beyond
    // g(θ) gives f = (I − R G)·k₀ J (K + k₀ JᵀJ)⁻¹ T with R = K_c Gᵀ (G K_c Gᵀ)⁻¹, and the weight
    // w alone f = −R w (so G f = −w for any T).
    let free: Vec<usize> = (0..n).filter(|&d| jac.column(d).norm() > 0.0).collect();
    let k0 = 1.0 / p.options.contact_compliance;
    let jf = DMatrix::from_fn(3 * k, free.len(), |r, c| jac[(r, free[c])]);
    let kf = DMatrix::from_diagonal(&DVector::from_iterator(
        free.len(),
        free.iter().map(|&d| p.hand.stiffness[d]),
    ));
    let m_inv = (kf + jf.transpose() * &jf * k0).try_inverse()?;
    let push = &jf * &m_inv * k0;
    let through = DMatrix::identity(3 * k, 3 * k) + &world * &g;
    let torque_world = through * &push;
    let w6 = Vector6::new(p.weight.x, p.weight.y, p.weight.z, 0.0, 0.0, 0.0);
    let rest_world = &world * w6;
    // δx = (G K_c Gᵀ)⁻¹ (w + G·push·T); δθ = M⁻¹ (T + k₀ Jᵀ Gᵀ δx).
    let w6d = DVector::from_column_slice(w6.as_slice());
    let shift = (&minv * &g * &push, &minv * &w6d);
    let follow = &m_inv * jf.transpose() * g.transpose() * k0;
    let deflect = (&m_inv + &follow * &shift.0, &follow * &shift.1);
    let mut local = DMatrix::zeros(3 * k, 6);
    let mut torque = DMatrix::zeros(3 * k, free.len());
    let mut rest = DVector::zeros(3 * k);
    for (i, b) in basis.iter().enumerate() {
        let bt = b.transpose();
        local.rows_mut(3 * i, 3).copy_from(&(bt * world.rows(3 * i, 3)));
        torque.rows_mut(3 * i, 3).copy_from(&(bt * torque_world.rows(3 * i, 3)));
        rest.rows_mut(3 * i, 3).copy_from(&(bt * rest_world.rows(3 * i, 3)));
    }
    Some(Response { local, free, torque, rest, deflect, shift })
}

/// Directions sampled for the resisted disturbance and the balls' demands.
const DIRECTIONS: usize = 256;

/// `n` unit vectors spread over the sphere (Fibonacci lattice).
pub fn sphere_directions(n: usize) -> Vec<Vector3<f64>> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let a = golden * i as f64;
            Vector3::new(r * a.cos(), r * a.sin(), z)
        })
        .collect()
}

/// Joint torques over the local force variables: row k of the n × 3k matrix.
fn torque_map(p: &GripProblem, basis: &[Matrix3<f64>]) -> DMatrix<f64> {
    let n = p.hand.stiffness.len();
    let mut a = DMatrix::zeros(n, 3 * p.contacts.len());
    for (i, (j, b)) in p.hand.jacobians.iter().zip(basis).enumerate() {
        let block = j.transpose() * b; // n × 3
        a.view_mut((0, 3 * i), (n, 3)).copy_from(&block);
    }
    a
}

/// Solves a grip problem.
pub fn grip(p: &GripProblem) -> Result<Grip, GripError> {
    let basis = bases(p.contacts);
    let resp = response(p, &basis).ok_or(GripError::Unbalanced)?;
    let tmap = torque_map(p, &basis);
    // The narrowed cones with the squeeze capped; where the cap cannot be met even with no
    // disturbance (contacts whose slant needs more squeeze than the weight suggests), uncapped;
    // then the plain cones, capped where that can be met. An uncapped program infeasible means
    // every capped one is too.
    let margin = p.options.cone_margin;
    let ok = |y: DVector<f64>| finish(p, &basis, &resp, &tmap, &y);
    if let Ok(y) = solve(p, &resp, &tmap, margin, true) {
        return Ok(ok(y));
    }
    let mut last = match solve(p, &resp, &tmap, margin, false) {
        Ok(y) => return Ok(ok(y)),
        Err(e) => e,
    };
    if margin > 0.0 {
        match solve(p, &resp, &tmap, 0.0, false) {
            Ok(y) => return Ok(ok(solve(p, &resp, &tmap, 0.0, true).unwrap_or(y))),
            Err(e) => last = e,
        }
    }
    Err(last)
}

mod resisted;
mod solve;

use resisted::finish;
pub use resisted::{MAX_DEFLECTION, MAX_SHIFT, MAX_TURN};
use solve::solve;

#[cfg(test)]
#[path = "grip_tests.rs"]
mod tests;
