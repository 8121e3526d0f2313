//! semgrasp's own GJK (`grasp::sim::gjk`) against analytic distances and parry's f64 queries:
//! the gap interval must hold the true distance, the witness points must lie on the shapes, and
//! overlaps must never be reported as separations.
#![allow(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

mod common;

use common::Rng;
use nalgebra::{Rotation3, Vector3};
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::{self, PointQuery};
use parry3d_f64::shape::{ConvexPolyhedron, Triangle};
use semgrasp_core::grasp::sim::gjk::{Climb, Outcome, Start, Stop, distance, query};
use semgrasp_core::grasp::sim::object::Sphere;
use semgrasp_core::grasp::sim::{ObjectShape, convert};
use semgrasp_core::semantics::{LoadOptions, ObjectModel};

fn v(x: f64, y: f64, z: f64) -> Vector {
    Vector::new(x, y, z)
}

fn separated(o: Outcome) -> (Vector, Vector, f64, f64) {
    match o {
        Outcome::Separated { a, b, lower, upper, .. } => (a, b, lower, upper),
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
            Outcome::Separated { a: pa, b: pb, lower, upper, .. } => {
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

#[test]
fn a_separation_test_stops_at_a_certified_plane_and_never_claims_one_through_an_overlap() {
    // A separation test ends once some plane separates: its lower bound is positive and
    // still below the true distance; an overlapping pair never gets one.
    let mut rng = Rng(23);
    let (mut apart, mut early) = (0, 0);
    for k in 0..2000 {
        let a = random_box(&mut rng);
        let b = random_triangle(&mut rng, 0.03, false).to_vec();
        let full = distance(&a, &b, Vector::ZERO);
        match (query(&a, Climb::Scan, &b, Climb::Scan, Start::Toward(Vector::ZERO), Stop::SEPARATION), full) {
            (Outcome::Separated { lower, upper, .. }, Outcome::Separated { lower: l, upper: u, .. }) => {
                apart += 1;
                assert!(lower > 0.0 && lower <= u + 1e-15, "pair {k}: lower {lower} against [{l}, {u}]");
                assert!(upper >= u - 1e-15, "pair {k}: upper {upper} below the distance {u}");
                early += usize::from(upper - lower > 1e-6);
            }
            (Outcome::Separated { lower, .. }, other) => {
                panic!("pair {k}: separated by {lower} but the full query says {other:?}")
            }
            _ => {}
        }
    }
    assert!(apart > 500, "{apart} separated pairs");
    // Most tests stop long before the interval closes (else it is no cheaper).
    assert!(early > apart / 2, "{early} of {apart} stopped early");
}

/// The YCB mug and its collision geometry.
fn mug() -> (ObjectModel, ObjectShape) {
    let path = semgrasp_testdata::require("objects/ycb_025_mug/textured.obj");
    let m = ObjectModel::load(&path, &LoadOptions { decode_texture: false, ..Default::default() }).unwrap();
    let shape = ObjectShape::new(&m.mesh).unwrap();
    (m, shape)
}

/// Whether `reference` and `got` both separate with the same certified interval: `got`'s
/// lower bound not above `reference`'s distance, its upper bound equal to it. One separating
/// and the other not fails; neither separating is not compared (`false`).
fn same_interval(reference: Outcome, got: Outcome, at: &str) -> bool {
    match (reference, got) {
        (Outcome::Separated { upper: u, .. }, Outcome::Separated { lower, upper, .. }) => {
            assert!(lower <= u + 1e-12, "{at}: lower {lower} above {u}");
            assert!((upper - u).abs() <= 1e-9_f64.max(1e-8 * u), "{at}: {upper} vs {u}");
            true
        }
        (Outcome::Separated { .. }, _) | (_, Outcome::Separated { .. }) => {
            panic!("{at}: {reference:?} vs {got:?}")
        }
        _ => false,
    }
}

#[test]
fn the_climbing_query_gives_the_scanning_answer_on_cluster_hulls() {
    // Cluster hulls of the YCB mug (30–120 vertices) against random boxes around them: the
    // climb on the hull's vertex graph must certify the same interval as the full scan.
    let (_, shape) = mug();
    let mut rng = Rng(31);
    let mut compared = 0;
    for (c, cl) in shape.clusters.iter().enumerate() {
        let Some(h) = &cl.hull else { continue };
        let hull = h.points();
        for k in 0..40 {
            let centre =
                convert::point(&(cl.sphere.center + rng.unit() * cl.sphere.radius * (0.6 + rng.next())));
            let a: Vec<Vector> = random_box(&mut rng).into_iter().map(|p| p + centre).collect();
            let hint = if k % 2 == 0 { Vector::ZERO } else { convert::vec(&rng.unit()) };
            let scan = distance(&a, hull, hint);
            let climb = query(&a, Climb::Scan, hull, Climb::Own(&cl.graph), Start::Toward(hint), Stop::EXACT);
            if same_interval(scan, climb, &format!("cluster {c}, box {k}, scan vs climb")) {
                compared += 1;
            }
        }
    }
    assert!(compared > 400, "{compared} separated pairs compared");
}

#[test]
fn a_placed_piece_climbing_its_own_graph_gives_the_scanning_answer() {
    // A link piece climbs the graph of its hull as built, at whatever pose it is placed: the
    // mug's cluster hulls (30–120 vertices) turned and moved, measured against random boxes
    // near them, with A (the placed hull) climbing and the box scanned, and the other way
    // round against the hull as built. Both must certify the scan's interval, warm or cold.
    let (_, shape) = mug();
    let mut rng = Rng(47);
    let mut compared = 0;
    for (c, cl) in shape.clusters.iter().enumerate() {
        let Some(h) = &cl.hull else { continue };
        for k in 0..20 {
            let turn = Rotation3::new(rng.unit() * (3.0 * rng.next()));
            let shift = convert::vec(&(rng.unit() * 0.05));
            let placed: Vec<Vector> =
                h.points().iter().map(|p| convert::vec(&(turn * convert::to_vec(*p))) + shift).collect();
            let centre = placed.iter().copied().sum::<Vector>() / placed.len() as f64
                + convert::vec(&(rng.unit() * cl.sphere.radius * (0.6 + rng.next())));
            let b: Vec<Vector> = random_box(&mut rng).into_iter().map(|p| p + centre).collect();
            let hint = if k % 2 == 0 { Vector::ZERO } else { convert::vec(&rng.unit()) };
            let scan = distance(&placed, &b, hint);
            let climb =
                query(&placed, Climb::Moved(&cl.graph), &b, Climb::Scan, Start::Toward(hint), Stop::EXACT);
            if same_interval(scan, climb, &format!("cluster {c}, box {k}, placed hull climbing")) {
                compared += 1;
            }
            if let Outcome::Separated { simplex, .. } = climb {
                let warm = query(
                    &placed,
                    Climb::Moved(&cl.graph),
                    &b,
                    Climb::Scan,
                    Start::From(simplex),
                    Stop::EXACT,
                );
                same_interval(scan, warm, &format!("cluster {c}, box {k}, warm"));
            }
        }
    }
    assert!(compared > 200, "{compared} separated pairs compared");
}

#[test]
fn a_warm_started_query_gives_the_cold_answer_after_the_pair_moves() {
    // A box near each mug cluster hull, measured cold; then moved (up to 3 mm and 0.1 rad) and
    // measured again from the first query's simplex: the warm start must certify the interval
    // the cold query finds at the new place. A seed whose indices do not fit the point sets
    // (taken from a larger set) must fall back to a cold start.
    let (_, shape) = mug();
    let mut rng = Rng(47);
    let mut compared = 0;
    for (c, cl) in shape.clusters.iter().enumerate() {
        let Some(h) = &cl.hull else { continue };
        let hull = h.points();
        for k in 0..30 {
            let centre =
                convert::point(&(cl.sphere.center + rng.unit() * cl.sphere.radius * (0.7 + rng.next())));
            let local = random_box(&mut rng);
            let a: Vec<Vector> = local.iter().map(|&p| p + centre).collect();
            let Outcome::Separated { simplex, .. } =
                query(&a, Climb::Scan, hull, Climb::Own(&cl.graph), Start::Toward(Vector::ZERO), Stop::EXACT)
            else {
                continue;
            };
            let turn = Rotation3::from_scaled_axis(rng.unit() * 0.1 * rng.next());
            let shift = centre + convert::vec(&(rng.unit() * 0.003 * rng.next()));
            let moved: Vec<Vector> =
                local.iter().map(|p| convert::vec(&(turn * convert::to_vec(*p))) + shift).collect();
            let cold = query(
                &moved,
                Climb::Scan,
                hull,
                Climb::Own(&cl.graph),
                Start::Toward(Vector::ZERO),
                Stop::EXACT,
            );
            let warm =
                query(&moved, Climb::Scan, hull, Climb::Own(&cl.graph), Start::From(simplex), Stop::EXACT);
            if same_interval(cold, warm, &format!("cluster {c}, box {k}, cold vs warm")) {
                compared += 1;
            }
            // The hull's seed against a triangle: its hull indices mostly fall outside the
            // triangle's three, and where they fit they must still give the answer.
            let tri = [hull[0], hull[1], hull[2]];
            let fresh = distance(&moved, &tri, Vector::ZERO);
            let stale = query(&moved, Climb::Scan, &tri, Climb::Scan, Start::From(simplex), Stop::EXACT);
            if let (Outcome::Separated { upper: u, .. }, Outcome::Separated { upper, .. }) = (fresh, stale) {
                assert!((upper - u).abs() <= 1e-9_f64.max(1e-8 * u), "cluster {c}, box {k}: {upper} vs {u}");
            } else {
                assert_eq!(fresh, stale, "cluster {c}, box {k}");
            }
        }
    }
    assert!(compared > 300, "{compared} separated pairs compared");
}

#[test]
fn the_culled_overlap_test_agrees_with_parrys_on_the_mug() {
    // ObjectShape::overlaps skips only what a certified plane clears, so it must answer as
    // parry's BVH intersection test on the whole mesh, for boxes in, across and off the surface.
    let (m, shape) = mug();
    let mut rng = Rng(37);
    let (mut hits, mut misses) = (0, 0);
    for k in 0..400 {
        let t = (k % 3) as f64 / 3.0;
        let p =
            m.mesh.positions[(rng.next() * m.mesh.positions.len() as f64) as usize % m.mesh.positions.len()];
        let centre = convert::point(&(p + rng.unit() * 0.06 * t));
        let pts: Vec<Vector> = random_box(&mut rng).into_iter().map(|q| q + centre).collect();
        let hull = ConvexPolyhedron::from_convex_hull(&pts).unwrap();
        let local: Vec<nalgebra::Point3<f64>> = pts.iter().map(|q| convert::to_point(*q)).collect();
        let sphere = Sphere::around(local.iter());
        let mut exact = |tri: &Triangle| {
            query::intersection_test(&Pose::IDENTITY, &hull, &Pose::IDENTITY, tri).unwrap().intersecting
        };
        let mut n = 0;
        let ours = shape.overlaps(&pts, &sphere, &mut exact, &mut n);
        let parry = query::intersection_test(&Pose::IDENTITY, &hull, &Pose::IDENTITY, &shape.trimesh)
            .unwrap()
            .intersecting;
        assert_eq!(ours, parry, "box {k} at {centre:?}");
        if ours { hits += 1 } else { misses += 1 }
    }
    assert!(hits > 60 && misses > 60, "{hits} crossing, {misses} clear");
}
