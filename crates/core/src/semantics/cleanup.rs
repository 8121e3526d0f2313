//! The clean-up a scan needs before any topology work.
//!
//! In: a [`Mesh`] in metres. Out: the same mesh with vertices that share a position welded
//! (OBJ seams split positions only by UV or normal, STL repeats every corner), degenerate
//! (repeated-corner or zero-area) and duplicate (same three corners, either winding)
//! triangles dropped, unreferenced vertices removed; per-corner attributes follow their
//! triangles. A [`CleanupReport`] says what changed.

use super::Mesh;
use rayon::slice::ParallelSliceMut;
use rustc_hash::FxHashMap as HashMap;
use serde::Serialize;

/// What the clean-up changed.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct CleanupReport {
    /// Vertices merged into another with the same position.
    pub welded_vertices: usize,
    /// Triangles with a repeated corner or zero area, dropped.
    pub degenerate_triangles: usize,
    /// Triangles with the same corners as an earlier one, dropped.
    pub duplicate_triangles: usize,
    /// Vertices no triangle used, dropped (not for point clouds).
    pub unreferenced_vertices: usize,
}

impl CleanupReport {
    /// True when nothing was changed.
    pub fn is_empty(&self) -> bool {
        *self == CleanupReport::default()
    }
}

fn key(p: &nalgebra::Point3<f64>) -> [u64; 3] {
    // +0.0 folds -0.0 so that both weld.
    [(p.x + 0.0).to_bits(), (p.y + 0.0).to_bits(), (p.z + 0.0).to_bits()]
}

/// Cleans `mesh` in place and reports what changed.
pub fn clean(mesh: &mut Mesh) -> CleanupReport {
    let mut report = CleanupReport::default();
    // Weld exact duplicates.
    let mut map: HashMap<[u64; 3], u32> =
        HashMap::with_capacity_and_hasher(mesh.positions.len(), Default::default());
    let mut remap = Vec::with_capacity(mesh.positions.len());
    let mut welded = Vec::with_capacity(mesh.positions.len());
    for p in &mesh.positions {
        let next = welded.len() as u32;
        let id = *map.entry(key(p)).or_insert(next);
        if id == next {
            welded.push(*p);
        }
        remap.push(id);
    }
    report.welded_vertices = mesh.positions.len() - welded.len();
    mesh.positions = welded;
    for t in &mut mesh.triangles {
        for v in t.iter_mut() {
            *v = remap[*v as usize];
        }
    }
    // Degenerate and duplicate triangles.
    let scale = mesh.diagonal();
    let min_area2 = (1e-12 * scale * scale).powi(2);
    let mut keep = vec![true; mesh.triangles.len()];
    // Duplicates (the same three corners in any order) by a sort of packed corner triples:
    // the first of each run is kept.
    let mut sorted: Vec<(u128, u32)> = Vec::with_capacity(mesh.triangles.len());
    for (i, t) in mesh.triangles.iter().enumerate() {
        let [a, b, c] = *t;
        let degenerate = a == b || b == c || a == c || {
            let [p, q, r] = [a, b, c].map(|v| mesh.positions[v as usize]);
            (q - p).cross(&(r - p)).norm_squared() <= min_area2
        };
        if degenerate {
            keep[i] = false;
            report.degenerate_triangles += 1;
            continue;
        }
        let mut s = *t;
        s.sort_unstable();
        sorted.push(((u128::from(s[0]) << 64) | (u128::from(s[1]) << 32) | u128::from(s[2]), i as u32));
    }
    sorted.par_sort_unstable();
    for w in sorted.windows(2) {
        if w[0].0 == w[1].0 {
            keep[w[1].1 as usize] = false;
            report.duplicate_triangles += 1;
        }
    }
    if keep.iter().any(|k| !k) {
        retain_triangles(mesh, &keep);
    }
    // Unreferenced vertices (a point cloud keeps its points); the rest keep their order.
    if !mesh.triangles.is_empty() {
        let mut used = vec![false; mesh.positions.len()];
        for t in &mesh.triangles {
            for &v in t {
                used[v as usize] = true;
            }
        }
        let mut new_index = vec![u32::MAX; mesh.positions.len()];
        let mut compact = Vec::with_capacity(mesh.positions.len());
        for (i, p) in mesh.positions.iter().enumerate() {
            if used[i] {
                new_index[i] = compact.len() as u32;
                compact.push(*p);
            }
        }
        report.unreferenced_vertices = mesh.positions.len() - compact.len();
        if report.unreferenced_vertices > 0 {
            for t in &mut mesh.triangles {
                for v in t.iter_mut() {
                    *v = new_index[*v as usize];
                }
            }
            mesh.positions = compact;
        }
    }
    report
}

/// Keeps the triangles whose flag is set, with their per-corner attributes and materials.
pub fn retain_triangles(mesh: &mut Mesh, keep: &[bool]) {
    let mut it = keep.iter();
    mesh.triangles.retain(|_| *it.next().unwrap_or(&true));
    let corner_keep = |i: usize| keep[i / 3];
    if !mesh.uvs.is_empty() {
        let mut i = 0;
        mesh.uvs.retain(|_| {
            i += 1;
            corner_keep(i - 1)
        });
    }
    if !mesh.normals.is_empty() {
        let mut i = 0;
        mesh.normals.retain(|_| {
            i += 1;
            corner_keep(i - 1)
        });
    }
    if !mesh.triangle_materials.is_empty() {
        let mut i = 0;
        mesh.triangle_materials.retain(|_| {
            i += 1;
            keep[i - 1]
        });
    }
    // Group starts move down by the number of dropped triangles before them.
    let mut dropped_before = vec![0u32; keep.len() + 1];
    for (i, k) in keep.iter().enumerate() {
        dropped_before[i + 1] = dropped_before[i] + u32::from(!k);
    }
    for g in &mut mesh.groups {
        let f = (g.first_triangle as usize).min(keep.len());
        g.first_triangle -= dropped_before[f];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    #[test]
    fn stl_style_corners_weld_and_duplicates_drop() {
        let p = [Point3::new(0., 0., 0.), Point3::new(1., 0., 0.), Point3::new(0., 1., 0.)];
        let mut m = Mesh {
            positions: vec![p[0], p[1], p[2], p[0], p[2], p[1], p[0], p[0], p[1]],
            triangles: vec![[0, 1, 2], [3, 4, 5], [6, 7, 8]],
            ..Default::default()
        };
        let r = clean(&mut m);
        assert_eq!(r.welded_vertices, 6);
        assert_eq!(r.degenerate_triangles, 1);
        assert_eq!(r.duplicate_triangles, 1);
        assert_eq!(m.triangles.len(), 1);
        assert_eq!(m.positions.len(), 3);
    }
}
