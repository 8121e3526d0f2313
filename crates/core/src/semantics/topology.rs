//! Edge topology: watertightness, boundary loops and closing holes.
//!
//! In: a cleaned [`Mesh`]. Out: an [`EdgeReport`] (boundary, non-manifold and mis-oriented
//! edges; watertight means every edge is shared by exactly two triangles of opposite winding),
//! the boundary loops, and a copy of the mesh with each hole closed by a fan around the loop's
//! centroid (the documented fallback for open scans).

use super::Mesh;
use nalgebra::Point3;
use rayon::slice::ParallelSliceMut;
use serde::Serialize;
use std::collections::HashMap;

/// Edge statistics of a mesh.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct EdgeReport {
    /// Undirected edges.
    pub edges: usize,
    /// Edges used by one triangle only.
    pub boundary_edges: usize,
    /// Edges used by more than two triangles.
    pub non_manifold_edges: usize,
    /// Edges shared by two triangles that run it in the same direction.
    pub misoriented_edges: usize,
}

impl EdgeReport {
    /// Closed, manifold and consistently wound.
    pub fn watertight(&self) -> bool {
        self.edges > 0
            && self.boundary_edges == 0
            && self.non_manifold_edges == 0
            && self.misoriented_edges == 0
    }
}

/// Directed edge uses per undirected edge `(a, b)` with a < b: (a→b uses, b→a uses), in
/// ascending edge order. A sort of packed keys rather than a hash map: a 2M-triangle scan has
/// 3M edges, and sorting 6M integers is several times faster than hashing them.
fn edge_uses(mesh: &Mesh) -> Vec<((u32, u32), (u32, u32))> {
    let mut keys: Vec<u64> = Vec::with_capacity(mesh.triangles.len() * 3);
    for t in &mesh.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            // Undirected edge in the high bits, the direction in the lowest.
            let (lo, hi) = (a.min(b) as u64, a.max(b) as u64);
            keys.push((lo << 33) | (hi << 1) | u64::from(a > b));
        }
    }
    keys.par_sort_unstable();
    let mut out: Vec<((u32, u32), (u32, u32))> = Vec::with_capacity(keys.len() / 2 + 1);
    for key in keys {
        let edge = ((key >> 33) as u32, ((key >> 1) & 0xffff_ffff) as u32);
        if out.last().is_none_or(|(e, _)| *e != edge) {
            out.push((edge, (0, 0)));
        }
        if let Some((_, uses)) = out.last_mut() {
            if key & 1 == 0 {
                uses.0 += 1;
            } else {
                uses.1 += 1;
            }
        }
    }
    out
}

/// Counts boundary, non-manifold and mis-oriented edges.
pub fn edge_report(mesh: &Mesh) -> EdgeReport {
    let mut r = EdgeReport::default();
    for &(_, (f, b)) in &edge_uses(mesh) {
        r.edges += 1;
        match f + b {
            1 => r.boundary_edges += 1,
            2 if f == 1 => {}
            2 => r.misoriented_edges += 1,
            _ => r.non_manifold_edges += 1,
        }
    }
    r
}

/// Boundary loops as vertex lists, each running along its triangles' winding. `None` when the
/// boundary is not a set of simple loops (a vertex with several boundary edges leaving it).
pub fn boundary_loops(mesh: &Mesh) -> Option<Vec<Vec<u32>>> {
    let uses = edge_uses(mesh);
    let mut next: HashMap<u32, u32> = HashMap::new();
    for &((a, b), (f, r)) in &uses {
        if f + r == 1 {
            let (from, to) = if f == 1 { (a, b) } else { (b, a) };
            if next.insert(from, to).is_some() {
                return None;
            }
        }
    }
    let mut starts: Vec<u32> = next.keys().copied().collect();
    starts.sort_unstable();
    let mut visited: HashMap<u32, ()> = HashMap::new();
    let mut loops = Vec::new();
    for s in starts {
        if visited.contains_key(&s) {
            continue;
        }
        let mut lp = vec![s];
        visited.insert(s, ());
        let mut v = *next.get(&s)?;
        while v != s {
            if visited.insert(v, ()).is_some() {
                return None;
            }
            lp.push(v);
            v = *next.get(&v)?;
        }
        loops.push(lp);
    }
    Some(loops)
}

/// What closing the holes did.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct HoleFill {
    /// Holes closed.
    pub holes: usize,
    /// Boundary edges they had.
    pub boundary_edges: usize,
}

/// A copy of `mesh` with every boundary loop closed by a fan around its centroid, if that
/// yields a watertight mesh.
pub fn close_holes(mesh: &Mesh) -> Option<(Mesh, HoleFill)> {
    let loops = boundary_loops(mesh)?;
    let mut out =
        Mesh { positions: mesh.positions.clone(), triangles: mesh.triangles.clone(), ..Default::default() };
    let mut edges = 0;
    for lp in &loops {
        edges += lp.len();
        let c = lp.iter().fold(Point3::origin(), |acc, &v| acc + mesh.positions[v as usize].coords)
            / lp.len() as f64;
        out.positions.push(c);
        let ci = (out.positions.len() - 1) as u32;
        for k in 0..lp.len() {
            let (a, b) = (lp[k], lp[(k + 1) % lp.len()]);
            out.triangles.push([b, a, ci]);
        }
    }
    if !edge_report(&out).watertight() {
        return None;
    }
    Some((out, HoleFill { holes: loops.len(), boundary_edges: edges }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::semantics::shapes;

    #[test]
    fn box_is_watertight_and_open_box_closes() {
        let m = shapes::cuboid(nalgebra::Vector3::new(1., 2., 3.));
        assert!(edge_report(&m).watertight());
        let mut open = m.clone();
        open.triangles.truncate(open.triangles.len() - 1);
        let r = edge_report(&open);
        assert_eq!(r.boundary_edges, 3);
        let (closed, fill) = close_holes(&open).expect("closable");
        assert_eq!(fill.holes, 1);
        assert!(edge_report(&closed).watertight());
    }
}
