//! Link geometry: mesh files (STL, OBJ, PLY through semgrasp's readers; COLLADA through
//! mesh-loader, which applies the file's `<unit>` and node transforms), URDF `scale` per mesh
//! (a mirroring scale flips the winding back so normals stay outward), and the convex hull of
//! each collision geometry for fast distance queries.
//!
//! In: a URDF geometry element (mesh path and scale, or a primitive). Out: [`Shape`]s and hull
//! vertices in the link frame. Mesh files are assumed to be in metres before `scale`, as URDF
//! defines. Mesh paths resolve relative to the URDF, `package://NAME/...` against the nearest
//! enclosing folder called NAME (or holding NAME's `package.xml`), `file://` as absolute.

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

/// Resolves a URDF mesh `filename` against the URDF's folder.
pub fn resolve_mesh_path(filename: &str, urdf: &Path) -> PathBuf {
    let dir = urdf.parent().unwrap_or(Path::new("."));
    if let Some(rest) = filename.strip_prefix("package://") {
        let (pkg, rel) = rest.split_once('/').unwrap_or((rest, ""));
        let mut d = Some(dir);
        while let Some(cur) = d {
            if cur.file_name().and_then(|n| n.to_str()) == Some(pkg) {
                return cur.join(rel);
            }
            let named = std::fs::read_to_string(cur.join("package.xml"))
                .is_ok_and(|t| t.contains(&format!("<name>{pkg}</name>")));
            if named {
                return cur.join(rel);
            }
            d = cur.parent();
        }
        return dir.join(rel);
    }
    if let Some(abs) = filename.strip_prefix("file://") {
        return PathBuf::from(abs);
    }
    dir.join(filename)
}

/// A URDF geometry element as a [`Shape`]; `None` for a mesh when no cache is given (meshes
/// not loaded).
pub(crate) fn urdf_shape(
    g: &urdf_rs::Geometry,
    urdf: &Path,
    link: &str,
    cache: Option<&mut MeshCache>,
) -> Result<Option<Shape>, HandError> {
    let positive = |v: f64, what: &str| {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(HandError::element(urdf, format!("link {link:?}"), format!("{what} {v} must be positive")))
        }
    };
    Ok(Some(match g {
        urdf_rs::Geometry::Box { size } => Shape::Box {
            half_extents: Vector3::new(
                positive(size[0], "box size")?,
                positive(size[1], "box size")?,
                positive(size[2], "box size")?,
            ) / 2.0,
        },
        urdf_rs::Geometry::Cylinder { radius, length } => Shape::Cylinder {
            radius: positive(*radius, "cylinder radius")?,
            half_height: positive(*length, "cylinder length")? / 2.0,
        },
        urdf_rs::Geometry::Capsule { radius, length } => Shape::Capsule {
            radius: positive(*radius, "capsule radius")?,
            half_height: positive(*length, "capsule length")? / 2.0,
        },
        urdf_rs::Geometry::Sphere { radius } => Shape::Sphere { radius: positive(*radius, "sphere radius")? },
        urdf_rs::Geometry::Mesh { filename, scale } => {
            let path = resolve_mesh_path(filename, urdf);
            if !path.is_file() {
                return Err(HandError::element(
                    urdf,
                    format!("link {link:?}"),
                    format!("mesh file {} does not exist", path.display()),
                ));
            }
            let s = scale.map_or(Vector3::repeat(1.0), |s| Vector3::new(s[0], s[1], s[2]));
            if s.iter().any(|c| !c.is_finite() || *c == 0.0) {
                return Err(HandError::element(
                    urdf,
                    format!("link {link:?}"),
                    format!("mesh scale {s:?} must be finite and non-zero"),
                ));
            }
            let Some(cache) = cache else { return Ok(None) };
            let mesh = cache.load(&path, s).map_err(|e| HandError::Mesh {
                file: urdf.to_path_buf(),
                link: link.to_string(),
                source: Box::new(e),
            })?;
            Shape::Mesh { file: path, scale: s, mesh }
        }
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn package_paths_resolve_against_the_enclosing_package() {
        let root = std::env::temp_dir().join(format!("semgrasp_pkg_{}", std::process::id()));
        let urdf = root.join("my_hand/urdf/hand.urdf");
        std::fs::create_dir_all(urdf.parent().unwrap()).unwrap();
        assert_eq!(
            resolve_mesh_path("package://my_hand/meshes/a.stl", &urdf),
            root.join("my_hand/meshes/a.stl")
        );
        std::fs::create_dir_all(root.join("renamed")).unwrap();
        std::fs::write(root.join("renamed/package.xml"), "<package><name>other_pkg</name></package>")
            .unwrap();
        let urdf2 = root.join("renamed/hand.urdf");
        assert_eq!(resolve_mesh_path("package://other_pkg/m/b.dae", &urdf2), root.join("renamed/m/b.dae"));
        assert_eq!(resolve_mesh_path("meshes/c.obj", &urdf), root.join("my_hand/urdf/meshes/c.obj"));
        assert_eq!(resolve_mesh_path("file:///abs/d.stl", &urdf), PathBuf::from("/abs/d.stl"));
        let _ = std::fs::remove_dir_all(&root);
    }
}
