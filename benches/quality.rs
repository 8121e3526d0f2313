//! Benches `quality`: epsilon for 4 contacts × 8 edges and 12 × 8 (hull-free method vs the
//! qhull reference, measured in the same run), the hull-free force-closure test and the
//! optimal-force SOCP for 4 and 12 contacts, each with its ratio to the qhull epsilon.
//! Goals: under 0.1 ms for 4 × 8, under 1 ms for 12 × 8.
#![allow(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

#[path = "../tests/common/qhull_ref.rs"]
mod qhull_ref;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Point3, Vector3, Vector6};
use semgrasp_core::grasp::analysis::forces::{ConeForm, ForceProblem, Objective, closure_margin, solve};
use semgrasp_core::grasp::analysis::{Contact, ContactModel, WrenchSpace, epsilon};
use std::hint::black_box;
use std::time::Instant;

/// Force-closure grasps of k contacts around a sphere (deterministic).
fn grasp(k: usize) -> Vec<Contact> {
    (0..k)
        .map(|i| {
            let t = i as f64 * 2.399963; // golden angle
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / k as f64;
            let r = (1.0 - z * z).sqrt();
            let d = Vector3::new(r * t.cos(), r * t.sin(), z);
            let n = -(d + Vector3::new(0.1 * t.sin(), 0.1 * t.cos(), 0.05)).normalize();
            let p = d * 0.04;
            Contact::new([p.x, p.y, p.z], [n.x, n.y, n.z], "c").unwrap()
        })
        .collect()
}

fn pinch_problem(contacts: &[Contact]) -> ForceProblem<'_> {
    ForceProblem {
        contacts,
        center_of_mass: Point3::origin(),
        friction: 0.5,
        model: ContactModel::Point,
        torsional_friction: 0.0,
        external: Vector6::new(0.0, 0.0, -0.5 * 9.81, 0.0, 0.0, 0.0),
        min_normal_force: 0.0,
        max_normal_force: 100.0,
        torque_rows: Vec::new(),
        objective: Objective::MinTotalNormal,
    }
}

fn mean_seconds(n: usize, mut f: impl FnMut()) -> f64 {
    let t = Instant::now();
    for _ in 0..n {
        f();
    }
    t.elapsed().as_secs_f64() / n as f64
}

fn bench(c: &mut Criterion) {
    let space = WrenchSpace {
        center_of_mass: Point3::origin(),
        torque_radius: 0.05,
        friction: 0.5,
        cone_edges: 8,
        model: ContactModel::Point,
        torsional_friction: 0.0,
    };
    let mut g = c.benchmark_group("quality");
    for k in [4usize, 12] {
        let contacts = grasp(k);
        let w: Vec<Vector6<f64>> = space.wrenches(&contacts);
        let (e, r) = (epsilon(&w).unwrap().epsilon, qhull_ref::epsilon_qhull(&w));
        assert!(e > 0.0 && (e - r).abs() <= 1e-9 + 1e-7 * e, "{k} contacts: {e} vs {r}");
        g.bench_function(format!("epsilon_fast_{k}x8"), |b| {
            b.iter(|| black_box(epsilon(black_box(&w)).unwrap()))
        });
        g.bench_function(format!("epsilon_qhull_{k}x8"), |b| {
            b.iter(|| black_box(qhull_ref::epsilon_qhull(black_box(&w))))
        });
        g.bench_function(format!("force_closure_{k}"), |b| {
            b.iter(|| black_box(closure_margin(&contacts, Point3::origin(), 0.5)))
        });
        let p = pinch_problem(&contacts);
        g.bench_function(format!("forces_socp_{k}"), |b| {
            b.iter(|| black_box(solve(&p, ConeForm::SecondOrder)))
        });
    }
    g.finish();
    for k in [4usize, 12] {
        let contacts = grasp(k);
        let w = space.wrenches(&contacts);
        let n = if k == 4 { 4000 } else { 400 };
        let fast = mean_seconds(n, || {
            black_box(epsilon(&w).unwrap());
        });
        let hull = mean_seconds(n / 4, || {
            black_box(qhull_ref::epsilon_qhull(&w));
        });
        let fc = mean_seconds(n / 4, || {
            black_box(closure_margin(&contacts, Point3::origin(), 0.5));
        });
        let p = pinch_problem(&contacts);
        let forces = mean_seconds(n / 4, || {
            black_box(solve(&p, ConeForm::SecondOrder));
        });
        let goal = if k == 4 { 1e-4 } else { 1e-3 };
        println!(
            "quality {k}x8: epsilon fast {:.1} µs (goal {:.0} µs: {:.2}x), qhull {:.1} µs (fast/qhull {:.3}); force closure {:.1} µs ({:.2}x qhull); forces SOCP {:.1} µs ({:.2}x qhull)",
            fast * 1e6,
            goal * 1e6,
            fast / goal,
            hull * 1e6,
            fast / hull,
            fc * 1e6,
            fc / hull,
            forces * 1e6,
            forces / hull
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
