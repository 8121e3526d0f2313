//! Parallel grippers and starts that collide, against independent facts: a box off-centre
//! between the Franka's pads (compliant centring: both pads touch, the hand shifts by the
//! offset, the contact outline is the pads' overlap with the box face), antipodal pairs on a
//! box (they cross opposite faces at the box's widths), force-closure grasps of the Franka on
//! the soup can with both pads on it and no penetration, a start deep inside a large box
//! that backs off farther than any fixed distance would, the Robotiq's arc-swinging pads both on
//! an off-centre box, the Franka's grip between its fingertip pads, and a pair no gripper pose
//! can straddle, pairs that go round a thin-walled box, and its walls squeezed by a gripper too
//! narrow to go round it.
#![allow(
    clippy::unwrap_used,
    clippy::panic,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

mod common;

use common::sim::{
    box_mesh, franka_inner_face, franka_right_pad, hollow_box, link_clearance, moved, penetration, ycb,
};
use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::hand::kinematics::link_poses;
use semgrasp_core::grasp::planner::antipodal::{Gripper, Pair, grippers, pairs, ranked_approaches, straddle};
use semgrasp_core::grasp::planner::{CancelToken, PlanHand, PlanObject, PlanOptions, Problem, plan};
use semgrasp_core::grasp::sim::{Failure, GraspStart, HandBody, ObjectShape, Scene, SimOptions, simulate};
use semgrasp_core::grasp::superquadric::DecomposeOptions;
use semgrasp_core::semantics::{LoadOptions, ObjectModel};

const TAU: f64 = 1e-4;

#[test]
fn an_off_centre_box_is_centred_and_held_by_both_pads() {
    let hand = builtin::load("franka_hand", &Default::default()).unwrap();
    let body = HandBody::new(&hand).unwrap();
    let right = hand.link_index("panda_rightfinger").unwrap();
    let left = hand.link_index("panda_leftfinger").unwrap();
    // The right pad's innermost collision box at q = 0.04 (root frame): its inner face.
    let (inner, (fx0, fx1), (fz0, fz1)) = franka_inner_face(&hand, &body);
    // A box 4 cm wide between the pads, 8 mm off-centre towards one, smaller than the pad
    // along x and longer along z: the overlap is [box x] × [pad z].
    let (zmid, dy) = (0.5 * (fz0 + fz1), 0.008);
    let half = Vector3::new(0.4 * (fx1 - fx0), 0.02, fz1 - fz0);
    let centre = Point3::new(0.5 * (fx0 + fx1), dy, zmid);
    let scene = Scene::new(ObjectShape::new(&box_mesh(centre, half)).unwrap());
    let start =
        GraspStart { palm_pose: hand.palm, dofs: vec![0.04], approach: None, spin: None, depth: None };
    let opts = SimOptions { approach_distance: Some(0.0), ..Default::default() };
    let g = simulate(&hand, &body, &scene, &start, &opts).unwrap();
    assert_eq!(g.failure, None);
    // Closed form: the pads' opening is the box's width, the hand shifted by the offset.
    let expected = 0.02 - (inner - 0.04);
    assert!(g.dofs[0] >= expected - 1e-9 && g.dofs[0] < expected + TAU, "q {} vs {expected}", g.dofs[0]);
    let shift = g.palm_pose.translation.vector - hand.palm.translation.vector;
    assert!((shift.y - dy).abs() < TAU && shift.x.abs() < 1e-9 && shift.z.abs() < 1e-9, "shift {shift}");
    for (l, side) in [(left, 1.0), (right, -1.0)] {
        let gap = link_clearance(&body, &scene.object, &g.link_poses, &[l]);
        assert!(gap > 0.0 && gap < TAU, "{}: gap {gap}", hand.links[l].name);
        let on: Vec<_> = g.contacts.iter().filter(|c| c.link == l).collect();
        assert!(on.len() >= 3, "{}: the patch's outline, got {} points", hand.links[l].name, on.len());
        for c in &on {
            assert!((c.point.y - (dy + side * 0.02)).abs() < 1e-9, "off the face: {}", c.point);
            assert!((c.normal.into_inner() - Vector3::new(0.0, -side, 0.0)).norm() < 1e-6);
        }
        // The outline spans the overlap rectangle of pad face and box face.
        let (x0, x1) = extent(on.iter().map(|c| c.point.x));
        let (z0, z1) = extent(on.iter().map(|c| c.point.z));
        let (bx0, bx1) = (centre.x - half.x, centre.x + half.x);
        assert!((x0 - bx0).abs() < 1e-6 && (x1 - bx1).abs() < 1e-6, "x [{x0}, {x1}] vs [{bx0}, {bx1}]");
        assert!((z0 - fz0).abs() < 1e-6 && (z1 - fz1).abs() < 1e-6, "z [{z0}, {z1}] vs [{fz0}, {fz1}]");
    }
}

