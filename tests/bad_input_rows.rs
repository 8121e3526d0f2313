//! Issue 23's hostile inputs, one regression test per row of its table (named after the
//! case): each gives a clear error naming the file and the place with exit code 1, or is
//! accepted where it is valid input. Rows 2, 3 and 13 are in `bad_input.rs`, 6 and 17 in
//! `hand_bad_input.rs`, 7 in `quality.rs`, 16 in `cli_render.rs`.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "common/cli.rs"]
mod cli;
use cli::run as semgrasp;

/// A closed 5 cm cube, outward wound.
const CUBE_5CM: &str = "v 0 0 0\nv 0.05 0 0\nv 0.05 0.05 0\nv 0 0.05 0\nv 0 0 0.05\nv 0.05 0 0.05\nv 0.05 0.05 0.05\nv 0 0.05 0.05\nf 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

/// A closed tetrahedron with 5 cm legs along the axes, outward wound.
const TETRA: &str = "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

fn dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bad_input_rows");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir().join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `semgrasp ARGS` must fail with exit code 1, no panic, and a message holding every `want`.
fn fails(args: &[&str], want: &[&str]) -> String {
    let (code, _, err) = semgrasp(args);
    assert_eq!(code, 1, "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    for w in want {
        assert!(err.contains(w), "{args:?}: {err:?} lacks {w:?}");
    }
    err
}

/// A closed cylinder (r 4 cm, h 6 cm) with `n` segments: caps as fans around a centre vertex,
/// or (`polygon_caps`) as one n-gon each, the prism of the issue.
fn cylinder_obj(n: usize, polygon_caps: bool) -> String {
    use std::fmt::Write;
    let mut o = String::new();
    for z in [0.0, 0.06] {
        for i in 0..n {
            let a = std::f64::consts::TAU * i as f64 / n as f64;
            let _ = writeln!(o, "v {} {} {z}", 0.04 * a.cos(), 0.04 * a.sin());
        }
    }
    for i in 0..n {
        let j = (i + 1) % n;
        let _ = writeln!(o, "f {} {} {} {}", i + 1, j + 1, n + j + 1, n + i + 1);
    }
    if polygon_caps {
        let bottom: Vec<String> = (0..n).rev().map(|i| (i + 1).to_string()).collect();
        let top: Vec<String> = (0..n).map(|i| (n + i + 1).to_string()).collect();
        let _ = writeln!(o, "f {}\nf {}", bottom.join(" "), top.join(" "));
    } else {
        let _ = writeln!(o, "v 0 0 0\nv 0 0 0.06");
        for i in 0..n {
            let j = (i + 1) % n;
            let _ = writeln!(
                o,
                "f {} {} {}\nf {} {} {}",
                2 * n + 1,
                j + 1,
                i + 1,
                2 * n + 2,
                n + i + 1,
                n + j + 1
            );
        }
    }
    o
}

/// The volume `inspect --json` reports.
fn volume(path: &Path) -> f64 {
    let (code, out, err) = semgrasp(&["inspect", s(path), "--json", "--no-texture"]);
    assert_eq!(code, 0, "{}: {err}", path.display());
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    v["volume"].as_f64().unwrap_or_else(|| panic!("no volume in {out}"))
}

#[test]
fn row_1_graspit_xml_naming_itself() {
    let xml = write("self.xml", b"<root>\n  <geometryFile>self.xml</geometryFile>\n</root>\n");
    fails(&["inspect", s(&xml)], &["self.xml:2:", "is an XML file, not a mesh"]);
}

#[test]
fn row_4_finely_segmented_cylinders_and_prisms() {
    let want = std::f64::consts::PI * 0.04f64.powi(2) * 0.06;
    for (n, caps) in [(2000, false), (20000, false), (20000, true)] {
        let p = write(&format!("cyl_{n}_{caps}.obj"), cylinder_obj(n, caps).as_bytes());
        let v = volume(&p);
        // The inscribed n-gon prism's volume, within 0.1 %.
        let polygon = want * (std::f64::consts::TAU / n as f64).sin() * n as f64 / std::f64::consts::TAU;
        assert!((v / polygon - 1.0).abs() < 1e-3, "{n} segments, polygon caps {caps}: volume {v}");
    }
}

