//! semgrasp-export: planned grasps in the formats other tools read (`docs/formats.md`).
//!
//! In: an [`ExportObject`] (the object's file, mass properties and convex pieces) and
//! [`ExportGrasp`]s (a hand, the palm pose, start and final DOFs, θ_ref). Out: text or bytes —
//! a MuJoCo MJCF scene ([`mjcf`]), DexGraspNet's `.npy` and BODex's `.npz` grasp sets
//! ([`dataset`], written by [`npy`]), a GraspIt! world ([`graspit`]). Nothing here reads files
//! or knows the CLI.

pub mod dataset;
pub mod graspit;
pub mod mjcf;
pub mod npy;

use nalgebra::{Isometry3, Matrix3, Point3};
use semgrasp_core::grasp::hand::Hand;

/// A grasp set that cannot be written in the asked format.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The format cannot say it (the message names the hand, joint or value).
    #[error("{0}")]
    Unsupported(String),
    /// A bad value.
    #[error("{0}")]
    Input(String),
}

/// The object of an export.
#[derive(Debug, Clone)]
pub struct ExportObject<'a> {
    /// Its name.
    pub name: &'a str,
    /// Its file as the plan names it (`builtin:mug` for the embedded default).
    pub source: &'a str,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass (object frame, m).
    pub center_of_mass: Point3<f64>,
    /// Inertia about the centre of mass (object axes, kg·m²).
    pub inertia: Matrix3<f64>,
    /// Convex pieces (object frame, m), each a point set whose hull is the piece.
    pub pieces: &'a [Vec<Point3<f64>>],
}

/// One grasp of an export: a hand at its palm pose (object frame).
#[derive(Debug, Clone, Copy)]
pub struct ExportGrasp<'a> {
    /// The hand.
    pub hand: &'a Hand,
    /// The palm pose where the fingers touch.
    pub palm_pose: Isometry3<f64>,
    /// The palm pose the approach started from.
    pub start_pose: Isometry3<f64>,
    /// The DOFs at the start (the preshape).
    pub start_dofs: &'a [f64],
    /// The DOFs where the fingers touch.
    pub dofs: &'a [f64],
    /// The impedance references θ_ref = θ + K⁻¹τ.
    pub theta_ref: &'a [f64],
    /// Friction coefficient of the hand on the object.
    pub friction: f64,
}

impl ExportGrasp<'_> {
    /// The hand's root link pose in the object frame: `palm_pose · palm⁻¹`.
    pub fn root(&self) -> Isometry3<f64> {
        self.root_at(&self.palm_pose)
    }

    /// The root link pose for the palm at `palm_pose` (the grasp's or its start's).
    pub fn root_at(&self, palm_pose: &Isometry3<f64>) -> Isometry3<f64> {
        palm_pose * self.hand.palm.inverse()
    }

    /// Checks the vector lengths against the hand.
    pub fn check(&self) -> Result<(), ExportError> {
        let n = self.hand.dofs.len();
        for (what, v) in [("start_dofs", self.start_dofs), ("dofs", self.dofs), ("theta_ref", self.theta_ref)]
        {
            if v.len() != n {
                return Err(ExportError::Input(format!(
                    "{what} has {} values, but hand {} has {n} DOFs",
                    v.len(),
                    self.hand.name
                )));
            }
            if v.iter().any(|x| !x.is_finite()) {
                return Err(ExportError::Input(format!("{what} is not finite")));
            }
        }
        Ok(())
    }
}

/// The values of every movable joint of `hand` (joint order) for DOF values `q`.
pub fn joint_values(hand: &Hand, q: &[f64]) -> Vec<(String, f64)> {
    hand.joints
        .iter()
        .filter(|j| j.kind != semgrasp_core::grasp::hand::JointKind::Fixed)
        .map(|j| (j.name.clone(), j.coupling.value(q)))
        .collect()
}
