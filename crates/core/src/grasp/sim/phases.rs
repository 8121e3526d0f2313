//! The phases of one grasp candidate, in order: back off if the start collides, approach to
//! the first touch, close each finger group, and where a finger met the scene's table lift
//! off it and close again (`docs/conventions.md`, "Closing").
//!
//! In: the hand, its body, the scene, the options and the start (palm, DOFs, approach). Out:
//! the state after each phase ([`Candidate`]): palm root, DOFs, stopped DOFs, obstacle and
//! finger contacts, counts, or the [`Failure`] that ended the candidate.

mod centring;

use super::advance::Advancer;
use super::body::HandBody;
use super::grasp::{Failure, ObstacleContact, SimStats};
use super::motion::{Motion, Spin};
use super::scene::Scene;
use super::toc::{Toc, Touched};
use super::{SimOptions, TocEngine, cast, overlap};
use crate::grasp::hand::Hand;
use nalgebra::{Isometry3, Translation3, Vector3};

/// How far (m) a placed approach stops short of its first touch.
const PLACED_CLEARANCE: f64 = 1e-3;
/// How far (m) the hand lifts off its table each time a finger reaches the table.
pub const LIFT_STEP: f64 = 0.03;
/// How far (m) the hand lifts off its table at most while closing.
pub const MAX_LIFT: f64 = 0.15;

/// One candidate between its phases.
pub(super) struct Candidate<'a> {
    pub(super) hand: &'a Hand,
    pub(super) body: &'a HandBody,
    pub(super) scene: &'a Scene,
    pub(super) opts: &'a SimOptions,
    pub(super) adv: Advancer<'a>,
    /// The advancer on the body's proxies, where it has them: queries start there.
    proxy_adv: Option<Advancer<'a>>,
    /// The links with collision geometry.
    all: Vec<usize>,
    /// The unit approach direction (object frame).
    u: Vector3<f64>,
    /// DOF values now.
    pub(super) q: Vec<f64>,
    /// The hand's root pose now.
    pub(super) root: Isometry3<f64>,
    pub(super) stats: SimStats,
    /// DOFs a contact has stopped.
    stopped: Vec<bool>,
    /// Links touching the object.
    touching: Vec<bool>,
    pub(super) obstacle_contacts: Vec<ObstacleContact>,
    pub(super) finger_contacts: Vec<(usize, usize)>,
}