#[test]
fn row_5_rigid_matrix_poses_load_and_others_are_named() {
    let ann = |name: &str, pose: &str| {
        write(
            name,
            format!(
                "{{\"primitives\": [{{\"name\": \"h\", \"shape\": {{\"type\": \"sphere\", \"radius\": 0.01}},\n\"pose\": {pose}, \"role\": \"obstacle\"}}]}}"
            )
            .as_bytes(),
        )
    };
    let rigid = ann("rigid.json", "[[0,-1,0,0],[1,0,0,0],[0,0,1,0.1],[0,0,0,1]]");
    let (code, _, err) = semgrasp(&["plan", "--annotations", s(&rigid), "--candidates", "8"]);
    assert_eq!(code, 0, "a rigid 4×4 pose is valid: {err}");
    for (name, pose, what) in [
        ("scaled.json", "[[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]", "not rigid"),
        ("sheared.json", "[[1,0.3,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]", "not rigid"),
        ("mirrored.json", "[[-1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]", "not rigid"),
        ("last_row.json", "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,1,1]]", "last row"),
    ] {
        let p = ann(name, pose);
        fails(&["plan", "--annotations", s(&p), "--candidates", "8"], &[name, what]);
    }
    // A scene file reads poses the same way: the rigid one is read (the query then stops at the
    // unplanned object), the mirrored one is refused by name.
    let db = dir().join("row5.db");
    let _ = std::fs::remove_file(&db);
    let cube = write("row5_cube.obj", CUBE_5CM.as_bytes());
    let (code, _, err) = semgrasp(&["db", "add", "--db", s(&db), s(&cube), "--name", "cube"]);
    assert_eq!(code, 0, "{err}");
    let scene = |name: &str, pose: &str| {
        write(name, format!("{{\"obstacles\": [{{\"name\": \"wall\", \"shape\": {{\"type\": \"box\", \"half_extents\": [0.1, 0.1, 0.01]}}, \"pose\": {pose}}}]}}").as_bytes())
    };
    let good = scene("scene_rigid.json", "[[1,0,0,0],[0,1,0,0],[0,0,1,-0.05],[0,0,0,1]]");
    let pose = "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]";
    fails(
        &["query", "--db", s(&db), "--object", "cube", "--pose", pose, "--scene", s(&good)],
        &["not been planned"],
    );
    let bad = scene("scene_mirror.json", "[[1,0,0,0],[0,-1,0,0],[0,0,1,0],[0,0,0,1]]");
    fails(
        &["query", "--db", s(&db), "--object", "cube", "--pose", pose, "--scene", s(&bad)],
        &["scene_mirror.json", "obstacles[0]", "not rigid"],
    );
}

/// Runs the binary as user `nobody` when the tests run as root (permissions do not bind root),
/// from a copy in a world-readable folder; as the user itself otherwise.
fn as_unprivileged(args: &[&str]) -> (i32, String) {
    let root = Command::new("id").arg("-u").output().map(|o| o.stdout == b"0\n").unwrap_or(false);
    let out = if root {
        let bin = std::env::temp_dir().join(format!("semgrasp-row8-{}", std::process::id()));
        if !bin.exists() {
            std::fs::copy(env!("CARGO_BIN_EXE_semgrasp"), &bin).unwrap();
        }
        Command::new("setpriv")
            .args(["--reuid=65534", "--regid=65534", "--clear-groups"])
            .arg(&bin)
            .args(args)
            .output()
            .expect("setpriv (util-linux) runs the check as an unprivileged user")
    } else {
        Command::new(env!("CARGO_BIN_EXE_semgrasp")).args(args).output().unwrap()
    };
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned())
}

