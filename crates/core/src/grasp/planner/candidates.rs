//! Grasp candidates: approach starts sampled evenly on the superquadric parts.
//!
//! In: a [`Problem`] and one hand run (a hand, and in bimanual mode the half of the middle
//! plane it grasps). Out: [`Candidate`]s in a deterministic order: surface points spread by
//! farthest-point sampling on every part (parts interleaved, so any prefix covers the whole
//! object), × roll angles about the approach, × preshapes. The approach is the superquadric's
//! inward normal; the palm centre starts `standoff` off the surface along the outward normal,
//! and only where that start lies outside the other parts and the object.

use super::{Half, PlanError, Problem};
use crate::grasp::rng::Rng;
use crate::grasp::sim::GraspStart;
use crate::grasp::superquadric::Superquadric;
use crate::grasp::superquadric::distance::area;
use crate::grasp::superquadric::sample::even_surface;
use nalgebra::{Isometry3, Point3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};

/// One hand (and half) planned as a unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HandRun {
    /// Index into [`Problem::hands`].
    pub hand: usize,
    /// Bimanual: the half it grasps.
    pub half: Option<Half>,
}

/// One candidate.
#[derive(Debug, Clone)]
pub struct Candidate {
    /// Unique within a plan run; ties are broken by it.
    pub id: u64,
    /// The hand run.
    pub run: HandRun,
    /// Preshape index into the hand's preshapes.
    pub preshape: usize,
    /// Where the approach starts.
    pub start: GraspStart,
    /// The superquadric surface point it aims at.
    pub surface_point: Point3<f64>,
    /// Its outward normal.
    pub surface_normal: Unit<Vector3<f64>>,
    /// The part it was sampled on.
    pub part: usize,
}

/// The hand runs of a problem: each hand once, or in bimanual mode left hands on the
/// positive half, right hands on the negative one, and side-less grippers on both.
pub fn hand_runs(problem: &Problem) -> Vec<HandRun> {
    let mut out = Vec::new();
    for (i, h) in problem.hands.iter().enumerate() {
        match problem.options.bimanual {
            None => out.push(HandRun { hand: i, half: None }),
            Some(_) => match h.hand.side {
                crate::grasp::hand::Side::Left => out.push(HandRun { hand: i, half: Some(Half::Positive) }),
                crate::grasp::hand::Side::Right => out.push(HandRun { hand: i, half: Some(Half::Negative) }),
                crate::grasp::hand::Side::None => {
                    out.push(HandRun { hand: i, half: Some(Half::Positive) });
                    out.push(HandRun { hand: i, half: Some(Half::Negative) });
                }
            },
        }
    }
    out
}

/// Whether a point lies on the half (strictly).
pub fn on_half(problem: &Problem, half: Option<Half>, p: &Point3<f64>) -> bool {
    let (Some(h), Some(i)) = (half, problem.options.bimanual) else { return true };
    let plane = &problem.object.middle_planes[i.min(2)];
    let s = (p - plane.point).dot(&plane.normal);
    match h {
        Half::Positive => s > 0.0,
        Half::Negative => s < 0.0,
    }
}

/// The preshapes (indices) a hand plans with.
pub fn preshapes(problem: &Problem, hand: usize) -> Result<Vec<usize>, PlanError> {
    let h = &problem.hands[hand].hand;
    if h.preshapes.is_empty() {
        return Err(PlanError::Input(format!("hand {} has no preshapes", h.name)));
    }
    if problem.options.preshapes.is_empty() {
        return Ok((0..h.preshapes.len()).collect());
    }
    problem
        .options
        .preshapes
        .iter()
        .map(|n| {
            h.preshapes.iter().position(|p| &p.name == n).ok_or_else(|| {
                let known: Vec<&str> = h.preshapes.iter().map(|p| p.name.as_str()).collect();
                PlanError::Input(format!(
                    "hand {} has no preshape {n:?} (it has {})",
                    h.name,
                    known.join(", ")
                ))
            })
        })
        .collect()
}

