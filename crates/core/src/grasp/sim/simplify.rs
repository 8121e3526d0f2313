//! The collision surface of a fine scan: the scan simplified within a certified distance
//! below the contact threshold, so that a finger's reach holds about as many triangles on a
//! 2M-triangle scan as on a 16k one (`docs/simulation.md`, "Fine scans").
//!
//! In: a [`Mesh`] (metres). Out: the mesh itself when it has at most [`SIMPLIFY_ABOVE`]
//! triangles, otherwise a simplification: positions and triangles only, every vertex one of
//! the scan's (edge collapses keep an end point, so contacts lie on scan points and their
//! triangles), border vertices locked (an open scan keeps its holes where they are),
//! unreferenced vertices dropped.
//!
//! How: meshoptimizer's edge collapse with an absolute error limit of [`TARGET`]. Its error is
//! an area-weighted quadric estimate, not a bound (a small spike beside large flat triangles
//! can go at any limit), so the result is checked both ways ([`Within`]): every scan vertex
//! that was removed, scan edge midpoint and scan triangle centroid must lie within
//! [`TOLERANCE`] of the simplified surface, and every edge midpoint and centroid of its
//! triangles within [`TOLERANCE`] of the scan; the scan vertices about each miss are locked, and the
//! simplification runs again, up to [`ROUNDS`] times; a scan that still does not pass is used
//! as it is.

use super::within::Within;
use crate::semantics::Mesh;
use meshopt::{SimplifyOptions, VertexDataAdapter};
use nalgebra::Point3;
use rayon::prelude::*;
use std::borrow::Cow;

/// Meshes with more triangles than this are simplified for the simulation; scans of 16k–64k
/// triangles (YCB's, GraspIt!'s) are used as they are.
pub const SIMPLIFY_ABOVE: usize = 65_536;

/// The largest distance (m) between the collision surface and the scan, checked both ways at
/// vertices, edge midpoints and centroids: the contact threshold τ = 0.1 mm.
pub const TOLERANCE: f64 = 1e-4;

/// The error limit (m) given to the simplifier.
pub const TARGET: f64 = 2.5e-5;

/// Simplifications at most, each after locking the vertices the last one moved too far.
pub const ROUNDS: usize = 4;

/// The surface the simulation uses for `mesh`: see the module docs.
pub fn collision_surface(mesh: &Mesh) -> Cow<'_, Mesh> {
    if mesh.triangles.len() <= SIMPLIFY_ABOVE {
        return Cow::Borrowed(mesh);
    }
    simplified(mesh, TARGET, TOLERANCE).map_or(Cow::Borrowed(mesh), Cow::Owned)
}

/// `mesh` simplified with the error limit `target` (m), every removed vertex within
/// `tolerance` (m) of the result; `None` when [`ROUNDS`] simplifications do not get there.
pub fn simplified(mesh: &Mesh, target: f64, tolerance: f64) -> Option<Mesh> {
    // Single precision about the box centre: rounding stays near 1e-8 of the object's size
    // wherever the object lies; the output indexes the f64 positions.
    let (lo, hi) = crate::semantics::mesh::bounds_of(mesh.positions.iter())?;
    let centre = (lo.coords + hi.coords) * 0.5;
    let positions: Vec<[f32; 3]> = mesh
        .positions
        .iter()
        .map(|p| {
            let d = p.coords - centre;
            [d.x as f32, d.y as f32, d.z as f32]
        })
        .collect();
    let indices: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
    let adapter = VertexDataAdapter::new(meshopt::typed_to_bytes(&positions), 12, 0).ok()?;
    let chunks = chunks(mesh);
    let mut used = vec![false; mesh.positions.len()];
    for &v in &indices {
        used[v as usize] = true;
    }
    let scan = Within::new(&mesh.positions, &mesh.triangles, tolerance);
    let mut locked = vec![false; mesh.positions.len()];
    for _ in 0..ROUNDS {
        let kept = collapse(&indices, &chunks, &adapter, &locked, target);
        if kept.len() < 3 {
            return None;
        }
        let mut in_result = vec![false; mesh.positions.len()];
        for &v in &kept {
            in_result[v as usize] = true;
        }
        let triangles: Vec<[u32; 3]> = kept.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        let surface = Within::new(&mesh.positions, &triangles, tolerance);
        // Removed scan vertices, and edge midpoints and centroids of scan triangles, too far
        // from the surface.
        let mut far: Vec<u32> = (0..mesh.positions.len() as u32)
            .into_par_iter()
            .filter(|&v| {
                used[v as usize] && !in_result[v as usize] && !surface.reaches(&mesh.positions[v as usize])
            })
            .collect();
        far.par_extend(
            mesh.triangles
                .par_iter()
                .filter(|t| {
                    let p = t.map(|v| mesh.positions[v as usize]);
                    // Each edge once (from its lower vertex), and the centroid.
                    let edge = |k: usize| {
                        let (a, b) = (t[k], t[(k + 1) % 3]);
                        a < b && !surface.reaches(&nalgebra::center(&p[k], &p[(k + 1) % 3]))
                    };
                    edge(0) || edge(1) || edge(2) || !surface.reaches(&centroid(mesh, t))
                })
                .flat_map_iter(|t| *t),
        );
        // Edge midpoints and centroids of the surface's triangles too far from the scan: the
        // scan triangle nearest each.
        far.par_extend(triangles.par_iter().flat_map_iter(|t| {
            let [a, b, c] = t.map(|v| mesh.positions[v as usize]);
            [nalgebra::center(&a, &b), nalgebra::center(&b, &c), nalgebra::center(&c, &a), centroid(mesh, t)]
                .into_iter()
                .filter_map(|q| {
                    scan.nearest(&q).filter(|&(_, d)| d > tolerance).map(|(t, _)| mesh.triangles[t as usize])
                })
                .flatten()
                .collect::<Vec<_>>()
        }));
        if far.is_empty() {
            return Some(compact(mesh, &triangles));
        }
        // The far vertices and their neighbours: the collapses about them go, not just theirs.
        let mut is_far = vec![false; mesh.positions.len()];
        for v in far {
            is_far[v as usize] = true;
        }
        for t in &mesh.triangles {
            if t.iter().any(|&v| is_far[v as usize]) {
                for &v in t {
                    locked[v as usize] = true;
                }
            }
        }
    }
    None
}