#[test]
fn row_8_databases_the_user_cannot_write() {
    use std::os::unix::fs::PermissionsExt;
    // In /tmp, which every user can reach.
    let base = std::env::temp_dir().join(format!("semgrasp-row8-dirs-{}", std::process::id()));
    let (locked, ro) = (base.join("locked"), base.join("ro"));
    for d in [&locked, &ro] {
        std::fs::create_dir_all(d).unwrap();
    }
    let cube = write("row8_cube.obj", CUBE_5CM.as_bytes());
    for d in [&locked, &ro] {
        let db = d.join("o.db");
        let (code, _, err) = semgrasp(&["db", "add", "--db", s(&db), s(&cube), "--name", "cube"]);
        assert_eq!(code, 0, "{err}");
        std::fs::set_permissions(&db, std::fs::Permissions::from_mode(0o444)).unwrap();
    }
    std::fs::set_permissions(&base, std::fs::Permissions::from_mode(0o755)).unwrap();
    // A folder nobody else may write: reading still works.
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o555)).unwrap();
    let db = locked.join("o.db");
    for args in [vec!["db", "list", "--db", s(&db)], vec!["db", "show", "--db", s(&db), "cube"]] {
        let (code, err) = as_unprivileged(&args);
        assert_eq!(code, 0, "{args:?} in a read-only folder: {err}");
    }
    // Writing to a read-only file (in a writable folder) names the file and says why.
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o777)).unwrap();
    let db = ro.join("o.db");
    for args in [
        vec!["db", "remove", "--db", s(&db), "cube"],
        vec!["plan", "--db", s(&db), "--object", "cube", "--candidates", "8"],
    ] {
        let (code, err) = as_unprivileged(&args);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(err.contains(s(&db)) && err.contains("read-only"), "{args:?}: {err}");
        assert!(!err.contains("corrupt"), "{err}");
    }
    let (code, _, err) = semgrasp(&["db", "list", "--db", s(&db)]);
    assert!(code == 0 && !err.contains("error"), "the object is still there: {err}");
    std::fs::set_permissions(&locked, std::fs::Permissions::from_mode(0o755)).unwrap();
    let _ = std::fs::remove_dir_all(&base);
    let _ = std::fs::remove_file(std::env::temp_dir().join(format!("semgrasp-row8-{}", std::process::id())));
}

#[test]
fn row_9_ply_vertex_line_with_the_wrong_count() {
    let header = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n";
    let faces = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    let short = format!("{header}0 0 0\n1 0 0\n0 1\n0 0 1\n{faces}");
    let p = write("short_vertex.ply", short.as_bytes());
    fails(&["inspect", s(&p)], &["short_vertex.ply:12:", "too few values", "vertex 2"]);
    let long = format!("{header}0 0 0\n1 0 0\n0 1 0 7\n0 0 1\n{faces}");
    let p = write("long_vertex.ply", long.as_bytes());
    fails(&["inspect", s(&p)], &["long_vertex.ply:12:", "vertex 2 has more than its 3 values"]);
}

#[test]
fn row_10_obj_with_a_byte_order_mark_and_unknown_keywords() {
    let mut bytes = b"\xef\xbb\xbf".to_vec();
    bytes.extend_from_slice(format!("{TETRA}frob 1 2\n").as_bytes());
    let p = write("bom.obj", &bytes);
    let (code, out, err) = semgrasp(&["inspect", s(&p)]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("4 vertices, 4 triangles as read"), "the first vertex is read: {out}");
    assert!(err.contains("bom.obj:9:") && err.contains("\"frob\""), "{err}");
}

#[test]
fn row_11_unused_vertices_do_not_decide_the_unit() {
    // Two stray vertices at ±5, used by no face.
    let cube = format!("{CUBE_5CM}v 5 5 5\nv -5 -5 -5\n");
    let p = write("strays.obj", cube.as_bytes());
    let v = volume(&p);
    assert!((v - 1.25e-4).abs() < 1e-9, "a 5 cm cube read in metres: {v} m³");
}