impl<'a> Candidate<'a> {
    /// A candidate at its start: DOFs clamped into their limits, the root from the palm pose.
    pub(super) fn new(
        (hand, body, scene, opts): (&'a Hand, &'a HandBody, &'a Scene, &'a SimOptions),
        palm_pose: &Isometry3<f64>,
        dofs: &[f64],
        u: Vector3<f64>,
    ) -> Candidate<'a> {
        let mut q = dofs.to_vec();
        hand.clamp(&mut q);
        Candidate {
            hand,
            body,
            scene,
            opts,
            adv: Advancer::new(hand, body, scene, opts),
            proxy_adv: body.proxy.as_deref().map(|p| Advancer::new(hand, p, scene, opts)),
            all: (0..hand.links.len()).filter(|&l| !body.link_geoms[l].is_empty()).collect(),
            u,
            q,
            root: palm_pose * hand.palm.inverse(),
            stats: SimStats::default(),
            stopped: vec![false; hand.dofs.len()],
            touching: vec![false; hand.links.len()],
            obstacle_contacts: Vec::new(),
            finger_contacts: Vec::new(),
        }
    }

    /// One time-of-contact query. With proxies: on them first (they contain the pieces, so
    /// wherever they are free the pieces are), then from where they stopped on the pieces
    /// themselves, to the contact threshold; the counts are both stages'.
    fn toc(&mut self, m: &Motion, moving: &[usize], fixed: &[usize]) -> Toc {
        let (hand, body, scene, opts) = (self.hand, self.body, self.scene, self.opts);
        let (Some(pb), Some(padv)) = (body.proxy.as_deref(), self.proxy_adv.as_mut()) else {
            return run(&mut self.adv, hand, body, scene, opts, m, moving, fixed);
        };
        let first = run(padv, hand, pb, scene, opts, m, moving, fixed);
        if first.stalled || first.touches.is_empty() {
            return first;
        }
        let rest = m.from_time(hand, first.time);
        let second = run(&mut self.adv, hand, body, scene, opts, &rest, moving, fixed);
        Toc {
            time: first.time + second.time,
            touches: second.touches,
            iterations: first.iterations + second.iterations,
            distance_queries: first.distance_queries + second.distance_queries,
            stalled: second.stalled,
        }
    }

    /// Whether the hand at `root` (DOFs now) collides.
    fn collides(&mut self, root: Isometry3<f64>) -> bool {
        let (hand, body, scene) = (self.hand, self.body, self.scene);
        let probe = Motion::rigid(hand, root, self.q.clone(), self.u, None, 0.0);
        // Deep starts first: parry's BVH intersection test stops at the first crossing
        // triangle, where the certified gaps below would measure every nearby triangle.
        // Then a piece wholly inside (one point each); only then the certified gaps, which
        // also see obstacles and other fingers.
        let (mut q, mut poses) = (Vec::new(), Vec::new());
        probe.poses_at(hand, 0.0, &mut q, &mut poses);
        if overlap::overlaps_at(body, &scene.object, &poses, &mut self.stats.distance_queries) {
            return true;
        }
        let toc = self.adv.time_of_contact(&probe, &self.all, &[]);
        self.stats.distance_queries += toc.distance_queries;
        toc.touches.iter().any(|t| t.distance <= 0.0)
    }

    /// Phase 1: if the start collides, back off along the approach to a free start: first as far
    /// as it takes to clear the object's bounding sphere (or `max_backoff`), then, where an
    /// obstacle collides there, half as far, down to an eighth. From the free start the approach
    /// moves forward to the first touch, which is the back-off found with no step size. Returns
    /// how far it backed off.
    pub(super) fn back_off(&mut self) -> Result<f64, Failure> {
        if !self.collides(self.root) {
            return Ok(0.0);
        }
        let clear = self.clearing_distance();
        let limit = self.opts.max_backoff.map_or(clear, |m| m.min(clear));
        for k in 0..4 {
            let d = limit / f64::from(1u32 << k);
            let far = Translation3::from(-self.u * d) * self.root;
            if !self.collides(far) {
                self.root = far;
                self.stats.began_behind = d;
                return Ok(d);
            }
        }
        Err(Failure::StartsInCollision { backoff: limit })
    }

    /// How far back along the approach the hand's bounding sphere (DOFs now) leaves the
    /// object's, with the contact threshold to spare.
    fn clearing_distance(&self) -> f64 {
        let poses = crate::grasp::hand::kinematics::link_poses(self.hand, &self.q);
        let centre = self.root * self.hand.palm * nalgebra::Point3::origin();
        let radius = self
            .body
            .geoms
            .iter()
            .map(|g| ((self.root * poses[g.link]) * g.sphere.center - centre).norm() + g.sphere.radius)
            .fold(0.0, f64::max);
        let obj = &self.scene.object.sphere;
        let r = radius + obj.radius + 2.0 * self.opts.threshold;
        let d = centre - obj.center;
        let du = d.dot(&self.u);
        // |d − t·u| = r, the larger root (t ≥ 0: behind the start).
        (du + (du * du - d.norm_squared() + r * r).max(0.0).sqrt()).max(0.0)
    }

    /// Phase 2: the approach, `extra` (the back-off) plus the approach distance (the start's
    /// `depth`, else the option's, else past the whole object), to the first touch; the DOFs of
    /// links touching the object stop. With a depth, running its length is not a miss.
    pub(super) fn approach(
        &mut self,
        extra: f64,
        spin: Option<Spin>,
        depth: Option<f64>,
    ) -> Result<(), Failure> {
        let (hand, scene, opts) = (self.hand, self.scene, self.opts);
        let palm = self.root * hand.palm;
        let obj = scene.object.sphere;
        let length = extra
            + depth.or(opts.approach_distance).unwrap_or_else(|| {
                (obj.center - Translation3::from(palm.translation.vector) * nalgebra::Point3::origin()).norm()
                    + obj.radius
            });
        if length > 0.0 { self.approach_by(extra, spin, length, depth.is_some()) } else { Ok(()) }
    }

    /// The approach motion itself, `length` along the approach.
    fn approach_by(
        &mut self,
        extra: f64,
        spin: Option<Spin>,
        length: f64,
        placed: bool,
    ) -> Result<(), Failure> {
        let (hand, body, scene) = (self.hand, self.body, self.scene);
        let motion = Motion::rigid(hand, self.root, self.q.clone(), self.u, spin, length);
        let all = self.all.clone();
        let toc = self.toc(&motion, &all, &[]);
        count(&mut self.stats, &toc);
        self.root = motion.root_at(toc.time);
        self.stats.backoff = (extra - toc.time).max(0.0);
        if toc.stalled {
            return Err(Failure::Stalled);
        }
        if toc.touches.is_empty() {
            return if placed { Ok(()) } else { Err(Failure::MissedObject) };
        }
        // A placed start (a gripper around a pair) stops short of what it touched, so that
        // the fingers close from free: the path back is the path it came.
        if placed && toc.touches.iter().all(|t| matches!(t.what, Touched::Object(_))) {
            let back = (toc.time - PLACED_CLEARANCE).max(0.0);
            self.root = motion.root_at(back);
            self.stats.backoff = (extra - back).max(0.0);
            return Ok(());
        }
        if let Some(t) = toc.touches.iter().find(|t| matches!(t.what, Touched::Obstacle(_))) {
            if let Touched::Obstacle(i) = t.what {
                return Err(Failure::ObstacleFirst {
                    obstacle: scene.obstacles[i].name.clone(),
                    link: hand.links[t.link].name.clone(),
                });
            }
            return Ok(());
        }
        for t in &toc.touches {
            self.touching[t.link] = true;
        }
        // A finger pair on one DOF closes on (centring::Pair); any other DOF stops.
        for t in &toc.touches {
            for &d in &body.link_dofs[t.link] {
                if self.pair(d).is_none() {
                    self.stopped[d] = true;
                }
            }
        }
        Ok(())
    }

    /// Phase 3: close each group until its DOFs stop (a contact, a limit) or nothing more moves.
    pub(super) fn close(&mut self) -> Result<(), Failure> {
        for group in &self.body.groups {
            self.close_group(&group.dofs)?;
        }
        Ok(())
    }

    /// Whether a finger reached the scene's table in the last closing and the hand may still
    /// lift off it: the table's up direction.
    pub(super) fn may_lift(&self) -> Option<Vector3<f64>> {
        let table = self.scene.table?;
        let reached = self.obstacle_contacts.iter().any(|c| c.obstacle == table.obstacle);
        (reached && MAX_LIFT - self.stats.lifted >= self.opts.threshold).then_some(table.up)
    }

    /// Lifts the hand along `up` by [`LIFT_STEP`] (less where the budget [`MAX_LIFT`] ends; half
    /// and a quarter of it where the hand would collide there) and clears what the closing
    /// found (stopped DOFs, touches, obstacle and finger contacts), so that every group closes
    /// again from there; false when no lift is free.
    pub(super) fn lift(&mut self, up: &Vector3<f64>) -> bool {
        let step = LIFT_STEP.min(MAX_LIFT - self.stats.lifted);
        for k in 0..3 {
            let d = step / f64::from(1u32 << k);
            let to = Translation3::from(up * d) * self.root;
            if !self.collides(to) {
                self.root = to;
                self.stats.lifted += d;
                self.stopped.iter_mut().for_each(|s| *s = false);
                self.touching.iter_mut().for_each(|t| *t = false);
                self.obstacle_contacts.clear();
                self.finger_contacts.clear();
                return true;
            }
        }
        false
    }

    fn close_group(&mut self, dofs: &[usize]) -> Result<(), Failure> {
        let (hand, body) = (self.hand, self.body);
        let mut active: Vec<usize> = dofs.iter().copied().filter(|&d| !self.stopped[d]).collect();
        // A pair whose first finger touched during the approach centres now.
        for &d in &active {
            if body.dof_links[d].iter().any(|&l| self.touching[l]) {
                self.settle(d)?;
            }
        }
        active.retain(|&d| !self.stopped[d]);
        while !active.is_empty() {
            let mut qdot = vec![0.0; self.q.len()];
            for &d in &active {
                qdot[d] = hand.dofs[d].closing_velocity;
            }
            let motion = Motion::closing(hand, self.root, self.q.clone(), qdot);
            let moving: Vec<usize> = self
                .all
                .iter()
                .copied()
                .filter(|&l| body.link_dofs[l].iter().any(|d| active.contains(d)))
                .collect();
            // Other fingers' links are checked (finger-finger contacts); the palm is not:
            // a finger closes onto its own palm only at its joint limits.
            let fixed: Vec<usize> = self
                .all
                .iter()
                .copied()
                .filter(|l| body.link_finger[*l].is_some() && !moving.contains(l))
                .collect();
            let toc = self.toc(&motion, &moving, &fixed);
            count(&mut self.stats, &toc);
            let mut qn = Vec::new();
            motion.dofs_at(toc.time, &mut qn);
            self.q = qn;
            if toc.stalled {
                return Err(Failure::Stalled);
            }
            if toc.touches.is_empty() {
                break;
            }
            let before = active.len();
            for t in &toc.touches {
                match t.what {
                    Touched::Object(_) => self.touching[t.link] = true,
                    Touched::Obstacle(i) => self.obstacle_contacts.push(ObstacleContact {
                        link: t.link,
                        obstacle: i,
                        distance: t.distance,
                    }),
                    Touched::Link(o) => self.finger_contacts.push((t.link, o)),
                }
            }
            for t in &toc.touches {
                for &d in &body.link_dofs[t.link] {
                    if self.stopped[d] {
                        continue;
                    }
                    if matches!(t.what, Touched::Object(_)) && active.contains(&d) {
                        self.settle(d)?;
                    }
                    self.stopped[d] = true;
                }
            }
            active.retain(|&d| !self.stopped[d] && !at_limit(hand, &self.q, d));
            if active.len() == before {
                break;
            }
        }
        Ok(())
    }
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
