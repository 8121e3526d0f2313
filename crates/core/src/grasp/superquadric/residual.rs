//! The residual of one point at a superquadric and its analytic gradient: what the fit's
//! Levenberg–Marquardt steps on.
//!
//! In: a [`Superquadric`] and points (object frame). Out: each point's [`Terms`] (powers and
//! logarithms, kept for the gradient), its residual `√(a₁a₂a₃)·(F(p)^ε₁ − 1)` with the gradient
//! for the 11 parameters (3 sizes, 2 exponents, translation, a rotation increment applied on
//! the right), the weighted cost of a cloud, and a step applied within the size bounds.

use super::shape::{EPS_RANGE, Superquadric};
use nalgebra::{Isometry3, Point3, SVector, Translation3, UnitQuaternion, Vector3};

/// The 11 parameters (or a gradient over them).
pub(super) type V11 = SVector<f64, 11>;

/// One point's powers and logarithms at a superquadric: the residual needs them, and its
/// gradient reuses them (so a point measured for the cost needs no second pass).
#[derive(Debug, Clone, Copy)]
pub(super) struct Terms {
    /// The point in the superquadric's frame.
    pub(super) p: Vector3<f64>,
    lax: f64,
    lay: f64,
    laz: f64,
    u: f64,
    v: f64,
    s: f64,
    ls: f64,
    a: f64,
    b: f64,
    f: f64,
    lf: f64,
    g: f64,
}

pub(super) fn terms(sq: &Superquadric, q: &Point3<f64>) -> Terms {
    let p = sq.local(q).coords;
    let [a1, a2, a3] = sq.size;
    let (e1, e2) = (sq.eps1, sq.eps2);
    let (ax, ay, az) = ((p.x / a1).abs(), (p.y / a2).abs(), (p.z / a3).abs());
    // Every power through one logarithm, reused by the derivatives.
    let (lax, lay, laz) = (ax.ln(), ay.ln(), az.ln());
    let pw = |l: f64, e: f64| if l == f64::NEG_INFINITY { 0.0 } else { (e * l).exp() };
    let u = pw(lax, 2.0 / e2);
    let v = pw(lay, 2.0 / e2);
    let s = u + v;
    let ls = s.ln();
    let a = pw(ls, e2 / e1);
    let b = pw(laz, 2.0 / e1);
    let f = (a + b).max(1e-300);
    let lf = f.ln();
    let g = (e1 * lf).exp();
    Terms { p, lax, lay, laz, u, v, s, ls, a, b, f, lf, g }
}

/// [`residual_of`] for a point (the gradient test's entry).
#[cfg(test)]
fn residual(sq: &Superquadric, q: &Point3<f64>, jac: Option<&mut V11>) -> f64 {
    residual_of(sq, &terms(sq, q), jac)
}

/// The residual of one point, from its [`Terms`] at `sq`, and, if asked, its gradient with
/// respect to the 11 parameters.
pub(super) fn residual_of(sq: &Superquadric, t: &Terms, jac: Option<&mut V11>) -> f64 {
    let Terms { p, lax, lay, laz, u, v, s, ls, a, b, f, lf, g } = *t;
    let [a1, a2, a3] = sq.size;
    let (e1, e2) = (sq.eps1, sq.eps2);
    let k = (a1 * a2 * a3).sqrt();
    let r = k * (g - 1.0);
    let Some(j) = jac else { return r };
    let dgdf = e1 * g / f;
    let dads = if s > 0.0 { (e2 / e1) * a / s } else { 0.0 };
    let ratio = |w: f64, c: f64| if c != 0.0 { w / c } else { 0.0 };
    let grad = Vector3::new(
        dads * (2.0 / e2) * ratio(u, p.x),
        dads * (2.0 / e2) * ratio(v, p.y),
        (2.0 / e1) * ratio(b, p.z),
    );
    let dfda = [-dads * (2.0 / e2) * u / a1, -dads * (2.0 / e2) * v / a2, -(2.0 / e1) * b / a3];
    let ln = |w: f64, l: f64| if w > 0.0 { w * l } else { 0.0 };
    let (lu, lv) = (ln(u, lax), ln(v, lay));
    let dfde2 = if s > 0.0 { a * ls / e1 + dads * (-2.0 / (e2 * e2)) * (lu + lv) } else { 0.0 };
    let dfde1 = if s > 0.0 { a * ls * (-e2 / (e1 * e1)) } else { 0.0 } + ln(b, laz) * (-2.0 / (e1 * e1));
    for i in 0..3 {
        j[i] = k / (2.0 * sq.size[i]) * (g - 1.0) + k * dgdf * dfda[i];
    }
    j[3] = k * (g * lf + dgdf * dfde1);
    j[4] = k * dgdf * dfde2;
    let dt = -(sq.pose.rotation * grad) * (k * dgdf);
    let dw = grad.cross(&p) * (k * dgdf);
    for i in 0..3 {
        j[5 + i] = dt[i];
        j[8 + i] = dw[i];
    }
    r
}

/// The weighted sum of squared residuals; `keep` receives every point's [`Terms`].
pub(super) fn cost(sq: &Superquadric, pts: &[Point3<f64>], w: &[f64], keep: &mut Vec<Terms>) -> f64 {
    keep.clear();
    keep.extend(pts.iter().map(|p| terms(sq, p)));
    keep.iter().zip(w).map(|(t, w)| w * residual_of(sq, t, None).powi(2)).sum()
}

/// Applies a step; half sizes stay in `[lo, hi[i]]`.
pub(super) fn apply(sq: &Superquadric, d: &V11, lo: f64, hi: [f64; 3]) -> Superquadric {
    let mut size = sq.size;
    for (i, s) in size.iter_mut().enumerate() {
        *s = (*s + d[i]).clamp(lo, hi[i].max(lo));
    }
    let eps = |e: f64, de: f64| (e + de).clamp(EPS_RANGE.0, EPS_RANGE.1);
    let t = sq.pose.translation.vector + Vector3::new(d[5], d[6], d[7]);
    let r = sq.pose.rotation * UnitQuaternion::from_scaled_axis(Vector3::new(d[8], d[9], d[10]));
    Superquadric {
        size,
        eps1: eps(sq.eps1, d[3]),
        eps2: eps(sq.eps2, d[4]),
        pose: Isometry3::from_parts(Translation3::from(t), r),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn analytic_gradient_matches_finite_differences() {
        let sq = Superquadric {
            size: [0.04, 0.06, 0.09],
            eps1: 0.7,
            eps2: 1.3,
            pose: Isometry3::new(Vector3::new(0.01, 0.02, -0.03), Vector3::new(0.2, 0.4, -0.1)),
        };
        for q in [Point3::new(0.05, 0.03, 0.02), Point3::new(-0.02, 0.07, -0.09)] {
            let mut j = V11::zeros();
            residual(&sq, &q, Some(&mut j));
            for i in 0..11 {
                let h = 1e-7;
                let mut d = V11::zeros();
                d[i] = h;
                let plus = residual(&apply(&sq, &d, 1e-3, [1.0; 3]), &q, None);
                d[i] = -h;
                let minus = residual(&apply(&sq, &d, 1e-3, [1.0; 3]), &q, None);
                let fd = (plus - minus) / (2.0 * h);
                assert!((fd - j[i]).abs() <= 1e-5 * (1.0 + fd.abs()), "param {i}: {fd} vs {}", j[i]);
            }
        }
    }
}
