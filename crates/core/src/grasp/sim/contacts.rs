//! Contacts between the hand and the object at the end of a simulation.
//!
//! In: link poses (object frame), the [`HandBody`], the [`ObjectShape`], the threshold τ.
//! Out: [`SimContact`]s: every point on the object surface within τ of a link, with the
//! normal pointing into the object (`docs/conventions.md`). Per touching triangle: the closest
//! point of the pair; the link's hull vertices lying over the triangle within τ of its plane;
//! the corners of a link face's overlap with the triangle where the face lies flat on it; the
//! triangle's corners within τ of the link. Near-duplicates (normals within 1e-3 rad,
//! points within 0.3 mm) merge, keeping the smallest gap; where many points share a normal (a
//! link resting flat on a face) only the corners of their outline in the tangent plane stay.
//! A gripper's pad that touches adds the patch under its gripping face ([`super::pad`]).

use super::body::HandBody;
use super::climb::Climb;
use super::convert;
use super::distance::{StaticShape, lowest_of, vertex_gap};
use super::gjk::{self, Outcome, Seed};
use super::object::{ObjectShape, Sphere};
use nalgebra::{Isometry3, Point3, Unit, Vector3};
use parry3d_f64::math::Pose;
use parry3d_f64::query::{ClosestPoints, PointQuery, closest_points};
use parry3d_f64::shape::ConvexPolyhedron;

/// A contact on the object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimContact {
    /// The point on the object surface (object frame).
    pub point: Point3<f64>,
    /// Unit normal pointing into the object.
    pub normal: Unit<Vector3<f64>>,
    /// The link touching it.
    pub link: usize,
    /// That link's finger.
    pub finger: Option<usize>,
    /// The gap between link and object there (m, 0 when touching or overlapping).
    pub distance: f64,
}

/// Normals closer than this (rad) are the same.
pub const SAME_NORMAL: f64 = 1e-3;
/// Points closer than this (m) with the same normal are the same contact.
pub const SAME_POINT: f64 = 3e-4;

/// The face planes of `shape` placed at `pose`: outward unit normal n and offset c, the
/// piece lying where `n·x ≤ c`.
fn face_planes(shape: &ConvexPolyhedron, pose: &Isometry3<f64>, out: &mut Vec<(Vector3<f64>, f64)>) {
    out.clear();
    let adj = shape.vertices_adj_to_face();
    for f in shape.faces() {
        let n = pose.rotation * convert::to_vec(f.normal);
        let v = pose * convert::to_point(shape.points()[adj[f.first_vertex_or_edge as usize] as usize]);
        out.push((n, n.dot(&v.coords)));
    }
}

/// A lower bound on the distance between the piece of `faces` and the convex hull of `pts`:
/// the largest gap, over the face planes, by which every point lies beyond one.
fn beyond(faces: &[(Vector3<f64>, f64)], pts: &[Point3<f64>]) -> f64 {
    faces
        .iter()
        .map(|(n, c)| pts.iter().map(|p| n.dot(&p.coords) - c).fold(f64::INFINITY, f64::min))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// What an earlier query knew about a (piece, cluster) pair, to start from: a separating
/// direction (from the piece to the cluster) and the last GJK simplices against the
/// cluster's box and hull. Any direction gives a valid plane bound, so stale hints cost
/// only speed.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CoverHint {
    /// The last separation direction.
    pub dir: Option<Vector3<f64>>,
    /// The last simplices: against the box, against the hull.
    pub seeds: [Seed; 2],
}

