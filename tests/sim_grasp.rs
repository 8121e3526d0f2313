//! Whole grasps against independent facts: the Franka hand on a cube of known size, the SAH
//! on the YCB soup can (no penetration, by exact queries afterwards), thin objects that must
//! not be tunnelled, and left/right mirror symmetry.
#![allow(
    clippy::unwrap_used,
    clippy::panic,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

mod common;

use common::sim::{box_mesh, franka_right_pad, link_clearance, mirrored_y, penetration, ycb};
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::hand::kinematics::link_poses;
use semgrasp_core::grasp::sim::{
    GraspStart, HandBody, ObjectShape, Scene, SimOptions, SimulatedGrasp, simulate,
};

const TAU: f64 = 1e-4;

fn close_in_place() -> SimOptions {
    SimOptions { approach_distance: Some(0.0), ..Default::default() }
}

#[test]
fn franka_closes_on_a_5cm_cube_with_both_pads_within_the_threshold() {
    let hand = builtin::load("franka_hand", &Default::default()).unwrap();
    let body = HandBody::new(&hand).unwrap();
    // The pads: the innermost collision boxes of the fingers, from the model at q = 0.04.
    let poses = link_poses(&hand, &[0.04]);
    let pts = franka_right_pad(&hand, &body, &poses);
    let inner = pts.iter().map(|p| -p.y).fold(f64::INFINITY, f64::min);
    let zmid = 0.5
        * (pts.iter().map(|p| p.z).fold(f64::INFINITY, f64::min)
            + pts.iter().map(|p| p.z).fold(f64::MIN, f64::max));
    // The pad's inner face sits at |y| = q + (inner − 0.04): it meets the face |y| = 0.025 at
    // q = 0.025 − (inner − 0.04).
    for (rx, dx) in [(0.0, 0.0), (0.3, 0.002), (-0.2, -0.003)] {
        // The cube, in the hand's root frame, centred between the pads (turned about the
        // closing axis and shifted along x: the answer must not change).
        let cube_pose = Isometry3::from_parts(
            Translation3::new(dx, 0.0, zmid),
            UnitQuaternion::from_axis_angle(&Vector3::y_axis(), rx),
        );
        let mut mesh = box_mesh(Point3::origin(), Vector3::repeat(0.025));
        for p in &mut mesh.positions {
            *p = cube_pose * *p;
        }
        let scene = Scene::new(ObjectShape::new(&mesh).unwrap());
        let start =
            GraspStart { palm_pose: hand.palm, dofs: vec![0.04], approach: None, spin: None, depth: None };
        let g = simulate(&hand, &body, &scene, &start, &close_in_place()).unwrap();
        assert_eq!(g.failure, None);
        let expected = 0.025 - (inner - 0.04);
        // Stopped within the threshold before touching: the pads' gap is q − expected.
        assert!(g.dofs[0] >= expected && g.dofs[0] < expected + TAU, "q {} vs {expected}", g.dofs[0]);
        for finger in ["panda_leftfinger", "panda_rightfinger"] {
            let l = hand.link_index(finger).unwrap();
            let gap = link_clearance(&body, &scene.object, &g.link_poses, &[l]);
            assert!(gap > 0.0 && gap < TAU, "{finger}: gap {gap}");
            let on_face: Vec<_> = g.contacts.iter().filter(|c| c.link == l).collect();
            assert!(on_face.len() >= 3, "{finger}: a flat pad gives its outline, got {}", on_face.len());
            let side = if finger == "panda_leftfinger" { 1.0 } else { -1.0 };
            for c in on_face {
                let local = cube_pose.inverse() * c.point;
                assert!((local.y - side * 0.025).abs() < 1e-9, "{finger}: contact off the face: {local}");
                let n = cube_pose.inverse() * c.normal.into_inner();
                assert!((n - Vector3::new(0.0, -side, 0.0)).norm() < 1e-6, "{finger}: normal {n}");
            }
        }
    }
}

/// The SAH's palm frame for the soup-can tests: approach along world x, fingers along −y.
fn sah_start(
    hand: &semgrasp_core::grasp::hand::Hand,
    center: Point3<f64>,
    at: Vector3<f64>,
    preshape: &str,
) -> GraspStart {
    let rot =
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[
            Vector3::x(),
            Vector3::z(),
            -Vector3::y(),
        ])));
    let palm = Isometry3::from_parts(Translation3::from(center.coords - rot * at), rot);
    GraspStart {
        palm_pose: palm,
        dofs: hand.preshape(preshape).unwrap().dofs.clone(),
        approach: None,
        spin: None,
        depth: None,
    }
}

