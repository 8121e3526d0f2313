//! Stable planes against analytic solid angles and an independent Monte-Carlo simulation.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::needless_range_loop,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use nalgebra::{Point3, Vector3};
use semgrasp_core::semantics::Mesh;
use semgrasp_core::semantics::hull::ConvexHull;
use semgrasp_core::semantics::mass::mass_properties;
use semgrasp_core::semantics::shapes;
use semgrasp_core::semantics::stable::{PlaneKind, StableOptions, StablePlane, stable_planes};
use std::f64::consts::PI;

fn planes_of(mesh: &Mesh) -> Vec<StablePlane> {
    let com = mass_properties(mesh).unwrap().center_of_mass;
    let hull = ConvexHull::new(&mesh.positions).unwrap();
    stable_planes(&hull, com, &StableOptions::default())
}

/// Solid angle of a rectangle with half sides a, b seen from distance d on its axis.
fn rect_solid_angle(a: f64, b: f64, d: f64) -> f64 {
    4.0 * (a * b / ((a * a + d * d) * (b * b + d * d)).sqrt()).asin()
}

/// Solid angle of a disk of radius r seen from distance h on its axis.
fn disk_solid_angle(r: f64, h: f64) -> f64 {
    2.0 * PI * (1.0 - h / (h * h + r * r).sqrt())
}

fn find(planes: &[StablePlane], n: Vector3<f64>, deg: f64) -> &StablePlane {
    planes
        .iter()
        .find(|p| p.normal.dot(&n) > deg.to_radians().cos())
        .unwrap_or_else(|| panic!("no plane with normal {n:?} in {planes:#?}"))
}

#[test]
fn non_cubic_box_faces_have_their_solid_angle() {
    let h = Vector3::new(0.05, 0.03, 0.015);
    let planes = planes_of(&shapes::cuboid(h));
    assert_eq!(planes.len(), 6);
    let total: f64 = planes.iter().map(|p| p.probability).sum();
    assert!((total - 1.0).abs() < 1e-12);
    for i in 0..3 {
        let (a, b) = (h[(i + 1) % 3], h[(i + 2) % 3]);
        let want = rect_solid_angle(a, b, h[i]) / (4.0 * PI);
        for s in [1.0, -1.0] {
            let mut n = Vector3::zeros();
            n[i] = s;
            let p = find(&planes, n, 0.01);
            assert_eq!(p.kind, PlaneKind::Facet);
            assert!((p.probability - want).abs() < 1e-12, "face {i}{s}: {} vs {want}", p.probability);
            assert!((p.margin - a.min(b)).abs() < 1e-12, "margin {}", p.margin);
            assert!((p.point - Point3::from(n * h[i])).norm() < 1e-12);
        }
    }
    // Sorted by probability: the two largest faces (normal ±z) first.
    assert!(planes[0].normal.z.abs() > 0.999 && planes[1].normal.z.abs() > 0.999);
}

#[test]
fn cylinder_caps_and_one_rolling_side() {
    let (r, h) = (0.03, 0.08);
    // 128 sides are 2.8° apart: each side stays its own facet (merging starts below 2°).
    let planes = planes_of(&shapes::cylinder(r, h, 128));
    assert_eq!(planes.len(), 3, "{planes:#?}");
    let cap = disk_solid_angle(r, h / 2.0) / (4.0 * PI);
    for s in [1.0, -1.0] {
        let p = find(&planes, Vector3::z() * s, 0.01);
        assert!((p.probability - cap).abs() < 2e-3 * cap, "cap {} vs {cap}", p.probability);
    }
    let side = planes.iter().find(|p| p.kind == PlaneKind::Rolling).expect("rolling side");
    assert_eq!(side.members, 128);
    assert!(side.axis.unwrap().z.abs() > 1.0 - 1e-9);
    assert!((side.probability - (1.0 - 2.0 * cap)).abs() < 4e-3 * cap);
}

#[test]
fn sphere_is_one_family_of_all_directions() {
    let planes = planes_of(&shapes::icosphere(0.033, 4));
    assert_eq!(planes.len(), 1, "{}", planes.len());
    assert_eq!(planes[0].kind, PlaneKind::Rolling);
    assert!(planes[0].axis.is_none());
    assert!((planes[0].probability - 1.0).abs() < 1e-12);
    // 5120 triangles, a few degrees apart, merged into facets within 2° of their seeds.
    assert!(planes[0].members > 1000, "{}", planes[0].members);
}

