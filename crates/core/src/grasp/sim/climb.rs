//! Supports on a convex polytope by hill climbing on its vertex graph.
//!
//! In: a [`ConvexPolyhedron`] (its vertices and edges). Out: [`Graph`], the vertices'
//! neighbours, and [`Graph::climb`]: from a start vertex, move to a neighbour with a larger
//! `d·x` until none has one. On a convex polytope a vertex no neighbour beats maximises `d·x`
//! over the whole polytope (the simplex method's argument), so the climb finds the support in
//! a few steps from a nearby start, where a scan reads every vertex. Rounding can leave a
//! hull vertex a hair inside its neighbours' plane, so callers that certify a bound with the
//! support confirm it with one full scan ([`Graph::confirm`], as GJK does).

use parry3d_f64::math::Vector;
use parry3d_f64::shape::ConvexPolyhedron;

/// The index of the first point of `pts` with the largest `d·p`. The maximum is taken in
/// independent lanes, then its first index found (the same products, so the same answer as
/// one running comparison).
#[inline]
pub(super) fn argmax(pts: &[Vector], d: Vector) -> usize {
    const LANES: usize = 4;
    if pts.len() < 4 * LANES {
        let mut best = 0;
        let mut val = f64::NEG_INFINITY;
        for (i, p) in pts.iter().enumerate() {
            let x = p.dot(d);
            if x > val {
                val = x;
                best = i;
            }
        }
        return best;
    }
    let mut top = [f64::NEG_INFINITY; LANES];
    let chunks = pts.chunks_exact(LANES);
    let tail = chunks.remainder();
    for c in chunks {
        for l in 0..LANES {
            let x = c[l].dot(d);
            top[l] = if x > top[l] { x } else { top[l] };
        }
    }
    let top =
        tail.iter().map(|p| p.dot(d)).chain(top).fold(f64::NEG_INFINITY, |a, b| if b > a { b } else { a });
    pts.iter().position(|p| p.dot(d) == top).unwrap_or(0)
}

/// The support of `pts` along `d` where it beats `at`'s (a full scan), else `at`.
fn confirm_by_scan(pts: &[Vector], d: Vector, at: usize) -> usize {
    let scan = argmax(pts, d);
    if pts[scan].dot(d) > pts[at].dot(d) { scan } else { at }
}

/// How a query finds a point set's supports.
#[derive(Debug, Clone, Copy, Default)]
pub enum Climb<'g> {
    /// By scanning every point.
    #[default]
    Scan,
    /// By climbing the graph built from these very points (not moved since), the last
    /// support confirmed by the graph's own vectorised scan ([`Graph::confirm`]).
    Own(&'g Graph),
    /// By climbing a graph built from the points before a rigid motion (a link piece placed
    /// at its pose), the last support confirmed by scanning the points as given.
    Moved(&'g Graph),
}

impl Climb<'_> {
    /// Whether the graph (if any) was built from `n` points.
    pub(super) fn fits(&self, n: usize) -> bool {
        match self {
            Climb::Scan => true,
            Climb::Own(g) | Climb::Moved(g) => g.len() == n,
        }
    }

    /// Whether supports come from climbing (and need [`Climb::confirm`]).
    pub(super) fn climbs(&self) -> bool {
        !matches!(self, Climb::Scan)
    }

    /// A support along `d`: exact by a scan, or by climbing from `from`.
    #[inline]
    pub(super) fn support(&self, pts: &[Vector], d: Vector, from: usize) -> usize {
        match self {
            Climb::Scan => argmax(pts, d),
            Climb::Own(g) | Climb::Moved(g) => g.climb(pts, d, from),
        }
    }

    /// The exact support along `d` where it beats `at`'s (a full scan), else `at`.
    pub(super) fn confirm(&self, pts: &[Vector], d: Vector, at: usize) -> usize {
        match self {
            Climb::Scan => at,
            Climb::Own(g) => g.confirm(pts, d, at),
            Climb::Moved(_) => confirm_by_scan(pts, d, at),
        }
    }
}

/// The vertex graph of a convex polytope, as compressed neighbour lists.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Graph {
    /// `neighbours[offsets[i]..offsets[i + 1]]` are vertex i's neighbours.
    offsets: Vec<u32>,
    neighbours: Vec<u32>,
    /// The vertices' coordinates apart (x, y, z), for [`Graph::confirm`]'s scan.
    xyz: [Vec<f64>; 3],
}

