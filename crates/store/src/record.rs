//! What the database stores about an object, as plain serde records (bit-exact JSON floats).
//!
//! In: an [`ObjectModel`] (and optionally its superquadric decomposition). Out: the
//! [`Properties`] and the [`DecompositionRecord`] (split tree and parts) written as JSON
//! columns, and back.

use semgrasp_core::grasp::superquadric::Decomposition;
use semgrasp_core::semantics::ObjectModel;
use serde::{Deserialize, Serialize};

/// A stable plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlaneRecord {
    /// `facet` or `rolling`.
    pub kind: String,
    /// Outward normal (object → table).
    pub normal: [f64; 3],
    /// The centre of mass projected onto it.
    pub point: [f64; 3],
    /// Resting probability.
    pub probability: f64,
    /// Distance of `point` to the facet border (m).
    pub margin: f64,
    /// Rolling axis, if any.
    pub axis: Option<[f64; 3]>,
    /// Facets in the family.
    pub members: usize,
}

/// A middle plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MiddlePlaneRecord {
    /// Through the box centre.
    pub point: [f64; 3],
    /// Box axis.
    pub normal: [f64; 3],
}

/// The derived physical properties.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Properties {
    /// kg.
    pub mass: f64,
    /// `given`, `density`.
    pub mass_source: String,
    /// How the mass properties were computed.
    pub mass_method: String,
    /// m³ (null for open scans).
    pub volume: Option<f64>,
    /// The volume the mass properties used.
    pub mass_volume: f64,
    /// Convex hull volume.
    pub hull_volume: f64,
    /// Object frame.
    pub center_of_mass: [f64; 3],
    /// About the centre of mass, kg·m², row-major.
    pub inertia: [[f64; 3]; 3],
    /// Largest distance from the centre of mass to a vertex (m).
    pub torque_radius: f64,
    /// Hull vertices.
    pub hull_vertices: Vec<[f64; 3]>,
    /// Hull triangles.
    pub hull_triangles: Vec<[u32; 3]>,
    /// Stable planes, most probable first.
    pub stable_planes: Vec<PlaneRecord>,
    /// Oriented bounding box centre.
    pub obb_center: [f64; 3],
    /// Its axes, longest first.
    pub obb_axes: [[f64; 3]; 3],
    /// Its half extents.
    pub obb_half_extents: [f64; 3],
    /// The three middle planes.
    pub middle_planes: Vec<MiddlePlaneRecord>,
}

/// One superquadric part.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SuperquadricRecord {
    /// Half sizes (m).
    pub size: [f64; 3],
    /// ε₁, ε₂.
    pub eps: [f64; 2],
    /// Pose, 4×4 row-major.
    pub pose: [[f64; 4]; 4],
    /// Mean radial distance of its points (m).
    pub error: f64,
    /// Points it covers.
    pub points: usize,
    /// Tree nodes it is made of.
    pub nodes: Vec<usize>,
}

fn v(p: &nalgebra::Vector3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}

/// The properties of a model.
pub fn properties(m: &ObjectModel) -> Properties {
    let p = &m.properties;
    Properties {
        mass: p.mass,
        mass_source: serde_json::to_value(p.mass_source)
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_default(),
        mass_method: p.mass_method.clone(),
        volume: p.volume,
        mass_volume: p.mass_volume,
        hull_volume: p.hull_volume,
        center_of_mass: v(&p.center_of_mass.coords),
        inertia: [0, 1, 2].map(|r| [p.inertia[(r, 0)], p.inertia[(r, 1)], p.inertia[(r, 2)]]),
        torque_radius: p.torque_radius,
        hull_vertices: p.hull.vertices.iter().map(|q| v(&q.coords)).collect(),
        hull_triangles: p.hull.triangles.clone(),
        stable_planes: p
            .stable_planes
            .iter()
            .map(|s| PlaneRecord {
                kind: serde_json::to_value(s.kind)
                    .ok()
                    .and_then(|v| v.as_str().map(String::from))
                    .unwrap_or_default(),
                normal: v(&s.normal),
                point: v(&s.point.coords),
                probability: s.probability,
                margin: s.margin,
                axis: s.axis.map(|a| v(&a)),
                members: s.members,
            })
            .collect(),
        obb_center: v(&p.obb.center.coords),
        obb_axes: p.obb.axes.map(|a| v(&a)),
        obb_half_extents: p.obb.half_extents,
        middle_planes: p
            .middle_planes
            .iter()
            .map(|pl| MiddlePlaneRecord { point: v(&pl.point.coords), normal: v(&pl.normal) })
            .collect(),
    }
}

/// A node of the split tree.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NodeRecord {
    /// Its fit.
    pub fit: SuperquadricRecord,
    /// Two-way error (m).
    pub two_way: f64,
    /// Depth (root 0).
    pub depth: usize,
    /// Parent node.
    pub parent: Option<usize>,
    /// Children.
    pub children: Vec<usize>,
}

/// The decomposition as stored: the split tree with every node's fit and error, and the parts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DecompositionRecord {
    /// Split tree, root first.
    pub nodes: Vec<NodeRecord>,
    /// Final parts.
    pub parts: Vec<SuperquadricRecord>,
    /// Mean radial distance of every point to its part (m).
    pub error: f64,
}

fn sq_record(
    sq: &semgrasp_core::grasp::superquadric::Superquadric,
    error: f64,
    points: usize,
    nodes: Vec<usize>,
) -> SuperquadricRecord {
    let h = sq.pose.to_homogeneous();
    SuperquadricRecord {
        size: sq.size,
        eps: [sq.eps1, sq.eps2],
        pose: [0, 1, 2, 3].map(|r| [h[(r, 0)], h[(r, 1)], h[(r, 2)], h[(r, 3)]]),
        error,
        points,
        nodes,
    }
}

/// The decomposition's tree and parts.
pub fn decomposition(d: &Decomposition) -> DecompositionRecord {
    DecompositionRecord {
        nodes: d
            .nodes
            .iter()
            .map(|n| NodeRecord {
                fit: sq_record(&n.fit.sq, n.fit.error, n.points, Vec::new()),
                two_way: n.fit.two_way(),
                depth: n.depth,
                parent: n.parent,
                children: n.children.clone(),
            })
            .collect(),
        parts: d.parts.iter().map(|p| sq_record(&p.sq, p.error, p.points, p.nodes.clone())).collect(),
        error: d.error,
    }
}

/// The parts of a decomposition.
pub fn superquadrics(d: &Decomposition) -> Vec<SuperquadricRecord> {
    d.parts
        .iter()
        .map(|p| {
            let h = p.sq.pose.to_homogeneous();
            SuperquadricRecord {
                size: p.sq.size,
                eps: [p.sq.eps1, p.sq.eps2],
                pose: [0, 1, 2, 3].map(|r| [h[(r, 0)], h[(r, 1)], h[(r, 2)], h[(r, 3)]]),
                error: p.error,
                points: p.points,
                nodes: p.nodes.clone(),
            }
        })
        .collect()
}
