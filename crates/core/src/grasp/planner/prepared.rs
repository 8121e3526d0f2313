//! What the planner needs of an object and a hand, computed once and shared by every run.
//!
//! In: an [`ObjectModel`] (and decomposition settings), or a [`Hand`]. Out: a [`PlanObject`]
//! (collision geometry, superquadric decomposition, mass properties, stable and middle planes)
//! and a [`PlanHand`] (the hand and its convex collision body), both cheap to share (`Arc`).

use super::rests::{Rest, rests};
use crate::grasp::hand::Hand;
use crate::grasp::sim::{HandBody, ObjectShape, SimError};
use crate::grasp::superquadric::{DecomposeOptions, Decomposition, FitError, decompose_mesh};
use crate::semantics::ObjectModel;
use crate::semantics::obb::Plane;
use crate::semantics::stable::StablePlane;
use nalgebra::Point3;
use std::sync::Arc;

/// Why an object cannot be planned on.
#[derive(Debug, thiserror::Error)]
pub enum PrepareError {
    /// The collision geometry cannot be built.
    #[error("collision geometry: {0}")]
    Shape(#[from] SimError),
    /// The superquadric decomposition failed.
    #[error("superquadric decomposition: {0}")]
    Superquadrics(#[from] FitError),
}

/// The object as the planner sees it.
#[derive(Debug, Clone)]
pub struct PlanObject {
    /// Its name (for reports).
    pub name: String,
    /// Collision geometry.
    pub shape: Arc<ObjectShape>,
    /// Superquadric decomposition (approaches start on its parts).
    pub decomposition: Decomposition,
    /// Centre of mass (object frame).
    pub center_of_mass: Point3<f64>,
    /// Torque radius ρ (m).
    pub torque_radius: f64,
    /// Mass (kg).
    pub mass: f64,
    /// The object's material, if the model names one.
    pub material: Option<String>,
    /// Stable planes, most probable first.
    pub stable_planes: Vec<StablePlane>,
    /// Middle planes (bounding-box axes, longest first).
    pub middle_planes: [Plane; 3],
    /// The resting poses planned for with stable planes (every plane, rolling families'
    /// members every 30°), from [`super::rests::rests`].
    pub rests: Vec<Rest>,
}

impl PlanObject {
    /// Prepares a loaded object.
    pub fn new(name: &str, model: &ObjectModel, opts: &DecomposeOptions) -> Result<PlanObject, PrepareError> {
        let shape = Arc::new(ObjectShape::new(&model.mesh)?);
        let decomposition = decompose_mesh(&model.mesh, opts)?;
        let p = &model.properties;
        Ok(PlanObject {
            name: name.to_string(),
            decomposition,
            center_of_mass: p.center_of_mass,
            torque_radius: p.torque_radius,
            mass: p.mass,
            material: model.material.clone(),
            stable_planes: p.stable_planes.clone(),
            middle_planes: p.middle_planes.clone(),
            rests: rests(&shape, p.center_of_mass, &p.stable_planes),
            shape,
        })
    }

    /// The same object resting on `planes` instead (the computed planes with the teacher's
    /// edits and additions, [`crate::semantics::manual_plane::effective`]): its rests are
    /// recomputed, so every plane gets its own runs and feasibility.
    pub fn with_stable_planes(mut self, planes: Vec<StablePlane>) -> PlanObject {
        self.rests = rests(&self.shape, self.center_of_mass, &planes);
        self.stable_planes = planes;
        self
    }
}

/// A hand ready to plan with.
#[derive(Debug, Clone)]
pub struct PlanHand {
    /// The hand.
    pub hand: Arc<Hand>,
    /// Its convex collision body.
    pub body: Arc<HandBody>,
}

impl PlanHand {
    /// Builds the collision body.
    pub fn new(hand: Hand) -> Result<PlanHand, SimError> {
        let body = HandBody::new(&hand)?;
        Ok(PlanHand { hand: Arc::new(hand), body: Arc::new(body) })
    }
}
