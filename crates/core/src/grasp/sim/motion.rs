//! One motion of the hand and the bound on how fast it brings any link point closer to
//! anything static.
//!
//! In: the root pose at the motion's start, the root's translation velocity and optional spin
//! (the palm's approach), the DOF values and the DOF speeds (a finger closing; each DOF stops
//! at its limit). Out: link poses at any motion time `s`, the next limit event, and per link a
//! [`LinkBound`]: its instantaneous twist, the largest speed μ of any of its points, and a
//! bound C on how fast the speed of any point along a fixed direction can change. Over a step
//! Δ no point of the link moves further than `ρ₀Δ + ½CΔ²` along a direction `n`, where `ρ₀` is
//! the link's largest speed along `n` now (its support in the twist), nor further than `μΔ`.
//!
//! How C is bounded: a point's velocity is `V + Σ_j ω_j a_j × (p − o_j)` over the moving joints
//! (the spin first). Its derivative is `Σ_j ω_j (ȧ_j × (p − o_j) + a_j × (ṗ − ȯ_j))`, with
//! `|ȧ_j| ≤ Σ_{i<j} |ω_i|` over the joints before j whose axes are not all parallel to it
//! (parallel flexion axes keep each other fixed), `|p − o_j| ≤ R_j` (the reach) and
//! `|ṗ − ȯ_j| ≤ Σ_{i≤j} |ω_i| R_j + Σ_{i>j} |ω_i| R_i`.

use crate::grasp::hand::kinematics::{link_poses_into, link_poses_of};
use crate::grasp::hand::{Hand, JointKind};
use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

use super::body::HandBody;
use super::planar::{CHAIN, Planar};

/// A rotation of the whole hand about an axis while it translates (per unit of motion time).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spin {
    /// A point on the axis at the motion's start (object frame).
    pub center: Point3<f64>,
    /// The axis (object frame).
    pub axis: Unit<Vector3<f64>>,
    /// Radians per unit of motion time.
    pub rate: f64,
}

/// One motion: a rigid root motion and constant DOF speeds, each DOF stopping at its limit.
#[derive(Debug, Clone)]
pub struct Motion {
    /// Root pose in the object frame at `s = 0`.
    pub root: Isometry3<f64>,
    /// Root translation per unit time (object frame).
    pub velocity: Vector3<f64>,
    /// Optional rotation of the root.
    pub spin: Option<Spin>,
    /// DOF values at `s = 0`.
    pub q0: Vec<f64>,
    /// DOF speeds (0 for DOFs that do not move).
    pub qdot: Vec<f64>,
    /// The motion time at which it ends.
    pub end: f64,
    limit_at: Vec<f64>,
}

/// One moving joint on a link's path: axis and origin (object frame), rate, the link's reach
/// from it, and whether it is revolute.
type Entry = (Vector3<f64>, Point3<f64>, f64, f64, bool);

/// How fast a link can move, at one instant of a motion.
#[derive(Debug, Clone, Copy)]
pub struct LinkBound {
    /// A reference point (the link frame origin, object frame).
    pub origin: Point3<f64>,
    /// Velocity of that point.
    pub velocity: Vector3<f64>,
    /// Angular velocity.
    pub omega: Vector3<f64>,
    /// The largest speed of any point of the link, valid over the whole motion segment.
    pub speed: f64,
    /// Bound on the rate of change of any point's velocity along any fixed direction.
    pub accel: f64,
    /// Per moving revolute joint: its axis, its share of `accel`, and whether the axis itself
    /// turns during the motion. A joint whose axis stays put only moves points in planes
    /// normal to it, so along n its share shrinks by `|n × axis|`.
    terms: [(Vector3<f64>, f64, bool); 8],
    n_terms: usize,
    /// For a planar motion (the root still, every moving joint revolute about one fixed axis
    /// direction): the chain, for exact plane-crossing times.
    pub planar: Option<Planar>,
}

impl LinkBound {
    /// Velocity of the point `p` (object frame).
    pub fn velocity_at(&self, p: &Point3<f64>) -> Vector3<f64> {
        self.velocity + self.omega.cross(&(p - self.origin))
    }

    /// For a planar motion, the common joint axis: no point moves along it.
    pub fn plane_axis(&self) -> Option<Vector3<f64>> {
        self.planar.map(|p| p.axis)
    }

    /// The bound on the rate of change of any point's velocity along the unit direction `n`.
    pub fn accel_along(&self, n: &Vector3<f64>) -> f64 {
        self.terms[..self.n_terms]
            .iter()
            .map(|(a, c, turns)| if *turns { *c } else { c * n.cross(a).norm() })
            .sum::<f64>()
            .min(self.accel)
    }

    /// The largest step Δ for which a gap `gap` along direction `n` cannot close, given the
    /// link's largest speed `rho` along `n` now.
    pub fn step(&self, gap: f64, rho: f64, n: &Vector3<f64>) -> f64 {
        self.step_with(gap, rho, self.accel_along(n))
    }

