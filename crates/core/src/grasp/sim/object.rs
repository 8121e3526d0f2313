//! The object as the simulation sees it: its triangles, and a conservative cover of convex
//! pieces for the early advancement iterations.
//!
//! In: a [`Mesh`] in the object frame (metres, outward winding), as its collision surface
//! ([`super::simplify`]: a scan over 65,536 triangles simplified within τ). Out:
//! [`ObjectShape`]: the triangles with bounding spheres and outward normals, clusters of nearby triangles (by
//! recursive median splits) each with the convex hull of its vertices, and a parry `TriMesh`
//! for exact checks. A cluster's hull contains its triangles, so the distance to the hull
//! never exceeds the distance to them: advancing on hulls is conservative, and the triangles
//! take over near contact.

use super::SimError;
use super::climb::{Climb, Graph};
use super::convert;
use super::gjk;
use super::simplify::collision_surface;
use crate::semantics::Mesh;
use crate::semantics::hull::ConvexHull;
use crate::semantics::obb::oriented_bounding_box;
use nalgebra::{Point3, Vector3};
use parry3d_f64::math::Vector;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::{ConvexPolyhedron, TriMesh, TriMeshFlags, Triangle};
use rayon::prelude::*;

/// A bounding sphere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub center: Point3<f64>,
    /// Radius.
    pub radius: f64,
}

impl Sphere {
    /// The sphere about the box centre of `points` that holds them all.
    pub fn around<'a>(points: impl Iterator<Item = &'a Point3<f64>> + Clone) -> Sphere {
        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for p in points.clone() {
            lo = lo.inf(&p.coords);
            hi = hi.sup(&p.coords);
        }
        let center = Point3::from((lo + hi) * 0.5);
        let radius = points.map(|p| (p - center).norm()).fold(0.0, f64::max);
        Sphere { center, radius }
    }
}

/// A cluster of triangles and the convex hull of their vertices.
#[derive(Debug, Clone)]
pub struct Cluster {
    /// Its triangles (indices into [`ObjectShape::triangles`]).
    pub triangles: Vec<u32>,
    /// The hull of their vertices (`None` when it has no volume; the triangles are used).
    pub hull: Option<ConvexPolyhedron>,
    /// An oriented box around the hull: 8 vertices, so its GJK is several times cheaper; its
    /// distance bounds the hull's from below, enough while the link is far.
    pub obb: Option<ConvexPolyhedron>,
    /// The hull's vertex graph (empty without a hull): supports by climbing.
    pub graph: Graph,
    /// Bounding sphere.
    pub sphere: Sphere,
    /// Runs of nearby triangles (ranges into `triangles`, at most [`GROUP_SIZE`] each) with
    /// their bounding spheres: one sphere test clears a run.
    pub groups: Vec<(std::ops::Range<usize>, Sphere)>,
}

/// The object's collision geometry.
#[derive(Debug, Clone)]
pub struct ObjectShape {
    /// The triangles as parry shapes (object frame).
    pub triangles: Vec<Triangle>,
    /// Outward unit normal per triangle.
    pub normals: Vec<Vector3<f64>>,
    /// Bounding sphere per triangle.
    pub spheres: Vec<Sphere>,
    /// Clusters covering every triangle once.
    pub clusters: Vec<Cluster>,
    /// The whole mesh, for exact checks.
    pub trimesh: TriMesh,
    /// Bounding sphere of everything.
    pub sphere: Sphere,
}

/// Triangles per cluster at most.
pub const CLUSTER_SIZE: usize = 512;
/// Triangles per culling group within a cluster at most.
pub const GROUP_SIZE: usize = 32;
/// Clusters at most: a finer scan gets bigger clusters, so that as many lie in a finger's
/// reach as on a 16k-triangle mesh.
pub const MAX_CLUSTERS: usize = 256;

impl ObjectShape {
    /// Builds the collision geometry of `mesh` on its [`collision_surface`] (a scan of more
    /// than [`SIMPLIFY_ABOVE`](super::simplify::SIMPLIFY_ABOVE) triangles simplified within
    /// 0.06 mm); degenerate triangles are skipped.
    pub fn new(mesh: &Mesh) -> Result<ObjectShape, SimError> {
        check_finite(mesh)?;
        ObjectShape::exact(&collision_surface(mesh))
    }

    /// Builds the collision geometry of `mesh` as it is, however fine.
    pub fn exact(mesh: &Mesh) -> Result<ObjectShape, SimError> {
        check_finite(mesh)?;
        build(mesh)
    }
}

