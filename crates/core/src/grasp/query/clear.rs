//! Whether a stored grasp's hand stays clear of the obstacles over the whole motion the robot
//! makes: the approach (the preshape translated from the start to the grasp), the closing
//! (the fingers from the preshape to the grasp DOFs, the palm at the grasp) and the grasp.
//!
//! In: the hand and its convex pieces, a stored grasp, the object's pose (object → the
//! obstacles' frame), the obstacles and the clearance τ. Out: `Ok`, or the first [`Blocked`]
//! (which phase, which obstacle).
//!
//! - The approach is exact: a linear shape cast per piece; against a half-space (a table) the
//!   vertices at both ends (a translation moves every point's height linearly, and a convex
//!   piece's lowest point is a vertex).
//! - The closing is sampled, with a rigorous bound: DOFs linear in t from `start_dofs` to `dofs`,
//!   so over the whole closing no point of link l moves farther than
//!   `S_l = Σ_joints |Δθ_j| · reach_j` (the joint's travel times the link's reach from it,
//!   [`HandBody::reach`], valid in every configuration; prismatic: `|Δd_j|`). With N intervals,
//!   a piece checked at a sample with τ + S_l / 2N covers its path halfway to both neighbours.
//!   Samples start [`COARSE`] apart; a sample that comes within that slack of an obstacle has its
//!   two intervals sampled again [`STEP`] apart, and only a fine sample within its own slack
//!   blocks.
//! - Culling: one sphere about the palm's root holds the hand at the grasp and, grown by the
//!   largest `S_l`, the whole closing; obstacles outside it are skipped.

use crate::grasp::hand::kinematics::link_poses;
use crate::grasp::hand::{Hand, JointKind};
use crate::grasp::sim::convert;
use crate::grasp::sim::{HandBody, Obstacle};
use crate::grasp::stored::StoredGrasp;
use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::query::ShapeCastOptions;

/// The largest motion (m) of any hand point between two fine closing samples.
pub const STEP: f64 = 1e-3;
/// ... and between two coarse samples.
pub const COARSE: f64 = 8e-3;

/// Where a motion is blocked.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Phase {
    /// The hand at the grasp.
    Grasp,
    /// The preshape on its way in.
    Approach,
    /// The fingers closing.
    Closing,
}

/// What blocks a grasp.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Blocked {
    /// The phase.
    pub phase: Phase,
    /// The obstacle's name.
    pub obstacle: String,
}

/// Every link piece's pose with the hand's root at `root`, DOFs `q`.
fn piece_poses(hand: &Hand, body: &HandBody, root: &Isometry3<f64>, q: &[f64]) -> Vec<Isometry3<f64>> {
    let poses = link_poses(hand, q);
    body.geoms.iter().map(|g| root * poses[g.link]).collect()
}

/// A half-space obstacle as (a point on its boundary, its outward normal: the free side).
fn plane(o: &Obstacle) -> Option<(Point3<f64>, Vector3<f64>)> {
    let h = o.shape.as_halfspace()?;
    Some((convert::to_point(o.pose.translation), convert::to_vec(o.pose.rotation * h.normal)))
}

/// An obstacle with its plane, if it is a half-space, else its local bounding box (the world →
/// obstacle transform, the box's corners): a sphere farther from the box than its radius plus
/// the clearance cannot touch it, a test much tighter than the bounding sphere's for a long
/// or flat obstacle.
struct Ob<'a> {
    o: &'a Obstacle,
    plane: Option<(Point3<f64>, Vector3<f64>)>,
    local: Option<(Isometry3<f64>, Vector3<f64>, Vector3<f64>)>,
}

/// Obstacles prepared for [`check_in`] once per query (their planes and bounding boxes).
pub struct Scene<'a>(Vec<Ob<'a>>);

impl<'a> Scene<'a> {
    /// Prepares `obstacles`.
    pub fn new(obstacles: &'a [Obstacle]) -> Scene<'a> {
        Scene(obs(obstacles))
    }
}

fn obs(obstacles: &[Obstacle]) -> Vec<Ob<'_>> {
    obstacles
        .iter()
        .map(|o| {
            let plane = plane(o);
            let local = plane.is_none().then(|| {
                let b = o.shape.compute_local_aabb();
                (convert::to_iso(&o.pose).inverse(), convert::to_vec(b.mins), convert::to_vec(b.maxs))
            });
            Ob { o, plane, local }
        })
        .collect()
}

/// Whether the sphere about `c` of radius `r` may come within `within` of `ob`'s bounding box.
fn near_box(ob: &Ob, c: &Point3<f64>, r: f64, within: f64) -> bool {
    let Some((inv, lo, hi)) = &ob.local else { return true };
    let q = (inv * c).coords;
    (q - q.sup(lo).inf(hi)).norm() <= r + within
}

