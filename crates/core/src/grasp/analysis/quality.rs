//! Ferrari–Canny epsilon (Q1): the radius of the largest origin-centred ball inside the convex
//! hull of the primitive wrenches.
//!
//! In: wrench points. Out: [`Quality`] (epsilon, the weakest direction) and the hull's volume.
//! [`epsilon`] builds no full hull — it grows an inner polytope only towards the origin (the
//! expanding-polytope idea: take the inner facet nearest the origin, ask the support point in
//! its normal direction, stop when none lies beyond, else add it). A facet with no point beyond
//! it supports the whole hull, so its distance is exact. Degenerate cases on purpose: fewer
//! than 6 affinely independent wrenches, or the origin on or outside the hull, give 0; values
//! at or below [`EPSILON_ZERO`] are 0.

use super::hull6::{HullFailure, PartialHull};
use nalgebra::Vector6;

// The tests check `epsilon` against qhull (tests/common/qhull_ref.rs), a dev-dependency.

/// Epsilons at or below this are reported as 0 (wrenches are normalised: unit normal forces
/// and torques over ρ, so this is absolute). It sits below the comparison tolerance of
/// `docs/conventions.md` (`|Δ| ≤ 1e-9 + 1e-7·ε`).
pub const EPSILON_ZERO: f64 = 1e-10;

/// The result of a quality evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct Quality {
    /// Q1.
    pub epsilon: f64,
    /// Unit normal of the hull facet nearest the origin (the weakest wrench direction), when
    /// epsilon > 0.
    pub weakest: Option<Vector6<f64>>,
    /// Normals of the inner polytope's facets, for the exact-cone upper bound.
    pub facet_normals: Vec<Vector6<f64>>,
    /// Points added to the inner polytope beyond the initial simplex.
    pub iterations: usize,
    /// Facets built (live and replaced).
    pub facets_built: usize,
}

impl Quality {
    fn zero() -> Quality {
        Quality { epsilon: 0.0, weakest: None, facet_normals: Vec::new(), iterations: 0, facets_built: 0 }
    }
}

fn scale_of(w: &[Vector6<f64>]) -> f64 {
    w.iter().map(|x| x.norm()).fold(0.0, f64::max).max(1e-300)
}

/// Affine rank of the points (up to 6).
fn affine_rank(w: &[Vector6<f64>], tol: f64) -> usize {
    let mut basis: Vec<Vector6<f64>> = Vec::new();
    for p in w {
        let mut r = p - w[0];
        for b in &basis {
            r -= b * b.dot(&r);
        }
        if r.norm() > tol * 1e3 {
            basis.push(r.normalize());
            if basis.len() == 6 {
                break;
            }
        }
    }
    basis.len()
}

/// Why epsilon could not be computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the wrench set is numerically degenerate: epsilon could not be computed reliably")]
pub struct Degenerate;

/// The (merge radius, joggle) pairs tried in turn, relative to the wrench scale, on a set
/// that stays degenerate (see [`joggled`]); the last merges clusters of near-duplicate
/// contacts (thousands within a micrometre of each other).
const JOGGLES: [(f64, f64); 4] = [(1e-10, 1e-10), (1e-9, 1e-9), (1e-8, 1e-8), (1e-6, 1e-8)];

/// Runs `f` on the wrenches; when they are numerically degenerate (many contacts on one face
/// put whole groups of wrenches on common 6-D hyperplanes, near-duplicates make slivers), runs
/// it again on a joggled copy, as qhull's `QJ` does: near-duplicates (within the joggle) merged,
/// then every coordinate moved by at most `joggle × scale`, deterministically. The hull moves
/// by at most √6 times the larger of the two, and so does epsilon (Q1 is 1-Lipschitz in the
/// points): at the first pair 2.5e-10 of the wrench scale, under the comparison tolerance of
/// `docs/conventions.md`; at the last, 2.5e-6.
fn with_joggle<T>(
    w: &[Vector6<f64>],
    f: impl Fn(&[Vector6<f64>]) -> Result<T, Degenerate>,
) -> Result<T, Degenerate> {
    match f(w) {
        Err(Degenerate) => JOGGLES.iter().find_map(|&(m, j)| f(&joggled(w, m, j)).ok()).ok_or(Degenerate),
        ok => ok,
    }
}

/// `w` with points in one grid cell of `merge` × the scale merged (the first kept), then every
/// coordinate moved by at most `jog` × the scale.
fn joggled(w: &[Vector6<f64>], merge: f64, jog: f64) -> Vec<Vector6<f64>> {
    let (cell, step) = (merge * scale_of(w), jog * scale_of(w));
    let mut seen = std::collections::HashSet::new();
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    w.iter()
        .filter(|p| seen.insert(std::array::from_fn::<i64, 6, _>(|i| (p[i] / cell).round() as i64)))
        .map(|p| p.map(|x| x + step * next()))
        .collect()
}

