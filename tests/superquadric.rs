//! Superquadric fitting and decomposition against known shapes and the YCB scans.
#![allow(
    clippy::unwrap_used,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

mod common;

use common::Rng;
use nalgebra::{Isometry3, Point3, Vector3};
use semgrasp_core::grasp::superquadric::distance::surface_distance;
use semgrasp_core::grasp::superquadric::sample::even_surface;
use semgrasp_core::grasp::superquadric::{DecomposeOptions, FitOptions, Superquadric, decompose_mesh, fit};
use semgrasp_core::semantics::{LoadOptions, ObjectModel};

/// Random sizes 2–8 cm, exponents 0.1–1.0 (convex shapes, as household objects are; pinched
/// shapes with ε > 1 are fitted less reliably), random pose.
fn random_sq(rng: &mut Rng) -> Superquadric {
    let size = [0.02 + 0.06 * rng.next(), 0.02 + 0.06 * rng.next(), 0.02 + 0.06 * rng.next()];
    let pose = Isometry3::new(
        Vector3::new(rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.5) * 0.2,
        rng.unit() * (std::f64::consts::PI * rng.next()),
    );
    Superquadric { size, eps1: 0.1 + 0.9 * rng.next(), eps2: 0.1 + 0.9 * rng.next(), pose }
}

/// Mean radial distance of `a`'s clean surface samples to `b`, both ways.
fn two_way(a: &Superquadric, b: &Superquadric) -> f64 {
    let ab: f64 = even_surface(a, 300, &[], 3).iter().map(|(p, _)| b.radial_distance(p)).sum::<f64>() / 300.0;
    let ba: f64 = even_surface(b, 300, &[], 3).iter().map(|(p, _)| a.radial_distance(p)).sum::<f64>() / 300.0;
    (ab + ba) / 2.0
}

/// The fitted frame's axis `i` matched to the true frame's axis with the largest |cosine|.
fn matched(truth: &Superquadric, got: &Superquadric) -> [usize; 3] {
    let rt = truth.pose.rotation.to_rotation_matrix();
    let rg = got.pose.rotation.to_rotation_matrix();
    [0, 1, 2].map(|i| {
        (0..3)
            .max_by(|&a, &b| {
                let ca = rg.matrix().column(i).dot(&rt.matrix().column(a)).abs();
                let cb = rg.matrix().column(i).dot(&rt.matrix().column(b)).abs();
                ca.total_cmp(&cb)
            })
            .unwrap()
    })
}

#[test]
fn recovers_random_superquadrics_under_noise_and_outliers() {
    let mut rng = Rng(11);
    for case in 0..24 {
        let truth = random_sq(&mut rng);
        let mean_size = truth.size.iter().sum::<f64>() / 3.0;
        let sigma = 0.01 * mean_size;
        let mut pts: Vec<Point3<f64>> = even_surface(&truth, 900, &[], case)
            .into_iter()
            .map(|(p, _)| p + Vector3::new(gauss(&mut rng), gauss(&mut rng), gauss(&mut rng)) * sigma)
            .collect();
        // 10 % outliers, uniform in a box 1.5 times the superquadric's.
        let n_out = pts.len() / 9;
        for _ in 0..n_out {
            let l = Point3::new(
                (2.0 * rng.next() - 1.0) * truth.size[0] * 1.5,
                (2.0 * rng.next() - 1.0) * truth.size[1] * 1.5,
                (2.0 * rng.next() - 1.0) * truth.size[2] * 1.5,
            );
            pts.push(truth.pose * l);
        }
        let f = fit(&pts, &FitOptions::default()).unwrap();
        let got = &f.sq;
        let centre = (got.pose.translation.vector - truth.pose.translation.vector).norm();
        let dist = two_way(&truth, got);
        let m = matched(&truth, got);
        let mut report = format!(
            "case {case}: truth {:?} e {:.2} {:.2}; got {:?} e {:.2} {:.2}; centre {:.2} mm, surface {:.2} mm, axes {m:?}",
            truth.size.map(|s| (s * 1e3).round()),
            truth.eps1,
            truth.eps2,
            got.size.map(|s| (s * 1e3).round()),
            got.eps1,
            got.eps2,
            centre * 1e3,
            dist * 1e3
        );
        report.push_str(&format!(", {} iterations", f.iterations));
        println!("{report}");
        assert!(centre < 0.03 * mean_size, "{report}");
        assert!(dist < 0.03 * mean_size, "{report}");
        // Sizes match axis by axis.
        for (i, &t) in m.iter().enumerate() {
            let rel = (got.size[i] - truth.size[t]).abs() / truth.size[t];
            assert!(rel < 0.08, "size {i}: {report}");
        }
        // With the z axes matched, both exponents are recovered; with another axis as z the
        // shape is the same only when the true exponents are close, and then both match them.
        if m[2] == 2 {
            assert!((got.eps1 - truth.eps1).abs() < 0.15 && (got.eps2 - truth.eps2).abs() < 0.15, "{report}");
        } else {
            assert!((truth.eps1 - truth.eps2).abs() < 0.3, "{report}");
        }
    }
}

