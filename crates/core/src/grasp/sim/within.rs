//! Whether points lie within a distance of a triangle set, for checking a simplified surface
//! against its scan (`simplify`) in time linear in both.
//!
//! In: positions, triangles and the distance r. Out: [`Within`], which answers for a point
//! whether some triangle lies within r of it, and which one is nearest among those it looked
//! at. How: a uniform grid (cells at least 2r and a mean edge across, 4M cells at most) lists,
//! cell by cell, every triangle whose box grown by r meets the cell; a point asks only its own
//! cell, which holds every triangle that can lie within r of it.

use nalgebra::{Point3, Vector3};
use parry3d_f64::math::Vector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::Triangle;
use rayon::prelude::*;

/// Cells at most (their start offsets take 4 bytes each).
const MAX_CELLS: f64 = 4_194_304.0;

/// The grid over one triangle set.
#[derive(Debug)]
pub struct Within<'a> {
    positions: &'a [Point3<f64>],
    triangles: &'a [[u32; 3]],
    reach: f64,
    origin: Point3<f64>,
    cell: f64,
    dims: [usize; 3],
    /// Where each cell's triangles start in `entries` (one more than the cells).
    starts: Vec<u32>,
    /// Triangles, cell by cell.
    entries: Vec<u32>,
}

impl<'a> Within<'a> {
    /// The grid of `triangles` (indices into `positions`) for the distance `reach` (m).
    pub fn new(positions: &'a [Point3<f64>], triangles: &'a [[u32; 3]], reach: f64) -> Within<'a> {
        let used = triangles.iter().flatten().map(|&v| &positions[v as usize]);
        let (lo, hi) =
            crate::semantics::mesh::bounds_of(used).unwrap_or((Point3::origin(), Point3::origin()));
        let origin = lo - Vector3::repeat(reach);
        let size = (hi - lo).add_scalar(2.0 * reach);
        let edges: f64 =
            triangles.par_iter().map(|t| (positions[t[0] as usize] - positions[t[1] as usize]).norm()).sum();
        let mean_edge = edges / triangles.len().max(1) as f64;
        let volume = size.iter().map(|s| s.max(1e-9)).product::<f64>();
        let cell = (2.0 * reach).max(mean_edge).max((volume / MAX_CELLS).cbrt()).max(1e-9);
        let dims = [0, 1, 2].map(|i| ((size[i] / cell).floor() as usize + 1).min(1 << 20));
        let span = |tri: &[u32; 3]| {
            let pts = tri.map(|v| positions[v as usize]);
            let lo = pts[0].coords.inf(&pts[1].coords).inf(&pts[2].coords).add_scalar(-reach);
            let hi = pts[0].coords.sup(&pts[1].coords).sup(&pts[2].coords).add_scalar(reach);
            (cell_of(&origin, cell, &dims, &lo), cell_of(&origin, cell, &dims, &hi))
        };
        let index = |c: [usize; 3]| (c[0] * dims[1] + c[1]) * dims[2] + c[2];
        let cells = dims.iter().product::<usize>();
        // Counting sort: cells' counts, their starts, then the triangles in place.
        let mut starts = vec![0u32; cells + 1];
        for tri in triangles {
            let (a, b) = span(tri);
            for i in a[0]..=b[0] {
                for j in a[1]..=b[1] {
                    for k in a[2]..=b[2] {
                        starts[index([i, j, k]) + 1] += 1;
                    }
                }
            }
        }
        for c in 0..cells {
            starts[c + 1] += starts[c];
        }
        let mut fill = starts.clone();
        let mut entries = vec![0u32; starts[cells] as usize];
        for (t, tri) in triangles.iter().enumerate() {
            let (a, b) = span(tri);
            for i in a[0]..=b[0] {
                for j in a[1]..=b[1] {
                    for k in a[2]..=b[2] {
                        let slot = &mut fill[index([i, j, k])];
                        entries[*slot as usize] = t as u32;
                        *slot += 1;
                    }
                }
            }
        }
        Within { positions, triangles, reach, origin, cell, dims, starts, entries }
    }

    /// Whether some triangle lies within the reach of `p`.
    pub fn reaches(&self, p: &Point3<f64>) -> bool {
        let q = Vector::new(p.x, p.y, p.z);
        self.cell_triangles(p).iter().any(|&t| {
            let [a, b, c] = self.corners(t);
            // The plane's distance bounds the triangle's from below.
            let n = (b - a).cross(c - a);
            let len = n.length();
            (len == 0.0 || (q - a).dot(n).abs() <= self.reach * len)
                && (Triangle::new(a, b, c).project_local_point(q, false).point - q).length() <= self.reach
        })
    }

    fn cell_triangles(&self, p: &Point3<f64>) -> &[u32] {
        let c = cell_of(&self.origin, self.cell, &self.dims, &p.coords);
        let cell = (c[0] * self.dims[1] + c[1]) * self.dims[2] + c[2];
        &self.entries[self.starts[cell] as usize..self.starts[cell + 1] as usize]
    }

    fn corners(&self, t: u32) -> [Vector; 3] {
        self.triangles[t as usize].map(|v| {
            let x = self.positions[v as usize];
            Vector::new(x.x, x.y, x.z)
        })
    }

    /// The nearest triangle to `p` of those its cell holds, and its distance: every triangle
    /// within the reach is among them; `None` when the cell is empty.
    pub fn nearest(&self, p: &Point3<f64>) -> Option<(u32, f64)> {
        let q = Vector::new(p.x, p.y, p.z);
        let mut best: Option<(u32, f64)> = None;
        for &t in self.cell_triangles(p) {
            let v = self.corners(t);
            let d = (Triangle::new(v[0], v[1], v[2]).project_local_point(q, false).point - q).length();
            if best.is_none_or(|b| d < b.1) {
                best = Some((t, d));
            }
        }
        best
    }
}