/// Q1 without a full hull (see the module docs). A numerically degenerate facet makes it start
/// again from another initial simplex; after three starts it tries joggled copies
/// (`with_joggle`), and only then gives up with [`Degenerate`].
pub fn epsilon(w: &[Vector6<f64>]) -> Result<Quality, Degenerate> {
    with_joggle(w, epsilon_of)
}

fn epsilon_of(w: &[Vector6<f64>]) -> Result<Quality, Degenerate> {
    let tol = 1e-12 * scale_of(w);
    if w.len() < 7 || affine_rank(w, tol) < 6 {
        return Ok(Quality::zero());
    }
    for start in 0..3 {
        let mut hull = match PartialHull::new(w, tol, start) {
            Ok(h) => h,
            Err(HullFailure::Flat) => return Ok(Quality::zero()),
            Err(HullFailure::Degenerate) => continue,
        };
        if let Some(q) = expand(&mut hull, w, tol) {
            return Ok(q);
        }
    }
    Err(Degenerate)
}

fn expand(hull: &mut PartialHull, w: &[Vector6<f64>], tol: f64) -> Option<Quality> {
    for iterations in 0..=w.len() {
        let f = hull.closest()?;
        let (n, off) = (hull.facet(f).normal, hull.facet(f).offset);
        let (best, h) = w
            .iter()
            .enumerate()
            .map(|(i, p)| (i, n.dot(p)))
            .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a });
        if h - off <= tol {
            // No wrench beyond this facet: it supports the whole hull.
            let normals: Vec<Vector6<f64>> = hull.live().map(|f| f.normal).collect();
            let facets_built = hull.built();
            if off.is_nan() || off <= EPSILON_ZERO {
                return Some(Quality { facet_normals: normals, iterations, facets_built, ..Quality::zero() });
            }
            return Some(Quality {
                epsilon: off,
                weakest: Some(n),
                facet_normals: normals,
                iterations,
                facets_built,
            });
        }
        hull.add(best, Some(f)).ok()?;
    }
    None
}

/// The determinant of the 6×6 matrix with these columns, by Gaussian elimination with
/// partial pivoting on the stack (a hull has about a thousand facets, one determinant each).
fn det6(cols: [Vector6<f64>; 6]) -> f64 {
    let mut m = cols.map(|c| [c[0], c[1], c[2], c[3], c[4], c[5]]);
    let mut det = 1.0;
    for k in 0..6 {
        // Rows and columns swap roles (the determinant of the transpose is the same).
        let p = (k..6).max_by(|&a, &b| m[a][k].abs().total_cmp(&m[b][k].abs())).unwrap_or(k);
        if m[p][k] == 0.0 {
            return 0.0;
        }
        if p != k {
            m.swap(p, k);
            det = -det;
        }
        let pivot = m[k][k];
        det *= pivot;
        let row = m[k];
        for r in m.iter_mut().skip(k + 1) {
            let f = r[k] / pivot;
            for j in k + 1..6 {
                r[j] -= f * row[j];
            }
        }
    }
    det
}

/// Volume of the convex hull of the wrenches: the partial hull grown by every point outside
/// it (so the full hull), its facets coned from an interior point; 0 when the wrenches span
/// fewer than 6 dimensions. Degenerate sets are joggled (`with_joggle`) before it errs.
pub fn hull_volume(w: &[Vector6<f64>]) -> Result<f64, Degenerate> {
    with_joggle(w, hull_volume_of)
}

fn hull_volume_of(w: &[Vector6<f64>]) -> Result<f64, Degenerate> {
    let tol = 1e-12 * scale_of(w);
    if w.len() < 7 || affine_rank(w, tol) < 6 {
        return Ok(0.0);
    }
    for start in 0..3 {
        let Ok(mut hull) = PartialHull::new(w, tol, start) else { continue };
        let mut ok = true;
        for i in 0..w.len() {
            if hull.add(i, None).is_err() {
                ok = false;
                break;
            }
        }
        if !ok {
            continue;
        }
        let c = hull.interior();
        let mut vol = 0.0;
        for f in hull.live() {
            vol += det6(f.verts.map(|i| w[i as usize] - c)).abs();
        }
        return Ok(vol / 720.0);
    }
    Err(Degenerate)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SMatrix;

    #[test]
    fn det6_matches_nalgebras_lu_determinant() {
        let mut x = 0.37_f64;
        let mut next = || {
            x = (x * 3.7 + 0.13).fract();
            x - 0.5
        };
        for k in 0..200 {
            let mut cols = [Vector6::zeros(); 6];
            for c in cols.iter_mut() {
                *c = Vector6::from_fn(|_, _| next());
            }
            if k % 10 == 0 {
                // A singular one: two equal columns.
                cols[5] = cols[1];
            }
            let want = SMatrix::<f64, 6, 6>::from_columns(&cols).determinant();
            let got = det6(cols);
            assert!((got - want).abs() <= 1e-12 * want.abs().max(1e-3), "matrix {k}: {got} vs {want}");
        }
    }
}
