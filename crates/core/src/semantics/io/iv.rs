//! Open Inventor 2 ASCII reader for the subset GraspIt! objects and hands use.
//!
//! In: `.iv` bytes. Out: one [`Mesh`] with every shape's triangles in the file's root frame
//! (transforms applied) and warnings for nodes that carry no geometry semgrasp reads.
//! Understood: `Separator`, `Group`, `Transform`, `Translation`, `Rotation`, `RotationXYZ`,
//! `Scale`, `MatrixTransform`, `ShapeHints` (vertex ordering), `Coordinate3`, `VertexProperty`,
//! `FaceSet`, `IndexedFaceSet`, `TriangleStripSet`, `IndexedTriangleStripSet`, `Cube`,
//! `Sphere`, `Cylinder`, `Cone`, and `DEF`/`USE`.

use super::iv_tree::{Lexer, Node, Value, lex, numbers};
use crate::semantics::polygon::triangulate;
use crate::semantics::{Mesh, MeshError, shapes};
use nalgebra::{Matrix4, Point3, Rotation3, Unit, Vector3};
use std::collections::HashMap;
use std::path::Path;

fn vec3(v: &[f64], default: Vector3<f64>) -> Vector3<f64> {
    if v.len() >= 3 { Vector3::new(v[0], v[1], v[2]) } else { default }
}

fn rotation(v: &[f64]) -> Matrix4<f64> {
    if v.len() >= 4 && Vector3::new(v[0], v[1], v[2]).norm() > 0.0 {
        Rotation3::from_axis_angle(&Unit::new_normalize(Vector3::new(v[0], v[1], v[2])), v[3])
            .to_homogeneous()
    } else {
        Matrix4::identity()
    }
}

#[derive(Clone)]
struct State {
    xf: Matrix4<f64>,
    coords: Vec<Point3<f64>>,
    clockwise: bool,
}

struct Walker<'a> {
    file: &'a Path,
    mesh: Mesh,
    warnings: Vec<String>,
}

