//! The grasp algorithm: back off if the start collides, approach until the first contact,
//! close each finger group, collect contacts.
//!
//! In: a hand and its [`HandBody`], a [`Scene`], a [`GraspStart`] (palm pose in the object
//! frame, DOF values, approach direction) and [`SimOptions`]. Out: [`SimulatedGrasp`].
//! Closing follows `docs/conventions.md`: a contact on a link stops every DOF that moves that
//! link; DOFs that move only links further out keep closing; a link touching an obstacle or
//! another finger stops too and the contact is recorded as such.

use super::advance::Advancer;
use super::body::HandBody;
use super::contacts::{SimContact, object_contacts};
use super::motion::{Motion, Spin};
use super::scene::Scene;
use super::toc::{Toc, Touched};
use super::{SimError, SimOptions, TocEngine, cast, convert};
use crate::grasp::hand::Hand;
use crate::grasp::hand::kinematics::link_poses;
use nalgebra::{Isometry3, Translation3, Vector3};
use parry3d_f64::shape::Triangle;
use std::time::{Duration, Instant};

/// Where and how a grasp starts.
#[derive(Debug, Clone)]
pub struct GraspStart {
    /// The palm frame in the object frame.
    pub palm_pose: Isometry3<f64>,
    /// DOF values (the preshape); clamped into the limits.
    pub dofs: Vec<f64>,
    /// Approach direction in the object frame; `None`: the hand's approach direction.
    pub approach: Option<Vector3<f64>>,
    /// Optional rotation while approaching (radians per metre travelled).
    pub spin: Option<Spin>,
}

/// Why a candidate was rejected.
#[derive(Debug, Clone, PartialEq)]
pub enum Failure {
    /// The hand still collides after backing off this far (m).
    StartsInCollision {
        /// How far it backed off.
        backoff: f64,
    },
    /// The approach touched an obstacle before the object.
    ObstacleFirst {
        /// The obstacle's name.
        obstacle: String,
        /// The link that touched it.
        link: String,
    },
    /// The approach passed the object without touching it.
    MissedObject,
    /// A query ran out of iterations.
    Stalled,
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Failure::StartsInCollision { backoff } => {
                write!(
                    f,
                    "the hand collides at its start pose even after backing off {:.1} mm",
                    backoff * 1e3
                )
            }
            Failure::ObstacleFirst { obstacle, link } => {
                write!(f, "link {link:?} touched obstacle {obstacle:?} before the object")
            }
            Failure::MissedObject => write!(f, "the approach passed the object without touching it"),
            Failure::Stalled => write!(f, "a time-of-contact query did not converge"),
        }
    }
}

/// A link touching an obstacle.
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleContact {
    /// The link.
    pub link: usize,
    /// The obstacle's index in the scene.
    pub obstacle: usize,
    /// Their gap (m).
    pub distance: f64,
}

/// Counts of one simulation.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SimStats {
    /// Time-of-contact queries (the approach and every closing motion).
    pub toc_queries: u32,
    /// Advancement iterations over all queries.
    pub iterations: u32,
    /// Distance queries (including contact collection).
    pub distance_queries: u32,
    /// How far the hand backed off at the start (m).
    pub backoff: f64,
    /// Wall time.
    pub elapsed: Duration,
}

impl SimStats {
    /// Mean iterations per query.
    pub fn iterations_per_query(&self) -> f64 {
        if self.toc_queries == 0 { 0.0 } else { f64::from(self.iterations) / f64::from(self.toc_queries) }
    }
}

