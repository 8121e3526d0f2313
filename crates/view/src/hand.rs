//! Hands at grasp poses, and contacts with their normals and friction cones.
//!
//! In: a [`Hand`] (its link visuals, or collision shapes where a link has no visuals), a palm
//! pose in the object frame and DOF values; contact points with their normals (pointing into
//! the object, as the conventions say) and a friction coefficient. Out: one lit instance per
//! link shape under the grasp's pick ID; contact spheres, normal lines drawn outside the
//! object, and translucent cones with their apex at the contact opening away from the object
//! (half angle atan μ).

use super::{Assets, Show, matrix, outline_of, palette};
use nalgebra::{Isometry3, Matrix4, Rotation3, Vector3};
use semgrasp_core::grasp::hand::kinematics::link_poses;
use semgrasp_core::grasp::hand::{Hand, Shape};
use semgrasp_render::{Instance, Line, MeshData, RenderScene, Shading, shapes};
use std::sync::Arc;

/// A hand's link shapes as meshes: per link, (mesh, pose in the link frame with any scaling).
#[derive(Debug, Clone)]
pub struct HandMeshes {
    /// Per link.
    pub links: Vec<Vec<(Arc<MeshData>, Matrix4<f32>)>>,
}

impl HandMeshes {
    /// Tessellates every link's shapes once.
    pub fn new(hand: &Hand, assets: &Assets) -> HandMeshes {
        let links = hand
            .links
            .iter()
            .map(|link| {
                let geoms = if link.visuals.is_empty() { &link.collisions } else { &link.visuals };
                geoms
                    .iter()
                    .map(|g| {
                        let origin = matrix(&g.origin);
                        let scaled = |m: &Arc<MeshData>, s: Vector3<f64>| {
                            (m.clone(), origin * Matrix4::new_nonuniform_scaling(&s.cast::<f32>()))
                        };
                        match &g.shape {
                            Shape::Box { half_extents } => scaled(&assets.cube, *half_extents),
                            Shape::Sphere { radius } => scaled(&assets.sphere, Vector3::repeat(*radius)),
                            Shape::Cylinder { radius, half_height } => {
                                scaled(&assets.cylinder, Vector3::new(*radius, *radius, *half_height))
                            }
                            Shape::Capsule { radius, half_height } => {
                                (Arc::new(shapes::capsule(*radius as f32, *half_height as f32, 24)), origin)
                            }
                            Shape::Mesh { mesh, .. } => (Arc::new(super::mesh_data(mesh)), origin),
                        }
                    })
                    .collect()
            })
            .collect();
        HandMeshes { links }
    }
}

/// Adds the hand with its palm frame at `palm_pose` (object frame) and DOFs `q`.
pub fn add_hand(
    scene: &mut RenderScene,
    meshes: &HandMeshes,
    hand: &Hand,
    palm_pose: &Isometry3<f64>,
    q: &[f64],
    colour: [f32; 4],
    pick: u32,
) {
    let root = palm_pose * hand.palm.inverse();
    for (link, pose) in link_poses(hand, q).iter().enumerate() {
        let world = matrix(&(root * pose));
        for (mesh, local) in meshes.links.get(link).into_iter().flatten() {
            scene.instances.push(Instance {
                mesh: mesh.clone(),
                transform: world * local,
                colour,
                texture: None,
                shading: Shading::Lit,
                pick,
            });
        }
    }
}

/// Contact spheres of radius `size / 5`, normals of length `size`, cones of height `size`
/// (as `show` asks).
pub fn add_contacts(
    scene: &mut RenderScene,
    assets: &Assets,
    contacts: &[([f64; 3], [f64; 3])],
    friction: f64,
    size: f32,
    show: &Show,
) {
    for &(p, n) in contacts {
        let p = Vector3::from(p).cast::<f32>();
        let Some(n) = Vector3::from(n).cast::<f32>().try_normalize(1e-9) else { continue };
        if show.contacts {
            scene.instances.push(Instance {
                mesh: assets.marker.clone(),
                transform: Matrix4::new_translation(&p) * Matrix4::new_scaling(size / 5.0),
                colour: palette::contact(),
                texture: None,
                shading: Shading::Lit,
                pick: 0,
            });
            scene.lines.push(Line { a: (p - n * size).into(), b: p.into(), colour: palette::normal() });
        }
        if show.cones {
            // Local +z (the apex side) along the inward normal; the base lies outside.
            let r = Rotation3::rotation_between(&Vector3::z(), &n)
                .unwrap_or_else(|| Rotation3::from_axis_angle(&Vector3::x_axis(), std::f32::consts::PI));
            let radius = size * friction as f32;
            let transform = Matrix4::new_translation(&(p - n * (size * 0.5)))
                * r.to_homogeneous()
                * Matrix4::new_nonuniform_scaling(&Vector3::new(radius, radius, size * 0.5));
            scene.instances.push(Instance {
                mesh: assets.marker_cone.clone(),
                transform,
                colour: palette::cone(),
                texture: None,
                shading: Shading::Lit,
                pick: 0,
            });
            let base = shapes::circle(1.0, -1.0, 16);
            let ring: Vec<[f32; 3]> =
                base.iter().map(|b| transform.transform_point(&(*b).into()).coords.into()).collect();
            scene.polyline(&ring, outline_of(palette::cone()), true);
        }
    }
}
