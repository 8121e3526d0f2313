//! The robot's question: which stored grasps can be made on the object in this pose, among
//! these obstacles, for this task.
//!
//! In: stored grasps, the hands (from the database), the object's pose in the world, world
//! obstacles (a table under a resting pose among them), the primitives a task avoids, an
//! optional place pose and regrasp pair. Out: [`Answers`]: the grasps whose whole motion —
//! the approach, the fingers' closing and the grasp ([`clear`]) — keeps the clearance from
//! every obstacle and whose grip holds the weight under the world gravity ([`regrip`]), best
//! epsilon first, with world-frame palm poses, forces, torques and θ_ref; with `explain`, why
//! every other grasp was turned down; and the time each phase took.
//!
//! Grasps are tried in epsilon order, in batches checked on all threads, and the search stops
//! at `limit` answers (unless `explain`), so a query costs what its answers cost plus the
//! grasps it turns down on the way.

pub mod clear;
pub mod regrip;
pub mod tasks;
mod types;

pub use clear::{Blocked, Phase};
pub use types::{Answer, Answers, Phases, Reason, Rejected};

use crate::grasp::analysis::grip::GripError;
use crate::grasp::hand::{Hand, Side};
use crate::grasp::sim::convert;
use crate::grasp::sim::{HandBody, Obstacle};
use crate::grasp::stored::StoredGrasp;
use crate::semantics::annotation::Annotation;
use nalgebra::{Isometry3, Point3, Vector3};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};
use std::time::{Duration, Instant};

/// What the robot asks.
#[derive(Debug, Clone)]
pub struct Query<'a> {
    /// Object frame → world.
    pub pose: Isometry3<f64>,
    /// World obstacles (for the pose and the place alike).
    pub obstacles: &'a [Obstacle],
    /// World obstacles of the pose only: the table the object rests on.
    pub table: Option<Obstacle>,
    /// The stable plane the object rests on (on `table`): only grasps the planner found
    /// feasible on it are checked (the others are turned down with filter `plane`).
    pub plane: Option<usize>,
    /// The object's primitives whose tags are to be avoided (object frame).
    pub avoid: Vec<&'a Annotation>,
    /// Per tag a task touches: the object's primitives with it (object frame); some contact
    /// must lie in one of them.
    pub touch: Vec<(String, Vec<&'a Annotation>)>,
    /// Also clear with the object put down here, with the table it is put on.
    pub place: Option<(Isometry3<f64>, Option<Obstacle>)>,
    /// Only grasps feasible on both stable planes.
    pub regrasp: Option<[usize; 2]>,
    /// Only this hand (name).
    pub hand: Option<String>,
    /// Only this side.
    pub side: Option<Side>,
    /// Only grasps whose physics check passed both tests (`semgrasp validate --db`).
    pub validated: bool,
    /// At most this many answers.
    pub limit: usize,
    /// Check every grasp and say why each turned down was turned down.
    pub explain: bool,
    /// World gravity (m/s²).
    pub gravity: Vector3<f64>,
    /// Object mass (kg).
    pub mass: f64,
    /// Its centre of mass (object frame).
    pub center_of_mass: Point3<f64>,
    /// Friction for the forces.
    pub friction: f64,
    /// Clearance (m) an obstacle must keep from the hand.
    pub threshold: f64,
}

/// The stored grasps with their hands, prepared for queries: what a check needs of a grasp in
/// every query (its hand's pieces at the grasp) is computed the first time it is needed and
/// kept, and so is each grip for the gravity (object frame), mass, centre of mass and friction
/// it was solved for — a resting pose's gravity is the same at every yaw and place on the
/// table — so a robot that loads its grasps once pays for each once.
#[derive(Debug)]
pub struct GraspSet<'a> {
    grasps: &'a [StoredGrasp],
    hands: &'a [(Hand, HandBody)],
    hand_of: Vec<Option<usize>>,
    prepared: Vec<OnceLock<clear::Prepared>>,
    grips: Mutex<HashMap<GripKey, Result<regrip::Regrip, GripError>>>,
}