/// Triangles per chunk at most: a scan of more is simplified chunk by chunk on all cores (the
/// cuts between chunks are their borders, so they stay), then as a whole once more.
const CHUNK: usize = 131_072;

/// The scan's triangles in chunks of at most [`CHUNK`] nearby ones (median splits on their
/// centroids along the widest axis of their first corners), as index lists; one chunk for a
/// smaller scan.
fn chunks(mesh: &Mesh) -> Vec<Vec<u32>> {
    fn split(mesh: &Mesh, tris: &mut [u32], out: &mut Vec<Vec<u32>>) {
        if tris.len() <= CHUNK {
            out.push(tris.iter().flat_map(|&t| mesh.triangles[t as usize]).collect());
            return;
        }
        let c = |t: u32| centroid(mesh, &mesh.triangles[t as usize]);
        let first = |t: u32| mesh.positions[mesh.triangles[t as usize][0] as usize].coords;
        let (lo, hi) = tris
            .iter()
            .fold((first(tris[0]), first(tris[0])), |(lo, hi), &t| (lo.inf(&first(t)), hi.sup(&first(t))));
        let axis = (hi - lo).imax();
        let mid = tris.len() / 2;
        tris.select_nth_unstable_by(mid, |&a, &b| c(a)[axis].total_cmp(&c(b)[axis]));
        let (a, b) = tris.split_at_mut(mid);
        split(mesh, a, out);
        split(mesh, b, out);
    }
    let mut tris: Vec<u32> = (0..mesh.triangles.len() as u32).collect();
    let mut out = Vec::new();
    split(mesh, &mut tris, &mut out);
    out
}

/// The edge collapse of `indices` (split into `chunks`) with the error limit `target`, the
/// scan's borders and `locked` fixed.
fn collapse(
    indices: &[u32],
    chunks: &[Vec<u32>],
    adapter: &VertexDataAdapter<'_>,
    locked: &[bool],
    target: f64,
) -> Vec<u32> {
    let options = SimplifyOptions::ErrorAbsolute | SimplifyOptions::LockBorder;
    let run = |indices: &[u32], options| {
        meshopt::simplify_with_locks(indices, adapter, locked, 0, target as f32, options, None)
    };
    if chunks.len() <= 1 {
        return run(indices, options);
    }
    let sparse = options | SimplifyOptions::Sparse;
    let parts: Vec<Vec<u32>> = chunks.par_iter().map(|c| run(c, sparse)).collect();
    run(&parts.concat(), sparse)
}

fn centroid(mesh: &Mesh, t: &[u32; 3]) -> Point3<f64> {
    let [a, b, c] = t.map(|v| mesh.positions[v as usize].coords);
    Point3::from((a + b + c) / 3.0)
}

/// The triangles `triangles` of `mesh` with their own vertices only.
fn compact(mesh: &Mesh, triangles: &[[u32; 3]]) -> Mesh {
    let mut remap = vec![u32::MAX; mesh.positions.len()];
    let mut positions = Vec::new();
    let mut index = |v: u32| {
        let slot = &mut remap[v as usize];
        if *slot == u32::MAX {
            *slot = positions.len() as u32;
            positions.push(mesh.positions[v as usize]);
        }
        *slot
    };
    let triangles: Vec<[u32; 3]> = triangles.iter().map(|t| t.map(&mut index)).collect();
    Mesh { positions, triangles, ..Default::default() }
}
