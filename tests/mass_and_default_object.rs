//! Mass properties against formulas, and the embedded default mug against its dimensions.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::needless_range_loop,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use nalgebra::{Point3, Vector3};
use semgrasp_core::semantics::default_object::{self as mug, default_model};
use semgrasp_core::semantics::mass::mass_properties;
use semgrasp_core::semantics::topology::edge_report;
use semgrasp_core::semantics::{LoadOptions, shapes};
use std::f64::consts::PI;

#[test]
fn regular_prism_volume_and_inertia_are_exact() {
    // A regular N-gon prism: area A = N R² sin(θ)/2, polar moment J = N R⁴ sin θ (2 + cos θ)/12
    // with θ = 2π/N; Izz = h J, Ixx = Iyy = h J/2 + A h³/12 (per unit density).
    for n in [3usize, 7, 64] {
        let (r, h) = (0.03, 0.11);
        let th = 2.0 * PI / n as f64;
        let a = n as f64 * r * r * th.sin() / 2.0;
        let j = n as f64 * r.powi(4) * th.sin() * (2.0 + th.cos()) / 12.0;
        let m = shapes::cylinder(r, h, n);
        let mp = mass_properties(&m).unwrap();
        assert!((mp.volume - a * h).abs() < 1e-14, "n={n}");
        assert!(mp.center_of_mass.coords.norm() < 1e-14);
        let i = mp.unit_inertia;
        assert!((i[(2, 2)] - h * j).abs() < 1e-12 * h * j, "Izz n={n}");
        let ixx = h * j / 2.0 + a * h.powi(3) / 12.0;
        assert!((i[(0, 0)] - ixx).abs() < 1e-12 * ixx && (i[(1, 1)] - ixx).abs() < 1e-12 * ixx, "Ixx n={n}");
        assert!(i[(0, 1)].abs() < 1e-15 && i[(0, 2)].abs() < 1e-15 && i[(1, 2)].abs() < 1e-15);
    }
}

#[test]
fn cone_centre_of_mass_is_a_quarter_up() {
    let (r, h) = (0.04, 0.1);
    let mp = mass_properties(&shapes::cone(r, h, 512)).unwrap();
    let want_v = PI * r * r * h / 3.0;
    assert!((mp.volume - want_v).abs() < 1e-4 * want_v);
    assert!((mp.center_of_mass - Point3::new(0.0, 0.0, h / 4.0)).norm() < 1e-12);
    // Izz = 3/10 m r² for a solid cone.
    let izz = 0.3 * want_v * r * r;
    assert!((mp.unit_inertia[(2, 2)] - izz).abs() < 1e-3 * izz);
}

#[test]
fn results_do_not_drift_far_from_the_origin() {
    // A scan a kilometre from its origin: accumulating about the centroid keeps precision.
    let mut m = shapes::cuboid(Vector3::new(0.05, 0.03, 0.02));
    let base = mass_properties(&m).unwrap();
    m.positions.iter_mut().for_each(|p| *p += Vector3::new(1000.0, -1000.0, 500.0));
    let far = mass_properties(&m).unwrap();
    assert!((far.volume - base.volume).abs() < 1e-9 * base.volume);
    assert!((far.unit_inertia - base.unit_inertia).norm() < 1e-7 * base.unit_inertia.norm());
}

#[test]
fn default_mug_is_watertight_with_its_designed_volume() {
    let m = default_model(&LoadOptions::default()).unwrap();
    assert!(edge_report(&m.mesh).watertight());
    assert!(m.properties.watertight);
    // Body: a revolved wall and bottom, exact up to the polygon's area factor.
    let n = mug::SEGMENTS as f64;
    let factor = n * (2.0 * PI / n).sin() / (2.0 * PI);
    let body = PI
        * (mug::RADIUS.powi(2) * mug::HEIGHT
            - (mug::RADIUS - mug::WALL).powi(2) * (mug::HEIGHT - mug::BOTTOM));
    // Handle: a half torus (Pappus) plus two stubs, 24-gon tube; its ends overlap the wall by
    // a sliver the divergence theorem counts twice.
    let tube = 24.0 * (2.0 * PI / 24.0).sin() / (2.0 * PI);
    let handle = PI * mug::HANDLE_TUBE.powi(2) * (PI * mug::HANDLE_RADIUS + 2.0 * mug::HANDLE_STUB) * tube;
    let want = body * factor + handle;
    let v = m.properties.volume.unwrap();
    assert!((v - want).abs() < 3e-3 * want, "{v} vs {want}");
    // The handle is on +x: the centre of mass moves that way, and stays on the xz plane.
    let c = m.properties.center_of_mass;
    assert!(c.x > 0.002 && c.y.abs() < 1e-9);
    // It stands on its bottom and on its rim with the disk solid angles' share between them.
    let planes = &m.properties.stable_planes;
    assert!(planes.iter().any(|p| p.normal.z < -0.999));
    assert!(planes.iter().any(|p| p.normal.z > 0.999));
    let tex = m.texture.as_ref().unwrap();
    // Texture v = 0.625 (mid band) at u on a disc centre is red; between discs blue.
    let px = |u: f64, v: f64| *tex.image.get_pixel((u * 1024.0) as u32, ((1.0 - v) * 512.0) as u32);
    assert_eq!(px(0.5 / 12.0, 0.625).0, [200, 40, 40, 255]);
    assert_eq!(px(1.0 / 12.0, 0.625).0, [40, 70, 160, 255]);
    assert_eq!(m.mesh.uvs.len(), 3 * m.mesh.triangles.len());
}
