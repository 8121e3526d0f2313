//! The embedded default object: a procedurally generated mug with a label texture.
//!
//! In: nothing. Out: a watertight mug mesh (body of revolution plus a half-torus handle whose
//! straight ends sink 1 mm into the wall) with per-corner cylindrical UVs and a generated
//! label texture, in metres, resting on z = 0. Its continuous dimensions are the constants
//! below, so tests can check its properties against formulas.

use super::Mesh;
use super::MeshError;
use super::object::{LoadOptions, ObjectModel, Texture};
use nalgebra::{Point3, Vector3};
use std::f64::consts::PI;
use std::path::Path;
use std::time::Instant;

/// Outer radius of the body (m).
pub const RADIUS: f64 = 0.04;
/// Height of the body (m).
pub const HEIGHT: f64 = 0.095;
/// Wall thickness (m).
pub const WALL: f64 = 0.004;
/// Bottom thickness (m).
pub const BOTTOM: f64 = 0.006;
/// Handle centre-line radius (m).
pub const HANDLE_RADIUS: f64 = 0.028;
/// Handle tube radius (m).
pub const HANDLE_TUBE: f64 = 0.006;
/// Length of the straight handle ends, from the wall line x = RADIUS inward (m).
pub const HANDLE_STUB: f64 = 0.001;
/// Angular segments of the body.
pub const SEGMENTS: usize = 96;

/// The source name of the default object.
pub const SOURCE: &str = "builtin:mug";

fn push_corner_uvs(mesh: &mut Mesh, uv: [[f32; 2]; 3]) {
    mesh.uvs.extend(uv);
}

/// The mug's body: a closed surface of revolution about z.
fn body(mesh: &mut Mesh) {
    // Profile (r, z) from the outer bottom centre round to the inner bottom centre, with the
    // texture's v for each profile point (the label is the outer wall, v in 0.25..1).
    let profile: [(f64, f64, f32); 6] = [
        (0.0, 0.0, 0.0),
        (RADIUS, 0.0, 0.2),
        (RADIUS, HEIGHT, 1.0),
        (RADIUS - WALL, HEIGHT, 0.1),
        (RADIUS - WALL, BOTTOM, 0.1),
        (0.0, BOTTOM, 0.0),
    ];
    let n = SEGMENTS;
    let base = mesh.positions.len() as u32;
    // Ring vertices for profile points 1..=4, poles for 0 and 5.
    for &(r, z, _) in &profile[1..5] {
        for i in 0..n {
            let a = 2.0 * PI * i as f64 / n as f64;
            mesh.positions.push(Point3::new(r * a.cos(), r * a.sin(), z));
        }
    }
    let pole_bottom = base + 4 * n as u32;
    let pole_inner = pole_bottom + 1;
    mesh.positions.push(Point3::new(0.0, 0.0, 0.0));
    mesh.positions.push(Point3::new(0.0, 0.0, BOTTOM));
    let ring = |k: usize, i: usize| base + (k * n + i % n) as u32;
    let u = |i: usize| i as f32 / n as f32;
    for i in 0..n {
        let (u0, u1) = (u(i), u(i + 1));
        // Outer bottom: the pole fans to ring 0 (normal −z).
        mesh.triangles.push([pole_bottom, ring(0, i + 1), ring(0, i)]);
        push_corner_uvs(mesh, [[0.5 * (u0 + u1), 0.0], [u1, 0.05], [u0, 0.05]]);
        // Quads between consecutive rings, outward.
        for k in 0..3 {
            let (va, vb) = (profile[k + 1].2, profile[k + 2].2);
            let (a0, a1, b0, b1) = (ring(k, i), ring(k, i + 1), ring(k + 1, i), ring(k + 1, i + 1));
            mesh.triangles.push([a0, a1, b1]);
            push_corner_uvs(mesh, [[u0, va], [u1, va], [u1, vb]]);
            mesh.triangles.push([a0, b1, b0]);
            push_corner_uvs(mesh, [[u0, va], [u1, vb], [u0, vb]]);
        }
        // Inner bottom: ring 3 fans to the inner pole (normal +z).
        mesh.triangles.push([ring(3, i), ring(3, i + 1), pole_inner]);
        push_corner_uvs(mesh, [[u0, 0.1], [u1, 0.1], [0.5 * (u0 + u1), 0.05]]);
    }
}

