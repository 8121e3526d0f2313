//! The plain draw list the renderer takes: meshes, textures, instances, lines, a background.
//!
//! In: whatever the caller builds (the app and the CLI build it from the object model,
//! annotations and grasps). Out: nothing; [`super::Renderer`] reads it. Colours are linear RGB
//! with straight alpha; [`srgb`] converts from the sRGB values people write down. Meshes and
//! textures are shared through `Arc`, and the renderer keeps their GPU copies as long as an
//! `Arc` to them lives, so a scene rebuilt every frame re-uploads nothing.

use nalgebra::{Matrix4, Point3};
use std::sync::Arc;

/// Triangle geometry: per-vertex positions, normals and texture coordinates, and indices.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MeshData {
    /// Positions (model frame).
    pub positions: Vec<[f32; 3]>,
    /// Unit normals, one per position (outward).
    pub normals: Vec<[f32; 3]>,
    /// Texture coordinates, one per position, or empty (then all zero).
    pub uvs: Vec<[f32; 2]>,
    /// Counter-clockwise (front-facing) triangles.
    pub indices: Vec<u32>,
}

impl MeshData {
    /// The centroid of the vertices (for sorting translucent draws).
    pub fn centroid(&self) -> Point3<f32> {
        let n = self.positions.len().max(1) as f32;
        let s = self.positions.iter().fold([0.0f32; 3], |a, p| [a[0] + p[0], a[1] + p[1], a[2] + p[2]]);
        Point3::new(s[0] / n, s[1] / n, s[2] / n)
    }

    /// Checks the arrays agree and every index is in range.
    pub fn validate(&self) -> Result<(), String> {
        let n = self.positions.len();
        if self.normals.len() != n {
            return Err(format!("{} normals for {n} positions", self.normals.len()));
        }
        if !self.uvs.is_empty() && self.uvs.len() != n {
            return Err(format!("{} uvs for {n} positions", self.uvs.len()));
        }
        if !self.indices.len().is_multiple_of(3) {
            return Err(format!("{} indices is not a multiple of 3", self.indices.len()));
        }
        if let Some(i) = self.indices.iter().find(|&&i| i as usize >= n) {
            return Err(format!("index {i} out of range for {n} positions"));
        }
        if self.positions.iter().flatten().chain(self.normals.iter().flatten()).any(|v| !v.is_finite()) {
            return Err("non-finite position or normal".into());
        }
        Ok(())
    }
}

/// An sRGB-encoded RGBA8 image, mipmapped on upload.
#[derive(Debug, Clone, PartialEq)]
pub struct TextureData {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 4` bytes, rows top to bottom (v = 0 at the top row is flipped: see
    /// [`Instance::texture`]).
    pub rgba: Vec<u8>,
}

/// How an instance is shaded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shading {
    /// Headlight Lambert: `ambient + (1 − ambient)·|n·l|`, `l` towards the eye ([`AMBIENT`]).
    Lit,
    /// Colour (times texture) as given.
    Unlit,
}

/// The ambient term of [`Shading::Lit`].
pub const AMBIENT: f32 = 0.3;

/// One mesh drawn at a pose.
#[derive(Debug, Clone)]
pub struct Instance {
    /// The geometry.
    pub mesh: Arc<MeshData>,
    /// Model to world.
    pub transform: Matrix4<f32>,
    /// Linear RGB and alpha; alpha below 1 draws it translucent (back faces culled, sorted far
    /// to near, no depth write).
    pub colour: [f32; 4],
    /// Multiplies the colour; sampled at (u, 1 − v) so that v = 0 is the image's bottom row
    /// (the OBJ convention).
    pub texture: Option<Arc<TextureData>>,
    /// Shading model.
    pub shading: Shading,
    /// Pick ID returned for its pixels (0: not pickable).
    pub pick: u32,
}

/// A line segment with a colour (linear RGB + alpha).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// Start (world).
    pub a: [f32; 3],
    /// End (world).
    pub b: [f32; 3],
    /// Colour.
    pub colour: [f32; 4],
}

/// Everything drawn in one frame.
#[derive(Debug, Clone)]
pub struct RenderScene {
    /// Mesh instances.
    pub instances: Vec<Instance>,
    /// Depth-tested one-pixel lines (outlines, wireframes, grid, axes, normals).
    pub lines: Vec<Line>,
    /// Clear colour (linear RGB, opaque).
    pub background: [f32; 3],
}

impl Default for RenderScene {
    fn default() -> Self {
        RenderScene { instances: Vec::new(), lines: Vec::new(), background: BACKGROUND }
    }
}

/// The default background (sRGB 242, 242, 245 in linear RGB).
pub const BACKGROUND: [f32; 3] = [0.887_923, 0.887_923, 0.913_099];

/// sRGB-encoded component (0..1) to linear (IEC 61966-2-1).
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

/// Linear component (0..1) to sRGB-encoded.
pub fn linear_to_srgb(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 { c * 12.92 } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 }
}

/// A linear RGBA colour from 8-bit sRGB components and an alpha.
pub fn srgb(r: u8, g: u8, b: u8, alpha: f32) -> [f32; 4] {
    let l = |c: u8| srgb_to_linear(f32::from(c) / 255.0);
    [l(r), l(g), l(b), alpha]
}

impl RenderScene {
    /// Appends lines from a polyline.
    pub fn polyline(&mut self, points: &[[f32; 3]], colour: [f32; 4], closed: bool) {
        for w in points.windows(2) {
            self.lines.push(Line { a: w[0], b: w[1], colour });
        }
        if closed && points.len() > 2 {
            self.lines.push(Line { a: points[points.len() - 1], b: points[0], colour });
        }
    }

    /// World-frame axis-aligned bounds of every instance's vertices and every line.
    pub fn bounds(&self) -> Option<(Point3<f32>, Point3<f32>)> {
        let mut lo = Point3::new(f32::INFINITY, f32::INFINITY, f32::INFINITY);
        let mut hi = -lo;
        let mut add = |p: Point3<f32>| {
            lo = lo.inf(&p);
            hi = hi.sup(&p);
        };
        for i in &self.instances {
            for p in &i.mesh.positions {
                add(i.transform.transform_point(&Point3::from(*p)));
            }
        }
        for l in &self.lines {
            add(Point3::from(l.a));
            add(Point3::from(l.b));
        }
        (lo.x <= hi.x).then_some((lo, hi))
    }
}
