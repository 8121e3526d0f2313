//! One superquadric: its inside–outside function, radial distance, surface points and normals.
//!
//! In: sizes `a₁, a₂, a₃`, shape exponents `ε₁` (north–south, along local z) and `ε₂`
//! (east–west), and a pose in the object frame. Out: `F(p)` (< 1 inside, 1 on the surface),
//! the radial distance of a point to the surface, parametric surface points with their outward
//! normals, and a sampled surface for drawing and distances.

use nalgebra::{Isometry3, Point3, Unit, Vector3};

/// Smallest and largest shape exponent.
pub const EPS_RANGE: (f64, f64) = (0.1, 1.9);

/// A superquadric `F(x, y, z) = ((x/a₁)^(2/ε₂) + (y/a₂)^(2/ε₂))^(ε₂/ε₁) + (z/a₃)^(2/ε₁) = 1` in
/// its own frame, placed by `pose` in the object frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Superquadric {
    /// Half sizes along local x, y, z (m).
    pub size: [f64; 3],
    /// ε₁: the exponent along local z (0.1 square, 1 round, 1.9 pinched).
    pub eps1: f64,
    /// ε₂: the exponent in the local xy plane.
    pub eps2: f64,
    /// Local frame → object frame.
    pub pose: Isometry3<f64>,
}

/// `sign(c)·|c|^e`.
fn spow(c: f64, e: f64) -> f64 {
    c.signum() * c.abs().powf(e)
}

impl Superquadric {
    /// The point in the superquadric's frame.
    pub fn local(&self, p: &Point3<f64>) -> Point3<f64> {
        self.pose.inverse_transform_point(p)
    }

    /// `F` of a point in the local frame.
    pub fn f_local(&self, p: &Point3<f64>) -> f64 {
        let [a1, a2, a3] = self.size;
        let e2 = 2.0 / self.eps2;
        let s = (p.x / a1).abs().powf(e2) + (p.y / a2).abs().powf(e2);
        s.powf(self.eps2 / self.eps1) + (p.z / a3).abs().powf(2.0 / self.eps1)
    }

    /// `F` of a point in the object frame: below 1 inside, 1 on the surface.
    pub fn inside_outside(&self, p: &Point3<f64>) -> f64 {
        self.f_local(&self.local(p))
    }

