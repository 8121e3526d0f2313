//! Contact wrenches: the tangent basis and friction-cone edges of `docs/conventions.md`, the
//! primitive wrenches whose convex hull is the grasp wrench space, and the exact-cone support
//! function used for the upper bound of epsilon.
//!
//! In: contacts, the centre of mass c, the torque radius ρ, friction μ, the cone edge count m,
//! the contact model and the torsional friction γ. Out: 6-vectors `(f, (p − c) × f / ρ)`.

use super::contact::{Contact, ContactModel};
use nalgebra::{Point3, Vector3, Vector6};

/// Everything that turns contacts into wrenches.
#[derive(Debug, Clone, Copy)]
pub struct WrenchSpace {
    /// Centre of mass (object frame).
    pub center_of_mass: Point3<f64>,
    /// Torque radius ρ (m).
    pub torque_radius: f64,
    /// Friction coefficient μ.
    pub friction: f64,
    /// Edges of each linearised cone (m).
    pub cone_edges: usize,
    /// Contact model.
    pub model: ContactModel,
    /// Torsional friction γ (m) of soft contacts.
    pub torsional_friction: f64,
}

/// The tangent basis `(t1, t2)` of a unit normal: `a = x` unless `|n_x| > 0.9`, then `a = y`;
/// `t1 = normalize(n × a)`, `t2 = n × t1`.
pub fn tangent_basis(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let a = if n.x.abs() > 0.9 { Vector3::y() } else { Vector3::x() };
    let t1 = n.cross(&a).normalize();
    (t1, n.cross(&t1))
}

/// Edge j of the linearised cone: `n + μ (cos φ_j t1 + sin φ_j t2)`, `φ_j = 2π j / m`.
pub fn cone_edges(n: &Vector3<f64>, mu: f64, m: usize) -> Vec<Vector3<f64>> {
    let (t1, t2) = tangent_basis(n);
    (0..m)
        .map(|j| {
            let phi = 2.0 * std::f64::consts::PI * j as f64 / m as f64;
            n + (t1 * phi.cos() + t2 * phi.sin()) * mu
        })
        .collect()
}

impl WrenchSpace {
    /// The wrench of force `f` at `p`, plus a torsional moment `m` about `axis` (N·m).
    pub fn wrench(
        &self,
        f: &Vector3<f64>,
        p: &Point3<f64>,
        torsion: Option<(f64, Vector3<f64>)>,
    ) -> Vector6<f64> {
        let mut tau = (p - self.center_of_mass).cross(f);
        if let Some((m, axis)) = torsion {
            tau += axis * m;
        }
        let tau = tau / self.torque_radius;
        Vector6::new(f.x, f.y, f.z, tau.x, tau.y, tau.z)
    }

    /// The primitive wrenches of one contact (unit normal force): the cone edges, each with
    /// ±γ torsion for soft contacts; the normal alone when frictionless.
    pub fn contact_wrenches(&self, c: &Contact) -> Vec<Vector6<f64>> {
        let n = c.normal.into_inner();
        match self.model {
            ContactModel::Frictionless => vec![self.wrench(&n, &c.point, None)],
            ContactModel::Point => cone_edges(&n, self.friction, self.cone_edges)
                .iter()
                .map(|f| self.wrench(f, &c.point, None))
                .collect(),
            ContactModel::Soft => cone_edges(&n, self.friction, self.cone_edges)
                .iter()
                .flat_map(|f| {
                    [-1.0, 1.0].map(|s| self.wrench(f, &c.point, Some((s * self.torsional_friction, n))))
                })
                .collect(),
        }
    }

    /// All primitive wrenches of a grasp.
    pub fn wrenches(&self, contacts: &[Contact]) -> Vec<Vector6<f64>> {
        contacts.iter().flat_map(|c| self.contact_wrenches(c)).collect()
    }

    /// Support function of the exact (unlinearised) wrench set in direction `u`: the largest
    /// `u · w` over every contact's full cone at unit normal force.
    pub fn exact_support(&self, contacts: &[Contact], u: &Vector6<f64>) -> f64 {
        let uf = Vector3::new(u[0], u[1], u[2]);
        let ut = Vector3::new(u[3], u[4], u[5]);
        contacts
            .iter()
            .map(|c| {
                let n = c.normal.into_inner();
                let r = c.point - self.center_of_mass;
                // u · (f, r × f / ρ) = g · f with g = u_f + (u_τ × r) / ρ.
                let g = uf + ut.cross(&r) / self.torque_radius;
                let (t1, t2) = tangent_basis(&n);
                let base = g.dot(&n);
                match self.model {
                    ContactModel::Frictionless => base,
                    ContactModel::Point => {
                        base + self.friction * (g.dot(&t1).powi(2) + g.dot(&t2).powi(2)).sqrt()
                    }
                    ContactModel::Soft => {
                        base + self.friction * (g.dot(&t1).powi(2) + g.dot(&t2).powi(2)).sqrt()
                            + self.torsional_friction * ut.dot(&n).abs() / self.torque_radius
                    }
                }
            })
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn basis_follows_the_convention() {
        let n = Vector3::new(0.0, 0.0, 1.0);
        let (t1, t2) = tangent_basis(&n);
        assert!((t1 - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
        assert!((t2 - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-15);
        let n = Vector3::new(1.0, 0.0, 0.0);
        let (t1, _) = tangent_basis(&n);
        assert!((t1 - Vector3::new(0.0, 0.0, 1.0)).norm() < 1e-15);
        let e = cone_edges(&Vector3::z(), 0.5, 4);
        assert!((e[0] - Vector3::new(0.0, 0.5, 1.0)).norm() < 1e-15);
    }
}
