//! One moving piece against one cluster of the object: its box and hull first, then its
//! triangles.
//!
//! In: the cluster, the piece's [`PieceEval`], the pair's slots (last direction, what this query
//! proved, the triangles' records), the step so far. Out: the step shrunk to what the cluster
//! allows, touches of triangles within τ. A box or hull whose certified gap is at least the
//! switch distance and allows the whole step clears the cluster; one that limits the step is
//! stepped on (with predicted planes for fingers); otherwise the triangles are measured, those
//! a plane clears skipped and those behind the hull's plane gathered into one bound.

use super::distance::{StaticShape, lowest_of};
use super::gjk::Seed;
use super::object::{Cluster, ObjectShape, Sphere};
use super::pair::{Clearance, PieceEval};
use super::proof::{Proof, ProofCache, TriangleProof};
use super::toc::{Touch, Touched};
use nalgebra::Vector3;

/// What one piece's pass over the clusters shares.
pub(super) struct ClusterPass<'p> {
    pub(super) object: &'p ObjectShape,
    pub(super) switch: f64,
    pub(super) tau: f64,
    /// The moving piece's link.
    pub(super) link: usize,
    /// Its bounding sphere now.
    pub(super) sphere: Sphere,
    pub(super) proofs: &'p ProofCache,
    /// The earliest time the piece can come within τ of a sphere, and their gap now.
    pub(super) earliest: &'p dyn Fn(&Sphere) -> (f64, f64),
}

/// One (piece, cluster) pair's state.
pub(super) struct PairState<'s> {
    /// Its last separation direction.
    pub(super) dir: &'s mut Option<Vector3<f64>>,
    /// Its last GJK simplices, against the box and against the hull.
    pub(super) seeds: &'s mut [Seed; 2],
    /// What this query proved about it ([`ProofCache`]).
    pub(super) proven: &'s mut Proof,
    /// The same for the piece's triangles.
    pub(super) tris: &'s mut Vec<TriangleProof>,
    /// A reused buffer: triangles behind the hull's plane.
    pub(super) deferred: &'s mut Vec<(f64, u32)>,
}

/// What a cluster's covers decided.
enum Cover {
    /// The box or the hull allowed the whole step, or set it: the triangles need no look.
    Cleared,
    /// The triangles decide; the hull's gap (lower, upper, direction) where GJK found one.
    Triangles(Option<(f64, f64, Vector3<f64>)>),
}

