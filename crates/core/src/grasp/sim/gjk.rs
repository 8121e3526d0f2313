//! GJK distance between two convex point sets, in f64, without dynamic dispatch.
//!
//! In: the vertices of two convex sets A and B (their convex hulls are the shapes; a link
//! piece, a triangle, a cluster's hull or box), all in one frame. Out: [`Outcome`]: the closest
//! points with the pair's certified gap interval, an overlap claim, or a failure to converge.
//!
//! Every answer it gives is certified however rounding went: the witness points are convex
//! combinations of the shapes' vertices, so their distance is an upper bound, and the last
//! support evaluation along the final direction v gives the lower bound
//! `min over A−B of v·x / |v|`, which holds for any v (`distance` explains the pair). Overlap
//! claims and failures are not certified: callers ask parry again (they are rare, since the
//! advancement stops at the contact threshold before any overlap).
//!
//! The simplex step is Ericson's Voronoi-region closest point (Real-Time Collision Detection,
//! §5.1.5 and §5.1.6); a support point already in the simplex ends the loop (no progress is
//! possible on a polytope). A query starts from a direction guess or warm from the simplex
//! ([`Seed`]) the same pair ended with before: vertex indices, re-evaluated at the points'
//! new positions, so a pair that moved little needs one or two iterations. The seed only
//! starts the search; the answer is certified the same way.

pub use super::climb::Climb;
use parry3d_f64::math::Vector;

/// The result of one query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// Separated: closest points on A and B, and the certified gap `[lower, upper]`.
    Separated {
        /// The point of A.
        a: Vector,
        /// The point of B.
        b: Vector,
        /// Lower bound on the distance.
        lower: f64,
        /// Upper bound on the distance (`|b − a|`).
        upper: f64,
        /// The final simplex, to start the next query of the same pair ([`Start::From`]).
        simplex: Seed,
        /// The final direction from A to B (unit): the lower bound holds along it.
        axis: Vector,
        /// The smallest `axis·x` over B, from the final (scan-confirmed) support.
        b_low: f64,
    },
    /// The origin lies in (or numerically on) the Minkowski difference: the sets probably
    /// overlap.
    Overlap,
    /// No convergence within the iteration cap.
    Failed,
}

/// Iterations before giving up (a polytope pair of n and m vertices needs far fewer).
const MAX_ITERATIONS: usize = 64;
/// The gap interval is closed to this much (m), or to this fraction of the distance.
const ABS_TOLERANCE: f64 = 1e-10;
const REL_TOLERANCE: f64 = 1e-9;

#[derive(Clone, Copy)]
struct Vertex {
    w: Vector,
    ia: u32,
    ib: u32,
}

/// Where a separated query ended: its simplex as (A index, B index) pairs, at most three (a
/// separated pair's nearest point of A − B lies on a triangle of it at most).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Seed {
    pairs: [(u32, u32); 3],
    len: u8,
}

impl Seed {
    /// No simplex.
    pub const NONE: Seed = Seed { pairs: [(0, 0); 3], len: 0 };

    /// Whether it holds no vertex.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Its pairs, when there are some and every index falls inside sets of `na` and `nb`
    /// points.
    fn fitting(&self, na: usize, nb: usize) -> Option<&[(u32, u32)]> {
        let pairs = &self.pairs[..self.len as usize];
        (!pairs.is_empty() && pairs.iter().all(|&(ia, ib)| (ia as usize) < na && (ib as usize) < nb))
            .then_some(pairs)
    }
}

/// How a query starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    /// From the supports along a guess of the direction from A to B (any vector; zero: none).
    Toward(Vector),
    /// From the simplex an earlier query of the same two point sets ended with (their points
    /// may have moved since): near the answer when they moved little, so few iterations
    /// remain. An empty or out-of-range seed starts from scratch.
    From(Seed),
}

