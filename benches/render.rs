//! Bench `render`: the textured YCB mustard bottle (its 4096² texture mipmapped) with 20 SAH
//! hands at planned grasps, their contacts and friction cones, at 1280×720 offscreen, on the
//! adapter `RenderContext::new_test` finds (the software one, lavapipe, where present). Goal:
//! under 50 ms per frame on the software adapter with two cores. Prints ms per frame for the
//! frame alone (submitted and finished) and with the image read back.
#![allow(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use criterion::{Criterion, criterion_group, criterion_main};
use semgrasp_core::grasp::hand::builtin;
use semgrasp_core::grasp::planner::{CancelToken, PlanHand, PlanObject, PlanOptions, Problem, plan};
use semgrasp_core::grasp::superquadric::DecomposeOptions;
use semgrasp_core::semantics::{LoadOptions, ObjectModel};
use semgrasp_render::{RenderContext, Renderer, Target, View};
use semgrasp_view::{
    Assets, GraspView, HandMeshes, ObjectView, Show, compose, frame, object_mesh, object_texture,
};
use std::sync::Arc;
use std::time::Instant;

fn bench(c: &mut Criterion) {
    let path = semgrasp_testdata::require("objects/ycb_006_mustard_bottle/textured.obj");
    let model = ObjectModel::load(&path, &LoadOptions::default()).unwrap();
    let object = PlanObject::new("mustard", &model, &DecomposeOptions::default()).unwrap();
    let hands = vec![PlanHand::new(builtin::load("sah_right", &Default::default()).unwrap()).unwrap()];
    let options = PlanOptions { candidates: 1200, max_grasps: 20, ..PlanOptions::default() };
    let result = plan(
        &Problem { object: &object, hands: &hands, annotations: &[], options },
        &CancelToken::new(),
        |_| {},
    )
    .unwrap();
    assert_eq!(result.grasps.len(), 20, "20 grasps to draw");
    let hand = &hands[0].hand;
    let assets = Assets::default();
    let meshes = HandMeshes::new(hand, &assets);
    let mesh = Arc::new(object_mesh(&model));
    let texture = object_texture(&model).map(Arc::new);
    let contacts: Vec<Vec<([f64; 3], [f64; 3])>> = result
        .grasps
        .iter()
        .map(|g| g.contacts.iter().map(|c| (c.point.coords.into(), c.normal.into())).collect())
        .collect();
    let view = ObjectView {
        model: &model,
        mesh: &mesh,
        texture: texture.as_ref(),
        annotations: &[],
        superquadrics: &[],
        grasps: result
            .grasps
            .iter()
            .enumerate()
            .map(|(i, g)| GraspView {
                hand,
                meshes: &meshes,
                palm_pose: g.palm_pose,
                dofs: &g.dofs,
                contacts: contacts[i].clone(),
                index: i,
                selected: i == 0,
            })
            .collect(),
        friction: result.friction.first().copied().unwrap_or(0.5),
        stable_planes: &model.properties.stable_planes,
        stable_plane: None,
        patches: None,
        middle_planes: &model.properties.middle_planes,
        arrows: Vec::new(),
        selected_primitive: None,
        show: Show { cones: true, ..Show::default() },
    };
    let (width, height) = (1280, 720);
    let ctx = RenderContext::new_test().expect("a graphics adapter (install mesa-vulkan-drivers)");
    let mut renderer = Renderer::new(&ctx);
    let target = Target::new(&ctx, width, height).unwrap();
    let camera = frame(&view, &assets, View::Iso, width as f32 / height as f32);
    let scene = compose(&view, &assets);
    let t = Instant::now();
    let stats = renderer.render(&ctx, &scene, &camera, &target).unwrap();
    ctx.wait().unwrap();
    let first = t.elapsed().as_secs_f64() * 1e3;
    c.bench_function("render/mustard_20_hands_1280x720", |b| {
        b.iter(|| {
            renderer.render(&ctx, &scene, &camera, &target).unwrap();
            ctx.wait().unwrap();
        })
    });
    let n = 20;
    let t = Instant::now();
    for _ in 0..n {
        renderer.render(&ctx, &scene, &camera, &target).unwrap();
        ctx.wait().unwrap();
    }
    let frame_ms = t.elapsed().as_secs_f64() * 1e3 / f64::from(n);
    let t = Instant::now();
    for _ in 0..n {
        renderer.render(&ctx, &scene, &camera, &target).unwrap();
        target.read(&ctx).unwrap();
    }
    let read_ms = t.elapsed().as_secs_f64() * 1e3 / f64::from(n);
    println!(
        "render: {} instances in {} draws, {} triangles, {} lines at {width}×{height} on {}: {frame_ms:.1} ms per frame \
         (goal < 50 ms on the software adapter), {read_ms:.1} ms with read-back; first frame (texture upload and \
         mipmaps) {first:.0} ms",
        stats.instances,
        stats.draws,
        stats.triangles,
        stats.lines,
        ctx.describe()
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