/// Whether piece `k` at `at` is within `within` of `ob`.
fn touches(body: &HandBody, k: usize, at: &Isometry3<f64>, ob: &Ob, within: f64) -> bool {
    let (geom, o) = (&body.geoms[k], ob.o);
    let c = at * geom.sphere.center;
    if let Some((p, n)) = ob.plane {
        // Solid where (x − p)·n ≤ 0.
        if (c - p).dot(&n) - geom.sphere.radius > within {
            return false;
        }
        // (R v + t − p)·n = v·(Rᵀ n) + (t − p)·n: one dot product per vertex.
        let (d, h) = (at.rotation.inverse() * n, (at.translation.vector - p.coords).dot(&n));
        return geom.points.iter().any(|v| v.coords.dot(&d) + h <= within);
    }
    if o.sphere.as_ref().is_some_and(|s| (s.center - c).norm() > s.radius + geom.sphere.radius + within)
        || !near_box(ob, &c, geom.sphere.radius, within)
    {
        return false;
    }
    // GJK stops as soon as the pieces are known to be farther apart than `within`.
    parry3d_f64::query::closest_points(&convert::pose(at), &geom.shape, &o.pose, o.shape.as_ref(), within)
        .is_ok_and(|c| !matches!(c, parry3d_f64::query::ClosestPoints::Disjoint))
}

/// Whether `ob` may come within `within` of the sphere about `center` of radius `radius`.
fn near(ob: &Ob, center: &Point3<f64>, radius: f64, within: f64) -> bool {
    match (ob.plane, &ob.o.sphere) {
        (Some((p, n)), _) => (center - p).dot(&n) <= radius + within,
        (None, Some(s)) => {
            (s.center - center).norm() <= s.radius + radius + within && near_box(ob, center, radius, within)
        }
        (None, None) => near_box(ob, center, radius, within),
    }
}

/// What the check needs of a grasp in every query, computed once: each piece's pose at the
/// grasp with the palm at its stored pose (object frame), and a sphere holding them all about
/// the hand's root.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// Piece poses at the grasp (object frame).
    pub pieces: Vec<Isometry3<f64>>,
    /// The hand's root at the grasp (object frame): the sphere's centre.
    pub root: Isometry3<f64>,
    /// The sphere's radius.
    pub radius: f64,
    /// Per piece: the most any point of it moves over the closing ([`sweep`]).
    pub swept: Vec<f64>,
}

/// Prepares `g` for [`check`].
pub fn prepare(hand: &Hand, body: &HandBody, g: &StoredGrasp) -> Prepared {
    let root = g.palm_pose * hand.palm.inverse();
    let pieces = piece_poses(hand, body, &root, &g.dofs);
    let center = Point3::from(root.translation.vector);
    let radius = body
        .geoms
        .iter()
        .zip(&pieces)
        .map(|(geom, p)| (p * geom.sphere.center - center).norm() + geom.sphere.radius)
        .fold(0.0, f64::max);
    Prepared { pieces, root, radius, swept: sweep(hand, body, g) }
}

/// Checks the grasp's motion against `obstacles`: see the module docs. `prepared` is
/// [`prepare`]`(hand, body, g)`.
pub fn check(
    hand: &Hand,
    body: &HandBody,
    g: &StoredGrasp,
    prepared: &Prepared,
    pose: &Isometry3<f64>,
    obstacles: &[Obstacle],
    tol: f64,
) -> Result<(), Blocked> {
    check_in(hand, body, g, prepared, pose, &Scene::new(obstacles), tol)
}

/// [`check`] against obstacles prepared once ([`Scene::new`]) for many grasps.
pub fn check_in(
    hand: &Hand,
    body: &HandBody,
    g: &StoredGrasp,
    prepared: &Prepared,
    pose: &Isometry3<f64>,
    scene: &Scene,
    tol: f64,
) -> Result<(), Blocked> {
    let obstacles = &scene.0;
    if obstacles.is_empty() {
        return Ok(());
    }
    let root = pose * prepared.root;
    let center = Point3::from(root.translation.vector);
    let radius = prepared.radius;
    let mut at_grasp: Option<Vec<Isometry3<f64>>> = None;
    for ob in obstacles {
        if !near(ob, &center, radius, tol) {
            continue;
        }
        let at = at_grasp.get_or_insert_with(|| prepared.pieces.iter().map(|p| pose * p).collect());
        if (0..body.geoms.len()).any(|k| touches(body, k, &at[k], ob, tol)) {
            return Err(Blocked { phase: Phase::Grasp, obstacle: ob.o.name.clone() });
        }
    }
    approach(hand, body, g, pose, obstacles, tol)?;
    closing(hand, body, g, prepared, pose, obstacles, tol)
}