    /// [`LinkBound::step`] with the acceleration bound along n given (`accel_along(n)`), for
    /// many points along one direction.
    pub fn step_with(&self, gap: f64, rho: f64, accel: f64) -> f64 {
        let full = if self.speed > 0.0 { gap / self.speed } else { f64::INFINITY };
        let dir = if accel > 0.0 {
            2.0 * gap / (rho + (rho * rho + 2.0 * accel * gap).sqrt())
        } else if rho > 0.0 {
            gap / rho
        } else {
            f64::INFINITY
        };
        full.max(dir)
    }
}

impl Motion {
    /// A motion; `end` is when it stops at the latest. DOF speeds are zeroed where a DOF already
    /// sits at the limit it moves towards.
    pub fn new(hand: &Hand, root: Isometry3<f64>, q0: Vec<f64>, qdot: Vec<f64>, end: f64) -> Motion {
        let limit_at = q0
            .iter()
            .zip(&qdot)
            .zip(&hand.dofs)
            .map(|((&q, &v), d)| {
                if v > 0.0 {
                    ((d.upper - q) / v).max(0.0)
                } else if v < 0.0 {
                    ((d.lower - q) / v).max(0.0)
                } else {
                    f64::INFINITY
                }
            })
            .collect();
        Motion { root, velocity: Vector3::zeros(), spin: None, q0, qdot, end, limit_at }
    }

    /// A closing motion: it ends when every moving DOF has reached its limit (a DOF without
    /// finite limits turns at most one revolution).
    pub fn closing(hand: &Hand, root: Isometry3<f64>, q0: Vec<f64>, qdot: Vec<f64>) -> Motion {
        let mut m = Motion::new(hand, root, q0, qdot, 0.0);
        for (t, v) in m.limit_at.iter_mut().zip(&m.qdot) {
            if t.is_infinite() && *v != 0.0 {
                *t = std::f64::consts::TAU / v.abs();
            }
        }
        m.end = m.limit_at.iter().copied().filter(|t| t.is_finite()).fold(0.0, f64::max);
        m
    }

    /// A rigid translation of the hand along `velocity` (and an optional spin).
    pub fn rigid(
        hand: &Hand,
        root: Isometry3<f64>,
        q: Vec<f64>,
        velocity: Vector3<f64>,
        spin: Option<Spin>,
        end: f64,
    ) -> Motion {
        let n = q.len();
        let mut m = Motion::new(hand, root, q, vec![0.0; n], end);
        m.velocity = velocity;
        m.spin = spin;
        m
    }

    /// The rest of this motion from time `s`: the same root velocity, spin (its axis moved
    /// with the root's translation) and DOF speeds (zero for DOFs at their limits by then).
    pub fn from_time(&self, hand: &Hand, s: f64) -> Motion {
        let (mut q, mut rates) = (Vec::new(), Vec::new());
        self.dofs_at(s, &mut q);
        self.rates_at(s, &mut rates);
        let mut m = Motion::new(hand, self.root_at(s), q, rates, (self.end - s).max(0.0));
        m.velocity = self.velocity;
        m.spin = self.spin.map(|sp| Spin { center: sp.center + self.velocity * s, ..sp });
        m
    }

    /// Whether only the root translates (no spin, no DOF moves).
    pub fn is_translation(&self) -> bool {
        self.spin.is_none() && self.qdot.iter().all(|&v| v == 0.0)
    }

    /// Root pose at time `s`.
    pub fn root_at(&self, s: f64) -> Isometry3<f64> {
        let t = Translation3::from(self.velocity * s);
        match self.spin {
            None => t * self.root,
            Some(sp) => {
                let r = UnitQuaternion::from_axis_angle(&sp.axis, sp.rate * s);
                let about = Translation3::from(sp.center.coords) * r * Translation3::from(-sp.center.coords);
                t * about * self.root
            }
        }
    }

    /// DOF values at time `s`.
    pub fn dofs_at(&self, s: f64, out: &mut Vec<f64>) {
        out.clear();
        out.extend(self.q0.iter().zip(&self.qdot).zip(&self.limit_at).map(|((&q, &v), &t)| q + v * s.min(t)));
    }

    /// DOF speeds at time `s` (a DOF at its limit has stopped).
    pub fn rates_at(&self, s: f64, out: &mut Vec<f64>) {
        out.clear();
        out.extend(self.qdot.iter().zip(&self.limit_at).map(|(&v, &t)| if s < t { v } else { 0.0 }));
    }

    /// The next time after `s` at which a DOF reaches its limit (or the end).
    pub fn next_event(&self, s: f64) -> f64 {
        self.limit_at.iter().copied().filter(|&t| t > s).fold(self.end, f64::min)
    }

