//! A partial convex hull in 6D, grown only where it is needed: the kernel of the fast epsilon.
//!
//! In: wrench points. Out: an inner polytope P ⊆ conv(points) whose facets are oriented outward
//! (`n · x ≤ offset` inside), grown point by point (beneath–beyond: the facets a new point sees
//! are replaced by cones from their horizon ridges to the point). Facet planes come from the
//! generalised cross product of five edge vectors (5 × 5 cofactors).

use nalgebra::{Matrix5, Vector6};
use std::collections::HashMap;

type V6 = Vector6<f64>;

/// A simplicial facet.
#[derive(Debug, Clone)]
pub struct Facet {
    /// Vertex indices.
    pub verts: [u32; 6],
    /// Unit outward normal.
    pub normal: V6,
    /// `normal · x` on the facet (the signed distance of its plane from the origin).
    pub offset: f64,
}

/// Why the partial hull cannot go on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HullFailure {
    /// The points span fewer than 6 dimensions.
    Flat,
    /// A new facet came out degenerate (numerically coplanar points).
    Degenerate,
}

/// The partial hull.
pub struct PartialHull<'a> {
    pts: &'a [V6],
    /// Facets; dead ones are kept (indices stay valid) and flagged.
    pub facets: Vec<Facet>,
    /// Which facets are current.
    pub alive: Vec<bool>,
    interior: V6,
    tol: f64,
}

fn generalized_cross(d: &[V6; 5]) -> V6 {
    let mut n = V6::zeros();
    for (i, ni) in n.iter_mut().enumerate() {
        let m = Matrix5::from_fn(|r, c| {
            let row = if r < i { r } else { r + 1 };
            d[c][row]
        });
        let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
        *ni = sign * m.determinant();
    }
    n
}

impl<'a> PartialHull<'a> {
    fn plane(&self, verts: [u32; 6]) -> Option<Facet> {
        let v0 = self.pts[verts[0] as usize];
        let d: [V6; 5] = std::array::from_fn(|k| self.pts[verts[k + 1] as usize] - v0);
        let scale: f64 = d.iter().map(|v| v.norm()).product();
        let mut n = generalized_cross(&d);
        let len = n.norm();
        if len.is_nan() || len <= 1e-14 * scale || !len.is_finite() {
            return None;
        }
        n /= len;
        let mut offset = n.dot(&v0);
        if n.dot(&self.interior) > offset {
            n = -n;
            offset = -offset;
        }
        Some(Facet { verts, normal: n, offset })
    }

    /// Starts from the largest simplex found greedily (7 points, each the farthest from the
    /// affine span of those before).
    /// `start` picks the first vertex: 0 the point farthest from the mean, k > 0 the k-th
    /// farthest (another start after a degenerate facet).
    pub fn new(pts: &'a [V6], tol: f64, start: usize) -> Result<PartialHull<'a>, HullFailure> {
        if pts.len() < 7 {
            return Err(HullFailure::Flat);
        }
        let mean = pts.iter().sum::<V6>() / pts.len() as f64;
        let mut order: Vec<usize> = (0..pts.len()).collect();
        order.sort_by(|&a, &b| (pts[b] - mean).norm().total_cmp(&(pts[a] - mean).norm()));
        let first = order[start.min(order.len() - 1)];
        let mut chosen = vec![first];
        let mut basis: Vec<V6> = Vec::new();
        for _ in 0..6 {
            let resid = |p: &V6| {
                let mut r = p - pts[first];
                for b in &basis {
                    r -= b * b.dot(&r);
                }
                r
            };
            let (best, r) = pts
                .iter()
                .enumerate()
                .map(|(i, p)| (i, resid(p)))
                .max_by(|a, b| a.1.norm().total_cmp(&b.1.norm()))
                .ok_or(HullFailure::Flat)?;
            if r.norm() <= tol {
                return Err(HullFailure::Flat);
            }
            basis.push(r.normalize());
            chosen.push(best);
        }
        let interior = chosen.iter().map(|&i| pts[i]).sum::<V6>() / 7.0;
        let mut hull = PartialHull { pts, facets: Vec::new(), alive: Vec::new(), interior, tol };
        for skip in 0..7 {
            let mut verts = [0u32; 6];
            let mut k = 0;
            for (j, &c) in chosen.iter().enumerate() {
                if j != skip {
                    verts[k] = c as u32;
                    k += 1;
                }
            }
            let f = hull.plane(verts).ok_or(HullFailure::Degenerate)?;
            hull.facets.push(f);
            hull.alive.push(true);
        }
        Ok(hull)
    }

    /// A point strictly inside (the initial simplex's centroid).
    pub fn interior(&self) -> V6 {
        self.interior
    }

    /// The live facet whose plane is nearest the origin (smallest offset; negative when the
    /// origin lies beyond it).
    pub fn closest(&self) -> Option<usize> {
        (0..self.facets.len())
            .filter(|&f| self.alive[f])
            .min_by(|&a, &b| self.facets[a].offset.total_cmp(&self.facets[b].offset))
    }

    /// Adds point `idx` (beyond at least one facet) to the hull.
    pub fn add(&mut self, idx: usize) -> Result<(), HullFailure> {
        let p = self.pts[idx];
        let visible: Vec<usize> = (0..self.facets.len())
            .filter(|&f| self.alive[f] && self.facets[f].normal.dot(&p) - self.facets[f].offset > self.tol)
            .collect();
        if visible.is_empty() {
            return Ok(());
        }
        let mut ridges: HashMap<[u32; 5], u32> = HashMap::new();
        for &f in &visible {
            let v = self.facets[f].verts;
            for skip in 0..6 {
                let mut r = [0u32; 5];
                let mut k = 0;
                for (j, &x) in v.iter().enumerate() {
                    if j != skip {
                        r[k] = x;
                        k += 1;
                    }
                }
                r.sort_unstable();
                *ridges.entry(r).or_insert(0) += 1;
            }
            self.alive[f] = false;
        }
        let mut horizon: Vec<[u32; 5]> =
            ridges.into_iter().filter(|(_, c)| *c == 1).map(|(r, _)| r).collect();
        horizon.sort_unstable();
        for r in horizon {
            let verts = [r[0], r[1], r[2], r[3], r[4], idx as u32];
            let f = self.plane(verts).ok_or(HullFailure::Degenerate)?;
            self.facets.push(f);
            self.alive.push(true);
        }
        Ok(())
    }
}