/// Distance between hull(`a`) and hull(`b`); `hint` is a guess of the direction from A to B
/// (any non-zero vector; the last query's separation direction makes it converge fastest).
pub fn distance(a: &[Vector], b: &[Vector], hint: Vector) -> Outcome {
    query(a, Climb::Scan, b, Climb::Scan, Start::Toward(hint), Stop::EXACT)
}

/// When a query may end, besides a repeated support point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stop {
    /// Once the certified lower bound exceeds this (m).
    pub above: f64,
    /// Once the gap interval is within this fraction of the distance (or 1e-10 m).
    pub rel: f64,
}

impl Stop {
    /// The closest points, to 1e-9 of the distance.
    pub const EXACT: Stop = Stop { above: f64::INFINITY, rel: REL_TOLERANCE };
    /// A separation test: ends at the first certified separating plane (the upper bound is
    /// then not yet tight).
    pub const SEPARATION: Stop = Stop { above: 0.0, rel: REL_TOLERANCE };
}

/// The query behind [`distance`], ending as `stop` says. `climb_a` and `climb_b` say how each
/// set's supports are found: by scanning, or by climbing its vertex graph from the last one
/// (the points a convex polytope's, in the graph's order, as built or moved rigidly since),
/// the support that ends the loop then confirmed by a full scan ([`Climb::confirm`]), so the
/// answer is certified the same way.
pub fn query(
    a: &[Vector],
    climb_a: Climb,
    b: &[Vector],
    climb_b: Climb,
    start: Start,
    stop: Stop,
) -> Outcome {
    if a.is_empty() || b.is_empty() || !climb_a.fits(a.len()) || !climb_b.fits(b.len()) {
        return Outcome::Failed;
    }
    let support_b = |d: Vector, from: usize| climb_b.support(b, d, from);
    let support_a = |d: Vector, from: usize| climb_a.support(a, d, from);
    let vertex = |ia: usize, ib: usize| Vertex { w: a[ia] - b[ib], ia: ia as u32, ib: ib as u32 };
    let mut simplex = [vertex(0, 0); 4];
    let mut lambda = [1.0, 0.0, 0.0, 0.0];
    let (hint, seed) = match start {
        Start::Toward(h) => (h, Seed::NONE),
        Start::From(s) => (Vector::ZERO, s),
    };
    let (mut n, mut v) = match seed.fitting(a.len(), b.len()) {
        Some(pairs) => {
            for (k, &(ia, ib)) in pairs.iter().enumerate() {
                simplex[k] = vertex(ia as usize, ib as usize);
            }
            match pairs.len() {
                1 => (1, simplex[0].w),
                2 => segment(&mut simplex, &mut lambda),
                _ => triangle(&mut simplex, &mut lambda),
            }
        }
        None => {
            // v is the current point of A − B nearest the origin; start at the support
            // along −hint.
            let d = if hint.length_squared() > 0.0 { hint } else { b[0] - a[0] };
            simplex[0] = vertex(support_a(d, 0), support_b(-d, 0));
            (1, simplex[0].w)
        }
    };
    let mut last_b = simplex[0].ib as usize;
    let mut last_a = simplex[0].ia as usize;
    for _ in 0..MAX_ITERATIONS {
        let vv = v.length_squared();
        if vv <= 1e-30 {
            return Outcome::Overlap;
        }
        let upper = vv.sqrt();
        let mut ia = support_a(-v, last_a);
        let mut ib = support_b(v, last_b);
        let ends = |ia: usize, ib: usize| {
            let w = a[ia] - b[ib];
            let lower = v.dot(w) / upper;
            let repeated = simplex[..n].iter().any(|s| s.ia == ia as u32 && s.ib == ib as u32);
            let done = repeated || lower > stop.above || upper - lower <= ABS_TOLERANCE.max(stop.rel * upper);
            (w, lower, done)
        };
        let (mut w, mut lower, mut done) = ends(ia, ib);
        if done && climb_a.climbs() {
            let confirmed = climb_a.confirm(a, -v, ia);
            if confirmed != ia {
                ia = confirmed;
                (w, lower, done) = ends(ia, ib);
            }
        }
        if done && climb_b.climbs() {
            let confirmed = climb_b.confirm(b, v, ib);
            if confirmed != ib {
                ib = confirmed;
                (w, lower, done) = ends(ia, ib);
            }
        }
        if done {
            let (pa, pb) = witnesses(a, b, &simplex[..n], &lambda[..n]);
            let mut seed = Seed { pairs: [(0, 0); 3], len: n.min(3) as u8 };
            for (p, s) in seed.pairs.iter_mut().zip(&simplex[..n]) {
                *p = (s.ia, s.ib);
            }
            let axis = -v / upper;
            let b_low = b[ib].dot(axis);
            return Outcome::Separated {
                a: pa,
                b: pb,
                lower: lower.min(upper),
                upper,
                simplex: seed,
                axis,
                b_low,
            };
        }
        last_b = ib;
        last_a = ia;
        simplex[n] = Vertex { w, ia: ia as u32, ib: ib as u32 };
        n += 1;
        let Some((m, next)) = reduce(&mut simplex, n, &mut lambda) else {
            return Outcome::Overlap;
        };
        n = m;
        v = next;
    }
    Outcome::Failed
}