#[test]
fn row_12_inventor_sizes_must_be_positive() {
    for (name, node, what) in [
        ("neg_sphere.iv", "Sphere { radius -10 }", "Sphere radius -10"),
        ("neg_cube.iv", "Cube { width 2 height -1 depth 2 }", "Cube height -1"),
        ("zero_cylinder.iv", "Cylinder { radius 0 height 3 }", "Cylinder radius 0"),
    ] {
        let p = write(name, format!("#Inventor V2.1 ascii\nSeparator {{\n  {node}\n}}\n").as_bytes());
        fails(&["inspect", s(&p)], &[&format!("{name}:3:"), what, "must be positive"]);
    }
}

#[test]
fn row_14_object_options_that_would_be_ignored() {
    fails(&["plan", "--object", "mug", "--candidates", "8"], &["--object NAME and --all", "--db"]);
    fails(&["plan", "--all", "--candidates", "8"], &["--db"]);
    // A plan made on one object is refused for another.
    let plan = dir().join("mug_plan.json");
    let (code, out, err) = semgrasp(&["plan", "--candidates", "32", "--json"]);
    assert_eq!(code, 0, "{err}");
    std::fs::write(&plan, out).unwrap();
    let other = write("row14_tetra.obj", TETRA.as_bytes());
    let png = dir().join("row14.png");
    fails(
        &["render", s(&other), "--plan", s(&plan), "--out", s(&png), "--size", "64x64"],
        &["mug_plan.json", "the plan was made on", "row14_tetra.obj"],
    );
}

#[test]
fn row_15_messages_say_what_is_wrong() {
    // A binary MTL is named in a warning.
    write("junk.mtl", &[0x89, b'P', b'N', b'G', 0, 0, 0xff, 0xfe, b'\n', 1, 2, 3]);
    let p = write("junk_mtl.obj", format!("mtllib junk.mtl\n{TETRA}").as_bytes());
    let (code, _, err) = semgrasp(&["inspect", s(&p)]);
    assert!(code == 0 && err.contains("junk.mtl") && err.contains("not a text material library"), "{err}");
    // One vertex at 1e308: the extent, not "degenerate".
    let p = write("huge.obj", TETRA.replace("v 0 0 0.05", "v 0 0 1e308").as_bytes());
    fails(&["inspect", s(&p)], &["huge.obj", "the object spans", "vertex number 4"]);
    // An ASCII STL with a byte-order mark is ASCII.
    let mut stl = b"\xef\xbb\xbfsolid t\n".to_vec();
    for f in [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]] {
        let v = [[0.0, 0.0, 0.0], [0.05, 0.0, 0.0], [0.0, 0.05, 0.0], [0.0, 0.0, 0.05]];
        stl.extend_from_slice(b"facet normal 0 0 0\nouter loop\n");
        for i in f {
            stl.extend_from_slice(format!("vertex {} {} {}\n", v[i][0], v[i][1], v[i][2]).as_bytes());
        }
        stl.extend_from_slice(b"endloop\nendfacet\n");
    }
    stl.extend_from_slice(b"endsolid t\n");
    let p = write("bom.stl", &stl);
    let (code, out, err) = semgrasp(&["inspect", s(&p)]);
    assert!(code == 0 && out.contains("4 triangles as read"), "{out}{err}");
    // A NaN approach; a database that is a folder; a plan that finds nothing.
    fails(&["simulate", "--approach", "nan,0,0"], &["--approach needs finite numbers"]);
    fails(&["simulate", "--approach", "nan", "0", "0"], &["unexpected argument"]);
    fails(&["db", "list", "--db", s(&dir())], &["it is a folder, not a database file"]);
    let (code, out, err) = semgrasp(&["plan", "--candidates", "1", "--seed", "1"]);
    assert_eq!(code, 0, "{err}");
    assert!(!out.contains("NaN"), "{out}");
}
