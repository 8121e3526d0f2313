//! Time of contact by conservative advancement.
//!
//! In: a [`Motion`], the links it moves, the static links to check them against, the
//! [`Scene`]. Out: [`Toc`]: the first time at which a moving link comes within the contact
//! threshold τ of the object, an obstacle or a static link (or the end of the motion), what it
//! touches, and the counts.
//!
//! Each iteration evaluates, for every convex piece of every moving link, the certified gap d
//! and separation direction n to the static convex items it could reach before the current
//! step ends. Bounding spheres cull items first; an object cluster is tried on its oriented
//! box, then on its hull, and replaced by its triangles within the switch distance; a pair's
//! last direction is tried before any GJK. The supporting plane between two convex sets
//! bounds their distance however the piece moves, so the item cannot come within τ/2 before
//! some hull vertex crosses the plane: `ρ₀Δ + ½CΔ²` (or `μΔ`) bounds each vertex's advance,
//! and for a planar finger chain the crossing time is exact (`planar`). The step is the
//! smallest such time over all pairs; the loop ends when some gap is under τ.

use super::body::HandBody;
use super::climb::Climb;
use super::cluster::{ClusterPass, PairState};
use super::contacts::CoverHint;
use super::distance::StaticShape;
use super::gjk::Seed;
use super::motion::{LinkBound, Motion};
use super::object::Sphere;
use super::pair::{PieceEval, earliest};
use super::proof::{Proof, ProofCache, TriangleProof};
use super::scene::Scene;
use super::toc::{Toc, Touch, Touched};
use super::{SimOptions, convert};
use crate::grasp::hand::Hand;
use nalgebra::{Isometry3, Vector3};
use parry3d_f64::math::Vector;
use std::cell::OnceCell;

#[derive(Clone, Copy)]
enum StaticItem {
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
    /// Per link: whether the query's loop needs its pose (a moving link or an ancestor).
    needed: Vec<bool>,
    q: Vec<f64>,
    rates: Vec<f64>,
    candidates: Vec<(f64, f64, StaticItem)>,
    /// Last separation direction per (moving piece, item): any direction gives a valid plane
    /// bound, and last iteration's is usually tight, so most pairs need no GJK.
    dirs: Vec<Option<Vector3<f64>>>,
    /// Last GJK simplices per (moving piece, item): the item's (a cluster's box), and a
    /// cluster's hull. The piece and the items keep their vertex order, so a simplex found
    /// one iteration or query ago starts the next GJK near its answer.
    seeds: Vec<[Seed; 2]>,
    /// Per (moving piece, item), what this query's earlier iterations proved: the time up to
    /// which the pair stays beyond τ/2, and up to which it stays beyond τ ([`ProofCache`]).
    proven: Vec<Proof>,
    /// The same per moving piece for the triangles it was measured against, a short list
    /// searched in order.
    tri_proofs: Vec<Vec<TriangleProof>>,
    /// Triangles behind a cluster's plane, with their gaps (reused buffer).
    deferred: Vec<(f64, u32)>,
    /// The moving piece's vertices at its current pose (reused buffer).
    world: Vec<parry3d_f64::math::Vector>,
}

struct Static<'s> {
    geoms: &'s [(usize, Isometry3<f64>, Sphere)],
    /// Each static piece's hull vertices placed at its pose, placed when first measured.
    placed: Vec<OnceCell<Vec<Vector>>>,
}

impl Static<'_> {
    /// The placed vertices of static piece `k` (a piece of `body`).
    fn points(&self, k: usize, body: &HandBody) -> &[Vector] {
        let (g, pose, _) = &self.geoms[k];
        self.placed[k].get_or_init(|| body.geoms[*g].placed(pose).collect())
    }
}

/// Items a moving piece is measured against, in slot order: the object's clusters, the
/// obstacles, every hand piece.
fn item_count(scene: &Scene, body: &HandBody) -> usize {
    scene.object.clusters.len() + scene.obstacles.len() + body.geoms.len()
}

