//! A gripper's pads conform to the surface they squeeze.
//!
//! In: the link poses at the end of a simulation, the [`HandBody`]'s pad pair, the
//! [`ObjectShape`]. Out: for a pad that touches the object, the patch under its gripping face:
//! points on the object surface within [`PAD_COMPLIANCE`] (plus the contact threshold) of the
//! face's plane, sampled on a grid over the face, each with the face's normal (the direction
//! the pad pushes). [`super::contacts`] merges them with the rigid contacts and keeps the
//! patch's outline.
//!
//! Why: a rigid pad on a scanned face touches the scan's one or two highest bumps, so two pads
//! would resist no torque about the closing axis, which a real gripper's pads (and the cardboard
//! or plastic they press) do once they give by a fraction of a millimetre under the squeeze.

use super::body::HandBody;
use super::convert;
use super::object::ObjectShape;
use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::query::{Ray, RayCast};

/// How far (m) a pad and the surface under it give under the squeeze: the patch is the
/// surface within this of the gripping face's plane beyond the contact threshold.
pub const PAD_COMPLIANCE: f64 = 5e-4;
/// Samples per side of the gripping face's bounding rectangle.
const GRID: usize = 9;
/// The gripping face agrees with its contact's normal within this angle's cosine (60°).
const FACING: f64 = 0.5;
/// The surface under a sample faces the pad within this angle's cosine (20°): a steeper one
/// (a rounded edge, a bevel) is not pressed flat.
const SURFACE_FACING: f64 = 0.94;

/// A convex face of a pad's piece, placed (object frame): its centre, unit outward normal, a
/// tangent basis and its vertices about the centre in that basis, counter-clockwise.
struct Face {
    c: Point3<f64>,
    n: Vector3<f64>,
    t1: Vector3<f64>,
    t2: Vector3<f64>,
    ring: Vec<(f64, f64)>,
}

impl Face {
    fn new(poly: &[Point3<f64>], n: Vector3<f64>) -> Option<Face> {
        if poly.len() < 3 {
            return None;
        }
        let c = Point3::from(poly.iter().map(|p| p.coords).sum::<Vector3<f64>>() / poly.len() as f64);
        let t1 = n.cross(&if n.x.abs() > 0.9 { Vector3::y() } else { Vector3::x() }).normalize();
        let t2 = n.cross(&t1);
        let mut ring: Vec<(f64, f64)> = poly.iter().map(|p| ((p - c).dot(&t1), (p - c).dot(&t2))).collect();
        ring.sort_by(|a, b| a.1.atan2(a.0).total_cmp(&b.1.atan2(b.0)));
        Some(Face { c, n, t1, t2, ring })
    }

    /// `p`'s place in the face's tangent basis.
    fn uv(&self, p: &Point3<f64>) -> (f64, f64) {
        ((p - self.c).dot(&self.t1), (p - self.c).dot(&self.t2))
    }

    /// Whether (u, v) lies inside the face or within `margin` of it: on the inner side of every
    /// edge's line, `margin` out.
    fn inside(&self, (u, v): (f64, f64), margin: f64) -> bool {
        let r = &self.ring;
        (0..r.len()).all(|i| {
            let (a, b) = (r[i], r[(i + 1) % r.len()]);
            let len = (b.0 - a.0).hypot(b.1 - a.1);
            len == 0.0 || (b.0 - a.0) * (v - a.1) - (b.1 - a.1) * (u - a.0) >= -margin * len
        })
    }
}

/// The face of `pad` (at `poses`) that its contacts in `found` press with: of the faces within
/// τ of a contact point (its plane, and the face itself seen along its normal), the one whose
/// outward normal agrees best with that contact's normal; `None` when none agrees within 60°
/// (the pad touches with an edge or a corner).
fn gripping_face(
    body: &HandBody,
    poses: &[Isometry3<f64>],
    pad: usize,
    tau: f64,
    found: &[(Point3<f64>, Vector3<f64>, f64)],
) -> Option<Face> {
    let mut best: Option<(f64, Face)> = None;
    for &g in &body.link_geoms[pad] {
        let shape = &body.geoms[g].shape;
        let adj = shape.vertices_adj_to_face();
        for f in shape.faces() {
            let n = poses[pad].rotation * convert::to_vec(f.normal);
            let first = f.first_vertex_or_edge as usize;
            let ids = &adj[first..first + f.num_vertices_or_edges as usize];
            let poly: Vec<Point3<f64>> =
                ids.iter().map(|&i| poses[pad] * convert::to_point(shape.points()[i as usize])).collect();
            let Some(face) = Face::new(&poly, n) else { continue };
            let score = found
                .iter()
                .filter(|(p, ..)| (p - face.c).dot(&n).abs() <= tau + 1e-9 && face.inside(face.uv(p), tau))
                .map(|(_, nc, _)| n.dot(&nc.normalize()))
                .fold(f64::NEG_INFINITY, f64::max);
            if score > FACING && best.as_ref().is_none_or(|b| score > b.0) {
                best = Some((score, face));
            }
        }
    }
    best.map(|(_, face)| face)
}

/// The patch under `pad`'s gripping face (see the module docs), pushed onto `found` as
/// (point, normal into the object, gap).
pub fn pad_patch(
    body: &HandBody,
    object: &ObjectShape,
    poses: &[Isometry3<f64>],
    pad: usize,
    tau: f64,
    found: &mut Vec<(Point3<f64>, Vector3<f64>, f64)>,
) {
    let Some(face) = gripping_face(body, poses, pad, tau, found) else { return };
    let (c, n, t1, t2) = (face.c, face.n, face.t1, face.t2);
    let r = &face.ring;
    let (lo, hi) = r
        .iter()
        .fold((r[0], r[0]), |(lo, hi), &(u, v)| ((lo.0.min(u), lo.1.min(v)), (hi.0.max(u), hi.1.max(v))));
    // From just behind the face (inside the pad) along its normal, so that a surface the face
    // already grazes is found too.
    let back = 1e-3;
    let reach = tau + PAD_COMPLIANCE;
    for i in 0..GRID {
        for j in 0..GRID {
            let u = lo.0 + (hi.0 - lo.0) * (i as f64 + 0.5) / GRID as f64;
            let v = lo.1 + (hi.1 - lo.1) * (j as f64 + 0.5) / GRID as f64;
            if !face.inside((u, v), 0.0) {
                continue;
            }
            let p = c + t1 * u + t2 * v;
            let ray = Ray::new(convert::point(&(p - n * back)), convert::vec(&n));
            let Some(hit) = object.trimesh.cast_local_ray_and_get_normal(&ray, back + reach, false) else {
                continue;
            };
            if convert::to_vec(hit.normal).dot(&n).abs() < SURFACE_FACING {
                continue;
            }
            let gap = (hit.time_of_impact - back).max(0.0);
            found.push((p + n * gap, n, gap));
        }
    }
}