fn extent(v: impl Iterator<Item = f64>) -> (f64, f64) {
    v.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)))
}

#[test]
fn antipodal_pairs_on_a_box_cross_opposite_faces_at_its_widths() {
    let half = Vector3::new(0.03, 0.02, 0.01);
    let shape = ObjectShape::new(&box_mesh(Point3::new(0.1, -0.2, 0.3), half)).unwrap();
    let found = pairs(&shape, 0.5, 0.1, 300, 7);
    assert!(found.len() >= 250, "{} pairs", found.len());
    let mut per_axis = [0; 3];
    for p in &found {
        let k = p.axis.iamax();
        assert!(p.axis[k].abs() > 1.0 - 1e-9, "axis {} is not a box axis", p.axis);
        assert!((p.width() - 2.0 * half[k]).abs() < 1e-6, "width {} along {k}", p.width());
        assert!((p.a[k] - 0.1 * [1.0, -2.0, 3.0][k]).abs() - half[k] < 1e-9);
        per_axis[k] += 1;
    }
    assert!(per_axis.iter().all(|&n| n > 0), "{per_axis:?}");
    // Narrower than the box's length: no pair along it.
    assert!(pairs(&shape, 0.5, 0.05, 300, 7).iter().all(|p| p.axis.x.abs() < 0.5));
}

/// A pair across a 6 cm box 3 cm from one edge (13 from the other, 10.5 from the ends) is
/// approached from the near edge first: the fingers reach least far into the box there. With a
/// block standing in the way of one pad's path from that edge, that approach is not offered.
#[test]
fn a_pair_is_approached_from_the_nearest_edge_its_pads_can_come_from() {
    let half = Vector3::new(0.08, 0.03, 0.105);
    let mut mesh = box_mesh(Point3::origin(), half);
    let shape = ObjectShape::new(&mesh).unwrap();
    let pair = Pair { a: Point3::new(0.05, -0.03, 0.0), b: Point3::new(0.05, 0.03, 0.0), axis: Vector3::y() };
    let depth = |a: &Vector3<f64>| shape.ray_hit(&Point3::new(0.05, 0.0, 0.0), &-a, 1.0).unwrap();
    let got: Vec<_> = ranked_approaches(&shape, &pair, 0.032, 4, 0.1, 0.15).into_iter().take(4).collect();
    assert_eq!(got.len(), 4);
    assert!(got[0].x < -0.97 && got[0].y.abs() < 1e-9, "first approach {}", got[0]);
    assert!(got.windows(2).all(|w| depth(&w[0]) <= depth(&w[1]) + 1e-12));
    // A block beside the box on the +y pad's path out along +x.
    let block = box_mesh(Point3::new(0.105, 0.0375, 0.0), Vector3::new(0.015, 0.0125, 0.02));
    let base = mesh.positions.len() as u32;
    mesh.positions.extend(block.positions);
    mesh.triangles.extend(block.triangles.iter().map(|t| t.map(|i| i + base)));
    let blocked = ObjectShape::new(&mesh).unwrap();
    let got: Vec<_> = ranked_approaches(&blocked, &pair, 0.032, 4, 0.1, 0.15).into_iter().take(4).collect();
    let pad = Point3::new(0.05, 0.032, 0.0);
    assert!(got.iter().all(|a| blocked.ray_hit(&pad, &-a, 0.15).is_none()), "{got:?}");
    assert!(got[0].x > -0.93, "first approach {}", got[0]);
}

