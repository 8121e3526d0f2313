//! What the stable-plane model produces and shares: [`StablePlane`] (a facet plane or a rolling
//! family, [`PlaneKind`]), its thresholds ([`StableOptions`]), and the per-facet geometry that
//! the toppling step ([`super::stable`]) hands to the family step (`families`).

use nalgebra::{Point3, Vector3};
use serde::Serialize;

/// A facet plane or a rolling family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum PlaneKind {
    /// One planar facet.
    Facet,
    /// A family of facets on a curved surface.
    Rolling,
}

/// A stable plane (or rolling family) of an object.
#[derive(Debug, Clone, PartialEq)]
pub struct StablePlane {
    /// Facet or rolling family.
    pub kind: PlaneKind,
    /// Unit outward normal (object → table); for a family, its most probable member's.
    pub normal: Vector3<f64>,
    /// The centre of mass projected onto the plane.
    pub point: Point3<f64>,
    /// Quasi-static resting probability (for a family, the members' total).
    pub probability: f64,
    /// Distance from `point` to the facet's border (inside: positive).
    pub margin: f64,
    /// Rolling axis of a family whose normals lie on a circle.
    pub axis: Option<Vector3<f64>>,
    /// Member facets (1 for a facet).
    pub members: usize,
    /// The first hull triangle of the (representative) facet, the sort's tie-breaker.
    pub first_triangle: u32,
}

/// Thresholds of the stable-plane model.
#[derive(Debug, Clone, Copy)]
pub struct StableOptions {
    /// Hull triangles within this angle of a facet's seed merge into it (rad).
    pub merge_angle: f64,
    /// Neighbouring stable facets within this angle form a family (rad).
    pub family_angle: f64,
    /// A family whose normals' RMS distance from a plane is below this is a circle (rolling
    /// about the plane's normal).
    pub circle_tolerance: f64,
}

impl Default for StableOptions {
    fn default() -> Self {
        StableOptions {
            merge_angle: 2f64.to_radians(),
            family_angle: 10f64.to_radians(),
            circle_tolerance: 0.05,
        }
    }
}

/// Per-facet geometry the toppling and family steps share.
pub(crate) struct FacetGeom {
    pub(crate) normal: Vector3<f64>,
    pub(crate) point: Point3<f64>,
    pub(crate) margin: f64,
    pub(crate) next: Option<usize>,
    pub(crate) solid: f64,
}