    /// Whether the point is strictly inside.
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        self.inside_outside(p) < 1.0
    }

    /// The radial distance: how far the point is from where the ray from the centre through it
    /// crosses the surface, `|p|·|1 − F^(−ε₁/2)|`. It is never less than the Euclidean
    /// distance to the surface (the crossing is a surface point).
    pub fn radial_distance(&self, p: &Point3<f64>) -> f64 {
        let l = self.local(p);
        let r = l.coords.norm();
        if r == 0.0 {
            return self.size.iter().copied().fold(f64::INFINITY, f64::min);
        }
        let f = self.f_local(&l);
        r * (1.0 - f.powf(-self.eps1 / 2.0)).abs()
    }

    /// The surface point at latitude `eta` ∈ [−π/2, π/2] and longitude `omega` ∈ [−π, π], with
    /// its outward unit normal, in the object frame.
    pub fn surface(&self, eta: f64, omega: f64) -> (Point3<f64>, Unit<Vector3<f64>>) {
        let [a1, a2, a3] = self.size;
        let (e1, e2) = (self.eps1, self.eps2);
        let (ce, se) = (eta.cos(), eta.sin());
        let (co, so) = (omega.cos(), omega.sin());
        let p = Point3::new(
            a1 * spow(ce, e1) * spow(co, e2),
            a2 * spow(ce, e1) * spow(so, e2),
            a3 * spow(se, e1),
        );
        let n = Vector3::new(
            spow(ce, 2.0 - e1) * spow(co, 2.0 - e2) / a1,
            spow(ce, 2.0 - e1) * spow(so, 2.0 - e2) / a2,
            spow(se, 2.0 - e1) / a3,
        );
        let n = Unit::try_new(n, 1e-300).unwrap_or(Vector3::z_axis());
        (self.pose * p, self.pose.rotation * n)
    }

    /// A dense grid of surface points and normals: `rows` latitudes × `2·rows` longitudes
    /// (not evenly spaced on the surface; see [`super::sample`] for that). The same points as
    /// [`Superquadric::surface`] at those angles: its powers of each latitude's and each
    /// longitude's sine and cosine are taken once per row and column.
    pub fn grid(&self, rows: usize) -> Vec<(Point3<f64>, Unit<Vector3<f64>>)> {
        let rows = rows.max(2);
        let cols = 2 * rows;
        let [a1, a2, a3] = self.size;
        let (e1, e2) = (self.eps1, self.eps2);
        // Per longitude: cos and sin to the powers ε₂ and 2 − ε₂.
        let lon: Vec<[f64; 4]> = (0..cols)
            .map(|j| {
                let omega = -std::f64::consts::PI + std::f64::consts::TAU * (j as f64 + 0.5) / cols as f64;
                let (co, so) = (omega.cos(), omega.sin());
                [spow(co, e2), spow(so, e2), spow(co, 2.0 - e2), spow(so, 2.0 - e2)]
            })
            .collect();
        let mut out = Vec::with_capacity(rows * cols);
        for i in 0..rows {
            let eta = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * (i as f64 + 0.5) / rows as f64;
            let (ce, se) = (eta.cos(), eta.sin());
            let (pc, ps) = (spow(ce, e1), spow(se, e1));
            let (nc, ns) = (spow(ce, 2.0 - e1), spow(se, 2.0 - e1));
            for [pco, pso, nco, nso] in &lon {
                let p = Point3::new(a1 * pc * pco, a2 * pc * pso, a3 * ps);
                let n = Vector3::new(nc * nco / a1, nc * nso / a2, ns / a3);
                let n = Unit::try_new(n, 1e-300).unwrap_or(Vector3::z_axis());
                out.push((self.pose * p, self.pose.rotation * n));
            }
        }
        out
    }

    /// The largest half size.
    pub fn extent(&self) -> f64 {
        self.size.iter().copied().fold(0.0, f64::max)
    }

    /// Whether every number is finite and in range.
    pub fn is_valid(&self) -> bool {
        self.size.iter().all(|a| a.is_finite() && *a > 0.0)
            && (EPS_RANGE.0 - 1e-12..=EPS_RANGE.1 + 1e-12).contains(&self.eps1)
            && (EPS_RANGE.0 - 1e-12..=EPS_RANGE.1 + 1e-12).contains(&self.eps2)
            && self.pose.to_homogeneous().iter().all(|v| v.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sq(e1: f64, e2: f64) -> Superquadric {
        let pose = Isometry3::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.3, -0.5, 0.2));
        Superquadric { size: [0.05, 0.03, 0.08], eps1: e1, eps2: e2, pose }
    }

    #[test]
    fn surface_points_have_f_one_and_normals_along_the_gradient() {
        for (e1, e2) in [(1.0, 1.0), (0.2, 0.3), (1.5, 0.6), (0.1, 1.9)] {
            let s = sq(e1, e2);
            for (p, n) in s.grid(12) {
                assert!((s.inside_outside(&p) - 1.0).abs() < 1e-9, "F = {}", s.inside_outside(&p));
                assert!(s.radial_distance(&p) < 1e-9);
                let h = 1e-7;
                let inside = s.inside_outside(&(p - n.into_inner() * h));
                let outside = s.inside_outside(&(p + n.into_inner() * h));
                assert!(inside < 1.0 && outside > 1.0, "{e1} {e2}: {inside} {outside}");
            }
        }
    }

    #[test]
    fn radial_distance_of_a_sphere_is_exact() {
        let s = Superquadric { size: [0.1; 3], eps1: 1.0, eps2: 1.0, pose: Isometry3::identity() };
        let p = Point3::new(0.3, 0.4, 0.0);
        assert!((s.radial_distance(&p) - 0.4).abs() < 1e-12);
        assert!((s.radial_distance(&Point3::new(0.0, 0.05, 0.0)) - 0.05).abs() < 1e-12);
    }

    #[test]
    fn the_grid_holds_the_surface_points_at_its_angles() {
        let mut s = sq(0.4, 1.6);
        s.pose = Isometry3::new(Vector3::new(0.01, -0.02, 0.03), Vector3::new(0.3, -0.2, 0.5));
        let rows = 7;
        let g = s.grid(rows);
        assert_eq!(g.len(), rows * 2 * rows);
        for i in 0..rows {
            let eta = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * (i as f64 + 0.5) / rows as f64;
            for j in 0..2 * rows {
                let omega =
                    -std::f64::consts::PI + std::f64::consts::TAU * (j as f64 + 0.5) / (2 * rows) as f64;
                let (p, n) = s.surface(eta, omega);
                let (q, m) = g[i * 2 * rows + j];
                assert!(
                    (p - q).norm() < 1e-15 && (n.into_inner() - m.into_inner()).norm() < 1e-15,
                    "({i}, {j})"
                );
            }
        }
    }
}
