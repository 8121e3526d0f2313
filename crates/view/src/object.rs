//! The object and its middle planes in the draw list (stable planes: `stable`).
//!
//! In: an [`ObjectModel`]. Out: the textured (or grey) object mesh as per-corner vertices,
//! its texture, and translucent quads for the planes, each with its pick ID.

use super::{Assets, PickTarget, palette};
use nalgebra::{Matrix4, Rotation3, Vector3};
use semgrasp_core::semantics::obb::Plane;
use semgrasp_core::semantics::{Mesh, ObjectModel};
use semgrasp_render::{Instance, MeshData, RenderScene, Shading, TextureData};
use std::sync::Arc;

/// The object's mesh as the renderer takes it ([`mesh_data`]).
pub fn object_mesh(model: &ObjectModel) -> MeshData {
    mesh_data(&model.mesh)
}

/// A triangle mesh as the renderer takes it: one vertex per triangle corner with the file's
/// UVs and normals (flat normals where the file has none).
pub fn mesh_data(m: &Mesh) -> MeshData {
    let corners = m.triangles.len() * 3;
    let mut out = MeshData {
        positions: Vec::with_capacity(corners),
        normals: Vec::with_capacity(corners),
        uvs: Vec::with_capacity(if m.uvs.is_empty() { 0 } else { corners }),
        indices: (0..corners as u32).collect(),
    };
    for t in 0..m.triangles.len() {
        let flat = m.area_vector(t).try_normalize(0.0).unwrap_or(Vector3::z()).cast::<f32>();
        for k in 0..3 {
            let p = m.corner(t, k);
            out.positions.push([p.x as f32, p.y as f32, p.z as f32]);
            let c = 3 * t + k;
            out.normals.push(m.normals.get(c).copied().unwrap_or(flat.into()));
            if !m.uvs.is_empty() {
                out.uvs.push(m.uvs[c]);
            }
        }
    }
    out
}

/// The object's decoded texture, if it has one.
pub fn object_texture(model: &ObjectModel) -> Option<TextureData> {
    model.texture.as_ref().map(|t| TextureData {
        width: t.image.width(),
        height: t.image.height(),
        rgba: t.image.as_raw().clone(),
    })
}

/// Adds the object: textured and white-lit when it has a texture, grey otherwise.
pub fn add_object(scene: &mut RenderScene, mesh: &Arc<MeshData>, texture: Option<&Arc<TextureData>>) {
    let textured = texture.is_some() && !mesh.uvs.is_empty();
    scene.instances.push(Instance {
        mesh: mesh.clone(),
        transform: Matrix4::identity(),
        colour: if textured { [1.0; 4] } else { palette::object() },
        texture: if textured { texture.cloned() } else { None },
        shading: Shading::Lit,
        pick: PickTarget::Object.id(),
    });
}

/// A quad through `center` with unit normal `normal`, half sizes along `u` and `normal × u`.
pub(crate) fn plane_transform(
    center: [f32; 3],
    normal: Vector3<f32>,
    u: Vector3<f32>,
    half: [f32; 2],
) -> Matrix4<f32> {
    let n = normal.normalize();
    let u = (u - n * n.dot(&u)).try_normalize(1e-9).unwrap_or_else(|| n.cross(&Vector3::x()).normalize());
    let v = n.cross(&u);
    let r = Rotation3::from_basis_unchecked(&[u, v, n]);
    Matrix4::new_translation(&Vector3::from(center))
        * r.to_homogeneous()
        * Matrix4::new_nonuniform_scaling(&Vector3::new(half[0], half[1], 1.0))
}

/// Adds a translucent square of half size `half` for a plane through `point` with `normal`.
pub fn add_plane_quad(
    scene: &mut RenderScene,
    assets: &Assets,
    point: [f32; 3],
    normal: Vector3<f32>,
    half: f32,
    colour: [f32; 4],
    pick: u32,
) {
    let u = if normal.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    scene.instances.push(Instance {
        mesh: assets.quad.clone(),
        transform: plane_transform(point, normal, u, [half, half]),
        colour,
        texture: None,
        shading: Shading::Unlit,
        pick,
    });
}

/// Adds the three middle planes (`planes`: the bounding box's, or moved by the teacher), each
/// 1.25 times the box's extent across it.
pub fn add_middle_planes(scene: &mut RenderScene, assets: &Assets, model: &ObjectModel, planes: &[Plane]) {
    let obb = &model.properties.obb;
    for (i, p) in planes.iter().enumerate().take(3) {
        let (a, b) = ((i + 1) % 3, (i + 2) % 3);
        let half = [obb.half_extents[a] as f32 * 1.25, obb.half_extents[b] as f32 * 1.25];
        let c = p.point.cast::<f32>();
        scene.instances.push(Instance {
            mesh: assets.quad.clone(),
            transform: plane_transform([c.x, c.y, c.z], p.normal.cast(), obb.axes[a].cast(), half),
            colour: palette::middle_plane(i),
            texture: None,
            shading: Shading::Unlit,
            pick: PickTarget::MiddlePlane(i).id(),
        });
    }
}
