//! Supports on a convex polytope by hill climbing on its vertex graph.
//!
//! In: a [`ConvexPolyhedron`] (its vertices and edges). Out: [`Graph`], the vertices'
//! neighbours, and [`Graph::climb`]: from a start vertex, move to a neighbour with a larger
//! `d·x` until none has one. On a convex polytope a vertex no neighbour beats maximises `d·x`
//! over the whole polytope (the simplex method's argument), so the climb finds the support in
//! a few steps from a nearby start, where a scan reads every vertex. Rounding can leave a
//! hull vertex a hair inside its neighbours' plane, so callers that certify a bound with the
//! support confirm it with one full scan ([`gjk`](super::gjk) does).

use parry3d_f64::math::Vector;
use parry3d_f64::shape::ConvexPolyhedron;

/// The vertex graph of a convex polytope, as compressed neighbour lists.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Graph {
    /// `neighbours[offsets[i]..offsets[i + 1]]` are vertex i's neighbours.
    offsets: Vec<u32>,
    neighbours: Vec<u32>,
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
        Graph { offsets, neighbours }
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
    /// moved them rigidly) reached by climbing `d·x` from `start`.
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

    #[test]
    fn the_climb_finds_the_scan_maximum_on_a_sphere_hull() {
        // 200 points on a sphere (all hull vertices), 500 directions, every start.
        let pts: Vec<Vector> = (0..200)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / 200.0;
                let phi = i as f64 * 2.399_963;
                let r = (1.0 - z * z).sqrt();
                Vector::new(r * phi.cos(), r * phi.sin(), z)
            })
            .collect();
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
}