#[test]
fn the_franka_grasps_the_soup_can_with_both_pads_and_no_penetration() {
    let path = semgrasp_testdata::require("objects/ycb_005_tomato_soup_can/textured.obj");
    let model =
        ObjectModel::load(&path, &LoadOptions { decode_texture: false, ..Default::default() }).unwrap();
    let object = PlanObject::new("can", &model, &DecomposeOptions::default()).unwrap();
    let hand = PlanHand::new(builtin::load("franka_hand", &Default::default()).unwrap()).unwrap();
    let hands = [hand];
    let options = PlanOptions { candidates: 300, max_grasps: 100, seed: 3, ..Default::default() };
    let problem = Problem { object: &object, hands: &hands, annotations: &[], options };
    let result = plan(&problem, &CancelToken::new(), |_| {}).unwrap();
    assert!(result.grasps.len() >= 40, "{} grasps: {:?}", result.grasps.len(), result.stats.rejections);
    let h = &hands[0];
    let fingers = ["panda_leftfinger", "panda_rightfinger"].map(|f| h.hand.link_index(f).unwrap());
    let mesh_shape = ObjectShape::new(&ycb("ycb_005_tomato_soup_can")).unwrap();
    for g in &result.grasps {
        assert!(g.epsilon > 0.0);
        assert!(
            fingers.iter().all(|f| g.contacts.iter().any(|c| c.link == *f)),
            "grasp {} misses a pad",
            g.id
        );
        let root = g.palm_pose * h.hand.palm.inverse();
        let poses: Vec<Isometry3<f64>> = link_poses(&h.hand, &g.dofs).into_iter().map(|p| root * p).collect();
        let deep = penetration(&h.body, &mesh_shape, &poses);
        assert!(deep < TAU, "grasp {} penetrates {deep}", g.id);
    }
}

#[test]
fn a_start_deep_in_a_large_box_backs_off_until_it_is_free() {
    let hand = builtin::load("sah_right", &Default::default()).unwrap();
    let body = HandBody::new(&hand).unwrap();
    // A 30 cm cube; the palm starts at its centre, approaching along +x: 10 cm back (the old
    // fixed back-off) is still inside.
    let scene = Scene::new(ObjectShape::new(&box_mesh(Point3::origin(), Vector3::repeat(0.15))).unwrap());
    let dofs = hand.preshape("power").map(|p| p.dofs.clone()).unwrap();
    let u = Vector3::x();
    let rot = nalgebra::UnitQuaternion::rotation_between(&hand.approach, &u).unwrap();
    let palm_pose = Isometry3::from_parts(Translation3::identity(), rot);
    let start = GraspStart { palm_pose, dofs: dofs.clone(), approach: Some(u), spin: None, depth: None };
    let g = simulate(&hand, &body, &scene, &start, &SimOptions::default()).unwrap();
    assert!(!matches!(g.failure, Some(Failure::StartsInCollision { .. })), "{:?}", g.failure);
    assert!(g.stats.began_behind > 0.1, "began {} behind", g.stats.began_behind);
    // Where it began is free; where it ended does not penetrate.
    let began = Translation3::from(-u * g.stats.began_behind) * palm_pose * hand.palm.inverse();
    let poses: Vec<Isometry3<f64>> = link_poses(&hand, &dofs).into_iter().map(|p| began * p).collect();
    let all: Vec<usize> = (0..hand.links.len()).collect();
    assert!(link_clearance(&body, &scene.object, &poses, &all) > 0.0);
    assert!(penetration(&body, &scene.object, &g.link_poses) < TAU);
    // With the back-off capped at 10 cm it cannot start.
    let capped = SimOptions { max_backoff: Some(0.1), ..Default::default() };
    let g = simulate(&hand, &body, &scene, &start, &capped).unwrap();
    assert!(matches!(g.failure, Some(Failure::StartsInCollision { .. })), "{:?}", g.failure);
}