impl ClusterPass<'_> {
    /// Evaluates cluster `c` against the piece of `eval`; shrinks `max_step`, pushes touches.
    /// Its covers first (box, then hull); where they do not clear it, its triangles.
    pub(super) fn cluster(
        &self,
        c: usize,
        eval: &mut PieceEval,
        state: PairState,
        max_step: &mut f64,
        touches: &mut Vec<Touch>,
    ) {
        let PairState { dir: slot, seeds, proven, tris, deferred } = state;
        let cl = &self.object.clusters[c];
        if let Cover::Triangles(hull) = self.covers(cl, eval, (slot, seeds, proven), max_step) {
            self.triangles(cl, hull, eval, (tris, deferred), max_step, touches);
        }
    }

    /// The cluster's box and hull: [`Cover::Cleared`] when one of them allows the whole step
    /// (or, for the hull beyond the switch distance, sets it), else the hull's gap, if any.
    fn covers(
        &self,
        cl: &Cluster,
        eval: &mut PieceEval,
        (slot, seeds, proven): (&mut Option<Vector3<f64>>, &mut [Seed; 2], &mut Proof),
        max_step: &mut f64,
    ) -> Cover {
        if let (Some(n), Some(b)) = (*slot, &cl.obb)
            && let Some(clear) = eval.plane_clear(&n, &StaticShape::object(b), self.switch)
            && clear.step >= *max_step
        {
            self.proofs.record(proven, Some(clear));
            return Cover::Cleared;
        }
        // The box only clears the cluster (its bound is loose on curved patches);
        // a cluster that limits the step is measured on its hull.
        if let Some(b) = &cl.obb
            && let Some(g) = eval.cover_distance(&StaticShape::object(b), slot.as_ref(), &mut seeds[0])
            && g.lower >= self.switch
        {
            let step = eval.allow_step(g.lower, &g.normal, *max_step, &StaticShape::object(b));
            if step >= *max_step {
                *slot = Some(g.normal);
                self.proofs.record(proven, Some(Clearance { step, gap: g.lower }));
                return Cover::Cleared;
            }
        }
        // The last direction's plane against the hull itself: one support
        // evaluation instead of a GJK, enough when the hull hardly moved relative
        // to the piece.
        if let (Some(n), Some(h)) = (*slot, &cl.hull)
            && let Some(clear) = eval.plane_clear(&n, &StaticShape::object(h), self.switch)
            && clear.step >= *max_step
        {
            self.proofs.record(proven, Some(clear));
            return Cover::Cleared;
        }
        let hull = match &cl.hull {
            None => None,
            Some(h) => match eval
                .cover_distance(&StaticShape::object(h).with_graph(&cl.graph), slot.as_ref(), &mut seeds[1])
                .map(|g| (g.lower, g.upper, g.normal))
            {
                Some((lo, _, n)) if lo >= self.switch => {
                    *slot = Some(n);
                    let mut step = eval.allow_step(lo, &n, *max_step, &StaticShape::object(h));
                    if step < *max_step {
                        step = eval.predict(step, &n, (h.points(), &cl.graph, seeds[1]), *max_step);
                    }
                    *max_step = max_step.min(step);
                    self.proofs.record(proven, Some(Clearance { step, gap: lo }));
                    return Cover::Cleared;
                }
                g => g,
            },
        };
        Cover::Triangles(hull)
    }

    /// The cluster's triangles: those a plane clears for the step are skipped, those behind the
    /// hull's plane gathered into one bound (the nearest few measured), the rest measured.
    fn triangles(
        &self,
        cl: &Cluster,
        hull: Option<(f64, f64, Vector3<f64>)>,
        eval: &mut PieceEval,
        (tris, deferred): (&mut Vec<TriangleProof>, &mut Vec<(f64, u32)>),
        max_step: &mut f64,
        touches: &mut Vec<Touch>,
    ) {
        let tau = self.tau;
        // Directions whose gap bounds every triangle of the cluster at 3 dot
        // products each: the hull's separation direction, and a planar motion's axis.
        let mut dirs: [(Vector3<f64>, f64, f64); 3] = [(Vector3::zeros(), 0.0, 0.0); 3];
        let mut nd = 0;
        // Where the piece overlaps the hull (near contact on a rough scan), the
        // direction to the cluster's nearest triangle serves instead.
        let n = hull.map(|(_, _, n)| n).or_else(|| {
            let near = cl.triangles.iter().copied().min_by(|a, b| {
                let d = |t: u32| {
                    (self.object.spheres[t as usize].center - self.sphere.center).norm()
                        - self.object.spheres[t as usize].radius
                };
                d(*a).total_cmp(&d(*b))
            })?;
            let mut fresh = Seed::NONE;
            eval.distance(&StaticShape::object(&self.object.triangles[near as usize]), None, &mut fresh)
                .map(|g| g.normal)
        });
        if let Some(n) = n {
            dirs[0] = (n, eval.support(&n), eval.support_speed(&n));
            nd = 1;
        }
        for plane in eval.lateral_planes() {
            dirs[nd] = plane;
            nd += 1;
        }
        // Triangles a plane clears need no GJK: the lateral planes of a planar
        // motion clear them outright; the others behind the main plane are
        // gathered into one plane at their smallest gap, stepped exactly once.
        let lateral = if n.is_some() { 1 } else { 0 };
        let mut behind = f64::INFINITY;
        deferred.clear();
        let before = touches.len();
        'groups: for (range, gs) in &cl.groups {
            let (t, gap_now) = (self.earliest)(gs);
            if t >= *max_step && gap_now >= tau {
                continue;
            }
            for &tri in &cl.triangles[range.clone()] {
                if touches.len() > before {
                    break 'groups;
                }
                let (t, gap_now) = (self.earliest)(&self.object.spheres[tri as usize]);
                if t >= *max_step && gap_now >= tau {
                    continue;
                }
                let shape = &self.object.triangles[tri as usize];
                let gap = |m: &Vector3<f64>, sup: f64| lowest_of(shape.vertices(), m) - sup;
                let cleared = dirs[lateral..nd].iter().any(|(m, sup, rho)| {
                    let g = gap(m, *sup);
                    g >= tau && eval.bound.step(g - 0.5 * tau, *rho, m) >= *max_step
                });
                if cleared {
                    continue;
                }
                if lateral == 1 {
                    let g = gap(&dirs[0].0, dirs[0].1);
                    if g >= tau {
                        behind = behind.min(g);
                        deferred.push((g, tri));
                        continue;
                    }
                }
                self.triangle(tri, n.as_ref(), eval, tris, max_step, touches);
            }
        }
        if behind.is_finite() && eval.vertex_step(behind, &dirs[0].0, *max_step) < *max_step {
            // The nearest few limit: their own separation planes are tighter than
            // the cluster's; the rest stay behind the cluster plane.
            // Only those few are ordered: the near ones (within 6× the nearest gap)
            // to the front, the nearest 32 of them selected, then sorted.
            let by_gap = |a: &(f64, u32), b: &(f64, u32)| a.0.total_cmp(&b.0);
            let mut near = 0;
            for i in 0..deferred.len() {
                if deferred[i].0 <= 6.0 * behind {
                    deferred.swap(i, near);
                    near += 1;
                }
            }
            let own = near.min(32);
            if near > own {
                deferred[..near].select_nth_unstable_by(own, by_gap);
            }
            deferred[..own].sort_unstable_by(by_gap);
            for &(_, tri) in &deferred[..own] {
                self.triangle(tri, n.as_ref(), eval, tris, max_step, touches);
            }
            let rest = deferred[own..].iter().map(|d| d.0).fold(f64::INFINITY, f64::min);
            if rest.is_finite() {
                let step = eval.vertex_step(rest, &dirs[0].0, *max_step);
                *max_step = max_step.min(step);
            }
        }
    }

    /// One triangle's pair, unless this query already cleared it for the step; `guess` starts
    /// its GJK.
    fn triangle(
        &self,
        tri: u32,
        guess: Option<&Vector3<f64>>,
        eval: &mut PieceEval,
        tris: &mut Vec<TriangleProof>,
        max_step: &mut f64,
        touches: &mut Vec<Touch>,
    ) {
        let entry = ProofCache::entry(tris, tri);
        if self.proofs.covers(&entry.proven, *max_step) {
            return;
        }
        let shape = &self.object.triangles[tri as usize];
        let clear =
            eval.pair(&mut None, &mut entry.seed, guess, &StaticShape::object(shape), max_step, |d| {
                touches.push(Touch { link: self.link, what: Touched::Object(tri), distance: d })
            });
        self.proofs.record(&mut entry.proven, clear);
    }
}
