//! Bad input: every broken file gives an error naming the file and the line or byte, and a
//! non-zero exit; a missing texture is a warning and the geometry still loads.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::needless_range_loop,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "common/cli.rs"]
mod cli;
use cli::run as semgrasp;

fn dir() -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bad_input");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir().join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

fn inspect(path: &Path) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_semgrasp")).arg("inspect").arg(path).output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs inspect, expects failure, and checks the message names the file and `where_`.
fn fails(path: &Path, where_: &str, what: &str) {
    let (code, _, err) = inspect(path);
    assert_eq!(code, 1, "{}: {err}", path.display());
    assert!(err.contains(&path.display().to_string()), "message does not name the file: {err}");
    assert!(err.contains(where_), "message lacks {where_:?}: {err}");
    assert!(err.contains(what), "message lacks {what:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
}

const CUBE_OBJ: &str = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";

#[test]
fn missing_file_and_unknown_format() {
    fails(&dir().join("does_not_exist.obj"), "cannot read", "");
    fails(&write("mesh.xyz", b"1 2 3"), "unknown mesh format", "xyz");
}

#[test]
fn obj_bad_index_nan_and_short_face() {
    fails(
        &write("bad_index.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n"),
        "bad_index.obj:4:",
        "out of range",
    );
    fails(&write("zero_index.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"), ":4:", "index 0");
    fails(&write("nan.obj", b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"), "nan.obj:2:", "not finite");
    fails(&write("inf.obj", b"v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n"), "inf.obj:2:", "not finite");
    fails(&write("word.obj", b"v 0 0 0\nv 1 zero 0\n"), ":2:", "not a number");
    fails(&write("short_face.obj", b"v 0 0 0\nv 1 0 0\nf 1 2\n"), ":3:", "3 corners");
}

#[test]
fn empty_and_degenerate_meshes() {
    fails(&write("empty.obj", b"# nothing here\n"), "empty.obj", "no vertices");
    fails(
        &write("degenerate.obj", b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nf 1 1 2\n"),
        "degenerate.obj",
        "all 2 triangles are degenerate",
    );
    fails(
        &write("flat.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n"),
        "flat.obj",
        "no volume",
    );
}

#[test]
fn stl_wrong_count_and_truncation() {
    let mut stl = vec![0u8; 80];
    stl.extend(5u32.to_le_bytes());
    stl.extend(vec![0u8; 50 * 2]);
    fails(&write("count.stl", &stl), "at byte 80", "5 triangles");
    fails(&write("tiny.stl", b"xx"), "at byte 2", "too short");
    fails(
        &write("ascii.stl", b"solid a\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"),
        "ascii.stl:5:",
        "truncated",
    );
    // A NaN coordinate in a binary STL: named by its byte offset.
    let mut nan = vec![0u8; 80];
    nan.extend(1u32.to_le_bytes());
    nan.extend(vec![0u8; 12]);
    nan.extend(f32::NAN.to_le_bytes());
    nan.extend(vec![0u8; 34]);
    fails(&write("nan.stl", &nan), "at byte 96", "not a finite number");
}

#[test]
fn ply_truncated_bad_index_and_header() {
    let header = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    let mut b = header.as_bytes().to_vec();
    b.extend([0u8; 20]);
    fails(&write("trunc.ply", &b), &format!("at byte {}", header.len() + 20), "truncated");
    let ascii = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n";
    fails(&write("index.ply", ascii.as_bytes()), "index.ply:13:", "out of range");
    fails(
        &write("header.ply", b"ply\nformat ascii 1.0\nelement vertex 1\nproperty quaternion x\nend_header\n"),
        "header.ply:4:",
        "unknown property type",
    );
    fails(&write("notply.ply", b"solid x\n"), "notply.ply:1:", "not a PLY");
}

#[test]
fn inventor_and_graspit_xml() {
    fails(
        &write("open.iv", b"#Inventor V2.1 ascii\nSeparator {\n  Coordinate3 { point [ 0 0 0, 1 0 0 ]\n"),
        "open.iv:",
        "file ends",
    );
    fails(&write("notiv.iv", b"hello\n"), "notiv.iv:1:", "not an Inventor");
    fails(
        &write("index.iv", b"#Inventor V2.1 ascii\nSeparator {\n Coordinate3 { point [0 0 0, 1 0 0, 0 1 0] }\n IndexedFaceSet { coordIndex [0, 1, 5, -1] }\n}\n"),
        "index.iv:",
        "out of range",
    );
    fails(&write("broken.xml", b"<root><mass>3</root>"), "broken.xml:1:", "not well-formed XML");
    fails(&write("nogeom.xml", b"<root><mass>3</mass></root>"), "nogeom.xml:1:", "geometryFile");
}

#[test]
fn missing_texture_is_a_warning_and_geometry_loads() {
    write("missing_tex.mtl", b"newmtl m\nmap_Kd no_such_texture.png \n");
    let obj = write("missing_tex.obj", format!("mtllib missing_tex.mtl\nusemtl m\n{CUBE_OBJ}").as_bytes());
    let (code, out, err) = inspect(&obj);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("warning:") && err.contains("no_such_texture.png"), "{err}");
    assert!(out.contains("watertight   yes"), "{out}");
    // A texture that exists but is not an image.
    write("junk.png", b"not a png");
    write("junk_tex.mtl", b"newmtl m\nmap_Kd junk.png\n");
    let obj = write("junk_tex.obj", format!("mtllib junk_tex.mtl\nusemtl m\n{CUBE_OBJ}").as_bytes());
    let (code, _, err) = inspect(&obj);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("junk.png") && err.contains("cannot be decoded"), "{err}");
    // A missing material library.
    let obj = write("missing_mtl.obj", format!("mtllib nowhere.mtl\nusemtl m\n{CUBE_OBJ}").as_bytes());
    let (code, _, err) = inspect(&obj);
    assert_eq!(code, 0);
    assert!(err.contains("nowhere.mtl"), "{err}");
}

#[test]
fn bad_mass_and_density_arguments() {
    let obj = write("cube.obj", CUBE_OBJ.as_bytes());
    for (arg, name) in [("--mass=-1", "--mass"), ("--mass=nan", "--mass"), ("--density=0", "--density")] {
        let out =
            Command::new(env!("CARGO_BIN_EXE_semgrasp")).arg("inspect").arg(&obj).arg(arg).output().unwrap();
        assert_eq!(out.status.code(), Some(1), "{arg}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(name), "{err}");
    }
}

/// The grip's fractions (`--min-planned`, `--cone-margin`) outside their ranges are refused
/// before any candidate runs, naming the option; 0 and 1 are a valid minimum.
#[test]
fn plan_refuses_grip_fractions_outside_their_ranges() {
    for (opt, value) in [
        ("--min-planned", "1.5"),
        ("--min-planned", "-0.1"),
        ("--min-planned", "nan"),
        ("--cone-margin", "1"),
    ] {
        let (code, _, err) = semgrasp(&["plan", &format!("{opt}={value}"), "--candidates", "16"]);
        assert_eq!(code, 1, "{opt} {value}: {err}");
        assert!(
            err.contains(opt) && err.to_lowercase().contains(&format!("not {value}")),
            "{opt} {value}: {err}"
        );
    }
    for value in ["0", "1"] {
        let (code, _, err) = semgrasp(&["plan", "--min-planned", value, "--candidates", "16", "--json"]);
        assert_eq!(code, 0, "--min-planned {value}: {err}");
    }
}

/// Issue 23, row 3: the documented comma forms of vector options are accepted, and a wrong
/// count or a non-finite number is an error naming the option.
#[test]
fn comma_forms_of_gravity_and_approach() {
    let (code, _, err) = semgrasp(&["plan", "--gravity", "0,0,-9.81", "--candidates", "16", "--json"]);
    assert_eq!(code, 0, "{err}");
    let (code, out, err) = semgrasp(&["simulate", "--approach", "1,0,0", "--json"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\"contacts\""), "{out}");
    let (code, _, err) = semgrasp(&["simulate", "--approach", "-1,0,0", "--json"]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = semgrasp(&["plan", "--gravity", "0,0", "--candidates", "16"]);
    assert_eq!(code, 1);
    assert!(err.contains("--gravity needs 3 numbers"), "{err}");
    let (code, _, err) = semgrasp(&["simulate", "--approach", "nan,0,0"]);
    assert_eq!(code, 1);
    assert!(err.contains("--approach needs finite numbers"), "{err}");
}

/// Issue 23, row 2: `--threads` and `--jobs` have a documented bound (4 per core) and are
/// refused above it before any thread starts.
#[test]
fn threads_beyond_four_per_core_are_refused() {
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
    for option in ["--threads", "--jobs"] {
        let too_many = (4 * cores + 1).to_string();
        let t0 = std::time::Instant::now();
        let (code, _, err) = semgrasp(&["plan", "--candidates", "16", option, &too_many]);
        assert_eq!(code, 1, "{option} {too_many}: {err}");
        assert!(err.contains(&format!("{option} {too_many} is more than 4 per core")), "{err}");
        assert!(t0.elapsed().as_secs_f64() < 5.0, "refused only after starting");
        let (code, _, err) = semgrasp(&["plan", "--candidates", "16", option, "100000"]);
        assert_eq!(code, 1, "{err}");
        let (code, _, err) = semgrasp(&["plan", "--candidates", "16", option, "0"]);
        assert_eq!(code, 1);
        assert!(err.contains("at least 1"), "{err}");
    }
    let (code, _, err) = semgrasp(&["plan", "--candidates", "16", "--threads", &(4 * cores).to_string()]);
    assert_eq!(code, 0, "the bound itself is allowed: {err}");
}