/// The Robotiq 2F-85's grip force is 20–235 N per finger (Robotiq's datasheet); its URDF's
/// `effort` of 1000 N·m would let a plan press 10 kN. The sidecar's effort limit on
/// `finger_joint` gives 235 N per pad within 15 % over the closing range grasps use, through the
/// hand's own Jacobian: τ = 2 F (J·n) for both pads pressing F along the closing axis n.
#[test]
fn the_robotiq_s_torque_limit_is_its_datasheet_grip_force() {
    use semgrasp_core::grasp::hand::kinematics::point_jacobian;
    let hand = builtin::load("robotiq_2f85", &Default::default()).unwrap();
    let effort = hand.dofs[0].effort.unwrap();
    let pad = hand.link_index("right_inner_finger_pad").unwrap();
    for q in [0.1, 0.3, 0.5] {
        let poses = link_poses(&hand, &[q]);
        let centre = hand.links[pad].convex.iter().flatten().fold(Vector3::zeros(), |a, p| a + p.coords)
            / hand.links[pad].convex.iter().flatten().count() as f64;
        let at = poses[pad] * Point3::from(centre);
        let jac = point_jacobian(&hand, &poses, pad, &at);
        // The right pad closes along −y of the root frame.
        let lever = -jac[(1, 0)];
        let force = effort / (2.0 * lever);
        assert!((force / 235.0 - 1.0).abs() < 0.15, "q {q}: lever {lever:.4} m, {force:.0} N per pad");
    }
}

/// The Franka hand's one DOF drives both fingers (the second a `<mimic>`), so its generalized
/// force is the sum of the two pads' squeeze: the datasheet's continuous grasping force, 70 N,
/// is 140 N on the DOF. The URDF's 100 N on the first joint, read as the DOF's limit, allowed
/// 50 N per pad (cracker box, 2000 candidates: 9 kept grasps, 16 of 21 holding on the bleach
/// bottle; with 70 N: 18 and 26 of 26).
#[test]
fn the_franka_s_force_limit_is_its_datasheet_grasping_force() {
    use semgrasp_core::grasp::hand::kinematics::point_jacobian;
    let hand = builtin::load("franka_hand", &Default::default()).unwrap();
    let effort = hand.dofs[0].effort.unwrap();
    let poses = link_poses(&hand, &[0.02]);
    let pads = ["panda_leftfinger", "panda_rightfinger"].map(|n| hand.link_index(n).unwrap());
    // Per unit of DOF force, each pad pushes along its closing direction by its Jacobian's
    // length (1 for a prismatic pair with multipliers ±1): the squeeze per pad is effort / Σ.
    let levers: Vec<f64> = pads
        .iter()
        .map(|&l| point_jacobian(&hand, &poses, l, &(poses[l] * Point3::origin())).column(0).norm())
        .collect();
    let force = effort / levers.iter().sum::<f64>();
    assert!((force - 70.0).abs() < 1e-9, "levers {levers:?}: {force} N per pad");
}

