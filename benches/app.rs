//! Bench `app`: the modeling app on the YCB mug, headless on the software adapter (the viewport
//! rendered at 1000×800 into its target each frame, the egui UI run and tessellated, no window).
//! Figures: from an edit (adding or removing an obstacle primitive) to the end of the first
//! frame that draws the new run's grasps, debounce included, superquadrics cached (goal:
//! 300 ms); and UI frame times while the planner runs against the idle UI (goal: at most 1.5×).
#![allow(
    missing_docs,
    clippy::unwrap_used,
    clippy::expect_used,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use semgrasp_app::loaded::LoadedObject;
use semgrasp_app::state::{Action, App, RunState};
use semgrasp_app::ui::AppUi;
use semgrasp_app::viewport::ViewportGpu;
use semgrasp_core::semantics::annotation::{Annotation, Role};
use semgrasp_core::semantics::primitive::PrimitiveShape;
use semgrasp_render::RenderContext;
use std::sync::Arc;
use std::time::{Duration, Instant};

struct Headless {
    ctx: egui::Context,
    ui: AppUi,
}

impl Headless {
    fn frame(&mut self) {
        let input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1600.0, 900.0))),
            ..Default::default()
        };
        let out = self.ctx.run_ui(input, |ui| self.ui.ui(ui));
        let _ = self.ctx.tessellate(out.shapes, out.pixels_per_point);
        if let Some(g) = &self.ui.gpu {
            g.wait();
        }
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn bench(c: &mut Criterion) {
    let path = semgrasp_testdata::require("objects/ycb_025_mug/textured.obj");
    let object = LoadedObject::open(Some(&path)).unwrap();
    let top = object.model.mesh.positions.iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max);
    let app = App::new(object, Arc::new(|| {})).unwrap();
    let gpu = ViewportGpu::headless(RenderContext::new_test().expect("a graphics adapter"));
    let adapter = gpu.describe();
    let mut h = Headless { ctx: egui::Context::default(), ui: AppUi::new(app, Some(gpu)) };
    let wait_done = |h: &mut Headless| {
        while h.ui.app.run().state != RunState::Done {
            h.frame();
            std::thread::sleep(Duration::from_millis(2));
        }
    };
    wait_done(&mut h);
    let obstacle = Annotation {
        name: "lid".into(),
        shape: PrimitiveShape::Cylinder { radius: 0.05, half_height: 0.01 },
        pose: Isometry3::from_parts(Translation3::new(0.0, 0.0, top), UnitQuaternion::identity()),
        role: Role::Obstacle,
        tag: "opening".into(),
    };
    // Edit → first grasps drawn.
    let mut latency = Vec::new();
    for k in 0..8 {
        let action =
            if k % 2 == 0 { Action::AddPrimitive(obstacle.clone()) } else { Action::DeletePrimitive(0) };
        let t = Instant::now();
        h.ui.app.push(action);
        h.frame();
        while h.ui.app.run().grasps.is_empty() {
            h.frame();
        }
        latency.push(t.elapsed().as_secs_f64());
        wait_done(&mut h);
    }
    // Frame times, idle and while planning a long run.
    let mut idle = Vec::new();
    for _ in 0..30 {
        let t = Instant::now();
        h.frame();
        idle.push(t.elapsed().as_secs_f64());
    }
    let mut settings = h.ui.app.doc().settings.clone();
    settings.candidates = 4000;
    h.ui.app.push(Action::SetSettings(settings));
    let mut planning = Vec::new();
    while planning.len() < 30 {
        let t = Instant::now();
        h.frame();
        if h.ui.app.run().state == RunState::Running {
            planning.push(t.elapsed().as_secs_f64());
        }
        assert!(
            h.ui.app.run().state != RunState::Done || planning.len() >= 10,
            "the run ended before 10 frames"
        );
        if h.ui.app.run().state == RunState::Done {
            break;
        }
    }
    h.ui.app.push(Action::Undo);
    h.frame();
    wait_done(&mut h);
    c.bench_function("app/idle_frame_1600x900", |b| b.iter(|| h.frame()));
    let (lat_med, lat_max) =
        (median(&mut latency.clone()) * 1e3, latency.iter().copied().fold(0.0, f64::max) * 1e3);
    let (idle_med, plan_med) = (median(&mut idle) * 1e3, median(&mut planning) * 1e3);
    println!(
        "app on {adapter}: edit → first grasps drawn median {lat_med:.0} ms, max {lat_max:.0} ms over {} edits \
         (goal ≤ 300 ms, ratio {:.2}); frames idle {idle_med:.1} ms, planning {plan_med:.1} ms: ratio {:.2} (goal ≤ 1.5)",
        latency.len(),
        lat_max / 300.0,
        plan_med / idle_med
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