fn witnesses(a: &[Vector], b: &[Vector], s: &[Vertex], l: &[f64]) -> (Vector, Vector) {
    let mut pa = Vector::ZERO;
    let mut pb = Vector::ZERO;
    for (v, &t) in s.iter().zip(l) {
        pa += a[v.ia as usize] * t;
        pb += b[v.ib as usize] * t;
    }
    (pa, pb)
}

/// Replaces the simplex by the smallest sub-simplex holding its point nearest the origin;
/// returns its size and that point (`None`: the origin is inside a solid tetrahedron).
fn reduce(s: &mut [Vertex; 4], n: usize, l: &mut [f64; 4]) -> Option<(usize, Vector)> {
    match n {
        2 => Some(segment(s, l)),
        3 => Some(triangle(s, l)),
        _ => tetrahedron(s, l),
    }
}

fn keep(s: &mut [Vertex; 4], l: &mut [f64; 4], which: &[(usize, f64)]) -> usize {
    let old = *s;
    for (k, &(i, t)) in which.iter().enumerate() {
        s[k] = old[i];
        l[k] = t;
    }
    which.len()
}

fn segment(s: &mut [Vertex; 4], l: &mut [f64; 4]) -> (usize, Vector) {
    let (a, b) = (s[0].w, s[1].w);
    let ab = b - a;
    let len = ab.length_squared();
    let t = if len > 0.0 { (-a.dot(ab) / len).clamp(0.0, 1.0) } else { 1.0 };
    if t >= 1.0 {
        (keep(s, l, &[(1, 1.0)]), b)
    } else if t <= 0.0 {
        (keep(s, l, &[(0, 1.0)]), a)
    } else {
        (keep(s, l, &[(0, 1.0 - t), (1, t)]), a + ab * t)
    }
}

