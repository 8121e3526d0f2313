//! The convex hull of an object and its facets.
//!
//! In: points in metres. Out: a [`ConvexHull`] (parry's quickhull, run in f32 about the
//! points' bounding-box centre and mapped back to the exact f64 input points), triangle
//! adjacency, and [`Facets`]: hull triangles merged into planar facets by region growing,
//! every member within the merge angle (2°, `docs/conventions.md`) of its seed, the largest
//! triangle, so that near-coplanar triangles of a scanned face form one facet while facets
//! 2° or more apart stay apart.

use nalgebra::{Point3, Vector3};
use std::collections::HashMap;

/// Why no hull could be built.
#[derive(Debug, thiserror::Error)]
pub enum HullError {
    /// Fewer than four points, or all on a plane or a line.
    #[error("the points are degenerate (fewer than 4, or all on one plane): the object has no volume")]
    Degenerate,
    /// Quickhull failed on this input.
    #[error("the convex hull could not be computed: {0}")]
    Failed(String),
}

/// A closed convex triangle mesh, wound outward.
#[derive(Debug, Clone)]
pub struct ConvexHull {
    /// Hull vertices (a subset of the input points, exact).
    pub vertices: Vec<Point3<f64>>,
    /// Outward-wound triangles.
    pub triangles: Vec<[u32; 3]>,
    /// For each triangle, the triangle across each edge `k → k+1`.
    pub neighbors: Vec<[u32; 3]>,
}

impl ConvexHull {
    /// The hull of `points`.
    pub fn new(points: &[Point3<f64>]) -> Result<ConvexHull, HullError> {
        if points.len() < 4 {
            return Err(HullError::Degenerate);
        }
        let (mut lo, mut hi) = (points[0], points[0]);
        for p in points {
            for i in 0..3 {
                lo[i] = lo[i].min(p[i]);
                hi[i] = hi[i].max(p[i]);
            }
        }
        let center = nalgebra::center(&lo, &hi);
        let mut exact: HashMap<[u32; 3], Point3<f64>> = HashMap::with_capacity(points.len());
        let pts32: Vec<parry3d::math::Vector3> = points
            .iter()
            .map(|p| {
                let d = p - center;
                let v = parry3d::math::Vector3::new(d.x as f32, d.y as f32, d.z as f32);
                exact.entry([v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]).or_insert(*p);
                v
            })
            .collect();
        let (verts, tris) = parry3d::transformation::try_convex_hull(&pts32).map_err(|e| match e {
            parry3d::transformation::ConvexHullError::IncompleteInput => HullError::Degenerate,
            other => HullError::Failed(format!("{other:?}")),
        })?;
        let vertices: Vec<Point3<f64>> = verts
            .iter()
            .map(|v| {
                exact
                    .get(&[v.x.to_bits(), v.y.to_bits(), v.z.to_bits()])
                    .copied()
                    .unwrap_or_else(|| Point3::new(v.x as f64, v.y as f64, v.z as f64) + center.coords)
            })
            .collect();
        let mut hull = ConvexHull { vertices, triangles: tris, neighbors: Vec::new() };
        hull.neighbors =
            hull.adjacency().ok_or_else(|| HullError::Failed("the hull is not a closed manifold".into()))?;
        if hull.volume().partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Err(HullError::Degenerate);
        }
        Ok(hull)
    }

    fn adjacency(&self) -> Option<Vec<[u32; 3]>> {
        let mut by_edge: HashMap<(u32, u32), u32> = HashMap::with_capacity(self.triangles.len() * 3);
        for (i, t) in self.triangles.iter().enumerate() {
            for k in 0..3 {
                by_edge.insert((t[k], t[(k + 1) % 3]), i as u32);
            }
        }
        self.triangles
            .iter()
            .map(|t| {
                let mut n = [0u32; 3];
                for k in 0..3 {
                    n[k] = *by_edge.get(&(t[(k + 1) % 3], t[k]))?;
                }
                Some(n)
            })
            .collect()
    }

    /// Corners of triangle `t`.
    pub fn corners(&self, t: usize) -> [Point3<f64>; 3] {
        self.triangles[t].map(|i| self.vertices[i as usize])
    }

    /// Twice the area vector of triangle `t` (outward).
    pub fn area_vector(&self, t: usize) -> Vector3<f64> {
        let [a, b, c] = self.corners(t);
        (b - a).cross(&(c - a))
    }

    /// Enclosed volume.
    pub fn volume(&self) -> f64 {
        let o = self.vertices[0].coords;
        (0..self.triangles.len())
            .map(|t| {
                let [a, b, c] = self.corners(t).map(|p| p.coords - o);
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum()
    }

    /// The hull as a plain mesh.
    pub fn to_mesh(&self) -> super::Mesh {
        super::Mesh {
            positions: self.vertices.clone(),
            triangles: self.triangles.clone(),
            ..Default::default()
        }
    }

    /// Merges triangles into facets (see the module docs).
    pub fn facets(&self, merge_angle: f64) -> Facets {
        let n = self.triangles.len();
        let normals: Vec<Vector3<f64>> = (0..n).map(|t| self.area_vector(t).normalize()).collect();
        let areas: Vec<f64> = (0..n).map(|t| 0.5 * self.area_vector(t).norm()).collect();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| areas[b].total_cmp(&areas[a]).then(a.cmp(&b)));
        let cos_merge = merge_angle.cos();
        let mut facet_of = vec![u32::MAX; n];
        let mut facets = Vec::new();
        let mut stack = Vec::new();
        for &seed in &order {
            if facet_of[seed] != u32::MAX {
                continue;
            }
            let id = facets.len() as u32;
            let seed_n = normals[seed];
            let mut members = vec![seed as u32];
            facet_of[seed] = id;
            stack.push(seed);
            while let Some(t) = stack.pop() {
                for &nb in &self.neighbors[t] {
                    let nb = nb as usize;
                    if facet_of[nb] == u32::MAX && normals[nb].dot(&seed_n) > cos_merge {
                        facet_of[nb] = id;
                        members.push(nb as u32);
                        stack.push(nb);
                    }
                }
            }
            let sum: Vector3<f64> = members.iter().map(|&t| self.area_vector(t as usize)).sum();
            let area = members.iter().map(|&t| areas[t as usize]).sum();
            let first = members.iter().copied().min().unwrap_or(0);
            facets.push(Facet { triangles: members, normal: sum.normalize(), area, first_triangle: first });
        }
        Facets { facets, facet_of }
    }
}

/// A planar facet of the hull: merged triangles.
#[derive(Debug, Clone)]
pub struct Facet {
    /// Member hull triangles.
    pub triangles: Vec<u32>,
    /// Area-weighted mean outward normal (unit).
    pub normal: Vector3<f64>,
    /// Total area.
    pub area: f64,
    /// The smallest member triangle index (for deterministic tie-breaking).
    pub first_triangle: u32,
}

/// The facets of a hull and the facet of each triangle.
#[derive(Debug, Clone)]
pub struct Facets {
    /// Facets, seeds in order of decreasing area.
    pub facets: Vec<Facet>,
    /// Facet index of each hull triangle.
    pub facet_of: Vec<u32>,
}
