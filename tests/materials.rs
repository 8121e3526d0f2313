//! The material table's bodies against closed forms: thin shells (box, sphere, open hemisphere)
//! by their surface integrals, the mass a material gives an object, and friction by surface.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "tests: unwrap, expect and panic are their assertions"
)]

use nalgebra::{Matrix3, Vector3};
use semgrasp_core::grasp::analysis::contact::friction;
use semgrasp_core::semantics::material::{Body, material, shell_properties};
use semgrasp_core::semantics::properties::MassSource;
use semgrasp_core::semantics::{LoadOptions, Mesh, ObjectModel, Units, shapes};
use std::f64::consts::PI;

#[path = "common/mesh_model.rs"]
mod mesh_model;
use mesh_model::model_from_mesh;
#[path = "common/cli.rs"]
mod cli;

/// The inertia per unit areal density of a box shell a × b × c about its centre, face by face:
/// a plate of area A at distance d along an axis adds A·d² about the two other axes, and its
/// own A·(side²)/12 about each axis in its plane and A·(p² + q²)/12 about its normal.
fn box_shell(a: f64, b: f64, c: f64) -> [f64; 3] {
    let plate = |area: f64, d: f64, p: f64, q: f64| {
        // About the normal axis, and the two in-plane axes (along p, along q).
        (area * (p * p + q * q) / 12.0, area * (q * q / 12.0 + d * d), area * (p * p / 12.0 + d * d))
    };
    // Faces normal to x: sides b (y) and c (z) at d = a/2; etc. (two of each).
    let (xx, xy, xz) = plate(b * c, a / 2.0, b, c);
    let (yy, yz, yx) = plate(c * a, b / 2.0, c, a);
    let (zz, zx, zy) = plate(a * b, c / 2.0, a, b);
    [2.0 * (xx + yx + zx), 2.0 * (yy + xy + zy), 2.0 * (zz + xz + yz)]
}

#[test]
fn a_box_shell_has_the_inertia_of_its_six_plates() {
    let (a, b, c) = (0.10, 0.06, 0.04);
    let s = shell_properties(&shapes::cuboid(Vector3::new(a / 2.0, b / 2.0, c / 2.0))).unwrap();
    let area = 2.0 * (a * b + b * c + c * a);
    assert!((s.volume - area).abs() < 1e-14, "{}", s.volume);
    assert!(s.center_of_mass.coords.norm() < 1e-15);
    let want = box_shell(a, b, c);
    for (k, w) in want.iter().enumerate() {
        assert!(
            (s.unit_inertia[(k, k)] - w).abs() < 1e-12 * w,
            "axis {k}: {} vs {w}",
            s.unit_inertia[(k, k)]
        );
    }
    // The cube's textbook figure: I = 5/18 m s².
    let cube = shell_properties(&shapes::cuboid(Vector3::repeat(0.05))).unwrap();
    let m = cube.volume;
    assert!((cube.unit_inertia[(0, 0)] - 5.0 / 18.0 * m * 0.01).abs() < 1e-12);
    assert!(cube.unit_inertia[(0, 1)].abs() < 1e-16);
}

#[test]
fn a_sphere_shell_has_two_thirds_m_r_squared() {
    let r = 0.04;
    let s = shell_properties(&shapes::icosphere(r, 5)).unwrap();
    // The inscribed polyhedron's area and moments approach 4πr² and 2/3·m·r² from below.
    let area = 4.0 * PI * r * r;
    assert!(s.volume < area && s.volume > 0.998 * area, "{} vs {area}", s.volume);
    let want = 2.0 / 3.0 * s.volume * r * r;
    for k in 0..3 {
        assert!((s.unit_inertia[(k, k)] - want).abs() < 2e-3 * want, "{} vs {want}", s.unit_inertia[(k, k)]);
    }
    // A solid ball would be 2/5·m·r²: the shell is not the solid rescaled.
    assert!(s.unit_inertia[(0, 0)] / s.volume > 1.6 * 0.4 * r * r);
}

#[test]
fn an_open_hemisphere_shell_balances_halfway_up_and_a_solid_at_three_eighths() {
    let r = 0.05;
    let ball = shapes::icosphere(r, 6);
    // The upper half of the sphere's triangles: an open bowl (a scan without its base).
    let mut bowl = Mesh { positions: ball.positions.clone(), ..Default::default() };
    bowl.triangles = ball
        .triangles
        .iter()
        .filter(|t| t.iter().all(|&i| ball.positions[i as usize].z >= -1e-12))
        .copied()
        .collect();
    let s = shell_properties(&bowl).unwrap();
    // Archimedes: a zone's area is proportional to its height, so the centroid is at r/2.
    assert!((s.center_of_mass.z - r / 2.0).abs() < 0.01 * r, "{}", s.center_of_mass.z);
    assert!(s.center_of_mass.x.abs() < 1e-4 * r && s.center_of_mass.y.abs() < 1e-4 * r);
    let solid = model_from_mesh("bowl", bowl.clone(), LoadOptions::default());
    assert!((solid.properties.center_of_mass.z - 3.0 * r / 8.0).abs() < 0.01 * r);
    let shell = model_from_mesh(
        "bowl",
        bowl,
        LoadOptions { material: Some(material("plastic-shell").unwrap()), ..Default::default() },
    );
    assert_eq!(shell.properties.mass_source, MassSource::Shell);
    assert!((shell.properties.center_of_mass.z - r / 2.0).abs() < 0.01 * r);
    assert!((shell.properties.mass - 950.0 * 0.8e-3 * s.volume).abs() < 1e-12);
}

