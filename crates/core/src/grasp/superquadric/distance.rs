//! How well superquadrics cover a mesh: the mean two-way surface distance, by dense sampling of
//! both.
//!
//! In: a mesh and the parts of a decomposition. Out: the mean distance from mesh samples to the
//! nearest superquadric surface (radial distance, an upper bound of the Euclidean one), the
//! mean distance from superquadric samples (those not inside another part, spread by surface
//! area) to the mesh (exact, through parry's BVH), and their mean.

use super::sample::{even_surface, mesh_points};
use super::shape::Superquadric;
use crate::semantics::Mesh;
use nalgebra::Point3;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::TriMesh;

/// The two one-way means and their mean (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceDistance {
    /// Mesh samples to the superquadrics.
    pub mesh_to_parts: f64,
    /// Superquadric samples to the mesh.
    pub parts_to_mesh: f64,
    /// The mean of the two.
    pub mean: f64,
}

/// The surface area of a superquadric, from a `rows × 2·rows` parametric grid of quads.
pub fn area(sq: &Superquadric, rows: usize) -> f64 {
    let cols = 2 * rows;
    let at = |i: usize, j: usize| {
        let eta = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * i as f64 / rows as f64;
        let omega = std::f64::consts::TAU * (j % cols) as f64 / cols as f64;
        sq.surface(eta, omega).0
    };
    let mut total = 0.0;
    for i in 0..rows {
        for j in 0..cols {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            total += ((b - a).cross(&(c - a)).norm() + (c - a).cross(&(d - a)).norm()) / 2.0;
        }
    }
    total
}

/// Measures with `samples` points on each side.
pub fn surface_distance(
    mesh: &Mesh,
    parts: &[Superquadric],
    samples: usize,
    seed: u64,
) -> Option<SurfaceDistance> {
    if parts.is_empty() || mesh.triangles.is_empty() {
        return None;
    }
    let on_mesh = mesh_points(mesh, samples, seed);
    let mesh_to_parts = on_mesh
        .iter()
        .map(|p| parts.iter().map(|s| s.radial_distance(p)).fold(f64::INFINITY, f64::min))
        .sum::<f64>()
        / on_mesh.len() as f64;
    let vertices: Vec<parry3d_f64::math::Vector> =
        mesh.positions.iter().map(|p| parry3d_f64::math::Vector::new(p.x, p.y, p.z)).collect();
    let tri = TriMesh::new(vertices, mesh.triangles.clone()).ok()?;
    let areas: Vec<f64> = parts.iter().map(|s| area(s, 48)).collect();
    let total: f64 = areas.iter().sum();
    let mut sum = 0.0;
    let mut count = 0usize;
    for (k, s) in parts.iter().enumerate() {
        let n = ((samples as f64 * areas[k] / total).round() as usize).max(1);
        let others: Vec<&Superquadric> =
            parts.iter().enumerate().filter(|(i, _)| *i != k).map(|(_, o)| o).collect();
        for (p, _) in even_surface(s, n, &others, seed ^ k as u64) {
            let q: Point3<f64> = p;
            let proj = tri.project_local_point(parry3d_f64::math::Vector::new(q.x, q.y, q.z), false);
            sum += (proj.point - parry3d_f64::math::Vector::new(q.x, q.y, q.z)).length();
            count += 1;
        }
    }
    let parts_to_mesh = sum / count.max(1) as f64;
    Some(SurfaceDistance { mesh_to_parts, parts_to_mesh, mean: (mesh_to_parts + parts_to_mesh) / 2.0 })
}
