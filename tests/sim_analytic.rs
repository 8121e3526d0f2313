//! Conservative advancement against cases with closed-form answers: a sphere translating
//! straight at a plane, and a box link rotating about its joint onto a plane.
#![allow(
    clippy::unwrap_used,
    clippy::panic,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

mod common;

use common::sim::{box_mesh, one_joint_hand};
use nalgebra::{Isometry3, Point3, Vector3};
use semgrasp_core::grasp::sim::advance::Advancer;
use semgrasp_core::grasp::sim::motion::Motion;
use semgrasp_core::grasp::sim::{HandBody, ObjectShape, Scene, SimOptions};

const TAU: f64 = 1e-4;

fn plate_scene() -> Scene {
    // A 40 × 40 cm plate whose top face is the plane z = 0.
    let mesh = box_mesh(Point3::new(0.0, 0.0, -0.005), Vector3::new(0.2, 0.2, 0.005));
    Scene::new(ObjectShape::new(&mesh).unwrap())
}

#[test]
fn sphere_translating_at_a_plane_needs_one_advancement_step() {
    let hand =
        one_joint_hand("ball", "fixed", [1.0, 0.0, 0.0], (0.0, 0.0), r#"<sphere radius="0.01"/>"#, [0.0; 3]);
    let body = HandBody::new(&hand).unwrap();
    let scene = plate_scene();
    let opts = SimOptions::default();
    for (h, speed) in [(0.05, 1.0), (0.3, 0.01), (0.0125, 7.0)] {
        let root = Isometry3::translation(0.01, -0.02, h);
        let motion = Motion::rigid(&hand, root, vec![], Vector3::new(0.0, 0.0, -speed), None, 1.0 / speed);
        let mut adv = Advancer::new(&hand, &body, &scene, &opts);
        let toc = adv.time_of_contact(&motion, &[1], &[]);
        // The hull's lowest vertex, from the hull itself.
        let lowest = body.geoms[0].points.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
        let expected = (h + lowest - 0.5 * TAU) / speed;
        assert_eq!(toc.iterations, 2, "h {h}: one step, then the round that finds the contact");
        assert_eq!(toc.touches.len(), 1);
        assert!((toc.time - expected).abs() * speed < 1e-6, "h {h}: {} vs {expected}", toc.time);
    }
}

/// Height above z = 0 of the lowest corner of a box spanning x ∈ [0, l], z ∈ [−t/2, t/2],
/// rotated by θ about the y axis through (0, 0, h).
fn corner_height(h: f64, l: f64, t: f64, theta: f64) -> f64 {
    h - l * theta.sin() - 0.5 * t * theta.cos()
}

#[test]
fn box_link_rotating_onto_a_plane_converges_within_the_derived_step_count() {
    let (l, w, t) = (0.08, 0.02, 0.01);
    let scene = plate_scene();
    let opts = SimOptions::default();
    for h in [0.02, 0.05, 0.075] {
        let geometry = format!(r#"<box size="{l} {w} {t}"/>"#);
        let hand =
            one_joint_hand("rod", "revolute", [0.0, 1.0, 0.0], (-0.5, 1.5), &geometry, [0.5 * l, 0.0, 0.0]);
        let body = HandBody::new(&hand).unwrap();
        let root = Isometry3::translation(0.0, 0.0, h);
        let motion = Motion::closing(&hand, root, vec![0.0], vec![1.0]);
        let mut adv = Advancer::new(&hand, &body, &scene, &opts);
        let toc = adv.time_of_contact(&motion, &[1], &[]);
        // Contact angle from the closed form, by bisection.
        let (mut lo, mut hi) = (0.0, 1.5);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if corner_height(h, l, t, mid) > 0.0 { lo = mid } else { hi = mid }
        }
        let gap = corner_height(h, l, t, toc.time);
        assert!(toc.time <= lo, "h {h}: passed the contact angle {lo}: {}", toc.time);
        assert!(gap < TAU && gap > 0.5 * TAU - 1e-6, "h {h}: gap {gap} at the contact");
        // The derived bound: every step is at least the one the plain speed bound μ = ω·R
        // allows (R: the far corner's distance from the axis), and that map is monotone, so
        // iterating it on the closed-form gap counts steps the advancement cannot exceed.
        let reach = (l * l + 0.25 * w * w + 0.25 * t * t).sqrt();
        let (mut theta, mut steps) = (0.0, 0);
        while corner_height(h, l, t, theta) >= TAU {
            theta += (corner_height(h, l, t, theta) - 0.5 * TAU) / reach;
            steps += 1;
        }
        println!("h {h}: {} steps, {steps} allowed by the speed bound", toc.iterations - 1);
        assert!(toc.iterations - 1 <= steps, "h {h}: {} steps, the bound allows {steps}", toc.iterations - 1);
        // A one-joint motion is a planar chain: each hull vertex's plane-crossing time is
        // exact, and the plate is flat, so one step lands within the threshold.
        assert_eq!(toc.iterations, 2, "h {h}: one step, then the round that finds the contact");
    }
}
