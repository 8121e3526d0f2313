//! One moving convex piece against static convex items: certified gaps, touches, and the
//! step each item allows.
//!
//! In: the piece (shape, hull vertices, pose), its [`LinkBound`], the threshold τ. Out: for an
//! item, a touch (gap under τ) or the largest step that keeps it beyond τ/2; bounding-sphere
//! culling times ([`earliest`]).

use super::climb::{Climb, Graph};
use super::convert;
use super::distance::{Gap, Piece, StaticShape, gap, lowest, vertex_gap};
use super::gjk::{self, Seed};
use super::motion::LinkBound;
use super::object::Sphere;
use nalgebra::{Point3, Vector3};
use parry3d_f64::math::Vector;

/// Predicted planes tried per limiting pair at most.
const PREDICT_ROUNDS: usize = 8;
/// A prediction round must lengthen the step by this fraction to go on.
const PREDICT_GAIN: f64 = 1e-6;
/// A predicted plane needs only a good direction (its gap is then measured exactly): GJK
/// stops at 0.1 % of the distance.
const PREDICT_STOP: gjk::Stop = gjk::Stop { above: f64::INFINITY, rel: 1e-3 };

/// What an evaluation proved about a pair that is not touching: it stays beyond τ/2 for
/// `step`, and its gap now is at least `gap`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Clearance {
    pub(super) step: f64,
    pub(super) gap: f64,
}

/// One moving piece's distance evaluations.
pub(super) struct PieceEval<'e> {
    pub(super) tau: f64,
    pub(super) bound: &'e LinkBound,
    pub(super) piece: Piece<'e>,
    /// The piece's bounding-sphere centre (object frame): the reference point for speeds.
    pub(super) center: Point3<f64>,
    pub(super) queries: u32,
    /// For a planar motion, its two lateral planes (normal ±axis).
    lateral: Option<[Lateral; 2]>,
}

/// A lateral plane of a planar motion: its normal, the piece's support and largest speed
/// along it, and the acceleration bound, the same for every item the piece meets.
#[derive(Debug, Clone, Copy)]
struct Lateral {
    n: Vector3<f64>,
    support: f64,
    speed: f64,
    accel: f64,
}

impl<'e> PieceEval<'e> {
    /// The evaluations of `piece`, moving as `bound` says, with contact threshold `tau`.
    pub(super) fn new(
        tau: f64,
        bound: &'e LinkBound,
        piece: Piece<'e>,
        center: Point3<f64>,
    ) -> PieceEval<'e> {
        let mut eval = PieceEval { tau, bound, piece, center, queries: 0, lateral: None };
        eval.lateral = bound.plane_axis().map(|a| {
            [a, -a].map(|n| Lateral {
                n,
                support: eval.support(&n),
                speed: eval.support_speed(&n),
                accel: bound.accel_along(&n),
            })
        });
        eval
    }
}