/// The palm rotation that points the hand's approach along `u`, with its finger direction
/// along `f` (both unit, perpendicular).
fn palm_rotation(approach: &Vector3<f64>, u: &Vector3<f64>, f: &Vector3<f64>) -> UnitQuaternion<f64> {
    let a = approach.normalize();
    let z = Vector3::z() - a * a.z;
    let fp = z.try_normalize(1e-6).unwrap_or_else(|| (Vector3::y() - a * a.y).normalize());
    let from = Rotation3::from_basis_unchecked(&[a, fp, a.cross(&fp)]);
    let to = Rotation3::from_basis_unchecked(&[*u, *f, u.cross(f)]);
    UnitQuaternion::from_rotation_matrix(&(to * from.inverse()))
}

/// The candidates of one hand run, ids from `first_id`.
pub fn generate(problem: &Problem, run: HandRun, first_id: u64) -> Result<Vec<Candidate>, PlanError> {
    let opts = &problem.options;
    let hand = &problem.hands[run.hand].hand;
    let shapes = preshapes(problem, run.hand)?;
    let rolls = opts.rolls.max(1);
    let parts: Vec<&Superquadric> = problem.object.decomposition.parts.iter().map(|p| &p.sq).collect();
    if parts.is_empty() {
        return Err(PlanError::Input("the object has no superquadric parts".into()));
    }
    let per_point = rolls * shapes.len();
    let mut points_wanted = opts.candidates.div_ceil(per_point).max(1);
    if run.half.is_some() {
        points_wanted *= 2;
    }
    let areas: Vec<f64> = parts.iter().map(|s| area(s, 32)).collect();
    let total: f64 = areas.iter().sum();
    // (rank fraction, part, point, normal): parts interleaved by their sampling order.
    let mut points = Vec::new();
    for (k, sq) in parts.iter().enumerate() {
        let n = ((points_wanted as f64 * areas[k] / total).ceil() as usize).max(1);
        let others: Vec<&Superquadric> =
            parts.iter().enumerate().filter(|(i, _)| *i != k).map(|(_, s)| *s).collect();
        let sampled = even_surface(sq, n, &others, opts.seed.wrapping_add(k as u64));
        let m = sampled.len().max(1) as f64;
        for (r, (p, nrm)) in sampled.into_iter().enumerate() {
            let start = p + nrm.into_inner() * opts.standoff;
            // A start inside another part or inside the object (a part's face on a cut
            // through the object) cannot approach anything.
            let free = others.iter().all(|o| !o.contains(&start)) && !problem.object.shape.contains(&start);
            if free && on_half(problem, run.half, &p) && on_half(problem, run.half, &start) {
                points.push((r as f64 / m, k, p, nrm));
            }
        }
    }
    points.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut rng = Rng::new(opts.seed ^ (run.hand as u64) << 32 ^ u64::from(run.half == Some(Half::Negative)));
    let mut out = Vec::new();
    'points: for (_, k, p, n) in points {
        let u = -n.into_inner();
        let axis = parts[k].pose.rotation * Vector3::z();
        let e1 = (axis - u * axis.dot(&u))
            .try_normalize(1e-3)
            .unwrap_or_else(|| (Vector3::x() - u * u.x).try_normalize(1e-6).unwrap_or_else(Vector3::y));
        let e2 = u.cross(&e1);
        let phase = rng.uniform() * std::f64::consts::TAU / rolls as f64;
        for j in 0..rolls {
            let phi = phase + std::f64::consts::TAU * j as f64 / rolls as f64;
            let f = e1 * phi.cos() + e2 * phi.sin();
            let rot = palm_rotation(&hand.approach, &u, &f);
            let at = p + n.into_inner() * opts.standoff - rot * Vector3::from(hand.palm_center);
            let palm_pose = Isometry3::from_parts(Translation3::from(at.coords), rot);
            for &s in &shapes {
                if out.len() >= opts.candidates {
                    break 'points;
                }
                out.push(Candidate {
                    id: first_id + out.len() as u64,
                    run,
                    preshape: s,
                    start: GraspStart {
                        palm_pose,
                        dofs: hand.preshapes[s].dofs.clone(),
                        approach: Some(u),
                        spin: None,
                    },
                    surface_point: p,
                    surface_normal: n,
                    part: k,
                });
            }
        }
    }
    Ok(out)
}