/// The handle: a half torus in the xz plane bulging to +x, with straight ends into the wall,
/// capped at both ends.
fn handle(mesh: &mut Mesh) {
    let (a, b) = (HANDLE_RADIUS, HANDLE_TUBE);
    let zc = 0.5 * HEIGHT + 0.004;
    let arc = 48usize;
    let around = 24usize;
    // Centre line: stub in, half circle, stub out.
    let mut centre: Vec<(Point3<f64>, Vector3<f64>)> = Vec::new();
    let xc = RADIUS;
    centre.push((Point3::new(xc - HANDLE_STUB, 0.0, zc - a), Vector3::x()));
    for j in 0..=arc {
        let phi = -PI / 2.0 + PI * j as f64 / arc as f64;
        let p = Point3::new(xc + a * phi.cos(), 0.0, zc + a * phi.sin());
        let t = Vector3::new(-phi.sin(), 0.0, phi.cos());
        centre.push((p, t));
    }
    centre.push((Point3::new(xc - HANDLE_STUB, 0.0, zc + a), -Vector3::x()));
    let base = mesh.positions.len() as u32;
    for (p, t) in &centre {
        let nrm = Vector3::y().cross(t).normalize();
        for k in 0..around {
            let th = 2.0 * PI * k as f64 / around as f64;
            mesh.positions.push(p + (nrm * th.cos() + Vector3::y() * th.sin()) * b);
        }
    }
    let sec = |s: usize, k: usize| base + (s * around + k % around) as u32;
    let label_v = 0.05f32;
    for s in 0..centre.len() - 1 {
        for k in 0..around {
            let (a0, a1, b0, b1) = (sec(s, k), sec(s, k + 1), sec(s + 1, k), sec(s + 1, k + 1));
            mesh.triangles.push([a0, b1, b0]);
            mesh.triangles.push([a0, a1, b1]);
            push_corner_uvs(mesh, [[0.02, label_v]; 3]);
            push_corner_uvs(mesh, [[0.02, label_v]; 3]);
        }
    }
    let last = centre.len() - 1;
    for (s, c) in [(0usize, centre[0].0), (last, centre[last].0)] {
        mesh.positions.push(c);
        let ci = (mesh.positions.len() - 1) as u32;
        for k in 0..around {
            let tri = if s == 0 { [ci, sec(s, k + 1), sec(s, k)] } else { [ci, sec(s, k), sec(s, k + 1)] };
            mesh.triangles.push(tri);
            push_corner_uvs(mesh, [[0.02, label_v]; 3]);
        }
    }
}

/// The mug mesh in metres, with per-corner UVs.
pub fn mug_mesh() -> Mesh {
    let mut mesh = Mesh::default();
    body(&mut mesh);
    handle(&mut mesh);
    mesh.materials.push(super::Material { name: "glaze".into(), diffuse: [1.0; 3], texture: None });
    mesh.triangle_materials = vec![0; mesh.triangles.len()];
    mesh
}

/// The label texture: cream glaze, a blue band with a row of red discs, a thin gold rim.
/// Rows run top to bottom, so texture v = 1 (the rim) is row 0.
pub fn mug_texture() -> image::RgbaImage {
    let (w, h) = (1024u32, 512u32);
    image::RgbaImage::from_fn(w, h, |x, y| {
        let v = 1.0 - (y as f64 + 0.5) / h as f64;
        let u = (x as f64 + 0.5) / w as f64;
        let cream = [236u8, 228, 208, 255];
        if v > 0.97 {
            return image::Rgba([196, 160, 60, 255]);
        }
        if (0.45..0.80).contains(&v) {
            // Discs of 8 mm radius, twelve around: 1 u is the circumference, 1 v is 0.119 m.
            let du = ((u * 12.0).fract() - 0.5) / 12.0;
            let dv = v - 0.625;
            if (du / 0.032).powi(2) + (dv / 0.067).powi(2) < 1.0 {
                return image::Rgba([200, 40, 40, 255]);
            }
            return image::Rgba([40, 70, 160, 255]);
        }
        image::Rgba(cream)
    })
}

/// The default object as a full model.
pub fn default_model(opts: &LoadOptions) -> Result<ObjectModel, MeshError> {
    let t0 = Instant::now();
    let mut model = ObjectModel::from_mesh(
        SOURCE.into(),
        mug_mesh(),
        Path::new(SOURCE),
        opts,
        Some(super::Units::M),
        None,
        Vec::new(),
        t0,
    )?;
    if opts.decode_texture {
        let t1 = Instant::now();
        model.texture = Some(Texture { path: None, image: mug_texture() });
        model.texture_seconds = Some(t1.elapsed().as_secs_f64());
    }
    Ok(model)
}
