//! The resting poses the planner plans for with `stable_planes`: every stable plane, and every
//! member of a rolling family at most [`ROLL_STEP`] apart, each with its own table.
//!
//! In: an object's stable planes, collision triangles and centre of mass. Out: [`Rest`]s
//! (plane index, roll about the family's axis, the table's normal and point, the share of the
//! candidate budget), the planes' order kept, a family's members in roll order.

use crate::grasp::sim::ObjectShape;
use crate::semantics::polygon::{convex_hull_2d, plane_basis, signed_border_distance};
use crate::semantics::stable::PlaneKind;
use crate::semantics::stable::StablePlane;
use nalgebra::{Point2, Point3, Unit, UnitQuaternion, Vector3};

/// Members of a rolling family are sampled this far apart about its axis (rad): 30°.
pub const ROLL_STEP: f64 = std::f64::consts::PI / 6.0;

/// Hull vertices within this distance (m) of a member's table are its support.
pub const SUPPORT_BAND: f64 = 1e-3;

/// One resting pose and its table.
#[derive(Debug, Clone, PartialEq)]
pub struct Rest {
    /// The stable plane (index into the object's).
    pub plane: usize,
    /// Roll about the family's axis from the plane's normal (rad; 0 for a facet).
    pub roll: f64,
    /// The table's outward normal (object → table).
    pub normal: Vector3<f64>,
    /// A point of the table (the centre of mass projected onto it).
    pub point: Point3<f64>,
    /// Its share of the plane's probability.
    pub probability: f64,
}

/// The rests of an object of collision geometry `shape`, centre of mass `com` and these
/// stable planes: a facet (or a family without an axis, a sphere) is one rest; a
/// family rolling about an axis gives a member every [`ROLL_STEP`] about it where the object
/// rests (the centre of mass over the support, the hull vertices within [`SUPPORT_BAND`] of the
/// table), the plane's own normal first; the members share the plane's probability.
pub fn rests(shape: &ObjectShape, com: Point3<f64>, planes: &[StablePlane]) -> Vec<Rest> {
    let vertices: Vec<Point3<f64>> = shape
        .triangles
        .iter()
        .flat_map(|t| [t.a, t.b, t.c])
        .map(crate::grasp::sim::convert::to_point)
        .collect();
    let mut out = Vec::new();
    for (k, p) in planes.iter().enumerate() {
        let axis = match (p.kind, p.axis) {
            (PlaneKind::Rolling, Some(a)) => a.try_normalize(1e-12),
            _ => None,
        };
        let Some(axis) = axis else {
            out.push(Rest {
                plane: k,
                roll: 0.0,
                normal: p.normal,
                point: p.point,
                probability: p.probability,
            });
            continue;
        };
        let steps = (std::f64::consts::TAU / ROLL_STEP).round() as usize;
        let members: Vec<(f64, Vector3<f64>, Point3<f64>)> = (0..steps)
            .filter_map(|j| {
                let roll = ROLL_STEP * j as f64;
                let n = UnitQuaternion::from_axis_angle(&Unit::new_unchecked(axis), roll) * p.normal;
                let point = if j == 0 { Some(p.point) } else { rests_on(&vertices, &com, &n) }?;
                Some((roll, n, point))
            })
            .collect();
        let share = p.probability / members.len() as f64;
        out.extend(members.into_iter().map(|(roll, normal, point)| Rest {
            plane: k,
            roll,
            normal,
            point,
            probability: share,
        }));
    }
    out
}

/// Where the object rests on a table of outward normal `n`: the centre of mass projected onto
/// the table, if it lies over the support (the hull of the vertices within [`SUPPORT_BAND`] of
/// it, by the band's width to spare).
fn rests_on(vertices: &[Point3<f64>], com: &Point3<f64>, n: &Vector3<f64>) -> Option<Point3<f64>> {
    let top = vertices.iter().map(|v| n.dot(&v.coords)).fold(f64::NEG_INFINITY, f64::max);
    let (u, w) = plane_basis(n);
    let support: Vec<Point2<f64>> = vertices
        .iter()
        .filter(|v| n.dot(&v.coords) >= top - SUPPORT_BAND)
        .map(|v| Point2::new(u.dot(&v.coords), w.dot(&v.coords)))
        .collect();
    let hull: Vec<Point2<f64>> = convex_hull_2d(&support).into_iter().map(|i| support[i]).collect();
    let c = Point2::new(u.dot(&com.coords), w.dot(&com.coords));
    // A point or a segment is a polygon `c` always lies outside of: its distance, negated.
    let inside = !hull.is_empty() && signed_border_distance(&hull, c).0 >= -SUPPORT_BAND;
    inside.then(|| com + n * (top - n.dot(&com.coords)))
}
