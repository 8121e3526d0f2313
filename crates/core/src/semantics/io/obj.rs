//! Wavefront OBJ reader.
//!
//! In: OBJ bytes (and, through [`read`], its MTL files and textures' paths). Out: a [`Mesh`] with
//! per-corner UVs and normals (UV seams kept), n-gons triangulated by ear clipping, negative
//! (relative) indices resolved, `o`/`g` groups and `usemtl` materials recorded.

use super::tokens::f64_at;
use super::{Loaded, mtl, read_bytes};
use crate::semantics::mesh::Group;
use crate::semantics::polygon::triangulate;
use crate::semantics::{Material, Mesh, MeshError};
use nalgebra::Point3;
use std::collections::HashMap;
use std::path::Path;

/// The parse of one OBJ file before its materials are resolved.
#[derive(Debug, Default)]
pub struct ObjParse {
    /// The mesh; `materials` holds one entry per `usemtl` name, with no colour or texture yet.
    pub mesh: Mesh,
    /// `mtllib` file names, as written.
    pub mtllibs: Vec<String>,
    /// Non-fatal problems.
    pub warnings: Vec<String>,
}

#[derive(Clone, Copy)]
struct Corner {
    v: u32,
    vt: Option<u32>,
    vn: Option<u32>,
}

fn resolve(tok: &str, count: usize, file: &Path, line: usize, what: &str) -> Result<u32, MeshError> {
    let i: i64 = tok
        .parse()
        .map_err(|_| MeshError::parse(file, line, format!("{what} index {tok:?} is not an integer")))?;
    let idx = if i > 0 {
        i - 1
    } else if i < 0 {
        count as i64 + i
    } else {
        return Err(MeshError::parse(
            file,
            line,
            format!("{what} index 0 is invalid (OBJ indices start at 1)"),
        ));
    };
    if idx < 0 || idx >= count as i64 {
        return Err(MeshError::parse(
            file,
            line,
            format!("{what} index {i} is out of range ({count} defined so far)"),
        ));
    }
    Ok(idx as u32)
}

/// A texture coordinate or normal component: a number is required, but a non-finite one (some
/// scans write `nan` normals) only costs a warning, unlike a non-finite position.
fn attribute(
    tok: Option<&str>,
    file: &Path,
    line: usize,
    what: &str,
    bad: &mut Vec<usize>,
) -> Result<f32, MeshError> {
    let tok = tok.ok_or_else(|| MeshError::parse(file, line, format!("missing {what}")))?;
    let v: f64 =
        tok.parse().map_err(|_| MeshError::parse(file, line, format!("{what} {tok:?} is not a number")))?;
    if v.is_finite() {
        Ok(v as f32)
    } else {
        bad.push(line);
        Ok(0.0)
    }
}

