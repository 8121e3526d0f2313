//! Time of contact by conservative advancement.
//!
//! In: a [`Motion`], the links it moves, the static links to check them against, the
//! [`Scene`]. Out: [`Toc`]: the first time at which a moving link comes within the contact
//! threshold τ of the object, an obstacle or a static link (or the end of the motion), what it
//! touches, and the counts.
//!
//! Each iteration evaluates, for every convex piece of every moving link, the distance d and
//! separation direction n to the static convex items it could reach before the current step
//! ends (bounding spheres cull the rest; object clusters are replaced by their triangles once
//! within the switch distance). The supporting plane between two convex sets stays a lower
//! bound on their distance however the piece moves, so the item cannot come within τ/2 before
//! the displacement bound along n (`ρ₀Δ + ½CΔ²`, or `μΔ` in any direction) reaches d − τ/2.
//! The step is the smallest such Δ over all pairs; the loop ends when some d < τ.

use super::body::HandBody;
use super::distance::{Piece, gap};
use super::motion::{LinkBound, Motion};
use super::object::Sphere;
use super::scene::Scene;
use super::{SimOptions, convert};
use crate::grasp::hand::Hand;
use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::math::Pose;
use parry3d_f64::shape::Shape;

/// What a link touched.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Touched {
    /// The object, at this triangle.
    Object(u32),
    /// The obstacle with this index.
    Obstacle(usize),
    /// The link with this index.
    Link(usize),
}

/// A moving link within the threshold of something at the time of contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Touch {
    /// The moving link.
    pub link: usize,
    /// What it touches.
    pub what: Touched,
    /// Their distance (0 when they overlap).
    pub distance: f64,
}

/// Result of one time-of-contact query.
#[derive(Debug, Clone, Default)]
pub struct Toc {
    /// Motion time reached.
    pub time: f64,
    /// What the moving links touch there (empty when the motion ran to its end).
    pub touches: Vec<Touch>,
    /// Rounds of distance evaluations.
    pub iterations: u32,
    /// Distance queries made.
    pub distance_queries: u32,
    /// Whether the iteration cap stopped it.
    pub stalled: bool,
}

#[derive(Clone, Copy)]
enum Item {
    Cluster(usize),
    Obstacle(usize),
    Link(usize, usize),
}

/// Runs conservative-advancement queries; holds reusable buffers.
pub struct Advancer<'a> {
    hand: &'a Hand,
    body: &'a HandBody,
    scene: &'a Scene,
    opts: &'a SimOptions,
    poses: Vec<Isometry3<f64>>,
    q: Vec<f64>,
    rates: Vec<f64>,
    candidates: Vec<(f64, f64, Item)>,
    /// Last separation direction per (moving piece, item): any direction gives a valid plane
    /// bound, and last iteration's is usually tight, so most pairs need no GJK.
    dirs: Vec<Option<Vector3<f64>>>,
}

struct Static<'s> {
    geoms: &'s [(usize, Isometry3<f64>, Sphere)],
}