/// All contacts of the links at `poses` with the object; `hint(piece, cluster)` says what
/// the advancement last knew about a pair; `queries` counts distance queries.
pub fn object_contacts(
    body: &HandBody,
    object: &ObjectShape,
    poses: &[Isometry3<f64>],
    tau: f64,
    hint: &dyn Fn(usize, usize) -> CoverHint,
    queries: &mut u32,
) -> Vec<SimContact> {
    let mut out = Vec::new();
    let mut world = Vec::new();
    let mut faces = Vec::new();
    for (li, geoms) in body.link_geoms.iter().enumerate() {
        let mut found = Vec::new();
        for &g in geoms {
            let geom = &body.geoms[g];
            let pose = poses[li];
            let ppose = convert::pose(&pose);
            let sphere = geom.sphere_at(&pose);
            let near = |s: &Sphere| (s.center - sphere.center).norm() - s.radius - sphere.radius < tau;
            world.clear();
            world.extend(geom.placed(&pose));
            face_planes(&geom.shape, &pose, &mut faces);
            let mut lowest_at = 0;
            let piece = geom.piece(&pose, &ppose, &world);
            for (c, cl) in object.clusters.iter().enumerate().filter(|(_, c)| near(&c.sphere)) {
                let proofs = hint(g, c);
                // The last separation plane, then the box's and the hull's certified gaps,
                // clear the cluster; the hull's plane clears most triangles at 3 dot
                // products each.
                let plane = proofs.dir.map(|n| (n, piece.support(&n)));
                let clears = |pts: &[parry3d_f64::math::Vector]| {
                    plane.is_some_and(|(n, sup)| lowest_of(pts, &n) - sup >= tau)
                };
                if cl.obb.as_ref().is_some_and(|b| clears(b.points()))
                    || cl.hull.as_ref().is_some_and(|h| clears(h.points()))
                {
                    continue;
                }
                if let Some(b) = &cl.obb {
                    let g = vertex_gap(&piece, &StaticShape::object(b), None, &proofs.seeds[0]);
                    *queries += 1;
                    if g.is_some_and(|g| g.lower >= tau) {
                        continue;
                    }
                }
                let plane = match &cl.hull {
                    Some(h) => {
                        let g = vertex_gap(
                            &piece,
                            &StaticShape::object(h).with_graph(&cl.graph),
                            None,
                            &proofs.seeds[1],
                        );
                        *queries += 1;
                        match g {
                            Some(g) if g.lower >= tau => continue,
                            Some(g) => Some((g.normal, piece.support(&g.normal))),
                            None => None,
                        }
                    }
                    None => None,
                };
                for &t in cl.triangles.iter().filter(|&&t| near(&object.spheres[t as usize])) {
                    let tri = &object.triangles[t as usize];
                    if let Some((n, sup)) = plane {
                        let far = tri
                            .vertices()
                            .iter()
                            .map(|p| convert::to_vec(*p).dot(&n))
                            .fold(f64::INFINITY, f64::min);
                        if far - sup >= tau {
                            continue;
                        }
                    }
                    // Separating axes first: a face plane of the piece with all three corners τ
                    // beyond it, or the triangle's plane with the piece τ outside it, bounds
                    // the distance at τ or more, so GJK would find the pair too far apart.
                    let corners = tri.vertices().map(convert::to_point);
                    let n_out = object.normals[t as usize];
                    let into = convert::vec(&-n_out);
                    // A detailed piece climbs to its lowest vertex and leaves the face planes to
                    // GJK, which climbs too (cheaper than a pass over its thousands of faces).
                    lowest_at = piece.climb().support(&world, into, lowest_at);
                    let above = n_out.dot(&(convert::to_point(world[lowest_at]) - corners[0]));
                    if above >= tau || (piece.graph.is_none() && beyond(&faces, &corners) >= tau) {
                        continue;
                    }
                    *queries += 1;
                    // From the piece to a triangle it touches is mostly into the object.
                    let (gap, a, b) = match gjk::query(
                        &world,
                        piece.climb(),
                        tri.vertices(),
                        Climb::Scan,
                        gjk::Start::Toward(into),
                        gjk::Stop::EXACT,
                    ) {
                        Outcome::Separated { upper, .. } if upper >= tau => continue,
                        Outcome::Separated { a, b, upper, .. } => {
                            (upper, convert::to_point(a), convert::to_point(b))
                        }
                        _ => match closest_points(&ppose, &geom.shape, &Pose::IDENTITY, tri, tau) {
                            Ok(ClosestPoints::WithinMargin(a, b)) => {
                                let (a, b) = (convert::to_point(a), convert::to_point(b));
                                ((b - a).norm(), a, b)
                            }
                            Ok(ClosestPoints::Intersecting) => (0.0, Point3::origin(), Point3::origin()),
                            _ => continue,
                        },
                    };
                    if gap > 0.0 {
                        let normal = if inside(&corners, &n_out, &b, 1e-6) || gap < 1e-7 {
                            -n_out
                        } else {
                            (b - a) / gap
                        };
                        found.push((b, normal, gap));
                    }
                    for v in &world {
                        let v = convert::to_point(*v);
                        let h = (v - corners[0]).dot(&n_out);
                        if h.abs() < tau && inside(&corners, &n_out, &v, 0.0) {
                            found.push((v - n_out * h, -n_out, h.max(0.0)));
                        }
                    }
                    flat_patch(&geom.shape, &faces, &world, &corners, &n_out, tau, &mut found);
                    // A corner beyond τ of the piece's supporting plane along the pair's
                    // direction is beyond τ of the piece.
                    let sep = (gap > 0.0).then(|| {
                        let n = (b - a) / gap;
                        (n, piece.support(&n))
                    });
                    for (c, v) in corners.iter().zip(tri.vertices()) {
                        if sep.is_some_and(|(n, sup)| n.dot(&c.coords) - sup >= tau)
                            || (piece.graph.is_none() && beyond(&faces, std::slice::from_ref(c)) >= tau)
                        {
                            continue;
                        }
                        // The corner's nearest point on the piece (`None`: inside it).
                        let hint = sep.map_or(into, |(n, _)| convert::vec(&n));
                        let near = match gjk::query(
                            &world,
                            piece.climb(),
                            std::slice::from_ref(v),
                            Climb::Scan,
                            gjk::Start::Toward(hint),
                            gjk::Stop::EXACT,
                        ) {
                            Outcome::Separated { a, .. } => Some(convert::to_point(a)),
                            _ => {
                                let proj = geom.shape.project_point(&ppose, *v, true);
                                (!proj.is_inside).then(|| convert::to_point(proj.point))
                            }
                        };
                        let d = near.map_or(0.0, |p| (c - p).norm());
                        if d < tau {
                            let normal = match near {
                                Some(p) if d > 1e-7 => (c - p) / d,
                                _ => -n_out,
                            };
                            found.push((*c, normal, d));
                        }
                    }
                }
            }
        }
        // A pad that touches conforms to the surface under its gripping face.
        if body.pad_pair.is_some_and(|(_, p)| p.contains(&li)) && !found.is_empty() {
            super::pad::pad_patch(body, object, poses, li, tau, &mut found);
        }
        for (point, normal, distance) in reduce(found) {
            out.push(SimContact {
                point,
                normal: Unit::new_normalize(normal),
                link: li,
                finger: body.link_finger[li],
                distance,
            });
        }
    }
    out
}

