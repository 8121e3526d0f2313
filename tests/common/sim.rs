//! Fixtures for the simulation tests: one-joint hands written as URDF, boxes and plates.
#![allow(dead_code, clippy::unwrap_used, clippy::panic)]

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::query::contact;
use semgrasp::grasp::hand::Hand;
use semgrasp::grasp::hand::urdf::{UrdfOptions, load};
use semgrasp::grasp::sim::{HandBody, ObjectShape, convert};
use semgrasp::semantics::{Mesh, shapes};

/// A hand from URDF text (written to a fresh temporary folder).
pub fn urdf_hand(name: &str, text: &str) -> Hand {
    let dir = std::env::temp_dir().join(format!("semgrasp-sim-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.urdf"));
    std::fs::write(&path, text).unwrap();
    load(&path, &UrdfOptions::default()).unwrap()
}

/// A hand whose one link (`geometry`, URDF XML) hangs from `joint` (type, axis, limits).
pub fn one_joint_hand(name: &str, kind: &str, axis: [f64; 3], limits: (f64, f64), geometry: &str, origin: [f64; 3]) -> Hand {
    let text = format!(
        r#"<robot name="{name}">
  <link name="base"/>
  <link name="body"><collision><origin xyz="{} {} {}"/><geometry>{geometry}</geometry></collision></link>
  <joint name="j" type="{kind}"><parent link="base"/><child link="body"/>
    <axis xyz="{} {} {}"/><limit lower="{}" upper="{}" effort="1" velocity="1"/></joint>
</robot>"#,
        origin[0], origin[1], origin[2], axis[0], axis[1], axis[2], limits.0, limits.1
    );
    urdf_hand(name, &text)
}

/// An axis-aligned box mesh.
pub fn box_mesh(center: Point3<f64>, half: Vector3<f64>) -> Mesh {
    let mut m = shapes::cuboid(half);
    for p in &mut m.positions {
        *p += center.coords;
    }
    m
}

/// A mesh moved by `iso`.
pub fn moved(mut m: Mesh, iso: &Isometry3<f64>) -> Mesh {
    for p in &mut m.positions {
        *p = iso * *p;
    }
    m
}

/// The deepest penetration (m, ≥ 0) of any link of `hand` at `poses` into the object's mesh.
pub fn penetration(body: &HandBody, object: &ObjectShape, poses: &[Isometry3<f64>]) -> f64 {
    let mut worst = 0.0f64;
    for g in &body.geoms {
        let p = convert::pose(&poses[g.link]);
        if let Ok(Some(c)) = contact(&p, &g.shape, &parry3d_f64::math::Pose::IDENTITY, &object.trimesh, 0.0) {
            worst = worst.max(-f64::from(c.dist));
        }
    }
    worst
}

/// The smallest distance of any link piece of `hand` at `poses` to the object's mesh (0 when
/// overlapping).
pub fn clearance(body: &HandBody, object: &ObjectShape, poses: &[Isometry3<f64>]) -> f64 {
    body.geoms
        .iter()
        .map(|g| {
            let p = convert::pose(&poses[g.link]);
            f64::from(parry3d_f64::query::distance(&p, &g.shape, &parry3d_f64::math::Pose::IDENTITY, &object.trimesh).unwrap().distance)
        })
        .fold(f64::INFINITY, f64::min)
}
