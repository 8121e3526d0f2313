//! The planner on the YCB objects with the SAH: yield, constraints checked by independent
//! geometry (the hand model's link hull vertices at the start and grasp poses, tested against
//! the primitive or plane directly), determinism and streaming.
#![allow(
    clippy::unwrap_used,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

mod common;
use common::hand_vertices;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use semgrasp_core::grasp::hand::{Hand, builtin};
use semgrasp_core::grasp::planner::candidates::{Origin, generate, hand_runs};
use semgrasp_core::grasp::planner::{
    CancelToken, Half, PlanEvent, PlanHand, PlanObject, PlanOptions, PlanResult, PlannedGrasp, Problem, plan,
};
use semgrasp_core::grasp::superquadric::DecomposeOptions;
use semgrasp_core::semantics::annotation::{Annotation, Role};
use semgrasp_core::semantics::primitive::PrimitiveShape;
use semgrasp_core::semantics::{LoadOptions, ObjectModel};
use std::collections::HashSet;

fn model(name: &str) -> ObjectModel {
    let path = semgrasp_testdata::require(&format!("objects/{name}/textured.obj"));
    ObjectModel::load(&path, &LoadOptions { decode_texture: false, ..Default::default() }).unwrap()
}

fn object(name: &str) -> (ObjectModel, PlanObject) {
    let m = model(name);
    let o = PlanObject::new(name, &m, &DecomposeOptions::default()).unwrap();
    (m, o)
}

fn sah(sides: &[&str]) -> Vec<PlanHand> {
    sides
        .iter()
        .map(|s| PlanHand::new(builtin::load(&format!("sah_{s}"), &Default::default()).unwrap()).unwrap())
        .collect()
}

fn run(o: &PlanObject, hands: &[PlanHand], annotations: &[Annotation], options: PlanOptions) -> PlanResult {
    plan(&Problem { object: o, hands, annotations, options }, &CancelToken::new(), |_| {}).unwrap()
}

/// The vertices at the grasp and at the start of the approach.
fn both_poses(hand: &Hand, g: &PlannedGrasp) -> Vec<Point3<f64>> {
    let mut v = hand_vertices(hand, &g.palm_pose, &g.dofs);
    v.extend(hand_vertices(hand, &g.start_pose, &g.start_dofs));
    v
}

#[test]
fn every_start_point_lies_on_a_superquadric_offset_as_configured() {
    for name in ["ycb_005_tomato_soup_can", "ycb_025_mug"] {
        let (_, o) = object(name);
        let hands = sah(&["right"]);
        let options = PlanOptions { candidates: 400, standoff: 0.037, ..Default::default() };
        let problem = Problem { object: &o, hands: &hands, annotations: &[], options };
        let hand = &hands[0].hand;
        let cands = generate(&problem, hand_runs(&problem)[0], 0, 1.0).unwrap();
        assert_eq!(cands.len(), 400);
        let mut parts = HashSet::new();
        for c in &cands {
            let Origin::Part(part) = c.origin else { panic!("the SAH has no gripper pair") };
            let sq = &o.decomposition.parts[part].sq;
            parts.insert(part);
            // On the surface: F = 1.
            assert!((sq.inside_outside(&c.surface_point) - 1.0).abs() < 1e-9);
            // The normal is the gradient direction: stepping along it leaves the superquadric.
            let n = c.surface_normal.into_inner();
            assert!(sq.inside_outside(&(c.surface_point + n * 1e-6)) > 1.0);
            assert!(sq.inside_outside(&(c.surface_point - n * 1e-6)) < 1.0);
            // The palm centre is `standoff` out along the normal; the approach is −normal and
            // is the hand's approach direction in the palm frame.
            let centre = c.start.palm_pose * Point3::from(hand.palm_center);
            assert!((centre - (c.surface_point + n * 0.037)).norm() < 1e-12);
            let u = c.start.approach.unwrap();
            assert!((u + n).norm() < 1e-12);
            assert!((c.start.palm_pose.rotation * hand.approach - u).norm() < 1e-9);
        }
        assert_eq!(parts.len(), o.decomposition.parts.len(), "{name}: every part gets candidates");
    }
}