#[test]
fn cone_base_and_rolling_side() {
    let (r, h) = (0.03, 0.09);
    let planes = planes_of(&shapes::cone(r, h, 256));
    assert_eq!(planes.len(), 2, "{planes:#?}");
    // The centre of mass of a cone is a quarter of the height above the base.
    let base = find(&planes, -Vector3::z(), 0.01);
    let want = disk_solid_angle(r, h / 4.0) / (4.0 * PI);
    assert!((base.probability - want).abs() < 2e-3 * want, "{} vs {want}", base.probability);
    let side = planes.iter().find(|p| p.kind == PlaneKind::Rolling).expect("rolling side");
    assert!(side.axis.unwrap().z.abs() > 1.0 - 1e-9);
    // The side normals make the cone's half angle with the base plane.
    let tilt = side.normal.z;
    assert!((tilt - (r / (r * r + h * h).sqrt())).abs() < 1e-3, "{tilt}");
}

#[test]
fn twelve_sided_prism_keeps_twelve_sides() {
    let (rc, h) = (0.04, 0.05);
    let m = shapes::prism(&shapes::regular_polygon(rc, 12), h);
    let planes = planes_of(&m);
    assert_eq!(planes.len(), 14, "{planes:#?}");
    assert!(planes.iter().all(|p| p.kind == PlaneKind::Facet));
    let apothem = rc * (PI / 12.0).cos();
    let side = rect_solid_angle(rc * (PI / 12.0).sin(), h / 2.0, apothem) / (4.0 * PI);
    let sides: Vec<&StablePlane> = planes.iter().filter(|p| p.normal.z.abs() < 1e-9).collect();
    assert_eq!(sides.len(), 12);
    for p in &sides {
        assert!((p.probability - side).abs() < 1e-12, "{} vs {side}", p.probability);
    }
    let cap = (1.0 - 12.0 * side) / 2.0;
    assert!((find(&planes, Vector3::z(), 0.01).probability - cap).abs() < 1e-12);
}

#[test]
fn facets_two_degrees_apart_stay_apart_and_closer_ones_merge() {
    // A box whose +z face is a shallow roof: two halves tilted by ±t about the y axis.
    for (t_deg, want_top_planes) in [(0.5, 1usize), (1.5, 2)] {
        let t = f64::to_radians(t_deg);
        let (a, b, c) = (0.05, 0.03, 0.02);
        let ridge = c + a * t.tan();
        let pts = [
            Point3::new(-a, -b, -c),
            Point3::new(a, -b, -c),
            Point3::new(a, b, -c),
            Point3::new(-a, b, -c),
            Point3::new(-a, -b, c),
            Point3::new(a, -b, c),
            Point3::new(a, b, c),
            Point3::new(-a, b, c),
            Point3::new(0.0, -b, ridge),
            Point3::new(0.0, b, ridge),
        ];
        let hull = ConvexHull::new(&pts).unwrap();
        let fs = hull.facets(2f64.to_radians());
        let tops = fs.facets.iter().filter(|f| f.normal.z > 0.9).count();
        // The roof halves differ by 2t: 1° merges, 3° stays apart.
        assert_eq!(tops, want_top_planes, "tilt {t_deg}°");
    }
}

#[derive(serde::Deserialize)]
struct McRest {
    normal: [f64; 3],
    probability: f64,
}
#[derive(serde::Deserialize)]
struct McCase {
    name: String,
    vertices: Vec<[f64; 3]>,
    center_of_mass: [f64; 3],
    samples: usize,
    rest: Vec<McRest>,
}
#[derive(serde::Deserialize)]
struct McDoc {
    cases: Vec<McCase>,
}

#[test]
fn toppling_shapes_match_the_monte_carlo_reference() {
    // tests/data/stable_planes_mc.json comes from scripts/mc_stable_planes.py (see its header).
    let doc: McDoc =
        serde_json::from_str(include_str!("data/stable_planes_mc.json")).expect("reference data");
    assert_eq!(doc.cases.len(), 3);
    for case in &doc.cases {
        let pts: Vec<Point3<f64>> = case.vertices.iter().map(|v| Point3::new(v[0], v[1], v[2])).collect();
        let hull = ConvexHull::new(&pts).unwrap();
        let c = case.center_of_mass;
        let com = Point3::new(c[0], c[1], c[2]);
        // The centroid the script computed is the one our divergence theorem gives.
        let mp = mass_properties(&hull.to_mesh()).unwrap();
        assert!((mp.center_of_mass - com).norm() < 1e-12, "{}", case.name);
        let planes = stable_planes(&hull, com, &StableOptions::default());
        let total: f64 = planes.iter().map(|p| p.probability).sum();
        assert!((total - 1.0).abs() < 1e-9);
        assert_eq!(planes.len(), case.rest.len(), "{}: {planes:#?}", case.name);
        for r in &case.rest {
            let n = Vector3::new(r.normal[0], r.normal[1], r.normal[2]);
            let p = find(&planes, n, 0.5);
            let sigma = (r.probability * (1.0 - r.probability) / case.samples as f64).sqrt();
            let tol = 4.0 * sigma + 1e-3;
            assert!(
                (p.probability - r.probability).abs() < tol,
                "{}: plane {n:?}: {} vs Monte-Carlo {} (tolerance {tol})",
                case.name,
                p.probability,
                r.probability
            );
        }
    }
}