fn gauss(rng: &mut Rng) -> f64 {
    let (u, v) = (1.0 - rng.next(), rng.next());
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

fn ycb(name: &str) -> ObjectModel {
    let path = semgrasp_testdata::require(&format!("objects/{name}/textured.obj"));
    ObjectModel::load(&path, &LoadOptions { decode_texture: false, ..Default::default() }).unwrap()
}

#[test]
fn ycb_box_can_and_bottle_are_covered_within_two_millimetres() {
    for name in ["ycb_003_cracker_box", "ycb_005_tomato_soup_can", "ycb_006_mustard_bottle"] {
        let m = ycb(name);
        let d = decompose_mesh(&m.mesh, &DecomposeOptions::default()).unwrap();
        let parts: Vec<Superquadric> = d.parts.iter().map(|p| p.sq.clone()).collect();
        let s = surface_distance(&m.mesh, &parts, 4000, 5).unwrap();
        println!(
            "{name}: {} parts, {} nodes, fit error {:.2} mm, mesh→sq {:.2} mm, sq→mesh {:.2} mm, mean {:.2} mm, {:.1} ms",
            d.parts.len(),
            d.nodes.len(),
            d.error * 1e3,
            s.mesh_to_parts * 1e3,
            s.parts_to_mesh * 1e3,
            s.mean * 1e3,
            d.seconds * 1e3
        );
        assert!(s.mean < 2e-3, "{name}: {s:?}");
    }
}

#[test]
fn the_mug_splits_into_body_and_handle() {
    let m = ycb("ycb_025_mug");
    let opts = DecomposeOptions::default();
    let pts = semgrasp_core::grasp::superquadric::sample::mesh_points(&m.mesh, opts.points, opts.seed);
    let d = semgrasp_core::grasp::superquadric::decompose(&pts, &opts).unwrap();
    // The handle box, from the mesh alone: the body's vertical axis through the median x, y of
    // the vertices (the handle holds few of them), the handle on the side of the vertex
    // farthest from it, beyond the 90th percentile of the vertices' distances from the axis
    // (the body wall) plus 5 mm.
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let v = &m.mesh.positions;
    let c =
        Vector3::new(median(v.iter().map(|p| p.x).collect()), median(v.iter().map(|p| p.y).collect()), 0.0);
    let radial = |p: &Point3<f64>| Vector3::new(p.x - c.x, p.y - c.y, 0.0);
    let far = v.iter().max_by(|a, b| radial(a).norm().total_cmp(&radial(b).norm())).unwrap();
    let dir = radial(far).normalize();
    let mut r: Vec<f64> = v.iter().map(|p| radial(p).norm()).collect();
    r.sort_by(f64::total_cmp);
    let wall = r[r.len() * 9 / 10];
    let in_handle = |p: &Point3<f64>| radial(p).dot(&dir) > wall + 0.005;
    let mut best = (0.0, 0);
    for (k, part) in d.parts.iter().enumerate() {
        let mine: Vec<&Point3<f64>> =
            pts.iter().zip(&d.labels).filter(|(_, l)| **l == k).map(|(p, _)| p).collect();
        let inside = mine.iter().filter(|p| in_handle(p)).count() as f64 / mine.len().max(1) as f64;
        println!(
            "part {k}: {} points, {:.0} % in the handle box, error {:.2} mm",
            part.points,
            inside * 100.0,
            part.error * 1e3
        );
        assert_eq!(mine.len(), part.points);
        if inside > best.0 {
            best = (inside, k);
        }
    }
    assert!(d.parts.len() >= 2, "{} parts", d.parts.len());
    assert!(best.0 >= 0.8, "no part is mostly handle: best {:.0} %", best.0 * 100.0);
    // And the rest is the body: the other parts hold the points outside the handle box.
    let body = pts.iter().zip(&d.labels).filter(|(p, l)| **l != best.1 && !in_handle(p)).count();
    assert!(body as f64 > 0.85 * pts.len() as f64, "{body} body points");
}