#[test]
fn sah_finds_200_force_closure_grasps_per_side_on_can_bottle_and_box() {
    let hands = sah(&["left", "right"]);
    // At the real masses (the shared data's MANIFEST): the grip keeps the SAH's torques within
    // its 2 N·m limits, which water density (a 2.2 kg cracker box) would not allow.
    for (name, candidates, mass) in [
        ("ycb_005_tomato_soup_can", 2000, 0.349),
        ("ycb_006_mustard_bottle", 2600, 0.603),
        ("ycb_003_cracker_box", 4500, 0.411),
    ] {
        let (_, o) = object(name);
        let r = run(&o, &hands, &[], PlanOptions { candidates, mass: Some(mass), ..Default::default() });
        for (h, ph) in hands.iter().enumerate() {
            let mine: Vec<&PlannedGrasp> = r.grasps.iter().filter(|g| g.hand == h).collect();
            println!(
                "{name} {}: {} kept of {} force closure in {:.1} s",
                ph.hand.name,
                mine.len(),
                r.force_closure,
                r.seconds
            );
            assert!(mine.len() >= 200, "{name} {}: {} grasps", ph.hand.name, mine.len());
            for g in mine {
                assert!(g.epsilon > 1e-3 && g.epsilon <= g.epsilon_upper + 1e-9);
                assert!(!g.forces.is_empty(), "the weight can be held");
                assert_eq!(g.forces.len(), g.contacts.len());
                // The forces balance the weight.
                let sum: Vector3<f64> = g.forces.iter().map(|f| Vector3::from(*f)).sum();
                assert!((sum + Vector3::new(0.0, 0.0, -9.81) * mass).norm() < 1e-5 * (1.0 + mass * 9.81));
            }
        }
        // Best first.
        assert!(r.grasps.windows(2).all(|w| w[0].epsilon >= w[1].epsilon));
    }
}

fn can_top_cylinder(m: &ObjectModel) -> (Annotation, Point3<f64>, f64, f64) {
    let v = &m.mesh.positions;
    let top = v.iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max);
    let (lo, hi) = v
        .iter()
        .fold((Point3::from([f64::INFINITY; 3]), Point3::from([f64::NEG_INFINITY; 3])), |(a, b), p| {
            (a.inf(p), b.sup(p))
        });
    let radius = (hi.x - lo.x).max(hi.y - lo.y) / 2.0 + 0.005;
    let centre = Point3::new((lo.x + hi.x) / 2.0, (lo.y + hi.y) / 2.0, top);
    let half = 0.012;
    let a = Annotation {
        name: "lid".into(),
        shape: PrimitiveShape::Cylinder { radius, half_height: half },
        pose: Isometry3::from_parts(Translation3::from(centre.coords), UnitQuaternion::identity()),
        role: Role::Obstacle,
        tag: "opening".into(),
    };
    (a, centre, radius, half)
}

#[test]
fn an_obstacle_cylinder_over_the_soup_cans_top_keeps_every_link_away() {
    let (m, o) = object("ycb_005_tomato_soup_can");
    let hands = sah(&["right"]);
    let (lid, c, r, h) = can_top_cylinder(&m);
    let inside =
        |p: &Point3<f64>| (p.z - c.z).abs() <= h && ((p.x - c.x).powi(2) + (p.y - c.y).powi(2)).sqrt() <= r;
    let opts = PlanOptions { candidates: 600, ..Default::default() };
    // Without it, some grasps put a link there: the check below can fail.
    let free = run(&o, &hands, &[], opts.clone());
    let entering = free.grasps.iter().filter(|g| both_poses(&hands[0].hand, g).iter().any(inside)).count();
    assert!(entering > 0, "no unconstrained grasp reaches the top: the test would prove nothing");
    let r = run(&o, &hands, &[lid], opts);
    assert!(r.grasps.len() >= 20, "{} grasps", r.grasps.len());
    for g in &r.grasps {
        assert!(!both_poses(&hands[0].hand, g).iter().any(inside), "grasp {} enters the lid", g.id);
    }
    println!(
        "lid: {entering} of {} unconstrained grasps enter it; {} kept with it",
        free.grasps.len(),
        r.grasps.len()
    );
}

