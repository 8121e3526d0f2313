//! Lines drawn over the scene: the ground grid, the frame axes, superquadric wireframes.
//!
//! In: sizes, superquadrics. Out: line segments in the draw list.

use super::palette;
use nalgebra::Vector3;
use semgrasp_core::grasp::superquadric::Superquadric;
use semgrasp_render::{Line, RenderScene, srgb};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// A square grid in the plane z = `z`, centred at (cx, cy), of half size `half`, with lines
/// every `step` (a grey line, the ones through the centre darker).
pub fn add_grid(scene: &mut RenderScene, center: [f32; 2], z: f32, half: f32, step: f32) {
    let c = Vector3::new(center[0], center[1], z);
    add_grid_in_plane(scene, c, Vector3::x(), Vector3::y(), half, step);
}

/// [`add_grid`] in the plane through `center` spanned by the unit, orthogonal `u` and `v` (the
/// table of a stable plane the object stands on).
pub fn add_grid_in_plane(
    scene: &mut RenderScene,
    center: Vector3<f32>,
    u: Vector3<f32>,
    v: Vector3<f32>,
    half: f32,
    step: f32,
) {
    let n = (half / step).floor() as i32;
    let (light, dark) = (srgb(200, 200, 205, 1.0), srgb(160, 160, 168, 1.0));
    for k in -n..=n {
        let o = k as f32 * step;
        let colour = if k == 0 { dark } else { light };
        let (a, b) = (center + u * o - v * half, center + u * o + v * half);
        scene.lines.push(Line { a: a.into(), b: b.into(), colour });
        let (a, b) = (center + v * o - u * half, center + v * o + u * half);
        scene.lines.push(Line { a: a.into(), b: b.into(), colour });
    }
}

/// The object frame's axes from the origin: x red, y green, z blue.
pub fn add_axes(scene: &mut RenderScene, length: f32) {
    let colours = [srgb(220, 40, 40, 1.0), srgb(40, 170, 40, 1.0), srgb(40, 80, 220, 1.0)];
    for (i, colour) in colours.into_iter().enumerate() {
        let mut b = [0.0; 3];
        b[i] = length;
        scene.lines.push(Line { a: [0.0; 3], b, colour });
    }
}

/// Each superquadric as a wireframe of `rows` parallels and `2·rows` meridians.
pub fn add_superquadrics(scene: &mut RenderScene, parts: &[Superquadric], rows: usize) {
    let colour = palette::superquadric();
    let rows = rows.max(2);
    let steps = 48;
    let point = |sq: &Superquadric, eta: f64, omega: f64| {
        let (p, _) = sq.surface(eta, omega);
        [p.x as f32, p.y as f32, p.z as f32]
    };
    for sq in parts {
        for i in 1..rows {
            let eta = -FRAC_PI_2 + PI * i as f64 / rows as f64;
            let ring: Vec<[f32; 3]> =
                (0..steps).map(|j| point(sq, eta, -PI + TAU * j as f64 / steps as f64)).collect();
            scene.polyline(&ring, colour, true);
        }
        for j in 0..2 * rows {
            let omega = -PI + TAU * j as f64 / (2 * rows) as f64;
            let meridian: Vec<[f32; 3]> = (0..=steps / 2)
                .map(|i| point(sq, -FRAC_PI_2 + PI * i as f64 / (steps / 2) as f64, omega))
                .collect();
            scene.polyline(&meridian, colour, false);
        }
    }
}
