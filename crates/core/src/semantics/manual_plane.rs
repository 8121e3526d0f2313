//! Stable planes the teacher models by hand: new resting poses the computed model missed (a mug
//! on its rim, a pose a fixture forces) and edits of computed planes (tilted, or moved to
//! another face).
//!
//! In: a normal (and, in files, the point it implies) per plane, the object's hull and centre of
//! mass. Out: [`ManualPlane`]s that support the hull, and the object's effective stable-plane
//! list ([`effective`]): the computed planes with the edited ones replaced in place, then the
//! new ones, the indices `stable:K`, grasps' `stable_planes` and `--regrasp` refer to.

use super::stable::{PlaneKind, StablePlane};
use nalgebra::{Point3, Vector3};

/// A supporting plane's point may be this far (m) from the one its normal implies in a file.
pub const POINT_TOLERANCE: f64 = 1e-3;

/// A stable plane modelled by hand.
#[derive(Debug, Clone, PartialEq)]
pub struct ManualPlane {
    /// Its name (unique among the object's manual planes).
    pub name: String,
    /// Unit outward normal (from the object towards the table).
    pub normal: Vector3<f64>,
    /// The centre of mass projected onto the plane, which supports the hull.
    pub point: Point3<f64>,
    /// Resting probability, if the teacher knows one; an edit without one keeps the
    /// probability of the plane it replaces, a new plane without one has 0.
    pub probability: Option<f64>,
    /// The computed plane this one replaces (an edit), or None (a new plane).
    pub replaces: Option<usize>,
}

/// A manual plane that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlaneError {
    /// The normal is zero or not finite.
    #[error("normal {0:?} is not a finite nonzero vector")]
    Normal([f64; 3]),
    /// The given point is not on the plane supporting the hull.
    #[error(
        "point {given:?} is {off_mm:.2} mm from the plane that supports the object with this normal \
         (point {expected:?}); a stable plane touches the hull, no vertex beyond"
    )]
    Point {
        /// As given.
        given: [f64; 3],
        /// The centre of mass projected on the supporting plane.
        expected: [f64; 3],
        /// Distance along the normal, mm.
        off_mm: f64,
    },
    /// A probability outside [0, 1].
    #[error("probability {0} is not in [0, 1]")]
    Probability(f64),
    /// `replaces` names a computed plane the object does not have.
    #[error("replaces plane {index}, but the object has {count} computed stable planes")]
    Replaces {
        /// As given.
        index: usize,
        /// The computed planes.
        count: usize,
    },
    /// Two manual planes replace the same computed plane.
    #[error("computed plane {0} is replaced twice")]
    ReplacedTwice(usize),
    /// Three picked points on one line.
    #[error("the three points are on one line: no plane")]
    Collinear,
    /// Two planes of one object share a name.
    #[error("another stable plane has the same name")]
    Duplicate,
}

/// A set of manual planes that cannot be used, naming the plane when one is at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{error}", plane.as_ref().map_or_else(|| "stable planes: ".to_string(), |p| format!("stable plane {p:?}: ")))]
pub struct SetError {
    /// The plane at fault, if one is.
    pub plane: Option<String>,
    /// What is wrong.
    pub error: PlaneError,
}

/// Checks a set of manual planes for an object with these `computed` planes, hull and centre
/// of mass: each plane ([`ManualPlane::checked`]: supporting the hull, put exactly on it), the
/// names distinct, every `replaces` a computed plane and none twice ([`effective`]). Returns the
/// planes as checked.
pub fn checked_all(
    planes: &[ManualPlane],
    computed: &[StablePlane],
    hull: &[Point3<f64>],
    com: &Point3<f64>,
) -> Result<Vec<ManualPlane>, SetError> {
    let mut out: Vec<ManualPlane> = Vec::with_capacity(planes.len());
    for p in planes {
        let at = |error| SetError { plane: Some(p.name.clone()), error };
        if out.iter().any(|o| o.name == p.name) {
            return Err(at(PlaneError::Duplicate));
        }
        out.push(p.clone().checked(hull, com).map_err(at)?);
    }
    effective(computed, &out).map_err(|error| SetError { plane: None, error })?;
    Ok(out)
}