/// The Robotiq's pads swing on arcs as it closes. Centring held the first pad still by
/// cancelling its velocity at each segment's start, so the drifts added up: on the YCB bowl it
/// ended 0.2 mm off the object (twice the contact threshold, the grasp on one pad), here inside
/// the box. Each segment now ends with that pad back where it touched.
#[test]
fn robotiq_pads_both_touch_an_off_centre_box_after_centring_along_their_arcs() {
    let hand = builtin::load("robotiq_2f85", &Default::default()).unwrap();
    let body = HandBody::new(&hand).unwrap();
    let shapes: Vec<usize> = (0..hand.preshapes.len()).collect();
    let g = grippers(&hand, &body, &shapes).into_iter().next().unwrap();
    let axis = hand.palm.rotation * g.axis;
    let along = hand.palm.rotation * hand.approach.normalize();
    let rot = Rotation3::from_basis_unchecked(&[axis, along, axis.cross(&along)]);
    // A box 1 cm across the pads, 2 cm off their centre towards one, 1 cm deep and wide.
    let at = hand.palm * g.centre + axis * 0.02;
    let iso =
        Isometry3::from_parts(Translation3::from(at.coords), UnitQuaternion::from_rotation_matrix(&rot));
    let mesh = moved(box_mesh(Point3::origin(), Vector3::new(0.005, 0.005, 0.005)), &iso);
    let scene = Scene::new(ObjectShape::new(&mesh).unwrap());
    let start = GraspStart {
        palm_pose: hand.palm,
        dofs: hand.preshapes[g.preshape].dofs.clone(),
        approach: None,
        spin: None,
        depth: None,
    };
    let opts = SimOptions { approach_distance: Some(0.0), ..Default::default() };
    let grasp = simulate(&hand, &body, &scene, &start, &opts).unwrap();
    assert_eq!(grasp.failure, None);
    for name in ["left_inner_finger_pad", "right_inner_finger_pad"] {
        let l = hand.link_index(name).unwrap();
        let gap = link_clearance(&body, &scene.object, &grasp.link_poses, &[l]);
        assert!(gap > 0.0 && gap < TAU, "{name}: gap {gap}");
        assert!(grasp.contacts.iter().any(|c| c.link == l), "{name} has no contact");
    }
    // The hand shifted towards the box by its offset, along the pads' axis.
    let shift = grasp.palm_pose.translation.vector - hand.palm.translation.vector;
    assert!((shift.dot(&axis) - 0.02).abs() < 5e-4, "shift {shift}");
}

/// The Franka's pads are the boxes at its fingertips (4.5 cm along each finger): the gripper
/// grips between their inner faces, not between the middles of the fingers' four boxes (2.3 cm
/// shallower, where the palm meets a ball before the pads reach it).
#[test]
fn the_franka_grips_between_its_fingertip_pads() {
    let hand = builtin::load("franka_hand", &Default::default()).unwrap();
    let body = HandBody::new(&hand).unwrap();
    let shapes: Vec<usize> = (0..hand.preshapes.len()).collect();
    let found = grippers(&hand, &body, &shapes);
    assert!(!found.is_empty());
    for g in found {
        let poses = link_poses(&hand, &hand.preshapes[g.preshape].dofs);
        let pad = franka_right_pad(&hand, &body, &poses);
        let inner = pad.iter().map(|p| p.y).fold(f64::NEG_INFINITY, f64::max);
        let face: Vec<&Point3<f64>> = pad.iter().filter(|p| (p.y - inner).abs() < 1e-9).collect();
        let (x0, x1) = extent(face.iter().map(|p| p.x));
        let (z0, z1) = extent(face.iter().map(|p| p.z));
        let c = hand.palm * g.centre;
        assert!((c.x - 0.5 * (x0 + x1)).abs() < 1e-9, "x {} vs {}", c.x, 0.5 * (x0 + x1));
        assert!((c.z - 0.5 * (z0 + z1)).abs() < 1e-9, "z {} vs {}", c.z, 0.5 * (z0 + z1));
        assert!(c.y.abs() < 1e-9, "the pads' centre is between them: y {}", c.y);
    }
}

