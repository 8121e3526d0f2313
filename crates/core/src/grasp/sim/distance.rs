//! Certified distances between a convex link piece and a convex item.
//!
//! In: two parry shapes with poses (the first a link piece with its hull vertices). Out: the
//! pair's gap as an interval `[lower, upper]` with a unit direction n from the piece to the
//! item. GJK's witness points lie on the shapes, so their distance is an upper bound; the
//! supporting planes along n give the lower bound `min_item n·x − max_piece n·x`, which holds
//! for any n. parry's f32 GJK can report an overlap that is not there, or stop short of the
//! closest points (seen on a box against a triangle of the soup can); the query is then asked
//! the other way round, and only the certified bounds are used. Pieces against triangles and
//! polyhedra in the object frame go to semgrasp's own [`gjk`](super::gjk) on the vertices
//! first (no dynamic dispatch, certified the same way); parry answers what it cannot.

use super::climb::{Climb, Graph};
use super::convert;
use super::gjk::{self, Outcome, Seed};
use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::math::Pose;
use parry3d_f64::math::Vector;
use parry3d_f64::query::{ClosestPoints, closest_points};
use parry3d_f64::shape::{ConvexPolyhedron, Shape, Triangle};

/// A link piece placed in the world.
pub struct Piece<'a> {
    /// Its shape.
    pub shape: &'a dyn Shape,
    /// Its hull vertices in its own frame.
    pub points: &'a [Point3<f64>],
    /// Its pose (nalgebra).
    pub pose: &'a Isometry3<f64>,
    /// Its pose (parry).
    pub ppose: &'a Pose,
    /// Its hull vertices placed at `pose` (parry vectors).
    pub world: &'a [Vector],
    /// The hull's vertex graph, where the piece has one (supports by climbing).
    pub graph: Option<&'a Graph>,
}

