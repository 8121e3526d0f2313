//! Bench `inspect`: geometry load + all physical properties of the YCB mustard bottle
//! (16k triangles), texture decoding measured on its own. Goal: under 50 ms on one core.
#![allow(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use criterion::{Criterion, criterion_group, criterion_main};
use semgrasp_core::semantics::{LoadOptions, ObjectModel};

fn bench(c: &mut Criterion) {
    let obj = semgrasp_testdata::require("objects/ycb_006_mustard_bottle/textured.obj");
    let opts = LoadOptions { decode_texture: false, ..Default::default() };
    let mut g = c.benchmark_group("inspect");
    g.sample_size(20);
    g.bench_function("mustard_geometry_and_properties", |b| {
        b.iter(|| ObjectModel::load(&obj, &opts).unwrap())
    });
    let tex = semgrasp_testdata::require("objects/ycb_006_mustard_bottle/texture_map.jpg");
    g.sample_size(10);
    g.bench_function("mustard_texture_decode", |b| b.iter(|| image::open(&tex).unwrap().to_rgba8()));
    g.finish();
    // One instrumented run for the figures the issue asks for.
    let t = std::time::Instant::now();
    let m = ObjectModel::load(&obj, &LoadOptions::default()).unwrap();
    println!(
        "inspect mustard: geometry+properties {:.1} ms (goal 50 ms: {:.2}x of goal), texture decode {:.1} ms, total {:.1} ms, {} stable planes",
        m.seconds * 1e3,
        m.seconds * 1e3 / 50.0,
        m.texture_seconds.unwrap_or(0.0) * 1e3,
        t.elapsed().as_secs_f64() * 1e3,
        m.properties.stable_planes.len()
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