impl<'a> Advancer<'a> {
    /// An advancer for this hand in this scene.
    pub fn new(hand: &'a Hand, body: &'a HandBody, scene: &'a Scene, opts: &'a SimOptions) -> Advancer<'a> {
        let items = item_count(scene, body);
        Advancer {
            hand,
            body,
            scene,
            opts,
            poses: Vec::new(),
            needed: Vec::new(),
            q: Vec::new(),
            rates: Vec::new(),
            candidates: Vec::new(),
            dirs: vec![None; items * body.geoms.len()],
            seeds: vec![[Seed::NONE; 2]; items * body.geoms.len()],
            proven: vec![Proof::NONE; items * body.geoms.len()],
            tri_proofs: vec![Vec::new(); body.geoms.len()],
            deferred: Vec::new(),
            world: Vec::new(),
        }
    }

    /// What the last query that evaluated piece `g` against cluster `c` knew about them.
    pub fn cover_hint(&self, g: usize, c: usize) -> CoverHint {
        let at = g * item_count(self.scene, self.body) + c;
        CoverHint { dir: self.dirs[at], seeds: self.seeds[at] }
    }

    /// First contact of the `moving` links along `motion`, against the object, the obstacles
    /// and the `fixed` links (held at their poses at the motion's start).
    pub fn time_of_contact(&mut self, motion: &Motion, moving: &[usize], fixed: &[usize]) -> Toc {
        let mut toc = Toc::default();
        self.proven.fill(Proof::NONE);
        self.tri_proofs.iter_mut().for_each(Vec::clear);
        motion.poses_at(self.hand, 0.0, &mut self.q, &mut self.poses);
        // The loop below reads the moving links' poses and their chains' only.
        self.needed.clear();
        self.needed.resize(self.hand.links.len(), false);
        for &l in moving {
            let mut at = Some(l);
            while let Some(k) = at.filter(|&k| !self.needed[k]) {
                self.needed[k] = true;
                at = self.hand.links[k].parent_joint.map(|j| self.hand.joints[j].parent);
            }
        }
        let statics: Vec<(usize, Isometry3<f64>, Sphere)> = fixed
            .iter()
            .flat_map(|&l| self.body.link_geoms[l].iter().map(move |&g| (g, l)))
            .map(|(g, l)| (g, self.poses[l], self.body.geoms[g].sphere_at(&self.poses[l])))
            .collect();
        let statics =
            Static { geoms: &statics, placed: (0..statics.len()).map(|_| OnceCell::new()).collect() };
        let translation = motion.is_translation();
        let mut s = 0.0;
        loop {
            toc.iterations += 1;
            if s > 0.0 {
                motion.poses_of(self.hand, s, &self.needed, &mut self.q, &mut self.poses);
            }
            motion.rates_at(s, &mut self.rates);
            let horizon = motion.next_event(s);
            let mut max_step = horizon - s;
            for &l in moving {
                let bound = motion.link_bound(self.hand, self.body, l, s, &self.poses, &self.rates);
                for &g in &self.body.link_geoms[l] {
                    self.piece(g, &bound, &statics, (s, horizon, translation), &mut max_step, &mut toc);
                }
            }
            if !toc.touches.is_empty() {
                toc.time = s;
                return toc;
            }
            if s + max_step >= motion.end || toc.iterations >= self.opts.max_iterations {
                toc.stalled = s + max_step < motion.end;
                toc.time = if toc.stalled { s + max_step } else { motion.end };
                return toc;
            }
            s += max_step;
        }
    }

    /// Evaluates one moving piece against every item it could reach within `max_step`; shrinks
    /// `max_step` and records touches. `(s, horizon, translation)`: the motion parameter now, the
    /// end of its segment, whether the motion is a pure translation.
    fn piece(
        &mut self,
        g: usize,
        bound: &LinkBound,
        statics: &Static,
        (s, horizon, translation): (f64, f64, bool),
        max_step: &mut f64,
        toc: &mut Toc,
    ) {
        let geom = &self.body.geoms[g];
        let pose = self.poses[geom.link];
        let sphere = geom.sphere_at(&pose);
        let tau = self.opts.threshold;
        let earliest = |other: &Sphere| earliest(&sphere, other, bound, translation, tau);
        self.candidates.clear();
        // Items out of reach within the step are never evaluated (the loop below would stop
        // before them), so they are not gathered either.
        let reach = |t: f64, gap_now: f64| t < *max_step || gap_now < tau;
        for (i, ob) in self.scene.obstacles.iter().enumerate() {
            let (t, gap_now) = ob.sphere.map_or((0.0, 0.0), |s| earliest(&s));
            if reach(t, gap_now) {
                self.candidates.push((t, gap_now, StaticItem::Obstacle(i)));
            }
        }
        for (k, (og, _, s)) in statics.geoms.iter().enumerate() {
            if !self.body.ignored(geom.link, self.body.geoms[*og].link) {
                let (t, gap_now) = earliest(s);
                if reach(t, gap_now) {
                    self.candidates.push((t, gap_now, StaticItem::Link(k, *og)));
                }
            }
        }
        for (c, cl) in self.scene.object.clusters.iter().enumerate() {
            let (t, gap_now) = earliest(&cl.sphere);
            if reach(t, gap_now) {
                self.candidates.push((t, gap_now, StaticItem::Cluster(c)));
            }
        }
        self.candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
        let ppose = convert::pose(&pose);
        let mut world = std::mem::take(&mut self.world);
        world.clear();
        world.extend(geom.placed(&pose));
        let piece = geom.piece(&pose, &ppose, &world);
        let mut eval = PieceEval::new(tau, bound, piece, sphere.center);
        let candidates = std::mem::take(&mut self.candidates);
        let mut deferred = std::mem::take(&mut self.deferred);
        let n_items = item_count(self.scene, self.body);
        let (n_clusters, n_obstacles) = (self.scene.object.clusters.len(), self.scene.obstacles.len());
        let dirs = &mut self.dirs[g * n_items..(g + 1) * n_items];
        let seeds = &mut self.seeds[g * n_items..(g + 1) * n_items];
        let proven = &mut self.proven[g * n_items..(g + 1) * n_items];
        let tris = &mut self.tri_proofs[g];
        let proofs = ProofCache { s, horizon, tau, speed: bound.speed };
        for &(t, gap_now, item) in &candidates {
            if t >= *max_step && gap_now >= tau {
                break;
            }
            match item {
                StaticItem::Obstacle(i) => {
                    let at = n_clusters + i;
                    if proofs.covers(&proven[at], *max_step) {
                        continue;
                    }
                    let ob = &self.scene.obstacles[i];
                    let item = StaticShape {
                        pose: &ob.pose,
                        shape: ob.shape.as_ref(),
                        points: None,
                        climb: Climb::Scan,
                    };
                    let clear = eval.pair(&mut dirs[at], &mut seeds[at][0], None, &item, max_step, |d| {
                        toc.touches.push(Touch { link: geom.link, what: Touched::Obstacle(i), distance: d })
                    });
                    proofs.record(&mut proven[at], clear);
                }
                StaticItem::Link(k, og) => {
                    let at = n_clusters + n_obstacles + og;
                    if proofs.covers(&proven[at], *max_step) {
                        continue;
                    }
                    let other = &self.body.geoms[og];
                    let op = convert::pose(&statics.geoms[k].1);
                    let points = Some(statics.points(k, self.body));
                    let climb = other.graph.as_ref().map_or(Climb::Scan, Climb::Moved);
                    let item = StaticShape { pose: &op, shape: &other.shape, points, climb };
                    let clear = eval.pair(&mut dirs[at], &mut seeds[at][0], None, &item, max_step, |d| {
                        toc.touches.push(Touch {
                            link: geom.link,
                            what: Touched::Link(other.link),
                            distance: d,
                        })
                    });
                    proofs.record(&mut proven[at], clear);
                }
                StaticItem::Cluster(c) => {
                    // One object touch per link is all the closing rule needs (contacts are
                    // collected afterwards).
                    if toc.touches.iter().any(|t| t.link == geom.link && matches!(t.what, Touched::Object(_)))
                    {
                        continue;
                    }
                    if proofs.covers(&proven[c], *max_step) {
                        continue;
                    }
                    let pass = ClusterPass {
                        object: &self.scene.object,
                        switch: self.opts.switch_distance.max(2.0 * tau),
                        tau,
                        link: geom.link,
                        sphere,
                        proofs: &proofs,
                        earliest: &earliest,
                    };
                    let state = PairState {
                        dir: &mut dirs[c],
                        seeds: &mut seeds[c],
                        proven: &mut proven[c],
                        tris,
                        deferred: &mut deferred,
                    };
                    pass.cluster(c, &mut eval, state, max_step, &mut toc.touches);
                }
            }
        }
        toc.distance_queries += eval.queries;
        self.candidates = candidates;
        self.deferred = deferred;
        self.world = world;
    }
}
