//! Point sampling: area-weighted points on a mesh (the cloud superquadrics are fitted to) and
//! evenly spaced points on a superquadric's surface (where the planner's approaches start).
//!
//! In: a mesh or a superquadric, a count, a seed. Out: points (and outward normals), the same
//! for the same seed.

use super::shape::Superquadric;
use crate::grasp::rng::Rng;
use crate::semantics::Mesh;
use nalgebra::{Point3, Unit, Vector3};

/// Points uniform by area over a list of triangles: a triangle with probability proportional
/// to its area, then a point uniform in it.
#[derive(Debug, Clone)]
pub struct AreaSampler {
    cumulative: Vec<f64>,
    total: f64,
}

impl AreaSampler {
    /// The sampler of these triangles; `None` when their total area is not positive.
    pub fn new(triangles: impl Iterator<Item = [Point3<f64>; 3]>) -> Option<AreaSampler> {
        let mut cumulative = Vec::new();
        let mut total = 0.0;
        for [a, b, c] in triangles {
            total += (b - a).cross(&(c - a)).norm() / 2.0;
            cumulative.push(total);
        }
        (total.partial_cmp(&0.0) == Some(std::cmp::Ordering::Greater))
            .then_some(AreaSampler { cumulative, total })
    }

    /// One sample: the triangle's index and the weights `(u, v)` of the point
    /// `a + (b − a)·u + (c − a)·v`.
    pub fn sample(&self, rng: &mut Rng) -> (usize, f64, f64) {
        let x = rng.uniform() * self.total;
        let t = self.cumulative.partition_point(|&c| c < x).min(self.cumulative.len() - 1);
        let (mut u, mut v) = (rng.uniform(), rng.uniform());
        if u + v > 1.0 {
            (u, v) = (1.0 - u, 1.0 - v);
        }
        (t, u, v)
    }
}

/// The point of weights `(u, v)` in the triangle `[a, b, c]`.
pub fn at(tri: &[Point3<f64>; 3], u: f64, v: f64) -> Point3<f64> {
    let [a, b, c] = tri;
    a + (b - a) * u + (c - a) * v
}

/// `n` points on the mesh surface, uniform by area.
pub fn mesh_points(mesh: &Mesh, n: usize, seed: u64) -> Vec<Point3<f64>> {
    let Some(sampler) = AreaSampler::new((0..mesh.triangles.len()).map(|t| mesh.triangle_points(t))) else {
        return Vec::new();
    };
    let mut rng = Rng::new(seed);
    (0..n)
        .map(|_| {
            let (t, u, v) = sampler.sample(&mut rng);
            at(&mesh.triangle_points(t), u, v)
        })
        .collect()
}

/// About `n` evenly spaced points on the superquadric's surface, with outward normals,
/// leaving out points inside any of `others` (the other parts of a decomposition). A dense
/// parametric grid is thinned by farthest-point sampling, starting from a point the seed picks.
pub fn even_surface(
    sq: &Superquadric,
    n: usize,
    others: &[&Superquadric],
    seed: u64,
) -> Vec<(Point3<f64>, Unit<Vector3<f64>>)> {
    let rows = ((n as f64 * 5.0).sqrt() as usize).clamp(16, 96);
    let dense: Vec<_> =
        sq.grid(rows).into_iter().filter(|(p, _)| others.iter().all(|o| !o.contains(p))).collect();
    if dense.is_empty() || n == 0 {
        return Vec::new();
    }
    let mut rng = Rng::new(seed);
    let mut picked = vec![rng.below(dense.len())];
    // Coordinates apart (x, y, z each in one array) and the nearest picked distance per point:
    // the loop below reads them n times, and this layout lets the compiler vectorise it.
    let coord = |k: usize| -> Vec<f64> { dense.iter().map(|(p, _)| p[k]).collect() };
    let (xs, ys, zs) = (coord(0), coord(1), coord(2));
    let mut nearest = vec![f64::INFINITY; dense.len()];
    let mut far = picked[0];
    while picked.len() < n.min(dense.len()) {
        let d = fold_nearest([&xs, &ys, &zs], &mut nearest, [xs[far], ys[far], zs[far]]);
        if d <= 0.0 {
            break;
        }
        // The farthest point: the first one at the largest nearest distance.
        far = nearest.iter().position(|&e| e == d).unwrap_or(0);
        picked.push(far);
    }
    picked.into_iter().map(|i| dense[i]).collect()
}

