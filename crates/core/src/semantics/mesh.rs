//! The triangle mesh every part of semgrasp shares.
//!
//! Positions are indexed per vertex (welded, for topology); UVs and normals are stored per
//! triangle corner so that texture and normal seams survive welding. Parsers fill a `Mesh` in
//! file units; [`crate::semantics::object`] scales it to metres and cleans it.

use nalgebra::{Point3, Vector3};
use std::path::PathBuf;

/// A material of the mesh file (diffuse colour and texture).
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    /// Its name in the file.
    pub name: String,
    /// Diffuse colour, linear RGB in 0..1.
    pub diffuse: [f32; 3],
    /// The diffuse texture file, resolved against the material file's folder.
    pub texture: Option<PathBuf>,
}

/// A named group or object of the file: triangles `first..` up to the next group.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    /// The `o` or `g` name.
    pub name: String,
    /// Index of its first triangle.
    pub first_triangle: u32,
}

/// A triangle mesh with optional per-corner UVs and normals.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Point3<f64>>,
    /// Triangles as counter-clockwise (outward) position indices.
    pub triangles: Vec<[u32; 3]>,
    /// Texture coordinates per corner (`3 * triangles.len()`), or empty.
    pub uvs: Vec<[f32; 2]>,
    /// Normals per corner (`3 * triangles.len()`), or empty.
    pub normals: Vec<[f32; 3]>,
    /// Material index per triangle, or empty when the file names none.
    pub triangle_materials: Vec<u32>,
    /// Materials referenced by `triangle_materials`.
    pub materials: Vec<Material>,
    /// Groups and objects, in file order.
    pub groups: Vec<Group>,
}

impl Mesh {
    /// Corner `k` (0..3) of triangle `t` as a point.
    pub fn corner(&self, t: usize, k: usize) -> Point3<f64> {
        self.positions[self.triangles[t][k] as usize]
    }

    /// The three corners of triangle `t`.
    pub fn triangle_points(&self, t: usize) -> [Point3<f64>; 3] {
        [self.corner(t, 0), self.corner(t, 1), self.corner(t, 2)]
    }

    /// Twice the area vector (unnormalised normal) of triangle `t`.
    pub fn area_vector(&self, t: usize) -> Vector3<f64> {
        let [a, b, c] = self.triangle_points(t);
        (b - a).cross(&(c - a))
    }

    /// Axis-aligned bounds `(min, max)` of the positions; `None` for no positions.
    pub fn bounds(&self) -> Option<(Point3<f64>, Point3<f64>)> {
        bounds_of(&self.positions)
    }

    /// Length of the bounding-box diagonal (0 for an empty mesh).
    pub fn diagonal(&self) -> f64 {
        self.bounds().map_or(0.0, |(lo, hi)| (hi - lo).norm())
    }

    /// The vertices the triangles use (every vertex of a point cloud), with their indices,
    /// once per triangle corner.
    pub fn used_points(&self) -> impl Iterator<Item = (usize, &Point3<f64>)> {
        let cloud = self.triangles.is_empty();
        let all = (0..self.positions.len()).filter(move |_| cloud);
        let corners = self.triangles.iter().flatten().map(|&v| v as usize);
        all.chain(corners).filter_map(|i| self.positions.get(i).map(|p| (i, p)))
    }

    /// The bounding-box diagonal of [`Mesh::used_points`]: stray unreferenced vertices do not
    /// count, as they do not in the object.
    pub fn used_diagonal(&self) -> f64 {
        bounds_of(self.used_points().map(|(_, p)| p)).map_or(0.0, |(lo, hi)| (hi - lo).norm())
    }

    /// Total surface area.
    pub fn area(&self) -> f64 {
        (0..self.triangles.len()).map(|t| 0.5 * self.area_vector(t).norm()).sum()
    }

    /// Scales every position by `s` (normals and UVs are unaffected).
    pub fn scale(&mut self, s: f64) {
        for p in &mut self.positions {
            p.coords *= s;
        }
    }

    /// The texture of the first material that has one.
    pub fn texture_path(&self) -> Option<&PathBuf> {
        self.materials.iter().find_map(|m| m.texture.as_ref())
    }
}

/// Axis-aligned bounds `(min, max)` of `points`; `None` when there are none.
pub fn bounds_of<'a>(
    points: impl IntoIterator<Item = &'a Point3<f64>>,
) -> Option<(Point3<f64>, Point3<f64>)> {
    let mut it = points.into_iter();
    let first = *it.next()?;
    Some(it.fold((first, first), |(lo, hi), p| (lo.inf(p), hi.sup(p))))
}
