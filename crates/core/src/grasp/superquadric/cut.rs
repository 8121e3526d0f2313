//! Candidate cuts of a point set for the split-and-merge decomposition.
//!
//! In: a node's points and the fewest points a half may keep. Out: per principal axis at most
//! one pair of halves (the points below and above a plane across the axis, each in the input
//! order).
//!
//! Per axis, of 31 evenly spaced positions the one whose two halves have the smallest total
//! principal-axes box volume is the candidate: this separates a handle from a body, where a
//! mid cut would halve both. The halves of every position are runs of the points sorted along
//! the axis, so their covariances come from prefix sums, and a box needs one pass over its run
//! (the extents along its three axes); the 93 positions are scored in parallel.

use nalgebra::{Matrix3, Point3, Vector3};
use rayon::prelude::*;

/// Two halves of a point set.
pub(super) type Pair = (Vec<Point3<f64>>, Vec<Point3<f64>>);

/// Cut positions per axis, plus one.
const CUTS: usize = 32;

/// The eigenvectors of a covariance, largest spread first.
fn axes_of(cov: &Matrix3<f64>) -> [Vector3<f64>; 3] {
    let e = cov.symmetric_eigen();
    let mut idx = [0, 1, 2];
    idx.sort_by(|&a, &b| e.eigenvalues[b].total_cmp(&e.eigenvalues[a]));
    idx.map(|i| e.eigenvectors.column(i).into_owned())
}

/// The centroid and the principal axes (largest spread first) of the points.
fn principal_axes(pts: &[Point3<f64>]) -> (Vector3<f64>, [Vector3<f64>; 3]) {
    let n = pts.len().max(1) as f64;
    let c = pts.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n;
    let cov = pts.iter().fold(Matrix3::zeros(), |a, p| a + (p.coords - c) * (p.coords - c).transpose()) / n;
    (c, axes_of(&cov))
}

/// Running sums of a run of points (relative to a reference point, against cancellation).
#[derive(Clone, Copy)]
struct Sums {
    n: f64,
    s1: Vector3<f64>,
    s2: Matrix3<f64>,
}

impl Sums {
    const ZERO: Sums = Sums {
        n: 0.0,
        s1: Vector3::new(0.0, 0.0, 0.0),
        s2: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    fn add(self, d: Vector3<f64>) -> Sums {
        Sums { n: self.n + 1.0, s1: self.s1 + d, s2: self.s2 + d * d.transpose() }
    }

    fn minus(self, o: &Sums) -> Sums {
        Sums { n: self.n - o.n, s1: self.s1 - o.s1, s2: self.s2 - o.s2 }
    }

    /// The run's mean (relative to the reference) and principal axes.
    fn axes(&self) -> (Vector3<f64>, [Vector3<f64>; 3]) {
        let m = self.s1 / self.n;
        (m, axes_of(&(self.s2 / self.n - m * m.transpose())))
    }
}

/// Volume of the box along a run's principal axes: one pass for the three extents.
fn box_volume(run: &[Vector3<f64>], sums: &Sums) -> f64 {
    let (m, [a, b, c]) = sums.axes();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in run {
        let d = p - m;
        for (k, t) in [d.dot(&a), d.dot(&b), d.dot(&c)].into_iter().enumerate() {
            lo[k] = lo[k].min(t);
            hi[k] = hi[k].max(t);
        }
    }
    (0..3).map(|k| (hi[k] - lo[k]).max(1e-9)).product()
}

/// The points along one axis: their coordinates, the points sorted by them (relative to the
/// centroid) and the prefix sums of the sorted points.
struct Axis {
    t: Vec<f64>,
    sorted_t: Vec<f64>,
    sorted: Vec<Vector3<f64>>,
    prefix: Vec<Sums>,
}

impl Axis {
    fn new(pts: &[Point3<f64>], c: &Vector3<f64>, axis: &Vector3<f64>) -> Axis {
        let t: Vec<f64> = pts.iter().map(|p| (p.coords - c).dot(axis)).collect();
        let mut order: Vec<usize> = (0..pts.len()).collect();
        order.sort_by(|&i, &j| t[i].total_cmp(&t[j]));
        let sorted: Vec<Vector3<f64>> = order.iter().map(|&i| pts[i].coords - c).collect();
        let prefix = std::iter::once(Sums::ZERO)
            .chain(sorted.iter().scan(Sums::ZERO, |s, d| {
                *s = s.add(*d);
                Some(*s)
            }))
            .collect();
        Axis { sorted_t: order.iter().map(|&i| t[i]).collect(), t, sorted, prefix }
    }

    /// The position `k` of `CUTS` between the extremes.
    fn cut(&self, k: usize) -> f64 {
        let (lo, hi) = (self.sorted_t[0], self.sorted_t[self.sorted_t.len() - 1]);
        lo + (hi - lo) * (k as f64 / CUTS as f64)
    }