/// Where a face of the piece lies flat on the triangle (antiparallel normals within
/// [`SAME_NORMAL`], every face vertex within τ of the triangle's plane): the corners of their
/// overlap, the face clipped by the triangle's edges in the triangle's plane. A pad on a
/// larger face gives its own corners, a pad over a face's edge the corners where the edges
/// cross: the patch.
fn flat_patch(
    shape: &ConvexPolyhedron,
    faces: &[(Vector3<f64>, f64)],
    world: &[parry3d_f64::math::Vector],
    corners: &[Point3<f64>; 3],
    n_out: &Vector3<f64>,
    tau: f64,
    found: &mut Vec<(Point3<f64>, Vector3<f64>, f64)>,
) {
    let adj = shape.vertices_adj_to_face();
    let cos_same = SAME_NORMAL.cos();
    for (f, (normal, _)) in shape.faces().iter().zip(faces) {
        if normal.dot(n_out) > -cos_same {
            continue;
        }
        let first = f.first_vertex_or_edge as usize;
        let ids = &adj[first..first + f.num_vertices_or_edges as usize];
        let mut poly: Vec<Point3<f64>> = Vec::with_capacity(ids.len() + 3);
        let mut height = 0.0;
        for &i in ids {
            let v = convert::to_point(world[i as usize]);
            let h = (v - corners[0]).dot(n_out);
            if h.abs() >= tau {
                poly.clear();
                break;
            }
            height += h / ids.len() as f64;
            poly.push(v - n_out * h);
        }
        if poly.len() < 3 {
            continue;
        }
        // The face's vertices in order about their centre (in the triangle's plane).
        let c = Point3::from(poly.iter().map(|p| p.coords).sum::<Vector3<f64>>() / poly.len() as f64);
        let t1 = (poly[0] - c).normalize();
        let t2 = n_out.cross(&t1);
        poly.sort_by(|a, b| {
            (a - c).dot(&t2).atan2((a - c).dot(&t1)).total_cmp(&(b - c).dot(&t2).atan2((b - c).dot(&t1)))
        });
        for k in 0..3 {
            let (a, b) = (corners[k], corners[(k + 1) % 3]);
            let side = |p: &Point3<f64>| (b - a).cross(&(p - a)).dot(n_out);
            let mut next = Vec::with_capacity(poly.len() + 1);
            for i in 0..poly.len() {
                let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
                let (sp, sq) = (side(&p), side(&q));
                if sp >= 0.0 {
                    next.push(p);
                }
                if (sp >= 0.0) != (sq >= 0.0) {
                    next.push(p + (q - p) * (sp / (sp - sq)));
                }
            }
            poly = next;
            if poly.is_empty() {
                return;
            }
        }
        found.extend(poly.into_iter().map(|p| (p, -n_out, height.max(0.0))));
    }
}