impl Graph {
    /// The graph of `hull`'s vertices and edges.
    pub fn of(hull: &ConvexPolyhedron) -> Graph {
        let n = hull.points().len();
        let mut degree = vec![0u32; n + 1];
        for e in hull.edges() {
            for &v in &e.vertices {
                degree[v as usize + 1] += 1;
            }
        }
        for i in 0..n {
            degree[i + 1] += degree[i];
        }
        let offsets = degree;
        let mut fill = offsets.clone();
        let mut neighbours = vec![0u32; offsets[n] as usize];
        for e in hull.edges() {
            let [a, b] = e.vertices;
            neighbours[fill[a as usize] as usize] = b;
            fill[a as usize] += 1;
            neighbours[fill[b as usize] as usize] = a;
            fill[b as usize] += 1;
        }
        let pts = hull.points();
        let xyz = [0, 1, 2].map(|k| pts.iter().map(|p| p[k]).collect());
        Graph { offsets, neighbours, xyz }
    }

    /// The vertex with the largest `d·x`, the first of those on ties, if that beats `at`'s
    /// `d·x`; else `at`: a full scan's answer. `pts` must be the polytope's own vertices, as
    /// the graph was built from them (not moved): the scan reads the graph's copy, coordinates
    /// apart, and takes the maximum in vectorised lanes. (Points of another count are scanned
    /// as given.)
    pub fn confirm(&self, pts: &[Vector], d: Vector, at: usize) -> usize {
        let start = pts[at].dot(d);
        if self.xyz[0].len() != pts.len() {
            return confirm_by_scan(pts, d, at);
        }
        debug_assert!(pts.iter().enumerate().all(|(i, p)| p.x == self.xyz[0][i] && p.y == self.xyz[1][i]));
        // The same products as `p.dot(d)` (x·dx + y·dy + z·dz, in that order).
        let [xs, ys, zs] = &self.xyz;
        let dot = |i: usize| xs[i] * d.x + ys[i] * d.y + zs[i] * d.z;
        let top = self.max_dot(d);
        if top > start { (0..xs.len()).find(|&i| dot(i) == top).unwrap_or(at) } else { at }
    }

    /// The largest `d·x` over the polytope's own vertices (as the graph was built from them),
    /// in vectorised lanes; −∞ for an empty graph.
    pub fn max_dot(&self, d: Vector) -> f64 {
        let [xs, ys, zs] = &self.xyz;
        const LANES: usize = 4;
        let mut top = [f64::NEG_INFINITY; LANES];
        let (cx, cy, cz) = (xs.chunks_exact(LANES), ys.chunks_exact(LANES), zs.chunks_exact(LANES));
        for ((x, y), z) in cx.clone().zip(cy.clone()).zip(cz.clone()) {
            for l in 0..LANES {
                let v = x[l] * d.x + y[l] * d.y + z[l] * d.z;
                top[l] = if v > top[l] { v } else { top[l] };
            }
        }
        let tail = cx.remainder().iter().zip(cy.remainder()).zip(cz.remainder());
        tail.map(|((x, y), z)| x * d.x + y * d.y + z * d.z).chain(top).fold(f64::NEG_INFINITY, f64::max)
    }