    /// The score of position `k` (the halves' total box volume, ties to the cut nearest the
    /// middle), if each half keeps `min_points`.
    fn score(&self, k: usize, min_points: usize) -> Option<f64> {
        let cut = self.cut(k);
        let below = self.sorted_t.partition_point(|&x| x < cut);
        let n = self.sorted.len();
        if below < min_points || n - below < min_points {
            return None;
        }
        let (low, high) = (self.prefix[below], self.prefix[n].minus(&self.prefix[below]));
        let v = box_volume(&self.sorted[..below], &low) + box_volume(&self.sorted[below..], &high);
        Some(v * (1.0 + 1e-3 * (k as f64 / CUTS as f64 - 0.5).abs()))
    }
}

/// The points below and above `cut` along `t`, each in the input order.
fn halves(pts: &[Point3<f64>], t: &[f64], cut: f64) -> Pair {
    let below = t.iter().filter(|&&x| x < cut).count();
    let (mut a, mut b) = (Vec::with_capacity(below), Vec::with_capacity(pts.len() - below));
    for (p, t) in pts.iter().zip(t) {
        if *t < cut { a.push(*p) } else { b.push(*p) }
    }
    (a, b)
}

/// Candidate cuts: across each principal axis, the best of 31 positions (each half keeps
/// `min_points`), if any.
pub(super) fn cuts(pts: &[Point3<f64>], min_points: usize) -> Vec<Pair> {
    if pts.is_empty() {
        return Vec::new();
    }
    let (c, axes) = principal_axes(pts);
    let along: Vec<Axis> = axes.par_iter().map(|a| Axis::new(pts, &c, a)).collect();
    let scored: Vec<Option<f64>> = (0..3 * (CUTS - 1))
        .into_par_iter()
        .map(|i| along[i / (CUTS - 1)].score(i % (CUTS - 1) + 1, min_points))
        .collect();
    let mut out = Vec::new();
    for (axis, scores) in along.iter().zip(scored.chunks(CUTS - 1)) {
        // The first of the lowest scores.
        let mut best: Option<(f64, usize)> = None;
        for (i, s) in scores.iter().enumerate() {
            if let Some(s) = *s
                && best.is_none_or(|b| s < b.0)
            {
                best = Some((s, i + 1));
            }
        }
        if let Some((_, k)) = best {
            out.push(halves(pts, &axis.t, axis.cut(k)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The box volume from a run's prefix sums is the one from its own two-pass covariance.
    #[test]
    fn prefix_sum_boxes_match_two_pass_boxes() {
        let mut rng = crate::grasp::rng::Rng::new(9);
        let pts: Vec<Point3<f64>> = (0..400)
            .map(|_| {
                Point3::new(0.3 + 0.1 * rng.uniform(), -0.2 + 0.05 * rng.uniform(), 0.02 * rng.uniform())
            })
            .collect();
        let (c, axes) = principal_axes(&pts);
        let axis = Axis::new(&pts, &c, &axes[0]);
        for k in [40, 200, 333] {
            let (low, high) = (&axis.sorted[..k], &axis.sorted[k..]);
            for (run, sums) in [(low, axis.prefix[k]), (high, axis.prefix[400].minus(&axis.prefix[k]))] {
                let points: Vec<Point3<f64>> = run.iter().map(|d| Point3::from(d + c)).collect();
                let (m, ax) = principal_axes(&points);
                let want: f64 = ax
                    .iter()
                    .map(|a| {
                        let t = points.iter().map(|p| (p.coords - m).dot(a));
                        t.clone().fold(f64::NEG_INFINITY, f64::max) - t.fold(f64::INFINITY, f64::min)
                    })
                    .product();
                let got = box_volume(run, &sums);
                assert!((got - want).abs() <= 1e-9 * want, "cut {k}: {got} vs {want}");
            }
        }
    }

    /// A rod with a knob at one end is cut next to the knob, not in the middle.
    #[test]
    fn a_knob_is_cut_off_where_it_meets_the_rod() {
        let mut rng = crate::grasp::rng::Rng::new(2);
        let mut pts = Vec::new();
        for _ in 0..600 {
            pts.push(Point3::new(0.2 * rng.uniform(), 0.01 * rng.uniform(), 0.01 * rng.uniform()));
        }
        for _ in 0..300 {
            let u = Vector3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 0.06;
            pts.push(Point3::new(0.2, -0.025, -0.025) + u);
        }
        let pairs = cuts(&pts, 60);
        let (a, b) = &pairs[0];
        let knob = if a.len() < b.len() { a } else { b };
        // Positions lie 8 mm apart: the knob's half holds all of the knob beyond its first
        // 10 mm and nothing of the rod farther than 20 mm from the knob (a mid cut would
        // give it half the rod).
        let deep = pts.iter().filter(|p| p.x >= 0.21).count();
        assert_eq!(knob.iter().filter(|p| p.x >= 0.21).count(), deep);
        assert!(knob.iter().all(|p| p.x > 0.18), "{} points in the knob half", knob.len());
    }
}
