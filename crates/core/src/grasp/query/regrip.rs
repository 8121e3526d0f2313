//! The grip of a stored grasp under the gravity of the pose the robot finds the object in:
//! the stored `forces`, `torques` and `theta_ref` hold for the gravity the plan used (along the
//! object's −z); in any other pose the servo torques that hold the weight and resist the
//! disturbance differ.
//!
//! In: the hand, the stored grasp, gravity (object frame), mass, centre of mass, friction.
//! Out: the [`Grip`] ([`crate::grasp::analysis::grip`], default settings for the weight:
//! disturbance m·g, cone margin 0.2) and θ_ref = θ + K⁻¹τ, or why none exists; or the grip the
//! planner stored for a resting plane ([`stored`]) when its inputs are the query's.

use crate::grasp::analysis::grip::{Grip, GripError};
use crate::grasp::hand::Hand;
use crate::grasp::planner::plane_grips::regrip_at;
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
    let contacts = g
        .contacts
        .iter()
        .map(|c| {
            let link = hand.link_index(&c.link).ok_or(GripError::Unbalanced)?;
            Ok((link, c.point, Unit::try_new(c.normal, 1e-12).ok_or(GripError::Unbalanced)?))
        })
        .collect::<Result<Vec<_>, GripError>>()?;
    let (grip, theta_ref) =
        regrip_at(hand, &g.palm_pose, &g.dofs, &contacts, gravity, mass, center_of_mass, friction)?;
    Ok(Regrip { grip, theta_ref })
}

/// The grip stored at plan time for the object resting on `plane`, when it was solved for the
/// same inputs (gravity in the object frame, mass, friction, centre of mass).
pub fn stored(
    g: &StoredGrasp,
    plane: usize,
    gravity: &Vector3<f64>,
    mass: f64,
    center_of_mass: &Point3<f64>,
    friction: f64,
) -> Option<Regrip> {
    let p = g
        .plane_grips
        .iter()
        .find(|p| p.plane == plane && p.solved_for(gravity, mass, friction, center_of_mass))?;
    Some(Regrip { grip: p.grip(), theta_ref: p.theta_ref.clone() })
}
