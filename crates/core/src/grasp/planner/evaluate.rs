//! One candidate: simulate it, check the teacher's constraints, measure its quality.
//!
//! In: a [`Candidate`], the scene of its hand run (and which of its obstacles stop a finger
//! rather than reject: its own table, its half's middle plane), the must-touch primitives,
//! friction. Out: an [`Evaluated`]: accepted (contacts, epsilon and its upper bound, the
//! simulated grasp; ranked by the disturbance, also the grip forces within the torque limits,
//! else those come later, by [`grip_of`], once it ranks into the kept set) or rejected with a
//! reason, and the counts (CPU time, queries, iterations).

use super::candidates::Candidate;
use super::grip::grasp_grip;
use super::runs::run_gravity;
use super::{Problem, Rank};
use crate::grasp::analysis::grip::{Grip, GripError};
use crate::grasp::analysis::{Contact, ContactModel, WrenchSpace, epsilon};
use crate::grasp::sim::{Failure, Obstacle, Scene, SimulatedGrasp, simulate_lifting};
use std::time::{Duration, Instant};

/// Rejection reasons, as reported in `stats.rejections`.
pub mod reason {
    /// The hand collides at its start even after backing off.
    pub const STARTS_IN_COLLISION: &str = "starts_in_collision";
    /// The approach touched an obstacle before the object.
    pub const OBSTACLE_FIRST: &str = "obstacle_first";
    /// The approach passed the object.
    pub const MISSED_OBJECT: &str = "missed_object";
    /// A time-of-contact query did not converge.
    pub const STALLED: &str = "stalled";
    /// A link touched an obstacle while closing.
    pub const OBSTACLE_CONTACT: &str = "obstacle_contact";
    /// A must-touch primitive holds none of the contacts.
    pub const MUST_TOUCH_MISSED: &str = "must_touch_missed";
    /// Epsilon is zero.
    pub const NO_FORCE_CLOSURE: &str = "no_force_closure";
    /// Epsilon is positive but at most the minimum.
    pub const LOW_EPSILON: &str = "epsilon_below_minimum";
    /// The wrench set was numerically degenerate.
    pub const DEGENERATE: &str = "degenerate_wrenches";
    /// Holding the weight needs a joint torque above the hand's limit.
    pub const TORQUE_LIMIT: &str = "torque_limit";
    /// No servo torques make contact forces that hold the weight inside the friction cones.
    pub const NO_GRIP: &str = "cannot_hold_weight";
    /// The grip is planned for less than the minimum fraction of the disturbance set.
    pub const LOW_DISTURBANCE: &str = "disturbance_below_minimum";
    /// The simulation refused the input.
    pub const SIM_ERROR: &str = "simulation_error";
    /// Skipped because the run was cancelled.
    pub const CANCELLED: &str = "cancelled";
}

/// An accepted candidate.
#[derive(Debug, Clone)]
pub struct Accepted {
    /// The simulated grasp.
    pub sim: SimulatedGrasp,
    /// Its contacts for the analysis.
    pub contacts: Vec<Contact>,
    /// Epsilon.
    pub epsilon: f64,
    /// Exact-cone upper bound.
    pub epsilon_upper: f64,
    /// The commanded forces, torques and the disturbance they resist; `None` until the grasp
    /// ranks into the kept set ([`grip_of`]), unless it ranks by the disturbance.
    pub grip: Option<Grip>,
}

/// The verdict on a candidate and what it cost.
#[derive(Debug, Clone)]
pub struct Evaluated {
    /// `Ok`: accepted; `Err`: the rejection reason.
    pub outcome: Result<Accepted, &'static str>,
    /// CPU time of simulation and analysis.
    pub cpu: Duration,
    /// Time-of-contact queries.
    pub toc_queries: u32,
    /// Advancement iterations.
    pub iterations: u32,
}

/// Whether some contact lies in the primitive or within `tol` of it.
pub fn touches(primitive: &Obstacle, contacts: &[Contact], tol: f64) -> bool {
    contacts.iter().any(|c| {
        let p = parry3d_f64::math::Vector::new(c.point.x, c.point.y, c.point.z);
        primitive.shape.distance_to_point(&primitive.pose, p, true) <= tol
    })
}

