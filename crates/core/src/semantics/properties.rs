//! Physical properties of an object: mass properties, hull, stable planes, box, middle planes.
//!
//! In: a cleaned [`Mesh`] in metres and [`PropertyOptions`] (mass, and the body it spreads
//! over: a solid or a shell, `semantics::material`). Out:
//! [`PhysicalProperties`]. Closed meshes use the divergence theorem. Open scans are closed by
//! filling each boundary loop with a fan around its centroid and then use the divergence
//! theorem; when that fails (non-manifold or tangled boundaries) the convex hull stands in.
//! `mass_properties` names the method that gave the numbers.

use super::Mesh;
use super::hull::{ConvexHull, HullError};
use super::mass::{MassProperties, mass_properties, mass_properties_about};
use super::material::{Body, shell_properties};
use super::obb::{Obb, Plane, oriented_bounding_box};
use super::stable::{StableOptions, StablePlane, stable_planes_of};
use super::topology::{EdgeReport, close_holes, edge_report};
use nalgebra::{Matrix3, Point3, Vector3};
use serde::Serialize;

pub use super::material::DEFAULT_DENSITY;

/// Inputs of the property computation.
#[derive(Debug, Clone, Copy, Default)]
pub struct PropertyOptions {
    /// The object's mass in kg, if known.
    pub mass: Option<f64>,
    /// How the mass is spread (a solid of a density or a shell), and the mass when none is
    /// given.
    pub body: Body,
    /// Stable-plane thresholds.
    pub stable: StableOptions,
}

/// Where the mass came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum MassSource {
    /// Given by the user or the file.
    Given,
    /// Density × volume.
    Density,
    /// Wall density × thickness × area.
    Shell,
}

/// Everything semgrasp derives from an object's geometry.
#[derive(Debug, Clone)]
pub struct PhysicalProperties {
    /// Edge statistics.
    pub edges: EdgeReport,
    /// Closed, manifold, consistently wound.
    pub watertight: bool,
    /// Volume of the closed mesh (m³); `None` for an open scan or a point cloud.
    pub volume: Option<f64>,
    /// The volume the mass properties were computed from (closed mesh, hole-filled mesh or hull).
    pub mass_volume: f64,
    /// Volume of the convex hull.
    pub hull_volume: f64,
    /// Mass in kg.
    pub mass: f64,
    /// Where the mass came from.
    pub mass_source: MassSource,
    /// The method that gave the mass properties.
    pub mass_method: String,
    /// How the mass is spread ("solid ..." or "shell ..."), and what gave the figure.
    pub mass_body: String,
    /// Centre of mass (object frame).
    pub center_of_mass: Point3<f64>,
    /// Inertia tensor about the centre of mass in object axes (kg·m²).
    pub inertia: Matrix3<f64>,
    /// Largest distance from the centre of mass to a mesh vertex (m).
    pub torque_radius: f64,
    /// The convex hull.
    pub hull: ConvexHull,
    /// Stable planes, most probable first.
    pub stable_planes: Vec<StablePlane>,
    /// Oriented bounding box.
    pub obb: Obb,
    /// Middle planes of the box.
    pub middle_planes: [Plane; 3],
}

/// The largest relative volume change an open mesh may show between reference points and still
/// be measured as it is (0.1 %).
pub const NEARLY_CLOSED_TOLERANCE: f64 = 1e-3;

/// Mass properties of a mesh whose defects are too small to matter: the divergence theorem
/// about the centroid and about the eight bounding-box corners (pushed one diagonal out) agree
/// within [`NEARLY_CLOSED_TOLERANCE`]. Returns them and the relative change.
fn nearly_closed(mesh: &Mesh) -> Option<(MassProperties, f64)> {
    let mp = mass_properties(mesh)?;
    if mp.volume <= 0.0 {
        return None;
    }
    let (lo, hi) = mesh.bounds()?;
    let d = hi - lo;
    let mut worst: f64 = 0.0;
    for k in 0..8 {
        let corner = Vector3::new(
            if k & 1 == 0 { lo.x - d.x } else { hi.x + d.x },
            if k & 2 == 0 { lo.y - d.y } else { hi.y + d.y },
            if k & 4 == 0 { lo.z - d.z } else { hi.z + d.z },
        );
        let other = mass_properties_about(mesh, corner)?;
        worst = worst.max((other.volume - mp.volume).abs() / mp.volume);
        worst = worst.max((other.center_of_mass - mp.center_of_mass).norm() / d.norm());
    }
    (worst <= NEARLY_CLOSED_TOLERANCE).then_some((mp, worst))
}

/// The density a solid's mass gives, said with the table's figure when they agree.
fn fmt_density(actual: f64, table: f64) -> String {
    if (actual - table).abs() <= 1e-9 * table {
        format!("{table} kg/m³")
    } else {
        format!("{actual:.1} kg/m³ (from the mass)")
    }
}

