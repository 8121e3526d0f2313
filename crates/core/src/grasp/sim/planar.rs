//! Exact plane-crossing times for planar finger motions.
//!
//! In: a planar chain (revolute joints about parallel, fixed axes, constant rates: a finger
//! closing with its palm still), a point carried by its last link, a plane direction n and the
//! point's gap to the plane. Out: the first time the point can reach the plane.
//!
//! With parallel axes the rotations add: the point is `o₁ + Σ_k R(Θ_k t) d_k`, `d_k` the
//! chain's joint-to-joint segments (the last one to the point) and `Θ_k = ω₁ + … + ω_k`. Its
//! advance along n is exactly `D(t) = Σ_k A_k (cos Θ_k t − 1) + B_k sin Θ_k t` with
//! `A_k = n·d_k⊥`, `B_k = n·(a × d_k)`. The first root of `D(t) = gap` is found by stepping
//! with `D(t + h) ≤ D(t) + D'(t) h + ½ M h²`, `M = Σ_k Θ_k² √(A_k² + B_k²)`, on exact
//! values of D and D', so it never overshoots.

use nalgebra::{Point3, Vector3};

/// Moving joints on one link's path at most (the motion bound's chain has the same room).
pub const CHAIN: usize = 16;

/// Chains up to this long (a finger's) take their root-finding terms in a short array, which
/// needs no zeroing of the unused entries of a [`CHAIN`]-long one.
const SHORT: usize = 5;

/// A planar chain at one instant.
#[derive(Debug, Clone, Copy)]
pub struct Planar {
    /// The common axis (unit).
    pub axis: Vector3<f64>,
    /// Joint origins (object frame), root first.
    pub origins: [Point3<f64>; CHAIN],
    /// Joint rates about `axis` (signed).
    pub rates: [f64; CHAIN],
    /// Joints used.
    pub len: usize,
}

impl Planar {
    /// The first time in `(0, horizon]` at which `p`, carried by the chain's last link, has
    /// advanced `gap` along the unit direction `n` (`horizon` when it does not), found to
    /// within `tol` of advance, from below.
    pub fn first_crossing(&self, p: &Point3<f64>, n: &Vector3<f64>, gap: f64, horizon: f64, tol: f64) -> f64 {
        if self.len <= SHORT {
            self.crossing::<SHORT>(p, n, gap, horizon, tol)
        } else {
            self.crossing::<CHAIN>(p, n, gap, horizon, tol)
        }
    }

    /// [`Planar::first_crossing`] with the terms in an array of `N ≥ len`.
    fn crossing<const N: usize>(
        &self,
        p: &Point3<f64>,
        n: &Vector3<f64>,
        gap: f64,
        horizon: f64,
        tol: f64,
    ) -> f64 {
        let mut terms = [(0.0, 0.0, 0.0); N];
        let mut theta = 0.0;
        for (k, term) in terms.iter_mut().enumerate().take(self.len) {
            theta += self.rates[k];
            let next = if k + 1 < self.len { self.origins[k + 1] } else { *p };
            let d = next - self.origins[k];
            *term = (n.dot(&(d - self.axis * self.axis.dot(&d))), n.dot(&self.axis.cross(&d)), theta);
        }
        first_root(&terms[..self.len], gap, horizon, tol)
    }

    /// `(sin Θ_k t, cos Θ_k t)` for each joint at time `t`: shared by every point the chain
    /// carries ([`Planar::turn_point`]).
    pub fn turns(&self, t: f64) -> [(f64, f64); CHAIN] {
        let mut out = [(0.0, 1.0); CHAIN];
        let mut theta = 0.0;
        for (k, o) in out.iter_mut().enumerate().take(self.len) {
            theta += self.rates[k];
            *o = (theta * t).sin_cos();
        }
        out
    }

