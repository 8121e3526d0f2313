//! Each kept grasp's grip solved at plan time for every stable plane it is feasible on, so the
//! robot's query for an object resting on one of them reads it instead of solving a conic
//! program per answer (`query --pose stable:K`).
//!
//! In: the kept grasps (contacts, DOFs, palm pose), the effective stable planes, the plan's
//! gravity magnitude, mass, centre of mass and friction per hand. Out: [`PlaneGrip`]s on each
//! grasp, with the inputs they were solved for; the query uses one only when its own inputs are
//! the same ([`PlaneGrip::solved_for`]), else it solves again. The grip is the query's
//! (`analysis::grip` with the weight as the disturbance and cone margin 0.2,
//! [`regrip_at`]), so a stored one is exactly what the query would compute.

use super::PlannedGrasp;
use super::grip::grip_hand_at;
use crate::grasp::analysis::Contact;
use crate::grasp::analysis::grip::{Grip, GripError, GripOptions, GripProblem, grip};
use crate::grasp::analysis::torques::impedance_reference;
use crate::grasp::hand::Hand;
use crate::semantics::stable::StablePlane;
use nalgebra::{Isometry3, Point3, Unit, Vector3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// A grasp's grip with the object resting on one stable plane (gravity along its outward normal;
/// on the resting pose the grasp was planned for, that pose's gravity, [`PlannedGrasp::gravity`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlaneGrip {
    /// The stable plane (index into the object's effective list).
    pub plane: usize,
    /// Gravity in the object frame it was solved for (m/s²).
    pub gravity: [f64; 3],
    /// Mass (kg).
    pub mass: f64,
    /// Friction coefficient.
    pub friction: f64,
    /// Centre of mass (object frame).
    pub center_of_mass: [f64; 3],
    /// Commanded contact forces (object frame, N).
    pub forces: Vec<[f64; 3]>,
    /// Joint torques per DOF.
    pub torques: Vec<f64>,
    /// Fraction of the disturbance set planned for.
    pub planned: f64,
    /// Disturbance force resisted in every direction (N).
    pub resisted_force: f64,
    /// Disturbance torque resisted in every direction (N·m).
    pub resisted_torque: f64,
    /// θ_ref = θ + K⁻¹τ.
    pub theta_ref: Vec<f64>,
}

impl PlaneGrip {
    /// Whether it was solved for these inputs: gravity within 1e-9 of its magnitude (a resting
    /// pose's rotation turns world gravity onto the plane's normal up to rounding), the rest
    /// bit for bit.
    pub fn solved_for(&self, gravity: &Vector3<f64>, mass: f64, friction: f64, com: &Point3<f64>) -> bool {
        (Vector3::from(self.gravity) - gravity).norm() <= 1e-9 * gravity.norm().max(1.0)
            && self.mass == mass
            && self.friction == friction
            && self.center_of_mass == <[f64; 3]>::from(*com)
    }

    /// As the grip it stores.
    pub fn grip(&self) -> Grip {
        Grip {
            forces: self.forces.clone(),
            torques: self.torques.clone(),
            planned: self.planned,
            resisted_force: self.resisted_force,
            resisted_torque: self.resisted_torque,
        }
    }
}

/// A contact as the grip needs it: its link, point and normal into the object (object frame).
pub type GripContact = (usize, Point3<f64>, Unit<Vector3<f64>>);

/// The grip of the hand at `palm_pose` with `dofs` on `contacts` (link, point, normal into the
/// object; object frame) under `gravity` (object frame): the weight m·g as the disturbance,
/// cone margin 0.2; with θ_ref.
#[expect(clippy::too_many_arguments, reason = "the grip's inputs, each a plain value")]
pub fn regrip_at(
    hand: &Hand,
    palm_pose: &Isometry3<f64>,
    dofs: &[f64],
    contacts: &[GripContact],
    gravity: &Vector3<f64>,
    mass: f64,
    center_of_mass: Point3<f64>,
    friction: f64,
) -> Result<(Grip, Vec<f64>), GripError> {
    let links: Vec<(usize, Point3<f64>)> = contacts.iter().map(|(l, p, _)| (*l, *p)).collect();
    let cs: Vec<Contact> = contacts.iter().map(|(_, p, n)| Contact { point: *p, normal: *n }).collect();
    let gh = grip_hand_at(hand, palm_pose, dofs, &links, gravity);
    let weight = gravity * mass;
    let g = grip(&GripProblem {
        contacts: &cs,
        center_of_mass,
        friction,
        weight,
        hand: &gh,
        options: GripOptions::for_weight(weight.norm()),
    })?;
    let theta_ref = impedance_reference(hand, dofs, &g.torques);
    Ok((g, theta_ref))
}

/// Fills every grasp's `plane_grips` (in parallel): one per feasible plane whose grip exists.
pub fn add_plane_grips(
    grasps: &mut [PlannedGrasp],
    hands: &[&Hand],
    planes: &[StablePlane],
    gravity: f64,
    mass: f64,
    center_of_mass: Point3<f64>,
    friction: &[f64],
) {
    grasps.par_iter_mut().for_each(|g| {
        let Some(&hand) = hands.get(g.hand) else { return };
        let mu = friction.get(g.hand).copied().unwrap_or(0.5);
        let contacts: Vec<GripContact> = g
            .contacts
            .iter()
            .filter_map(|c| Some((c.link, c.point, Unit::try_new(c.normal, 1e-12)?)))
            .collect();
        g.plane_grips = g
            .stable_planes
            .iter()
            .filter_map(|&k| {
                // The resting pose it was planned for: under that pose's gravity (a rolling
                // family's member is turned from the plane's own normal).
                let w = match g.rest {
                    Some((r, _)) if r == k => g.gravity,
                    _ => planes.get(k)?.normal.try_normalize(1e-12)? * gravity,
                };
                let (grip, theta_ref) =
                    regrip_at(hand, &g.palm_pose, &g.dofs, &contacts, &w, mass, center_of_mass, mu).ok()?;
                Some(PlaneGrip {
                    plane: k,
                    gravity: w.into(),
                    mass,
                    friction: mu,
                    center_of_mass: center_of_mass.into(),
                    forces: grip.forces,
                    torques: grip.torques,
                    planned: grip.planned,
                    resisted_force: grip.resisted_force,
                    resisted_torque: grip.resisted_torque,
                    theta_ref,
                })
            })
            .collect();
    });
}