/// `n` as a unit vector: as it is when its length is 1 to 1e-12 (so a stored or exported normal
/// reads back bit for bit), else normalised; None when zero or not finite.
pub fn unit(n: Vector3<f64>) -> Option<Vector3<f64>> {
    if !n.iter().all(|x| x.is_finite()) {
        return None;
    }
    let len = n.norm();
    if (len - 1.0).abs() <= 1e-12 { Some(n) } else { n.try_normalize(1e-12) }
}

/// Where `hull` touches the plane with outward normal `n`: the centre of mass projected on it.
fn supporting_point(n: &Vector3<f64>, hull: &[Point3<f64>], com: &Point3<f64>) -> Point3<f64> {
    let support = hull.iter().map(|v| n.dot(&v.coords)).fold(f64::NEG_INFINITY, f64::max);
    let support = if support.is_finite() { support } else { n.dot(&com.coords) };
    com + n * (support - n.dot(&com.coords))
}

impl ManualPlane {
    /// The plane with outward normal `normal` (normalised) that supports `hull`.
    pub fn supporting(
        name: impl Into<String>,
        normal: Vector3<f64>,
        hull: &[Point3<f64>],
        com: &Point3<f64>,
    ) -> Result<ManualPlane, PlaneError> {
        let n = unit(normal).ok_or(PlaneError::Normal(normal.into()))?;
        Ok(ManualPlane {
            name: name.into(),
            normal: n,
            point: supporting_point(&n, hull, com),
            probability: None,
            replaces: None,
        })
    }

    /// The plane through three picked surface points, its normal turned away from the centre of
    /// mass, then moved along the normal until it supports the hull (touches it, no vertex
    /// beyond), as a table under the object would.
    pub fn from_points(
        name: impl Into<String>,
        p: [Point3<f64>; 3],
        hull: &[Point3<f64>],
        com: &Point3<f64>,
    ) -> Result<ManualPlane, PlaneError> {
        let n = (p[1] - p[0]).cross(&(p[2] - p[0])).try_normalize(1e-12).ok_or(PlaneError::Collinear)?;
        let n = if n.dot(&(p[0] - com)) < 0.0 { -n } else { n };
        ManualPlane::supporting(name, n, hull, com)
    }

    /// Checks a plane read from a file against the object: a nonzero normal, a point on the
    /// plane that supports the hull (within [`POINT_TOLERANCE`]; it is then put exactly there),
    /// a probability in [0, 1].
    pub fn checked(mut self, hull: &[Point3<f64>], com: &Point3<f64>) -> Result<ManualPlane, PlaneError> {
        let given = self.point;
        let s = ManualPlane::supporting(self.name.clone(), self.normal, hull, com)?;
        let off = s.normal.dot(&(given - s.point));
        if !off.is_finite() || off.abs() > POINT_TOLERANCE {
            return Err(PlaneError::Point {
                given: given.into(),
                expected: s.point.into(),
                off_mm: off * 1e3,
            });
        }
        if let Some(p) = self.probability
            && !(0.0..=1.0).contains(&p)
        {
            return Err(PlaneError::Probability(p));
        }
        self.normal = s.normal;
        self.point = s.point;
        Ok(self)
    }

    /// As the planner's stable plane, with the probability it has when it replaces `previous`.
    pub fn to_stable(&self, previous: Option<&StablePlane>) -> StablePlane {
        StablePlane {
            kind: PlaneKind::Facet,
            normal: self.normal,
            point: self.point,
            probability: self.probability.or(previous.map(|p| p.probability)).unwrap_or(0.0),
            margin: 0.0,
            axis: None,
            members: 1,
            first_triangle: u32::MAX,
        }
    }
}

/// The name of the teacher's plane at effective index `k` (the [`effective`] order) of an
/// object with `computed` computed planes: an edit of computed plane `k`, or an added plane.
pub fn name_at(manual: &[ManualPlane], computed: usize, k: usize) -> Option<String> {
    if k < computed {
        return manual.iter().find(|m| m.replaces == Some(k)).map(|m| m.name.clone());
    }
    manual.iter().filter(|m| m.replaces.is_none()).nth(k - computed).map(|m| m.name.clone())
}

