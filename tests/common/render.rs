//! Helpers for the renderer tests: the test context, CPU reference maths (projection
//! coverage, blending, shading) that the GPU images are checked against.

use image::RgbaImage;
use nalgebra::{Matrix4, Point3, Vector3};
use semgrasp_core::semantics::{LoadOptions, ObjectModel};
use semgrasp_render::{
    Camera, MeshData, RenderContext, RenderScene, Renderer, Target, TextureData, linear_to_srgb,
    srgb_to_linear,
};
use semgrasp_view::{ObjectView, Show};
use std::sync::Arc;

/// The software context; under `CI` a missing adapter fails the test, elsewhere it skips.
pub fn context() -> Option<RenderContext> {
    match RenderContext::new_test() {
        Ok(c) => Some(c),
        Err(e) if std::env::var_os("CI").is_some() => panic!("no graphics adapter under CI: {e}"),
        Err(e) => {
            eprintln!("skipping: {e}");
            None
        }
    }
}

/// Pixel centres covered by the projected triangles (the rasterisation rule: a pixel is
/// covered when its centre is inside a triangle).
pub fn coverage(mesh: &MeshData, transform: &Matrix4<f32>, camera: &Camera, w: u32, h: u32) -> Vec<bool> {
    let mut out = vec![false; (w * h) as usize];
    for t in mesh.indices.chunks(3) {
        let mut q = [[0f32; 2]; 3];
        let mut ok = true;
        for k in 0..3 {
            let p = transform.transform_point(&Point3::from(mesh.positions[t[k] as usize]));
            match camera.project(&p, w, h) {
                Some((px, z)) if (0.0..=1.0).contains(&z) => q[k] = px,
                _ => ok = false,
            }
        }
        if !ok {
            continue;
        }
        let edge = |a: [f32; 2], b: [f32; 2], p: [f32; 2]| {
            (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
        };
        let area = edge(q[0], q[1], q[2]);
        if area.abs() < 1e-12 {
            continue;
        }
        let x0 = q.iter().map(|p| p[0]).fold(f32::INFINITY, f32::min).floor().max(0.0) as u32;
        let x1 = (q.iter().map(|p| p[0]).fold(f32::NEG_INFINITY, f32::max).ceil() as u32).min(w);
        let y0 = q.iter().map(|p| p[1]).fold(f32::INFINITY, f32::min).floor().max(0.0) as u32;
        let y1 = (q.iter().map(|p| p[1]).fold(f32::NEG_INFINITY, f32::max).ceil() as u32).min(h);
        for y in y0..y1 {
            for x in x0..x1 {
                let c = [x as f32 + 0.5, y as f32 + 0.5];
                let e = [edge(q[0], q[1], c), edge(q[1], q[2], c), edge(q[2], q[0], c)];
                if e.iter().all(|&v| v * area.signum() >= 0.0) {
                    out[(y * w + x) as usize] = true;
                }
            }
        }
    }
    out
}

/// A linear colour to 8-bit sRGB.
pub fn to_srgb8(c: [f32; 3]) -> [u8; 3] {
    c.map(|v| (linear_to_srgb(v) * 255.0).round() as u8)
}

/// An 8-bit sRGB pixel to linear.
pub fn to_linear(p: [u8; 3]) -> [f32; 3] {
    p.map(|v| srgb_to_linear(f32::from(v) / 255.0))
}

/// Straight alpha blending over an opaque colour, in linear light.
pub fn over(c: [f32; 4], behind: [f32; 3]) -> [f32; 3] {
    [0, 1, 2].map(|k| c[3] * c[k] + (1.0 - c[3]) * behind[k])
}

/// Largest channel difference in levels.
pub fn level_diff(a: [u8; 3], b: [u8; 3]) -> u8 {
    (0..3).map(|k| a[k].abs_diff(b[k])).max().unwrap_or(0)
}

/// The pixel's RGB.
pub fn rgb(img: &RgbaImage, x: u32, y: u32) -> [u8; 3] {
    let p = img.get_pixel(x, y);
    [p[0], p[1], p[2]]
}

/// The lit translucent colour `alpha·s·c + (1 − alpha)·bg` that best fits a pixel over shades
/// `s` in [lo, 1], and its largest channel error in levels.
pub fn fit_lit_over(pixel: [u8; 3], c: [f32; 4], bg: [f32; 3], lo: f32) -> (f32, u8) {
    let mut best = (lo, u8::MAX);
    for i in 0..=200 {
        let s = lo + (1.0 - lo) * i as f32 / 200.0;
        let e = to_srgb8(over([c[0] * s, c[1] * s, c[2] * s, c[3]], bg));
        let d = level_diff(e, pixel);
        if d < best.1 {
            best = (s, d);
        }
    }
    best
}

pub const W: u32 = 320;
pub const H: u32 = 240;

pub fn ycb(name: &str) -> ObjectModel {
    let path = semgrasp_testdata::require(&format!("objects/{name}/textured.obj"));
    ObjectModel::load(&path, &LoadOptions::default()).unwrap()
}

pub struct Prepared {
    pub model: ObjectModel,
    pub mesh: Arc<MeshData>,
    pub texture: Option<Arc<TextureData>>,
}

pub fn prepare(model: ObjectModel) -> Prepared {
    let mesh = Arc::new(semgrasp_view::object_mesh(&model));
    let texture = semgrasp_view::object_texture(&model).map(Arc::new);
    Prepared { model, mesh, texture }
}

pub fn view<'a>(p: &'a Prepared, show: Show) -> ObjectView<'a> {
    ObjectView {
        model: &p.model,
        mesh: &p.mesh,
        texture: p.texture.as_ref(),
        annotations: &[],
        superquadrics: &[],
        grasps: Vec::new(),
        friction: 0.5,
        stable_planes: &p.model.properties.stable_planes,
        stable_plane: None,
        patches: None,
        middle_planes: &p.model.properties.middle_planes,
        arrows: Vec::new(),
        selected_primitive: None,
        show,
    }
}

