//! Antipodal candidates for grippers: surface point pairs whose normals lie in each other's
//! friction cones, the gripper's closing axis along the pair, approaches around it that its
//! pads can come in along ([`ranked_approaches`]), and the narrowest preshape whose hand,
//! straddling the pair there, clears the object ([`straddle`]).
//!
//! In: the object's collision mesh, a [`Gripper`] (a finger pair one DOF closes, measured once
//! per preshape), the friction coefficient, a count and a seed. Out: [`Pair`]s (two surface
//! points, the closing axis) and the palm starts that put the pads' centre on a pair's midpoint
//! `standoff` behind it along the approach, the narrowest preshape that opens wide enough.
//! The approach then travels at most `standoff` (it stops earlier at a touch) and the pair
//! closes with compliant centring (`docs/conventions.md`, "Closing" and "Planner").

use crate::grasp::hand::Hand;
use crate::grasp::hand::kinematics::link_poses;
use crate::grasp::rng::Rng;
use crate::grasp::sim::{HandBody, ObjectShape, convert, overlap};
use crate::grasp::superquadric::sample::{self, AreaSampler};
use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::query::{Ray, RayCullingMode};

/// Pairs are accepted inside this fraction of the friction cone's half-angle, so that the pads'
/// forces keep a margin from sliding.
pub const CONE_FRACTION: f64 = 0.7;

/// Clearance (m) each pad keeps from the object at the start.
pub const PAD_CLEARANCE: f64 = 2e-3;

/// Pairs narrower than this (m) are a scan's thin rims, lips and walls, not something to
/// squeeze: a ray that leaves the object this soon goes on to the next exit.
pub const MIN_WIDTH: f64 = 2e-3;

/// Thin walls a pair's ray passes through at most.
const MAX_WALLS: usize = 4;

/// A wall at least this thick (m) and thinner than [`MIN_WIDTH`] (a mug's, a bowl's: 1–1.2 mm
/// in the YCB scans) is also a pair of its own, squeezed between pads on its two sides.
pub const MIN_WALL: f64 = 5e-4;

/// A finger pair closed by one DOF, in one preshape.
#[derive(Debug, Clone, PartialEq)]
pub struct Gripper {
    /// The DOF that closes the pair.
    pub dof: usize,
    /// The preshape's index.
    pub preshape: usize,
    /// The pads' centre in the palm frame: between the centres of their gripping faces.
    pub centre: Point3<f64>,
    /// The closing axis in the palm frame (unit, from the first pad to the second, normal to
    /// the approach).
    pub axis: Vector3<f64>,
    /// The gap between the pads (m).
    pub opening: f64,
}

/// The finger pair of `hand` in each of `preshapes` (indices), widest first: a DOF with a
/// closing velocity that moves links of two fingers; the pads are the last links of those
/// fingers with collision geometry. Empty for a hand without one.
pub fn grippers(hand: &Hand, body: &HandBody, preshapes: &[usize]) -> Vec<Gripper> {
    let Some((dof, pads)) = body.pad_pair else { return Vec::new() };
    let palm_inv = hand.palm.inverse();
    let approach = hand.approach.normalize();
    let mut out: Vec<Gripper> = preshapes
        .iter()
        .filter_map(|&s| {
            let poses = link_poses(hand, &hand.preshapes[s].dofs);
            let centre_of = |l: usize| {
                let g = &body.link_geoms[l];
                let sum: Vector3<f64> =
                    g.iter().map(|&i| (poses[l] * body.geoms[i].sphere.center).coords).sum();
                palm_inv * Point3::from(sum / g.len() as f64)
            };
            let (a, b) = (centre_of(pads[0]), centre_of(pads[1]));
            let axis = ((b - a) - approach * (b - a).dot(&approach)).try_normalize(1e-9)?;
            let opening = pad_gap(body, &poses, pads);
            let face = |l: usize, toward: Vector3<f64>| {
                let pts: Vec<Point3<f64>> = body.link_geoms[l]
                    .iter()
                    .flat_map(|&i| body.geoms[i].points.iter().map(|p| palm_inv * (poses[l] * p)))
                    .collect();
                face_centre(&pts, &toward)
            };
            let (fa, fb) = (face(pads[0], axis)?, face(pads[1], -axis)?);
            (opening > 0.0).then(|| Gripper {
                dof,
                preshape: s,
                centre: nalgebra::center(&fa, &fb),
                axis,
                opening,
            })
        })
        .collect();
    out.sort_by(|x, y| y.opening.total_cmp(&x.opening));
    out
}

/// How deep (m) below a pad's innermost point its gripping face reaches.
const FACE_DEPTH: f64 = 1e-3;

