//! Fitting one superquadric to a point cloud: Levenberg–Marquardt on the Solina–Bajcsy
//! volume-weighted objective, robust to outliers.
//!
//! In: points (object frame, metres) and [`FitOptions`]. Out: a [`Fit`]: the superquadric, the
//! mean and median radial distance of the points to its surface, how well its surface is
//! covered by points, and the work done.
//!
//! The residual of point i is `√(a₁a₂a₃)·(F(pᵢ)^ε₁ − 1)`, with analytic derivatives for the 11
//! parameters (3 sizes, 2 exponents, translation, a rotation increment applied on the right).
//! Robustness: every point carries a Cauchy weight from its radial distance, scaled by the
//! median distance and recomputed between rounds, with a width floor that shrinks each round
//! (far from the answer every point counts; near it the outliers drop out). Initialisations: the principal axes of the
//! points, each one as the local z axis, with round (ε = 1), square (ε = 0.3) and mixed (a cylinder,
//! a rounded box) exponents; a few iterations each, then the `finals` best (by the mean radial
//! distance of the nearest 85 % of the points) run to convergence. No half size may exceed the
//! extent of the (weighted) points along its axis by more than 5 % plus 1 % of their radius (a
//! patch of points must not be explained by a surface that runs far past it).

use super::residual::{V11, apply, cost, residual_of};
use super::shape::Superquadric;
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, SMatrix, Translation3, UnitQuaternion, Vector3};
use rayon::prelude::*;

type M11 = SMatrix<f64, 11, 11>;

/// Fitting settings.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// Points used by the optimiser at most (an even subsample); the error uses all of them.
    pub max_points: usize,
    /// Iterations of the final run at most.
    pub max_iterations: usize,
    /// Iterations given to each initialisation before the best is chosen.
    pub probe_iterations: usize,
    /// Reweighting rounds (0: plain least squares).
    pub robust_rounds: usize,
    /// Points the reported error and coverage are measured on at most (an even subsample).
    pub eval_points: usize,
    /// Starts run to convergence (the best after the probes).
    pub finals: usize,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            max_points: 200,
            max_iterations: 40,
            probe_iterations: 6,
            robust_rounds: 2,
            eval_points: usize::MAX,
            finals: 2,
        }
    }
}

/// A fitted superquadric.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// The superquadric.
    pub sq: Superquadric,
    /// Mean radial distance (m) of all the given points to its surface.
    pub error: f64,
    /// Median radial distance (m).
    pub median: f64,
    /// Coverage (m): the mean distance from evenly spread points of its surface to the nearest
    /// given point. Large when the surface runs where there are no points.
    pub coverage: f64,
    /// Levenberg–Marquardt iterations, all initialisations and rounds together.
    pub iterations: usize,
}

impl Fit {
    /// The two-way error (m): the mean of `error` and `coverage`.
    pub fn two_way(&self) -> f64 {
        (self.error + self.coverage) / 2.0
    }
}

/// Why a fit failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Too few points to fit 11 parameters.
    #[error("{0} points are too few to fit a superquadric (at least 12)")]
    TooFewPoints(usize),
    /// Non-finite coordinates.
    #[error("point {0} is not finite")]
    NotFinite(usize),
    /// All points (nearly) coincide, or the optimiser left the valid range.
    #[error("the points are degenerate (they span no volume)")]
    Degenerate,
}

/// Levenberg–Marquardt from `sq` for `iters` iterations at most; returns the result and the
/// iterations used.
fn lm(
    mut sq: Superquadric,
    pts: &[Point3<f64>],
    w: &[f64],
    iters: usize,
    scale: f64,
) -> (Superquadric, usize) {
    // The terms at `sq` (its Jacobian needs no new powers, its bounds no new local points)
    // and at the step tried.
    let (mut here, mut there) = (Vec::with_capacity(pts.len()), Vec::with_capacity(pts.len()));
    let mut c = cost(&sq, pts, w, &mut here);
    let mut lambda = 1e-3;
    let mut jac = V11::zeros();
    for it in 0..iters {
        // No half size beyond the (weighted) points' own extent along that axis, plus a
        // little: a patch of points must not be explained by a surface that runs far past it.
        let mut hi = [0.0f64; 3];
        for (t, &wi) in here.iter().zip(w) {
            if wi > 0.1 {
                for (h, l) in hi.iter_mut().zip(t.p.iter()) {
                    *h = h.max(l.abs());
                }
            }
        }
        let hi = hi.map(|h| if h > 0.0 { 1.05 * h + 0.01 * scale } else { 1.5 * scale });
        let mut h = M11::zeros();
        let mut g = V11::zeros();
        for (t, &wi) in here.iter().zip(w) {
            if wi <= 0.0 {
                continue;
            }
            let r = residual_of(&sq, t, Some(&mut jac));
            h.syger(wi, &jac, &jac, 1.0);
            g += jac * (wi * r);
        }
        let mut improved = false;
        while lambda < 1e12 {
            let mut a = h;
            for i in 0..11 {
                a[(i, i)] += lambda * h[(i, i)].max(1e-12);
            }
            let Some(ch) = a.cholesky() else {
                lambda *= 10.0;
                continue;
            };
            let cand = apply(&sq, &(-ch.solve(&g)), 1e-3 * scale, hi);
            let cc = cost(&cand, pts, w, &mut there);
            if cc.is_finite() && cc < c {
                let rel = (c - cc) / c.max(1e-300);
                sq = cand;
                std::mem::swap(&mut here, &mut there);
                c = cc;
                lambda = (lambda * 0.3).max(1e-9);
                improved = rel > 1e-4;
                break;
            }
            lambda *= 5.0;
        }
        if !improved {
            return (sq, it + 1);
        }
    }
    (sq, iters)
}

