//! Bench `grasp_sim`: one grasp candidate (approach, close every finger, collect contacts) for
//! the SAH on the YCB mustard bottle and mug, 16 candidates around each object. Prints the
//! median time per candidate, the mean advancement iterations per time-of-contact query, and
//! the ratio to the same candidates simulated with parry's nonlinear shape cast in the same
//! run. Goals: median under 1 ms on one core, at most 3 iterations per query.
#![allow(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use semgrasp_core::grasp::hand::{Hand, builtin};
use semgrasp_core::grasp::sim::{GraspStart, HandBody, ObjectShape, Scene, SimOptions, TocEngine, simulate};
use semgrasp_core::semantics::{LoadOptions, ObjectModel};
use std::hint::black_box;
use std::time::Instant;

/// Candidates around the object: 8 horizontal approach directions, fingers pointing down or
/// sideways, the finger region aimed at the bounding sphere's centre, 5 cm outside it.
fn candidates(hand: &Hand, object: &ObjectShape) -> Vec<GraspStart> {
    let c = object.sphere.center;
    let pre = hand.preshape("spherical").unwrap().dofs.clone();
    let mut out = Vec::new();
    for k in 0..8 {
        let t = f64::from(k) * std::f64::consts::FRAC_PI_4;
        let out_dir = Vector3::new(t.cos(), t.sin(), 0.0);
        for fingers in [-Vector3::z(), out_dir.cross(&Vector3::z())] {
            let x = -out_dir;
            let y = fingers.cross(&x);
            let rot = UnitQuaternion::from_basis_unchecked(&[x, y, fingers]);
            let palm_at = c + out_dir * (object.sphere.radius + 0.05) - rot * Vector3::new(0.0, 0.0, 0.2);
            let palm = Isometry3::from_parts(Translation3::from(palm_at.coords), rot);
            out.push(GraspStart {
                palm_pose: palm,
                dofs: pre.clone(),
                approach: None,
                spin: None,
                depth: None,
            });
        }
    }
    out
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median seconds per candidate (each timed as the median of `reps` runs), and the mean
/// iterations per query over the candidates.
fn measure(
    hand: &Hand,
    body: &HandBody,
    scene: &Scene,
    starts: &[GraspStart],
    opts: &SimOptions,
    reps: usize,
) -> (f64, f64) {
    let mut times = Vec::new();
    let (mut iterations, mut queries) = (0u64, 0u64);
    for s in starts {
        let mut runs = Vec::new();
        for _ in 0..reps {
            let t = Instant::now();
            let g = black_box(simulate(hand, body, scene, s, opts).unwrap());
            runs.push(t.elapsed().as_secs_f64());
            iterations += u64::from(g.stats.iterations);
            queries += u64::from(g.stats.toc_queries);
        }
        times.push(median(runs));
    }
    (median(times), iterations as f64 / queries.max(1) as f64)
}

fn bench(c: &mut Criterion) {
    let hand = builtin::load("sah_right", &Default::default()).unwrap();
    let body = HandBody::new(&hand).unwrap();
    for name in ["ycb_006_mustard_bottle", "ycb_025_mug"] {
        let path = semgrasp_testdata::require(&format!("objects/{name}/textured.obj"));
        let model =
            ObjectModel::load(&path, &LoadOptions { decode_texture: false, ..Default::default() }).unwrap();
        let scene = Scene::new(ObjectShape::new(&model.mesh).unwrap());
        let starts = candidates(&hand, &scene.object);
        let ours = SimOptions::default();
        let parry = SimOptions { engine: TocEngine::ParryCast, ..Default::default() };
        let mut k = 0;
        c.bench_function(&format!("grasp_sim/sah/{name}/advancement"), |b| {
            b.iter(|| {
                k = (k + 1) % starts.len();
                black_box(simulate(&hand, &body, &scene, &starts[k], &ours).unwrap())
            })
        });
        let (t_ours, ipq) = measure(&hand, &body, &scene, &starts, &ours, 15);
        let (t_parry, ipq_parry) = measure(&hand, &body, &scene, &starts, &parry, 1);
        println!(
            "grasp_sim {name}: median {:.3} ms per candidate (goal < 1 ms), {ipq:.2} iterations per query (goal ≤ 3); \
             parry nonlinear cast {:.2} ms ({ipq_parry:.2} casts per query): ratio {:.1}x",
            t_ours * 1e3,
            t_parry * 1e3,
            t_parry / t_ours
        );
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