/// Whether `p`, projected along `n`, lies inside the triangle at least `margin` from its edges.
fn inside(c: &[Point3<f64>; 3], n: &Vector3<f64>, p: &Point3<f64>, margin: f64) -> bool {
    (0..3).all(|i| {
        let (a, b) = (c[i], c[(i + 1) % 3]);
        let e = b - a;
        let len = e.norm();
        len > 0.0 && e.cross(&(p - a)).dot(n) / len >= margin
    })
}

/// Merges near-duplicates and keeps the outline of flat patches.
fn reduce(found: Vec<(Point3<f64>, Vector3<f64>, f64)>) -> Vec<(Point3<f64>, Vector3<f64>, f64)> {
    // Unit normals: an angle below SAME_NORMAL is a cosine above its cosine (no acos).
    let cos_same = SAME_NORMAL.cos();
    let same_n = |a: &Vector3<f64>, b: &Vector3<f64>| a.dot(b) > cos_same;
    let mut kept: Vec<(Point3<f64>, Vector3<f64>, f64)> = Vec::new();
    let mut sorted = found;
    sorted.sort_by(|a, b| a.2.total_cmp(&b.2));
    for c in sorted {
        let c = (c.0, c.1.normalize(), c.2);
        if !kept.iter().any(|k| (k.0 - c.0).norm() < SAME_POINT && same_n(&k.1, &c.1)) {
            kept.push(c);
        }
    }
    let mut out = Vec::new();
    let mut used = vec![false; kept.len()];
    for i in 0..kept.len() {
        if used[i] {
            continue;
        }
        let group: Vec<usize> =
            (i..kept.len()).filter(|&j| !used[j] && same_n(&kept[i].1, &kept[j].1)).collect();
        for &j in &group {
            used[j] = true;
        }
        if group.len() <= 4 {
            out.extend(group.iter().map(|&j| kept[j]));
            continue;
        }
        let n = kept[i].1;
        let t1 = n.cross(&if n.x.abs() > 0.9 { Vector3::y() } else { Vector3::x() }).normalize();
        let t2 = n.cross(&t1);
        let pts: Vec<(f64, f64, usize)> =
            group.iter().map(|&j| (kept[j].0.coords.dot(&t1), kept[j].0.coords.dot(&t2), j)).collect();
        out.extend(outline(pts).into_iter().map(|j| kept[j]));
    }
    out
}

/// Convex outline (monotone chain) of 2D points; returns their tags, collinear points dropped.
fn outline(mut pts: Vec<(f64, f64, usize)>) -> Vec<usize> {
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let cross = |o: &(f64, f64, usize), a: &(f64, f64, usize), b: &(f64, f64, usize)| {
        (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0)
    };
    let chain = |it: &mut dyn Iterator<Item = &(f64, f64, usize)>| {
        let mut h: Vec<(f64, f64, usize)> = Vec::new();
        for p in it {
            while h.len() >= 2 && cross(&h[h.len() - 2], &h[h.len() - 1], p) <= 1e-14 {
                h.pop();
            }
            h.push(*p);
        }
        h.pop();
        h
    };
    let mut hull = chain(&mut pts.iter());
    hull.extend(chain(&mut pts.iter().rev()));
    let mut tags: Vec<usize> = hull.into_iter().map(|p| p.2).collect();
    tags.dedup();
    tags
}
