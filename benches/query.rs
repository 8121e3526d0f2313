//! Bench `query`: the robot's question over 1000 stored grasps (the SAH right on the YCB soup
//! can, planned for its resting poses, repeated to 1000) with 20 box obstacles around the can
//! and the table of its resting pose, for every stable plane × 4 yaws × 4 obstacle layouts,
//! the 10 best answers with their grips under world gravity. Each query is timed with its
//! phases (select, task tags, clear: approach + closing + grasp, grip), cold (a grasp set
//! loaded for the query alone, as `semgrasp query` does) and warm (one set kept, as a robot
//! that loads its grasps once; its hands at the grasps and its grips per gravity are kept).
//! Goal: p99 ≤ 10 ms. The baseline in the same run: the same queries cold without table and
//! obstacles (select and the grips only).
//!
//! `SEMGRASP_QUERY_SLOW=1` prints every warm query over 10 ms with its phases;
//! `SEMGRASP_QUERY_LOOP=N` runs N rounds of warm queries and stops (for a profiler).
#![allow(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::planner::{CancelToken, PlanHand, PlanObject, PlanOptions, Problem, plan};
use semgrasp_core::grasp::query::{GraspSet, Phases, Query, answer_set};
use semgrasp_core::grasp::sim::{HandBody, Obstacle};
use semgrasp_core::grasp::superquadric::DecomposeOptions;
use semgrasp_core::semantics::primitive::PrimitiveShape;
use semgrasp_core::semantics::{LoadOptions, ObjectModel};
use semgrasp_store::Store;
use semgrasp_store::grasps::NewRun;
use std::hint::black_box;
use std::time::{Duration, Instant};

const GRASPS: usize = 1000;
const OBSTACLES: usize = 20;

/// The object's pose resting on plane `normal`/`point` at the world origin, turned by `yaw`.
fn resting(normal: Vector3<f64>, point: Point3<f64>, yaw: f64) -> Isometry3<f64> {
    let r1 = UnitQuaternion::rotation_between(&normal, &-Vector3::z())
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
    let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw) * r1;
    Isometry3::from_parts(Translation3::from(-(r * point.coords)), r)
}

/// 20 boxes on the table around the origin, 12–32 cm out, layout `l` turning the ring.
fn layout(l: usize) -> Vec<Obstacle> {
    (0..OBSTACLES)
        .map(|k| {
            let a = (k as f64 + 0.37 * l as f64) * std::f64::consts::TAU / OBSTACLES as f64;
            let d = 0.12 + 0.01 * ((k * 7 + l * 3) % 21) as f64;
            Obstacle::primitive(
                &format!("box {k}"),
                &PrimitiveShape::Box { half_extents: [0.02, 0.03, 0.05 + 0.01 * (k % 5) as f64] },
                &Isometry3::translation(a.cos() * d, a.sin() * d, 0.05),
            )
            .unwrap()
        })
        .collect()
}

fn percentile(sorted: &[Duration], p: f64) -> f64 {
    let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
    sorted[i].as_secs_f64() * 1e3
}

