//! The hand model: links, joints in tree order, actuated DOFs and the planner's extras.
//!
//! Every joint's value is a linear function of the actuated DOFs ([`Coupling`]); URDF `<mimic>`
//! joints, sidecar couplings and GraspIt! expressions such as `d2*1.047619+90` all become one.

use crate::semantics::Mesh;
use nalgebra::{Isometry3, Unit, Vector3};
use serde::Serialize;
use std::path::PathBuf;
use std::sync::Arc;

/// Which hand.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// A left hand.
    Left,
    /// A right hand.
    Right,
    /// Symmetric grippers.
    None,
}

impl Side {
    /// `left`, `right` or `none`.
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
            Side::None => "none",
        }
    }

    /// The side a name spells (`left`, `right`, `none`), if any.
    pub fn from_name(name: &str) -> Option<Side> {
        [Side::Left, Side::Right, Side::None].into_iter().find(|s| s.name() == name)
    }
}

impl std::str::FromStr for Side {
    type Err = String;
    fn from_str(s: &str) -> Result<Side, String> {
        Side::from_name(s).ok_or_else(|| format!("{s:?} is not a side (left, right or none)"))
    }
}

/// A joint's kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    /// Rotation about `axis`, limited.
    Revolute,
    /// Rotation about `axis`, unlimited.
    Continuous,
    /// Translation along `axis`.
    Prismatic,
    /// No motion.
    Fixed,
}

/// A joint value as a linear function of the actuated DOFs: `Σ multiplier · dof + offset`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Coupling {
    /// `(dof index, multiplier)` pairs.
    pub terms: Vec<(usize, f64)>,
    /// Constant offset (rad or m).
    pub offset: f64,
}

impl Coupling {
    /// The joint value for DOF values `q`.
    pub fn value(&self, q: &[f64]) -> f64 {
        self.terms.iter().fold(self.offset, |acc, &(k, m)| acc + m * q[k])
    }
}

/// A joint between two links.
#[derive(Debug, Clone)]
pub struct Joint {
    /// Its name.
    pub name: String,
    /// Kind of motion.
    pub kind: JointKind,
    /// Parent link index.
    pub parent: usize,
    /// Child link index.
    pub child: usize,
    /// Child joint frame in the parent link frame at zero motion.
    pub origin: Isometry3<f64>,
    /// Motion axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// Lower limit (rad or m).
    pub lower: f64,
    /// Upper limit (rad or m).
    pub upper: f64,
    /// How the actuated DOFs set it (empty for fixed joints).
    pub coupling: Coupling,
}

impl Joint {
    /// Whether a DOF moves it (movable, and coupled to at least one DOF; a held joint is not).
    pub fn moves(&self) -> bool {
        self.kind != JointKind::Fixed && !self.coupling.terms.is_empty()
    }
}

/// A primitive or mesh shape in a link frame.
#[derive(Debug, Clone)]
pub enum Shape {
    /// A box with half extents.
    Box {
        /// Half extents (m).
        half_extents: Vector3<f64>,
    },
    /// A cylinder along local z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Half its length (m).
        half_height: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A capsule along local z: half the inner segment's length.
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Half the inner segment's length (m).
        half_height: f64,
    },
    /// A triangle mesh in metres, scaled, wound outward (mirroring scales flip the winding back).
    Mesh {
        /// The mesh file.
        file: PathBuf,
        /// The URDF `scale`.
        scale: Vector3<f64>,
        /// The loaded mesh (shared between visual and collision when the same file).
        mesh: Arc<Mesh>,
    },
}

/// A shape placed in a link frame.
#[derive(Debug, Clone)]
pub struct Geometry {
    /// Pose in the link frame.
    pub origin: Isometry3<f64>,
    /// The shape.
    pub shape: Shape,
}