/// The stable planes an object rests on: `computed` with each edited plane replaced in place
/// (its index kept), then the new manual planes in their order.
pub fn effective(computed: &[StablePlane], manual: &[ManualPlane]) -> Result<Vec<StablePlane>, PlaneError> {
    let mut out = computed.to_vec();
    let mut replaced = vec![false; computed.len()];
    for m in manual {
        match m.replaces {
            Some(k) if k >= computed.len() => {
                return Err(PlaneError::Replaces { index: k, count: computed.len() });
            }
            Some(k) if replaced[k] => return Err(PlaneError::ReplacedTwice(k)),
            Some(k) => {
                replaced[k] = true;
                out[k] = m.to_stable(Some(&computed[k]));
            }
            None => out.push(m.to_stable(None)),
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cube() -> (Vec<Point3<f64>>, Point3<f64>) {
        let hull = (0..8)
            .map(|k| Point3::new(f64::from(k & 1), f64::from((k >> 1) & 1), f64::from((k >> 2) & 1)))
            .collect();
        (hull, Point3::new(0.5, 0.5, 0.5))
    }

    #[test]
    fn a_plane_from_three_points_supports_the_hull_and_faces_away_from_the_centre() {
        let (hull, com) = cube();
        // Three points picked on the top face, slightly inside.
        let picked = [Point3::new(0.1, 0.1, 0.98), Point3::new(0.9, 0.1, 0.98), Point3::new(0.1, 0.9, 0.98)];
        let p = ManualPlane::from_points("top", picked, &hull, &com).unwrap();
        assert!((p.normal - Vector3::z()).norm() < 1e-12);
        assert!((p.point - Point3::new(0.5, 0.5, 1.0)).norm() < 1e-12);
        // Picked the other way round: the same plane.
        let q = ManualPlane::from_points("top", [picked[0], picked[2], picked[1]], &hull, &com).unwrap();
        assert_eq!(p, q);
        let e = ManualPlane::from_points("x", [picked[0], picked[0], picked[1]], &hull, &com);
        assert_eq!(e, Err(PlaneError::Collinear));
    }

    #[test]
    fn a_tilted_plane_touches_the_cube_at_its_corner() {
        let (hull, com) = cube();
        let n = Vector3::new(1.0, 1.0, 1.0);
        let p = ManualPlane::supporting("corner", n, &hull, &com).unwrap();
        // The corner (1, 1, 1) is the support: n·(1,1,1) = √3; every vertex on or inside.
        assert!((p.normal.dot(&p.point.coords) - 3f64.sqrt()).abs() < 1e-12);
        assert!(hull.iter().all(|v| p.normal.dot(&(v - p.point)) <= 1e-12));
        // A file's point 0.5 mm off is put on the plane; 2 mm off is refused.
        let mut f = p.clone();
        f.point += p.normal * 5e-4;
        assert_eq!(f.checked(&hull, &com).unwrap().point, p.point);
        let mut g = p.clone();
        g.point -= p.normal * 2e-3;
        let e = g.checked(&hull, &com).unwrap_err().to_string();
        assert!(e.contains("-2.00 mm") && e.contains("supports"), "{e}");
        assert!(ManualPlane::supporting("z", Vector3::zeros(), &hull, &com).is_err());
        assert!(ManualPlane::supporting("n", Vector3::new(f64::NAN, 0.0, 1.0), &hull, &com).is_err());
    }

    #[test]
    fn edits_keep_their_index_and_probability_and_new_planes_follow() {
        let (hull, com) = cube();
        let computed: Vec<StablePlane> = [-Vector3::z(), Vector3::x()]
            .iter()
            .enumerate()
            .map(|(i, n)| {
                let mut s = ManualPlane::supporting("c", *n, &hull, &com).unwrap().to_stable(None);
                s.probability = 0.6 - 0.2 * i as f64;
                s
            })
            .collect();
        let mut tilt = ManualPlane::supporting("tilt", Vector3::new(0.1, 0.0, -1.0), &hull, &com).unwrap();
        tilt.replaces = Some(0);
        let rim = ManualPlane::supporting("rim", Vector3::y(), &hull, &com).unwrap();
        let all = effective(&computed, &[rim.clone(), tilt.clone()]).unwrap();
        assert_eq!(all.len(), 3);
        assert_eq!(all[0].normal, tilt.normal);
        assert_eq!(all[0].probability, 0.6);
        assert_eq!(all[1], computed[1]);
        assert_eq!((all[2].normal, all[2].probability), (rim.normal, 0.0));
        tilt.replaces = Some(2);
        assert_eq!(effective(&computed, &[tilt.clone()]), Err(PlaneError::Replaces { index: 2, count: 2 }));
        tilt.replaces = Some(1);
        assert_eq!(effective(&computed, &[tilt.clone(), tilt]), Err(PlaneError::ReplacedTwice(1)));
    }
}