/// The outcome of one simulated grasp.
#[derive(Debug, Clone)]
pub struct SimulatedGrasp {
    /// The palm frame in the object frame at the end of the approach.
    pub palm_pose: Isometry3<f64>,
    /// Final DOF values.
    pub dofs: Vec<f64>,
    /// Every link's pose in the object frame.
    pub link_poses: Vec<Isometry3<f64>>,
    /// Contacts on the object.
    pub contacts: Vec<SimContact>,
    /// Links touching obstacles.
    pub obstacle_contacts: Vec<ObstacleContact>,
    /// Links touching other fingers' links: `(moving link, other link)`.
    pub finger_contacts: Vec<(usize, usize)>,
    /// Why the candidate failed, if it did.
    pub failure: Option<Failure>,
    /// Counts.
    pub stats: SimStats,
}

fn check(hand: &Hand, start: &GraspStart) -> Result<Vector3<f64>, SimError> {
    if start.dofs.len() != hand.dofs.len() {
        return Err(SimError::Input(format!(
            "hand {} has {} DOFs but the start gives {} values",
            hand.name,
            hand.dofs.len(),
            start.dofs.len()
        )));
    }
    let pose = start.palm_pose.to_homogeneous();
    if start.dofs.iter().chain(pose.iter()).any(|v| !v.is_finite()) {
        return Err(SimError::Input("the start pose or DOF values are not finite".into()));
    }
    let u = start.approach.unwrap_or(start.palm_pose.rotation * hand.approach);
    u.try_normalize(1e-12)
        .filter(|u| u.iter().all(|v| v.is_finite()))
        .ok_or_else(|| SimError::Input("the approach direction has no length".into()))
}