fn scratch(what: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("semgrasp-materials-{what}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn cube_file(dir: &std::path::Path, s: f64) -> std::path::PathBuf {
    let h = s / 2.0;
    let mut text = String::new();
    for k in 0..8 {
        let c = |bit: usize| if k & bit == 0 { -h } else { h };
        text += &format!("v {} {} {}\n", c(1), c(2), c(4));
    }
    // Outward faces of the corner numbering above (1-based).
    for f in ["1 3 4 2", "5 6 8 7", "1 2 6 5", "3 7 8 4", "1 5 7 3", "2 4 8 6"] {
        text += &format!("f {f}\n");
    }
    let p = dir.join("cube.obj");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn a_material_gives_the_mass_and_a_given_mass_keeps_the_body() {
    let dir = scratch("load");
    let s = 0.1;
    let file = cube_file(&dir, s);
    let load = |name: Option<&str>, mass: Option<f64>, body: Option<Body>| {
        let material = name.map(|m| material(m).unwrap());
        let opts = LoadOptions { units: Some(Units::M), mass, material, body, decode_texture: false };
        ObjectModel::load(&file, &opts).unwrap()
    };
    let filled = load(None, None, None);
    assert_eq!(filled.properties.mass_source, MassSource::Density);
    assert!((filled.properties.mass - 1.0).abs() < 1e-12);
    let wood = load(Some("wood"), None, None);
    assert!((wood.properties.mass - 0.6).abs() < 1e-12);
    assert_eq!(wood.material.as_deref(), Some("wood"));
    let card = load(Some("Cardboard"), None, None);
    assert_eq!(card.properties.mass_source, MassSource::Shell);
    let m = 700.0 * 0.5e-3 * 6.0 * s * s;
    assert!((card.properties.mass - m).abs() < 1e-12, "{}", card.properties.mass);
    assert!((card.properties.inertia[(2, 2)] - 5.0 / 18.0 * m * s * s).abs() < 1e-12 * m);
    // A given mass is spread as the material spreads it: the shell's 5/18, not the solid's 1/6.
    let given = load(Some("cardboard"), Some(0.4), None);
    assert_eq!(given.properties.mass_source, MassSource::Given);
    let i = given.properties.inertia;
    assert!((i - Matrix3::identity() * (5.0 / 18.0 * 0.4 * s * s)).norm() < 1e-12);
    // --density stands in for the body.
    let dense = load(Some("cardboard"), None, Some(Body::Solid { density: 250.0 }));
    assert!((dense.properties.mass - 0.25).abs() < 1e-12);
    assert!((dense.properties.inertia[(0, 0)] - 0.25 * s * s / 6.0).abs() < 1e-12);
}

#[test]
fn friction_is_looked_up_by_the_material_surface() {
    assert_eq!(friction("rubber", "plastic-shell").unwrap(), friction("rubber", "plastic").unwrap());
    assert_eq!(friction("rubber", "dry-goods").unwrap(), friction("rubber", "cardboard").unwrap());
    assert_eq!(friction("rubber", "aluminium").unwrap(), friction("rubber", "metal").unwrap());
}

#[test]
fn the_cli_names_the_material_and_refuses_an_unknown_one() {
    let (code, out, err) = cli::run(&["inspect", "--material", "metal-shell", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["mass_source"], "shell");
    assert_eq!(v["material"], "metal-shell");
    assert!(
        v["mass_body"].as_str().unwrap().starts_with("shell, 0.20 mm wall of 7850 kg/m³"),
        "{}",
        v["mass_body"]
    );
    let (code, _, err) = cli::run(&["inspect", "--material", "kryptonite"]);
    assert_eq!(code, 1);
    assert!(err.contains("unknown material \"kryptonite\"") && err.contains("plastic-shell"), "{err}");
    let dir = scratch("cli");
    let db = dir.join("m.db");
    let file = cube_file(&dir, 0.06);
    let add = |material: &str| {
        cli::run(&["db", "add", file.to_str().unwrap(), "--db", db.to_str().unwrap(), "--material", material])
    };
    let (code, _, err) = add("kryptonite");
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("unknown material") && err.contains("cube.obj"), "{err}");
    let (code, _, err) = add("cardboard");
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = cli::run(&["db", "list", "--db", db.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let mass = v[0]["mass"].as_f64().unwrap_or_else(|| panic!("{out}"));
    assert!((mass - 700.0 * 0.5e-3 * 6.0 * 0.06 * 0.06).abs() < 1e-9, "{mass}");
}

#[test]
fn a_plan_names_its_material_and_takes_the_surface_friction() {
    let (code, out, err) =
        cli::run(&["plan", "--material", "dry-goods", "--candidates", "20", "--threads", "1", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["material"], "dry-goods");
    // The SAH's rubber on the dry goods' cardboard surface, not on the default plastic.
    let mu = friction("rubber", "cardboard").unwrap();
    assert_ne!(mu, friction("rubber", "plastic").unwrap());
    assert_eq!(v["friction"][0].as_f64().unwrap(), mu);
    // 200 kg/m³ over the mug's volume, not 1000.
    let (_, inspect, _) = cli::run(&["inspect", "--json"]);
    let volume =
        serde_json::from_str::<serde_json::Value>(&inspect).unwrap()["mass_volume"].as_f64().unwrap();
    assert!((v["mass"].as_f64().unwrap() - 200.0 * volume).abs() < 1e-12);
}