pub fn shoot(ctx: &RenderContext, r: &mut Renderer, scene: &RenderScene, camera: &Camera) -> RgbaImage {
    let target = Target::new(ctx, W, H).unwrap();
    r.render(ctx, scene, camera, &target).unwrap();
    target.read(ctx).unwrap()
}

pub fn ids(ctx: &RenderContext, r: &mut Renderer, scene: &RenderScene, camera: &Camera) -> Vec<u32> {
    let mut target = Target::new(ctx, W, H).unwrap();
    r.id_image(ctx, scene, camera, &mut target).unwrap()
}

/// The nearest hit of a ray with triangles (Möller–Trumbore), with the triangle index.
pub fn ray_mesh(o: Point3<f64>, d: Vector3<f64>, m: &semgrasp_core::semantics::Mesh) -> Option<(f64, usize)> {
    ray_mesh_bary(o, d, m).map(|(dist, t, _)| (dist, t))
}

/// [`ray_mesh`] with the hit's barycentric coordinates (of corners 1 and 2).
pub fn ray_mesh_bary(
    o: Point3<f64>,
    d: Vector3<f64>,
    m: &semgrasp_core::semantics::Mesh,
) -> Option<(f64, usize, [f64; 2])> {
    let mut best: Option<(f64, usize, [f64; 2])> = None;
    for t in 0..m.triangles.len() {
        let [a, b, c] = m.triangle_points(t);
        let (e1, e2) = (b - a, c - a);
        let pv = d.cross(&e2);
        let det = e1.dot(&pv);
        if det.abs() < 1e-18 {
            continue;
        }
        let s = o - a;
        let u = s.dot(&pv) / det;
        let qv = s.cross(&e1);
        let v = d.dot(&qv) / det;
        let dist = e2.dot(&qv) / det;
        if u >= 0.0 && v >= 0.0 && u + v <= 1.0 && dist > 0.0 && best.is_none_or(|(bd, _, _)| dist < bd) {
            best = Some((dist, t, [u, v]));
        }
    }
    best
}