/// The median as [`percentile`] gives it, by selection instead of a full sort.
fn median_of(mut v: Vec<f64>) -> f64 {
    let k = ((v.len() - 1) as f64 * 0.5).round() as usize;
    *v.select_nth_unstable_by(k, f64::total_cmp).1
}

fn percentile(mut v: Vec<f64>, q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q).round() as usize]
}

/// Initial superquadrics from the principal axes.
fn initial(pts: &[Point3<f64>]) -> Result<Vec<Superquadric>, FitError> {
    let n = pts.len() as f64;
    let c = pts.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n;
    let cov = pts.iter().fold(Matrix3::zeros(), |a, p| a + (p.coords - c) * (p.coords - c).transpose()) / n;
    let eig = cov.symmetric_eigen();
    let mut out = Vec::new();
    for k in 0..3 {
        let z = eig.eigenvectors.column(k).into_owned();
        let x = eig.eigenvectors.column((k + 1) % 3).into_owned();
        let y = z.cross(&x);
        let rot = Rotation3::from_basis_unchecked(&[x, y, z]);
        let mut center = c;
        let mut size = [0.0; 3];
        for (i, axis) in [x, y, z].iter().enumerate() {
            let coords: Vec<f64> = pts.iter().map(|p| (p.coords - c).dot(axis)).collect();
            let (lo, hi) = (percentile(coords.clone(), 0.05), percentile(coords, 0.95));
            center += axis * ((lo + hi) / 2.0);
            size[i] = (hi - lo) / 2.0 / 0.9;
        }
        if size.iter().any(|s| !(s.is_finite() && *s > 1e-9)) {
            return Err(FitError::Degenerate);
        }
        let pose =
            Isometry3::from_parts(Translation3::from(center), UnitQuaternion::from_rotation_matrix(&rot));
        for (eps1, eps2) in [(1.0, 1.0), (0.3, 0.3), (0.3, 1.0), (1.0, 0.3)] {
            out.push(Superquadric { size, eps1, eps2, pose });
        }
    }
    Ok(out)
}

/// The mean radial distance of the nearest 85 % of the points (the rest may be outliers).
fn trimmed_distance(sq: &Superquadric, pts: &[Point3<f64>]) -> f64 {
    let mut d: Vec<f64> = pts.iter().map(|p| sq.radial_distance(p)).collect();
    d.sort_by(f64::total_cmp);
    let keep = (d.len() * 85).div_ceil(100).max(1);
    d[..keep].iter().sum::<f64>() / keep as f64
}

/// Cauchy weights from the radial distances, scaled by their median.
/// The Cauchy width is never below `floor`: early rounds, far from the answer, keep every
/// point in play (graduated non-convexity), later ones shut the outliers out.
fn weights(sq: &Superquadric, pts: &[Point3<f64>], scale: f64, floor: f64) -> Vec<f64> {
    let d: Vec<f64> = pts.iter().map(|p| sq.radial_distance(p)).collect();
    let sigma = 1.4826 * median_of(d.clone()) + 1e-4 * scale;
    let c = (2.385 * sigma).max(floor);
    d.iter().map(|d| 1.0 / (1.0 + (d / c).powi(2))).collect()
}

/// The first round's weights from `sq`: the widest Cauchy weights, or all ones without
/// robust rounds.
fn start_weights(sq: &Superquadric, pts: &[Point3<f64>], scale: f64, opts: &FitOptions) -> Vec<f64> {
    if opts.robust_rounds > 0 { weights(sq, pts, scale, 0.03 * scale) } else { vec![1.0; pts.len()] }
}

/// The distance from `q` to the nearest point of `cloud` (sorted by x): a scan outwards from
/// q's x that stops where the x gap alone reaches the best squared distance, so it finds the
/// minimum a full scan finds.
fn nearest_sorted(cloud: &[Point3<f64>], q: &Point3<f64>) -> f64 {
    let start = cloud.partition_point(|p| p.x < q.x);
    let mut best = f64::INFINITY;
    for p in &cloud[start..] {
        if (p.x - q.x).powi(2) >= best {
            break;
        }
        best = best.min((p - q).norm_squared());
    }
    for p in cloud[..start].iter().rev() {
        if (q.x - p.x).powi(2) >= best {
            break;
        }
        best = best.min((p - q).norm_squared());
    }
    best.sqrt()
}