/// A box around the mug's handle, from the mesh alone (see tests/superquadric.rs).
type Inside = Box<dyn Fn(&Point3<f64>) -> bool>;

fn mug_handle_box(m: &ObjectModel) -> (Annotation, Inside) {
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let v = &m.mesh.positions;
    let cx = median(v.iter().map(|p| p.x).collect());
    let cy = median(v.iter().map(|p| p.y).collect());
    let radial = move |p: &Point3<f64>| Vector3::new(p.x - cx, p.y - cy, 0.0);
    let far = v.iter().max_by(|a, b| radial(a).norm().total_cmp(&radial(b).norm())).unwrap();
    let dir = radial(far).normalize();
    let mut r: Vec<f64> = v.iter().map(|p| radial(p).norm()).collect();
    r.sort_by(f64::total_cmp);
    let wall = r[r.len() * 9 / 10];
    let handle: Vec<&Point3<f64>> = v.iter().filter(|p| radial(p).dot(&dir) > wall + 0.003).collect();
    let side = Vector3::z().cross(&dir);
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in &handle {
        let d = radial(p);
        for (k, x) in [d.dot(&dir), d.dot(&side), p.z].into_iter().enumerate() {
            lo[k] = lo[k].min(x);
            hi[k] = hi[k].max(x);
        }
    }
    let half = [0, 1, 2].map(|k| (hi[k] - lo[k]) / 2.0 + 0.002);
    let mid = [0, 1, 2].map(|k| (hi[k] + lo[k]) / 2.0);
    let centre = Vector3::new(cx, cy, 0.0) + dir * mid[0] + side * mid[1] + Vector3::z() * mid[2];
    let rot = UnitQuaternion::from_basis_unchecked(&[dir, side, Vector3::z()]);
    let a = Annotation {
        name: "handle".into(),
        shape: PrimitiveShape::Box { half_extents: half },
        pose: Isometry3::from_parts(Translation3::from(centre), rot),
        role: Role::MustTouch,
        tag: "handle".into(),
    };
    let tol = 1e-4;
    let test = move |p: &Point3<f64>| {
        let d = p.coords - centre;
        (d.dot(&dir).abs() <= half[0] + tol)
            && (d.dot(&side).abs() <= half[1] + tol)
            && (d.z.abs() <= half[2] + tol)
    };
    (a, Box::new(test))
}

#[test]
fn a_must_touch_box_over_the_mugs_handle_is_touched_by_every_kept_grasp() {
    let (m, o) = object("ycb_025_mug");
    let hands = sah(&["right"]);
    let (handle, inside) = mug_handle_box(&m);
    let opts = PlanOptions { candidates: 1500, ..Default::default() };
    let free = run(&o, &hands, &[], opts.clone());
    let missing = free.grasps.iter().filter(|g| !g.contacts.iter().any(|c| inside(&c.point))).count();
    assert!(missing > 0, "every unconstrained grasp touches the handle: the test would prove nothing");
    let r = run(&o, &hands, &[handle], opts);
    assert!(!r.grasps.is_empty(), "no grasp touches the handle");
    for g in &r.grasps {
        assert!(g.contacts.iter().any(|c| inside(&c.point)), "grasp {} has no contact on the handle", g.id);
    }
    println!(
        "handle: {} kept ({missing} of {} unconstrained grasps miss it)",
        r.grasps.len(),
        free.grasps.len()
    );
}

