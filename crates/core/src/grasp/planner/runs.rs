//! The hand runs of a problem: what is planned as a unit, with its own candidates, scene and
//! kept set.
//!
//! In: a [`Problem`]. Out: [`HandRun`]s (a hand; in bimanual mode the half it grasps; with
//! `stable_planes` the resting pose, [`super::rests`]), each run's candidate budget, and the
//! test that the whole hand starts on its half and above its table.

use super::tables::{clearance, hull_vertices};
use super::{Half, Problem};
use crate::grasp::hand::Side;
use nalgebra::{Isometry3, Point3, Vector3};

/// One hand (and half, and resting pose) planned as a unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HandRun {
    /// Index into [`Problem::hands`].
    pub hand: usize,
    /// Bimanual: the half it grasps.
    pub half: Option<Half>,
    /// With stable planes: the resting pose (index into [`super::PlanObject::rests`]).
    pub rest: Option<usize>,
}

/// The hand runs of a problem: each hand once, or in bimanual mode left hands on the
/// positive half, right hands on the negative one, and side-less grippers on both; with
/// `stable_planes` each of those once per resting pose.
pub fn hand_runs(problem: &Problem) -> Vec<HandRun> {
    let mut base = Vec::new();
    for (i, h) in problem.hands.iter().enumerate() {
        let run = |half| HandRun { hand: i, half, rest: None };
        match problem.options.bimanual {
            None => base.push(run(None)),
            Some(_) => match h.hand.side {
                Side::Left => base.push(run(Some(Half::Positive))),
                Side::Right => base.push(run(Some(Half::Negative))),
                Side::None => {
                    base.push(run(Some(Half::Positive)));
                    base.push(run(Some(Half::Negative)));
                }
            },
        }
    }
    let rests = problem.object.rests.len();
    if !problem.options.stable_planes || rests == 0 {
        return base;
    }
    base.into_iter().flat_map(|b| (0..rests).map(move |r| HandRun { rest: Some(r), ..b })).collect()
}

/// A run's candidates: `candidates`, or for a resting pose its probability's share of them,
/// at least a quarter of an even share.
pub fn budget(problem: &Problem, run: HandRun) -> usize {
    let n = problem.options.candidates;
    let Some(r) = run.rest else { return n };
    let rests = &problem.object.rests;
    let total: f64 = rests.iter().map(|r| r.probability).sum();
    let share = if total > 0.0 { rests[r].probability / total } else { 1.0 / rests.len() as f64 };
    ((n as f64 * share).ceil() as usize).max(n.div_ceil(4 * rests.len())).max(1)
}

/// The gravity (m/s², object frame) a run's grasps hold the object against: the plan's, or for
/// a resting pose the plan's magnitude along that pose's table normal (object → table), as the
/// object is when the robot lifts it from that pose.
pub fn run_gravity(problem: &Problem, run: HandRun) -> Vector3<f64> {
    let g = problem.options.gravity;
    match run.rest.and_then(|r| problem.object.rests.get(r)) {
        Some(rest) => rest.normal.try_normalize(1e-12).map_or(g, |n| n * g.norm()),
        None => g,
    }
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

/// Whether the whole hand (every collision hull vertex) starting at `palm_pose` with `dofs` lies
/// on the run's half and clears its table by the contact threshold (a start that crosses the
/// middle plane or the table starts in collision with it) and, on a resting pose, still clears
/// its table once it has travelled `depth` along `approach`, where the approach ends at the
/// latest: a hand whose open fingers reach into the table there meets the table
/// before the object (the SAH on the mustard bottle lying on its broad face: 272 of 829
/// candidates `obstacle_first`). The middle plane is checked at the start only: a half's hand
/// can end its approach with a finger over the plane and still close clear of it (the mug's
/// bimanual sets have no force closure without those).
pub fn approach_clear(
    problem: &Problem,
    run: HandRun,
    palm_pose: &Isometry3<f64>,
    dofs: &[f64],
    approach: &Vector3<f64>,
    depth: f64,
) -> bool {
    if run.half.is_none() && run.rest.is_none() {
        return true;
    }
    let tau = problem.options.sim.threshold;
    let h = &problem.hands[run.hand];
    let vertices = hull_vertices(&h.hand, &h.body, palm_pose, dofs);
    vertices.iter().all(|v| on_half(problem, run.half, v))
        && run.rest.is_none_or(|r| {
            let t = &problem.object.rests[r];
            // Every vertex moves by the same travel, so the clearance at the approach's end is
            // the start's less that travel towards the table.
            let start = clearance(&vertices, &t.point, &t.normal);
            start > tau && start - depth * approach.dot(&t.normal) > tau
        })
}