/// The centre of a pad's gripping face: the middle of the box around its vertices within
/// [`FACE_DEPTH`] of its innermost one along `toward` (the other pad). A finger whose tip
/// carries the pad (the Franka's) grips there, not at the middle of its pieces.
fn face_centre(pts: &[Point3<f64>], toward: &Vector3<f64>) -> Option<Point3<f64>> {
    let inner = pts.iter().map(|p| p.coords.dot(toward)).fold(f64::NEG_INFINITY, f64::max);
    let mut face = pts.iter().filter(|p| p.coords.dot(toward) >= inner - FACE_DEPTH);
    let first = face.next()?;
    let (lo, hi) =
        face.fold((first.coords, first.coords), |(lo, hi), p| (lo.inf(&p.coords), hi.sup(&p.coords)));
    Some(Point3::from((lo + hi) / 2.0))
}

/// The distance between the two pads' collision pieces.
fn pad_gap(body: &HandBody, poses: &[Isometry3<f64>], pads: [usize; 2]) -> f64 {
    let mut gap = f64::INFINITY;
    for &i in &body.link_geoms[pads[0]] {
        for &j in &body.link_geoms[pads[1]] {
            let (gi, gj) = (&body.geoms[i], &body.geoms[j]);
            let d = parry3d_f64::query::distance(
                &convert::pose(&poses[pads[0]]),
                &gi.shape,
                &convert::pose(&poses[pads[1]]),
                &gj.shape,
            )
            .map_or(0.0, |d| d.distance);
            gap = gap.min(d);
        }
    }
    gap
}

/// Two surface points a gripper can squeeze.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// The first point (object frame).
    pub a: Point3<f64>,
    /// The second point.
    pub b: Point3<f64>,
    /// The closing axis, unit, from `a` to `b`.
    pub axis: Vector3<f64>,
}

impl Pair {
    /// The distance between the points.
    pub fn width(&self) -> f64 {
        (self.b - self.a).norm()
    }
}

/// Up to `n` antipodal pairs at most `max_width` wide: the first `n` of [`pair_stream`] over
/// `8n` surface points.
pub fn pairs(shape: &ObjectShape, mu: f64, max_width: f64, n: usize, seed: u64) -> Vec<Pair> {
    pair_stream(shape, mu, max_width, 8 * n, seed).take(n).collect()
}

/// The antipodal pairs at most `max_width` wide from `samples` area-weighted surface points, in
/// sampling order: from each a ray along the inward normal to the opposite side (a flat pad put
/// there is tangent to the first point's triangle), to the first exit at least [`MIN_WIDTH`]
/// on (past thinner walls); kept where the exit normal lies within [`CONE_FRACTION`] of the
/// friction cone of the axis. Then, from the same samples, the walls between [`MIN_WALL`] and
/// [`MIN_WIDTH`] thick, squeezed across (a mug's or bowl's side, where what lies beyond is
/// wider than the gripper opens). The same seed gives the same stream, so a caller takes as many
/// as it needs.
pub fn pair_stream(
    shape: &ObjectShape,
    mu: f64,
    max_width: f64,
    samples: usize,
    seed: u64,
) -> impl Iterator<Item = Pair> + '_ {
    let pass = move |walls: bool| one_pass(shape, mu, max_width, samples, seed, walls);
    pass(false).chain(pass(true))
}

/// One pass of [`pair_stream`] over its samples: the pairs through thin walls to the exit
/// beyond them, or (`walls`) the thin walls themselves.
fn one_pass(
    shape: &ObjectShape,
    mu: f64,
    max_width: f64,
    samples: usize,
    seed: u64,
    walls: bool,
) -> impl Iterator<Item = Pair> + '_ {
    let tris = &shape.triangles;
    let corners = |t: &parry3d_f64::shape::Triangle| t.vertices().map(convert::to_point);
    let usable = !tris.is_empty() && !max_width.is_nan() && max_width > 0.0;
    let sampler = if usable { AreaSampler::new(tris.iter().map(corners)) } else { None };
    let cos_cone = (mu.atan() * CONE_FRACTION).cos();
    let mut rng = Rng::new(seed ^ 0xA471_0DA1);
    let count = if sampler.is_some() { samples } else { 0 };
    (0..count).filter_map(move |_| {
        let sampler = sampler.as_ref()?;
        let (k, u, v) = sampler.sample(&mut rng);
        let a = sample::at(&corners(&tris[k]), u, v);
        let n_a = shape.normals[k];
        let dir = -n_a;
        // The exit: the first triangle facing along the ray (outward normals, culled fronts),
        // through walls thinner than MIN_WIDTH (a mug's: its pads go round the whole body).
        let mut from = 1e-7;
        for _ in 0..MAX_WALLS {
            let ray = Ray::new(convert::point(&(a + dir * from)), convert::vec(&dir));
            let hit = shape.trimesh.cast_local_ray_with_culling(
                &ray,
                max_width - from,
                RayCullingMode::IgnoreFrontfaces,
            )?;
            let t = from + hit.time_of_impact;
            let n_b = shape.normals[(hit.subshape as usize).min(tris.len() - 1)];
            let b = a + dir * (t + 1e-7);
            let apart = -n_a.dot(&dir) >= cos_cone && n_b.dot(&dir) >= cos_cone;
            if walls {
                return ((MIN_WALL..MIN_WIDTH).contains(&t) && apart).then_some(Pair { a, b, axis: dir });
            }
            if t < MIN_WIDTH {
                from = t + 1e-7;
                continue;
            }
            return apart.then_some(Pair { a, b, axis: dir });
        }
        None
    })
}