/// Parses OBJ bytes. `file` names the source in errors.
pub fn parse(bytes: &[u8], file: &Path) -> Result<ObjParse, MeshError> {
    let text = String::from_utf8_lossy(bytes);
    // A UTF-8 byte-order mark (some Windows exporters write one) is not part of line 1.
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let mut out = ObjParse::default();
    let mut unknown: Vec<(usize, String)> = Vec::new();
    let mut vt: Vec<[f32; 2]> = Vec::new();
    let mut vn: Vec<[f32; 3]> = Vec::new();
    let mut corners: Vec<Corner> = Vec::with_capacity(8);
    let mut tri_corners: Vec<Corner> = Vec::new();
    let mut material_ids: HashMap<String, u32> = HashMap::new();
    let mut current_material: Option<u32> = None;
    let mut any_material = false;
    let mut bad_attributes: Vec<usize> = Vec::new();
    for (ln, raw) in text.lines().enumerate() {
        let line = ln + 1;
        let content = raw.split('#').next().unwrap_or("").trim();
        let mut it = content.split_ascii_whitespace();
        let Some(key) = it.next() else { continue };
        match key {
            "v" => {
                let x = f64_at(it.next(), file, line, "x coordinate")?;
                let y = f64_at(it.next(), file, line, "y coordinate")?;
                let z = f64_at(it.next(), file, line, "z coordinate")?;
                out.mesh.positions.push(Point3::new(x, y, z));
            }
            "vt" => {
                let u = attribute(it.next(), file, line, "u", &mut bad_attributes)?;
                let v = match it.next() {
                    Some(t) => attribute(Some(t), file, line, "v", &mut bad_attributes)?,
                    None => 0.0,
                };
                vt.push([u, v]);
            }
            "vn" => {
                let x = attribute(it.next(), file, line, "normal x", &mut bad_attributes)?;
                let y = attribute(it.next(), file, line, "normal y", &mut bad_attributes)?;
                let z = attribute(it.next(), file, line, "normal z", &mut bad_attributes)?;
                vn.push([x, y, z]);
            }
            "f" => {
                corners.clear();
                for tok in it {
                    let mut parts = tok.split('/');
                    let v =
                        resolve(parts.next().unwrap_or(""), out.mesh.positions.len(), file, line, "vertex")?;
                    let t = match parts.next() {
                        Some(s) if !s.is_empty() => Some(resolve(s, vt.len(), file, line, "texture")?),
                        _ => None,
                    };
                    let n = match parts.next() {
                        Some(s) if !s.is_empty() => Some(resolve(s, vn.len(), file, line, "normal")?),
                        _ => None,
                    };
                    corners.push(Corner { v, vt: t, vn: n });
                }
                if corners.len() < 3 {
                    return Err(MeshError::parse(
                        file,
                        line,
                        format!("a face needs 3 corners, this one has {}", corners.len()),
                    ));
                }
                let tris = if corners.len() == 3 {
                    vec![[0, 1, 2]]
                } else {
                    let pts: Vec<Point3<f64>> =
                        corners.iter().map(|c| out.mesh.positions[c.v as usize]).collect();
                    triangulate(&pts)
                };
                for t in tris {
                    out.mesh.triangles.push([corners[t[0]].v, corners[t[1]].v, corners[t[2]].v]);
                    tri_corners.extend([corners[t[0]], corners[t[1]], corners[t[2]]]);
                    if let Some(m) = current_material {
                        out.mesh.triangle_materials.push(m);
                    } else if any_material {
                        out.mesh.triangle_materials.push(0);
                    }
                }
            }
            "o" | "g" => {
                let name = content[key.len()..].trim().to_string();
                out.mesh.groups.push(Group { name, first_triangle: out.mesh.triangles.len() as u32 });
            }
            "usemtl" => {
                let name = content[key.len()..].trim().to_string();
                let next = material_ids.len() as u32;
                let id = *material_ids.entry(name.clone()).or_insert_with(|| {
                    out.mesh.materials.push(Material { name, diffuse: [0.8; 3], texture: None });
                    next
                });
                if !any_material && !out.mesh.triangles.is_empty() {
                    // Triangles before the first usemtl use material 0 as well.
                    out.mesh.triangle_materials.resize(out.mesh.triangles.len(), id);
                }
                any_material = true;
                current_material = Some(id);
            }
            "mtllib" => out.mtllibs.push(content[key.len()..].trim().to_string()),
            // Smoothing groups and the free-form and rendering statements of the OBJ spec:
            // nothing a solid's triangles need.
            "s" | "l" | "p" | "vp" | "cstype" | "deg" | "bmat" | "step" | "curv" | "curv2" | "surf"
            | "parm" | "trim" | "hole" | "scrv" | "sp" | "end" | "con" | "mg" | "bevel" | "c_interp"
            | "d_interp" | "lod" | "usemap" | "maplib" | "shadow_obj" | "trace_obj" | "ctech" | "stech" => {}
            other => unknown.push((line, other.chars().take(40).collect())),
        }
    }
    if let Some((line, key)) = unknown.first() {
        out.warnings.push(format!(
            "{}:{line}: {} line(s) start with a keyword OBJ does not define (first {key:?}); ignored",
            file.display(),
            unknown.len()
        ));
    }
    if let Some(first) = bad_attributes.first() {
        out.warnings.push(format!(
            "{}:{first}: {} texture coordinate or normal value(s) are not finite (first at this line); read as 0, and the renderer recomputes such normals",
            file.display(),
            bad_attributes.len()
        ));
    }
    let n = tri_corners.len();
    let with_uv = tri_corners.iter().filter(|c| c.vt.is_some()).count();
    let with_n = tri_corners.iter().filter(|c| c.vn.is_some()).count();
    if with_uv == n && n > 0 {
        out.mesh.uvs = tri_corners.iter().map(|c| vt[c.vt.unwrap_or(0) as usize]).collect();
    } else if with_uv > 0 {
        out.warnings.push(format!(
            "{}: {} of {n} face corners have texture coordinates; texture coordinates dropped",
            file.display(),
            with_uv
        ));
    }
    if with_n == n && n > 0 {
        out.mesh.normals = tri_corners.iter().map(|c| vn[c.vn.unwrap_or(0) as usize]).collect();
    }
    Ok(out)
}

/// Reads an OBJ file with its MTL files. A missing MTL or material is a warning.
pub fn read(path: &Path) -> Result<Loaded, MeshError> {
    let parsed = parse(&read_bytes(path)?, path)?;
    let mut mesh = parsed.mesh;
    let mut warnings = parsed.warnings;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut library: HashMap<String, Material> = HashMap::new();
    for lib in &parsed.mtllibs {
        let mtl_path = dir.join(lib.replace('\\', "/"));
        match std::fs::read(&mtl_path) {
            Ok(bytes) => {
                let (mats, w) = mtl::parse(&bytes, &mtl_path);
                warnings.extend(w);
                for m in mats {
                    library.insert(m.name.clone(), m);
                }
            }
            Err(e) => warnings.push(format!("{}: material library cannot be read: {e}", mtl_path.display())),
        }
    }
    for m in &mut mesh.materials {
        match library.get(&m.name) {
            Some(found) => *m = found.clone(),
            None => warnings.push(format!(
                "{}: material {:?} is not defined in any mtllib",
                path.display(),
                m.name
            )),
        }
    }
    Ok(Loaded { mesh, warnings, ..Default::default() })
}