impl Piece<'_> {
    /// How GJK finds the placed piece's supports.
    pub fn climb(&self) -> Climb<'_> {
        self.graph.map_or(Climb::Scan, Climb::Moved)
    }

    /// The piece's support along `m`: the largest `m·x` over its points.
    pub fn support(&self, m: &Vector3<f64>) -> f64 {
        self.local_support(&(self.pose.rotation.inverse() * m)) + self.pose.translation.vector.dot(m)
    }

    /// The largest `m·p` over its points in its own frame (by the graph's vectorised scan
    /// where it has one).
    pub fn local_support(&self, m: &Vector3<f64>) -> f64 {
        match self.graph {
            Some(g) => g.max_dot(convert::vec(m)),
            None => self.points.iter().map(|p| p.coords.dot(m)).fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

/// A static item a piece is measured against: a shape at a pose, with its vertices placed
/// in the object frame where it has them (the object's triangles and polyhedra, other links'
/// pieces), so that supports and GJK work on the vertices directly.
#[derive(Clone, Copy)]
pub struct StaticShape<'a> {
    /// Its pose.
    pub pose: &'a Pose,
    /// Its shape.
    pub shape: &'a dyn Shape,
    /// Its vertices at `pose` (`None`: parry's support map and queries).
    pub points: Option<&'a [Vector]>,
    /// How supports on `points` are found (climbing a polytope's vertex graph, or a scan).
    pub climb: Climb<'a>,
}

impl<'a> StaticShape<'a> {
    /// A triangle or polyhedron of the object (identity pose), or any other shape there.
    pub fn object(shape: &'a dyn Shape) -> StaticShape<'a> {
        let points = match shape.as_shape::<Triangle>() {
            Some(t) => Some(&t.vertices()[..]),
            None => shape.as_shape::<ConvexPolyhedron>().map(|c| c.points()),
        };
        StaticShape { pose: &IDENTITY, shape, points, climb: Climb::Scan }
    }

    /// The same item with its vertex graph (built from these very points).
    pub fn with_graph(self, graph: &'a Graph) -> StaticShape<'a> {
        StaticShape { climb: Climb::Own(graph), ..self }
    }
}

static IDENTITY: Pose = Pose::IDENTITY;

/// The smallest `n·x` over the item (`None` for a shape without a support map, a half-space).
pub fn lowest(item: &StaticShape, n: &Vector3<f64>) -> Option<f64> {
    if let Some(pts) = item.points {
        return Some(lowest_of(pts, n));
    }
    let sm = item.shape.as_support_map()?;
    Some(convert::to_point(sm.support_point(item.pose, convert::vec(&-n))).coords.dot(n))
}

/// The smallest `n·x` over the points.
pub fn lowest_of(pts: &[Vector], n: &Vector3<f64>) -> f64 {
    let m = convert::vec(n);
    pts.iter().map(|p| p.dot(m)).fold(f64::INFINITY, f64::min)
}

/// A certified gap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gap {
    /// Lower bound on the distance (m).
    pub lower: f64,
    /// Upper bound on the distance (m).
    pub upper: f64,
    /// Unit direction from the piece to the item along which `lower` holds.
    pub normal: Vector3<f64>,
    /// The vertex GJK's final simplex ([`Seed::NONE`] when parry answered).
    pub seed: Seed,
}

/// The certified gap, or `None` when the shapes overlap (both query orders agree).
/// `need` is the lower bound wanted: a looser answer is asked again the other way round.
/// `hint`, a guess of the direction from the piece to the item (the pair's last one), speeds
/// up the vertex GJK (which climbs to supports on the item's vertex graph where it has one);
/// `seed`, the pair's last simplex, starts it instead where there is one.
pub fn gap(
    piece: &Piece,
    item: &StaticShape,
    need: f64,
    hint: Option<&Vector3<f64>>,
    seed: &Seed,
) -> (Option<Gap>, u32) {
    if let Some(g) = vertex_gap(piece, item, hint, seed) {
        return (Some(g), 1);
    }
    let (pose, shape) = (item.pose, item.shape);
    let first = witnesses(closest_points(piece.ppose, piece.shape, pose, shape, f64::MAX).ok(), false);
    let first = first.map(|(a, b)| certify(piece, item, a, b));
    if first.is_some_and(|g| g.lower >= need || g.upper <= need) {
        return (first, 1);
    }
    let second = witnesses(closest_points(pose, shape, piece.ppose, piece.shape, f64::MAX).ok(), true);
    let second = second.map(|(a, b)| certify(piece, item, a, b));
    let best = match (first, second) {
        (Some(f), Some(s)) => Some(if s.lower > f.lower { s } else { f }),
        (f, s) => f.or(s),
    };
    (best, 2)
}

/// The gap by [`gjk`] when the item has its vertices and the query converges to a
/// separation; `None` leaves it to parry. Conservative covers (a cluster's box or hull) use it
/// alone: where GJK finds no separation the cover cannot help, and the triangles decide.
pub fn vertex_gap(
    piece: &Piece,
    item: &StaticShape,
    hint: Option<&Vector3<f64>>,
    seed: &Seed,
) -> Option<Gap> {
    let pts = item.points?;
    let start = if seed.is_empty() {
        gjk::Start::Toward(hint.map_or(Vector::ZERO, convert::vec))
    } else {
        gjk::Start::From(*seed)
    };
    match gjk::query(piece.world, piece.climb(), pts, item.climb, start, gjk::Stop::EXACT) {
        Outcome::Separated { a, b, lower, upper, simplex, .. } if upper > 0.0 => {
            Some(Gap { lower, upper, normal: convert::to_vec((b - a) / upper), seed: simplex })
        }
        _ => None,
    }
}

fn witnesses(res: Option<ClosestPoints>, swapped: bool) -> Option<(Point3<f64>, Point3<f64>)> {
    match res {
        Some(ClosestPoints::WithinMargin(a, b)) => {
            let (a, b) = (convert::to_point(a), convert::to_point(b));
            Some(if swapped { (b, a) } else { (a, b) })
        }
        _ => None,
    }
}

fn certify(piece: &Piece, item: &StaticShape, a: Point3<f64>, b: Point3<f64>) -> Gap {
    let v = b - a;
    let upper = v.norm();
    let normal = if upper > 0.0 { v / upper } else { Vector3::z() };
    let lower = match lowest(item, &normal) {
        Some(far) if upper > 0.0 => (far - piece.support(&normal)).min(upper),
        // Half-spaces: parry's distance to them is exact.
        _ => upper,
    };
    Gap { lower, upper, normal, seed: Seed::NONE }
}
