//! semgrasp's own GJK (`grasp::sim::gjk`) against analytic distances and parry's f64 queries:
//! the gap interval must hold the true distance, the witness points must lie on the shapes, and
//! overlaps must never be reported as separations.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use common::Rng;
use nalgebra::{Rotation3, Vector3};
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::{self, PointQuery};
use parry3d_f64::shape::{ConvexPolyhedron, Triangle};
use semgrasp::grasp::sim::gjk::{Outcome, distance};

fn v(x: f64, y: f64, z: f64) -> Vector {
    Vector::new(x, y, z)
}

fn separated(o: Outcome) -> (Vector, Vector, f64, f64) {
    match o {
        Outcome::Separated { a, b, lower, upper } => (a, b, lower, upper),
        other => panic!("expected a separation, got {other:?}"),
    }
}

fn cube(lo: f64, hi: f64) -> Vec<Vector> {
    (0..8)
        .map(|k| {
            let c = |i: u32| if k >> i & 1 == 1 { hi } else { lo };
            v(c(0), c(1), c(2))
        })
        .collect()
}

#[test]
fn point_beside_a_cube_face_edge_and_corner() {
    let a = cube(0.0, 1.0);
    // Face: (2, .5, .5) is 1 from the face x = 1.
    let (pa, _, lo, up) = separated(distance(&a, &[v(2.0, 0.5, 0.5)], Vector::ZERO));
    assert!((up - 1.0).abs() < 1e-12 && (lo - 1.0).abs() < 1e-9, "face: [{lo}, {up}]");
    assert!((pa - v(1.0, 0.5, 0.5)).length() < 1e-12);
    // Edge: (2, 2, .5) is √2 from the edge x = y = 1.
    let (pa, _, _, up) = separated(distance(&a, &[v(2.0, 2.0, 0.5)], v(1.0, 0.0, 0.0)));
    assert!((up - 2f64.sqrt()).abs() < 1e-12 && (pa - v(1.0, 1.0, 0.5)).length() < 1e-12);
    // Corner: (2, 3, -1) is √(1 + 4 + 1) from (1, 1, 0).
    let (pa, _, _, up) = separated(distance(&a, &[v(2.0, 3.0, -1.0)], Vector::ZERO));
    assert!((up - 6f64.sqrt()).abs() < 1e-12 && (pa - v(1.0, 1.0, 0.0)).length() < 1e-12);
}

#[test]
fn skew_segments_meet_at_their_common_perpendicular() {
    let a = [v(-1.0, 0.0, 0.0), v(1.0, 0.0, 0.0)];
    let b = [v(0.3, -1.0, 1.0), v(0.3, 1.0, 1.0)];
    let (pa, pb, lo, up) = separated(distance(&a, &b, Vector::ZERO));
    assert!((up - 1.0).abs() < 1e-12 && (lo - 1.0).abs() < 1e-9);
    assert!((pa - v(0.3, 0.0, 0.0)).length() < 1e-12 && (pb - v(0.3, 0.0, 1.0)).length() < 1e-12);
}

#[test]
fn a_triangle_through_a_box_overlaps_and_one_touching_it_is_at_zero() {
    let a = cube(0.0, 1.0);
    let through = [v(0.5, 0.5, -1.0), v(0.5, 0.5, 2.0), v(3.0, 0.5, 0.5)];
    assert_eq!(distance(&a, &through, Vector::ZERO), Outcome::Overlap);
    // A triangle 1e-7 above the top face: separated by exactly that.
    let above = [v(-1.0, -1.0, 1.0 + 1e-7), v(3.0, -1.0, 1.0 + 1e-7), v(0.5, 3.0, 1.0 + 1e-7)];
    let (_, _, lo, up) = separated(distance(&a, &above, Vector::ZERO));
    assert!((up - 1e-7).abs() < 1e-12 && lo <= 1e-7 + 1e-15 && lo > 0.9e-7, "[{lo}, {up}]");
}

