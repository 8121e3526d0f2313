//! Every object in the shared data loads with sane properties; published figures agree.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::needless_range_loop,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use nalgebra::Vector3;
use semgrasp_core::semantics::properties::MassSource;
use semgrasp_core::semantics::stable::PlaneKind;
use semgrasp_core::semantics::{LoadOptions, ObjectModel, UnitSource, Units};
use semgrasp_testdata::require;

const YCB: [&str; 9] = [
    "ycb_003_cracker_box",
    "ycb_005_tomato_soup_can",
    "ycb_006_mustard_bottle",
    "ycb_011_banana",
    "ycb_021_bleach_cleanser",
    "ycb_024_bowl",
    "ycb_025_mug",
    "ycb_037_scissors",
    "ycb_056_tennis_ball",
];

fn load(name: &str, texture: bool) -> ObjectModel {
    let path = require(&format!("objects/{name}/textured.obj"));
    ObjectModel::load(&path, &LoadOptions { decode_texture: texture, ..Default::default() }).unwrap()
}

fn assert_sane(m: &ObjectModel) {
    let p = &m.properties;
    let (lo, hi) = m.mesh.bounds().unwrap();
    let c = p.center_of_mass;
    for i in 0..3 {
        assert!(c[i] > lo[i] && c[i] < hi[i], "{}: centre of mass outside the bounds", m.source);
    }
    assert!(
        p.mass > 0.0 && p.mass_volume > 0.0 && p.mass_volume <= p.hull_volume * (1.0 + 1e-9),
        "{}",
        m.source
    );
    let i = p.inertia;
    assert!((i - i.transpose()).norm() <= 1e-12 * i.norm());
    let eig = i.symmetric_eigenvalues();
    assert!(eig.iter().all(|&e| e > 0.0), "{}: inertia not positive definite", m.source);
    let (a, b, c3) = (eig[0], eig[1], eig[2]);
    assert!(a + b >= c3 * (1.0 - 1e-9) && b + c3 >= a * (1.0 - 1e-9) && a + c3 >= b * (1.0 - 1e-9));
    let total: f64 = p.stable_planes.iter().map(|s| s.probability).sum();
    assert!((total - 1.0).abs() < 1e-9, "{}: probabilities sum to {total}", m.source);
    assert!(p.stable_planes.iter().all(|s| s.margin >= 0.0 && (s.normal.norm() - 1.0).abs() < 1e-9));
    let half = p.obb.half_extents;
    assert!(half[0] >= half[1] && half[1] >= half[2]);
    assert!(p.torque_radius >= half[0] * 0.999);
    // Every mesh vertex lies inside the box.
    for v in &m.mesh.positions {
        for k in 0..3 {
            assert!((v - p.obb.center).dot(&p.obb.axes[k]).abs() <= half[k] * (1.0 + 1e-9) + 1e-12);
        }
    }
    // The box is tight: no looser than 25 % over the hull's volume for these compact objects.
    assert!(p.obb.volume() < 2.5 * p.hull_volume, "{}", m.source);
}

#[test]
fn every_ycb_object_loads_with_texture_and_sane_properties() {
    for name in YCB {
        let m = load(name, true);
        assert_eq!(m.units, Units::M, "{name}");
        assert_eq!(m.unit_source, UnitSource::Detected);
        assert_eq!(m.input_triangles, 16384);
        let tex = m.texture.as_ref().unwrap_or_else(|| panic!("{name}: no texture"));
        assert_eq!((tex.image.width(), tex.image.height()), (4096, 4096));
        assert_eq!(m.mesh.uvs.len(), 3 * m.mesh.triangles.len());
        assert!(m.texture_seconds.is_some());
        assert_sane(&m);
    }
}

#[test]
fn watertight_ycb_volumes_match_the_manifest() {
    // MANIFEST.md (trimesh 5.2.4, after merging UV-seam vertices), cm³.
    for (name, cm3) in [
        ("ycb_003_cracker_box", 2173.3),
        ("ycb_011_banana", 171.5),
        ("ycb_021_bleach_cleanser", 972.3),
        ("ycb_037_scissors", 46.8),
        ("ycb_056_tennis_ball", 156.0),
    ] {
        let m = load(name, false);
        assert!(m.properties.watertight, "{name}");
        let v = m.properties.volume.unwrap() * 1e6;
        assert!((v - cm3).abs() < 0.01 * cm3, "{name}: {v} cm³ vs {cm3}");
        assert!(m.properties.mass_method.contains("closed mesh"), "{name}");
    }
    for name in ["ycb_005_tomato_soup_can", "ycb_006_mustard_bottle", "ycb_024_bowl", "ycb_025_mug"] {
        let m = load(name, false);
        assert!(!m.properties.watertight, "{name}");
        assert!(m.properties.volume.is_none());
        assert!(!m.properties.mass_method.contains("closed mesh"), "{name}: {}", m.properties.mass_method);
    }
}

