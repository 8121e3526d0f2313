//! The object as the physics check sees it: convex pieces of the scan and its mass properties.
//!
//! In: the object's mesh (object frame, metres), its mass, centre of mass and inertia. Out: an
//! [`ObjectBody`]. The pieces come from parry's V-HACD (the maintained port dimforge ships with
//! parry) with each piece the exact hull of the scan's own vertices in it; a decomposition is
//! cached under the semgrasp cache folder by a hash of the mesh and the settings, written to a
//! temporary name and renamed, so a cached file is complete.

use crate::ValidateError;
use nalgebra::{Matrix3, Point3};
use parry3d_f64::math::Vector;
use parry3d_f64::transformation::vhacd::{VHACD, VHACDParameters};
use std::path::{Path, PathBuf};

/// V-HACD voxel resolution (per the longest side).
pub const RESOLUTION: u32 = 48;
/// V-HACD concavity (fraction of the object's size).
pub const CONCAVITY: f64 = 0.01;
/// At most this many pieces.
pub const MAX_PIECES: u32 = 64;
/// Bumped when the decomposition or its file changes.
const CACHE_FORMAT: u32 = 1;

/// A triangle mesh: positions (object frame) and triangles.
pub type TriangleMesh = (Vec<Point3<f64>>, Vec<[u32; 3]>);

/// The free object.
#[derive(Debug, Clone)]
pub struct ObjectBody {
    /// Convex pieces: each a point set whose hull is the piece (object frame).
    pub pieces: Vec<Vec<Point3<f64>>>,
    /// The scan itself (positions, triangles), collided as a triangle mesh instead of the
    /// pieces when given.
    pub mesh: Option<TriangleMesh>,
    /// Mass (kg).
    pub mass: f64,
    /// Centre of mass (object frame).
    pub center_of_mass: Point3<f64>,
    /// Inertia tensor about the centre of mass (object axes, kg·m²).
    pub inertia: Matrix3<f64>,
}

fn hash(positions: &[Point3<f64>], triangles: &[[u32; 3]]) -> u64 {
    let mut h = semgrasp_core::fnv::Fnv::new();
    let mut eat = |bytes: &[u8]| h.eat(bytes.iter().copied());
    eat(&CACHE_FORMAT.to_le_bytes());
    eat(&RESOLUTION.to_le_bytes());
    eat(&CONCAVITY.to_le_bytes());
    eat(&MAX_PIECES.to_le_bytes());
    for p in positions {
        for c in [p.x, p.y, p.z] {
            eat(&c.to_le_bytes());
        }
    }
    for t in triangles {
        for i in t {
            eat(&i.to_le_bytes());
        }
    }
    h.finish()
}

/// Decomposes a mesh into convex pieces (no cache).
pub fn decompose(
    positions: &[Point3<f64>],
    triangles: &[[u32; 3]],
) -> Result<Vec<Vec<Point3<f64>>>, ValidateError> {
    if positions.is_empty() || triangles.is_empty() {
        return Err(ValidateError::Input("the object mesh has no triangles".into()));
    }
    if let Some(t) = triangles.iter().find(|t| t.iter().any(|&i| i as usize >= positions.len())) {
        return Err(ValidateError::Input(format!(
            "a triangle {t:?} names a vertex beyond {}",
            positions.len()
        )));
    }
    let points: Vec<Vector> = positions.iter().map(|p| Vector::new(p.x, p.y, p.z)).collect();
    let params = VHACDParameters {
        resolution: RESOLUTION,
        concavity: CONCAVITY,
        max_convex_hulls: MAX_PIECES,
        ..VHACDParameters::default()
    };
    let decomposition = VHACD::decompose(&params, &points, triangles, true);
    let pieces: Vec<Vec<Point3<f64>>> = decomposition
        .compute_exact_convex_hulls(&points, triangles)
        .into_iter()
        .map(|(v, _)| v.into_iter().map(|p| Point3::new(p.x, p.y, p.z)).collect::<Vec<_>>())
        .filter(|v: &Vec<Point3<f64>>| v.len() >= 4)
        .collect();
    if pieces.is_empty() {
        return Err(ValidateError::Input("the convex decomposition of the object found no piece".into()));
    }
    Ok(pieces)
}

/// [`decompose`] through the cache folder `cache` (`None`: no cache). A cache file that cannot
/// be read is recomputed and rewritten; one that cannot be written is skipped.
pub fn decompose_cached(
    positions: &[Point3<f64>],
    triangles: &[[u32; 3]],
    cache: Option<&Path>,
) -> Result<Vec<Vec<Point3<f64>>>, ValidateError> {
    let file: Option<PathBuf> =
        cache.map(|d| d.join(format!("vhacd-{:016x}.json", hash(positions, triangles))));
    if let Some(f) = &file
        && let Ok(text) = std::fs::read_to_string(f)
        && let Ok(parts) = serde_json::from_str::<Vec<Vec<[f64; 3]>>>(&text)
        && !parts.is_empty()
    {
        return Ok(parts.into_iter().map(|v| v.into_iter().map(Point3::from).collect()).collect());
    }
    let pieces = decompose(positions, triangles)?;
    if let Some(f) = &file {
        let raw: Vec<Vec<[f64; 3]>> =
            pieces.iter().map(|v| v.iter().map(|p| [p.x, p.y, p.z]).collect()).collect();
        if let Ok(text) = serde_json::to_string(&raw) {
            semgrasp_core::grasp::hand::assets::write_cache_file(f, &text);
        }
    }
    Ok(pieces)
}