    /// Where the point `p`, carried by the chain's last link, is at the time of `turns`:
    /// `p + Σ_k (R(Θ_k t) − I) d_k`.
    pub fn turn_point(&self, p: &Point3<f64>, turns: &[(f64, f64); CHAIN]) -> Point3<f64> {
        let mut out = *p;
        for (k, &(sin, cos)) in turns.iter().enumerate().take(self.len) {
            let next = if k + 1 < self.len { self.origins[k + 1] } else { *p };
            let d = next - self.origins[k];
            let along = self.axis * self.axis.dot(&d);
            out += (d - along) * (cos - 1.0) + self.axis.cross(&d) * sin;
        }
        out
    }

    /// The first time at which the static point `p` has closed `gap` of its distance to the
    /// plane through `anchor` with normal `n` (pointing towards `p`), both carried by the
    /// chain's last link; `horizon` when it does not.
    ///
    /// In the link's frame the point turns the other way: `n(t)·(p − x(t))` is again a sum of
    /// sinusoids, with frequency `−Θ_m` for `p − o₁` and `Θ_k − Θ_m` for each segment.
    pub fn plane_reaches(
        &self,
        anchor: &Point3<f64>,
        n: &Vector3<f64>,
        p: &Point3<f64>,
        gap: f64,
        horizon: f64,
        tol: f64,
    ) -> f64 {
        if self.len < SHORT {
            self.reaches::<SHORT>(anchor, n, p, gap, horizon, tol)
        } else {
            self.reaches::<{ CHAIN + 1 }>(anchor, n, p, gap, horizon, tol)
        }
    }

    /// [`Planar::plane_reaches`] with the terms in an array of `N > len`.
    fn reaches<const N: usize>(
        &self,
        anchor: &Point3<f64>,
        n: &Vector3<f64>,
        p: &Point3<f64>,
        gap: f64,
        horizon: f64,
        tol: f64,
    ) -> f64 {
        let mut terms = [(0.0, 0.0, 0.0); N];
        let total: f64 = self.rates[..self.len].iter().sum();
        let comps =
            |v: Vector3<f64>| (n.dot(&(v - self.axis * self.axis.dot(&v))), n.dot(&self.axis.cross(&v)));
        // n(t)·(p − x(t)) = Σ_j P_j cos ω_j t + Q_j sin ω_j t + const; its decrease from t = 0
        // is Σ_j (−P_j)(cos ω_j t − 1) + (−Q_j) sin ω_j t (segments enter with a minus sign).
        let (p0, q0) = comps(p - self.origins[0]);
        terms[0] = (-p0, -q0, -total);
        let mut theta = 0.0;
        for k in 0..self.len {
            theta += self.rates[k];
            let next = if k + 1 < self.len { self.origins[k + 1] } else { *anchor };
            let (pk, qk) = comps(next - self.origins[k]);
            terms[k + 1] = (pk, qk, theta - total);
        }
        first_root(&terms[..=self.len], gap, horizon, tol)
    }
}

