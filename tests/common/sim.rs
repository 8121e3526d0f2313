//! Fixtures for the simulation tests: one-joint hands written as URDF, boxes and plates.
#![allow(
    dead_code,
    clippy::unwrap_used,
    clippy::panic,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::query::contact;
use semgrasp_core::grasp::hand::Hand;
use semgrasp_core::grasp::hand::urdf::{UrdfOptions, load};
use semgrasp_core::grasp::sim::{HandBody, ObjectShape, convert};
use semgrasp_core::semantics::{Mesh, shapes};

/// A hand from URDF text (written to a fresh temporary folder).
pub fn urdf_hand(name: &str, text: &str) -> Hand {
    let dir = std::env::temp_dir().join(format!("semgrasp-sim-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.urdf"));
    std::fs::write(&path, text).unwrap();
    load(&path, &UrdfOptions::default()).unwrap()
}

/// A hand whose one link (`geometry`, URDF XML) hangs from `joint` (type, axis, limits).
pub fn one_joint_hand(
    name: &str,
    kind: &str,
    axis: [f64; 3],
    limits: (f64, f64),
    geometry: &str,
    origin: [f64; 3],
) -> Hand {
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
            worst = worst.max(-c.dist);
        }
    }
    worst
}

/// A YCB object's mesh (no texture) from the shared data.
pub fn ycb(name: &str) -> Mesh {
    let path = semgrasp_testdata::require(&format!("objects/{name}/textured.obj"));
    let opts = semgrasp_core::semantics::LoadOptions { decode_texture: false, ..Default::default() };
    semgrasp_core::semantics::ObjectModel::load(&path, &opts).unwrap().mesh
}

/// `mesh` mirrored across the plane y = 0 (winding flipped back to outward).
pub fn mirrored_y(mut m: Mesh) -> Mesh {
    for p in &mut m.positions {
        p.y = -p.y;
    }
    for t in &mut m.triangles {
        t.swap(1, 2);
    }
    m.uvs.clear();
    m.normals.clear();
    m
}

/// Smallest distance from the `links` of the hand at `poses` to the object (certified by
/// parry's f64 queries against the whole mesh); 0 when overlapping.
pub fn link_clearance(
    body: &HandBody,
    object: &ObjectShape,
    poses: &[Isometry3<f64>],
    links: &[usize],
) -> f64 {
    body.geoms
        .iter()
        .filter(|g| links.contains(&g.link))
        .map(|g| {
            let p = convert::pose(&poses[g.link]);
            parry3d_f64::query::distance(&p, &g.shape, &parry3d_f64::math::Pose::IDENTITY, &object.trimesh)
                .unwrap()
                .distance
        })
        .fold(f64::INFINITY, f64::min)
}

/// Like [`link_clearance`], but only resolved below `margin`: returns `margin` when every
/// link is at least that far (parry's f64 queries early-out, so this is fast).
pub fn link_clearance_below(
    body: &HandBody,
    object: &ObjectShape,
    poses: &[Isometry3<f64>],
    links: &[usize],
    margin: f64,
) -> f64 {
    use parry3d_f64::query::{ClosestPoints, closest_points};
    let mut best = margin;
    for g in body.geoms.iter().filter(|g| links.contains(&g.link)) {
        let p = convert::pose(&poses[g.link]);
        match closest_points(&p, &g.shape, &parry3d_f64::math::Pose::IDENTITY, &object.trimesh, margin)
            .unwrap()
        {
            ClosestPoints::Intersecting => return 0.0,
            ClosestPoints::WithinMargin(a, b) => best = best.min((a - b).length()),
            ClosestPoints::Disjoint => {}
        }
    }
    best
}

/// The Franka's right pad at link poses `poses` (root frame): the vertices of the right
/// finger's collision piece that reaches farthest towards +y (its innermost box).
pub fn franka_right_pad(hand: &Hand, body: &HandBody, poses: &[Isometry3<f64>]) -> Vec<Point3<f64>> {
    let right = hand.link_index("panda_rightfinger").unwrap();
    let ymax = |g: &semgrasp_core::grasp::sim::body::LinkGeom| {
        g.points.iter().map(|p| (poses[right] * p).y).fold(f64::MIN, f64::max)
    };
    let pad = body.link_geoms[right]
        .iter()
        .map(|&g| &body.geoms[g])
        .max_by(|a, b| ymax(a).total_cmp(&ymax(b)))
        .unwrap();
    pad.points.iter().map(|p| poses[right] * p).collect()
}

/// The inner (gripping) face of the Franka's right pad at q = 0.04 (root frame): the largest
/// −y of its innermost collision box (the face's plane), and the face's x and z extents.
pub fn franka_inner_face(hand: &Hand, body: &HandBody) -> (f64, (f64, f64), (f64, f64)) {
    let poses = semgrasp_core::grasp::hand::kinematics::link_poses(hand, &[0.04]);
    let pts = franka_right_pad(hand, body, &poses);
    let inner = pts.iter().map(|p| -p.y).fold(f64::INFINITY, f64::min);
    let face: Vec<&Point3<f64>> = pts.iter().filter(|p| (-p.y - inner).abs() < 1e-9).collect();
    let extent = |v: &mut dyn Iterator<Item = f64>| {
        v.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)))
    };
    (inner, extent(&mut face.iter().map(|p| p.x)), extent(&mut face.iter().map(|p| p.z)))
}

/// A closed box of half extents `half` at the origin with a cavity whose walls are `wall`
/// thick (the cavity's faces wound inward).
pub fn hollow_box(half: f64, wall: f64) -> Mesh {
    let mut mesh = box_mesh(Point3::origin(), Vector3::new(half, half, half));
    let inner = box_mesh(Point3::origin(), Vector3::repeat(half - wall));
    let base = mesh.positions.len() as u32;
    mesh.positions.extend(inner.positions);
    mesh.triangles.extend(inner.triangles.iter().map(|t| [t[0] + base, t[2] + base, t[1] + base]));
    mesh
}
