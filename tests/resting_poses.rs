//! Planning per resting pose with its table, against closed forms: a cylinder's rolling side
//! is sampled every 30° about its axis (every roll rests: the centre of mass lies on the axis),
//! each member gets grasps, and no hand vertex reaches below the member's table at the start
//! or at the grasp, each grip holds the weight along the member's table normal; a box's rests
//! are its facets; the budget follows the probabilities; a hand
//! whose fingers meet the table lifts straight up off it and closes again.
#![allow(
    clippy::unwrap_used,
    clippy::panic,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

mod common;

use common::hand_vertices;
use common::sim::box_mesh;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use semgrasp_core::grasp::analysis::{Contact, ContactModel, WrenchSpace, epsilon};
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::planner::rests::ROLL_STEP;
use semgrasp_core::grasp::planner::runs::{budget, hand_runs};
use semgrasp_core::grasp::planner::{CancelToken, PlanHand, PlanObject, PlanOptions, Problem, plan};
use semgrasp_core::grasp::sim::{
    GraspStart, HandBody, MAX_LIFT, ObjectShape, Obstacle, Scene, SimOptions, SimulatedGrasp, simulate,
    simulate_lifting,
};
use semgrasp_core::grasp::superquadric::DecomposeOptions;
use semgrasp_core::semantics::stable::PlaneKind;
use semgrasp_core::semantics::{LoadOptions, Mesh, ObjectModel, shapes};
use std::f64::consts::FRAC_PI_3;
use std::fmt::Write as _;