/// The palm start that puts `gripper`'s pads' centre on the pair's midpoint, `standoff` back
/// along the approach `a` (unit, normal to the pair's axis), the closing axis along the pair.
pub fn palm_start(
    hand: &Hand,
    gripper: &Gripper,
    pair: &Pair,
    a: &Vector3<f64>,
    standoff: f64,
) -> Isometry3<f64> {
    let ha = hand.approach.normalize();
    let from = Rotation3::from_basis_unchecked(&[ha, gripper.axis, ha.cross(&gripper.axis)]);
    let to = Rotation3::from_basis_unchecked(&[*a, pair.axis, a.cross(&pair.axis)]);
    let rot = UnitQuaternion::from_rotation_matrix(&(to * from.inverse()));
    let mid = nalgebra::center(&pair.a, &pair.b);
    let at = mid - a * standoff - rot * gripper.centre.coords;
    Isometry3::from_parts(Translation3::from(at.coords), rot)
}

/// Directions scored per approach kept ([`ranked_approaches`]).
pub const APPROACH_CHOICES: usize = 4;

/// How far (m) beyond the standoff a pad's path back from the pair must be free of the object:
/// about a gripper finger's length.
pub const PAD_PATH: f64 = 0.1;

/// The approaches normal to the pair's axis that the pads can come in along, best first, from
/// [`APPROACH_CHOICES`] × `count` evenly spaced from the angle `phase`. Along a kept approach
/// each pad's path back from where it straddles the pair (the pair's midpoint ± `half_gap`
/// along the axis) is free of the object for `travel`; among those, the shallowest first: the
/// least distance from the midpoint back along the approach to the object's surface, which is
/// how far the fingers must reach into the object's extent. A pair in the middle of a box's
/// face is then approached from the nearest edge, and a pair across a bowl's thin wall from its
/// rim (an approach along the wall around the bowl runs its inner pad into the curving wall).
pub fn ranked_approaches(
    shape: &ObjectShape,
    pair: &Pair,
    half_gap: f64,
    count: usize,
    phase: f64,
    travel: f64,
) -> Vec<Vector3<f64>> {
    let all = approaches(&pair.axis, APPROACH_CHOICES * count, phase);
    let mid = nalgebra::center(&pair.a, &pair.b);
    let pads = [mid - pair.axis * half_gap, mid + pair.axis * half_gap];
    let hit = |from: &Point3<f64>, dir: &Vector3<f64>| shape.ray_hit(from, dir, travel);
    let mut scored: Vec<(f64, usize)> = all
        .iter()
        .enumerate()
        .filter_map(|(i, a)| {
            let back = -a;
            if pads.iter().any(|p| hit(p, &back).is_some()) {
                return None;
            }
            Some((hit(&mid, &back).unwrap_or(travel), i))
        })
        .collect();
    scored.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    scored.into_iter().map(|(_, i)| all[i]).collect()
}

/// The palm start for `pair` approached along `a` with the narrowest of `fitting` (narrowest
/// first) whose hand overlaps no part of the object with the pads' centre on the pair's
/// midpoint, where the approach ends. On a curved wall a pad opened just wider than the pair
/// meets the wall beside it; where the palm would meet the object first, the pads stop short
/// of the pair (on the cracker box that cost the Robotiq 40 % of its kept grasps). `None` if
/// every one overlaps.
pub fn straddle<'g>(
    hand: &Hand,
    body: &HandBody,
    shape: &ObjectShape,
    fitting: &[&'g Gripper],
    pair: &Pair,
    a: &Vector3<f64>,
    standoff: f64,
) -> Option<(&'g Gripper, Isometry3<f64>)> {
    let end = Translation3::from(a * standoff);
    fitting.iter().find_map(|&g| {
        let palm = palm_start(hand, g, pair, a, standoff);
        let root = end * palm * hand.palm.inverse();
        let poses: Vec<Isometry3<f64>> =
            link_poses(hand, &hand.preshapes[g.preshape].dofs).iter().map(|p| root * p).collect();
        (!overlap::overlaps_at(body, shape, &poses, &mut 0)).then_some((g, palm))
    })
}

/// Approach directions normal to `axis`: `count` evenly spaced from the angle `phase`.
pub fn approaches(axis: &Vector3<f64>, count: usize, phase: f64) -> Vec<Vector3<f64>> {
    let e1 = axis
        .cross(&Vector3::z())
        .try_normalize(1e-6)
        .unwrap_or_else(|| axis.cross(&Vector3::x()).normalize());
    let e2 = axis.cross(&e1);
    (0..count)
        .map(|j| {
            let phi = phase + std::f64::consts::TAU * j as f64 / count as f64;
            e1 * phi.cos() + e2 * phi.sin()
        })
        .collect()
}