    /// Number of vertices the graph covers.
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Whether it covers no vertex.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The vertex of `pts` (the polytope's vertices, in the graph's order, in any frame that
    /// moved them rigidly) reached by climbing `d·x` from `start`. (A climb's answer may be a
    /// hair short of the maximum: see [`Graph::confirm`].)
    pub fn climb(&self, pts: &[Vector], d: Vector, start: usize) -> usize {
        let mut at = start.min(pts.len().saturating_sub(1));
        let mut best = pts[at].dot(d);
        loop {
            let from = at;
            let (lo, hi) = (self.offsets[from] as usize, self.offsets[from + 1] as usize);
            for &j in &self.neighbours[lo..hi] {
                let x = pts[j as usize].dot(d);
                if x > best {
                    best = x;
                    at = j as usize;
                }
            }
            // Each move strictly raises d·x, so the climb ends.
            if at == from {
                return at;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` points spread on the unit sphere (a golden-angle spiral): all hull vertices.
    fn sphere(n: usize) -> Vec<Vector> {
        (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let phi = i as f64 * 2.399_963;
                let r = (1.0 - z * z).sqrt();
                Vector::new(r * phi.cos(), r * phi.sin(), z)
            })
            .collect()
    }

    #[test]
    fn the_climb_finds_the_scan_maximum_on_a_sphere_hull() {
        // 200 points on a sphere (all hull vertices), 500 directions, every start.
        let pts = sphere(200);
        let hull = ConvexPolyhedron::from_convex_hull(&pts).unwrap();
        let g = Graph::of(&hull);
        assert_eq!(g.len(), hull.points().len());
        let hp = hull.points();
        for k in 0..500 {
            let t = k as f64 * 0.731;
            let d = Vector::new(t.cos() * (1.3 * t).sin(), t.sin(), (0.7 * t).cos());
            let scan = hp.iter().map(|p| p.dot(d)).fold(f64::NEG_INFINITY, f64::max);
            let got = hp[g.climb(hp, d, k % hp.len())].dot(d);
            assert!((got - scan).abs() <= 1e-12, "direction {k}: climb {got}, scan {scan}");
        }
    }

    /// `confirm` answers what a plain scan answers: the first vertex at the maximum when it
    /// beats the start, else the start; ties included (a box's faces along the axes), on
    /// vertex counts past a multiple of its lanes.
    #[test]
    fn confirm_answers_what_a_plain_scan_answers() {
        let sphere = sphere(203);
        let mut boxy: Vec<Vector> = (0..8)
            .map(|k| Vector::new((k & 1) as f64, (k >> 1 & 1) as f64, (k >> 2 & 1) as f64 * 2.0))
            .collect();
        boxy.extend([Vector::new(0.5, 0.5, 2.3), Vector::new(0.5, -0.2, 1.0), Vector::new(1.1, 0.5, 1.0)]);
        for cloud in [sphere, boxy] {
            let hull = ConvexPolyhedron::from_convex_hull(&cloud).unwrap();
            let g = Graph::of(&hull);
            let hp = hull.points();
            assert!(!hp.len().is_multiple_of(4), "{} vertices", hp.len());
            let mut dirs: Vec<Vector> = (0..300)
                .map(|k| {
                    let t = k as f64 * 0.731;
                    Vector::new(t.cos() * (1.3 * t).sin(), t.sin(), (0.7 * t).cos())
                })
                .collect();
            dirs.extend([Vector::X, Vector::Y, Vector::Z, -Vector::X, -Vector::Y, -Vector::Z]);
            for (k, d) in dirs.into_iter().enumerate() {
                let at = (k * 7) % hp.len();
                let scan = argmax(hp, d);
                let want = if hp[scan].dot(d) > hp[at].dot(d) { scan } else { at };
                assert_eq!(g.confirm(hp, d, at), want, "direction {k}");
            }
        }
    }

    /// The lane scan answers what one running comparison answers (the first index at the
    /// maximum), ties included, on counts below, at and past its lanes; `max_dot` is the
    /// maximum itself; a moved set's confirmation finds what a scan finds.
    #[test]
    fn lane_scans_answer_what_one_running_comparison_answers() {
        let running = |pts: &[Vector], d: Vector| {
            let mut best = 0;
            for (i, p) in pts.iter().enumerate() {
                if p.dot(d) > pts[best].dot(d) {
                    best = i;
                }
            }
            best
        };
        // A grid (many ties along the axes) and a sphere, cut to every length up to 40.
        let grid: Vec<Vector> =
            (0..64).map(|k| Vector::new((k % 4) as f64, (k / 4 % 4) as f64, (k / 16) as f64)).collect();
        let ball = sphere(203);
        let hull = ConvexPolyhedron::from_convex_hull(&ball).unwrap();
        let g = Graph::of(&hull);
        let hp = hull.points();
        let turn =
            |p: &Vector| Vector::new(0.6 * p.x - 0.8 * p.y + 0.1, 0.8 * p.x + 0.6 * p.y - 0.2, p.z + 0.3);
        let moved: Vec<Vector> = hp.iter().map(turn).collect();
        for k in 0..200 {
            let t = k as f64 * 0.731;
            let d = if k < 6 {
                [Vector::X, Vector::Y, Vector::Z, -Vector::X, -Vector::Y, -Vector::Z][k]
            } else {
                Vector::new(t.cos() * (1.3 * t).sin(), t.sin(), (0.7 * t).cos())
            };
            for n in [1, 3, 15, 16, 17, 40, 64] {
                assert_eq!(argmax(&grid[..n], d), running(&grid[..n], d), "grid of {n}, direction {k}");
            }
            assert_eq!(argmax(hp, d), running(hp, d), "sphere, direction {k}");
            let scan = hp.iter().map(|p| p.dot(d)).fold(f64::NEG_INFINITY, f64::max);
            assert_eq!(g.max_dot(d), scan, "direction {k}");
            let at = (k * 7) % hp.len();
            let want = running(&moved, d);
            let want = if moved[want].dot(d) > moved[at].dot(d) { want } else { at };
            assert_eq!(Climb::Moved(&g).confirm(&moved, d, at), want, "moved, direction {k}");
            let climbed = Climb::Moved(&g).support(&moved, d, at);
            assert!(
                (moved[climbed].dot(d) - moved[want].dot(d)).abs() <= 1e-12,
                "moved climb, direction {k}"
            );
        }
    }
}
