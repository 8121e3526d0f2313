//! Conservative advancement against references: a brute-force, finely sampled distance along
//! hundreds of random finger motions, and parry's nonlinear shape cast for single-joint motions.
#![allow(
    clippy::unwrap_used,
    clippy::panic,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

mod common;

use common::Rng;
use common::sim::{link_clearance_below, ycb};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use semgrasp_core::grasp::hand::Hand;
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::sim::advance::Advancer;
use semgrasp_core::grasp::sim::motion::Motion;
use semgrasp_core::grasp::sim::{HandBody, ObjectShape, Scene, SimOptions, cast};

const TAU: f64 = 1e-4;

/// Distance of the moving links to the object at motion time `s`, resolved below 2τ.
fn gap_at(hand: &Hand, body: &HandBody, object: &ObjectShape, m: &Motion, links: &[usize], s: f64) -> f64 {
    let (mut q, mut poses) = (Vec::new(), Vec::new());
    m.poses_at(hand, s, &mut q, &mut poses);
    link_clearance_below(body, object, &poses, links, 2.0 * TAU)
}

/// A random hand placement near the object (palm facing its centre from a random side, at
/// 2–9 cm from its bounding sphere) with random DOFs, clear of it.
fn random_start(
    rng: &mut Rng,
    hand: &Hand,
    body: &HandBody,
    object: &ObjectShape,
) -> Option<(Isometry3<f64>, Vec<f64>)> {
    let c = object.sphere.center;
    let dir = rng.unit();
    let approach = -dir;
    let side = dir.cross(&rng.unit()).normalize();
    let rot = UnitQuaternion::from_basis_unchecked(&[approach, side, approach.cross(&side)]);
    let back = object.sphere.radius * 0.6 + 0.02 + 0.07 * rng.next();
    let palm = Isometry3::from_parts(
        Translation3::from(c.coords + dir * back - rot * Vector3::new(0.0, 0.0, 0.12 + 0.1 * rng.next())),
        rot,
    );
    let root = palm * hand.palm.inverse();
    let q: Vec<f64> = hand.dofs.iter().map(|d| d.lower + (d.upper - d.lower) * 0.6 * rng.next()).collect();
    let poses: Vec<Isometry3<f64>> =
        semgrasp_core::grasp::hand::kinematics::link_poses(hand, &q).into_iter().map(|p| root * p).collect();
    let all: Vec<usize> = (0..hand.links.len()).collect();
    (link_clearance_below(body, object, &poses, &all, 2.0 * TAU) >= 2.0 * TAU).then_some((root, q))
}

#[test]
fn advancement_matches_a_sampled_reference_on_random_finger_motions() {
    let hand = builtin::load("sah_right", &Default::default()).unwrap();
    let body = HandBody::new(&hand).unwrap();
    let opts = SimOptions::default();
    let mut rng = Rng(7);
    let (mut motions, mut contacts, mut iterations) = (0, 0, 0);
    for name in ["ycb_005_tomato_soup_can", "ycb_025_mug"] {
        let scene = Scene::new(ObjectShape::new(&ycb(name)).unwrap());
        let mut tried = 0;
        while motions < if name == "ycb_025_mug" { 220 } else { 110 } && tried < 2000 {
            tried += 1;
            let Some((root, q)) = random_start(&mut rng, &hand, &body, &scene.object) else { continue };
            let group = &body.groups[(rng.next() * body.groups.len() as f64) as usize % body.groups.len()];
            let mut qdot = vec![0.0; q.len()];
            for &d in &group.dofs {
                if rng.next() < 0.8 {
                    qdot[d] = hand.dofs[d].closing_velocity * (0.3 + 1.4 * rng.next());
                }
            }
            let moving: Vec<usize> = (0..hand.links.len())
                .filter(|&l| {
                    body.link_dofs[l].iter().any(|&d| qdot[d] != 0.0) && !body.link_geoms[l].is_empty()
                })
                .collect();
            if moving.is_empty() {
                continue;
            }
            let m = Motion::closing(&hand, root, q, qdot);
            let toc = Advancer::new(&hand, &body, &scene, &opts).time_of_contact(&m, &moving, &[]);
            assert!(!toc.stalled);
            motions += 1;
            iterations += toc.iterations;
            // No sample before the reported time comes within τ/2 (nothing is passed over),
            // and the reported contact is real: within τ.
            let n = 400;
            for k in 0..=n {
                let s = toc.time * f64::from(k) / f64::from(n);
                let d = gap_at(&hand, &body, &scene.object, &m, &moving, s);
                assert!(
                    d >= 0.5 * TAU - 1e-9,
                    "{name} motion {motions}: gap {d} at s = {s} before the contact time {}",
                    toc.time
                );
            }
            if !toc.touches.is_empty() {
                contacts += 1;
                let d = gap_at(&hand, &body, &scene.object, &m, &moving, toc.time);
                assert!(d < TAU, "{name} motion {motions}: reported contact has gap {d}");
            }
        }
    }
    println!(
        "{motions} motions, {contacts} contacts, {:.2} iterations per query",
        f64::from(iterations) / f64::from(motions)
    );
    assert!(motions >= 200 && contacts >= 100, "{motions} motions, {contacts} with contact");
}

#[test]
fn advancement_agrees_with_parry_nonlinear_cast_for_single_joint_motions() {
    let hand = builtin::load("sah_right", &Default::default()).unwrap();
    let body = HandBody::new(&hand).unwrap();
    let opts = SimOptions::default();
    let scene = Scene::new(ObjectShape::new(&ycb("ycb_006_mustard_bottle")).unwrap());
    let mut rng = Rng(11);
    let mut compared = 0;
    for _ in 0..400 {
        let Some((root, q)) = random_start(&mut rng, &hand, &body, &scene.object) else { continue };
        // One proximal flexion joint: every link it moves turns rigidly about its axis, the
        // motion parry's cast models exactly.
        let finger = (rng.next() * 4.0) as usize % 4;
        let dof = hand.dof_index(&format!("{}_proximal", hand.fingers[finger].name)).unwrap();
        let mut qdot = vec![0.0; q.len()];
        qdot[dof] = hand.dofs[dof].closing_velocity;
        let moving: Vec<usize> =
            body.dof_links[dof].iter().copied().filter(|&l| !body.link_geoms[l].is_empty()).collect();
        let m = Motion::closing(&hand, root, q, qdot);
        let ours = Advancer::new(&hand, &body, &scene, &opts).time_of_contact(&m, &moving, &[]);
        let theirs = cast::time_of_contact(&hand, &body, &scene, &m, &moving, &[]);
        assert_eq!(ours.touches.is_empty(), theirs.touches.is_empty(), "one finds a contact, the other not");
        if ours.touches.is_empty() {
            continue;
        }
        compared += 1;
        assert!(
            ours.time <= theirs.time + 1e-9,
            "advancement passed parry's contact: {} vs {}",
            ours.time,
            theirs.time
        );
        let d = gap_at(&hand, &body, &scene.object, &m, &moving, ours.time);
        assert!(d < TAU, "gap {d} at our contact");
        let dp = gap_at(&hand, &body, &scene.object, &m, &moving, theirs.time);
        assert!(dp < TAU, "gap {dp} at parry's contact");
    }
    assert!(compared >= 40, "only {compared} motions reached the bottle");
}