impl<'a> Advancer<'a> {
    /// An advancer for this hand in this scene.
    pub fn new(hand: &'a Hand, body: &'a HandBody, scene: &'a Scene, opts: &'a SimOptions) -> Advancer<'a> {
        let items = scene.object.clusters.len() + scene.obstacles.len() + body.geoms.len();
        Advancer {
            hand,
            body,
            scene,
            opts,
            poses: Vec::new(),
            q: Vec::new(),
            rates: Vec::new(),
            candidates: Vec::new(),
            dirs: vec![None; items * body.geoms.len()],
        }
    }

    /// First contact of the `moving` links along `motion`, against the object, the obstacles
    /// and the `fixed` links (held at their poses at the motion's start).
    pub fn time_of_contact(&mut self, motion: &Motion, moving: &[usize], fixed: &[usize]) -> Toc {
        let mut toc = Toc::default();
        motion.poses_at(self.hand, 0.0, &mut self.q, &mut self.poses);
        let statics: Vec<(usize, Isometry3<f64>, Sphere)> = fixed
            .iter()
            .flat_map(|&l| self.body.link_geoms[l].iter().map(move |&g| (g, l)))
            .map(|(g, l)| {
                let p = self.poses[l];
                let s = self.body.geoms[g].sphere;
                (g, p, Sphere { center: p * s.center, radius: s.radius })
            })
            .collect();
        let statics = Static { geoms: &statics };
        let translation = motion.is_translation();
        let mut s = 0.0;
        loop {
            toc.iterations += 1;
            motion.poses_at(self.hand, s, &mut self.q, &mut self.poses);
            motion.rates_at(s, &mut self.rates);
            let mut cap = motion.next_event(s) - s;
            for &l in moving {
                let bound = motion.link_bound(self.hand, self.body, l, s, &self.poses, &self.rates);
                for &g in &self.body.link_geoms[l] {
                    self.piece(g, &bound, translation, &statics, &mut cap, &mut toc);
                }
            }
            if !toc.touches.is_empty() {
                toc.time = s;
                return toc;
            }
            if s + cap >= motion.end || toc.iterations >= self.opts.max_iterations {
                toc.stalled = s + cap < motion.end;
                toc.time = if toc.stalled { s + cap } else { motion.end };
                return toc;
            }
            s += cap;
        }
    }

    /// Evaluates one moving piece against every item it could reach within `cap`; shrinks
    /// `cap` and records touches.
    fn piece(&mut self, g: usize, bound: &LinkBound, translation: bool, statics: &Static, cap: &mut f64, toc: &mut Toc) {
        let geom = &self.body.geoms[g];
        let pose = self.poses[geom.link];
        let sphere = Sphere { center: pose * geom.sphere.center, radius: geom.sphere.radius };
        let tau = self.opts.threshold;
        let earliest = |other: &Sphere| earliest(&sphere, other, bound, translation, tau);
        self.candidates.clear();
        for (i, ob) in self.scene.obstacles.iter().enumerate() {
            let (t, lb) = ob.sphere.map_or((0.0, 0.0), |s| earliest(&s));
            self.candidates.push((t, lb, Item::Obstacle(i)));
        }
        for (k, (og, _, s)) in statics.geoms.iter().enumerate() {
            if !self.body.ignored(geom.link, self.body.geoms[*og].link) {
                let (t, lb) = earliest(s);
                self.candidates.push((t, lb, Item::Link(k, *og)));
            }
        }
        for (c, cl) in self.scene.object.clusters.iter().enumerate() {
            let (t, lb) = earliest(&cl.sphere);
            if t < *cap || lb < tau {
                self.candidates.push((t, lb, Item::Cluster(c)));
            }
        }
        self.candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
        let ppose = convert::pose(&pose);
        let mut eval = Eval { tau, bound, geom_pose: &pose, ppose: &ppose, shape: &geom.shape, points: &geom.points, center: sphere.center, queries: 0 };
        let candidates = std::mem::take(&mut self.candidates);
        let n_items = self.scene.object.clusters.len() + self.scene.obstacles.len() + self.body.geoms.len();
        let (n_clusters, n_obstacles) = (self.scene.object.clusters.len(), self.scene.obstacles.len());
        let dirs = &mut self.dirs[g * n_items..(g + 1) * n_items];
        for &(t, lb, item) in &candidates {
            if t >= *cap && lb >= tau {
                break;
            }
            match item {
                Item::Obstacle(i) => {
                    let ob = &self.scene.obstacles[i];
                    eval.pair(&mut dirs[n_clusters + i], &ob.pose, ob.shape.as_ref(), cap, |d| toc.touches.push(Touch { link: geom.link, what: Touched::Obstacle(i), distance: d }));
                }
                Item::Link(k, og) => {
                    let other = &self.body.geoms[og];
                    let op = convert::pose(&statics.geoms[k].1);
                    eval.pair(&mut dirs[n_clusters + n_obstacles + og], &op, &other.shape, cap, |d| toc.touches.push(Touch { link: geom.link, what: Touched::Link(other.link), distance: d }));
                }
                Item::Cluster(c) => {
                    let cl = &self.scene.object.clusters[c];
                    let slot = &mut dirs[c];
                    if let (Some(n), Some(b)) = (*slot, &cl.obb) {
                        if eval.plane_step(&n, &Pose::IDENTITY, b, self.opts.switch_distance).is_some_and(|st| st >= *cap) {
                            continue;
                        }
                    }
                    if let Some(b) = &cl.obb {
                        if let Some((lo, _, n)) = eval.distance(&Pose::IDENTITY, b) {
                            if lo >= self.opts.switch_distance {
                                *slot = Some(n);
                                eval.allow(lo, &n, cap, &Pose::IDENTITY, b);
                                continue;
                            }
                        }
                    }
                    let hull = match &cl.hull {
                        None => None,
                        Some(h) => match eval.distance(&Pose::IDENTITY, h) {
                            Some((lo, _, n)) if lo >= self.opts.switch_distance => {
                                *slot = Some(n);
                                eval.allow(lo, &n, cap, &Pose::IDENTITY, h);
                                continue;
                            }
                            g => g,
                        },
                    };
                    // Directions whose gap bounds every triangle of the cluster at 3 dot
                    // products each: the hull's separation direction, and a planar motion's axis.
                    let mut dirs: [(Vector3<f64>, f64, f64); 3] = [(Vector3::zeros(), 0.0, 0.0); 3];
                    let mut nd = 0;
                    // Where the piece overlaps the hull (near contact on a rough scan), the
                    // direction to the cluster's nearest triangle serves instead.
                    let n = hull.map(|(_, _, n)| n).or_else(|| {
                        let near = cl.triangles.iter().copied().min_by(|a, b| {
                            let d = |t: u32| (self.scene.object.spheres[t as usize].center - sphere.center).norm() - self.scene.object.spheres[t as usize].radius;
                            d(*a).total_cmp(&d(*b))
                        })?;
                        eval.distance(&Pose::IDENTITY, &self.scene.object.triangles[near as usize]).map(|(_, _, n)| n)
                    });
                    if let Some(n) = n {
                        dirs[0] = (n, eval.support(&n), eval.support_speed(&n));
                        nd = 1;
                    }
                    if let Some(a) = eval.bound.plane_axis {
                        for m in [a, -a] {
                            dirs[nd] = (m, eval.support(&m), eval.support_speed(&m));
                            nd += 1;
                        }
                    }
                    for &tri in &cl.triangles {
                        let (t, lb) = earliest(&self.scene.object.spheres[tri as usize]);
                        if t >= *cap && lb >= tau {
                            continue;
                        }
                        let shape = &self.scene.object.triangles[tri as usize];
                        let v = shape.vertices();
                        // The best step any of these planes allows, if they show no touch.
                        let mut best: Option<f64> = None;
                        for (m, sup, rho) in &dirs[..nd] {
                            let far = v.iter().map(|p| convert::to_vec(*p).dot(m)).fold(f64::INFINITY, f64::min);
                            let g = far - sup;
                            if g >= tau {
                                let st = eval.bound.step(g - 0.5 * tau, *rho, m);
                                best = Some(best.map_or(st, |b: f64| b.max(st)));
                            }
                        }
                        if let Some(st) = best {
                            *cap = cap.min(st);
                            continue;
                        }
                        eval.pair(&mut None, &Pose::IDENTITY, shape, cap, |d| toc.touches.push(Touch { link: geom.link, what: Touched::Object(tri), distance: d }));
                    }
                }
            }
        }
        toc.distance_queries += eval.queries;
        self.candidates = candidates;
    }
}

