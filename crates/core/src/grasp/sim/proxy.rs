//! Collision proxies of detailed link pieces: a few vertices whose hull contains the piece and
//! lies within a tolerance of it, for the advancement's far steps (`docs/simulation.md`).
//!
//! In: a convex piece's hull vertices, the tolerance and the vertex budget. Out: the proxy's
//! vertices and its outward distance bound, or `None` when the budget cannot meet the
//! tolerance (the piece is then used as it is).
//!
//! How: greedy insertion. Start from the vertices extreme along 13 directions (a 26-DOP's
//! axes); repeatedly add the vertices farthest outside the current subset's hull (up to 8 a
//! round, each the farthest beyond a different face). The subset's
//! hull lies inside the piece; scaled about its centroid `c` by `f = max_p max_faces n·(p − c) /
//! (d − n·c)` (over the piece's vertices p and the subset hull's face planes `n·x = d`) it holds
//! every vertex, so it contains the piece; no point of it is farther than `(f − 1)·max|s − c|`
//! from the piece (each scaled vertex moved that far from a point of the piece).

use super::convert;
use nalgebra::{Point3, Vector3};
use parry3d_f64::shape::ConvexPolyhedron;

/// Outward distance (m) a proxy may add to its piece.
pub const TOLERANCE: f64 = 5e-4;
/// Vertices a proxy may have: a piece 5 cm across needs about 150 for 0.5 mm.
pub const MAX_VERTICES: usize = 160;
/// Pieces with at most this many vertices are used as they are.
pub const MIN_VERTICES: usize = 48;
/// Vertices added per round of the greedy insertion (the farthest outside distinct faces).
const BATCH: usize = 8;

/// Face planes `(n, d)` of the hull of `pts` (`n·x ≤ d` inside), or `None` if it is flat.
fn planes(pts: &[Point3<f64>]) -> Option<Vec<(Vector3<f64>, f64)>> {
    let vs: Vec<_> = pts.iter().map(convert::point).collect();
    let hull = ConvexPolyhedron::from_convex_hull(&vs)?;
    let adj = hull.vertices_adj_to_face();
    Some(
        hull.faces()
            .iter()
            .map(|f| {
                let n = convert::to_vec(f.normal);
                let v = convert::to_point(hull.points()[adj[f.first_vertex_or_edge as usize] as usize]);
                (n, n.dot(&v.coords))
            })
            .collect(),
    )
}

/// The proxy of a piece with hull vertices `points`: its vertices and outward bound (m).
pub fn proxy(points: &[Point3<f64>], tolerance: f64, max: usize) -> Option<(Vec<Point3<f64>>, f64)> {
    let dirs: Vec<Vector3<f64>> = [
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
        [1.0, 1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 0.0, 1.0],
        [1.0, 0.0, -1.0],
        [0.0, 1.0, 1.0],
        [0.0, 1.0, -1.0],
        [1.0, 1.0, 1.0],
        [1.0, 1.0, -1.0],
        [1.0, -1.0, 1.0],
        [-1.0, 1.0, 1.0],
    ]
    .iter()
    .map(|d| Vector3::from(*d).normalize())
    .collect();
    let mut chosen: Vec<usize> = Vec::new();
    for d in &dirs {
        for s in [1.0, -1.0] {
            let best = (0..points.len())
                .max_by(|&a, &b| (points[a].coords.dot(d) * s).total_cmp(&(points[b].coords.dot(d) * s)))?;
            if !chosen.contains(&best) {
                chosen.push(best);
            }
        }
    }
    loop {
        let subset: Vec<Point3<f64>> = chosen.iter().map(|&i| points[i]).collect();
        let faces = planes(&subset)?;
        let c = Point3::from(subset.iter().map(|p| p.coords).sum::<Vector3<f64>>() / subset.len() as f64);
        // Per face the vertex farthest outside it, and the scale that takes in every vertex.
        let mut worst = vec![(0.0f64, usize::MAX); faces.len()];
        let mut scale = 1.0f64;
        for (i, p) in points.iter().enumerate() {
            for (k, (n, d)) in faces.iter().enumerate() {
                let gap = n.dot(&p.coords) - d;
                if gap > worst[k].0 {
                    worst[k] = (gap, i);
                }
                let reach = d - n.dot(&c.coords);
                if reach > 1e-12 {
                    scale = scale.max(n.dot(&(p - c)) / reach);
                }
            }
        }
        let radius = subset.iter().map(|s| (s - c).norm()).fold(0.0, f64::max);
        let bound = (scale - 1.0) * radius;
        if bound <= tolerance {
            let out = subset.iter().map(|s| c + (s - c) * scale).collect();
            return Some((out, bound));
        }
        // Up to BATCH of the farthest, from different faces, per round.
        worst.sort_by(|a, b| b.0.total_cmp(&a.0));
        let before = chosen.len();
        for &(gap, i) in worst.iter().take(BATCH) {
            if gap > 0.0 && i != usize::MAX && !chosen.contains(&i) && chosen.len() < max {
                chosen.push(i);
            }
        }
        if chosen.len() == before {
            return None;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sphere_proxy_contains_every_vertex_and_stays_within_the_tolerance() {
        // 2,000 points on a 1 cm sphere: the proxy holds them all, within 0.5 mm outside.
        let mut pts = Vec::new();
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        for i in 0..2000 {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / 2000.0;
            let r = (1.0 - z * z).sqrt();
            let t = golden * i as f64;
            pts.push(Point3::new(r * t.cos(), r * t.sin(), z) * 0.01);
        }
        let (proxy, bound) = proxy(&pts, TOLERANCE, MAX_VERTICES).unwrap();
        assert!(proxy.len() <= MAX_VERTICES && bound <= TOLERANCE);
        let faces = planes(&proxy).unwrap();
        for p in &pts {
            assert!(faces.iter().all(|(n, d)| n.dot(&p.coords) <= d + 1e-12), "{p} outside");
        }
        // Outward: every proxy vertex within the bound of the sphere.
        assert!(proxy.iter().all(|v| v.coords.norm() - 0.01 <= bound + 1e-12));
    }
}