fn fingers(g: &SimulatedGrasp) -> Vec<usize> {
    let mut f: Vec<usize> = g.contacts.iter().filter_map(|c| c.finger).collect();
    f.sort_unstable();
    f.dedup();
    f
}

#[test]
fn sah_gets_all_four_fingers_onto_the_soup_can_without_penetration() {
    let hand = builtin::load("sah_right", &Default::default()).unwrap();
    let body = HandBody::new(&hand).unwrap();
    let scene = Scene::new(ObjectShape::new(&ycb("ycb_005_tomato_soup_can")).unwrap());
    let c = scene.object.sphere.center;
    for at in [[0.12, 0.02, 0.17], [0.13, 0.02, 0.17], [0.13, 0.02, 0.16]] {
        let g = simulate(
            &hand,
            &body,
            &scene,
            &sah_start(&hand, c, Vector3::from(at), "spherical"),
            &SimOptions::default(),
        )
        .unwrap();
        assert_eq!(g.failure, None, "{at:?}");
        assert_eq!(fingers(&g), vec![0, 1, 2, 3], "{at:?}: every finger on the can");
        let pen = penetration(&body, &scene.object, &g.link_poses);
        assert!(pen <= TAU, "{at:?}: penetration {pen}");
        for ct in &g.contacts {
            assert!(ct.distance < TAU);
            // The can's side: normals point into it, towards its axis (a vertical line
            // through the bounding sphere's centre), or down/up on its lids.
            let radial = Vector3::new(c.x - ct.point.x, c.y - ct.point.y, 0.0);
            let n = ct.normal.into_inner();
            assert!(n.dot(&radial) > 0.0 || n.z.abs() > 0.7, "{at:?}: normal {n} at {}", ct.point);
        }
        assert!(g.stats.toc_queries >= 2 && g.stats.iterations >= g.stats.toc_queries);
    }
}

#[test]
fn fingers_never_pass_through_a_1mm_plate_or_the_scissors() {
    let hand = builtin::load("sah_right", &Default::default()).unwrap();
    let body = HandBody::new(&hand).unwrap();
    let pre = hand.preshape("open").unwrap().dofs.clone();
    let palm = Isometry3::identity();
    let root = palm * hand.palm.inverse();
    let index: Vec<usize> = hand.fingers[1].links.clone();
    // A 1 mm plate standing across the index finger's sweep, at several places along it: the
    // finger sweeps ~90° in one motion, hundreds of plate thicknesses.
    for (k, x) in [0.03, 0.06, 0.1].into_iter().enumerate() {
        let plate = box_mesh(Point3::new(x, 0.058, 0.25), Vector3::new(0.0005, 0.03, 0.08));
        let plate = common::sim::moved(plate, &root);
        let scene = Scene::new(ObjectShape::new(&plate).unwrap());
        let g = simulate(
            &hand,
            &body,
            &scene,
            &GraspStart { palm_pose: palm, dofs: pre.clone(), approach: None, spin: None, depth: None },
            &close_in_place(),
        )
        .unwrap();
        assert!(g.contacts.iter().any(|c| c.finger == Some(1)), "plate {k}: the index finger stops on it");
        let gap = link_clearance(&body, &scene.object, &g.link_poses, &index);
        assert!(gap > 0.0 && gap < TAU, "plate {k}: gap {gap}");
        // Still on the near side: every index point has x below the plate's near face.
        let near_face = x - 0.0005;
        for &l in &index {
            for &gi in &body.link_geoms[l] {
                for p in &body.geoms[gi].points {
                    let local = root.inverse() * (g.link_poses[l] * p);
                    assert!(
                        local.x < near_face + 1e-9 || local.y.abs() > 0.1,
                        "plate {k}: {} passed it: {local}",
                        hand.links[l].name
                    );
                }
            }
        }
    }
    // The scissors (16 mm at the handles, blades far thinner), from several sides.
    let scene = Scene::new(ObjectShape::new(&ycb("ycb_037_scissors")).unwrap());
    let c = scene.object.sphere.center;
    let mut touched = 0;
    for (i, at) in [[0.05, 0.0, 0.2], [0.03, 0.03, 0.22], [0.04, -0.02, 0.25], [0.06, 0.01, 0.18]]
        .into_iter()
        .enumerate()
    {
        let start = sah_start(&hand, c, Vector3::from(at), "open");
        let g = simulate(&hand, &body, &scene, &start, &SimOptions::default()).unwrap();
        let pen = penetration(&body, &scene.object, &g.link_poses);
        assert!(pen <= TAU, "scissors {i}: penetration {pen}");
        touched += usize::from(!g.contacts.is_empty());
    }
    assert!(touched >= 3, "most starts reach the scissors: {touched}");
}

