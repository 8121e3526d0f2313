//! Quickhull in 3-D with exact orientation tests.
//!
//! In: points (f64, metres). Out: the indices of the points that are hull vertices and the
//! outward-wound hull triangles over them (indices into the input).
//!
//! Every "is this point outside that face" decision is Shewchuk's adaptive exact `orient3d`
//! (the `robust` crate), so coplanar and cocircular input (the caps of a finely segmented
//! cylinder, a prism's polygon ends) cannot make the construction inconsistent: a point on a
//! face's plane is not outside it, so no face is ever built on a reflex edge. Floating-point
//! distances only choose which outside point to add next (the farthest), which affects the
//! order of work, not the result. Each point sits on the conflict list of one face it is
//! strictly outside; adding a point relinks only the cone of new faces, so the cost is
//! O(n log n) in practice (parry's quickhull clears an n-sized buffer on every step, which made
//! a million-point hull take minutes).

use super::mesh::bounds_of;
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;
use robust::{Coord3D, orient3d};
use rustc_hash::FxHashMap as HashMap;

/// Why quickhull stopped.
#[derive(Debug, PartialEq, Eq)]
pub(crate) enum QuickhullError {
    /// Fewer than four points, or all on one plane.
    Degenerate,
    /// The faces a point sees did not form a disc (never seen with exact tests; kept as an
    /// error rather than a corrupt hull).
    Inconsistent,
}

/// Point sets at least this large are assigned to faces in parallel.
const PARALLEL_ASSIGN: usize = 8192;

/// No point, no face.
const NONE: u32 = u32::MAX;

struct Face {
    v: [u32; 3],
    /// The face across edge `v[k] → v[k+1]`.
    n: [u32; 3],
    /// The first point of the face's conflict list (linked through `Hull::next`).
    head: u32,
    alive: bool,
    seen: u32,
}

/// What the distance test reads, apart from the topology, for cache locality.
struct Plane {
    normal: Vector3<f64>,
    /// The face's first corner: distances are measured from it.
    origin: Point3<f64>,
    /// A bound on the error of the float distance: beyond it the sign is certain and the
    /// exact test is skipped.
    tol: f64,
}

fn c(p: &Point3<f64>) -> Coord3D<f64> {
    Coord3D { x: p.x, y: p.y, z: p.z }
}

struct Hull<'a> {
    p: &'a [Point3<f64>],
    faces: Vec<Face>,
    planes: Vec<Plane>,
    /// The next point on the same conflict list, per point (no allocation per face).
    next: Vec<u32>,
    /// The bounding-box diagonal: no two points are farther apart.
    diag: f64,
    /// Slots of dead faces, reused by new ones (the hull of a million points on a sphere
    /// builds about six million faces over its run, a third of them alive at the end).
    free: Vec<u32>,
}

impl Hull<'_> {
    /// Strictly outside face `f` (exact), given the float distance `d`.
    fn outside_at(&self, f: usize, q: u32, d: f64) -> bool {
        let tol = self.planes[f].tol;
        if d > tol {
            return true;
        }
        if d < -tol {
            return false;
        }
        let [a, b, cc] = self.faces[f].v.map(|i| c(&self.p[i as usize]));
        orient3d(a, b, cc, c(&self.p[q as usize])) < 0.0
    }

    fn outside(&self, f: usize, q: u32) -> bool {
        self.outside_at(f, q, self.distance(f, q))
    }

    fn distance(&self, f: usize, q: u32) -> f64 {
        let plane = &self.planes[f];
        plane.normal.dot(&(self.p[q as usize] - plane.origin))
    }

    fn push_face(&mut self, v: [u32; 3]) -> u32 {
        let [a, b, cc] = v.map(|i| self.p[i as usize]);
        let (e1, e2) = (b - a, cc - a);
        let cross = e1.cross(&e2);
        let len = cross.norm();
        let normal = if len > 0.0 { cross / len } else { cross };
        // The float distance errs by about ε·|q − a| from the subtraction and the dot product,
        // and by the normal's angular error (≈ ε·|e1||e2|/|e1 × e2|, large for slivers) times
        // |q − a|; |q − a| is at most the diagonal. Eight times that is the bound; a sliver
        // with no float normal gets an infinite one (always the exact test).
        let tol = if len > 0.0 {
            8.0 * f64::EPSILON * self.diag * (1.0 + e1.norm() * e2.norm() / len)
        } else {
            f64::INFINITY
        };
        let face = Face { v, n: [NONE; 3], head: NONE, alive: true, seen: 0 };
        let plane = Plane { normal, origin: a, tol };
        match self.free.pop() {
            Some(slot) => {
                self.faces[slot as usize] = face;
                self.planes[slot as usize] = plane;
                slot
            }
            None => {
                self.faces.push(face);
                self.planes.push(plane);
                (self.faces.len() - 1) as u32
            }
        }
    }

    /// Puts `q` on face `f`'s conflict list.
    fn link(&mut self, f: u32, q: u32) {
        self.next[q as usize] = self.faces[f as usize].head;
        self.faces[f as usize].head = q;
    }

    /// Moves face `f`'s conflict list onto `out`.
    fn take(&mut self, f: u32, out: &mut Vec<u32>) {
        let mut q = std::mem::replace(&mut self.faces[f as usize].head, NONE);
        while q != NONE {
            out.push(q);
            q = self.next[q as usize];
        }
    }

    /// The face among `faces` that `q` is farthest outside of.
    fn best(&self, q: u32, faces: &[u32]) -> Option<u32> {
        let mut best: Option<(u32, f64)> = None;
        for &f in faces {
            let d = self.distance(f as usize, q);
            if best.is_none_or(|(_, bd)| d > bd) && self.outside_at(f as usize, q, d) {
                best = Some((f, d));
            }
        }
        best.map(|b| b.0)
    }

    /// Puts each point on the face among `faces` it is farthest outside; drops it if none.
    /// Large sets (the first steps move most of the points) are tested on all cores.
    fn assign(&mut self, points: &[u32], faces: &[u32]) {
        if points.len() >= PARALLEL_ASSIGN {
            let this = &*self;
            let best: Vec<Option<u32>> = points.par_iter().map(|&q| this.best(q, faces)).collect();
            for (&q, f) in points.iter().zip(best) {
                if let Some(f) = f {
                    self.link(f, q);
                }
            }
        } else {
            for &q in points {
                if let Some(f) = self.best(q, faces) {
                    self.link(f, q);
                }
            }
        }
    }
}