/// A grip's inputs, bit for bit: the grasp, gravity (object frame), mass, centre of mass,
/// friction.
type GripKey = (usize, [u64; 8]);

impl<'a> GraspSet<'a> {
    /// `hands[i]` goes with the hand names in the grasps.
    pub fn new(grasps: &'a [StoredGrasp], hands: &'a [(Hand, HandBody)]) -> Self {
        let hand_of = grasps.iter().map(|g| hands.iter().position(|(h, _)| h.name == g.hand)).collect();
        GraspSet {
            grasps,
            hands,
            hand_of,
            prepared: (0..grasps.len()).map(|_| OnceLock::new()).collect(),
            grips: Mutex::new(HashMap::new()),
        }
    }

    /// Grasp `i`'s hand, its pieces and its prepared check.
    fn get(&self, i: usize) -> Option<(&'a Hand, &'a HandBody, &clear::Prepared)> {
        let (hand, body) = self.hands.get(self.hand_of[i]?)?;
        Some((hand, body, self.prepared[i].get_or_init(|| clear::prepare(hand, body, &self.grasps[i]))))
    }
}

/// Answers the query; `hands[i]` goes with the hand names in the grasps.
pub fn answer(q: &Query, grasps: &[StoredGrasp], hands: &[(Hand, HandBody)]) -> Vec<Answer> {
    answer_explained(q, grasps, hands).answers
}

/// [`answer`] with the grasps turned down and the phases' times.
pub fn answer_explained(q: &Query, grasps: &[StoredGrasp], hands: &[(Hand, HandBody)]) -> Answers {
    answer_set(q, &GraspSet::new(grasps, hands))
}

/// Clear checks are made this many at a time at first (on all threads), twice as many each
/// further round.
const FIRST_BATCH: usize = 64;