#[test]
fn left_and_right_sah_give_mirror_grasps_on_a_mirrored_can() {
    let right = builtin::load("sah_right", &Default::default()).unwrap();
    let left = builtin::load("sah_left", &Default::default()).unwrap();
    let (br, bl) = (HandBody::new(&right).unwrap(), HandBody::new(&left).unwrap());
    let mesh = ycb("ycb_005_tomato_soup_can");
    let scene_r = Scene::new(ObjectShape::new(&mesh).unwrap());
    let scene_l = Scene::new(ObjectShape::new(&mirrored_y(mesh)).unwrap());
    let m = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
    let mirror = |iso: &Isometry3<f64>| {
        let r = m * iso.rotation.to_rotation_matrix().into_inner() * m;
        Isometry3::from_parts(Translation3::from(m * iso.translation.vector), UnitQuaternion::from_matrix(&r))
    };
    let c = scene_r.object.sphere.center;
    let start_r = sah_start(&right, c, Vector3::new(0.12, 0.02, 0.17), "spherical");
    let start_l = GraspStart { palm_pose: mirror(&start_r.palm_pose), ..start_r.clone() };
    let gr = simulate(&right, &br, &scene_r, &start_r, &SimOptions::default()).unwrap();
    let gl = simulate(&left, &bl, &scene_l, &start_l, &SimOptions::default()).unwrap();
    assert_eq!(fingers(&gr), fingers(&gl));
    for (a, b) in gr.dofs.iter().zip(&gl.dofs) {
        assert!((a - b).abs() < 2e-3, "DOFs {:?} vs {:?}", gr.dofs, gl.dofs);
    }
    for ca in &gr.contacts {
        let p = Point3::from(m * ca.point.coords);
        let n = m * ca.normal.into_inner();
        let name = &right.links[ca.link].name;
        assert!(
            gl.contacts.iter().any(|cb| &left.links[cb.link].name == name
                && (cb.point - p).norm() < 1e-3
                && (cb.normal.into_inner() - n).norm() < 0.05),
            "{name}: no mirror image of the contact at {}",
            ca.point
        );
    }
}

#[test]
fn dlr_hand_closes_onto_the_flask_from_the_graspit_example_world() {
    // `grasps/graspit_dlr_flask/dlr_flask.xml`: poses `(w x y z)[mm]`, DOFs in radians. The
    // world's DOFs are a pre-grasp (fingertips 12–74 mm from the flask); closing from there
    // must put every finger on it, as GraspIt!'s auto-grasp does.
    let hand = builtin::load("dlr_hand_ii", &Default::default()).unwrap();
    let body = HandBody::new(&hand).unwrap();
    let path = semgrasp_testdata::require("objects/graspit_flask/flask.xml");
    let opts = semgrasp_core::semantics::LoadOptions { decode_texture: false, ..Default::default() };
    let model = semgrasp_core::semantics::ObjectModel::load(&path, &opts).unwrap();
    let scene = Scene::new(ObjectShape::new(&model.mesh).unwrap());
    let q = vec![
        -0.0605386, 0.0, 0.322379, 0.21407, 0.0, 0.0894097, 0.187575, 0.0, 0.0497547, 0.215765, 0.0,
        0.0406351,
    ];
    let rot = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(0.702043, -0.712135, 0.0, 0.0));
    let flask = Isometry3::from_parts(Translation3::new(-0.124849, 0.145862, -0.000000865237), rot);
    let robot = Isometry3::translation(0.00619415, 0.0205516, 0.0);
    let start = GraspStart {
        palm_pose: flask.inverse() * robot * hand.palm,
        dofs: q.clone(),
        approach: None,
        spin: None,
        depth: None,
    };
    let g = simulate(&hand, &body, &scene, &start, &close_in_place()).unwrap();
    assert_eq!(g.failure, None);
    assert_eq!(fingers(&g), vec![0, 1, 2, 3]);
    assert!(penetration(&body, &scene.object, &g.link_poses) <= TAU);
    for (k, (a, b)) in q.iter().zip(&g.dofs).enumerate() {
        if hand.dofs[k].closing_velocity > 0.0 {
            assert!(b >= a, "DOF {k} opened: {a} → {b}");
        } else {
            assert_eq!(a, b, "DOF {k} has no closing velocity");
        }
    }
}

