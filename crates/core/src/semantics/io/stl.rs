//! STL reader, binary and ASCII.
//!
//! In: STL bytes. Out: a [`Mesh`] with one position per triangle corner (welding happens in the
//! clean-up). A binary file is recognised by its size matching its triangle count; a file that
//! starts with `solid` but does not match is read as ASCII. A binary header whose count does not
//! match the size is an error at byte 80.

use super::tokens::{check_finite, f64_at};
use crate::semantics::{Mesh, MeshError};
use nalgebra::Point3;
use std::path::Path;

/// Parses STL bytes.
pub fn parse(bytes: &[u8], file: &Path) -> Result<Mesh, MeshError> {
    let binary_len = |n: u64| 84 + 50 * n;
    // An ASCII STL saved with a UTF-8 byte-order mark (Windows editors) is still ASCII STL.
    let ascii = bytes.strip_prefix(b"\xef\xbb\xbf".as_slice()).unwrap_or(bytes);
    if bytes.len() >= 84 {
        let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        if binary_len(count) == bytes.len() as u64 {
            return parse_binary(bytes, count as usize, file);
        }
        if !ascii.starts_with(b"solid") {
            return Err(MeshError::binary(
                file,
                80,
                format!(
                    "binary STL header says {count} triangles ({} bytes) but the file has {} bytes",
                    binary_len(count),
                    bytes.len()
                ),
            ));
        }
    } else if !ascii.starts_with(b"solid") {
        return Err(MeshError::binary(
            file,
            bytes.len() as u64,
            "file too short for a binary STL (84-byte header) and not ASCII STL",
        ));
    }
    parse_ascii(ascii, file)
}

fn parse_binary(bytes: &[u8], count: usize, file: &Path) -> Result<Mesh, MeshError> {
    let mut mesh = Mesh::default();
    mesh.positions.reserve(count * 3);
    mesh.triangles.reserve(count);
    for t in 0..count {
        let base = 84 + 50 * t;
        for k in 0..3 {
            let off = base + 12 + 12 * k;
            let mut xyz = [0.0f64; 3];
            for (i, c) in xyz.iter_mut().enumerate() {
                let o = off + 4 * i;
                let v = f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]) as f64;
                *c = check_finite(v, file, o as u64, "a vertex coordinate")?;
            }
            mesh.positions.push(Point3::new(xyz[0], xyz[1], xyz[2]));
        }
        let i = (3 * t) as u32;
        mesh.triangles.push([i, i + 1, i + 2]);
    }
    Ok(mesh)
}

fn parse_ascii(bytes: &[u8], file: &Path) -> Result<Mesh, MeshError> {
    let text = String::from_utf8_lossy(bytes);
    let mut mesh = Mesh::default();
    let mut pending = 0usize;
    let mut in_facet = false;
    let mut last_line = 0;
    for (ln, raw) in text.lines().enumerate() {
        let line = ln + 1;
        last_line = line;
        let mut it = raw.split_ascii_whitespace();
        match it.next() {
            Some("facet") => {
                if in_facet {
                    return Err(MeshError::parse(file, line, "facet inside a facet (missing endfacet)"));
                }
                in_facet = true;
                pending = 0;
            }
            Some("vertex") => {
                if !in_facet {
                    return Err(MeshError::parse(file, line, "vertex outside a facet"));
                }
                let x = f64_at(it.next(), file, line, "x coordinate")?;
                let y = f64_at(it.next(), file, line, "y coordinate")?;
                let z = f64_at(it.next(), file, line, "z coordinate")?;
                mesh.positions.push(Point3::new(x, y, z));
                pending += 1;
            }
            Some("endfacet") => {
                if pending != 3 {
                    return Err(MeshError::parse(
                        file,
                        line,
                        format!("facet has {pending} vertices, STL needs 3"),
                    ));
                }
                let i = (mesh.positions.len() - 3) as u32;
                mesh.triangles.push([i, i + 1, i + 2]);
                in_facet = false;
            }
            _ => {}
        }
    }
    if in_facet {
        return Err(MeshError::parse(file, last_line, "file ends inside a facet (truncated?)"));
    }
    Ok(mesh)
}

/// Writes a binary STL (used by tests and fuzzing to make valid inputs).
pub fn to_binary(mesh: &Mesh) -> Vec<u8> {
    let mut out = vec![0u8; 80];
    out.extend((mesh.triangles.len() as u32).to_le_bytes());
    for t in 0..mesh.triangles.len() {
        let n = mesh.area_vector(t).normalize();
        for c in [n.x, n.y, n.z] {
            out.extend((c as f32).to_le_bytes());
        }
        for p in mesh.triangle_points(t) {
            for c in [p.x, p.y, p.z] {
                out.extend((c as f32).to_le_bytes());
            }
        }
        out.extend([0u8, 0]);
    }
    out
}