fn approach(
    hand: &Hand,
    body: &HandBody,
    g: &StoredGrasp,
    pose: &Isometry3<f64>,
    obstacles: &[Ob],
    tol: f64,
) -> Result<(), Blocked> {
    let start = piece_poses(hand, body, &(pose * g.start_pose * hand.palm.inverse()), &g.start_dofs);
    let touch = (pose * g.palm_pose).translation.vector - (pose * g.start_pose).translation.vector;
    let moved = |p: &Isometry3<f64>| Isometry3::from_parts((p.translation.vector + touch).into(), p.rotation);
    let opts = ShapeCastOptions {
        max_time_of_impact: 1.0,
        target_distance: tol,
        stop_at_penetration: true,
        compute_impact_geometry_on_penetration: false,
    };
    for ob in obstacles {
        let o = ob.o;
        let blocked = body.geoms.iter().enumerate().any(|(k, geom)| {
            if ob.plane.is_some() {
                return touches(body, k, &start[k], ob, tol) || touches(body, k, &moved(&start[k]), ob, tol);
            }
            let mid = start[k] * geom.sphere.center + touch / 2.0;
            if !near(ob, &mid, geom.sphere.radius + touch.norm() / 2.0, tol) {
                return false;
            }
            parry3d_f64::query::cast_shapes(
                &convert::pose(&start[k]),
                convert::vec(&touch),
                &geom.shape,
                &o.pose,
                parry3d_f64::math::Vector::ZERO,
                o.shape.as_ref(),
                opts,
            )
            .is_ok_and(|h| h.is_some())
        });
        if blocked {
            return Err(Blocked { phase: Phase::Approach, obstacle: o.name.clone() });
        }
    }
    Ok(())
}

/// Per piece: the most any point of it moves over the whole closing (see the module docs).
fn sweep(hand: &Hand, body: &HandBody, g: &StoredGrasp) -> Vec<f64> {
    let per_link: Vec<f64> = body
        .reach
        .iter()
        .map(|chain| {
            chain
                .iter()
                .map(|&(j, reach)| {
                    let jt = &hand.joints[j];
                    let w: f64 =
                        jt.coupling.terms.iter().map(|&(k, m)| m * (g.dofs[k] - g.start_dofs[k])).sum();
                    if jt.kind == JointKind::Prismatic { w.abs() } else { w.abs() * reach }
                })
                .sum()
        })
        .collect();
    body.geoms.iter().map(|geom| per_link[geom.link]).collect()
}

fn closing(
    hand: &Hand,
    body: &HandBody,
    g: &StoredGrasp,
    prepared: &Prepared,
    pose: &Isometry3<f64>,
    obstacles: &[Ob],
    tol: f64,
) -> Result<(), Blocked> {
    let swept = &prepared.swept;
    let most = swept.iter().copied().fold(0.0, f64::max);
    if most == 0.0 {
        return Ok(());
    }
    let root = pose * prepared.root;
    let center = Point3::from(root.translation.vector);
    let reach = prepared.radius + most;
    let near_hand: Vec<&Ob> = obstacles.iter().filter(|o| near(o, &center, reach, tol)).collect();
    if near_hand.is_empty() {
        return Ok(());
    }
    // Per obstacle, the pieces whose whole sweep (about where they are at the grasp) reaches it.
    let at_grasp: Vec<Isometry3<f64>> = prepared.pieces.iter().map(|p| pose * p).collect();
    let near: Vec<(&Ob, Vec<usize>)> = near_hand
        .into_iter()
        .map(|o| {
            let pieces = (0..body.geoms.len())
                .filter(|&k| {
                    let geom = &body.geoms[k];
                    near(o, &(at_grasp[k] * geom.sphere.center), geom.sphere.radius + swept[k], tol)
                })
                .collect();
            (o, pieces)
        })
        .filter(|(_, p): &(&Ob, Vec<usize>)| !p.is_empty())
        .collect();
    if near.is_empty() {
        return Ok(());
    }
    let at = |t: f64| -> Vec<Isometry3<f64>> {
        let q: Vec<f64> = g.start_dofs.iter().zip(&g.dofs).map(|(a, b)| a + (b - a) * t).collect();
        piece_poses(hand, body, &root, &q)
    };
    // Piece k at `t`, its path covered for ±h: within τ + S_k h of `o`.
    let hits = |poses: &[Isometry3<f64>], h: f64, o: &Ob, pieces: &[usize]| {
        pieces.iter().any(|&k| touches(body, k, &poses[k], o, tol + swept[k] * h))
    };
    let n = (most / COARSE).ceil().max(1.0) as usize;
    let fine = (COARSE / STEP).ceil() as usize;
    for i in 0..=n {
        let t = i as f64 / n as f64;
        let poses = at(t);
        for (o, pieces) in &near {
            if !hits(&poses, 0.5 / n as f64, o, pieces) {
                continue;
            }
            // The two intervals about it, `fine` times finer.
            let m = fine * n;
            let (lo, hi) = (i.saturating_sub(1) * fine, ((i + 1) * fine).min(m));
            for s in lo..=hi {
                if hits(&at(s as f64 / m as f64), 0.5 / m as f64, o, pieces) {
                    return Err(Blocked { phase: Phase::Closing, obstacle: o.o.name.clone() });
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
#[path = "clear_tests.rs"]
mod tests;
