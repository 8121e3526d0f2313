//! Stanford PLY reader: ASCII, binary little- and big-endian, with faces or as a point cloud.
//!
//! In: PLY bytes. Out: a [`Mesh`] (no triangles for a bare point cloud) with per-corner UVs
//! and normals copied from per-vertex `u v`/`s t`/`texture_u texture_v` and `nx ny nz`.
//! Polygons are triangulated. Errors name the header line, the data line (ASCII) or the byte
//! offset (binary).

use super::tokens::check_finite;
use crate::semantics::polygon::triangulate;
use crate::semantics::{Mesh, MeshError};
use nalgebra::Point3;
use std::path::Path;

#[derive(Clone, Copy, PartialEq, Debug)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Scalar> {
        Some(match s {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
}

#[derive(Debug)]
struct Property {
    name: String,
    ty: Scalar,
    list_count: Option<Scalar>,
}

#[derive(Debug)]
struct Element {
    name: String,
    count: usize,
    props: Vec<Property>,
}

#[derive(Clone, Copy, PartialEq)]
enum Encoding {
    Ascii,
    Le,
    Be,
}

/// Where values come from: ASCII tokens with line numbers, or binary bytes with offsets. An
/// ASCII record (one vertex, one face) is one line: `record` is the line it started on, and a
/// value missing from it or left over on it is an error at that line.
enum Source<'a> {
    Ascii { tokens: Vec<(&'a str, usize)>, pos: usize, record: usize },
    Binary { bytes: &'a [u8], pos: usize, big: bool },
}

impl Source<'_> {
    /// Starts a record (ASCII: on the next token's line).
    fn begin(&mut self) {
        if let Source::Ascii { tokens, pos, record } = self {
            *record = tokens.get(*pos).map_or(0, |t| t.1);
        }
    }

    /// Ends a record of `count` values: nothing more may follow on its line.
    fn end(&self, file: &Path, count: usize, what: impl Fn() -> String) -> Result<(), MeshError> {
        if let Source::Ascii { tokens, pos, record } = self
            && let Some(&(tok, line)) = tokens.get(*pos)
            && line == *record
        {
            return Err(MeshError::parse(
                file,
                line,
                format!("{} has more than its {count} values (next: {tok:?})", what()),
            ));
        }
        Ok(())
    }

    fn read(&mut self, ty: Scalar, file: &Path, what: impl Fn() -> String) -> Result<f64, MeshError> {
        match self {
            Source::Ascii { tokens, pos, record } => {
                let Some(&(tok, line)) = tokens.get(*pos) else {
                    let line = tokens.last().map_or(0, |t| t.1);
                    return Err(MeshError::parse(
                        file,
                        line,
                        format!("file ends while reading {} (truncated?)", what()),
                    ));
                };
                if line != *record {
                    return Err(MeshError::parse(
                        file,
                        *record,
                        format!("the line ends before {} (too few values on it)", what()),
                    ));
                }
                *pos += 1;
                let v: f64 = tok.parse().map_err(|_| {
                    MeshError::parse(file, line, format!("{} {tok:?} is not a number", what()))
                })?;
                if !v.is_finite() {
                    return Err(MeshError::parse(file, line, format!("{} {tok:?} is not finite", what())));
                }
                Ok(v)
            }
            Source::Binary { bytes, pos, big } => {
                let n = ty.size();
                let off = *pos;
                let Some(b) = bytes.get(off..off + n) else {
                    return Err(MeshError::binary(
                        file,
                        off as u64,
                        format!("file ends while reading {} (truncated?)", what()),
                    ));
                };
                *pos += n;
                let mut a = [0u8; 8];
                a[..n].copy_from_slice(b);
                if *big {
                    a[..n].reverse();
                }
                let v = match ty {
                    Scalar::I8 => a[0] as i8 as f64,
                    Scalar::U8 => a[0] as f64,
                    Scalar::I16 => i16::from_le_bytes([a[0], a[1]]) as f64,
                    Scalar::U16 => u16::from_le_bytes([a[0], a[1]]) as f64,
                    Scalar::I32 => i32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
                    Scalar::U32 => u32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
                    Scalar::F32 => f32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
                    Scalar::F64 => f64::from_le_bytes(a),
                };
                if v.is_finite() { Ok(v) } else { check_finite(v, file, off as u64, &what()) }
            }
        }
    }
    fn location(&self) -> (bool, u64) {
        match self {
            Source::Ascii { tokens, pos, .. } => {
                (true, tokens.get(*pos).or(tokens.last()).map_or(0, |t| t.1 as u64))
            }
            Source::Binary { pos, .. } => (false, *pos as u64),
        }
    }
}

fn located(src: &Source, file: &Path, msg: String) -> MeshError {
    match src.location() {
        (true, line) => MeshError::parse(file, line as usize, msg),
        (false, off) => MeshError::binary(file, off, msg),
    }
}

/// Parses PLY bytes.
pub fn parse(bytes: &[u8], file: &Path) -> Result<Mesh, MeshError> {
    if !bytes.starts_with(b"ply") {
        return Err(MeshError::parse(file, 1, "not a PLY file (it must start with \"ply\")"));
    }
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut pos = 0usize;
    let mut line = 0usize;
    let data_start = loop {
        let Some(rel_end) = bytes[pos..].iter().position(|&b| b == b'\n') else {
            return Err(MeshError::parse(file, line + 1, "header has no end_header line"));
        };
        line += 1;
        let text = String::from_utf8_lossy(&bytes[pos..pos + rel_end]).trim().to_string();
        pos += rel_end + 1;
        let toks: Vec<&str> = text.split_ascii_whitespace().collect();
        match toks.as_slice() {
            ["end_header"] => break pos,
            ["format", f, ..] => {
                encoding = Some(match *f {
                    "ascii" => Encoding::Ascii,
                    "binary_little_endian" => Encoding::Le,
                    "binary_big_endian" => Encoding::Be,
                    other => {
                        return Err(MeshError::parse(file, line, format!("unknown PLY format {other:?}")));
                    }
                })
            }
            ["element", name, count] => {
                let count = count.parse().map_err(|_| {
                    MeshError::parse(file, line, format!("element count {count:?} is not a number"))
                })?;
                elements.push(Element { name: name.to_string(), count, props: Vec::new() });
            }
            ["property", "list", c, t, name] => {
                let (Some(c), Some(t)) = (Scalar::parse(c), Scalar::parse(t)) else {
                    return Err(MeshError::parse(file, line, format!("unknown property type in {text:?}")));
                };
                let el = elements
                    .last_mut()
                    .ok_or_else(|| MeshError::parse(file, line, "property before any element"))?;
                el.props.push(Property { name: name.to_string(), ty: t, list_count: Some(c) });
            }
            ["property", t, name] => {
                let t = Scalar::parse(t)
                    .ok_or_else(|| MeshError::parse(file, line, format!("unknown property type {t:?}")))?;
                let el = elements
                    .last_mut()
                    .ok_or_else(|| MeshError::parse(file, line, "property before any element"))?;
                el.props.push(Property { name: name.to_string(), ty: t, list_count: None });
            }
            ["ply"] | ["comment", ..] | ["obj_info", ..] | [] => {}
            _ => return Err(MeshError::parse(file, line, format!("unexpected header line {text:?}"))),
        }
    };
    let encoding = encoding.ok_or_else(|| MeshError::parse(file, line, "header has no format line"))?;
    let header_lines = line;
    let mut src = match encoding {
        Encoding::Ascii => {
            let text = std::str::from_utf8(&bytes[data_start..]).map_err(|e| {
                MeshError::binary(file, (data_start + e.valid_up_to()) as u64, "ASCII PLY data is not UTF-8")
            })?;
            let mut tokens = Vec::new();
            for (i, l) in text.lines().enumerate() {
                tokens.extend(l.split_ascii_whitespace().map(|t| (t, header_lines + i + 1)));
            }
            Source::Ascii { tokens, pos: 0, record: 0 }
        }
        Encoding::Le | Encoding::Be => {
            Source::Binary { bytes, pos: data_start, big: encoding == Encoding::Be }
        }
    };
    let mut mesh = Mesh::default();
    let mut vertex_uv: Vec<[f32; 2]> = Vec::new();
    let mut vertex_n: Vec<[f32; 3]> = Vec::new();
    let mut seen_vertices = false;
    for el in &elements {
        let is_vertex = el.name == "vertex";
        let is_face = el.name == "face";
        let find = |names: &[&str]| el.props.iter().position(|p| names.contains(&p.name.as_str()));
        let (ix, iy, iz) = (find(&["x"]), find(&["y"]), find(&["z"]));
        let (iu, iv) = (find(&["u", "s", "texture_u"]), find(&["v", "t", "texture_v"]));
        let (inx, iny, inz) = (find(&["nx"]), find(&["ny"]), find(&["nz"]));
        let iidx = find(&["vertex_indices", "vertex_index"]);
        if is_vertex && (ix.is_none() || iy.is_none() || iz.is_none()) {
            return Err(MeshError::parse(file, header_lines, "element vertex lacks x, y or z"));
        }
        let mut vals = vec![0.0f64; el.props.len()];
        let mut list: Vec<u32> = Vec::new();
        for i in 0..el.count {
            list.clear();
            src.begin();
            let mut values = 0usize;
            for (k, p) in el.props.iter().enumerate() {
                if let Some(ct) = p.list_count {
                    let n = src.read(ct, file, || format!("the list length of {} {i}", el.name))?;
                    values += 1;
                    if !(0.0..=1e6).contains(&n) {
                        return Err(located(
                            &src,
                            file,
                            format!("{} {i}: list length {n} is not plausible", el.name),
                        ));
                    }
                    for _ in 0..n as usize {
                        let v = src.read(p.ty, file, || format!("{} {i} {}", el.name, p.name))?;
                        values += 1;
                        if Some(k) == iidx {
                            if v < 0.0 || v >= mesh.positions.len() as f64 || v.fract() != 0.0 {
                                return Err(located(
                                    &src,
                                    file,
                                    format!(
                                        "face {i}: vertex index {v} is out of range ({} vertices)",
                                        mesh.positions.len()
                                    ),
                                ));
                            }
                            list.push(v as u32);
                        }
                    }
                } else {
                    vals[k] = src.read(p.ty, file, || format!("{} {i} {}", el.name, p.name))?;
                    values += 1;
                }
            }
            src.end(file, values, || format!("{} {i}", el.name))?;
            if is_vertex {
                let g = |o: Option<usize>| o.map_or(0.0, |k| vals[k]);
                mesh.positions.push(Point3::new(g(ix), g(iy), g(iz)));
                if iu.is_some() && iv.is_some() {
                    vertex_uv.push([g(iu) as f32, g(iv) as f32]);
                }
                if inx.is_some() && iny.is_some() && inz.is_some() {
                    vertex_n.push([g(inx) as f32, g(iny) as f32, g(inz) as f32]);
                }
            } else if is_face && iidx.is_some() {
                if list.len() < 3 {
                    return Err(located(&src, file, format!("face {i} has {} corners, needs 3", list.len())));
                }
                let pts: Vec<Point3<f64>> = list.iter().map(|&v| mesh.positions[v as usize]).collect();
                for t in triangulate(&pts) {
                    mesh.triangles.push([list[t[0]], list[t[1]], list[t[2]]]);
                }
            }
        }
        if is_vertex {
            seen_vertices = true;
        } else if is_face && !seen_vertices {
            return Err(MeshError::parse(file, header_lines, "element face comes before element vertex"));
        }
    }
    let corners = || mesh.triangles.iter().flat_map(|t| t.iter().map(|&v| v as usize));
    if vertex_uv.len() == mesh.positions.len() && !mesh.triangles.is_empty() {
        mesh.uvs = corners().map(|v| vertex_uv[v]).collect();
    }
    if vertex_n.len() == mesh.positions.len() && !mesh.triangles.is_empty() {
        mesh.normals = corners().map(|v| vertex_n[v]).collect();
    }
    Ok(mesh)
}