fn cell_of(origin: &Point3<f64>, cell: f64, dims: &[usize; 3], p: &Vector3<f64>) -> [usize; 3] {
    [0, 1, 2].map(|i| (((p[i] - origin[i]) / cell).floor().max(0.0) as usize).min(dims[i] - 1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grasp::rng::Rng;

    /// Random triangles of mixed sizes (slivers and ones much larger than a cell included)
    /// and random points: the grid's answers match a brute-force scan of every triangle.
    #[test]
    fn answers_match_brute_force() {
        let mut rng = Rng::new(7);
        let mut p = |s: f64| Point3::new(rng.uniform() * s, rng.uniform() * s, rng.uniform() * s);
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for i in 0..600u32 {
            let size = [1e-4, 1e-3, 2e-2][i as usize % 3];
            let a = p(0.05);
            positions.extend([a, a + p(size).coords, a + p(size).coords]);
            triangles.push([3 * i, 3 * i + 1, 3 * i + 2]);
        }
        let reach = 1e-4 * 8.0;
        let grid = Within::new(&positions, &triangles, reach);
        let distance = |t: &[u32; 3], q: &Point3<f64>| {
            let v = t.map(|v| {
                Vector::new(positions[v as usize].x, positions[v as usize].y, positions[v as usize].z)
            });
            let q = Vector::new(q.x, q.y, q.z);
            (Triangle::new(v[0], v[1], v[2]).project_local_point(q, false).point - q).length()
        };
        let (mut near, mut far) = (0, 0);
        for _ in 0..4000 {
            let q = p(0.055);
            let brute = triangles.iter().map(|t| distance(t, &q)).fold(f64::INFINITY, f64::min);
            assert_eq!(grid.reaches(&q), brute <= reach, "{q:?}: brute force {brute}");
            if brute <= reach {
                let (t, d) = grid.nearest(&q).unwrap();
                assert!(
                    (d - brute).abs() < 1e-15 && (distance(&triangles[t as usize], &q) - brute).abs() < 1e-15
                );
                near += 1;
            } else {
                far += 1;
            }
        }
        assert!(near > 200 && far > 200, "{near} near, {far} far");
    }
}