/// A random box (8 vertices) near the origin, a few centimetres in size, as a link piece is.
fn random_box(rng: &mut Rng) -> Vec<Vector> {
    let half = Vector3::new(0.002 + 0.02 * rng.next(), 0.002 + 0.02 * rng.next(), 0.002 + 0.02 * rng.next());
    let rot = Rotation3::new(rng.unit() * std::f64::consts::PI * rng.next());
    let centre = rng.unit() * 0.03 * rng.next();
    (0..8)
        .map(|k| {
            let s = |i: usize| if k >> i & 1 == 1 { 1.0 } else { -1.0 };
            let p = centre + rot * Vector3::new(s(0) * half.x, s(1) * half.y, s(2) * half.z);
            v(p.x, p.y, p.z)
        })
        .collect()
}

fn random_triangle(rng: &mut Rng, spread: f64, flat: bool) -> [Vector; 3] {
    let c = rng.unit() * 0.04 * rng.next();
    let mut pts = [Vector::ZERO; 3];
    for p in &mut pts {
        let mut q = c + rng.unit() * spread * rng.next();
        if flat {
            q.z = c.z;
        }
        *p = v(q.x, q.y, q.z);
    }
    // Every few triangles are needles (two corners almost together).
    if rng.next() < 0.1 {
        pts[2] = pts[1] + v(1e-9, 0.0, 0.0);
    }
    pts
}

/// Compares with parry on many random box–triangle and box–box pairs, separated and
/// overlapping; returns how many were separated.
fn compare(rng: &mut Rng, pairs: usize, flat: bool) -> usize {
    let mut separations = 0;
    for k in 0..pairs {
        let a = random_box(rng);
        let b: Vec<Vector> =
            if k % 3 == 2 { random_box(rng) } else { random_triangle(rng, 0.03, flat).to_vec() };
        let shape_a = ConvexPolyhedron::from_convex_hull(&a).unwrap();
        let truth = if b.len() == 3 {
            let t = Triangle::new(b[0], b[1], b[2]);
            query::distance(&Pose::IDENTITY, &shape_a, &Pose::IDENTITY, &t).unwrap().distance
        } else {
            let shape_b = ConvexPolyhedron::from_convex_hull(&b).unwrap();
            query::distance(&Pose::IDENTITY, &shape_a, &Pose::IDENTITY, &shape_b).unwrap().distance
        };
        match distance(&a, &b, Vector::ZERO) {
            Outcome::Separated { a: pa, b: pb, lower, upper } => {
                separations += 1;
                assert!(truth > 0.0, "pair {k}: separated by [{lower}, {upper}] but parry finds an overlap");
                // parry's answer is a distance between points of the shapes, so an upper bound
                // too (within its own tolerance of the truth): ours may not be looser.
                assert!(lower <= truth + 1e-12, "pair {k}: lower {lower} above parry's {truth}");
                assert!(
                    upper <= truth + 1e-9_f64.max(1e-8 * truth),
                    "pair {k}: upper {upper} above parry's {truth}"
                );
                // The lower bound is the supporting planes' gap along the witness direction.
                let n = (pb - pa) / upper;
                let planes = b.iter().map(|p| p.dot(n)).fold(f64::INFINITY, f64::min)
                    - a.iter().map(|p| p.dot(n)).fold(f64::NEG_INFINITY, f64::max);
                assert!(planes >= lower - 1e-15, "pair {k}: planes {planes} below lower {lower}");
                assert!(upper - lower <= 1e-9_f64.max(1e-8 * upper), "pair {k}: loose [{lower}, {upper}]");
                assert!(((pb - pa).length() - upper).abs() < 1e-15);
                // The witness points lie on their shapes.
                let on_a = shape_a.distance_to_point(&Pose::IDENTITY, pa, true);
                assert!(on_a < 1e-12, "pair {k}: witness {on_a} off A");
            }
            Outcome::Overlap => assert!(truth < 1e-9, "pair {k}: overlap claimed at distance {truth}"),
            Outcome::Failed => panic!("pair {k}: no convergence (parry: {truth})"),
        }
    }
    separations
}

#[test]
fn agrees_with_parry_on_random_box_triangle_and_box_box_pairs() {
    let mut rng = Rng(7);
    let separated = compare(&mut rng, 3000, false);
    // Both kinds must be well represented for the comparison to mean something.
    assert!((900..2900).contains(&separated), "{separated} of 3000 separated");
}

#[test]
fn agrees_with_parry_on_flat_and_needle_triangles() {
    let mut rng = Rng(11);
    let separated = compare(&mut rng, 1500, true);
    assert!((400..1450).contains(&separated), "{separated} of 1500 separated");
}