#[test]
fn grasps_tagged_with_a_stable_plane_never_penetrate_its_table() {
    let (_, o) = object("ycb_006_mustard_bottle");
    let hands = sah(&["right"]);
    let r = run(&o, &hands, &[], PlanOptions { candidates: 600, stable_planes: true, ..Default::default() });
    let hand = &hands[0].hand;
    let (mut tagged, mut untagged) = (0, 0);
    for g in &r.grasps {
        let v = both_poses(hand, g);
        for (k, p) in o.stable_planes.iter().enumerate() {
            let deepest = v.iter().map(|x| (x - p.point).dot(&p.normal)).fold(f64::NEG_INFINITY, f64::max);
            if g.stable_planes.contains(&k) {
                tagged += 1;
                assert!(
                    deepest < 0.0,
                    "grasp {} on plane {k} reaches {:.2} mm into the table",
                    g.id,
                    deepest * 1e3
                );
            } else {
                untagged += 1;
            }
        }
        for [a, b] in &g.regrasp_pairs {
            assert!(a < b && g.stable_planes.contains(a) && g.stable_planes.contains(b));
        }
    }
    assert!(tagged > 0 && untagged > 0, "{tagged} tagged, {untagged} not");
    println!("{} planes: {tagged} (grasp, plane) feasible, {untagged} not", o.stable_planes.len());
}

#[test]
fn bimanual_sets_on_the_cracker_box_lie_on_the_two_sides_of_the_middle_plane_and_stop_fingers_there() {
    let (_, o) = object("ycb_003_cracker_box");
    let hands = sah(&["left", "right"]);
    let r = run(&o, &hands, &[], PlanOptions { candidates: 800, bimanual: Some(0), ..Default::default() });
    let plane = &o.middle_planes[0];
    let mut count = [0, 0];
    // Grasps with a finger stopped against the middle plane (within the contact threshold
    // τ = 0.1 mm of it): the plane stops a finger where the other hand's half begins.
    let mut against = 0;
    for (i, g) in r.grasps.iter().enumerate() {
        let hand = &hands[g.hand].hand;
        let sign = match g.half {
            Some(Half::Positive) => 1.0,
            Some(Half::Negative) => -1.0,
            None => panic!("a bimanual grasp without a half"),
        };
        assert_eq!(
            sign > 0.0,
            hand.side == semgrasp_core::grasp::hand::Side::Left,
            "left hands hold the positive half"
        );
        count[usize::from(sign < 0.0)] += 1;
        let gap = hand_vertices(hand, &g.palm_pose, &g.dofs)
            .iter()
            .map(|v| sign * (v - plane.point).dot(&plane.normal))
            .fold(f64::INFINITY, f64::min);
        against += usize::from(gap <= 1e-4);
        for v in both_poses(hand, g) {
            assert!(
                sign * (v - plane.point).dot(&plane.normal) > 0.0,
                "grasp {} crosses the middle plane",
                g.id
            );
        }
        for c in &g.contacts {
            assert!(sign * (c.point - plane.point).dot(&plane.normal) > -1e-9);
        }
        for &j in &g.bimanual_pairs {
            assert!(r.grasps[j].half.is_some() && r.grasps[j].half != g.half && j != i);
        }
    }
    assert!(count[0] > 0 && count[1] > 0, "{count:?}");
    assert!(against > 0, "no kept grasp has a finger stopped at the middle plane");
    println!("{count:?} per half, {against} with a finger against the middle plane");
    let other = |g: &PlannedGrasp| r.grasps.iter().filter(|h| h.half != g.half).count();
    assert!(r.grasps.iter().all(|g| g.bimanual_pairs.len() == other(g)));
}