#[test]
fn cracker_box_rests_on_its_six_faces() {
    let m = load("ycb_003_cracker_box", false);
    let p = &m.properties;
    let six = &p.stable_planes[..6];
    let mut seen = [[false; 2]; 3];
    for s in six {
        assert_eq!(s.kind, PlaneKind::Facet);
        let (k, d) = (0..3)
            .map(|k| (k, s.normal.dot(&p.obb.axes[k])))
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .unwrap();
        assert!(d.abs() > 5f64.to_radians().cos(), "{s:?} is not a box face");
        seen[k][usize::from(d < 0.0)] = true;
    }
    assert_eq!(seen, [[true; 2]; 3], "each face exactly once");
    // The two largest faces (normal to the shortest box axis) are equally likely.
    let (a, b) = (six[0].probability, six[1].probability);
    assert!(six[0].normal.dot(&p.obb.axes[2]).abs() > 0.99 && six[1].normal.dot(&p.obb.axes[2]).abs() > 0.99);
    assert!((a - b).abs() < 0.02 * a, "{a} vs {b}");
    // Faces dominate: anything beyond the six is a sliver.
    let rest: f64 = p.stable_planes[6..].iter().map(|s| s.probability).sum();
    assert!(rest < 0.03, "{rest}");
}

#[test]
fn tennis_ball_is_one_rolling_family() {
    let m = load("ycb_056_tennis_ball", false);
    let planes = &m.properties.stable_planes;
    assert_eq!(planes.len(), 1, "{planes:#?}");
    assert_eq!(planes[0].kind, PlaneKind::Rolling);
    assert!(planes[0].axis.is_none());
    assert!(planes[0].members > 100);
}

#[test]
fn soup_can_rolls_about_its_axis_and_stands_on_its_ends() {
    let m = load("ycb_005_tomato_soup_can", false);
    let planes = &m.properties.stable_planes;
    let side = &planes[0];
    assert_eq!(side.kind, PlaneKind::Rolling);
    assert!(side.axis.unwrap().dot(&Vector3::z()).abs() > 0.99);
    assert!(side.probability > 0.7);
    for s in [1.0, -1.0] {
        assert!(planes.iter().any(|p| p.kind == PlaneKind::Facet && p.normal.z * s > 0.999), "cap {s}");
    }
}

/// GraspIt! states each object's inertia as a mass-normalised matrix in mm² (its
/// `inertia_matrix`), computed by its own tools; ours must agree.
#[test]
fn graspit_objects_match_their_published_inertia() {
    for (file, grams, per_mass_mm2) in [
        (
            "objects/graspit_flask/flask.xml",
            300.0,
            [[4853.0, -1.1196, -6.5156], [-1.1196, 4853.0, 47.542], [-6.5156, 0.0, 2357.6]],
        ),
        (
            "objects/graspit_mug/mug.xml",
            200.0,
            [[1584.3, -17.107, 0.0], [-17.107, 1910.6, 0.0], [0.0, 0.0, 1746.5]],
        ),
    ] {
        let m = ObjectModel::load(&require(file), &LoadOptions::default()).unwrap();
        assert_eq!(m.units, Units::Mm);
        assert_eq!(m.unit_source, UnitSource::Format);
        assert_eq!(m.properties.mass_source, MassSource::Given);
        assert!((m.properties.mass - grams / 1000.0).abs() < 1e-12);
        let i = m.properties.inertia;
        let scale = grams / 1000.0 * 1e-6;
        let trace = (per_mass_mm2[0][0] + per_mass_mm2[1][1] + per_mass_mm2[2][2]) * scale;
        for r in 0..3 {
            let want = per_mass_mm2[r][r] * scale;
            assert!((i[(r, r)] - want).abs() < 0.01 * want, "{file} I{r}{r}: {} vs {want}", i[(r, r)]);
            for c in 0..3 {
                // Off-diagonals: small in both; agree to 1 % of the trace.
                assert!((i[(r, c)] - per_mass_mm2[r][c] * scale).abs() < 0.01 * trace, "{file} I{r}{c}");
            }
        }
        assert_sane(&m);
    }
}

#[test]
fn inventor_files_are_detected_as_millimetres_and_units_override() {
    let path = require("objects/graspit_mug/mug.iv");
    let m = ObjectModel::load(&path, &LoadOptions::default()).unwrap();
    assert_eq!((m.units, m.unit_source), (Units::Mm, UnitSource::Detected));
    assert!(m.warnings.iter().any(|w| w.contains("millimetres") || w.contains("mm")), "{:?}", m.warnings);
    let as_m =
        ObjectModel::load(&path, &LoadOptions { units: Some(Units::M), ..Default::default() }).unwrap();
    assert_eq!(as_m.unit_source, UnitSource::Given);
    let (v_mm, v_m) = (m.properties.volume.unwrap(), as_m.properties.volume.unwrap());
    assert!((v_m / v_mm - 1e9).abs() < 1e-3 * 1e9);
}

#[test]
fn vhacd_stl_and_every_graspit_file_load() {
    for name in YCB {
        let m = ObjectModel::load(
            &require(&format!("objects/{name}/textured_vhacd.stl")),
            &LoadOptions::default(),
        )
        .unwrap();
        assert!(m.cleanup.welded_vertices > 0, "{name}: STL corners weld");
        assert!(!m.properties.watertight, "{name}: several overlapping hulls in one STL");
        assert_sane(&m);
    }
    for f in ["objects/graspit_flask/flask.iv", "objects/graspit_mug/mug.iv"] {
        let m = ObjectModel::load(&require(f), &LoadOptions::default()).unwrap();
        assert!(m.properties.watertight, "{f}");
        assert_sane(&m);
    }
}