/// What [`quickhull`] returns.
pub(crate) struct Output {
    /// The input indices of the hull vertices, ascending.
    pub vertices: Vec<u32>,
    /// Outward-wound triangles over input indices.
    pub triangles: Vec<[u32; 3]>,
    /// For each triangle, the triangle across edge `k → k+1`.
    pub neighbors: Vec<[u32; 3]>,
}

/// The hull of `p`.
pub(crate) fn quickhull(input: &[Point3<f64>]) -> Result<Output, QuickhullError> {
    if input.len() < 4 || input.len() >= u32::MAX as usize {
        return Err(QuickhullError::Degenerate);
    }
    let (lo, hi) = bounds_of(input).ok_or(QuickhullError::Degenerate)?;
    // The points in Morton (Z-curve) order, so that a face's conflict list, and the points a
    // step moves, lie close together in memory as in space.
    let order = morton_order(input, &lo, &hi);
    let sorted: Vec<Point3<f64>> = order.iter().map(|&i| input[i as usize]).collect();
    let mut out = hull_of(&sorted, (hi - lo).norm())?;
    for v in out.vertices.iter_mut().chain(out.triangles.iter_mut().flatten()) {
        *v = order[*v as usize];
    }
    out.vertices.sort_unstable();
    Ok(out)
}

/// Indices of `p` sorted by the Morton code of their position in the box `lo..hi`.
fn morton_order(p: &[Point3<f64>], lo: &Point3<f64>, hi: &Point3<f64>) -> Vec<u32> {
    // 21 bits per axis; the three interleaved into 63.
    let spread = |x: u64| {
        let mut x = x & 0x1f_ffff;
        x = (x | x << 32) & 0x1f_0000_0000_ffff;
        x = (x | x << 16) & 0x1f_0000_ff00_00ff;
        x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
        x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
        (x | x << 2) & 0x1249_2492_4924_9249
    };
    let size = hi - lo;
    let cell = |q: &Point3<f64>, i: usize| {
        if size[i] > 0.0 { (((q[i] - lo[i]) / size[i]) * 2_097_151.0) as u64 } else { 0 }
    };
    let mut keys: Vec<(u64, u32)> = p
        .iter()
        .enumerate()
        .map(|(i, q)| (spread(cell(q, 0)) | spread(cell(q, 1)) << 1 | spread(cell(q, 2)) << 2, i as u32))
        .collect();
    keys.par_sort_unstable();
    keys.into_iter().map(|k| k.1).collect()
}