/// One moving piece's distance evaluations.
struct Eval<'e> {
    tau: f64,
    bound: &'e LinkBound,
    geom_pose: &'e Isometry3<f64>,
    ppose: &'e Pose,
    shape: &'e dyn Shape,
    points: &'e [Point3<f64>],
    center: Point3<f64>,
    queries: u32,
}

impl Eval<'_> {
    /// The certified gap `(lower, upper, n)` to an item; `None` when they overlap.
    fn distance(&mut self, pose: &Pose, item: &dyn Shape) -> Option<(f64, f64, Vector3<f64>)> {
        let piece = Piece { shape: self.shape, points: self.points, pose: self.geom_pose, ppose: self.ppose };
        let (g, n) = gap(&piece, pose, item, 0.5 * self.tau);
        self.queries += n;
        g.map(|g| (g.lower, g.upper, g.normal))
    }

    /// Evaluates one pair: a touch when within τ, otherwise the step it allows. `slot` holds
    /// the pair's last separation direction: when its plane already allows the whole `cap`,
    /// GJK is skipped.
    fn pair(&mut self, slot: &mut Option<Vector3<f64>>, pose: &Pose, item: &dyn Shape, cap: &mut f64, touch: impl FnOnce(f64)) {
        if let Some(n) = *slot {
            if self.plane_step(&n, pose, item, self.tau).is_some_and(|st| st >= *cap) {
                return;
            }
        }
        match self.distance(pose, item) {
            None => touch(0.0),
            Some((_, d, n)) if d < self.tau => {
                *slot = Some(n);
                touch(d)
            }
            Some((lo, d, _)) if lo <= 0.5 * self.tau => touch(d),
            Some((lo, _, n)) => {
                *slot = Some(n);
                self.allow(lo, &n, cap, pose, item)
            }
        }
    }

    /// The step the plane normal to `n` allows when the item's gap along it is at least
    /// `least` (else `None`).
    fn plane_step(&self, n: &Vector3<f64>, pose: &Pose, item: &dyn Shape, least: f64) -> Option<f64> {
        let sm = item.as_support_map()?;
        let g = convert::to_point(sm.support_point(pose, convert::vec(&-n))).coords.dot(n) - self.support(n);
        (g >= least).then(|| self.bound.step(g - 0.5 * self.tau, self.support_speed(n), n))
    }

    /// Shrinks `cap` to the step a gap `d` along `n` allows. For a planar motion the item's
    /// gap along the plane's axis is tried too: no point moves along it, so a positive gap
    /// there keeps the item out of reach for the whole motion.
    fn allow(&self, d: f64, n: &Vector3<f64>, cap: &mut f64, pose: &Pose, item: &dyn Shape) {
        let mut st = self.bound.step(d - 0.5 * self.tau, self.support_speed(n), n);
        if let (Some(a), Some(sm)) = (self.bound.plane_axis, item.as_support_map()) {
            for m in [a, -a] {
                let far = convert::to_point(sm.support_point(pose, convert::vec(&-m))).coords.dot(&m);
                let g = far - self.support(&m);
                if g > 0.5 * self.tau {
                    st = st.max(self.bound.step(g - 0.5 * self.tau, self.support_speed(&m), &m));
                }
            }
        }
        *cap = cap.min(st);
    }

    /// The piece's support along `m` (the largest `m·x` over its points).
    fn support(&self, m: &Vector3<f64>) -> f64 {
        let local = self.geom_pose.rotation.inverse() * m;
        self.points.iter().map(|p| p.coords.dot(&local)).fold(f64::NEG_INFINITY, f64::max)
            + self.geom_pose.translation.vector.dot(m)
    }

    /// The largest speed of any point of the piece along `n`.
    fn support_speed(&self, n: &Vector3<f64>) -> f64 {
        let w = self.geom_pose.rotation.inverse() * n.cross(&self.bound.omega);
        let c_local = self.geom_pose.inverse_transform_point(&self.center);
        let best = self.points.iter().map(|p| (p - c_local).dot(&w)).fold(f64::NEG_INFINITY, f64::max);
        self.bound.velocity_at(&self.center).dot(n) + best
    }
}

/// The earliest time the moving sphere can come within `tau` of `other`, and their current
/// gap (a lower bound on the distance).
fn earliest(moving: &Sphere, other: &Sphere, bound: &LinkBound, translation: bool, tau: f64) -> (f64, f64) {
    let w = moving.center - other.center;
    let reach = moving.radius + other.radius + tau;
    let lb = w.norm() - moving.radius - other.radius;
    if lb <= tau {
        return (0.0, lb);
    }
    if translation {
        let v = bound.velocity;
        let (vv, wv) = (v.norm_squared(), w.dot(&v));
        let disc = wv * wv - vv * (w.norm_squared() - reach * reach);
        if wv >= 0.0 || disc < 0.0 || vv == 0.0 {
            return (f64::INFINITY, lb);
        }
        return ((-wv - disc.sqrt()) / vv, lb);
    }
    if bound.speed > 0.0 { ((lb - tau) / bound.speed, lb) } else { (f64::INFINITY, lb) }
}