/// The mesh as an OBJ file (metres) in a temporary folder, loaded as a user would.
fn load(mesh: &Mesh, name: &str) -> ObjectModel {
    let dir = std::env::temp_dir().join(format!("semgrasp-rests-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut text = String::new();
    for p in &mesh.positions {
        writeln!(text, "v {} {} {}", p.x, p.y, p.z).unwrap();
    }
    for t in &mesh.triangles {
        writeln!(text, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1).unwrap();
    }
    let path = dir.join(format!("{name}.obj"));
    std::fs::write(&path, text).unwrap();
    let model =
        ObjectModel::load(&path, &LoadOptions { decode_texture: false, ..Default::default() }).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    model
}

#[test]
fn a_cylinder_on_its_side_gets_grasps_at_every_roll_above_each_table() {
    let model = load(&shapes::cylinder(0.035, 0.12, 128), "cylinder");
    let object = PlanObject::new("cylinder", &model, &DecomposeOptions::default()).unwrap();
    let side =
        object.stable_planes.iter().position(|p| p.kind == PlaneKind::Rolling).expect("a rolling side");
    let axis = object.stable_planes[side].axis.unwrap().normalize();
    // Every roll of a cylinder rests: 12 members 30° apart, normals normal to the axis, each
    // the first turned about the axis by its roll, its table touching the side (r from it).
    let members: Vec<_> = object.rests.iter().filter(|r| r.plane == side).collect();
    assert_eq!(members.len(), 12);
    let first = members[0].normal;
    for (j, m) in members.iter().enumerate() {
        assert!((m.roll - ROLL_STEP * j as f64).abs() < 1e-12);
        assert!(m.normal.dot(&axis).abs() < 1e-3, "member {j} normal {}", m.normal);
        let turned =
            nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(axis), m.roll) * first;
        assert!((turned - m.normal).norm() < 1e-9);
        let height = (m.point - object.center_of_mass).dot(&m.normal);
        assert!((height - 0.035).abs() < 2e-4, "member {j}: table {height} m from the axis");
    }
    let total: f64 = object.rests.iter().map(|r| r.probability).sum();
    assert!((total - 1.0).abs() < 1e-6, "probabilities sum to {total}");

    let hands = [PlanHand::new(builtin::load("sah_right", &Default::default()).unwrap()).unwrap()];
    let options = PlanOptions { candidates: 2400, stable_planes: true, seed: 2, ..Default::default() };
    let problem = Problem { object: &object, hands: &hands, annotations: &[], options };
    let runs = hand_runs(&problem);
    assert_eq!(runs.len(), object.rests.len());
    let result = plan(&problem, &CancelToken::new(), |_| {}).unwrap();
    assert_eq!(result.stats.per_rest.iter().map(|r| r.candidates).sum::<usize>(), result.candidates);
    for (r, run) in result.stats.per_rest.iter().zip(&runs) {
        assert_eq!(r.candidates, budget(&problem, *run), "plane {} roll {}", r.plane, r.roll);
        // Every start clears its table at both ends of its approach, so no straight approach
        // meets the table first (the hull's height above a plane is linear along it).
        assert_eq!(
            r.rejections.get("obstacle_first"),
            None,
            "plane {} roll {}: {:?}",
            r.plane,
            r.roll,
            r.rejections
        );
    }
    let hand = &hands[0].hand;
    let mut per_member = vec![0; object.rests.len()];
    for g in &result.grasps {
        let (plane, roll) = g.rest.expect("planned for a rest");
        let i = object.rests.iter().position(|r| r.plane == plane && r.roll == roll).unwrap();
        per_member[i] += 1;
        assert!(g.stable_planes.contains(&plane));
        let table = &object.rests[i];
        // Its grip holds the weight as the object is when lifted from that pose: |g| along the
        // member's table normal, the forces on the object balancing it; the grip stored for its
        // own plane is solved under the same gravity.
        let down = table.normal.normalize() * 9.81;
        assert!(
            (g.gravity - down).norm() < 1e-9,
            "grasp {}: gravity {} on a table {}",
            g.id,
            g.gravity,
            table.normal
        );
        let sum: Vector3<f64> = g.forces.iter().map(|f| Vector3::from(*f)).sum();
        let weight = down * object.mass;
        assert!(
            (sum + weight).norm() < 1e-6 * weight.norm(),
            "grasp {}: forces {sum} against {weight}",
            g.id
        );
        let own = g.plane_grips.iter().find(|p| p.plane == plane).expect("its own plane's grip");
        assert!((Vector3::from(own.gravity) - down).norm() < 1e-9);
        let mut v = hand_vertices(hand, &g.palm_pose, &g.dofs);
        v.extend(hand_vertices(hand, &g.start_pose, &g.start_dofs));
        let deepest =
            v.iter().map(|x| (x - table.point).dot(&table.normal)).fold(f64::NEG_INFINITY, f64::max);
        assert!(deepest < 0.0, "grasp {} reaches {:.3} mm into its table", g.id, deepest * 1e3);
    }
    let rolling: Vec<usize> = object
        .rests
        .iter()
        .enumerate()
        .filter(|(_, r)| r.plane == side)
        .map(|(i, _)| per_member[i])
        .collect();
    assert!(rolling.iter().all(|&n| n > 0), "grasps per member: {rolling:?}");
}

#[test]
fn a_box_rests_on_its_faces_with_the_budget_spread_by_probability() {
    let model = load(&shapes::cuboid(Vector3::new(0.06, 0.04, 0.025)), "box");
    let object = PlanObject::new("box", &model, &DecomposeOptions::default()).unwrap();
    assert_eq!(object.rests.len(), object.stable_planes.len());
    for (r, p) in object.rests.iter().zip(&object.stable_planes) {
        assert_eq!(r.roll, 0.0);
        assert_eq!((r.normal, r.point, r.probability), (p.normal, p.point, p.probability));
    }
    let hands = [PlanHand::new(builtin::load("sah_right", &Default::default()).unwrap()).unwrap()];
    let options = PlanOptions { candidates: 1000, stable_planes: true, ..Default::default() };
    let problem = Problem { object: &object, hands: &hands, annotations: &[], options };
    let runs = hand_runs(&problem);
    // The largest faces (most probable) get the most; every face at least a quarter of an
    // even share.
    let floor = 1000usize.div_ceil(4 * runs.len());
    let budgets: Vec<usize> = runs.iter().map(|r| budget(&problem, *r)).collect();
    for (b, rest) in budgets.iter().zip(&object.rests) {
        let share = (1000.0 * rest.probability).ceil() as usize;
        assert_eq!(*b, share.max(floor));
    }
    assert!(budgets.windows(2).all(|w| w[0] >= w[1]), "{budgets:?}");
}

/// Epsilon of a simulated grasp's contacts on an object whose centre of mass is `com`.
fn epsilon_of(g: &SimulatedGrasp, com: Point3<f64>) -> f64 {
    let space = WrenchSpace {
        center_of_mass: com,
        torque_radius: 0.1,
        friction: 0.5,
        cone_edges: 8,
        model: ContactModel::Point,
        torsional_friction: 0.0,
    };
    let c: Vec<Contact> = g.contacts.iter().map(|c| Contact { point: c.point, normal: c.normal }).collect();
    epsilon(&space.wrenches(&c)).map_or(0.0, |q| q.epsilon)
}

#[test]
fn a_hand_whose_fingers_meet_the_table_lifts_off_it_and_closes_again() {
    let hand = builtin::load("sah_right", &Default::default()).unwrap();
    let body = HandBody::new(&hand).unwrap();
    // A 12 × 12 × 6 cm box lying on a table at z = 0, the SAH's open hand coming straight down
    // onto it, 2 cm off its centre, its fingers 60° from the box's edges.
    let mesh = box_mesh(Point3::new(0.0, 0.0, 0.03), Vector3::new(0.06, 0.06, 0.03));
    let shape = ObjectShape::new(&mesh).unwrap();
    let table = || Obstacle::half_space("table", Point3::origin(), -Vector3::z()).unwrap();
    let stopping = Scene::new(shape.clone()).with(table());
    let lifting = Scene::new(shape).with_table("table", Point3::origin(), -Vector3::z()).unwrap();
    assert_eq!(lifting.table.map(|t| (t.obstacle, t.up)), Some((0, Vector3::z())));
    let down = UnitQuaternion::rotation_between(&hand.approach, &-Vector3::z()).unwrap();
    let rot = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), FRAC_PI_3) * down;
    let at = Point3::new(0.02, 0.0, 0.11) - rot * Vector3::from(hand.palm_center);
    let start = GraspStart {
        palm_pose: Isometry3::from_parts(Translation3::from(at.coords), rot),
        dofs: hand.preshape("open").unwrap().dofs.clone(),
        approach: Some(-Vector3::z()),
        spin: None,
        depth: None,
    };
    let opts = SimOptions::default();
    let com = Point3::new(0.0, 0.0, 0.03);
    let fingers = |g: &SimulatedGrasp| {
        let mut f: Vec<usize> = g.contacts.iter().filter_map(|c| c.finger).collect();
        f.dedup();
        f.sort_unstable();
        f.dedup();
        f
    };
    // Stopping on the table: the palm lands on the top, every finger stops on the table
    // before it reaches the box, and nothing opposes the palm.
    let stopped = simulate(&hand, &body, &stopping, &start, &opts).unwrap();
    assert_eq!(stopped.failure, None);
    assert_eq!(stopped.obstacle_contacts.len(), 4, "{:?}", stopped.obstacle_contacts);
    assert_eq!(stopped.stats.lifted, 0.0);
    assert!(fingers(&stopped).len() <= 1, "{:?}", fingers(&stopped));
    assert_eq!(epsilon_of(&stopped, com), 0.0);
    // Asked not to lift, the lifting scene gives that same grasp.
    let kept = simulate_lifting(&hand, &body, &lifting, &start, &opts, &mut |_| false).unwrap();
    assert_eq!((kept.palm_pose, &kept.dofs), (stopped.palm_pose, &stopped.dofs));
    // Lifting: the hand rises off the table in steps until the fingers wrap the box's sides.
    let lifted = simulate(&hand, &body, &lifting, &start, &opts).unwrap();
    assert_eq!(lifted.failure, None);
    assert!(lifted.obstacle_contacts.is_empty(), "{:?}", lifted.obstacle_contacts);
    let rise = lifted.stats.lifted;
    assert!(rise > 0.0 && rise <= MAX_LIFT + 1e-12, "lifted {rise}");
    assert_eq!(fingers(&lifted), vec![0, 1, 2, 3]);
    assert!(epsilon_of(&lifted, com) > 0.0);
    // The lift is straight up from where the approach ended; the hand never dips into the
    // table, at the grasp (every hull vertex above it) nor on the way (the same pose lower).
    let shift = lifted.palm_pose.translation.vector - stopped.palm_pose.translation.vector;
    assert!((shift - Vector3::z() * rise).norm() < 1e-9, "shift {shift}, lifted {rise}");
    assert!(lifted.palm_pose.rotation.angle_to(&stopped.palm_pose.rotation) < 1e-12);
    let lowest =
        hand_vertices(&hand, &lifted.palm_pose, &lifted.dofs).iter().map(|v| v.z).fold(f64::MAX, f64::min);
    assert!(lowest > 0.0, "a hull vertex {:.3} mm below the table", -lowest * 1e3);
}