/// The hull of `p` (already in a cache-friendly order), `diag` its bounding-box diagonal.
fn hull_of(p: &[Point3<f64>], diag: f64) -> Result<Output, QuickhullError> {
    let simplex = initial_simplex(p)?;
    let mut h =
        Hull { p, faces: Vec::new(), planes: Vec::new(), next: vec![NONE; p.len()], diag, free: Vec::new() };
    let [i0, i1, i2, i3] = simplex;
    // Wind the base so that the apex is behind it (outward), then the sides on its edges.
    let base =
        if orient3d(c(&p[i0 as usize]), c(&p[i1 as usize]), c(&p[i2 as usize]), c(&p[i3 as usize])) < 0.0 {
            [i0, i2, i1]
        } else {
            [i0, i1, i2]
        };
    let [a, b, cc] = base;
    let f0 = h.push_face([a, b, cc]);
    let f1 = h.push_face([b, a, i3]);
    let f2 = h.push_face([cc, b, i3]);
    let f3 = h.push_face([a, cc, i3]);
    h.faces[f0 as usize].n = [f1, f2, f3];
    h.faces[f1 as usize].n = [f0, f3, f2];
    h.faces[f2 as usize].n = [f0, f1, f3];
    h.faces[f3 as usize].n = [f0, f2, f1];
    let all: Vec<u32> = (0..p.len() as u32).filter(|i| !simplex.contains(i)).collect();
    h.assign(&all, &[f0, f1, f2, f3]);

    let mut work: Vec<u32> = vec![f0, f1, f2, f3];
    let mut stamp = 0u32;
    let mut visible: Vec<u32> = Vec::new();
    let mut horizon: Vec<(u32, u32, u32)> = Vec::new(); // (from, to, face beyond)
    let mut stack: Vec<u32> = Vec::new();
    let mut orphans: Vec<u32> = Vec::new();
    let mut start: HashMap<u32, u32> = HashMap::default();
    let mut new_faces: Vec<u32> = Vec::new();
    while let Some(f) = work.pop() {
        let f = f as usize;
        if !h.faces[f].alive || h.faces[f].head == NONE {
            continue;
        }
        let mut eye = h.faces[f].head;
        let mut far = f64::NEG_INFINITY;
        let mut q = eye;
        while q != NONE {
            let d = h.distance(f, q);
            if d > far {
                far = d;
                eye = q;
            }
            q = h.next[q as usize];
        }
        // The faces the eye sees: connected across edges from `f`.
        stamp += 1;
        visible.clear();
        horizon.clear();
        stack.push(f as u32);
        h.faces[f].seen = stamp;
        while let Some(g) = stack.pop() {
            visible.push(g);
            for k in 0..3 {
                let nb = h.faces[g as usize].n[k];
                if h.faces[nb as usize].seen == stamp {
                    continue;
                }
                if h.outside(nb as usize, eye) {
                    h.faces[nb as usize].seen = stamp;
                    stack.push(nb);
                } else {
                    let v = h.faces[g as usize].v;
                    horizon.push((v[k], v[(k + 1) % 3], nb));
                }
            }
        }
        // A cone of new faces on the horizon, which must be one simple cycle.
        start.clear();
        new_faces.clear();
        for &(from, to, beyond) in &horizon {
            let nf = h.push_face([from, to, eye]);
            if start.insert(from, nf).is_some() {
                return Err(QuickhullError::Inconsistent);
            }
            // Link across the horizon edge, both ways.
            h.faces[nf as usize].n[0] = beyond;
            let bf = &mut h.faces[beyond as usize];
            let k = (0..3)
                .find(|&k| bf.v[k] == to && bf.v[(k + 1) % 3] == from)
                .ok_or(QuickhullError::Inconsistent)?;
            bf.n[k] = nf;
            new_faces.push(nf);
        }
        for &nf in &new_faces {
            let to = h.faces[nf as usize].v[1];
            let next = *start.get(&to).ok_or(QuickhullError::Inconsistent)?;
            h.faces[nf as usize].n[1] = next;
            h.faces[next as usize].n[2] = nf;
        }
        orphans.clear();
        for &g in &visible {
            h.faces[g as usize].alive = false;
            h.take(g, &mut orphans);
            h.free.push(g);
        }
        orphans.retain(|&q| q != eye);
        h.assign(&orphans, &new_faces);
        work.extend(new_faces.iter().filter(|&&nf| h.faces[nf as usize].head != NONE));
    }

    let mut renumber = vec![u32::MAX; h.faces.len()];
    let mut triangles = Vec::new();
    for (i, f) in h.faces.iter().enumerate() {
        if f.alive {
            renumber[i] = triangles.len() as u32;
            triangles.push(f.v);
        }
    }
    let neighbors: Vec<[u32; 3]> =
        h.faces.iter().filter(|f| f.alive).map(|f| f.n.map(|n| renumber[n as usize])).collect();
    if neighbors.iter().flatten().any(|&n| n == u32::MAX) {
        return Err(QuickhullError::Inconsistent);
    }
    let mut vertices: Vec<u32> = triangles.iter().flatten().copied().collect();
    vertices.sort_unstable();
    vertices.dedup();
    Ok(Output { vertices, triangles, neighbors })
}

#[path = "quickhull_simplex.rs"]
mod simplex;
use simplex::initial_simplex;

#[cfg(test)]
#[path = "quickhull_tests.rs"]
mod tests;