/// [`answer_explained`] on a prepared set.
pub fn answer_set(q: &Query, set: &GraspSet) -> Answers {
    let t = Instant::now();
    let mut out = Answers::default();
    let prims = |a: &[&Annotation]| -> Vec<Obstacle> {
        a.iter().filter_map(|a| Obstacle::primitive(&a.name, &a.shape, &a.pose).ok()).collect()
    };
    let avoid = prims(&q.avoid);
    let touch: Vec<(&String, Vec<Obstacle>)> = q.touch.iter().map(|(tag, a)| (tag, prims(a))).collect();
    // The table first: a plane test per vertex turns most grasps down, before any distance query.
    let with =
        |table: &Option<Obstacle>| -> Vec<Obstacle> { table.iter().chain(q.obstacles).cloned().collect() };
    let scene = with(&q.table);
    let place = q.place.as_ref().map(|(pose, table)| (pose, with(table)));
    let mut order: Vec<usize> = Vec::with_capacity(set.grasps.len());
    for (i, g) in set.grasps.iter().enumerate() {
        match filter(q, g) {
            Some(filter) => out.rejected.push(Rejected { rank: g.rank, reason: Reason::Filter { filter } }),
            None => order.push(i),
        }
    }
    let eps = |i: &usize| &set.grasps[*i];
    order.sort_by(|a, b| eps(b).epsilon.total_cmp(&eps(a).epsilon).then(eps(a).rank.cmp(&eps(b).rank)));
    out.phases.select = t.elapsed();
    let (avoid_scene, clear_scene) = (clear::Scene::new(&avoid), clear::Scene::new(&scene));
    let place_scene = place.as_ref().map(|(pose, o)| (*pose, clear::Scene::new(o)));
    let ctx = Context {
        q,
        set,
        avoid: &avoid,
        avoid_scene: &avoid_scene,
        touch: &touch,
        scene: &clear_scene,
        place: place_scene.as_ref(),
        g_obj: q.pose.rotation.inverse() * q.gravity,
    };
    // Clear checks in growing batches on all threads, in epsilon order; the grips (the dear
    // part) only for as many clear grasps as answers are still wanted, the best first.
    let (mut next, mut batch) = (0, FIRST_BATCH);
    let mut pending: std::collections::VecDeque<usize> = std::collections::VecDeque::new();
    loop {
        let wanted = q.limit.saturating_sub(out.answers.len());
        if wanted == 0 && !q.explain {
            break;
        }
        if pending.len() < wanted.max(1) && next < order.len() {
            // With `explain` and the answers in, the rest in one go.
            let size = if wanted == 0 { order.len() } else { batch };
            let chunk = &order[next..(next + size).min(order.len())];
            next += chunk.len();
            batch *= 2;
            let checked: Vec<(usize, Duration, Duration, Result<(), Reason>)> =
                chunk.par_iter().map(|&i| ctx.clear(i)).collect();
            for (i, task, clear, r) in checked {
                out.phases.avoid += task;
                out.phases.clear += clear;
                match r {
                    Ok(()) => pending.push_back(i),
                    Err(reason) => out.rejected.push(Rejected { rank: set.grasps[i].rank, reason }),
                }
            }
        } else if wanted > 0 && !pending.is_empty() {
            let take: Vec<usize> = pending.drain(..wanted.min(pending.len())).collect();
            let grips: Vec<(Duration, Result<Answer, Reason>)> =
                take.par_iter().map(|&i| ctx.grip(i)).collect();
            for (&i, (t, r)) in take.iter().zip(grips) {
                out.phases.grip += t;
                match r {
                    Ok(a) => out.answers.push(a),
                    Err(reason) => out.rejected.push(Rejected { rank: set.grasps[i].rank, reason }),
                }
            }
        } else {
            break;
        }
    }
    if q.explain {
        out.rejected.extend(
            pending.into_iter().map(|i| Rejected { rank: set.grasps[i].rank, reason: Reason::Limit }),
        );
    }
    out
}

/// What a batch's grasps are checked against.
struct Context<'a> {
    q: &'a Query<'a>,
    set: &'a GraspSet<'a>,
    avoid: &'a [Obstacle],
    avoid_scene: &'a clear::Scene<'a>,
    touch: &'a [(&'a String, Vec<Obstacle>)],
    scene: &'a clear::Scene<'a>,
    place: Option<&'a (&'a Isometry3<f64>, clear::Scene<'a>)>,
    g_obj: Vector3<f64>,
}

