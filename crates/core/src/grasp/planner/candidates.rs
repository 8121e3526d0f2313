//! Grasp candidates: approach starts sampled evenly on the superquadric parts, and for a hand
//! with a finger pair on one DOF (a gripper) on antipodal pairs as well ([`super::antipodal`]).
//!
//! In: a [`Problem`], one hand run (a hand, and in bimanual mode the half of the middle plane
//! it grasps) and its friction. Out: [`Candidate`]s in a deterministic order. Superquadric
//! ones: surface points spread by farthest-point sampling on every part (parts interleaved, so
//! any prefix covers the whole object), × roll angles about the approach, × preshapes; the
//! approach is the superquadric's inward normal; the palm centre starts `standoff` off the
//! surface along the outward normal, and only where that start lies outside the other parts and
//! the object. A gripper's candidates are three quarters antipodal (pairs × approaches about
//! the pair, each with the narrowest preshape that opens wide enough), interleaved with the
//! superquadric ones so that any prefix holds both.

use super::antipodal::{self, Gripper};
use super::{Half, PlanError, Problem};
use crate::grasp::rng::Rng;
use crate::grasp::sim::GraspStart;
use crate::grasp::superquadric::Superquadric;
use crate::grasp::superquadric::distance::area;
use crate::grasp::superquadric::sample::even_surface;
use nalgebra::{Isometry3, Point3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};

pub use super::runs::{HandRun, approach_clear, budget, hand_runs, on_half};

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
    /// The surface point it aims at (on a superquadric, or a pair's first point).
    pub surface_point: Point3<f64>,
    /// Its outward normal.
    pub surface_normal: Unit<Vector3<f64>>,
    /// Where it was sampled.
    pub origin: Origin,
}

/// Where a candidate was sampled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Origin {
    /// On this superquadric part.
    Part(usize),
    /// On an antipodal pair; its second point.
    Pair(Point3<f64>),
}

/// How many more points a run samples than it needs: a half has half the surface, and of its
/// starts only those with the whole hand on its side; a table hides part of the object.
fn oversampling(run: HandRun) -> usize {
    (if run.half.is_some() { 4 } else { 1 }) * (if run.rest.is_some() { 2 } else { 1 })
}

/// The sampling seed of a run: the plan's seed, the hand, the half and the rest.
fn run_seed(seed: u64, run: HandRun) -> u64 {
    seed ^ (run.hand as u64) << 32
        ^ u64::from(run.half == Some(Half::Negative))
        ^ run.rest.map_or(0, |r| (r as u64 + 1) << 40)
}

