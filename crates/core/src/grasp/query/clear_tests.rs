//! The closing check against brute force: a ball in a finger's path halfway through the
//! closing (touching at neither end) blocks the closing; the same ball shrunk to stay 2 mm off
//! the densely sampled sweep does not.

use super::*;
use crate::grasp::hand::{Side, builtin};
use parry3d_f64::shape::SharedShape;

fn grasp(hand: &Hand) -> StoredGrasp {
    let start = hand.preshapes[0].dofs.clone();
    let dofs: Vec<f64> = hand
        .dofs
        .iter()
        .zip(&start)
        .map(|(d, &q)| (q + 0.8 * d.closing_velocity.signum()).clamp(d.lower, d.upper))
        .collect();
    StoredGrasp {
        rank: 0,
        hand: hand.name.clone(),
        hand_hash: String::new(),
        side: Side::Right,
        half: None,
        preshape: hand.preshapes[0].name.clone(),
        palm_pose: Isometry3::identity(),
        start_pose: Isometry3::identity(),
        start_dofs: start,
        approach: Vector3::z(),
        dofs,
        theta_ref: Vec::new(),
        torques: Vec::new(),
        forces: Vec::new(),
        contacts: Vec::new(),
        epsilon: 0.0,
        epsilon_upper: 0.0,
        volume: 0.0,
        resisted_force: 0.0,
        resisted_torque: 0.0,
        planned_disturbance: 0.0,
        rest: None,
        validation: None,
        plane_grips: Vec::new(),
        stable_planes: Vec::new(),
        regrasp_pairs: Vec::new(),
    }
}

fn ball(center: Point3<f64>, r: f64) -> Obstacle {
    let pose = convert::pose(&Isometry3::translation(center.x, center.y, center.z));
    Obstacle {
        name: "ball".into(),
        shape: SharedShape::ball(r),
        pose,
        sphere: Some(crate::grasp::sim::object::Sphere { center, radius: r }),
    }
}

/// The least distance from `c` to the hand over `steps + 1` closing samples, and at the ends.
fn brute(hand: &Hand, body: &HandBody, g: &StoredGrasp, c: &Point3<f64>, steps: usize) -> (f64, f64) {
    let root = g.palm_pose * hand.palm.inverse();
    let dist = |t: f64| {
        let q: Vec<f64> = g.start_dofs.iter().zip(&g.dofs).map(|(a, b)| a + (b - a) * t).collect();
        let poses = piece_poses(hand, body, &root, &q);
        body.geoms
            .iter()
            .zip(&poses)
            .map(|(geom, p)| {
                let local = p.inverse() * c;
                parry3d_f64::query::PointQuery::distance_to_local_point(
                    &geom.shape,
                    convert::point(&local),
                    true,
                )
            })
            .fold(f64::INFINITY, f64::min)
    };
    let all = (0..=steps).map(|i| dist(i as f64 / steps as f64)).fold(f64::INFINITY, f64::min);
    (all, dist(0.0).min(dist(1.0)))
}

#[test]
fn a_ball_in_a_fingers_path_blocks_the_closing_and_one_2_mm_off_it_does_not() {
    let hand = builtin::load("sah_right", &Default::default()).unwrap_or_else(|e| panic!("{e}"));
    let body = HandBody::new(&hand).unwrap_or_else(|e| panic!("{e}"));
    let g = grasp(&hand);
    let root = g.palm_pose * hand.palm.inverse();
    let swept = sweep(&hand, &body, &g);
    // The piece that moves most: a fingertip. Its centre halfway, pushed 1 cm out sideways.
    let k = (0..swept.len()).max_by(|&a, &b| swept[a].total_cmp(&swept[b])).unwrap_or(0);
    let mid: Vec<f64> = g.start_dofs.iter().zip(&g.dofs).map(|(a, b)| (a + b) / 2.0).collect();
    let at_mid = piece_poses(&hand, &body, &root, &mid)[k] * body.geoms[k].sphere.center;
    // The first of some points about it that lies clear of the sweep, far from both ends.
    let offsets = (1..=10).flat_map(|s| {
        let r = 0.005 * f64::from(s);
        [Vector3::x(), -Vector3::x(), Vector3::y(), -Vector3::y(), Vector3::z(), -Vector3::z()].map(|v| v * r)
    });
    let (c, d, ends) = offsets
        .map(|o| {
            let c = at_mid + o;
            let (d, ends) = brute(&hand, &body, &g, &c, 400);
            (c, d, ends)
        })
        .find(|(_, d, ends)| *d > 3e-3 && *ends > d + 5e-3)
        .unwrap_or_else(|| panic!("no point beside the fingertip's path"));
    // Densely (4000 samples: within 0.05 mm of exact).
    let d = brute(&hand, &body, &g, &c, 4000).0.min(d);
    let prepared = prepare(&hand, &body, &g);
    let check =
        |r: f64| super::check(&hand, &body, &g, &prepared, &Isometry3::identity(), &[ball(c, r)], 1e-4);
    // 0.3 mm into the sweep .
    assert_eq!(check(d + 3e-4).map_err(|b| b.phase), Err(Phase::Closing));
    // 2 mm off it.
    assert_eq!(check(d - 2e-3), Ok(()));
    // Reaching the hand at an end: the grasp (the closed DOFs) or the approach's start (the
    // preshape) is blocked before the closing is looked at.
    let phase = check(ends + 1e-3).map_err(|b| b.phase);
    assert!(matches!(phase, Err(Phase::Grasp | Phase::Approach)), "{phase:?}");
}