/// A rigid link.
#[derive(Debug, Clone)]
pub struct Link {
    /// Its name.
    pub name: String,
    /// The joint whose child it is (`None` for the root).
    pub parent_joint: Option<usize>,
    /// What is drawn.
    pub visuals: Vec<Geometry>,
    /// What collides.
    pub collisions: Vec<Geometry>,
    /// Convex hull vertices of each collision geometry, in the link frame.
    pub convex: Vec<Vec<nalgebra::Point3<f64>>>,
    /// Mass (kg) from the description's inertial data (0 when it gives none).
    pub mass: f64,
    /// Centre of mass in the link frame.
    pub center_of_mass: nalgebra::Point3<f64>,
}

/// An actuated degree of freedom.
#[derive(Debug, Clone, Serialize)]
pub struct Dof {
    /// Its name (the joint it drives directly, or the sidecar's name).
    pub name: String,
    /// Lower limit.
    pub lower: f64,
    /// Upper limit.
    pub upper: f64,
    /// Closing velocity (sign: the closing direction), per second.
    pub closing_velocity: f64,
    /// Joint stiffness K for impedance control (N·m/rad or N/m).
    pub stiffness: f64,
    /// The description's effort limit (N·m or N), where it gives one.
    pub effort: Option<f64>,
}

/// A finger: a chain of links and its tip point.
#[derive(Debug, Clone, Serialize)]
pub struct Finger {
    /// Its name.
    pub name: String,
    /// Its links, base to tip (indices).
    pub links: Vec<usize>,
    /// The tip link.
    pub tip_link: usize,
    /// The tip point in the tip link's frame.
    pub tip: [f64; 3],
}

/// A named DOF vector.
#[derive(Debug, Clone, Serialize)]
pub struct Preshape {
    /// Its name (`power`, `precision`, ...).
    pub name: String,
    /// DOF values.
    pub dofs: Vec<f64>,
}

/// A robot hand.
#[derive(Debug, Clone)]
pub struct Hand {
    /// Its name.
    pub name: String,
    /// Left or right.
    pub side: Side,
    /// The description file it came from.
    pub source: PathBuf,
    /// The sidecar that named that description, if it was loaded through one.
    pub sidecar: Option<PathBuf>,
    /// Links; `links[root]` is the root.
    pub links: Vec<Link>,
    /// Joints, ordered so that a joint's parent link is placed before it.
    pub joints: Vec<Joint>,
    /// The root link.
    pub root: usize,
    /// Actuated DOFs.
    pub dofs: Vec<Dof>,
    /// Finger chains.
    pub fingers: Vec<Finger>,
    /// The palm frame, in the root link frame.
    pub palm: Isometry3<f64>,
    /// The link the palm frame is attached to.
    pub palm_link: usize,
    /// Approach direction in the palm frame (unit).
    pub approach: Vector3<f64>,
    /// Palm centre in the palm frame.
    pub palm_center: [f64; 3],
    /// Named preshapes.
    pub preshapes: Vec<Preshape>,
    /// The finger surface material (friction table key).
    pub material: String,
    /// Loaded without a sidecar: how each planning value was derived from the kinematics
    /// ([`super::derive`]); empty otherwise.
    pub derived: Vec<String>,
}

impl Hand {
    /// Index of the link called `name`.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l.name == name)
    }
    /// Index of the joint called `name`.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }
    /// Index of the DOF called `name`.
    pub fn dof_index(&self, name: &str) -> Option<usize> {
        self.dofs.iter().position(|d| d.name == name)
    }
    /// Movable (non-fixed) joints.
    pub fn movable_joints(&self) -> usize {
        self.joints.iter().filter(|j| j.kind != JointKind::Fixed).count()
    }
    /// The preshape called `name`.
    pub fn preshape(&self, name: &str) -> Option<&Preshape> {
        self.preshapes.iter().find(|p| p.name == name)
    }
    /// DOF values clamped into their limits.
    pub fn clamp(&self, q: &mut [f64]) {
        for (v, d) in q.iter_mut().zip(&self.dofs) {
            *v = v.clamp(d.lower, d.upper);
        }
    }
}