impl PieceEval<'_> {
    /// A planar motion's lateral planes: normal, the piece's support and largest speed along
    /// it (none for other motions).
    pub(super) fn lateral_planes(&self) -> impl Iterator<Item = (Vector3<f64>, f64, f64)> + '_ {
        self.lateral.iter().flatten().map(|l| (l.n, l.support, l.speed))
    }

    /// The certified gap to an item; `None` when they overlap. `seed` holds the pair's last
    /// GJK simplex: it starts this query, which replaces it with its own.
    pub(super) fn distance(
        &mut self,
        item: &StaticShape,
        hint: Option<&Vector3<f64>>,
        seed: &mut Seed,
    ) -> Option<Gap> {
        let (g, n) = gap(&self.piece, item, 0.5 * self.tau, hint, seed);
        self.queries += n;
        *seed = g.map_or(Seed::NONE, |g| g.seed);
        g
    }

    /// The certified gap to a conservative cover (a cluster's box or hull) by
    /// [`vertex_gap`] alone; `None` when it finds no separation.
    pub(super) fn cover_distance(
        &mut self,
        item: &StaticShape,
        hint: Option<&Vector3<f64>>,
        seed: &mut Seed,
    ) -> Option<Gap> {
        self.queries += 1;
        let g = vertex_gap(&self.piece, item, hint, seed);
        *seed = g.map_or(Seed::NONE, |g| g.seed);
        g
    }

    /// Evaluates one pair: a touch when within τ, otherwise the step it allows, which shrinks
    /// `max_step` and is returned with the pair's gap (a lower bound). `slot` holds the pair's
    /// last separation direction: when its plane already allows the whole `max_step`, GJK is
    /// skipped. `guess`, a direction from the piece to the item, starts GJK when neither the
    /// slot nor `seed` (the pair's last simplex) does.
    pub(super) fn pair(
        &mut self,
        slot: &mut Option<Vector3<f64>>,
        seed: &mut Seed,
        guess: Option<&Vector3<f64>>,
        item: &StaticShape,
        max_step: &mut f64,
        touch: impl FnOnce(f64),
    ) -> Option<Clearance> {
        if let Some(n) = *slot
            && let Some(clear) = self.plane_clear(&n, item, self.tau)
            && clear.step >= *max_step
        {
            return Some(clear);
        }
        match self.distance(item, slot.as_ref().or(guess), seed).map(|g| (g.lower, g.upper, g.normal)) {
            None => touch(0.0),
            Some((_, d, n)) if d < self.tau => {
                *slot = Some(n);
                touch(d)
            }
            Some((lo, d, _)) if lo <= 0.5 * self.tau => touch(d),
            Some((lo, _, n)) => {
                *slot = Some(n);
                let step = self.allow_step(lo, &n, *max_step, item);
                *max_step = max_step.min(step);
                return Some(Clearance { step, gap: lo });
            }
        }
        None
    }

    /// The step the plane normal to `n` allows, by the whole-piece bound, when the item's gap
    /// along it is at least `least` (else `None`), with that gap.
    pub(super) fn plane_clear(&self, n: &Vector3<f64>, item: &StaticShape, least: f64) -> Option<Clearance> {
        let g = lowest(item, n)? - self.support(n);
        (g >= least).then(|| Clearance {
            step: self.bound.step(g - 0.5 * self.tau, self.support_speed(n), n),
            gap: g,
        })
    }

    /// The step a gap `d` along `n` allows (exact where it could be below `max_step`, else
    /// possibly only a bound above it). For a planar motion the item's gap along the plane's
    /// axis is tried first: no point moves along it, so a positive gap there keeps the item
    /// out of reach for the whole motion, and the plane along `n` is not stepped at all.
    pub(super) fn allow_step(&self, d: f64, n: &Vector3<f64>, max_step: f64, item: &StaticShape) -> f64 {
        let mut step = 0.0f64;
        let half = 0.5 * self.tau;
        if let Some([up, down]) = &self.lateral
            && let Some((lo, hi)) = extent(item, &up.n)
        {
            for (g, l) in [(lo - up.support, up), (-hi - down.support, down)] {
                if g >= half {
                    step = step.max(self.bound.step_with(g - half, l.speed, l.accel));
                }
            }
        }
        if step >= max_step {
            return step;
        }
        step = step.max(self.vertex_step(d, n, max_step));
        if step < max_step
            && let Some(other) = self.link_plane_step(n, item, max_step)
        {
            step = step.max(other);
        }
        step
    }

    /// The step a plane normal to `n` at gap `d` from the piece allows, vertex by vertex: the
    /// piece stays behind the plane while each hull vertex does, and a vertex trailing the
    /// plane by more than `d` may move faster. The cheap whole-piece bound is tried first and
    /// is enough when it already allows `max_step`.
    pub(super) fn vertex_step(&self, d: f64, n: &Vector3<f64>, max_step: f64) -> f64 {
        let half = 0.5 * self.tau;
        let coarse = self.bound.step(d - half, self.support_speed(n), n);
        if coarse >= max_step {
            return coarse;
        }
        let local_n = self.piece.pose.rotation.inverse() * n;
        let w = self.piece.pose.rotation.inverse() * n.cross(&self.bound.omega);
        let c_local = self.piece.pose.inverse_transform_point(&self.center);
        let base = self.bound.velocity_at(&self.center).dot(n);
        let top = self.piece.local_support(&local_n);
        let accel = self.bound.accel_along(n);
        // Each vertex's quadratic bound is a lower bound on its exact crossing time (planar
        // chains), so exact times are computed, nearest first, only where they could lower
        // the minimum.
        let quad = |p: &Point3<f64>| {
            let gap = d + (top - p.coords.dot(&local_n));
            (self.bound.step_with(gap - half, base + (p - c_local).dot(&w), accel), gap)
        };
        let Some(chain) = &self.bound.planar else {
            return self.piece.points.iter().map(|p| quad(p).0).fold(f64::INFINITY, f64::min).max(coarse);
        };
        // Only vertices whose bound is below `max_step` can need an exact time; of the others
        // only the least bound matters (it caps the answer). Those below are taken nearest
        // first and stop once a bound reaches the minimum found; the minimum does not depend
        // on the order among equal bounds.
        let mut buf = [(0.0, 0.0, 0usize); 32];
        let mut heap: Vec<(f64, f64, usize)> = Vec::new();
        let mut len = 0;
        let mut above = f64::INFINITY;
        for (k, p) in self.piece.points.iter().enumerate() {
            let (q, gap) = quad(p);
            if q >= max_step {
                above = above.min(q);
            } else if len < buf.len() {
                buf[len] = (q, gap, k);
                len += 1;
            } else {
                if heap.is_empty() {
                    heap.extend_from_slice(&buf);
                }
                heap.push((q, gap, k));
            }
        }
        let near: &mut [(f64, f64, usize)] = if heap.is_empty() { &mut buf[..len] } else { &mut heap };
        near.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
        let mut fine = f64::INFINITY;
        for &(q, gap, k) in near.iter() {
            if q >= fine {
                break;
            }
            let exact = chain.first_crossing(
                &(self.piece.pose * self.piece.points[k]),
                n,
                gap - half,
                max_step,
                0.25 * self.tau,
            );
            fine = fine.min(exact.max(q));
        }
        fine = fine.min(above);
        fine.max(coarse)
    }

    /// The other separating plane: the one through the piece's support point along `n`,
    /// carried by the piece. The item cannot touch the piece before one of its vertices reaches
    /// that plane; for a small item (a triangle, a box) beside a long link this is the tighter
    /// bound. Planar chains and items of at most 8 vertices only; `None` otherwise.
    fn link_plane_step(&self, n: &Vector3<f64>, item: &StaticShape, max_step: f64) -> Option<f64> {
        let chain = self.bound.planar.as_ref()?;
        // A few vertices only: each is a root find.
        let pts = item.points.filter(|p| p.len() <= 8)?;
        let local_n = self.piece.pose.rotation.inverse() * n;
        let top = self
            .piece
            .points
            .iter()
            .max_by(|a, b| a.coords.dot(&local_n).total_cmp(&b.coords.dot(&local_n)))?;
        let anchor = self.piece.pose * top;
        let half = 0.5 * self.tau;
        let reach = |v: &Vector| {
            let p = convert::to_point(*v);
            chain.plane_reaches(&anchor, n, &p, n.dot(&(p - anchor)) - half, max_step, 0.25 * self.tau)
        };
        Some(pts.iter().map(reach).fold(f64::INFINITY, f64::min))
    }

    /// A better separating plane for a pair whose closest-point plane allows only `step`: the
    /// closest-point direction where the piece will be at the end of the step. Any plane that
    /// separates the pair now bounds their time of contact, and one taken near the contact
    /// pose turns with the link far less, so its crossing time is much nearer the true one.
    /// The candidate plane is checked against the piece's current vertices and stepped from
    /// the current pose; repeated while it gains. Planar chains and vertex-set items only;
    /// returns the largest step found (at least `step`). `seed`, the pair's simplex now, starts
    /// the first GJK.
    pub(super) fn predict(
        &mut self,
        step: f64,
        n: &Vector3<f64>,
        (item, graph, seed): (&[Vector], &Graph, Seed),
        max_step: f64,
    ) -> f64 {
        let Some(chain) = &self.bound.planar else { return step };
        let mut best = step;
        let mut start =
            if seed.is_empty() { gjk::Start::Toward(convert::vec(n)) } else { gjk::Start::From(seed) };
        let mut future = [Vector::ZERO; 16];
        if self.piece.world.len() > future.len() {
            return step;
        }
        let future = &mut future[..self.piece.world.len()];
        for _ in 0..PREDICT_ROUNDS {
            let turns = chain.turns(best);
            for (f, p) in future.iter_mut().zip(self.piece.world) {
                *f = convert::point(&chain.turn_point(&convert::to_point(*p), &turns));
            }
            self.queries += 1;
            let gjk::Outcome::Separated { simplex, axis, b_low, .. } =
                gjk::query(future, Climb::Scan, item, Climb::Own(graph), start, PREDICT_STOP)
            else {
                break;
            };
            start = gjk::Start::From(simplex);
            // The item's side of the plane comes with GJK's final support.
            let m = convert::to_vec(axis);
            let d = b_low - self.support(&m);
            if d <= 0.5 * self.tau {
                break;
            }
            let step = self.vertex_step(d, &m, max_step);
            if step <= best * (1.0 + PREDICT_GAIN) {
                break;
            }
            best = step;
            if best >= max_step {
                break;
            }
        }
        best
    }

    /// The piece's support along `m` (the largest `m·x` over its points).
    pub(super) fn support(&self, m: &Vector3<f64>) -> f64 {
        self.piece.support(m)
    }

    /// The largest speed of any point of the piece along `n`.
    pub(super) fn support_speed(&self, n: &Vector3<f64>) -> f64 {
        let w = self.piece.pose.rotation.inverse() * n.cross(&self.bound.omega);
        let c_local = self.piece.pose.inverse_transform_point(&self.center);
        let best = self.piece.local_support(&w) - c_local.coords.dot(&w);
        self.bound.velocity_at(&self.center).dot(n) + best
    }
}