/// Simulates one grasp candidate: back off if the start collides, approach to the first
/// touch, close every finger by conservative advancement, collect the contacts.
///
/// ```no_run
/// use nalgebra::{Isometry3, Vector3};
/// use semgrasp_core::grasp::hand::builtin;
/// use semgrasp_core::grasp::sim::{GraspStart, HandBody, ObjectShape, Scene, SimOptions, simulate};
/// use semgrasp_core::semantics::default_object::default_model;
///
/// let hand = builtin::load("sah_right", &Default::default())?;
/// let body = HandBody::new(&hand)?;
/// let scene = Scene::new(ObjectShape::new(&default_model(&Default::default())?.mesh)?);
/// let start = GraspStart {
///     palm_pose: Isometry3::translation(-0.2, 0.0, 0.05),
///     dofs: hand.preshape("power").map(|p| p.dofs.clone()).unwrap_or_default(),
///     approach: Some(Vector3::x()),
///     spin: None,
/// };
/// let grasp = simulate(&hand, &body, &scene, &start, &SimOptions::default())?;
/// println!("{} contacts, failure {:?}", grasp.contacts.len(), grasp.failure);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn simulate(
    hand: &Hand,
    body: &HandBody,
    scene: &Scene,
    start: &GraspStart,
    opts: &SimOptions,
) -> Result<SimulatedGrasp, SimError> {
    let t0 = Instant::now();
    let u = check(hand, start)?;
    let mut q = start.dofs.clone();
    hand.clamp(&mut q);
    let mut root = start.palm_pose * hand.palm.inverse();
    let mut adv = Advancer::new(hand, body, scene, opts);
    let mut stats = SimStats::default();
    let all: Vec<usize> = (0..hand.links.len()).filter(|&l| !body.link_geoms[l].is_empty()).collect();
    let mut failure = None;
    let mut stopped = vec![false; hand.dofs.len()];
    let mut obstacle_contacts = Vec::new();
    let mut finger_contacts = Vec::new();

    // 1. If the start collides, back off along the approach. The farthest allowed back-off
    //    must be free; from there the approach below moves forward to the first touch, which
    //    is the back-off found with no step size.
    let collides = |adv: &mut Advancer, root: Isometry3<f64>, stats: &mut SimStats| {
        let probe = Motion::rigid(hand, root, q.clone(), u, None, 0.0);
        // Deep starts first: parry's BVH intersection test stops at the first crossing
        // triangle, where the certified gaps below would measure every nearby triangle.
        // Then a piece wholly inside (one point each); only then the certified gaps, which
        // also see obstacles and other fingers.
        if crosses_object(hand, body, scene, &probe, stats) || inside(hand, body, scene, &probe) {
            return true;
        }
        let toc = adv.time_of_contact(&probe, &all, &[]);
        stats.distance_queries += toc.distance_queries;
        toc.touches.iter().any(|t| t.distance <= 0.0)
    };
    let mut extra = 0.0;
    if collides(&mut adv, root, &mut stats) {
        let far = Translation3::from(-u * opts.max_backoff) * root;
        if collides(&mut adv, far, &mut stats) {
            failure = Some(Failure::StartsInCollision { backoff: opts.max_backoff });
        } else {
            root = far;
            extra = opts.max_backoff;
        }
    }

    // 2. Approach.
    if failure.is_none() {
        let palm = root * hand.palm;
        let obj = scene.object.sphere;
        let length = extra
            + opts.approach_distance.unwrap_or_else(|| {
                (obj.center - Translation3::from(palm.translation.vector) * nalgebra::Point3::origin()).norm()
                    + obj.radius
            });
        if length > 0.0 {
            let motion = Motion::rigid(hand, root, q.clone(), u, start.spin, length);
            let toc = run(&mut adv, hand, body, scene, opts, &motion, &all, &[]);
            count(&mut stats, &toc);
            root = motion.root_at(toc.time);
            stats.backoff = (extra - toc.time).max(0.0);
            if toc.stalled {
                failure = Some(Failure::Stalled);
            } else if toc.touches.is_empty() {
                failure = Some(Failure::MissedObject);
            } else if let Some(t) = toc.touches.iter().find(|t| matches!(t.what, Touched::Obstacle(_))) {
                if let Touched::Obstacle(i) = t.what {
                    failure = Some(Failure::ObstacleFirst {
                        obstacle: scene.obstacles[i].name.clone(),
                        link: hand.links[t.link].name.clone(),
                    });
                }
            } else {
                for t in &toc.touches {
                    for &d in &body.link_dofs[t.link] {
                        stopped[d] = true;
                    }
                }
            }
        }
    }

    // 3. Close each group.
    if failure.is_none() {
        for group in &body.groups {
            let mut active: Vec<usize> = group.dofs.iter().copied().filter(|&d| !stopped[d]).collect();
            while !active.is_empty() {
                let mut qdot = vec![0.0; q.len()];
                for &d in &active {
                    qdot[d] = hand.dofs[d].closing_velocity;
                }
                let motion = Motion::closing(hand, root, q.clone(), qdot);
                let moving: Vec<usize> = all
                    .iter()
                    .copied()
                    .filter(|&l| body.link_dofs[l].iter().any(|d| active.contains(d)))
                    .collect();
                // Other fingers' links are checked (finger-finger contacts); the palm is not:
                // a finger closes onto its own palm only at its joint limits.
                let fixed: Vec<usize> = all
                    .iter()
                    .copied()
                    .filter(|l| body.link_finger[*l].is_some() && !moving.contains(l))
                    .collect();
                let toc = run(&mut adv, hand, body, scene, opts, &motion, &moving, &fixed);
                count(&mut stats, &toc);
                let mut qn = Vec::new();
                motion.dofs_at(toc.time, &mut qn);
                q = qn;
                if toc.stalled {
                    failure = Some(Failure::Stalled);
                    break;
                }
                if toc.touches.is_empty() {
                    break;
                }
                let before = active.len();
                for t in &toc.touches {
                    match t.what {
                        Touched::Object(_) => {}
                        Touched::Obstacle(i) => obstacle_contacts.push(ObstacleContact {
                            link: t.link,
                            obstacle: i,
                            distance: t.distance,
                        }),
                        Touched::Link(o) => finger_contacts.push((t.link, o)),
                    }
                    for &d in &body.link_dofs[t.link] {
                        stopped[d] = true;
                    }
                }
                active.retain(|&d| !stopped[d] && !at_limit(hand, &q, d));
                if active.len() == before {
                    break;
                }
            }
            if failure.is_some() {
                break;
            }
        }
    }

    let link_poses: Vec<Isometry3<f64>> = link_poses(hand, &q).into_iter().map(|p| root * p).collect();
    let mut queries = 0;
    // A rejected start never reached the object: its pose may be deep inside, where contacts
    // would mean nothing (and cost every nearby triangle).
    let contacts = if matches!(failure, Some(Failure::StartsInCollision { .. })) {
        Vec::new()
    } else {
        object_contacts(
            body,
            &scene.object,
            &link_poses,
            opts.threshold,
            &|g, c| adv.cover_hint(g, c),
            &mut queries,
        )
    };
    stats.distance_queries += queries;
    stats.elapsed = t0.elapsed();
    Ok(SimulatedGrasp {
        palm_pose: root * hand.palm,
        dofs: q,
        link_poses,
        contacts,
        obstacle_contacts,
        finger_contacts,
        failure,
        stats,
    })
}