/// Evaluates one candidate in `scene`; `stops` are the indices of the scene's obstacles a
/// finger may stop on (its resting pose's own table, its half's middle plane). Where a finger
/// reaches the resting pose's table ([`Scene::table`]) the closing as it stands is judged first;
/// only where it has no force closure does the hand lift off the table and close again.
pub fn evaluate(
    problem: &Problem,
    (scene, stops): (&Scene, &[usize]),
    must_touch: &[Obstacle],
    friction: f64,
    cand: &Candidate,
) -> Evaluated {
    let t0 = Instant::now();
    let h = &problem.hands[cand.run.hand];
    let opts = &problem.options;
    // The verdict on the last grasp shown before a lift, and how far the hand had lifted then.
    let mut judged: Option<(f64, Result<Accepted, &'static str>)> = None;
    let mut lift = |g: &SimulatedGrasp| {
        let verdict = judge(problem, stops, must_touch, friction, cand, g.clone());
        let again = matches!(verdict, Err(reason::NO_FORCE_CLOSURE | reason::LOW_EPSILON));
        judged = Some((g.stats.lifted, verdict));
        again
    };
    let (outcome, q, it) = match simulate_lifting(&h.hand, &h.body, scene, &cand.start, &opts.sim, &mut lift)
    {
        Ok(sim) => {
            let (q, it) = (sim.stats.toc_queries, sim.stats.iterations);
            let outcome = match judged {
                Some((lifted, verdict)) if lifted == sim.stats.lifted => verdict,
                _ => judge(problem, stops, must_touch, friction, cand, sim),
            };
            (outcome, q, it)
        }
        Err(_) => (Err(reason::SIM_ERROR), 0, 0),
    };
    Evaluated { outcome, cpu: t0.elapsed(), toc_queries: q, iterations: it }
}

/// The verdict on one simulated closing of a candidate.
fn judge(
    problem: &Problem,
    stops: &[usize],
    must_touch: &[Obstacle],
    friction: f64,
    cand: &Candidate,
    sim: SimulatedGrasp,
) -> Result<Accepted, &'static str> {
    let opts = &problem.options;
    if let Some(f) = &sim.failure {
        return Err(match f {
            Failure::StartsInCollision { .. } => reason::STARTS_IN_COLLISION,
            Failure::ObstacleFirst { .. } => reason::OBSTACLE_FIRST,
            Failure::MissedObject => reason::MISSED_OBJECT,
            Failure::Stalled => reason::STALLED,
        });
    }
    // A resting pose's own table stops a finger that reaches it, as a real table would, and a
    // half's middle plane stops it where the other hand's half begins (its servo holds it
    // there: no contact, so θ_ref is where it stopped); the grasp stands on its object
    // contacts alone.
    if sim.obstacle_contacts.iter().any(|c| !stops.contains(&c.obstacle)) {
        return Err(reason::OBSTACLE_CONTACT);
    }
    let contacts: Vec<Contact> =
        sim.contacts.iter().map(|c| Contact { point: c.point, normal: c.normal }).collect();
    if !must_touch.iter().all(|m| touches(m, &contacts, opts.sim.threshold)) {
        return Err(reason::MUST_TOUCH_MISSED);
    }
    let space = WrenchSpace {
        center_of_mass: problem.object.center_of_mass,
        torque_radius: problem.object.torque_radius,
        friction,
        cone_edges: opts.cone_edges,
        model: ContactModel::Point,
        torsional_friction: 0.0,
    };
    let w = space.wrenches(&contacts);
    let Ok(quality) = epsilon(&w) else { return Err(reason::DEGENERATE) };
    if quality.epsilon <= 0.0 {
        return Err(reason::NO_FORCE_CLOSURE);
    }
    if quality.epsilon <= opts.min_epsilon {
        return Err(reason::LOW_EPSILON);
    }
    let upper =
        quality.facet_normals.iter().map(|u| space.exact_support(&contacts, u)).fold(f64::INFINITY, f64::min);
    let mut accepted = Accepted { sim, contacts, epsilon: quality.epsilon, epsilon_upper: upper, grip: None };
    if problem.options.rank == Rank::Disturbance {
        accepted.grip = Some(grip_of(problem, cand, &accepted, friction)?);
    }
    Ok(accepted)
}

/// The grip of an accepted candidate, or why it has none ([`reason::TORQUE_LIMIT`],
/// [`reason::NO_GRIP`], and [`reason::LOW_DISTURBANCE`] for a grip planned for less than
/// `min_planned` of the disturbance set).
pub fn grip_of(
    problem: &Problem,
    cand: &Candidate,
    acc: &Accepted,
    friction: f64,
) -> Result<Grip, &'static str> {
    let hand = &problem.hands[cand.run.hand].hand;
    let gravity = run_gravity(problem, cand.run);
    let grip =
        grasp_grip(problem, hand, (&acc.sim, &acc.contacts), friction, &gravity).map_err(|e| match e {
            GripError::TorqueLimit => reason::TORQUE_LIMIT,
            GripError::Unbalanced => reason::NO_GRIP,
        })?;
    if grip.planned < problem.options.min_planned {
        return Err(reason::LOW_DISTURBANCE);
    }
    Ok(grip)
}