/// Lowers every point's nearest distance to its squared distance from `c`, and returns the
/// largest nearest distance. Four lanes of running maxima (a maximum does not depend on the
/// order it is taken in), so the update and the maximum are one vectorised pass.
fn fold_nearest(xyz: [&[f64]; 3], nearest: &mut [f64], c: [f64; 3]) -> f64 {
    const LANES: usize = 4;
    let mut top = [f64::NEG_INFINITY; LANES];
    let lower = |x: f64, y: f64, z: f64, near: &mut f64| {
        let d = (x - c[0]).powi(2) + (y - c[1]).powi(2) + (z - c[2]).powi(2);
        // `min` without NaN cases (the distances are finite), stored unconditionally.
        *near = if d < *near { d } else { *near };
        *near
    };
    let [xs, ys, zs] = xyz.map(|v| v.chunks_exact(LANES));
    let mut near = nearest.chunks_exact_mut(LANES);
    for (((x, y), z), e) in xs.clone().zip(ys.clone()).zip(zs.clone()).zip(&mut near) {
        for l in 0..LANES {
            let v = lower(x[l], y[l], z[l], &mut e[l]);
            top[l] = if v > top[l] { v } else { top[l] };
        }
    }
    let rest = xs.remainder().iter().zip(ys.remainder()).zip(zs.remainder());
    for (((x, y), z), e) in rest.zip(near.into_remainder()) {
        let v = lower(*x, *y, *z, e);
        top[0] = if v > top[0] { v } else { top[0] };
    }
    top.into_iter().fold(f64::NEG_INFINITY, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Isometry3;

    /// The lane-wise pass picks what a plain farthest-point loop picks, also for a grid whose
    /// size is no multiple of the lane count.
    #[test]
    fn farthest_point_picks_match_a_plain_loop() {
        let s = Superquadric {
            size: [0.03, 0.05, 0.08],
            eps1: 0.4,
            eps2: 1.3,
            pose: Isometry3::new(Vector3::new(0.01, 0.0, -0.02), Vector3::new(0.2, -0.1, 0.4)),
        };
        // 17 rows (rows = √(5·n) for n = 60): 17 × 34 = 578 grid points.
        let dense = s.grid(17);
        let got = even_surface(&s, 60, &[], 7);
        let mut rng = Rng::new(7);
        let mut picked = vec![rng.below(dense.len())];
        let mut near = vec![f64::INFINITY; dense.len()];
        while picked.len() < 60 {
            let last = dense[picked[picked.len() - 1]].0;
            let mut far = 0;
            for (i, (p, _)) in dense.iter().enumerate() {
                near[i] = near[i].min((p - last).norm_squared());
                if near[i] > near[far] {
                    far = i;
                }
            }
            picked.push(far);
        }
        assert_eq!(got.len(), picked.len());
        for (k, (g, &want)) in got.iter().zip(&picked).enumerate() {
            assert_eq!(g.0, dense[want].0, "pick {k}");
        }
        // The pass itself, on lengths past a multiple of the lanes: every nearest distance
        // lowered, the maximum over all of them.
        for len in [1, 5, 7, 12, 13] {
            let xyz: [Vec<f64>; 3] = std::array::from_fn(|_| (0..len).map(|_| rng.uniform()).collect());
            let mut nearest: Vec<f64> = (0..len).map(|_| rng.uniform()).collect();
            let c = [0.5, 0.2, 0.7];
            let want: Vec<f64> = (0..len)
                .map(|i| {
                    let d = (0..3).map(|k| (xyz[k][i] - c[k]).powi(2)).sum::<f64>();
                    nearest[i].min(d)
                })
                .collect();
            let top = fold_nearest([&xyz[0], &xyz[1], &xyz[2]], &mut nearest, c);
            assert_eq!(nearest, want, "{len} points");
            assert_eq!(top, want.iter().copied().fold(f64::NEG_INFINITY, f64::max), "{len} points");
        }
    }

    #[test]
    fn even_points_on_a_sphere_are_evenly_spread() {
        let s = Superquadric { size: [0.05; 3], eps1: 1.0, eps2: 1.0, pose: Isometry3::identity() };
        let pts = even_surface(&s, 100, &[], 1);
        assert_eq!(pts.len(), 100);
        // Nearest-neighbour distances of well-spread points on a sphere vary little; an area
        // per point of 4πr²/100 gives a spacing near r·√(4π/100) ≈ 17.7 mm.
        let nn: Vec<f64> = pts
            .iter()
            .map(|(p, _)| {
                pts.iter().map(|(q, _)| (p - q).norm()).filter(|d| *d > 0.0).fold(f64::INFINITY, f64::min)
            })
            .collect();
        let (lo, hi) = nn.iter().fold((f64::INFINITY, 0.0f64), |(a, b), d| (a.min(*d), b.max(*d)));
        assert!(lo > 0.010 && hi < 0.024, "spacing {lo} .. {hi}");
        // The centroid of even points is near the centre.
        let c = pts.iter().fold(Vector3::zeros(), |a, (p, _)| a + p.coords) / pts.len() as f64;
        assert!(c.norm() < 0.004, "{c}");
    }
}