fn check_finite(mesh: &Mesh) -> Result<(), SimError> {
    if mesh.positions.iter().any(|p| !p.coords.iter().all(|v| v.is_finite())) {
        return Err(SimError::Input("the object mesh has non-finite vertex coordinates".into()));
    }
    Ok(())
}

fn build(mesh: &Mesh) -> Result<ObjectShape, SimError> {
    let mut triangles = Vec::new();
    let mut normals = Vec::new();
    let mut spheres = Vec::new();
    let mut indices = Vec::new();
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let n = mesh.area_vector(t);
        let len = n.norm();
        if len < 1e-14 {
            continue;
        }
        let pts = mesh.triangle_points(t);
        triangles.push(Triangle::new(
            convert::point(&pts[0]),
            convert::point(&pts[1]),
            convert::point(&pts[2]),
        ));
        normals.push(n / len);
        spheres.push(Sphere::around(pts.iter()));
        indices.push(*tri);
    }
    if triangles.is_empty() {
        return Err(SimError::Input("the object mesh has no triangle with an area".into()));
    }
    let vertices: Vec<Vector> = mesh.positions.iter().map(convert::point).collect();
    let trimesh = TriMesh::with_flags(vertices, indices, TriMeshFlags::ORIENTED)
        .map_err(|e| SimError::Input(format!("the object mesh cannot be indexed: {e:?}")))?;
    let mut order: Vec<u32> = (0..triangles.len() as u32).collect();
    // The clusters are the leaves of the median split, built on all cores.
    let mut sizes = Vec::new();
    let size = CLUSTER_SIZE.max(triangles.len() / MAX_CLUSTERS);
    split(&spheres, &mut order, size, &mut |tris| sizes.push(tris.len()));
    let mut leaves: Vec<&mut [u32]> = Vec::with_capacity(sizes.len());
    let mut rest = order.as_mut_slice();
    for n in sizes {
        let (leaf, tail) = rest.split_at_mut(n);
        leaves.push(leaf);
        rest = tail;
    }
    let clusters: Vec<Cluster> =
        leaves.into_par_iter().map(|tris| cluster(&triangles, &normals, &spheres, tris)).collect();
    let sphere = Sphere::around(mesh.positions.iter());
    Ok(ObjectShape { triangles, normals, spheres, clusters, trimesh, sphere })
}

