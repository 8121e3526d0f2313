//! Mass properties of closed triangle meshes by the divergence theorem (Eberly's polyhedral
//! mass properties, accumulated about the mesh centroid to limit cancellation).
//!
//! In: a closed, outward-wound mesh. Out: volume (m³), centre of mass, and the inertia tensor
//! per unit density about the centre of mass in object axes (multiply by the density for
//! kg·m²). An inward-wound mesh gives a negative volume; callers flip it.

use super::Mesh;
use nalgebra::{Matrix3, Point3, Vector3};

/// Volume, centre of mass and unit-density inertia of a solid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Signed volume in m³ (negative for an inward-wound mesh).
    pub volume: f64,
    /// Centre of mass (of uniform density).
    pub center_of_mass: Point3<f64>,
    /// Inertia tensor about the centre of mass for density 1 kg/m³.
    pub unit_inertia: Matrix3<f64>,
}

fn sub(w0: f64, w1: f64, w2: f64) -> (f64, f64, f64, f64, f64, f64) {
    let t0 = w0 + w1;
    let f1 = t0 + w2;
    let t1 = w0 * w0;
    let t2 = t1 + w1 * t0;
    let f2 = t2 + w2 * f1;
    let f3 = w0 * t1 + w1 * t2 + w2 * f2;
    (f1, f2, f3, f2 + w0 * (f1 + w0), f2 + w1 * (f1 + w1), f2 + w2 * (f1 + w2))
}

/// Mass properties of the solid a closed mesh bounds. `None` for a zero volume.
pub fn mass_properties(mesh: &Mesh) -> Option<MassProperties> {
    let n = mesh.positions.len().max(1) as f64;
    let r = mesh.positions.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n;
    mass_properties_about(mesh, r)
}

/// [`mass_properties`] accumulated about the reference point `r`. For a closed mesh the result
/// does not depend on `r`; for an open one the dependence measures how far from closed it is.
pub fn mass_properties_about(mesh: &Mesh, r: Vector3<f64>) -> Option<MassProperties> {
    let mut s = [0.0f64; 10];
    for t in &mesh.triangles {
        let [p0, p1, p2] = t.map(|i| mesh.positions[i as usize].coords - r);
        let (a1, b1, c1) = (p1.x - p0.x, p1.y - p0.y, p1.z - p0.z);
        let (a2, b2, c2) = (p2.x - p0.x, p2.y - p0.y, p2.z - p0.z);
        let d0 = b1 * c2 - b2 * c1;
        let d1 = a2 * c1 - a1 * c2;
        let d2 = a1 * b2 - a2 * b1;
        let (f1x, f2x, f3x, g0x, g1x, g2x) = sub(p0.x, p1.x, p2.x);
        let (_, f2y, f3y, g0y, g1y, g2y) = sub(p0.y, p1.y, p2.y);
        let (_, f2z, f3z, g0z, g1z, g2z) = sub(p0.z, p1.z, p2.z);
        s[0] += d0 * f1x;
        s[1] += d0 * f2x;
        s[2] += d1 * f2y;
        s[3] += d2 * f2z;
        s[4] += d0 * f3x;
        s[5] += d1 * f3y;
        s[6] += d2 * f3z;
        s[7] += d0 * (p0.y * g0x + p1.y * g1x + p2.y * g2x);
        s[8] += d1 * (p0.z * g0y + p1.z * g1y + p2.z * g2y);
        s[9] += d2 * (p0.x * g0z + p1.x * g1z + p2.x * g2z);
    }
    let mult = [
        1. / 6.,
        1. / 24.,
        1. / 24.,
        1. / 24.,
        1. / 60.,
        1. / 60.,
        1. / 60.,
        1. / 120.,
        1. / 120.,
        1. / 120.,
    ];
    for (v, m) in s.iter_mut().zip(mult) {
        *v *= m;
    }
    let vol = s[0];
    if vol == 0.0 || !vol.is_finite() {
        return None;
    }
    let c = Vector3::new(s[1], s[2], s[3]) / vol;
    let ixx = s[5] + s[6] - vol * (c.y * c.y + c.z * c.z);
    let iyy = s[4] + s[6] - vol * (c.z * c.z + c.x * c.x);
    let izz = s[4] + s[5] - vol * (c.x * c.x + c.y * c.y);
    let ixy = -(s[7] - vol * c.x * c.y);
    let iyz = -(s[8] - vol * c.y * c.z);
    let ixz = -(s[9] - vol * c.z * c.x);
    let inertia = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
    Some(MassProperties { volume: vol, center_of_mass: Point3::from(c + r), unit_inertia: inertia })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::semantics::shapes;

    #[test]
    fn box_against_formulas() {
        let (a, b, c) = (0.05, 0.1, 0.2);
        let mut m = shapes::cuboid(Vector3::new(a / 2., b / 2., c / 2.));
        m.positions.iter_mut().for_each(|p| *p += Vector3::new(1.0, -2.0, 3.0));
        let mp = mass_properties(&m).expect("volume");
        assert!((mp.volume - a * b * c).abs() < 1e-15);
        assert!((mp.center_of_mass - Point3::new(1.0, -2.0, 3.0)).norm() < 1e-12);
        let v = a * b * c;
        let want =
            Matrix3::from_diagonal(&Vector3::new(b * b + c * c, a * a + c * c, a * a + b * b)) * v / 12.0;
        assert!((mp.unit_inertia - want).norm() < 1e-12 * want.norm(), "{} vs {}", mp.unit_inertia, want);
    }
}