/// Closest point of triangle (s[i], s[j], s[k]) to the origin, as barycentric weights over
/// those three indices (Ericson's region tests).
fn triangle_weights(p: [Vector; 3]) -> ([f64; 3], Vector) {
    let [a, b, c] = p;
    let (ab, ac) = (b - a, c - a);
    let (d1, d2) = (ab.dot(-a), ac.dot(-a));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ([1.0, 0.0, 0.0], a);
    }
    let (d3, d4) = (ab.dot(-b), ac.dot(-b));
    if d3 >= 0.0 && d4 <= d3 {
        return ([0.0, 1.0, 0.0], b);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let t = d1 / (d1 - d3);
        return ([1.0 - t, t, 0.0], a + ab * t);
    }
    let (d5, d6) = (ab.dot(-c), ac.dot(-c));
    if d6 >= 0.0 && d5 <= d6 {
        return ([0.0, 0.0, 1.0], c);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let t = d2 / (d2 - d6);
        return ([1.0 - t, 0.0, t], a + ac * t);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let t = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return ([0.0, 1.0 - t, t], b + (c - b) * t);
    }
    let sum = va + vb + vc;
    if sum > 0.0 && sum.is_finite() {
        let (v, w) = (vb / sum, vc / sum);
        return ([1.0 - v - w, v, w], a + ab * v + ac * w);
    }
    // A degenerate (flat) triangle: the best of its edges.
    let edge = |p: Vector, q: Vector| {
        let e = q - p;
        let len = e.length_squared();
        let t = if len > 0.0 { (-p.dot(e) / len).clamp(0.0, 1.0) } else { 0.0 };
        (t, p + e * t)
    };
    let (t0, x0) = edge(a, b);
    let (t1, x1) = edge(a, c);
    let (t2, x2) = edge(b, c);
    let best = [x0, x1, x2].map(|x| x.length_squared());
    if best[0] <= best[1] && best[0] <= best[2] {
        ([1.0 - t0, t0, 0.0], x0)
    } else if best[1] <= best[2] {
        ([1.0 - t1, 0.0, t1], x1)
    } else {
        ([0.0, 1.0 - t2, t2], x2)
    }
}

fn triangle(s: &mut [Vertex; 4], l: &mut [f64; 4]) -> (usize, Vector) {
    let (w, x) = triangle_weights([s[0].w, s[1].w, s[2].w]);
    (keep_face(s, l, [0, 1, 2], w), x)
}

/// Keeps the vertices `face` of the simplex whose weights `w` are positive.
fn keep_face(s: &mut [Vertex; 4], l: &mut [f64; 4], face: [usize; 3], w: [f64; 3]) -> usize {
    let mut which = [(0, 0.0); 3];
    let mut m = 0;
    for k in 0..3 {
        if w[k] > 0.0 {
            which[m] = (face[k], w[k]);
            m += 1;
        }
    }
    keep(s, l, &which[..m])
}

fn tetrahedron(s: &mut [Vertex; 4], l: &mut [f64; 4]) -> Option<(usize, Vector)> {
    let p = [s[0].w, s[1].w, s[2].w, s[3].w];
    // Faces with the vertex opposite each.
    const FACES: [([usize; 3], usize); 4] = [([0, 1, 2], 3), ([0, 2, 3], 1), ([0, 3, 1], 2), ([1, 3, 2], 0)];
    let volume = (p[1] - p[0]).cross(p[2] - p[0]).dot(p[3] - p[0]);
    let scale = (p[1] - p[0]).length() * (p[2] - p[0]).length() * (p[3] - p[0]).length();
    let flat = volume.abs() <= 1e-12 * scale;
    let mut best: Option<(f64, [usize; 3], [f64; 3], Vector)> = None;
    // The face without the newest vertex (index 3) was the last simplex, its nearest point
    // strictly inside it; the origin and the new support point lie on the same side of it
    // (else the loop would have ended), so the nearest point is on one of the other faces.
    // A flat tetrahedron tries all four.
    let faces = if flat { &FACES[..] } else { &FACES[1..] };
    for &(f, opp) in faces {
        let (a, b, c) = (p[f[0]], p[f[1]], p[f[2]]);
        let n = (b - a).cross(c - a);
        // The origin is beyond this face when it and the opposite vertex lie on different
        // sides of the face's plane.
        let outside = flat || (-a).dot(n) * (p[opp] - a).dot(n) < 0.0;
        if !outside {
            continue;
        }
        let (w, x) = triangle_weights([a, b, c]);
        let d = x.length_squared();
        if best.is_none_or(|(bd, ..)| d < bd) {
            best = Some((d, f, w, x));
        }
    }
    let (_, f, w, x) = best?;
    Some((keep_face(s, l, f, w), x))
}
