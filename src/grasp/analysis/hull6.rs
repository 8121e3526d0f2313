//! A partial convex hull in 6D, grown only where it is needed: the kernel of the fast epsilon.
//!
//! In: wrench points. Out: an inner polytope P ⊆ conv(points) whose facets are oriented outward
//! (`n · x ≤ offset` inside), grown point by point (beneath–beyond: the facets a new point sees
//! are replaced by cones from their horizon ridges to the point). Facet planes come from
//! their five edge vectors by Gram–Schmidt.

use nalgebra::Vector6;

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
    /// The current facets.
    pub facets: Vec<Facet>,
    /// Facets built so far (current and replaced).
    pub built: usize,
    interior: V6,
    tol: f64,
}

/// Unit normal of the hyperplane spanned by five edge vectors: modified Gram–Schmidt (twice,
/// for orthogonality to rounding), then the standard basis vector with the largest residual,
/// orthogonalised against them. `None` when the edges are (numerically) dependent.
fn normal_of(d: &[V6; 5]) -> Option<V6> {
    let mut q: [V6; 5] = [V6::zeros(); 5];
    for k in 0..5 {
        let mut v = d[k];
        let len0 = v.norm();
        for _ in 0..2 {
            for qi in q.iter().take(k) {
                v -= qi * qi.dot(&v);
            }
        }
        let len = v.norm();
        if len.is_nan() || len <= 1e-10 * len0 || len0 == 0.0 {
            return None;
        }
        q[k] = v / len;
    }
    let mut best = (0.0, V6::zeros());
    for j in 0..6 {
        let mut r = V6::zeros();
        r[j] = 1.0;
        for qi in &q {
            r -= qi * qi[j];
        }
        let n2 = r.norm_squared();
        if n2 > best.0 {
            best = (n2, r);
        }
    }
    let mut n = best.1;
    for qi in &q {
        n -= qi * qi.dot(&n);
    }
    let len = n.norm();
    (len > 0.0).then(|| n / len)
}

impl<'a> PartialHull<'a> {
    fn plane(&self, verts: [u32; 6]) -> Option<Facet> {
        let v0 = self.pts[verts[0] as usize];
        let d: [V6; 5] = std::array::from_fn(|k| self.pts[verts[k + 1] as usize] - v0);
        let mut n = normal_of(&d)?;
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
        let mut hull = PartialHull { pts, facets: Vec::new(), built: 0, interior, tol };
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
            hull.built += 1;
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
            .min_by(|&a, &b| self.facets[a].offset.total_cmp(&self.facets[b].offset))
    }

    /// Adds point `idx` (beyond at least one facet) to the hull.
    pub fn add(&mut self, idx: usize) -> Result<(), HullFailure> {
        let p = self.pts[idx];
        let visible: Vec<usize> = (0..self.facets.len())
            .filter(|&f| self.facets[f].normal.dot(&p) - self.facets[f].offset > self.tol)
            .collect();
        if visible.is_empty() {
            return Ok(());
        }
        let mut ridges: Vec<[u32; 5]> = Vec::with_capacity(6 * visible.len());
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
                ridges.push(r);
            }
        }
        // A ridge of one visible facet only lies on the horizon (two visible facets share the
        // others).
        ridges.sort_unstable();
        let mut horizon = Vec::new();
        let mut i = 0;
        while i < ridges.len() {
            let mut j = i + 1;
            while j < ridges.len() && ridges[j] == ridges[i] {
                j += 1;
            }
            if j - i == 1 {
                horizon.push(ridges[i]);
            }
            i = j;
        }
        let mut new = Vec::with_capacity(horizon.len());
        for r in horizon {
            let verts = [r[0], r[1], r[2], r[3], r[4], idx as u32];
            let f = self.plane(verts).ok_or(HullFailure::Degenerate)?;
            new.push(f);
        }
        // Drop the visible facets (indices in increasing order: remove from the back).
        for &f in visible.iter().rev() {
            self.facets.swap_remove(f);
        }
        self.built += new.len();
        self.facets.extend(new);
        Ok(())
    }
}
