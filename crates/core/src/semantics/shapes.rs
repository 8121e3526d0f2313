//! Closed triangle meshes of analytic shapes (boxes, prisms, cylinders, cones, spheres).
//!
//! In: dimensions in metres. Out: watertight, outward-wound [`Mesh`]es centred at the origin
//! (axes along z). Used by the Inventor reader for its primitives, by the default object and
//! by the analytic tests.

use super::Mesh;
use nalgebra::{Point3, Vector3};
use std::f64::consts::PI;

/// A box with the given half extents.
pub fn cuboid(h: Vector3<f64>) -> Mesh {
    let polygon = [(-h.x, -h.y), (h.x, -h.y), (h.x, h.y), (-h.x, h.y)];
    let mut m = prism(&polygon, 2.0 * h.z);
    for p in &mut m.positions {
        p.z -= h.z;
    }
    m
}

/// A right prism over a counter-clockwise convex or star-shaped polygon, from z = 0 to
/// z = `height`.
pub fn prism(polygon: &[(f64, f64)], height: f64) -> Mesh {
    let n = polygon.len() as u32;
    let mut m = Mesh::default();
    for &z in &[0.0, height] {
        for &(x, y) in polygon {
            m.positions.push(Point3::new(x, y, z));
        }
    }
    let (cx, cy) = polygon.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let c = (cx / n as f64, cy / n as f64);
    m.positions.push(Point3::new(c.0, c.1, 0.0));
    m.positions.push(Point3::new(c.0, c.1, height));
    let (cb, ct) = (2 * n, 2 * n + 1);
    for i in 0..n {
        let j = (i + 1) % n;
        m.triangles.push([i, j, n + j]);
        m.triangles.push([i, n + j, n + i]);
        m.triangles.push([cb, j, i]);
        m.triangles.push([ct, n + i, n + j]);
    }
    m
}

/// A regular `segments`-gon of circumradius `radius`, counter-clockwise.
pub fn regular_polygon(radius: f64, segments: usize) -> Vec<(f64, f64)> {
    (0..segments)
        .map(|i| {
            let a = 2.0 * PI * i as f64 / segments as f64;
            (radius * a.cos(), radius * a.sin())
        })
        .collect()
}

/// A cylinder of radius `r` from z = −h/2 to z = h/2 with `segments` sides.
pub fn cylinder(r: f64, h: f64, segments: usize) -> Mesh {
    let mut m = prism(&regular_polygon(r, segments), h);
    for p in &mut m.positions {
        p.z -= h / 2.0;
    }
    m
}

/// A cone of base radius `r`, base at z = 0, apex at z = `h`, with `segments` sides.
pub fn cone(r: f64, h: f64, segments: usize) -> Mesh {
    let mut m = Mesh::default();
    let n = segments as u32;
    for (x, y) in regular_polygon(r, segments) {
        m.positions.push(Point3::new(x, y, 0.0));
    }
    m.positions.push(Point3::new(0.0, 0.0, 0.0));
    m.positions.push(Point3::new(0.0, 0.0, h));
    for i in 0..n {
        let j = (i + 1) % n;
        m.triangles.push([n, j, i]);
        m.triangles.push([i, j, n + 1]);
    }
    m
}

/// A sphere of radius `r`: an icosahedron subdivided `levels` times, projected onto the sphere.
pub fn icosphere(r: f64, levels: usize) -> Mesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut pts: Vec<Vector3<f64>> = [
        (-1., t, 0.),
        (1., t, 0.),
        (-1., -t, 0.),
        (1., -t, 0.),
        (0., -1., t),
        (0., 1., t),
        (0., -1., -t),
        (0., 1., -t),
        (t, 0., -1.),
        (t, 0., 1.),
        (-t, 0., -1.),
        (-t, 0., 1.),
    ]
    .iter()
    .map(|&(x, y, z)| Vector3::new(x, y, z).normalize())
    .collect();
    let mut tris: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid = std::collections::HashMap::new();
        let mut next = Vec::with_capacity(tris.len() * 4);
        let mut midpoint = |a: u32, b: u32, pts: &mut Vec<Vector3<f64>>| -> u32 {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                pts.push(((pts[a as usize] + pts[b as usize]) * 0.5).normalize());
                (pts.len() - 1) as u32
            })
        };
        for [a, b, c] in tris {
            let ab = midpoint(a, b, &mut pts);
            let bc = midpoint(b, c, &mut pts);
            let ca = midpoint(c, a, &mut pts);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        tris = next;
    }
    Mesh {
        positions: pts.iter().map(|p| Point3::from(p * r)).collect(),
        triangles: tris,
        ..Default::default()
    }
}