#[test]
fn obstacles_reject_the_approach_or_stop_the_finger_that_touches_them() {
    use semgrasp_core::grasp::sim::{Failure, Obstacle};
    use semgrasp_core::semantics::primitive::PrimitiveShape;
    let hand = builtin::load("franka_hand", &Default::default()).unwrap();
    let body = HandBody::new(&hand).unwrap();
    let cube = box_mesh(Point3::new(0.0, 0.0, 0.2), Vector3::repeat(0.02));
    // The approach (+z) meets a plate 3 cm below the cube first: rejected, with its name.
    let plate = PrimitiveShape::Box { half_extents: [0.1, 0.1, 0.002] };
    let scene = Scene::new(ObjectShape::new(&cube).unwrap())
        .with(Obstacle::primitive("shelf", &plate, &Isometry3::translation(0.0, 0.0, 0.15)).unwrap());
    let start =
        GraspStart { palm_pose: hand.palm, dofs: vec![0.04], approach: None, spin: None, depth: None };
    let g = simulate(&hand, &body, &scene, &start, &SimOptions::default()).unwrap();
    match &g.failure {
        Some(Failure::ObstacleFirst { obstacle, .. }) => assert_eq!(obstacle, "shelf"),
        other => panic!("expected the shelf to reject the approach, got {other:?}"),
    }
    // From above, with a table under the cube (its stable plane: normal from the object
    // down to the table), the approach reaches the cube and never the table.
    // A 16 cm tall block, taller than the fingers are long, standing on the table at z = 0.18.
    let block = box_mesh(Point3::new(0.0, 0.0, 0.26), Vector3::new(0.02, 0.02, 0.08));
    let table =
        Obstacle::half_space("table", Point3::new(0.0, 0.0, 0.18), Vector3::new(0.0, 0.0, -1.0)).unwrap();
    let scene = Scene::new(ObjectShape::new(&block).unwrap()).with(table);
    let down = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 0.5),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    );
    let from_above = GraspStart { palm_pose: down * hand.palm, ..start.clone() };
    let g = simulate(&hand, &body, &scene, &from_above, &SimOptions::default()).unwrap();
    assert_eq!(g.failure, None);
    assert!(g.obstacle_contacts.is_empty() && !g.contacts.is_empty(), "{:?}", g.obstacle_contacts);
    // A short cube on the same table: the open fingers straddle it and meet the table first.
    let table =
        Obstacle::half_space("table", Point3::new(0.0, 0.0, 0.18), Vector3::new(0.0, 0.0, -1.0)).unwrap();
    let short = box_mesh(Point3::new(0.0, 0.0, 0.2), Vector3::repeat(0.02));
    let scene = Scene::new(ObjectShape::new(&short).unwrap()).with(table);
    let g = simulate(&hand, &body, &scene, &from_above, &SimOptions::default()).unwrap();
    assert!(
        matches!(&g.failure, Some(Failure::ObstacleFirst { obstacle, .. }) if obstacle == "table"),
        "{:?}",
        g.failure
    );
    // Closing in place: a post between the left pad and the cube stops the (shared) finger
    // DOF; the contact is reported as an obstacle contact, and nothing enters the post.
    let zmid = 0.1036;
    let cube = box_mesh(Point3::new(0.0, 0.0, zmid), Vector3::new(0.02, 0.01, 0.02));
    let post = PrimitiveShape::Cylinder { radius: 0.003, half_height: 0.03 };
    let scene = Scene::new(ObjectShape::new(&cube).unwrap())
        .with(Obstacle::primitive("post", &post, &Isometry3::translation(0.0, 0.025, zmid)).unwrap());
    let g = simulate(&hand, &body, &scene, &start, &close_in_place()).unwrap();
    assert_eq!(g.failure, None);
    let left = hand.link_index("panda_leftfinger").unwrap();
    assert!(
        g.obstacle_contacts.iter().any(|o| o.link == left && o.obstacle == 0 && o.distance < TAU),
        "{:?}",
        g.obstacle_contacts
    );
    // The pad stopped at the post: 0.028 − (pad offset) away from the centre, not on the cube.
    assert!(g.dofs[0] > 0.026 && g.dofs[0] < 0.04, "q {}", g.dofs[0]);
    assert!(g.contacts.is_empty(), "no finger reached the cube: {:?}", g.contacts);
}
