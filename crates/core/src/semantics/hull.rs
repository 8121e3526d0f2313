//! The convex hull of an object and its facets.
//!
//! In: points in metres. Out: a [`ConvexHull`] (quickhull with exact orientation tests,
//! `quickhull.rs`, whose vertices are the exact input points), triangle
//! adjacency, and [`Facets`]: hull triangles merged into planar facets by region growing,
//! every member within the merge angle (2°, `docs/conventions.md`) of its seed, the largest
//! triangle, so that near-coplanar triangles of a scanned face form one facet while facets
//! 2° or more apart stay apart.

use nalgebra::{Point3, Vector3};
use rayon::slice::ParallelSliceMut;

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
        let out = super::quickhull::quickhull(points).map_err(|e| match e {
            super::quickhull::QuickhullError::Degenerate => HullError::Degenerate,
            super::quickhull::QuickhullError::Inconsistent => {
                HullError::Failed("the faces seen from a point do not form a disc".into())
            }
        })?;
        // Renumber onto the hull's own vertex list (exact input points).
        let mut index = vec![u32::MAX; points.len()];
        let mut vertices = Vec::with_capacity(out.vertices.len());
        for &i in &out.vertices {
            index[i as usize] = vertices.len() as u32;
            vertices.push(points[i as usize]);
        }
        let triangles: Vec<[u32; 3]> = out.triangles.iter().map(|t| t.map(|i| index[i as usize])).collect();
        let hull = ConvexHull { vertices, triangles, neighbors: out.neighbors };
        if hull.volume().partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return Err(HullError::Degenerate);
        }
        Ok(hull)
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
        let vectors: Vec<Vector3<f64>> = (0..n).map(|t| self.area_vector(t)).collect();
        let areas: Vec<f64> = vectors.iter().map(|v| 0.5 * v.norm()).collect();
        let normals: Vec<Vector3<f64>> = vectors.iter().zip(&areas).map(|(v, a)| v / (2.0 * a)).collect();
        // Seeds by decreasing area, ties by index: a sort of (area, index) keys on all cores.
        let mut order: Vec<(f64, u32)> = areas.iter().enumerate().map(|(t, &a)| (-a, t as u32)).collect();
        order.par_sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let order: Vec<usize> = order.into_iter().map(|o| o.1 as usize).collect();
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
            let sum: Vector3<f64> = members.iter().map(|&t| vectors[t as usize]).sum();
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
