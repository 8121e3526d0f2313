//! Property tests: random and mutated files never panic a parser or the property pipeline;
//! every failure is an error that names the file.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::needless_range_loop,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use proptest::prelude::*;
use semgrasp_core::semantics::io::{iv, obj, ply, stl};
use semgrasp_core::semantics::{LoadOptions, Mesh, MeshError, ObjectModel, shapes};
use std::path::Path;

const OBJ: &[u8] =
    b"mtllib a.mtl\no cube\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\nusemtl m\nf 1/1/1 4/2/1 3/3/1 2/1/1\nf 5/1 6/2 7/3 8/1\nf -8 -7 -3 -4\n\
f 2//1 3//1 7//1 6//1\nf 3 4 8 7\nf 4 1 5 8\n";
const IV: &[u8] = b"#Inventor V2.1 ascii\nSeparator {\n Translation { translation 1 2 3 }\n RotationXYZ { axis Z angle 0.5 }\n\
 Coordinate3 { point [0 0 0, 10 0 0, 0 10 0, 0 0 10] }\n IndexedFaceSet { coordIndex [0, 2, 1, -1, 0, 1, 3, -1, 0, 3, 2, -1, 1, 2, 3, -1] }\n\
 Separator { Scale { scaleFactor 2 2 2 } Cube { width 1 } Sphere { radius 3 } }\n}\n";

fn ply_ascii() -> Vec<u8> {
    b"ply\nformat ascii 1.0\ncomment x\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
element face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"
        .to_vec()
}

fn ply_binary(big: bool) -> Vec<u8> {
    let fmt = if big { "binary_big_endian" } else { "binary_little_endian" };
    let mut b = format!("ply\nformat {fmt} 1.0\nelement vertex 4\nproperty double x\nproperty double y\nproperty double z\nproperty float u\nproperty float v\nelement face 4\nproperty list uchar uint vertex_indices\nend_header\n").into_bytes();
    let pts = [[0.0f64, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for p in pts {
        for c in p {
            b.extend(if big { c.to_be_bytes() } else { c.to_le_bytes() });
        }
        for c in [0.5f32, 0.25] {
            b.extend(if big { c.to_be_bytes() } else { c.to_le_bytes() });
        }
    }
    for f in [[0u32, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]] {
        b.push(3);
        for i in f {
            b.extend(if big { i.to_be_bytes() } else { i.to_le_bytes() });
        }
    }
    b
}

fn stl_binary() -> Vec<u8> {
    stl::to_binary(&shapes::cuboid(nalgebra::Vector3::new(1.0, 2.0, 3.0)))
}

fn check(r: Result<Mesh, MeshError>, file: &Path) {
    match r {
        Ok(mesh) => {
            // Whatever parsed must survive clean-up and properties without panicking.
            if let Err(e) = ObjectModel::from_mesh(
                "fuzz".into(),
                mesh,
                file,
                &LoadOptions::default(),
                None,
                None,
                Vec::new(),
                std::time::Instant::now(),
            ) {
                assert!(e.to_string().contains(&file.display().to_string()), "{e}");
            }
        }
        Err(e) => assert!(e.to_string().contains(&file.display().to_string()), "{e}"),
    }
}

fn parse_all(bytes: &[u8]) {
    let f = Path::new("fuzz/input");
    check(obj::parse(bytes, f).map(|p| p.mesh), f);
    check(ply::parse(bytes, f), f);
    check(stl::parse(bytes, f), f);
    check(iv::parse(bytes, f).map(|p| p.0), f);
}

fn mutate(base: &[u8], edits: &[(usize, u8, u8)], cut: Option<usize>) -> Vec<u8> {
    let mut b = base.to_vec();
    for &(pos, val, kind) in edits {
        if b.is_empty() {
            break;
        }
        let i = pos % b.len();
        match kind % 3 {
            0 => b[i] = val,
            1 => b.insert(i, val),
            _ => {
                b.remove(i);
            }
        }
    }
    if let Some(c) = cut {
        let len = b.len();
        b.truncate(c % (len + 1));
    }
    b
}

#[test]
fn valid_seeds_parse() {
    let f = Path::new("seed");
    assert_eq!(obj::parse(OBJ, f).unwrap().mesh.triangles.len(), 12);
    assert_eq!(ply::parse(&ply_ascii(), f).unwrap().triangles.len(), 4);
    for big in [false, true] {
        let m = ply::parse(&ply_binary(big), f).unwrap();
        assert_eq!(m.triangles.len(), 4);
        assert_eq!(m.uvs[0], [0.5, 0.25]);
    }
    // shapes::cuboid fans each cap around its centre: 8 side + 8 cap triangles.
    assert_eq!(stl::parse(&stl_binary(), f).unwrap().triangles.len(), 16);
    let (m, _) = iv::parse(IV, f).unwrap();
    assert!(m.triangles.len() > 4 + 12);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        parse_all(&bytes);
        let mut with_magic = b"ply\nformat ascii 1.0\n".to_vec();
        with_magic.extend(&bytes);
        parse_all(&with_magic);
        let mut iv_magic = b"#Inventor V2.1 ascii\n".to_vec();
        iv_magic.extend(&bytes);
        parse_all(&iv_magic);
    }

    #[test]
    fn mutated_files_never_panic(
        seed in 0usize..6,
        edits in proptest::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 0..8),
        cut in proptest::option::of(any::<usize>()),
    ) {
        let base = match seed {
            0 => OBJ.to_vec(),
            1 => ply_ascii(),
            2 => ply_binary(false),
            3 => ply_binary(true),
            4 => stl_binary(),
            _ => IV.to_vec(),
        };
        parse_all(&mutate(&base, &edits, cut));
    }
}
