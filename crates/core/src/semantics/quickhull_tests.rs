//! Quickhull's unit tests: exact convexity and closure on cubes, cylinders and flat sets.
use super::*;

fn check_convex(p: &[Point3<f64>], tris: &[[u32; 3]]) {
    // Every input point is on or inside every face's plane (exact).
    for t in tris {
        let [a, b, cc] = t.map(|i| c(&p[i as usize]));
        for q in p {
            assert!(orient3d(a, b, cc, c(q)) >= 0.0, "a point is outside face {t:?}");
        }
    }
    // Closed: every directed edge has its twin.
    let mut edges = std::collections::HashSet::new();
    for t in tris {
        for k in 0..3 {
            assert!(edges.insert((t[k], t[(k + 1) % 3])), "edge used twice");
        }
    }
    for &(a, b) in &edges {
        assert!(edges.contains(&(b, a)), "open edge {a}-{b}");
    }
}

/// The neighbour across edge a→b holds the edge b→a.
fn check_neighbors(t: &[[u32; 3]], n: &[[u32; 3]]) {
    for (i, tri) in t.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            let other = t[n[i][k] as usize];
            assert!((0..3).any(|j| other[j] == b && other[(j + 1) % 3] == a), "triangle {i} edge {k}");
        }
    }
}

#[test]
fn cube_with_interior_and_face_points() {
    let mut p = Vec::new();
    for i in 0..27 {
        p.push(Point3::new((i % 3) as f64, ((i / 3) % 3) as f64, (i / 9) as f64));
    }
    let Output { vertices: v, triangles: t, neighbors } = quickhull(&p).unwrap();
    check_convex(&p, &t);
    check_neighbors(&t, &neighbors);
    // Only the 8 corners are needed; coplanar face and edge points are not vertices.
    assert_eq!(v.len(), 8, "{v:?}");
    assert_eq!(t.len(), 12);
}

#[test]
fn finely_segmented_cylinder_caps() {
    let n = 2000;
    let mut p = Vec::new();
    for z in [0.0, 0.06] {
        for i in 0..n {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            p.push(Point3::new(0.04 * a.cos(), 0.04 * a.sin(), z));
        }
        p.push(Point3::new(0.0, 0.0, z));
    }
    let Output { vertices: v, triangles: t, neighbors } = quickhull(&p).unwrap();
    check_convex(&p, &t);
    check_neighbors(&t, &neighbors);
    assert_eq!(v.len(), 2 * n, "every rim point is a vertex, the cap centres are not");
    assert_eq!(t.len(), 2 * (2 * n) - 4, "Euler: a closed triangulated sphere with V vertices");
}

#[test]
fn flat_and_collinear_points_are_degenerate() {
    let flat: Vec<_> = (0..10).map(|i| Point3::new(i as f64, (i * i) as f64, 0.0)).collect();
    assert_eq!(quickhull(&flat).err(), Some(QuickhullError::Degenerate));
    let line: Vec<_> = (0..10).map(|i| Point3::new(i as f64, 2.0 * i as f64, 0.0)).collect();
    assert_eq!(quickhull(&line).err(), Some(QuickhullError::Degenerate));
}