/// The smallest and largest `n·x` over the item (`None` for a shape without a support map).
fn extent(item: &StaticShape, n: &Vector3<f64>) -> Option<(f64, f64)> {
    match item.points {
        Some(pts) => {
            let m = convert::vec(n);
            Some(pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                let x = p.dot(m);
                (lo.min(x), hi.max(x))
            }))
        }
        None => Some((lowest(item, n)?, -lowest(item, &-n)?)),
    }
}

/// The earliest time the moving sphere can come within `tau` of `other`, and their current
/// gap (a lower bound on the distance).
pub(super) fn earliest(
    moving: &Sphere,
    other: &Sphere,
    bound: &LinkBound,
    translation: bool,
    tau: f64,
) -> (f64, f64) {
    let w = moving.center - other.center;
    let reach = moving.radius + other.radius + tau;
    let gap_now = w.norm() - moving.radius - other.radius;
    if gap_now <= tau {
        return (0.0, gap_now);
    }
    if translation {
        let v = bound.velocity;
        let (vv, wv) = (v.norm_squared(), w.dot(&v));
        let disc = wv * wv - vv * (w.norm_squared() - reach * reach);
        if wv >= 0.0 || disc < 0.0 || vv == 0.0 {
            return (f64::INFINITY, gap_now);
        }
        return ((-wv - disc.sqrt()) / vv, gap_now);
    }
    if bound.speed > 0.0 { ((gap_now - tau) / bound.speed, gap_now) } else { (f64::INFINITY, gap_now) }
}
