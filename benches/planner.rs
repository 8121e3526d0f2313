//! Bench `planner`: the SAH planner on the YCB mustard bottle with a fixed budget of 2,000
//! candidates per hand. Prints candidates per second per core (one worker thread, the median
//! of 5 runs), the force-closure yield, the time to the first and to the 300th force-closure
//! grasp, the same on all cores, a full object (both hands, stable planes and their pairs) on
//! all cores, the cancellation latency, and the superquadric decomposition time per object.
//! Goals: ≥ 1,000 candidates/s per core; a full object under 10 s on two cores; decomposition
//! under 50 ms. Baseline: GraspIt!'s published ~20 candidates/s per core (not measured here).
#![allow(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use criterion::{Criterion, criterion_group, criterion_main};
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::planner::{
    CancelToken, PlanHand, PlanObject, PlanOptions, PlanResult, Problem, plan,
};
use semgrasp_core::grasp::superquadric::{DecomposeOptions, decompose_mesh};
use semgrasp_core::semantics::{LoadOptions, ObjectModel};
use std::hint::black_box;
use std::time::Instant;

const GRASPIT_PER_CORE: f64 = 20.0;

fn model(name: &str) -> ObjectModel {
    let path = semgrasp_testdata::require(&format!("objects/{name}/textured.obj"));
    ObjectModel::load(&path, &LoadOptions { decode_texture: false, ..Default::default() }).unwrap()
}

fn hands(sides: &[&str]) -> Vec<PlanHand> {
    sides
        .iter()
        .map(|s| PlanHand::new(builtin::load(&format!("sah_{s}"), &Default::default()).unwrap()).unwrap())
        .collect()
}

fn run(threads: usize, object: &PlanObject, hands: &[PlanHand], options: PlanOptions) -> PlanResult {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let problem = Problem { object, hands, annotations: &[], options };
    pool.install(|| plan(&problem, &CancelToken::new(), |_| {}).unwrap())
}

fn report(label: &str, threads: usize, r: &PlanResult) {
    let per_core = r.candidates as f64 / r.seconds / threads as f64;
    println!(
        "planner {label}: {} candidates in {:.2} s on {threads} thread(s): {per_core:.0} candidates/s per core \
         (goal ≥ 1000; GraspIt! ~{GRASPIT_PER_CORE:.0}: ratio {:.1}x), {:.2} ms CPU per candidate, \
         force-closure yield {:.1} % ({}), {} kept, first after {:.3} s, 300th after {}",
        r.candidates,
        r.seconds,
        per_core / GRASPIT_PER_CORE,
        r.stats.per_candidate_ms,
        100.0 * r.force_closure as f64 / r.candidates.max(1) as f64,
        r.force_closure,
        r.grasps.len(),
        r.stats.first_grasp_seconds.unwrap_or(f64::NAN),
        r.stats.grasp_300_seconds.map_or("never".to_string(), |s| format!("{s:.2} s")),
    );
}

fn bench(c: &mut Criterion) {
    let cores = std::thread::available_parallelism().map_or(2, |n| n.get());
    for name in ["ycb_003_cracker_box", "ycb_005_tomato_soup_can", "ycb_006_mustard_bottle", "ycb_025_mug"] {
        let m = model(name);
        // The median of 5 runs: single runs on a shared two-core machine vary by ±20 %.
        let mut times = Vec::new();
        let mut d = None;
        for _ in 0..5 {
            let t = Instant::now();
            d = Some(decompose_mesh(&m.mesh, &DecomposeOptions::default()).unwrap());
            times.push(t.elapsed().as_secs_f64());
        }
        times.sort_by(f64::total_cmp);
        let d = d.unwrap();
        println!(
            "planner decomposition {name}: median {:.1} ms of 5 runs (min {:.1}, max {:.1}) on {cores} threads \
             (goal < 50 ms), {} parts, error {:.2} mm",
            times[2] * 1e3,
            times[0] * 1e3,
            times[4] * 1e3,
            d.parts.len(),
            d.error * 1e3
        );
    }
    let m = model("ycb_006_mustard_bottle");
    let object = PlanObject::new("mustard", &m, &DecomposeOptions::default()).unwrap();
    let right = hands(&["right"]);
    let both = hands(&["left", "right"]);
    let small = PlanOptions { candidates: 64, ..Default::default() };
    c.bench_function("planner/mustard/sah_right/64_candidates", |b| {
        b.iter(|| black_box(run(1, &object, &right, small.clone())))
    });
    let budget = PlanOptions { candidates: 2000, ..Default::default() };
    // One worker thread: the median of 5 runs (the same grasps each time; single runs on a
    // shared two-core machine vary by ±10 %).
    let mut runs: Vec<PlanResult> = (0..5).map(|_| run(1, &object, &right, budget.clone())).collect();
    runs.sort_by(|a, b| a.seconds.total_cmp(&b.seconds));
    let rate = |r: &PlanResult| r.candidates as f64 / r.seconds;
    report("mustard sah_right, 1 thread, median of 5 runs", 1, &runs[2]);
    println!(
        "planner 1 thread: {:.0} candidates/s per core, median of 5 runs (min {:.0}, max {:.0}; goal ≥ 1000)",
        rate(&runs[2]),
        rate(&runs[4]),
        rate(&runs[0])
    );
    report(
        &format!("mustard sah_right, {cores} threads"),
        cores,
        &run(cores, &object, &right, budget.clone()),
    );
    let full = PlanOptions { stable_planes: true, ..budget };
    let r = run(cores, &object, &both, full);
    report(&format!("mustard full object (both hands, stable planes and pairs), {cores} threads"), cores, &r);
    println!(
        "planner full object: {:.2} s on {cores} threads (goal < 10 s on two cores), {} stable planes, {} regrasp pairs",
        r.seconds,
        object.stable_planes.len(),
        r.grasps.iter().map(|g| g.regrasp_pairs.len()).sum::<usize>()
    );
    // Cancellation latency: cancel from another thread mid-run.
    let problem =
        Problem { object: &object, hands: &right, annotations: &[], options: PlanOptions::default() };
    let mut worst = 0.0f64;
    for delay in [150u64, 400, 700] {
        let token = CancelToken::new();
        let lat = std::thread::scope(|s| {
            let t = token.clone();
            let h = s.spawn(move || {
                std::thread::sleep(std::time::Duration::from_millis(delay));
                t.cancel();
                Instant::now()
            });
            plan(&problem, &token, |_| {}).unwrap();
            let end = Instant::now();
            end.duration_since(h.join().unwrap()).as_secs_f64()
        });
        worst = worst.max(lat);
    }
    println!("planner cancellation: worst {:.1} ms from cancel to return (goal < 50 ms)", worst * 1e3);
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(5));
    targets = bench
}
criterion_main!(benches);