    /// Link poses in the object frame at time `s`; `q` receives the DOF values.
    pub fn poses_at(&self, hand: &Hand, s: f64, q: &mut Vec<f64>, out: &mut Vec<Isometry3<f64>>) {
        self.dofs_at(s, q);
        link_poses_into(hand, q, out);
        let root = self.root_at(s);
        for p in out.iter_mut() {
            *p = root * *p;
        }
    }

    /// [`Motion::poses_at`] for the links marked in `needed` (which holds their ancestors)
    /// only; the other entries of `out` (one pose per link) are left as they were.
    pub fn poses_of(
        &self,
        hand: &Hand,
        s: f64,
        needed: &[bool],
        q: &mut Vec<f64>,
        out: &mut [Isometry3<f64>],
    ) {
        self.dofs_at(s, q);
        link_poses_of(hand, q, needed, out);
        let root = self.root_at(s);
        for (p, _) in out.iter_mut().zip(needed).filter(|(_, n)| **n) {
            *p = root * *p;
        }
    }

    /// The bound for `link` at time `s`, given the poses and DOF speeds at `s`.
    pub fn link_bound(
        &self,
        hand: &Hand,
        body: &HandBody,
        link: usize,
        s: f64,
        poses: &[Isometry3<f64>],
        rates: &[f64],
    ) -> LinkBound {
        let origin = Point3::from(poses[link].translation.vector);
        // (axis, origin, rate, reach, revolute) per moving entry, the spin first.
        let mut chain: [Entry; CHAIN] = [(Vector3::zeros(), Point3::origin(), 0.0, 0.0, true); CHAIN];
        let mut n = 0;
        if let Some(sp) = self.spin {
            let c = sp.center + self.velocity * s;
            let r = body.link_geoms[link]
                .iter()
                .map(|&g| {
                    (poses[link] * body.geoms[g].sphere.center - c).norm() + body.geoms[g].sphere.radius
                })
                .fold(0.0, f64::max);
            chain[0] = (sp.axis.into_inner(), c, sp.rate, r, true);
            n = 1;
        }
        for &(j, reach) in &body.reach[link] {
            let jt = &hand.joints[j];
            let w: f64 = jt.coupling.terms.iter().map(|&(k, m)| m * rates[k]).sum();
            if w == 0.0 || n == chain.len() {
                continue;
            }
            let frame = poses[jt.parent] * jt.origin;
            chain[n] = (
                frame.rotation * jt.axis.into_inner(),
                Point3::from(frame.translation.vector),
                w,
                reach,
                jt.kind != JointKind::Prismatic,
            );
            n += 1;
        }
        let chain = &chain[..n];
        let mut velocity = self.velocity;
        let mut omega = Vector3::zeros();
        let mut speed = self.velocity.norm();
        for &(a, o, w, r, rev) in chain {
            if rev {
                velocity += (a * w).cross(&(origin - o));
                omega += a * w;
                speed += w.abs() * r;
            } else {
                velocity += a * w;
                speed += w.abs();
            }
        }
        let mut accel = 0.0;
        let mut terms = [(Vector3::zeros(), 0.0, false); 8];
        let mut n_terms = 0;
        for (e, &(a, _, w, r, rev)) in chain.iter().enumerate() {
            let mut tilt = 0.0;
            let mut parallel = true;
            for i in (0..e).rev() {
                let (ai, _, wi, _, revi) = chain[i];
                if revi {
                    parallel &= ai.cross(&a).norm() < 1e-9;
                    if !parallel {
                        tilt += wi.abs();
                    }
                }
            }
            if !rev {
                accel += w.abs() * tilt;
                continue;
            }
            let mut rel = 0.0;
            for (i, &(_, _, wi, ri, revi)) in chain.iter().enumerate() {
                rel += match (revi, i <= e) {
                    (true, true) => wi.abs() * r,
                    (true, false) => wi.abs() * ri,
                    (false, true) => 0.0,
                    (false, false) => wi.abs(),
                };
            }
            let share = w.abs() * (tilt * r + rel);
            accel += share;
            if n_terms < terms.len() {
                terms[n_terms] = (a, share, tilt > 0.0);
                n_terms += 1;
            } else {
                terms[terms.len() - 1].1 += share;
                terms[terms.len() - 1].2 = true;
            }
        }
        let planar = self.spin.is_none()
            && self.velocity == Vector3::zeros()
            && !chain.is_empty()
            && chain.iter().all(|&(a, _, _, _, rev)| rev && a.cross(&chain[0].0).norm() < 1e-9);
        let planar = planar.then(|| {
            let axis = chain[0].0.normalize();
            let mut p =
                Planar { axis, origins: [Point3::origin(); CHAIN], rates: [0.0; CHAIN], len: chain.len() };
            for (k, &(a, o, w, _, _)) in chain.iter().enumerate() {
                p.origins[k] = o;
                p.rates[k] = w * a.dot(&axis).signum();
            }
            p
        });
        LinkBound { origin, velocity, omega, speed, accel, terms, n_terms, planar }
    }
}