impl Walker<'_> {
    fn emit(&mut self, st: &State, pts: &[Point3<f64>], polys: &[Vec<usize>]) {
        let base = self.mesh.positions.len() as u32;
        self.mesh.positions.extend(pts.iter().map(|p| st.xf.transform_point(p)));
        let flip = st.clockwise != (st.xf.fixed_view::<3, 3>(0, 0).determinant() < 0.0);
        for poly in polys {
            let corners: Vec<Point3<f64>> = poly.iter().map(|&i| pts[i]).collect();
            for t in triangulate(&corners) {
                let (a, b, c) =
                    (poly[t[0]] as u32 + base, poly[t[1]] as u32 + base, poly[t[2]] as u32 + base);
                self.mesh.triangles.push(if flip { [a, c, b] } else { [a, b, c] });
            }
        }
    }

    fn indices(&self, node: &Node, coords: &[Point3<f64>], name: &str) -> Result<Vec<Vec<usize>>, MeshError> {
        let idx = numbers(node.field(name), self.file, name)?;
        let mut out = vec![Vec::new()];
        for v in idx {
            if v < 0.0 {
                out.push(Vec::new());
            } else if v.fract() != 0.0 || v as usize >= coords.len() {
                return Err(MeshError::parse(
                    self.file,
                    node.line,
                    format!("{} {name} {v} is out of range ({} points)", node.kind, coords.len()),
                ));
            } else if let Some(last) = out.last_mut() {
                last.push(v as usize);
            }
        }
        out.retain(|p| !p.is_empty());
        Ok(out)
    }

    fn strips_to_tris(strips: Vec<Vec<usize>>) -> Vec<Vec<usize>> {
        let mut tris = Vec::new();
        for s in strips {
            for i in 2..s.len() {
                tris.push(if i % 2 == 0 {
                    vec![s[i - 2], s[i - 1], s[i]]
                } else {
                    vec![s[i - 1], s[i - 2], s[i]]
                });
            }
        }
        tris
    }

    fn counted(&self, node: &Node, coords: &[Point3<f64>]) -> Result<Vec<Vec<usize>>, MeshError> {
        let start =
            numbers(node.field("startIndex"), self.file, "startIndex")?.first().copied().unwrap_or(0.0)
                as usize;
        let counts = numbers(node.field("numVertices"), self.file, "numVertices")?;
        let mut next = start;
        let mut out = Vec::new();
        for c in counts {
            let c = if c < 0.0 { coords.len().saturating_sub(next) } else { c as usize };
            if next + c > coords.len() {
                return Err(MeshError::parse(
                    self.file,
                    node.line,
                    format!("{} needs {} points, {} are defined", node.kind, next + c, coords.len()),
                ));
            }
            out.push((next..next + c).collect());
            next += c;
        }
        Ok(out)
    }

    fn shape_coords(&self, node: &Node, st: &State) -> Result<Vec<Point3<f64>>, MeshError> {
        if let Some(Value::Node(vp)) = node.field("vertexProperty") {
            let v = numbers(vp.field("vertex"), self.file, "vertex")?;
            return Ok(v.chunks_exact(3).map(|c| Point3::new(c[0], c[1], c[2])).collect());
        }
        Ok(st.coords.clone())
    }

    fn walk(&mut self, node: &Node, st: &mut State) -> Result<(), MeshError> {
        let f = self.file;
        match node.kind.as_str() {
            "Separator" | "TransformSeparator" => {
                let mut inner = st.clone();
                for c in &node.children {
                    self.walk(c, &mut inner)?;
                }
                if node.kind == "TransformSeparator" {
                    st.coords = inner.coords;
                    st.clockwise = inner.clockwise;
                }
            }
            "Group" | "Switch" => {
                for c in &node.children {
                    self.walk(c, st)?;
                }
            }
            "Translation" => {
                let t = vec3(&numbers(node.field("translation"), f, "translation")?, Vector3::zeros());
                st.xf *= Matrix4::new_translation(&t);
            }
            "Rotation" => st.xf *= rotation(&numbers(node.field("rotation"), f, "rotation")?),
            "RotationXYZ" => {
                let axis = match node.field("axis") {
                    Some(Value::Words(w)) => w.first().map(|x| x.0.as_str()).unwrap_or("X").to_string(),
                    _ => "X".into(),
                };
                let angle = numbers(node.field("angle"), f, "angle")?.first().copied().unwrap_or(0.0);
                let a = match axis.as_str() {
                    "Y" => [0.0, 1.0, 0.0],
                    "Z" => [0.0, 0.0, 1.0],
                    _ => [1.0, 0.0, 0.0],
                };
                st.xf *= rotation(&[a[0], a[1], a[2], angle]);
            }
            "Scale" => {
                let s = vec3(&numbers(node.field("scaleFactor"), f, "scaleFactor")?, Vector3::repeat(1.0));
                st.xf *= Matrix4::new_nonuniform_scaling(&s);
            }
            "Transform" => {
                let t = vec3(&numbers(node.field("translation"), f, "translation")?, Vector3::zeros());
                let r = rotation(&numbers(node.field("rotation"), f, "rotation")?);
                let s = vec3(&numbers(node.field("scaleFactor"), f, "scaleFactor")?, Vector3::repeat(1.0));
                let so = rotation(&numbers(node.field("scaleOrientation"), f, "scaleOrientation")?);
                let c = vec3(&numbers(node.field("center"), f, "center")?, Vector3::zeros());
                let so_inv = so.try_inverse().unwrap_or_else(Matrix4::identity);
                st.xf *= Matrix4::new_translation(&(t + c))
                    * r
                    * so
                    * Matrix4::new_nonuniform_scaling(&s)
                    * so_inv
                    * Matrix4::new_translation(&-c);
            }
            "MatrixTransform" => {
                let m = numbers(node.field("matrix"), f, "matrix")?;
                if m.len() == 16 {
                    // Inventor matrices act on row vectors: transpose to our column convention.
                    st.xf *= Matrix4::from_row_slice(&m).transpose();
                }
            }
            "ShapeHints" => {
                if let Some(Value::Words(w)) = node.field("vertexOrdering") {
                    st.clockwise = w.first().is_some_and(|x| x.0 == "CLOCKWISE");
                }
            }
            "Coordinate3" => {
                let v = numbers(node.field("point"), f, "point")?;
                st.coords = v.chunks_exact(3).map(|c| Point3::new(c[0], c[1], c[2])).collect();
            }
            "FaceSet" => {
                let coords = self.shape_coords(node, st)?;
                let polys = self.counted(node, &coords)?;
                self.emit(st, &coords, &polys);
            }
            "TriangleStripSet" => {
                let coords = self.shape_coords(node, st)?;
                let polys = Self::strips_to_tris(self.counted(node, &coords)?);
                self.emit(st, &coords, &polys);
            }
            "IndexedFaceSet" => {
                let coords = self.shape_coords(node, st)?;
                let polys = self.indices(node, &coords, "coordIndex")?;
                self.emit(st, &coords, &polys);
            }
            "IndexedTriangleStripSet" => {
                let coords = self.shape_coords(node, st)?;
                let polys = Self::strips_to_tris(self.indices(node, &coords, "coordIndex")?);
                self.emit(st, &coords, &polys);
            }
            "Cube" | "Sphere" | "Cylinder" | "Cone" => {
                // Sizes must be positive: a negative radius or width would turn the shape
                // inside out (and zero flattens it).
                let g = |name: &str, d: f64| -> Result<f64, MeshError> {
                    let v = numbers(node.field(name), f, name)?.first().copied().unwrap_or(d);
                    if v > 0.0 {
                        Ok(v)
                    } else {
                        Err(MeshError::parse(
                            f,
                            node.line,
                            format!("{} {name} {v} must be positive", node.kind),
                        ))
                    }
                };
                let mut m = match node.kind.as_str() {
                    "Cube" => shapes::cuboid(Vector3::new(
                        g("width", 2.0)? / 2.0,
                        g("height", 2.0)? / 2.0,
                        g("depth", 2.0)? / 2.0,
                    )),
                    "Sphere" => shapes::icosphere(g("radius", 1.0)?, 2),
                    "Cylinder" => shapes::cylinder(g("radius", 1.0)?, g("height", 2.0)?, 32),
                    _ => {
                        let h = g("height", 2.0)?;
                        let mut c = shapes::cone(g("bottomRadius", 1.0)?, h, 32);
                        c.positions.iter_mut().for_each(|p| p.z -= h / 2.0);
                        c
                    }
                };
                if node.kind != "Cube" {
                    // Our shapes run along z; Inventor's along y.
                    let r = Rotation3::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2);
                    m.positions.iter_mut().for_each(|p| *p = r * *p);
                }
                let polys: Vec<Vec<usize>> =
                    m.triangles.iter().map(|t| t.iter().map(|&i| i as usize).collect()).collect();
                let saved = st.clockwise;
                st.clockwise = false;
                self.emit(st, &m.positions, &polys);
                st.clockwise = saved;
            }
            _ => {}
        }
        Ok(())
    }
}

/// Parses Inventor bytes into one mesh in the file's root frame.
pub fn parse(bytes: &[u8], file: &Path) -> Result<(Mesh, Vec<String>), MeshError> {
    let text = String::from_utf8_lossy(bytes);
    let first = text.lines().next().unwrap_or("");
    if !first.starts_with("#Inventor V2") || !first.contains("ascii") {
        return Err(MeshError::parse(
            file,
            1,
            format!("not an Inventor V2 ASCII file (first line {first:?})"),
        ));
    }
    let mut lexer = Lexer { toks: lex(&text), pos: 0 };
    let mut defs = HashMap::new();
    let mut roots = Vec::new();
    while lexer.peek(0).is_some() {
        if !lexer.starts_node() {
            let (t, l) = lexer.next(file)?;
            return Err(MeshError::parse(file, l, format!("expected a node, found {t:?}")));
        }
        roots.push(lexer.node(file, &mut defs, 0)?);
    }
    let mut w = Walker { file, mesh: Mesh::default(), warnings: Vec::new() };
    let mut st = State { xf: Matrix4::identity(), coords: Vec::new(), clockwise: false };
    for r in &roots {
        w.walk(r, &mut st)?;
    }
    Ok((w.mesh, w.warnings))
}