impl Context<'_> {
    /// Grasp `i` against the task's tags and the scene (and the place): the times of both.
    fn clear(&self, i: usize) -> (usize, Duration, Duration, Result<(), Reason>) {
        let (q, g) = (self.q, &self.set.grasps[i]);
        let Some((hand, body, prepared)) = self.set.get(i) else {
            return (i, Duration::ZERO, Duration::ZERO, Err(Reason::NoHand));
        };
        let t = Instant::now();
        let avoided = untouched(g, self.touch, q.threshold)
            .or_else(|| avoided(hand, body, g, prepared, self.avoid, self.avoid_scene, q.threshold));
        let task = t.elapsed();
        if let Some(reason) = avoided {
            return (i, task, Duration::ZERO, Err(reason));
        }
        let t = Instant::now();
        let r = clear::check_in(hand, body, g, prepared, &q.pose, self.scene, q.threshold)
            .map_err(|b| Reason::Blocked { obstacle: b.obstacle, phase: b.phase })
            .and_then(|()| match self.place {
                Some((pose, o)) => clear::check_in(hand, body, g, prepared, pose, o, q.threshold)
                    .map_err(|b| Reason::Place { obstacle: b.obstacle, phase: b.phase }),
                None => Ok(()),
            });
        (i, task, t.elapsed(), r)
    }

    /// Grasp `i`'s grip under the pose's gravity, as an answer.
    fn grip(&self, i: usize) -> (Duration, Result<Answer, Reason>) {
        let (q, g) = (self.q, &self.set.grasps[i]);
        let Some((hand, _, _)) = self.set.get(i) else { return (Duration::ZERO, Err(Reason::NoHand)) };
        let t = Instant::now();
        let (w, c) = (self.g_obj, q.center_of_mass);
        let key = (i, [w.x, w.y, w.z, q.mass, c.x, c.y, c.z, q.friction].map(f64::to_bits));
        let cached = self.set.grips.lock().ok().and_then(|m| m.get(&key).cloned());
        // Resting on a plane the planner solved this grasp's grip for, with the same inputs.
        let stored = || q.plane.and_then(|k| regrip::stored(g, k, &w, q.mass, &c, q.friction)).map(Ok);
        let r = cached.or_else(stored).unwrap_or_else(|| {
            let r = regrip::regrip(hand, g, &w, q.mass, c, q.friction);
            if let Ok(mut m) = self.set.grips.lock() {
                m.insert(key, r.clone());
            }
            r
        });
        let took = t.elapsed();
        let r = r.map(|r| Answer {
            rank: g.rank,
            palm_pose: q.pose * g.palm_pose,
            start_pose: q.pose * g.start_pose,
            forces: r.grip.forces.iter().map(|f| (q.pose.rotation * Vector3::from(*f)).into()).collect(),
            torques: r.grip.torques,
            theta_ref: r.theta_ref,
            resisted_force: r.grip.resisted_force,
            resisted_torque: r.grip.resisted_torque,
        });
        (took, r.map_err(|e| Reason::Grip { error: e.to_string() }))
    }
}

/// The filter that turns `g` down, if any.
fn filter(q: &Query, g: &StoredGrasp) -> Option<&'static str> {
    if q.hand.as_ref().is_some_and(|h| *h != g.hand) {
        return Some("hand");
    }
    if q.side.is_some_and(|s| s != g.side) {
        return Some("side");
    }
    if q.validated && !g.validation.as_ref().is_some_and(|v| v.passed()) {
        return Some("validated");
    }
    if let Some([k, l]) = q.regrasp
        && !(g.stable_planes.contains(&k) && g.stable_planes.contains(&l))
    {
        return Some("regrasp");
    }
    if q.plane.is_some_and(|k| !g.stable_planes.contains(&k)) {
        return Some("plane");
    }
    None
}

/// The first tag to touch on which no contact of `g` lies (within the clearance).
fn untouched(g: &StoredGrasp, touch: &[(&String, Vec<Obstacle>)], tol: f64) -> Option<Reason> {
    touch
        .iter()
        .find(|(_, prims)| {
            !g.contacts.iter().any(|c| {
                prims
                    .iter()
                    .any(|o| o.shape.distance_to_point(&o.pose, convert::point(&c.point), true) <= tol)
            })
        })
        .map(|(tag, _)| Reason::Touch { tag: (*tag).clone() })
}

/// Whether the tags to avoid turn `g` down: a contact within the clearance of an avoided
/// primitive, or the hand's motion near one (object frame).
fn avoided(
    hand: &Hand,
    body: &HandBody,
    g: &StoredGrasp,
    prepared: &clear::Prepared,
    avoid: &[Obstacle],
    avoid_scene: &clear::Scene,
    tol: f64,
) -> Option<Reason> {
    for o in avoid {
        if g.contacts
            .iter()
            .any(|c| o.shape.distance_to_point(&o.pose, convert::point(&c.point), true) <= tol)
        {
            return Some(Reason::Avoid { primitive: o.name.clone(), phase: None });
        }
    }
    clear::check_in(hand, body, g, prepared, &Isometry3::identity(), avoid_scene, tol)
        .err()
        .map(|b| Reason::Avoid { primitive: b.obstacle, phase: Some(b.phase) })
}