/// Computes all properties. Fails only when the points span no volume (or a shell's surface
/// has no area).
pub fn compute(mesh: &Mesh, opts: &PropertyOptions) -> Result<PhysicalProperties, HullError> {
    // The hull and the edge topology are independent: built side by side.
    let (hull, edges) = rayon::join(|| ConvexHull::new(&mesh.positions), || edge_report(mesh));
    let hull = hull?;
    let hull_mesh = hull.to_mesh();
    let hull_mp = mass_properties(&hull_mesh).ok_or(HullError::Degenerate)?;
    let watertight = edges.watertight();
    let from_hull = |why: String| (hull_mp, format!("convex hull ({why})"));
    let (mp, method): (MassProperties, String) = if mesh.triangles.is_empty() {
        from_hull("a point cloud has no surface".into())
    } else if watertight {
        match mass_properties(mesh) {
            Some(mp) if mp.volume > 0.0 => (mp, "divergence theorem on the closed mesh".into()),
            Some(mp) => (
                MassProperties { volume: -mp.volume, ..mp },
                "divergence theorem on the closed mesh (wound inward; read as outward)".into(),
            ),
            None => from_hull("the closed mesh encloses no volume".into()),
        }
    } else {
        match close_holes(mesh).and_then(|(closed, fill)| Some((mass_properties(&closed)?, fill))) {
            Some((mp, fill)) if mp.volume > 0.0 && mp.volume <= hull_mp.volume * (1.0 + 1e-6) => (
                mp,
                format!(
                    "divergence theorem after closing {} hole(s) ({} boundary edges) with fans",
                    fill.holes, fill.boundary_edges
                ),
            ),
            _ => match nearly_closed(mesh).filter(|(mp, _)| mp.volume <= hull_mp.volume * (1.0 + 1e-6)) {
                Some((mp, change)) => (
                    mp,
                    format!(
                        "divergence theorem on the mesh as read: its {} boundary and {} non-manifold edges move the volume by at most {:.3} %",
                        edges.boundary_edges,
                        edges.non_manifold_edges,
                        change * 100.0
                    ),
                ),
                None => from_hull(format!(
                    "the mesh is open and its holes could not be closed: {} boundary, {} non-manifold, {} mis-oriented edges",
                    edges.boundary_edges, edges.non_manifold_edges, edges.misoriented_edges
                )),
            },
        }
    };
    // A shell is the surface as it is (open scans included); a point cloud's is its hull's.
    let shell = match opts.body {
        Body::Shell { .. } => shell_properties(mesh).or_else(|| shell_properties(&hull_mesh)),
        Body::Solid { .. } => None,
    };
    let (mass, mass_source) = match (opts.mass, opts.body) {
        (Some(m), _) => (m, MassSource::Given),
        (None, Body::Solid { density }) => (density * mp.volume, MassSource::Density),
        (None, Body::Shell { .. }) => {
            (shell.map_or(0.0, |s| s.volume) * opts.body.per_measure(), MassSource::Shell)
        }
    };
    let (com, inertia, mass_body) = match (opts.body, shell) {
        (Body::Solid { density }, _) => (
            mp.center_of_mass,
            mp.unit_inertia * (mass / mp.volume),
            format!("solid, {} over {:.6} m³", fmt_density(mass / mp.volume, density), mp.volume),
        ),
        (Body::Shell { density, thickness }, Some(s)) => (
            s.center_of_mass,
            s.unit_inertia * (mass / s.volume),
            format!(
                "shell, {:.2} mm wall of {density} kg/m³ over {:.6} m² of surface{}",
                thickness * 1e3,
                s.volume,
                if mass_source == MassSource::Given { " (the given mass spread over it)" } else { "" }
            ),
        ),
        (Body::Shell { .. }, None) => return Err(HullError::Degenerate),
    };
    let torque_radius = mesh.positions.iter().map(|p| (p - com).norm()).fold(0.0, f64::max);
    let facets = hull.facets(opts.stable.merge_angle);
    let planes = stable_planes_of(&hull, &facets, com, &opts.stable);
    let mut big: Vec<(f64, Vector3<f64>)> = facets.facets.iter().map(|f| (f.area, f.normal)).collect();
    big.sort_by(|a, b| b.0.total_cmp(&a.0));
    let candidates: Vec<Vector3<f64>> = big.iter().take(24).map(|b| b.1).collect();
    let obb = oriented_bounding_box(&hull.vertices, &candidates);
    let middle_planes = obb.middle_planes();
    Ok(PhysicalProperties {
        edges,
        watertight,
        volume: if watertight { Some(mp.volume) } else { None },
        mass_volume: mp.volume,
        hull_volume: hull_mp.volume,
        mass,
        mass_source,
        mass_method: match opts.body {
            Body::Solid { .. } => method,
            Body::Shell { .. } if mesh.triangles.is_empty() => {
                "surface integrals over the convex hull (a shell)".into()
            }
            Body::Shell { .. } => "surface integrals over the mesh's triangles (a shell)".into(),
        },
        mass_body,
        center_of_mass: com,
        inertia,
        torque_radius,
        hull,
        stable_planes: planes,
        obb,
        middle_planes,
    })
}