/// A pair across a 1 cm plate 15 cm in from every edge cannot be straddled: wherever the pads
/// come from, the Robotiq (16 cm from mount to pads) is inside the plate. A pair 1 cm from an
/// edge is straddled from that edge.
#[test]
fn a_pair_deep_inside_a_plate_is_not_straddled_and_one_near_its_edge_is() {
    let hand = builtin::load("robotiq_2f85", &Default::default()).unwrap();
    let body = HandBody::new(&hand).unwrap();
    let shapes: Vec<usize> = (0..hand.preshapes.len()).collect();
    let mut found = grippers(&hand, &body, &shapes);
    found.reverse();
    let fitting: Vec<&Gripper> = found.iter().filter(|g| g.opening >= 0.014).collect();
    assert!(!fitting.is_empty());
    let shape = ObjectShape::new(&box_mesh(Point3::origin(), Vector3::new(0.15, 0.15, 0.005))).unwrap();
    let at =
        |x: f64| Pair { a: Point3::new(x, 0.0, 0.005), b: Point3::new(x, 0.0, -0.005), axis: -Vector3::z() };
    let straddled = |pair: &Pair| {
        let all = ranked_approaches(&shape, pair, 0.007, 4, 0.1, 0.15);
        assert_eq!(all.len(), 16, "in the plate's plane the pads' paths are free");
        all.into_iter()
            .filter(|a| straddle(&hand, &body, &shape, &fitting, pair, a, 0.05).is_some())
            .collect::<Vec<_>>()
    };
    assert!(straddled(&at(0.0)).is_empty());
    let near = straddled(&at(0.14));
    assert!(!near.is_empty());
    // From the near edge only, the straightest first (the shallowest reach).
    assert!(near.iter().all(|a| a.x < -0.4), "{near:?}");
    assert!(near[0].x < -0.99, "{near:?}");
}

/// A 6 cm box with 1 mm walls round a cavity (the inner surface wound inward): the ray from
/// each surface point leaves the wall after 1 mm, too thin to squeeze, and goes on through the
/// cavity to the opposite face, so every pair spans the whole box (before: no pair at all, as
/// on the YCB mug, whose walls are 1–2 mm).
#[test]
fn pairs_on_a_thin_walled_box_go_round_it_whole() {
    let shape = ObjectShape::new(&hollow_box(0.03, 0.001)).unwrap();
    let found = pairs(&shape, 0.5, 0.1, 300, 7);
    for p in &found {
        assert!((p.width() - 0.06).abs() < 1e-6, "width {} at {}", p.width(), p.a);
        assert!(p.axis.amax() > 1.0 - 1e-9, "axis {}", p.axis);
    }
    // Half the samples fall on the cavity's faces (their rays leave through the outer wall and
    // find no exit beyond); of the outer faces', all pair, not only those within a wall's
    // thickness of an edge, whose rays run inside a side wall (93 of 300 before).
    let interior = |p: &Pair| {
        let k = p.axis.iamax();
        (0..3).filter(|&j| j != k).all(|j| p.a[j].abs() < 0.028)
    };
    let inside = found.iter().filter(|p| interior(p)).count();
    assert!(
        found.len() >= 250 && inside >= 200,
        "{} pairs, {inside} inside the faces' edge bands",
        found.len()
    );
}

#[test]
fn a_gripper_narrower_than_a_thin_walled_box_squeezes_its_walls() {
    // The same hollow box, 1 mm walls, for pads that open 4 cm: nothing goes round it, and the
    // pairs are its walls, each 1 mm across, along a face normal.
    let shape = ObjectShape::new(&hollow_box(0.03, 0.001)).unwrap();
    let found = pairs(&shape, 0.5, 0.04, 300, 7);
    assert_eq!(found.len(), 300);
    for p in &found {
        assert!((p.width() - 0.001).abs() < 1e-6, "width {} at {}", p.width(), p.a);
        assert!(p.axis.amax() > 1.0 - 1e-9, "axis {}", p.axis);
        let k = p.axis.iamax();
        let (lo, hi) = (p.a[k].abs().min(p.b[k].abs()), p.a[k].abs().max(p.b[k].abs()));
        assert!((lo - 0.029).abs() < 1e-6 && (hi - 0.03).abs() < 1e-6, "across the wall: {} → {}", p.a, p.b);
    }
}
