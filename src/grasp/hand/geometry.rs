//! Link geometry: mesh files (STL, OBJ, PLY through semgrasp's readers; COLLADA through
//! mesh-loader, which applies the file's `<unit>` and node transforms), URDF `scale` per mesh
//! (a mirroring scale flips the winding back so normals stay outward), and the convex hull of
//! each collision geometry for fast distance queries.
//!
//! In: a mesh path and scale, or a primitive. Out: [`Shape`]s and hull vertices in the link
//! frame. Mesh files are assumed to be in metres before `scale`, as URDF defines.

use super::HandError;
use super::model::{Geometry, Shape};
use crate::semantics::hull::ConvexHull;
use crate::semantics::{Mesh, MeshError, cleanup, io, shapes};
use nalgebra::{Point3, Vector3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Loaded meshes by file and scale, so that visual and collision share one load.
#[derive(Default)]
pub struct MeshCache {
    meshes: HashMap<(PathBuf, [u64; 3]), Arc<Mesh>>,
}

fn read_collada(path: &Path) -> Result<Mesh, MeshError> {
    let bytes = std::fs::read(path).map_err(|source| MeshError::Io { file: path.to_path_buf(), source })?;
    let scene = mesh_loader::collada::from_slice(&bytes)
        .map_err(|e| MeshError::Invalid { file: path.to_path_buf(), msg: format!("COLLADA: {e}") })?;
    let mut mesh = Mesh::default();
    for m in &scene.meshes {
        let base = mesh.positions.len() as u32;
        for v in &m.vertices {
            let p = Point3::new(v[0] as f64, v[1] as f64, v[2] as f64);
            if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
                return Err(MeshError::Invalid {
                    file: path.to_path_buf(),
                    msg: "a vertex is not finite".into(),
                });
            }
            mesh.positions.push(p);
        }
        for f in &m.faces {
            if f.iter().any(|&i| i as usize >= m.vertices.len()) {
                return Err(MeshError::Invalid {
                    file: path.to_path_buf(),
                    msg: format!("face index out of range in mesh {:?}", m.name),
                });
            }
            mesh.triangles.push([f[0] + base, f[1] + base, f[2] + base]);
        }
    }
    Ok(mesh)
}

impl MeshCache {
    /// Loads `path` scaled by `scale`, in metres, outward-wound.
    pub fn load(&mut self, path: &Path, scale: Vector3<f64>) -> Result<Arc<Mesh>, MeshError> {
        let key = (path.to_path_buf(), [scale.x.to_bits(), scale.y.to_bits(), scale.z.to_bits()]);
        if let Some(m) = self.meshes.get(&key) {
            return Ok(m.clone());
        }
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
        let mut mesh = if ext == "dae" { read_collada(path)? } else { io::read(path)?.mesh };
        for p in &mut mesh.positions {
            p.coords.component_mul_assign(&scale);
        }
        if scale.x * scale.y * scale.z < 0.0 {
            // A mirror turns the winding inside out; turn it back.
            for t in &mut mesh.triangles {
                t.swap(1, 2);
            }
            for n in &mut mesh.normals {
                for (c, s) in n.iter_mut().zip([scale.x, scale.y, scale.z]) {
                    *c *= s.signum() as f32;
                }
            }
            for k in (0..mesh.uvs.len()).step_by(3) {
                mesh.uvs.swap(k + 1, k + 2);
            }
            for k in (0..mesh.normals.len()).step_by(3) {
                mesh.normals.swap(k + 1, k + 2);
            }
        }
        cleanup::clean(&mut mesh);
        if mesh.triangles.is_empty() {
            return Err(MeshError::Invalid {
                file: path.to_path_buf(),
                msg: "the mesh has no triangles".into(),
            });
        }
        let mesh = Arc::new(mesh);
        self.meshes.insert(key, mesh.clone());
        Ok(mesh)
    }
}

/// Points that span a primitive (its hull is the primitive up to tessellation).
fn primitive_points(shape: &Shape) -> Vec<Point3<f64>> {
    let mesh = match shape {
        Shape::Box { half_extents } => shapes::cuboid(*half_extents),
        Shape::Cylinder { radius, half_height } => shapes::cylinder(*radius, 2.0 * half_height, 24),
        Shape::Sphere { radius } => shapes::icosphere(*radius, 1),
        Shape::Capsule { radius, half_height } => {
            let mut m = shapes::icosphere(*radius, 1);
            for p in &mut m.positions {
                p.z += if p.z >= 0.0 { *half_height } else { -*half_height };
            }
            m
        }
        Shape::Mesh { mesh, .. } => return mesh.positions.clone(),
    };
    mesh.positions
}

/// Convex hull vertices of a collision geometry in the link frame. Errors name the link when
/// the hull has no volume.
pub fn convex_hull_points(g: &Geometry, file: &Path, link: &str) -> Result<Vec<Point3<f64>>, HandError> {
    let pts: Vec<Point3<f64>> = primitive_points(&g.shape).iter().map(|p| g.origin * p).collect();
    match ConvexHull::new(&pts) {
        Ok(h) => Ok(h.vertices),
        Err(e) => {
            let what = match &g.shape {
                Shape::Mesh { file: m, .. } => format!("collision mesh {}", m.display()),
                _ => "collision primitive".to_string(),
            };
            Err(HandError::element(file, format!("link {link:?}"), format!("{what}: {e}")))
        }
    }
}