impl ObjectShape {
    /// Whether the convex hull of `world` (points in the object frame, all within `sphere`)
    /// overlaps some triangle. Whatever a separating plane clears is skipped: clusters whose
    /// sphere, box or hull it misses, groups and triangles whose sphere it misses, triangles
    /// [`gjk`] certifies apart. Each remaining triangle is asked of `exact`, and the first yes
    /// ends the search. `queries` counts the GJK calls.
    pub fn overlaps(
        &self,
        world: &[Vector],
        sphere: &Sphere,
        exact: &mut dyn FnMut(&Triangle) -> bool,
        queries: &mut u32,
    ) -> bool {
        let apart = |pts: &[Vector], climb: Climb, towards: &Point3<f64>, queries: &mut u32| {
            *queries += 1;
            let hint = convert::vec(&(towards - sphere.center));
            matches!(gjk::query(world, Climb::Scan, pts, climb, gjk::Start::Toward(hint), gjk::Stop::SEPARATION), gjk::Outcome::Separated { lower, .. } if lower > 0.0)
        };
        let near = |s: &Sphere| (s.center - sphere.center).norm() <= s.radius + sphere.radius;
        for c in &self.clusters {
            if !near(&c.sphere) {
                continue;
            }
            let clear = |shape: &Option<ConvexPolyhedron>, climb: Climb, queries: &mut u32| {
                shape.as_ref().is_some_and(|h| apart(h.points(), climb, &c.sphere.center, queries))
            };
            if clear(&c.obb, Climb::Scan, queries) || clear(&c.hull, Climb::Own(&c.graph), queries) {
                continue;
            }
            for (range, s) in &c.groups {
                if !near(s) {
                    continue;
                }
                for &t in &c.triangles[range.clone()] {
                    let t = t as usize;
                    let tri = &self.triangles[t];
                    if near(&self.spheres[t])
                        && !apart(tri.vertices(), Climb::Scan, &self.spheres[t].center, queries)
                        && exact(tri)
                    {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// Where the ray from `origin` along unit `dir` first meets the surface, as the distance
    /// along it (within `max`); None when it misses.
    pub fn ray_hit(&self, origin: &Point3<f64>, dir: &Vector3<f64>, max: f64) -> Option<f64> {
        use parry3d_f64::query::{Ray, RayCast};
        let ray = Ray::new(convert::point(origin), convert::vec(dir));
        self.trimesh.cast_local_ray(&ray, max, false)
    }

    /// Whether `p` lies inside the (closed, outward-wound) surface.
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        let aabb = self.trimesh.local_aabb();
        let v = convert::point(p);
        (aabb.mins.cmple(v) & v.cmple(aabb.maxs)).all()
            && self.trimesh.contains_point(&parry3d_f64::math::Pose::IDENTITY, v)
    }
}

/// The convex hull of `points` as a parry polyhedron, by semgrasp's exact quickhull on the
/// distinct points (a cluster lists each vertex once per triangle, about six times); parry's
/// own quickhull, quadratic in the points, stands in only if the polyhedron cannot be built.
fn convex(points: &[Vector]) -> Option<ConvexPolyhedron> {
    let mut seen = rustc_hash::FxHashSet::default();
    let distinct: Vec<Point3<f64>> = points
        .iter()
        .filter(|v| seen.insert([v.x.to_bits(), v.y.to_bits(), v.z.to_bits()]))
        .map(|&v| convert::to_point(v))
        .collect();
    let hull = ConvexHull::new(&distinct).ok()?;
    let vertices: Vec<Vector> = hull.vertices.iter().map(convert::point).collect();
    ConvexPolyhedron::from_convex_mesh(vertices, &hull.triangles)
        .or_else(|| ConvexPolyhedron::from_convex_hull(points))
}

/// Recursive median split of triangles on their sphere centres along the widest axis.
fn split(spheres: &[Sphere], tris: &mut [u32], size: usize, out: &mut dyn FnMut(&mut [u32])) {
    if tris.len() <= size {
        out(tris);
        return;
    }
    let (mut lo, mut hi) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
    for &t in tris.iter() {
        lo = lo.inf(&spheres[t as usize].center.coords);
        hi = hi.sup(&spheres[t as usize].center.coords);
    }
    let axis = (hi - lo).imax();
    let mid = tris.len() / 2;
    tris.select_nth_unstable_by(mid, |a, b| {
        spheres[*a as usize].center[axis].total_cmp(&spheres[*b as usize].center[axis])
    });
    let (a, b) = tris.split_at_mut(mid);
    split(spheres, a, size, out);
    split(spheres, b, size, out);
}

fn cluster(
    triangles: &[Triangle],
    normals: &[Vector3<f64>],
    spheres: &[Sphere],
    tris: &mut [u32],
) -> Cluster {
    // The same median split, continued inside the cluster, orders its triangles into groups.
    let mut sizes = Vec::new();
    split(spheres, tris, GROUP_SIZE, &mut |g| sizes.push(g.len()));
    let mut groups = Vec::with_capacity(sizes.len());
    let mut start = 0;
    for n in sizes {
        let corners: Vec<Point3<f64>> = tris[start..start + n]
            .iter()
            .flat_map(|&t| triangles[t as usize].vertices().map(convert::to_point))
            .collect();
        groups.push((start..start + n, Sphere::around(corners.iter())));
        start += n;
    }
    let mut pts: Vec<Vector> = tris.iter().flat_map(|&t| *triangles[t as usize].vertices()).collect();
    let corners: Vec<Point3<f64>> = pts.iter().map(|&v| convert::to_point(v)).collect();
    let sphere = Sphere::around(corners.iter());
    let mut hull = convex(&pts);
    if hull.is_none() {
        // A flat patch: add one point behind it (inside the object), so the hull has volume
        // and still holds every triangle.
        let n: Vector3<f64> = tris.iter().map(|&t| normals[t as usize]).sum();
        let depth = 1e-3 + 0.05 * sphere.radius;
        let behind = sphere.center - n.try_normalize(1e-12).unwrap_or(Vector3::z()) * depth;
        pts.push(convert::point(&behind));
        hull = convex(&pts);
    }
    let obb = hull.as_ref().and_then(|h| {
        let pts: Vec<Point3<f64>> = h.points().iter().map(|&v| convert::to_point(v)).collect();
        let b = oriented_bounding_box(&pts, &[]);
        let mut corners = Vec::with_capacity(8);
        for k in 0..8 {
            let s = |i: usize| if k >> i & 1 == 1 { 1.0 } else { -1.0 };
            // A hair of padding keeps rounding from letting a hull vertex poke out.
            let off: Vector3<f64> = (0..3).map(|i| b.axes[i] * s(i) * (b.half_extents[i] + 1e-9)).sum();
            corners.push(convert::point(&(b.center + off)));
        }
        ConvexPolyhedron::from_convex_hull(&corners)
    });
    let graph = hull.as_ref().map(Graph::of).unwrap_or_default();
    Cluster { triangles: tris.to_vec(), hull, obb, graph, sphere, groups }
}