/// Whether some link piece crosses the object's surface: [`ObjectShape::overlaps`] culls
/// with certified separating planes, and parry's exact intersection test decides each
/// triangle that is left.
///
/// [`ObjectShape::overlaps`]: super::object::ObjectShape::overlaps
fn crosses_object(hand: &Hand, body: &HandBody, scene: &Scene, m: &Motion, stats: &mut SimStats) -> bool {
    let (mut q, mut poses) = (Vec::new(), Vec::new());
    m.poses_at(hand, 0.0, &mut q, &mut poses);
    let mut world = Vec::new();
    body.geoms.iter().any(|g| {
        let pose = &poses[g.link];
        world.clear();
        world.extend(g.placed(pose));
        let sphere = g.sphere_at(pose);
        let ppose = convert::pose(pose);
        let mut exact = |tri: &Triangle| {
            stats.distance_queries += 1;
            parry3d_f64::query::intersection_test(&ppose, &g.shape, &parry3d_f64::math::Pose::IDENTITY, tri)
                .is_ok_and(|i| i.intersecting)
        };
        let mut queries = 0;
        let hit = scene.object.overlaps(&world, &sphere, &mut exact, &mut queries);
        stats.distance_queries += queries;
        hit
    })
}

/// Whether some link piece lies inside the object (one hull vertex suffices: a piece that
/// crosses the surface overlaps a triangle, one that does not is wholly inside or outside).
fn inside(hand: &Hand, body: &HandBody, scene: &Scene, m: &Motion) -> bool {
    let (mut q, mut poses) = (Vec::new(), Vec::new());
    m.poses_at(hand, 0.0, &mut q, &mut poses);
    body.geoms.iter().any(|g| g.points.first().is_some_and(|p| scene.object.contains(&(poses[g.link] * p))))
}

fn at_limit(hand: &Hand, q: &[f64], d: usize) -> bool {
    let dof = &hand.dofs[d];
    (dof.closing_velocity > 0.0 && q[d] >= dof.upper) || (dof.closing_velocity < 0.0 && q[d] <= dof.lower)
}

#[expect(clippy::too_many_arguments, reason = "one closing group's motion and everything it reads")]
fn run(
    adv: &mut Advancer,
    hand: &Hand,
    body: &HandBody,
    scene: &Scene,
    opts: &SimOptions,
    m: &Motion,
    moving: &[usize],
    fixed: &[usize],
) -> Toc {
    match opts.engine {
        TocEngine::Advancement => adv.time_of_contact(m, moving, fixed),
        TocEngine::ParryCast => cast::time_of_contact(hand, body, scene, m, moving, fixed),
    }
}

fn count(stats: &mut SimStats, toc: &Toc) {
    stats.toc_queries += 1;
    stats.iterations += toc.iterations;
    stats.distance_queries += toc.distance_queries;
}