fn bench(c: &mut Criterion) {
    let path = semgrasp_testdata::require("objects/ycb_005_tomato_soup_can/textured.obj");
    let m = ObjectModel::load(&path, &LoadOptions { decode_texture: false, ..Default::default() }).unwrap();
    let po = PlanObject::new("can", &m, &DecomposeOptions::default()).unwrap();
    let hands = vec![PlanHand::new(builtin::load("sah_right", &Default::default()).unwrap()).unwrap()];
    let options = PlanOptions { stable_planes: true, seed: 3, ..Default::default() };
    let problem = Problem { object: &po, hands: &hands, annotations: &[], options };
    let r = plan(&problem, &CancelToken::new(), |_| {}).unwrap();
    let mut grasps = r.grasps.clone();
    while grasps.len() < GRASPS {
        grasps.extend(r.grasps.iter().take(GRASPS - grasps.len()).cloned());
    }
    let dir = std::env::temp_dir().join(format!("semgrasp-bench-query-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut store = Store::open(&dir.join("q.db")).unwrap();
    store.add_object("can", &m, &path, None, &[]).unwrap();
    let run = NewRun {
        params: serde_json::json!({}),
        seed: 3,
        constraints: serde_json::json!({}),
        started: 0.0,
        seconds: r.seconds,
        candidates: r.candidates,
        force_closure: r.force_closure,
        stats: serde_json::json!({}),
    };
    store.replace_grasps("can", &run, &[&hands[0].hand], &grasps).unwrap();
    let (_, stored) = store.grasps("can").unwrap().unwrap();
    let loaded = vec![((*hands[0].hand).clone(), HandBody::new(&hands[0].hand).unwrap())];
    // Loaded once, as a robot does: each grasp's hand at the grasp is computed once.
    let set = GraspSet::new(&stored, &loaded);
    let layouts: Vec<Vec<Obstacle>> = (0..4).map(layout).collect();
    let planes = &m.properties.stable_planes;
    let query =
        |pose: Isometry3<f64>, obstacles: &[Obstacle], table: Option<Obstacle>, k: usize, set: &GraspSet| {
            let q = Query {
                pose,
                obstacles,
                plane: table.as_ref().map(|_| k),
                table,
                avoid: Vec::new(),
                touch: Vec::new(),
                place: None,
                regrasp: None,
                hand: None,
                side: None,
                validated: false,
                limit: 10,
                explain: false,
                gravity: Vector3::new(0.0, 0.0, -9.81),
                mass: m.properties.mass,
                center_of_mass: m.properties.center_of_mass,
                friction: r.friction[0],
                threshold: 1e-4,
            };
            let t = Instant::now();
            let a = answer_set(&q, set);
            (t.elapsed(), a)
        };
    let table = || Some(Obstacle::half_space("table", Point3::origin(), -Vector3::z()).unwrap());
    if let Some(n) = std::env::var("SEMGRASP_QUERY_LOOP").ok().and_then(|v| v.parse::<usize>().ok()) {
        // For a profiler: the warm queries over and over, then stop.
        for _ in 0..n {
            for (k, p) in planes.iter().enumerate() {
                let pose = resting(Vector3::from(p.normal), Point3::from(p.point), 2.1);
                black_box(query(pose, &layouts[3], table(), k, &set));
            }
        }
        return;
    }
    let (mut cold, mut warm, mut base) = (Vec::new(), Vec::new(), Vec::new());
    let (mut phases, mut answers, mut tried) = (Phases::default(), 0, 0);
    let mut reasons = std::collections::BTreeMap::new();
    for round in 0..3 {
        for (k, p) in planes.iter().enumerate() {
            for y in 0..4 {
                let pose = resting(Vector3::from(p.normal), Point3::from(p.point), f64::from(y) * 0.7);
                for obstacles in &layouts {
                    // Cold: a set loaded for this query alone (as `semgrasp query` does).
                    let (t, a) = query(pose, obstacles, table(), k, &GraspSet::new(&stored, &loaded));
                    let (tw, aw) = query(pose, obstacles, table(), k, &set);
                    let (tb, _) = query(pose, &[], None, k, &GraspSet::new(&stored, &loaded));
                    if round == 0 {
                        continue;
                    }
                    if std::env::var_os("SEMGRASP_QUERY_SLOW").is_some() && tw.as_secs_f64() > 0.01 {
                        println!(
                            "slow (warm): plane {:?} yaw {y} {:.1} ms, {} answers, {} turned down, {:?}",
                            p.normal,
                            tw.as_secs_f64() * 1e3,
                            aw.answers.len(),
                            aw.rejected.len(),
                            aw.phases
                        );
                    }
                    cold.push(t);
                    warm.push(tw);
                    base.push(tb);
                    answers += a.answers.len();
                    tried += a.answers.len() + a.rejected.len();
                    for r in &a.rejected {
                        let key = serde_json::to_value(r).unwrap();
                        let key = format!(
                            "{}/{}",
                            key["reason"].as_str().unwrap_or(""),
                            key["phase"].as_str().unwrap_or("")
                        );
                        *reasons.entry(key).or_insert(0usize) += 1;
                    }
                    phases.select += a.phases.select;
                    phases.avoid += a.phases.avoid;
                    phases.clear += a.phases.clear;
                    phases.grip += a.phases.grip;
                }
            }
        }
    }
    for v in [&mut cold, &mut warm, &mut base] {
        v.sort();
    }
    let n = cold.len() as f64;
    let mean = |d: Duration| d.as_secs_f64() * 1e3 / n;
    let verdict = |p99: f64| if p99 <= 10.0 { "met" } else { "NOT met" };
    let (p99_cold, p99_warm) = (percentile(&cold, 0.99), percentile(&warm, 0.99));
    println!(
        "query: {GRASPS} stored grasps, {OBSTACLES} obstacles + table, {} queries ({} planes × 4 yaws × 4 layouts, twice), {} threads",
        cold.len(),
        planes.len(),
        rayon::current_num_threads()
    );
    println!(
        "query: cold (a fresh set per query): p50 {:.2} ms, p99 {p99_cold:.2} ms, max {:.2} ms (goal p99 ≤ 10 ms: {})",
        percentile(&cold, 0.5),
        percentile(&cold, 1.0),
        verdict(p99_cold)
    );
    println!(
        "query: warm (one set, hands and grips kept): p50 {:.2} ms, p99 {p99_warm:.2} ms, max {:.2} ms (goal: {})",
        percentile(&warm, 0.5),
        percentile(&warm, 1.0),
        verdict(p99_warm)
    );
    println!(
        "query: {:.1} answers and {:.1} grasps tried per query; cold phases (mean CPU ms): select {:.3}, task {:.3}, clear {:.2}, grip {:.2}",
        answers as f64 / n,
        tried as f64 / n,
        mean(phases.select),
        mean(phases.avoid),
        mean(phases.clear),
        mean(phases.grip)
    );
    println!(
        "query: baseline (cold, no table, no obstacles: select and 10 grips) p50 {:.2} ms, p99 {:.2} ms; ratio cold p99 / baseline p99 {:.2}×",
        percentile(&base, 0.5),
        percentile(&base, 0.99),
        p99_cold / percentile(&base, 0.99)
    );
    println!("query: turned down (reason/phase: count over the timed queries): {reasons:?}");
    let p = &planes[0];
    let pose = resting(Vector3::from(p.normal), Point3::from(p.point), 0.0);
    c.bench_function("query/1000_grasps_20_obstacles_table_plane0", |b| {
        b.iter(|| black_box(query(pose, &layouts[0], table(), 0, &GraspSet::new(&stored, &loaded))))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(Duration::from_secs(3));
    targets = bench
}
criterion_main!(benches);
