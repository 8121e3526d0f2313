//! The grip of a stored grasp under the gravity of the pose the robot finds the object in:
//! the stored `forces`, `torques` and `theta_ref` hold for the gravity the plan used (along the
//! object's −z); in any other pose the servo torques that hold the weight and resist the
//! disturbance differ.
//!
//! In: the hand, the stored grasp, gravity (object frame), mass, centre of mass, friction.
//! Out: the [`Grip`] ([`crate::grasp::analysis::grip`], default settings for the weight:
//! disturbance m·g, cone margin 0.2) and θ_ref = θ + K⁻¹τ, or why none exists.

use crate::grasp::analysis::Contact;
use crate::grasp::analysis::grip::{Grip, GripError, GripOptions, GripProblem, grip};
use crate::grasp::analysis::torques::impedance_reference;
use crate::grasp::hand::Hand;
use crate::grasp::planner::grip::grip_hand_at;
use crate::grasp::stored::StoredGrasp;
use nalgebra::{Point3, Unit, Vector3};

/// A grip and its impedance reference.
#[derive(Debug, Clone)]
pub struct Regrip {
    /// The grip (forces in the object frame).
    pub grip: Grip,
    /// θ_ref = θ + K⁻¹τ.
    pub theta_ref: Vec<f64>,
}

/// The grip of `g` under `gravity` (object frame, m/s²).
pub fn regrip(
    hand: &Hand,
    g: &StoredGrasp,
    gravity: &Vector3<f64>,
    mass: f64,
    center_of_mass: Point3<f64>,
    friction: f64,
) -> Result<Regrip, GripError> {
    let mut links = Vec::with_capacity(g.contacts.len());
    let mut contacts = Vec::with_capacity(g.contacts.len());
    for c in &g.contacts {
        let link = hand.link_index(&c.link).ok_or(GripError::Unbalanced)?;
        let normal = Unit::try_new(c.normal, 1e-12).ok_or(GripError::Unbalanced)?;
        links.push((link, c.point));
        contacts.push(Contact { point: c.point, normal });
    }
    let gh = grip_hand_at(hand, &g.palm_pose, &g.dofs, &links, gravity);
    let weight = gravity * mass;
    let grip = grip(&GripProblem {
        contacts: &contacts,
        center_of_mass,
        friction,
        weight,
        hand: &gh,
        options: GripOptions::for_weight(weight.norm()),
    })?;
    let theta_ref = impedance_reference(hand, &g.dofs, &grip.torques);
    Ok(Regrip { grip, theta_ref })
}
