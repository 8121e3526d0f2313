//! Bench `hands`: every built-in hand on the YCB mustard bottle (1,000 candidates, at most 50
//! kept, seed 3, one worker thread): CPU ms per candidate, advancement iterations per query,
//! force-closure yield and starts in collision; then the DLR Hand II on GraspIt!'s own flask
//! (500 candidates, one thread) against GraspIt! itself, 42–51 ms per candidate for the same pair
//! on the project's 2-core VM (issue 20; the midpoint 46.5 ms is the ratio's baseline).
//! Goals: ≤ 2 ms per candidate and ≤ 3.5 iterations per query for every hand; the DLR × flask
//! ≤ 1 ms per candidate (≥ 40× GraspIt!). A Criterion group times 64 candidates of the Franka
//! (a gripper: antipodal candidates, compliant centring) for its statistics.
#![allow(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use criterion::{Criterion, criterion_group, criterion_main};
use semgrasp_core::grasp::hand::{HandPath, builtin};
use semgrasp_core::grasp::planner::{
    CancelToken, PlanHand, PlanObject, PlanOptions, PlanResult, Problem, plan,
};
use semgrasp_core::grasp::superquadric::DecomposeOptions;
use semgrasp_core::semantics::{LoadOptions, ObjectModel};
use std::hint::black_box;

/// GraspIt!'s DLR Hand II × flask, ms per candidate on the project's VM (issue 20: 42–51).
const GRASPIT_DLR_FLASK_MS: f64 = 46.5;

fn object(rel: &str) -> PlanObject {
    let path = semgrasp_testdata::require(rel);
    let m = ObjectModel::load(&path, &LoadOptions { decode_texture: false, ..Default::default() }).unwrap();
    PlanObject::new(rel, &m, &DecomposeOptions::default()).unwrap()
}

fn run(object: &PlanObject, hand: &PlanHand, options: PlanOptions) -> PlanResult {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let hands = std::slice::from_ref(hand);
    let problem = Problem { object, hands, annotations: &[], options };
    pool.install(|| plan(&problem, &CancelToken::new(), |_| {}).unwrap())
}

fn bench(c: &mut Criterion) {
    let mustard = object("objects/ycb_006_mustard_bottle/textured.obj");
    let options = PlanOptions { candidates: 1000, max_grasps: 50, seed: 3, ..Default::default() };
    let mut franka = None;
    for a in builtin::available(&HandPath::from_env()).unwrap() {
        let Ok(_) = a.hand else {
            println!("hands {}: not on the hand search path, skipped", a.name);
            continue;
        };
        let hand = PlanHand::new(builtin::load(&a.name, &Default::default()).unwrap()).unwrap();
        let r = run(&mustard, &hand, options.clone());
        let collide = r.stats.rejections.get("starts_in_collision").copied().unwrap_or(0);
        println!(
            "hands {:18} mustard: {:.2} ms per candidate (goal ≤ 2), {:.2} iterations per query (goal ≤ 3.5), \
             force closure {} of {} ({:.1} %), {} kept, starts in collision {:.1} %",
            a.name,
            r.stats.per_candidate_ms,
            r.stats.ca_iterations_mean,
            r.force_closure,
            r.candidates,
            100.0 * r.force_closure as f64 / r.candidates.max(1) as f64,
            r.grasps.len(),
            100.0 * collide as f64 / r.candidates.max(1) as f64,
        );
        if a.name == "franka_hand" {
            franka = Some(hand);
        }
    }
    if let Ok(dlr) = builtin::load("dlr_hand_ii", &Default::default()) {
        let flask = object("objects/graspit_flask/flask.xml");
        let hand = PlanHand::new(dlr).unwrap();
        let r = run(&flask, &hand, PlanOptions { candidates: 500, seed: 3, ..Default::default() });
        println!(
            "hands dlr_hand_ii flask: {:.2} ms per candidate (goal ≤ 1), GraspIt! {GRASPIT_DLR_FLASK_MS} ms: \
             ratio {:.1}x (goal ≥ 40), {:.2} iterations per query, force closure {} of {}",
            r.stats.per_candidate_ms,
            GRASPIT_DLR_FLASK_MS / r.stats.per_candidate_ms,
            r.stats.ca_iterations_mean,
            r.force_closure,
            r.candidates,
        );
    }
    if let Some(hand) = franka {
        let small = PlanOptions { candidates: 64, seed: 3, ..Default::default() };
        c.bench_function("hands/mustard/franka_hand/64_candidates", |b| {
            b.iter(|| black_box(run(&mustard, &hand, small.clone())))
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10);
    targets = bench
}
criterion_main!(benches);