/// `(sin x, cos x)` within a few ulp, inlined: the root finder below evaluates one per chain
/// joint per step, where libm's call costs several times the arithmetic. Reduction by
/// multiples of π/2 in two parts (Cody–Waite), then fdlibm's minimax kernels on [−π/4, π/4].
/// Arguments beyond ±1e5 go to libm (a joint turns a few radians at most). The constants are
/// fdlibm's, digits as published.
#[inline]
#[expect(clippy::excessive_precision, reason = "the published minimax coefficients, as printed")]
fn sin_cos(x: f64) -> (f64, f64) {
    const PIO2_HI: f64 = 1.570_796_326_734_125_614_17;
    const PIO2_LO: f64 = 6.077_100_506_506_192_249_32e-11;
    if x.is_nan() || x.abs() > 1e5 {
        return x.sin_cos();
    }
    let k = (x * std::f64::consts::FRAC_2_PI).round();
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    let z = r * r;
    let s = r + r
        * z
        * (-1.666_666_666_666_663_243_48e-1
            + z * (8.333_333_333_322_489_461_24e-3
                + z * (-1.984_126_982_985_794_931_34e-4
                    + z * (2.755_731_370_707_006_767_89e-6
                        + z * (-2.505_076_025_340_686_341_95e-8 + z * 1.589_690_995_211_550_102_21e-10)))));
    let c = 1.0 - 0.5 * z
        + z * z
            * (4.166_666_666_666_660_190_37e-2
                + z * (-1.388_888_888_887_410_957_49e-3
                    + z * (2.480_158_728_947_672_941_78e-5
                        + z * (-2.755_731_435_139_066_330_35e-7
                            + z * (2.087_572_321_298_174_827_90e-9
                                + z * -1.135_964_755_778_819_482_65e-11)))));
    match (k as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// The first `t` in `(0, horizon]` with `Σ_j A_j (cos ω_j t − 1) + B_j sin ω_j t ≥ gap`, from
/// below to within `tol`: steps with `D(t + h) ≤ D(t) + D'(t) h + ½ M h²`,
/// `M = Σ_j ω_j² √(A_j² + B_j²)`, on exact values of D and D'.
fn first_root(terms: &[(f64, f64, f64)], gap: f64, horizon: f64, tol: f64) -> f64 {
    if gap <= 0.0 {
        return 0.0;
    }
    let bound: f64 = terms.iter().map(|&(a, b, w)| w * w * (a * a + b * b).sqrt()).sum();
    let eval = |t: f64| {
        terms.iter().fold((0.0, 0.0), |(v, s), &(a, b, w)| {
            let (sn, cs) = sin_cos(w * t);
            (v + a * (cs - 1.0) + b * sn, s + w * (b * cs - a * sn))
        })
    };
    let mut t = 0.0;
    for k in 0..32 {
        // At t = 0 every sine is 0 and every cosine 1.
        let (v, slope) = if k == 0 { (0.0, terms.iter().map(|&(_, b, w)| w * b).sum()) } else { eval(t) };
        let left = gap - v;
        if left <= tol.max(1e-12) {
            return t;
        }
        let h = if bound > 0.0 {
            2.0 * left / (slope + (slope * slope + 2.0 * bound * left).sqrt())
        } else if slope > 0.0 {
            left / slope
        } else {
            return horizon;
        };
        t += h;
        if t >= horizon {
            return horizon;
        }
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inlined_sine_and_cosine_match_libm() {
        let mut worst: f64 = 0.0;
        for k in -200_000..=200_000 {
            let x = f64::from(k) * 1.3e-4 + 1e-9 * f64::from(k % 7);
            let (s, c) = sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        assert!(worst < 5e-16, "largest difference {worst:e}");
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
        assert!(sin_cos(f64::NAN).0.is_nan());
    }

    #[test]
    fn one_joint_point_reaches_a_plane_at_the_closed_form_angle() {
        // A point 0.1 from a z axis at the origin, rotating at 2 rad/s, advancing along y: it
        // has moved 0.1 sin(2t) along y, so a gap of 0.05 closes at sin(2t) = 0.5.
        let mut origins = [Point3::origin(); CHAIN];
        origins[0] = Point3::origin();
        let mut rates = [0.0; CHAIN];
        rates[0] = 2.0;
        let chain = Planar { axis: Vector3::z(), origins, rates, len: 1 };
        let t = chain.first_crossing(&Point3::new(0.1, 0.0, 0.0), &Vector3::y(), 0.05, 10.0, 0.0);
        let exact = (0.5f64).asin() / 2.0;
        assert!(t <= exact && exact - t < 1e-4 * exact, "{t} vs {exact}");
        // Out of reach: the point never advances 0.2 along y.
        assert_eq!(chain.first_crossing(&Point3::new(0.1, 0.0, 0.0), &Vector3::y(), 0.2, 10.0, 0.0), 10.0);
    }

    /// Joint 1 at the origin, joint 2 at (0.1, 0, 0), both about z at 1 rad/s.
    fn two_joints() -> Planar {
        let mut origins = [Point3::origin(); CHAIN];
        origins[1] = Point3::new(0.1, 0.0, 0.0);
        let mut rates = [0.0; CHAIN];
        rates[0] = 1.0;
        rates[1] = 1.0;
        Planar { axis: Vector3::z(), origins, rates, len: 2 }
    }

    #[test]
    fn a_carried_point_follows_its_joint_rotations() {
        // A point at (0.15, 0, 0.02) on the two-joint chain is R(t)(0.1, 0) + R(2t)(0.05, 0),
        // its z unchanged.
        let chain = two_joints();
        for t in [0.0, 0.3, 1.2, -0.7] {
            let p = chain.turn_point(&Point3::new(0.15, 0.0, 0.02), &chain.turns(t));
            let want = Point3::new(
                0.1 * t.cos() + 0.05 * (2.0 * t).cos(),
                0.1 * t.sin() + 0.05 * (2.0 * t).sin(),
                0.02,
            );
            assert!((p - want).norm() < 1e-15, "t = {t}: {p} vs {want}");
        }
    }

    #[test]
    fn two_parallel_joints_add_their_angles() {
        // On the two-joint chain the point (0.15, 0, 0) is R(t)(0.1, 0) + R(2t)(0.05, 0). Its
        // y: 0.1 sin t + 0.05 sin 2t.
        let chain = two_joints();
        let y = |t: f64| 0.1 * t.sin() + 0.05 * (2.0 * t).sin();
        let t = chain.first_crossing(&Point3::new(0.15, 0.0, 0.0), &Vector3::y(), 0.08, 10.0, 0.0);
        assert!(y(t) <= 0.08 + 1e-12 && 0.08 - y(t) < 1e-5, "y({t}) = {}", y(t));
        for k in 0..100 {
            assert!(y(t * f64::from(k) / 100.0) <= 0.08 + 1e-12);
        }
    }

    #[test]
    fn a_turning_plane_reaches_a_static_point_at_the_closed_form_angle() {
        // The plane y = 0 turns about z at 1 rad/s: its signed distance to (0.1, 0.05) is
        // 0.05 cos t − 0.1 sin t, zero at tan t = 1/2.
        let mut rates = [0.0; CHAIN];
        rates[0] = 1.0;
        let chain = Planar { axis: Vector3::z(), origins: [Point3::origin(); CHAIN], rates, len: 1 };
        let p = Point3::new(0.1, 0.05, 0.0);
        let t = chain.plane_reaches(&Point3::new(0.1, 0.0, 0.0), &Vector3::y(), &p, 0.05, 10.0, 0.0);
        let exact = 0.5f64.atan();
        assert!(t <= exact && exact - t < 1e-6, "{t} vs {exact}");
        // Two joints: the plane rides on the second link; checked against sampling.
        rates[1] = 0.5;
        let mut origins = [Point3::origin(); CHAIN];
        origins[1] = Point3::new(0.05, 0.0, 0.0);
        let chain = Planar { axis: Vector3::z(), origins, rates, len: 2 };
        let anchor = Point3::new(0.1, 0.0, 0.0);
        let f = |t: f64| {
            let r = |a: f64, v: Vector3<f64>| {
                Vector3::new(v.x * a.cos() - v.y * a.sin(), v.x * a.sin() + v.y * a.cos(), v.z)
            };
            let x = r(t, Vector3::new(0.05, 0.0, 0.0)) + r(1.5 * t, anchor - origins[1]);
            r(1.5 * t, Vector3::y()).dot(&(p.coords - x))
        };
        let t = chain.plane_reaches(&anchor, &Vector3::y(), &p, f(0.0), 10.0, 0.0);
        assert!(f(t).abs() < 1e-7, "f({t}) = {}", f(t));
        for k in 0..100 {
            assert!(f(t * f64::from(k) / 100.0) >= -1e-12);
        }
    }
}
