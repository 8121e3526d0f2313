//! Fine scans: the simulation's collision surface (`sim::simplify`). A YCB scan (the mustard
//! bottle; the cracker box, whose sharp edges the simplifier misjudges most) is
//! subdivided 1 → 16 (every new vertex on the old triangles: the same surface, 262k
//! triangles); its collision surface must come back to about the scan's own triangle count and
//! lie within the contact threshold τ of the subdivided surface both ways (the distance from
//! every vertex, and from points spread over every triangle, to the other surface), keep an
//! open scan's border vertices, and leave a mesh at or below the limit untouched.
#![allow(
    clippy::unwrap_used,
    clippy::panic,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

mod common;

use common::sim::ycb;
use parry3d_f64::math::Vector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::TriMesh;
use semgrasp_core::grasp::sim::ObjectShape;
use semgrasp_core::grasp::sim::simplify::{SIMPLIFY_ABOVE, collision_surface};
use semgrasp_core::semantics::Mesh;
use std::borrow::Cow;
use std::collections::HashMap;

const TAU: f64 = 1e-4;

/// 1 → 4 subdivision at the edge midpoints (shared between neighbours).
fn subdivide(m: &Mesh) -> Mesh {
    let mut positions = m.positions.clone();
    let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
    let mut at = |a: u32, b: u32, positions: &mut Vec<nalgebra::Point3<f64>>| {
        *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
            positions.push(nalgebra::center(&positions[a as usize], &positions[b as usize]));
            positions.len() as u32 - 1
        })
    };
    let mut triangles = Vec::with_capacity(4 * m.triangles.len());
    for &[a, b, c] in &m.triangles {
        let (ab, bc, ca) = (at(a, b, &mut positions), at(b, c, &mut positions), at(c, a, &mut positions));
        triangles.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
    }
    Mesh { positions, triangles, ..Default::default() }
}

fn trimesh(m: &Mesh) -> TriMesh {
    let v: Vec<Vector> = m.positions.iter().map(|p| Vector::new(p.x, p.y, p.z)).collect();
    TriMesh::new(v, m.triangles.clone()).unwrap()
}

/// The largest distance from `a`'s surface to `b`'s: from `a`'s (referenced) vertices and from its
/// triangles' centroids and edge midpoints.
fn one_way(a: &Mesh, b: &TriMesh) -> f64 {
    let d = |p: nalgebra::Point3<f64>| {
        let q = Vector::new(p.x, p.y, p.z);
        (b.project_local_point(q, false).point - q).length()
    };
    let mut worst = a.triangles.iter().flatten().map(|&v| d(a.positions[v as usize])).fold(0.0, f64::max);
    for t in 0..a.triangles.len() {
        let [p, q, r] = a.triangle_points(t);
        for s in [nalgebra::center(&p, &q), nalgebra::center(&q, &r), nalgebra::center(&r, &p)] {
            worst = worst.max(d(s));
        }
        worst = worst.max(d(nalgebra::Point3::from((p.coords + q.coords + r.coords) / 3.0)));
    }
    worst
}

fn deviation(a: &Mesh, b: &Mesh) -> f64 {
    one_way(a, &trimesh(b)).max(one_way(b, &trimesh(a)))
}

#[test]
fn subdivided_scans_simplify_back_within_the_contact_threshold() {
    for name in ["ycb_006_mustard_bottle", "ycb_003_cracker_box"] {
        let scan = ycb(name);
        let fine = subdivide(&subdivide(&scan));
        assert!(fine.triangles.len() > SIMPLIFY_ABOVE);
        let surface = collision_surface(&fine);
        assert!(matches!(surface, Cow::Owned(_)), "{name}: a 262k-triangle scan is simplified");
        let n = surface.triangles.len();
        let dev = deviation(&surface, &fine);
        println!("{name}: {} → {n} triangles, deviation {:.1} µm", fine.triangles.len(), dev * 1e6);
        assert!(
            n * 4 <= fine.triangles.len(),
            "{name}: {n} triangles for a surface the scan gives with {}",
            scan.triangles.len()
        );
        assert!(dev < TAU, "{name}: the collision surface lies {:.1} µm from the scan", dev * 1e6);
        // Every vertex is one of the scan's.
        let scan_points: std::collections::HashSet<[u64; 3]> =
            fine.positions.iter().map(|p| p.coords.map(f64::to_bits).into()).collect();
        assert!(
            surface
                .positions
                .iter()
                .all(|p| scan_points.contains(&<[u64; 3]>::from(p.coords.map(f64::to_bits))))
        );
        assert!(ObjectShape::new(&fine).unwrap().triangles.len() <= n);
    }
}

#[test]
fn an_open_scan_keeps_its_border_vertices() {
    let fine = subdivide(&subdivide(&ycb("ycb_006_mustard_bottle")));
    // Cut the top off: an open scan whose rim is the border.
    let top = fine.positions.iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max);
    let cut = top - 0.04;
    let open = Mesh {
        triangles: fine
            .triangles
            .iter()
            .copied()
            .filter(|t| t.iter().all(|&v| fine.positions[v as usize].z < cut))
            .collect(),
        ..fine.clone()
    };
    let mut uses: HashMap<(u32, u32), usize> = HashMap::new();
    for t in &open.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *uses.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    let border: std::collections::HashSet<[u64; 3]> = uses
        .iter()
        .filter(|(_, n)| **n == 1)
        .flat_map(|(&(a, b), _)| [a, b])
        .map(|v| open.positions[v as usize].coords.map(f64::to_bits).into())
        .collect();
    assert!(border.len() > 100, "the cut leaves a rim of {} vertices", border.len());
    let surface = collision_surface(&open);
    let kept: std::collections::HashSet<[u64; 3]> =
        surface.positions.iter().map(|p| p.coords.map(f64::to_bits).into()).collect();
    let lost = border.iter().filter(|v| !kept.contains(*v)).count();
    assert_eq!(lost, 0, "{lost} of {} rim vertices moved", border.len());
    let dev = deviation(&surface, &open);
    println!(
        "open: {} → {} triangles, deviation {:.1} µm",
        open.triangles.len(),
        surface.triangles.len(),
        dev * 1e6
    );
    assert!(surface.triangles.len() * 4 < open.triangles.len());
    assert!(dev < TAU);
}

#[test]
fn a_mesh_at_or_below_the_limit_is_used_as_it_is() {
    let scan = ycb("ycb_006_mustard_bottle");
    assert!(scan.triangles.len() <= SIMPLIFY_ABOVE);
    assert!(matches!(collision_surface(&scan), Cow::Borrowed(_)));
    assert_eq!(
        ObjectShape::new(&scan).unwrap().triangles.len(),
        ObjectShape::exact(&scan).unwrap().triangles.len()
    );
}
