//! Bench `hand_fk`: forward kinematics (all link poses) of the SAH for one DOF vector.
//! Goal: under 2 µs.
#![allow(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use criterion::{Criterion, criterion_group, criterion_main};
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::hand::kinematics::{link_poses_into, point_jacobian};
use semgrasp_core::grasp::hand::urdf::UrdfOptions;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let hand = builtin::load("sah_right", &UrdfOptions { meshes: false }).unwrap();
    let q: Vec<f64> = hand.preshape("precision").unwrap().dofs.clone();
    let mut poses = Vec::with_capacity(hand.links.len());
    let mut g = c.benchmark_group("hand_fk");
    g.bench_function("sah_all_link_poses", |b| {
        b.iter(|| {
            link_poses_into(&hand, black_box(&q), &mut poses);
            black_box(&poses);
        })
    });
    link_poses_into(&hand, &q, &mut poses);
    let tip = hand.fingers[1].tip_link;
    let p = poses[tip] * nalgebra::Point3::origin();
    g.bench_function("sah_fingertip_jacobian", |b| {
        b.iter(|| black_box(point_jacobian(&hand, &poses, tip, black_box(&p))))
    });
    g.finish();
    // One timed figure for the closing note: mean over many calls.
    let n = 200_000;
    let t = std::time::Instant::now();
    for _ in 0..n {
        link_poses_into(&hand, black_box(&q), &mut poses);
        black_box(&poses);
    }
    let us = t.elapsed().as_secs_f64() / n as f64 * 1e6;
    println!(
        "hand_fk SAH ({} links, {} joints): {us:.3} µs per FK (goal 2 µs: {:.2}x of goal)",
        hand.links.len(),
        hand.joints.len(),
        us / 2.0
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
