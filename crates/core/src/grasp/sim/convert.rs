//! The boundary between nalgebra (the rest of semgrasp) and parry's glam types (`parry3d-f64`:
//! the simulation runs in f64, since parry's f32 GJK misjudges some box–triangle pairs).
//!
//! In: nalgebra points, vectors and isometries. Out: parry `Vector`s and `Pose`s, and back.

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use parry3d_f64::math::{Pose, Rotation, Vector};

/// A nalgebra vector as a parry vector.
pub fn vec(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

/// A nalgebra point as a parry vector.
pub fn point(p: &Point3<f64>) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

/// A parry vector as a nalgebra vector.
pub fn to_vec(v: Vector) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// A parry vector as a nalgebra point.
pub fn to_point(v: Vector) -> Point3<f64> {
    Point3::new(v.x, v.y, v.z)
}

/// A nalgebra isometry as a parry pose.
pub fn pose(iso: &Isometry3<f64>) -> Pose {
    let q = iso.rotation.quaternion();
    let r = Rotation::from_xyzw(q.i, q.j, q.k, q.w).normalize();
    Pose::from_parts(vec(&iso.translation.vector), r)
}

/// A parry pose as a nalgebra isometry.
pub fn to_iso(p: &Pose) -> Isometry3<f64> {
    let r = p.rotation;
    let q = Quaternion::new(r.w, r.x, r.y, r.z);
    Isometry3::from_parts(Translation3::from(to_vec(p.translation)), UnitQuaternion::from_quaternion(q))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_round_trip_keeps_the_rotation_convention() {
        let iso = Isometry3::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.4, 0.5, -0.6));
        let p = Point3::new(0.01, 0.02, -0.03);
        let via = to_point(pose(&iso).transform_point(point(&p)));
        assert!((via - iso * p).norm() < 1e-12);
        assert!((to_iso(&pose(&iso)).to_homogeneous() - iso.to_homogeneous()).abs().max() < 1e-12);
    }
}