/// The preshapes (indices) a hand plans with: all of its own, or those the options name, each
/// DOF vector once (a preshape equal to an earlier one, as the DLR Hand II's `power` is to its
/// `open`, would only simulate every start twice).
pub fn preshapes(problem: &Problem, hand: usize) -> Result<Vec<usize>, PlanError> {
    let h = &problem.hands[hand].hand;
    if h.preshapes.is_empty() {
        return Err(PlanError::Input(format!("hand {} has no preshapes", h.name)));
    }
    let named: Vec<usize> = if problem.options.preshapes.is_empty() {
        (0..h.preshapes.len()).collect()
    } else {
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
            .collect::<Result<_, _>>()?
    };
    let mut out: Vec<usize> = Vec::new();
    for i in named {
        if !out.iter().any(|&k| h.preshapes[k].dofs == h.preshapes[i].dofs) {
            out.push(i);
        }
    }
    Ok(out)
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

/// The candidates of one hand run, ids from `first_id`; `mu` is its friction.
pub fn generate(
    problem: &Problem,
    run: HandRun,
    first_id: u64,
    mu: f64,
) -> Result<Vec<Candidate>, PlanError> {
    let shapes = preshapes(problem, run.hand)?;
    let h = &problem.hands[run.hand];
    let grippers = antipodal::grippers(&h.hand, &h.body, &shapes);
    let n = budget(problem, run);
    let n_pairs = if grippers.is_empty() { 0 } else { n * 3 / 4 };
    // Where the whole hand must start on a half or above a table, sample more until the
    // budget is met (at most 16 times the first try). Pairs are taken from one stream of up
    // to 16 times the points the budget needs, as far as it takes (on a mug most pairs have
    // no approach the pads can come in along).
    let mut factor = oversampling(run);
    let on_pairs = pair_candidates(problem, run, &grippers, mu, n_pairs, 16 * factor);
    let n_parts = n - on_pairs.len().min(n_pairs);
    let mut on_parts = Vec::new();
    for _ in 0..5 {
        on_parts = superquadric(problem, run, &shapes, n_parts, factor)?;
        if on_parts.len() >= n_parts || oversampling(run) == 1 {
            break;
        }
        factor *= 2;
    }
    // Interleaved by rank fraction, superquadric first on ties.
    let (np, nq) = (on_pairs.len().max(1) as f64, on_parts.len().max(1) as f64);
    let mut all: Vec<(f64, u8, Candidate)> = on_parts
        .into_iter()
        .enumerate()
        .map(|(i, c)| (i as f64 / nq, 0, c))
        .chain(on_pairs.into_iter().enumerate().map(|(i, c)| (i as f64 / np, 1, c)))
        .collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    Ok(all
        .into_iter()
        .enumerate()
        .map(|(i, (_, _, mut c))| {
            c.id = first_id + i as u64;
            c
        })
        .collect())
}

/// Antipodal candidates: `n` at most, `rolls` approaches per pair, from the pairs of up to
/// `factor` times the surface points that `n` needs if every pair gave `rolls`.
fn pair_candidates(
    problem: &Problem,
    run: HandRun,
    grippers: &[Gripper],
    mu: f64,
    n: usize,
    factor: usize,
) -> Vec<Candidate> {
    let opts = &problem.options;
    let Some(widest) = grippers.first() else { return Vec::new() };
    let (hand, body) = (&problem.hands[run.hand].hand, &problem.hands[run.hand].body);
    // The straddle is checked on the proxies where the hand has them: they contain its pieces.
    let checked = body.proxy.as_deref().unwrap_or(body);
    let rolls = opts.rolls.max(1);
    let samples = 8 * n.div_ceil(rolls) * factor;
    let seed = run_seed(opts.seed, run);
    let found = antipodal::pair_stream(
        &problem.object.shape,
        mu,
        widest.opening - 2.0 * antipodal::PAD_CLEARANCE,
        samples,
        seed,
    );
    let mut rng = Rng::new(seed ^ 0x0A71);
    let mut out = Vec::new();
    let travel = opts.standoff + antipodal::PAD_PATH;
    let shape = &problem.object.shape;
    for pair in found {
        let mid = nalgebra::center(&pair.a, &pair.b);
        // Narrowest first.
        let fitting: Vec<&Gripper> = grippers
            .iter()
            .rev()
            .filter(|g| g.opening >= pair.width() + 2.0 * antipodal::PAD_CLEARANCE)
            .collect();
        if fitting.is_empty() || !on_half(problem, run.half, &mid) {
            continue;
        }
        let phase = rng.uniform() * std::f64::consts::TAU / rolls as f64;
        // A thin wall's pads come down on its two sides opened as the preshape is: the path
        // of each must be free past its rim's lip.
        let half_gap = if pair.width() < antipodal::MIN_WIDTH {
            0.5 * fitting[0].opening
        } else {
            0.5 * pair.width() + antipodal::PAD_CLEARANCE
        };
        let mut taken = 0;
        for a in antipodal::ranked_approaches(shape, &pair, half_gap, rolls, phase, travel) {
            if out.len() >= n {
                return out;
            }
            if taken >= rolls {
                break;
            }
            let Some((g, palm_pose)) =
                antipodal::straddle(hand, checked, shape, &fitting, &pair, &a, opts.standoff)
            else {
                continue;
            };
            if !approach_clear(problem, run, &palm_pose, &hand.preshapes[g.preshape].dofs, &a, opts.standoff)
            {
                continue;
            }
            taken += 1;
            out.push(Candidate {
                id: 0,
                run,
                preshape: g.preshape,
                start: GraspStart {
                    palm_pose,
                    dofs: hand.preshapes[g.preshape].dofs.clone(),
                    approach: Some(a),
                    spin: None,
                    depth: Some(opts.standoff),
                },
                surface_point: pair.a,
                surface_normal: Unit::new_normalize(-pair.axis),
                origin: Origin::Pair(pair.b),
            });
        }
    }
    out
}

/// Superquadric candidates: `count` at most, from `factor` times the surface points that needs.
fn superquadric(
    problem: &Problem,
    run: HandRun,
    shapes: &[usize],
    count: usize,
    factor: usize,
) -> Result<Vec<Candidate>, PlanError> {
    let opts = &problem.options;
    let hand = &problem.hands[run.hand].hand;
    if count == 0 {
        return Ok(Vec::new());
    }
    let rolls = opts.rolls.max(1);
    let parts: Vec<&Superquadric> = problem.object.decomposition.parts.iter().map(|p| &p.sq).collect();
    if parts.is_empty() {
        return Err(PlanError::Input("the object has no superquadric parts".into()));
    }
    let per_point = rolls * shapes.len();
    let points_wanted = count.div_ceil(per_point).max(1) * factor;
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
    let mut rng = Rng::new(run_seed(opts.seed, run));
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
            for &s in shapes {
                if out.len() >= count {
                    break 'points;
                }
                if !approach_clear(problem, run, &palm_pose, &hand.preshapes[s].dofs, &u, opts.standoff) {
                    continue;
                }
                out.push(Candidate {
                    id: 0,
                    run,
                    preshape: s,
                    start: GraspStart {
                        palm_pose,
                        dofs: hand.preshapes[s].dofs.clone(),
                        approach: Some(u),
                        spin: None,
                        depth: None,
                    },
                    surface_point: p,
                    surface_normal: n,
                    origin: Origin::Part(k),
                });
            }
        }
    }
    Ok(out)
}
