//! The static world a grasp is simulated in: the object and its obstacles.
//!
//! In: an [`ObjectShape`], half-spaces (a table under a stable plane, a middle plane) and
//! semantic primitives placed in the object frame. Out: [`Scene`]: parry shapes with their
//! poses and bounding spheres, ready for distance queries, and which of them is the table the
//! object rests on ([`Table`]).

use super::SimError;
use super::convert;
use super::object::{ObjectShape, Sphere};
use crate::semantics::primitive::PrimitiveShape;
use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use parry3d_f64::math::Pose;
use parry3d_f64::shape::SharedShape;
use std::f64::consts::FRAC_PI_2;
use std::sync::Arc;

/// A static obstacle.
#[derive(Clone)]
pub struct Obstacle {
    /// Its name (reported with obstacle contacts).
    pub name: String,
    /// The parry shape.
    pub shape: SharedShape,
    /// Its pose in the object frame (parry form).
    pub pose: Pose,
    /// Bounding sphere; `None` for unbounded half-spaces.
    pub sphere: Option<Sphere>,
}

impl std::fmt::Debug for Obstacle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Obstacle").field("name", &self.name).field("sphere", &self.sphere).finish()
    }
}

impl Obstacle {
    /// Everything beyond the plane through `point` in the direction `normal` is solid (a table
    /// under a stable plane, whose normal points from the object to the table).
    pub fn half_space(name: &str, point: Point3<f64>, normal: Vector3<f64>) -> Result<Obstacle, SimError> {
        let n = normal
            .try_normalize(1e-12)
            .filter(|n| n.iter().all(|v| v.is_finite()) && point.coords.iter().all(|v| v.is_finite()))
            .ok_or_else(|| {
                SimError::Input(format!("obstacle {name:?}: the plane needs a finite point and normal"))
            })?;
        // parry's half-space is solid where x·normal ≤ 0: its normal points to the free side.
        let shape = SharedShape::halfspace(convert::vec(&-n));
        let pose = Pose::from_translation(convert::point(&point));
        Ok(Obstacle { name: name.to_string(), shape, pose, sphere: None })
    }

    /// A semantic primitive at `pose` (object frame); axes along local z as in the conventions.
    pub fn primitive(
        name: &str,
        shape: &PrimitiveShape,
        pose: &Isometry3<f64>,
    ) -> Result<Obstacle, SimError> {
        shape.validate().map_err(|e| SimError::Input(format!("obstacle {name:?}: {e}")))?;
        let z_to_y = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2);
        let (s, local) = match *shape {
            PrimitiveShape::Box { half_extents: h } => {
                (SharedShape::cuboid(h[0], h[1], h[2]), Isometry3::identity())
            }
            PrimitiveShape::Sphere { radius } => (SharedShape::ball(radius), Isometry3::identity()),
            PrimitiveShape::Cylinder { radius, half_height } => (
                SharedShape::cylinder(half_height, radius),
                Isometry3::from_parts(Default::default(), z_to_y),
            ),
            PrimitiveShape::Cone { radius, half_height } => {
                (SharedShape::cone(half_height, radius), Isometry3::from_parts(Default::default(), z_to_y))
            }
            PrimitiveShape::Capsule { radius, half_height } => {
                (SharedShape::capsule_z(half_height, radius), Isometry3::identity())
            }
        };
        if pose.translation.vector.iter().chain(pose.rotation.coords.iter()).any(|v| !v.is_finite()) {
            return Err(SimError::Input(format!("obstacle {name:?}: its pose is not finite")));
        }
        let pose = convert::pose(&(pose * local));
        let bs = s.compute_bounding_sphere(&pose);
        let sphere = Sphere { center: convert::to_point(bs.center), radius: bs.radius };
        Ok(Obstacle { name: name.to_string(), shape: s, pose, sphere: Some(sphere) })
    }
}

/// The table the object rests on, where the hand lifts off it while closing
/// (`docs/conventions.md`, "Closing").
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Table {
    /// Its index among the scene's obstacles.
    pub obstacle: usize,
    /// Up: the unit direction from the table to the object (its outward normal negated).
    pub up: Vector3<f64>,
}

/// The object and the obstacles around it.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The object's collision geometry (shared by the scenes a planner builds around it).
    pub object: Arc<ObjectShape>,
    /// Static obstacles.
    pub obstacles: Vec<Obstacle>,
    /// The table the object rests on, one of the obstacles: a finger that reaches it while
    /// closing lifts the hand off it. `None`: no obstacle lifts the hand.
    pub table: Option<Table>,
}

impl Scene {
    /// A scene with the object alone.
    pub fn new(object: impl Into<Arc<ObjectShape>>) -> Scene {
        Scene { object: object.into(), obstacles: Vec::new(), table: None }
    }

    /// Adds the table the object rests on: the half-space beyond the plane through `point` with
    /// outward normal `normal` (object → table), which the hand lifts off while closing.
    pub fn with_table(
        mut self,
        name: &str,
        point: Point3<f64>,
        normal: Vector3<f64>,
    ) -> Result<Scene, SimError> {
        let o = Obstacle::half_space(name, point, normal)?;
        let up = -normal.normalize();
        self.table = Some(Table { obstacle: self.obstacles.len(), up });
        self.obstacles.push(o);
        Ok(self)
    }

    /// Adds an obstacle.
    pub fn with(mut self, obstacle: Obstacle) -> Scene {
        self.obstacles.push(obstacle);
        self
    }
}
