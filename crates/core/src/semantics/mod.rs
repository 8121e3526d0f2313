//! The object model: meshes read from files, their clean-up, and their physical properties.
//!
//! In: a mesh file (OBJ+MTL+texture, PLY, STL, Inventor `.iv`, GraspIt! object XML) or the
//! embedded default object. Out: an [`ObjectModel`] in SI metres holding the cleaned mesh,
//! per-corner UVs and normals, the decoded texture, what the clean-up changed, and the
//! [`PhysicalProperties`]: mass properties, convex hull, stable planes, bounding box and
//! middle planes. Conventions: `docs/conventions.md`.

pub mod annotation;
pub mod cleanup;
pub mod default_object;
pub mod error;
mod families;
pub mod hull;
pub mod io;
pub mod json;
pub mod manual_plane;
pub mod mass;
pub mod material;
pub mod mesh;
pub mod obb;
pub mod object;
pub mod polygon;
pub mod primitive;
pub mod properties;
mod quickhull;
pub mod shapes;
pub mod stable;
mod stable_plane;
pub mod topology;
pub mod units;

pub use error::MeshError;
pub use mesh::{Material, Mesh};
pub use object::{LoadOptions, ObjectModel};
pub use properties::{PhysicalProperties, PropertyOptions};
pub use units::{UnitSource, Units};