#[test]
fn the_final_set_is_the_same_for_one_and_two_threads_and_the_events_replay_it() {
    let (_, o) = object("ycb_005_tomato_soup_can");
    let hands = sah(&["right"]);
    let options = PlanOptions { candidates: 256, chunk: 16, seed: 7, max_grasps: 40, ..Default::default() };
    let go = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut live: Vec<u64> = Vec::new();
        let mut removed = 0;
        let problem = Problem { object: &o, hands: &hands, annotations: &[], options: options.clone() };
        let r = pool.install(|| {
            plan(&problem, &CancelToken::new(), |e| match e {
                PlanEvent::Added(g) => live.push(g.id),
                PlanEvent::Removed(id) => {
                    removed += 1;
                    live.retain(|x| *x != id);
                }
                PlanEvent::Progress { .. } => {}
            })
            .unwrap()
        });
        (r, live, removed)
    };
    let (one, _, _) = go(1);
    let (two, live, removed) = go(2);
    let key = |r: &PlanResult| r.grasps.iter().map(|g| (g.id, g.epsilon.to_bits())).collect::<Vec<_>>();
    assert_eq!(key(&one), key(&two));
    assert_eq!(one.grasps.len(), 40);
    let mut live = live;
    live.sort_unstable();
    let mut ids: Vec<u64> = two.grasps.iter().map(|g| g.id).collect();
    ids.sort_unstable();
    assert_eq!(live, ids, "the events replay the final set");
    assert!(removed > 0, "with 40 kept of more found, some were replaced on the way");
}

/// A preshape whose DOF values equal another's (the DLR Hand II's sidecar had `power` equal to
/// `open`) is planned once: the hand with a copy of `open` added gives the grasps of the hand
/// without it, bit for bit, and none names the copy.
#[test]
fn a_preshape_equal_to_another_is_planned_once() {
    let (_, o) = object("ycb_005_tomato_soup_can");
    let plain = sah(&["right"]);
    let mut hand = builtin::load("sah_right", &Default::default()).unwrap();
    let open = hand.preshape("open").unwrap().clone();
    assert_eq!(hand.preshapes[1].name, "open");
    hand.preshapes.insert(2, semgrasp_core::grasp::hand::Preshape { name: "open_again".into(), ..open });
    let doubled = [PlanHand::new(hand).unwrap()];
    let options = PlanOptions { candidates: 240, max_grasps: 30, seed: 5, ..Default::default() };
    let go = |hands: &[PlanHand]| run(&o, hands, &[], options.clone());
    let (a, b) = (go(&plain), go(&doubled));
    let key = |r: &PlanResult| {
        r.grasps.iter().map(|g| (g.preshape.clone(), g.epsilon.to_bits())).collect::<Vec<_>>()
    };
    assert!(!a.grasps.is_empty());
    assert_eq!(key(&a), key(&b));
    assert_eq!(a.candidates, b.candidates);
}

#[test]
fn cancelling_from_another_thread_stops_the_run_early() {
    let (_, o) = object("ycb_006_mustard_bottle");
    let hands = sah(&["right"]);
    let problem = Problem { object: &o, hands: &hands, annotations: &[], options: PlanOptions::default() };
    let token = CancelToken::new();
    let (r, latency) = std::thread::scope(|s| {
        let t = token.clone();
        let canceller = s.spawn(move || {
            std::thread::sleep(std::time::Duration::from_millis(400));
            t.cancel();
            std::time::Instant::now()
        });
        let r = plan(&problem, &token, |_| {}).unwrap();
        let done = std::time::Instant::now();
        (r, done.duration_since(canceller.join().unwrap()))
    });
    assert!(r.cancelled);
    assert!(r.candidates < 2000, "{} candidates", r.candidates);
    assert!(r.stats.rejections.get("cancelled").copied().unwrap_or(0) + r.candidates <= 2000);
    println!(
        "cancelled after {} candidates; returned {:.1} ms after the cancel",
        r.candidates,
        latency.as_secs_f64() * 1e3
    );
}