/// Fits one superquadric to the points.
pub fn fit(points: &[Point3<f64>], opts: &FitOptions) -> Result<Fit, FitError> {
    if points.len() < 12 {
        return Err(FitError::TooFewPoints(points.len()));
    }
    if let Some(i) = points.iter().position(|p| !p.coords.iter().all(|v| v.is_finite())) {
        return Err(FitError::NotFinite(i));
    }
    let stride = points.len().div_ceil(opts.max_points.max(12));
    let pts: Vec<Point3<f64>> = points.iter().step_by(stride).copied().collect();
    let centroid = pts.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / pts.len() as f64;
    let scale = pts.iter().map(|p| (p.coords - centroid).norm()).fold(0.0, f64::max);
    // Every initialisation gets a few iterations; the `finals` best (by trimmed mean
    // distance) run to convergence, and the best of those wins.
    // The probes only rank the starts: half the points do.
    let few: Vec<Point3<f64>> = pts.iter().step_by(2).copied().collect();
    let inits = initial(&pts)?;
    let mut probes: Vec<(f64, Superquadric, usize)> = inits
        .into_par_iter()
        .map(|init| {
            let w = start_weights(&init, &few, scale, opts);
            let (sq, it) = lm(init, &few, &w, opts.probe_iterations, scale);
            (trimmed_distance(&sq, &few), sq, it)
        })
        .collect();
    probes.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut iterations: usize = probes.iter().map(|p| p.2).sum();
    probes.truncate(opts.finals.max(1));
    let finals: Vec<(f64, Superquadric, usize)> = probes
        .into_par_iter()
        .map(|(_, mut sq, _)| {
            let mut w = start_weights(&sq, &pts, scale, opts);
            let mut it = 0;
            for round in 0..=opts.robust_rounds {
                let (s, k) = lm(sq, &pts, &w, opts.max_iterations, scale);
                sq = s;
                it += k;
                if round < opts.robust_rounds {
                    let floor = 0.03 * scale * 0.25f64.powi(round as i32 + 1);
                    w = weights(&sq, &pts, scale, if round + 1 == opts.robust_rounds { 0.0 } else { floor });
                }
            }
            (trimmed_distance(&sq, &pts), sq, it)
        })
        .collect();
    iterations += finals.iter().map(|f| f.2).sum::<usize>();
    let sq = finals
        .into_iter()
        .filter(|f| f.1.is_valid())
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|f| f.1)
        .ok_or(FitError::Degenerate)?;
    // The error and the coverage, side by side: each reads the points on its own.
    let (d, coverage) = rayon::join(
        || {
            let stride = points.len().div_ceil(opts.eval_points.max(12));
            points.par_iter().step_by(stride).map(|p| sq.radial_distance(p)).collect::<Vec<f64>>()
        },
        || {
            let stride = points.len().div_ceil(2000.min(opts.eval_points.max(12)));
            let mut cloud: Vec<Point3<f64>> = points.iter().step_by(stride).copied().collect();
            cloud.sort_by(|a, b| a.x.total_cmp(&b.x));
            let samples = super::sample::even_surface(&sq, 100, &[], 0);
            let near: Vec<f64> = samples.par_iter().map(|(s, _)| nearest_sorted(&cloud, s)).collect();
            near.iter().sum::<f64>() / near.len().max(1) as f64
        },
    );
    let error = d.iter().sum::<f64>() / d.len() as f64;
    Ok(Fit { sq, error, median: percentile(d, 0.5), coverage, iterations })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pruned_nearest_point_and_the_selected_median_match_full_scans() {
        let mut rng = crate::grasp::rng::Rng::new(5);
        let mut cloud: Vec<Point3<f64>> =
            (0..500).map(|_| Point3::new(rng.uniform(), rng.uniform(), rng.uniform() * 0.1)).collect();
        let full: Vec<f64> = (0..200)
            .map(|k| {
                let q = Point3::new(rng.uniform() * 1.2 - 0.1, rng.uniform(), f64::from(k) * 1e-3);
                cloud.iter().map(|p| (p - q).norm_squared()).fold(f64::INFINITY, f64::min).sqrt()
            })
            .collect();
        let mut rng = crate::grasp::rng::Rng::new(5);
        for _ in 0..1500 {
            rng.uniform();
        }
        cloud.sort_by(|a, b| a.x.total_cmp(&b.x));
        for (k, want) in full.iter().enumerate() {
            let q = Point3::new(rng.uniform() * 1.2 - 0.1, rng.uniform(), k as f64 * 1e-3);
            assert_eq!(nearest_sorted(&cloud, &q), *want, "sample {k}");
        }
        for n in [1, 2, 7, 200, 201] {
            let v: Vec<f64> = (0..n).map(|i| ((i * 37) % 11) as f64 + 0.5 * i as f64).collect();
            assert_eq!(median_of(v.clone()), percentile(v, 0.5), "{n} values");
        }
    }
}
