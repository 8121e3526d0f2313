//! The teacher's semantic primitives: translucent, lit shapes coloured by role, with outlines.
//!
//! In: annotations (shapes in their own frames, poses in the object frame). Out: one instance
//! per primitive (pick ID [`PickTarget::Primitive`]) and its outline lines: a box's 12 edges;
//! the rims and four side lines of a cylinder, a cone's base and four slant lines, a capsule's
//! equator circles and side lines, a sphere's three great circles.

use super::{Assets, PickTarget, matrix, outline_of, palette};
use nalgebra::{Matrix4, Point3, Vector3};
use semgrasp_core::semantics::annotation::{Annotation, Role};
use semgrasp_core::semantics::primitive::PrimitiveShape;
use semgrasp_render::{Instance, Line, MeshData, RenderScene, Shading, shapes};
use std::sync::Arc;

/// The role's fill colour.
pub fn role_colour(role: Role) -> [f32; 4] {
    match role {
        Role::Obstacle => palette::obstacle(),
        Role::MustTouch => palette::must_touch(),
    }
}

/// The unit mesh and the scaling that make a shape (a capsule is tessellated as is: its caps
/// do not scale).
fn shape_mesh(assets: &Assets, shape: &PrimitiveShape) -> (Arc<MeshData>, Vector3<f32>) {
    match *shape {
        PrimitiveShape::Box { half_extents: h } => {
            (assets.cube.clone(), Vector3::new(h[0], h[1], h[2]).cast())
        }
        PrimitiveShape::Sphere { radius } => (assets.sphere.clone(), Vector3::repeat(radius as f32)),
        PrimitiveShape::Cylinder { radius, half_height } => {
            (assets.cylinder.clone(), Vector3::new(radius, radius, half_height).cast())
        }
        PrimitiveShape::Cone { radius, half_height } => {
            (assets.cone.clone(), Vector3::new(radius, radius, half_height).cast())
        }
        PrimitiveShape::Capsule { radius, half_height } => {
            (Arc::new(shapes::capsule(radius as f32, half_height as f32, 48)), Vector3::repeat(1.0))
        }
    }
}

/// Outline segments in the primitive's frame.
fn outline(shape: &PrimitiveShape) -> Vec<[[f32; 3]; 2]> {
    let loop_of = |pts: Vec<[f32; 3]>| -> Vec<[[f32; 3]; 2]> {
        (0..pts.len()).map(|i| [pts[i], pts[(i + 1) % pts.len()]]).collect()
    };
    let sides = |r: f32, z0: f32, r1: f32, z1: f32| -> Vec<[[f32; 3]; 2]> {
        (0..4)
            .map(|k| {
                let a = std::f32::consts::FRAC_PI_2 * k as f32;
                let (s, c) = a.sin_cos();
                [[r * c, r * s, z0], [r1 * c, r1 * s, z1]]
            })
            .collect()
    };
    match *shape {
        PrimitiveShape::Box { half_extents: h } => shapes::box_edges([h[0] as f32, h[1] as f32, h[2] as f32]),
        PrimitiveShape::Sphere { radius } => {
            let r = radius as f32;
            let c = shapes::circle(r, 0.0, 64);
            let mut out = loop_of(c.clone());
            out.extend(loop_of(c.iter().map(|p| [p[0], 0.0, p[1]]).collect()));
            out.extend(loop_of(c.iter().map(|p| [0.0, p[0], p[1]]).collect()));
            out
        }
        // A capsule's equator circles and side lines are a cylinder's rims and sides.
        PrimitiveShape::Cylinder { radius, half_height }
        | PrimitiveShape::Capsule { radius, half_height } => {
            let (r, h) = (radius as f32, half_height as f32);
            let mut out = loop_of(shapes::circle(r, -h, 64));
            out.extend(loop_of(shapes::circle(r, h, 64)));
            out.extend(sides(r, -h, r, h));
            out
        }
        PrimitiveShape::Cone { radius, half_height } => {
            let (r, h) = (radius as f32, half_height as f32);
            let mut out = loop_of(shapes::circle(r, -h, 64));
            out.extend(sides(r, -h, 0.0, h));
            out
        }
    }
}

/// Adds every annotation; `selected` is outlined in black instead of its darker role colour.
pub fn add_primitives(
    scene: &mut RenderScene,
    assets: &Assets,
    annotations: &[Annotation],
    selected: Option<usize>,
) {
    for (i, a) in annotations.iter().enumerate() {
        let (mesh, scale) = shape_mesh(assets, &a.shape);
        let pose = matrix(&a.pose);
        let colour = role_colour(a.role);
        scene.instances.push(Instance {
            mesh,
            transform: pose * Matrix4::new_nonuniform_scaling(&scale),
            colour,
            texture: None,
            shading: Shading::Lit,
            pick: PickTarget::Primitive(i).id(),
        });
        let line_colour = if selected == Some(i) { [0.0, 0.0, 0.0, 1.0] } else { outline_of(colour) };
        for [p, q] in outline(&a.shape) {
            let w = |v: [f32; 3]| pose.transform_point(&Point3::from(v)).coords.into();
            scene.lines.push(Line { a: w(p), b: w(q), colour: line_colour });
        }
    }
}
