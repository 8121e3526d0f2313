//! Bench `store`: writing 600 grasps of the SAH on the YCB soup can into the object database
//! (one transaction, file on disk), and the robot's query over those 600 grasps with 10
//! obstacles (the 10 best answers, with their forces), in-process. Goals: under 50 ms and under 10 ms.
#![allow(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Isometry3, Vector3};
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::planner::{CancelToken, PlanHand, PlanObject, PlanOptions, Problem, plan};
use semgrasp_core::grasp::query::{Query, answer};
use semgrasp_core::grasp::sim::{HandBody, Obstacle};
use semgrasp_core::grasp::superquadric::DecomposeOptions;
use semgrasp_core::semantics::primitive::PrimitiveShape;
use semgrasp_core::semantics::{LoadOptions, ObjectModel};
use semgrasp_store::Store;
use semgrasp_store::grasps::NewRun;
use std::hint::black_box;
use std::time::Instant;

fn bench(c: &mut Criterion) {
    let path = semgrasp_testdata::require("objects/ycb_005_tomato_soup_can/textured.obj");
    let m = ObjectModel::load(&path, &LoadOptions { decode_texture: false, ..Default::default() }).unwrap();
    let po = PlanObject::new("can", &m, &DecomposeOptions::default()).unwrap();
    let hands: Vec<PlanHand> = ["sah_left", "sah_right"]
        .iter()
        .map(|n| PlanHand::new(builtin::load(n, &Default::default()).unwrap()).unwrap())
        .collect();
    let problem = Problem { object: &po, hands: &hands, annotations: &[], options: PlanOptions::default() };
    let r = plan(&problem, &CancelToken::new(), |_| {}).unwrap();
    let mut grasps = r.grasps.clone();
    while grasps.len() < 600 {
        grasps.extend(r.grasps.iter().take(600 - grasps.len()).cloned());
    }
    let dir = std::env::temp_dir().join(format!("semgrasp-bench-store-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let db = dir.join("bench.db");
    let mut store = Store::open(&db).unwrap();
    store.add_object("can", &m, &path, None, &[]).unwrap();
    let run = NewRun {
        params: serde_json::json!({}),
        seed: 1,
        constraints: serde_json::json!({}),
        started: 0.0,
        seconds: r.seconds,
        candidates: r.candidates,
        force_closure: r.force_closure,
        stats: serde_json::json!({}),
    };
    let refs: Vec<&semgrasp_core::grasp::hand::Hand> = hands.iter().map(|h| h.hand.as_ref()).collect();
    c.bench_function("store/write_600_grasps", |b| {
        b.iter(|| black_box(store.replace_grasps("can", &run, &refs, &grasps).unwrap()))
    });
    let t = Instant::now();
    let n = 10;
    for _ in 0..n {
        store.replace_grasps("can", &run, &refs, &grasps).unwrap();
    }
    let write = t.elapsed().as_secs_f64() / f64::from(n);
    let (_, stored) = store.grasps("can").unwrap().unwrap();
    let loaded: Vec<_> = hands.iter().map(|h| ((*h.hand).clone(), HandBody::new(&h.hand).unwrap())).collect();
    // Ten boxes around the can, 12–25 cm from its axis.
    let com = m.properties.center_of_mass;
    let obstacles: Vec<Obstacle> = (0..10)
        .map(|k| {
            let a = f64::from(k) * std::f64::consts::TAU / 10.0;
            let d = 0.12 + 0.013 * f64::from(k);
            let at = com.coords + Vector3::new(a.cos() * d, a.sin() * d, 0.0);
            Obstacle::primitive(
                &format!("box {k}"),
                &PrimitiveShape::Box { half_extents: [0.02, 0.02, 0.1] },
                &Isometry3::translation(at.x, at.y, at.z),
            )
            .unwrap()
        })
        .collect();
    let q = Query {
        pose: Isometry3::identity(),
        obstacles: &obstacles,
        table: None,
        plane: None,
        avoid: Vec::new(),
        touch: Vec::new(),
        place: None,
        regrasp: None,
        hand: None,
        side: None,
        limit: 10,
        validated: false,
        explain: false,
        gravity: Vector3::new(0.0, 0.0, -9.81),
        mass: m.properties.mass,
        center_of_mass: com,
        friction: 0.8,
        threshold: 1e-4,
    };
    c.bench_function("store/query_600_grasps_10_obstacles", |b| {
        b.iter(|| black_box(answer(&q, &stored, &loaded)))
    });
    let t = Instant::now();
    let mut free = 0;
    for _ in 0..n {
        free = answer(&q, &stored, &loaded).len();
    }
    let query = t.elapsed().as_secs_f64() / f64::from(n);
    println!(
        "store: writing {} grasps {:.1} ms (goal < 50 ms); query over {} grasps with 10 obstacles {:.1} ms \
         (goal < 10 ms), {free} free",
        grasps.len(),
        write * 1e3,
        stored.len(),
        query * 1e3
    );
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(10).measurement_time(std::time::Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
