//! The same solid through every reader gives the same mesh; per-format features survive.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use semgrasp_core::semantics::io::{obj, stl};
use semgrasp_core::semantics::{LoadOptions, ObjectModel, Units};
use std::path::{Path, PathBuf};

fn write(name: &str, bytes: &[u8]) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("formats");
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn load(p: &Path) -> ObjectModel {
    ObjectModel::load(p, &LoadOptions { units: Some(Units::M), ..Default::default() }).unwrap()
}

const CUBE_V: &str = "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\nv 0 0 1\nv 2 0 1\nv 2 1 1\nv 0 1 1\n";

#[test]
fn obj_quads_negative_indices_groups_and_uv_seams() {
    // Every face has its own texture coordinates: 8 positions, 24 UVs, seams everywhere.
    let mut s = String::from(CUBE_V);
    for f in 0..6 {
        for (u, v) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)] {
            s += &format!("vt {} {}\n", u * 0.1 + f as f64 * 0.1, v);
        }
    }
    s += "o box\ng bottom\nf 1/1 4/2 3/3 2/4\ng rest\nf 5/5 6/6 7/7 8/8\nf -8/9 -7/10 -3/11 -4/12\n";
    s += "f 2/13 3/14 7/15 6/16\nf 3/17 4/18 8/19 7/20\nf 4/21 1/22 5/23 8/24\n";
    let p = write("seams.obj", s.as_bytes());
    let m = load(&p);
    assert_eq!(m.mesh.positions.len(), 8);
    assert_eq!(m.mesh.triangles.len(), 12);
    assert_eq!(m.mesh.uvs.len(), 36);
    // The bottom face's two triangles keep that face's own UV at each corner.
    let face0 = |pos: u32| match pos {
        0 => [0.0f32, 0.0],
        3 => [0.1, 0.0],
        2 => [0.1, 1.0],
        1 => [0.0, 1.0],
        other => panic!("corner {other} is not on the bottom face"),
    };
    for t in 0..2 {
        for k in 0..3 {
            assert_eq!(m.mesh.uvs[3 * t + k], face0(m.mesh.triangles[t][k]));
        }
    }
    assert!(m.properties.watertight);
    assert!((m.properties.volume.unwrap() - 2.0).abs() < 1e-12);
    let names: Vec<&str> = m.mesh.groups.iter().map(|g| g.name.as_str()).collect();
    assert_eq!(names, ["box", "bottom", "rest"]);
    assert_eq!(m.mesh.groups[2].first_triangle, 2);
}

#[test]
fn obj_concave_ngon_is_triangulated_inside() {
    // An L-shaped prism: its two L faces are concave hexagons.
    let l = [(0.0, 0.0), (2.0, 0.0), (2.0, 1.0), (1.0, 1.0), (1.0, 2.0), (0.0, 2.0)];
    let mut s = String::new();
    for z in [0.0, 1.0] {
        for (x, y) in l {
            s += &format!("v {x} {y} {z}\n");
        }
    }
    s += "f 6 5 4 3 2 1\nf 7 8 9 10 11 12\n";
    for i in 0..6 {
        let j = (i + 1) % 6;
        s += &format!("f {} {} {} {}\n", i + 1, j + 1, j + 7, i + 7);
    }
    let m = load(&write("ell.obj", s.as_bytes()));
    assert!(m.properties.watertight);
    assert!((m.properties.volume.unwrap() - 3.0).abs() < 1e-12, "{:?}", m.properties.volume);
}

#[test]
fn one_box_through_every_format() {
    let obj_path = write(
        "box.obj",
        format!("{CUBE_V}f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n").as_bytes(),
    );
    let base = load(&obj_path);
    let mesh = &base.mesh;
    // STL binary and ASCII.
    let stl_b = write("box.stl", &stl::to_binary(mesh));
    let mut ascii = String::from("solid box\n");
    for t in 0..mesh.triangles.len() {
        ascii += "facet normal 0 0 0\nouter loop\n";
        for p in mesh.triangle_points(t) {
            ascii += &format!("vertex {} {} {}\n", p.x, p.y, p.z);
        }
        ascii += "endloop\nendfacet\n";
    }
    ascii += "endsolid box\n";
    let stl_a = write("box_ascii.stl", ascii.as_bytes());
    // PLY ASCII with quads.
    let mut p = String::from(
        "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n",
    );
    for v in CUBE_V.lines() {
        p += &v[2..];
        p += "\n";
    }
    for f in ["4 0 3 2 1", "4 4 5 6 7", "4 0 1 5 4", "4 1 2 6 5", "4 2 3 7 6", "4 3 0 4 7"] {
        p += f;
        p += "\n";
    }
    let ply_a = write("box.ply", p.as_bytes());
    // Inventor, with a transform that the reader must apply and a cube primitive of the size.
    let iv_p = write("box.iv", b"#Inventor V2.1 ascii\nSeparator {\n Translation { translation 1 0.5 0.5 }\n Cube { width 2 height 1 depth 1 }\n}\n");
    for path in [stl_b, stl_a, ply_a, iv_p] {
        let m = load(&path);
        assert!(m.properties.watertight, "{}", path.display());
        assert!((m.properties.volume.unwrap() - 2.0).abs() < 1e-6, "{}", path.display());
        assert!(
            (m.properties.center_of_mass - base.properties.center_of_mass).norm() < 1e-6,
            "{}",
            path.display()
        );
        assert_eq!(m.properties.stable_planes.len(), 6);
    }
    // Parsers agree with the file-level readers.
    assert_eq!(obj::parse(&std::fs::read(&obj_path).unwrap(), &obj_path).unwrap().mesh.triangles.len(), 12);
}

#[test]
fn ply_point_cloud_uses_its_hull() {
    let mut p = String::from(
        "ply\nformat ascii 1.0\nelement vertex 9\nproperty double x\nproperty double y\nproperty double z\nend_header\n",
    );
    for v in CUBE_V.lines() {
        p += &v[2..];
        p += "\n";
    }
    p += "1 0.5 0.5\n";
    let m = load(&write("cloud.ply", p.as_bytes()));
    assert_eq!(m.mesh.triangles.len(), 0);
    assert_eq!(m.input_vertices, 9);
    assert!(!m.properties.watertight && m.properties.volume.is_none());
    assert!((m.properties.mass_volume - 2.0).abs() < 1e-9);
    assert!(m.properties.mass_method.contains("point cloud"));
    assert_eq!(m.properties.stable_planes.len(), 6);
}
