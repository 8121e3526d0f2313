//! Click-through tests of the app's viewport with its real renderer (lavapipe under CI): the
//! teacher clicks "sphere", then the rendered object; the primitive must land on the surface
//! point under the cursor, found independently by casting the camera ray through that pixel
//! against the mesh (Möller–Trumbore). Then three clicks make a stable plane: it must be the
//! plane through the three ray-cast surface points, moved out to support the hull.
//! Everything goes through the pick pass: nothing is injected as an action.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

mod common;
use common::render::{context, ray_mesh};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use nalgebra::{Point3, Vector3};
use semgrasp_app::loaded::LoadedObject;
use semgrasp_app::state::{Action, App};
use semgrasp_app::ui::AppUi;
use semgrasp_app::viewport::ViewportGpu;
use semgrasp_core::semantics::manual_plane::ManualPlane;
use semgrasp_view::Show;
use std::sync::Arc;

fn harness(app: App, gpu: ViewportGpu) -> Harness<'static, AppUi> {
    Harness::builder()
        .with_size([1000.0, 700.0])
        .build_ui_state(|ui, s: &mut AppUi| s.ui(ui), AppUi::new(app, Some(gpu)))
}

/// A press and release at `pos` (a click), with frames between so the viewport is painted
/// (the pick reads the last painted frame) and the queued action applied.
fn click(h: &mut Harness<'_, AppUi>, pos: egui::Pos2) {
    h.hover_at(pos);
    h.step();
    h.drag_at(pos);
    h.step();
    h.drop_at(pos);
    h.step();
    h.step();
}

/// Viewport pixels (top-left origin) whose centre's camera ray hits the object, with the hit.
struct Shot {
    rect: egui::Rect,
    camera: semgrasp_render::Camera,
    size: (u32, u32),
}

impl Shot {
    fn of(h: &Harness<'_, AppUi>) -> Shot {
        let rect = h.state().viewport_rect.expect("the viewport was drawn");
        let camera = h.state().app.camera().camera(None);
        Shot { rect, camera, size: (rect.width() as u32, rect.height() as u32) }
    }

    /// The screen position of pixel `px`'s centre, and the surface point its ray hits first.
    fn hit(&self, px: [u32; 2], mesh: &semgrasp_core::semantics::Mesh) -> Option<(egui::Pos2, Point3<f64>)> {
        let c = [px[0] as f32 + 0.5, px[1] as f32 + 0.5];
        let (o, d) = self.camera.ray(c, self.size.0, self.size.1);
        let (o, d) = (o.cast::<f64>(), d.cast::<f64>().normalize());
        let (t, _) = ray_mesh(o, d, mesh)?;
        Some((self.rect.min + egui::vec2(c[0], c[1]), o + d * t))
    }
}

#[test]
fn a_click_on_the_rendered_object_places_the_primitive_on_the_surface_point_under_the_cursor() {
    let Some(ctx) = context() else { return };
    let object = LoadedObject::open(None).unwrap();
    let mesh = object.model.mesh.clone();
    let app = App::new(object, Arc::new(|| {})).unwrap();
    let mut h = harness(app, ViewportGpu::headless(ctx));
    // The hand at the best grasp would take clicks meant for the object: hidden.
    h.state_mut().app.push(Action::SetShow(Show { hands: false, ..Show::default() }));
    h.run_steps(3);
    // Points on the object at three places across the view: left, middle and right of its image
    // (the view is measured again before each click: the panels' widths change with their content).
    for (n, at) in [0.2, 0.5, 0.8].into_iter().enumerate() {
        h.get_by_label("sphere").click();
        h.step();
        h.step();
        let shot = Shot::of(&h);
        let (w, hh) = shot.size;
        let hits: Vec<(egui::Pos2, Point3<f64>)> =
            (1..60).filter_map(|k| shot.hit([w * k / 60, hh / 2], &mesh)).collect();
        assert!(hits.len() >= 6, "the object covers the middle row of the view ({} hits)", hits.len());
        let (pos, expected) = hits[((hits.len() - 1) as f64 * at).round() as usize];
        click(&mut h, pos);
        let a = h.state().app.doc().annotations.get(n).cloned().expect("a primitive was placed");
        let at = Point3::from(a.pose.translation.vector);
        let off = (at - expected).norm();
        assert!(
            off < 5e-4,
            "primitive {n} at {at}, the surface under the cursor at {expected}: {:.2} mm off",
            off * 1e3
        );
        // Its axis is the surface normal there: it points back towards the camera.
        let axis = a.pose.rotation * Vector3::z();
        let to_eye = (shot.camera.eye.cast::<f64>() - expected).normalize();
        assert!(axis.dot(&to_eye) > 0.0, "primitive {n}'s axis {axis} faces away from the viewer");
    }
    // A click beside the object places nothing and deselects.
    let count = h.state().app.doc().annotations.len();
    h.get_by_label("sphere").click();
    h.step();
    h.step();
    let shot = Shot::of(&h);
    let empty = (0..shot.size.0).find(|&x| shot.hit([x, 4], &mesh).is_none()).unwrap();
    click(&mut h, shot.rect.min + egui::vec2(empty as f32 + 0.5, 4.5));
    assert_eq!(h.state().app.doc().annotations.len(), count);
}

#[test]
fn three_clicks_on_the_rendered_object_make_the_plane_through_the_picked_points_supporting_the_hull() {
    let Some(ctx) = context() else { return };
    let object = LoadedObject::open(None).unwrap();
    let model = object.model.clone();
    let computed = model.properties.stable_planes.len();
    let app = App::new(object, Arc::new(|| {})).unwrap();
    let mut h = harness(app, ViewportGpu::headless(ctx));
    // The hand at the best grasp would take clicks meant for the object: hidden.
    h.state_mut().app.push(Action::SetShow(Show { hands: false, ..Show::default() }));
    h.run_steps(3);
    let shot = Shot::of(&h);
    let (w, hh) = shot.size;
    // Three surface points spread over the object's image: a triangle of pixels.
    let grid: Vec<(egui::Pos2, Point3<f64>)> = (1..30)
        .flat_map(|i| (1..30).map(move |j| [w * i / 30, hh * j / 30]))
        .filter_map(|px| shot.hit(px, &model.mesh))
        .collect();
    assert!(grid.len() > 20);
    let left = grid.iter().min_by(|a, b| a.0.x.total_cmp(&b.0.x)).unwrap();
    let right = grid.iter().max_by(|a, b| a.0.x.total_cmp(&b.0.x)).unwrap();
    let top = grid.iter().min_by(|a, b| a.0.y.total_cmp(&b.0.y)).unwrap();
    h.get_by_label("add a plane from 3 picked points").click();
    h.step();
    h.step();
    for p in [left, right, top] {
        click(&mut h, p.0);
    }
    let app = &h.state().app;
    assert_eq!(app.doc().planes.len(), 1, "status: {}", app.status());
    let plane = &app.doc().planes[0];
    let props = &model.properties;
    let expected =
        ManualPlane::from_points("x", [left.1, right.1, top.1], &props.hull.vertices, &props.center_of_mass)
            .unwrap();
    let angle = plane.normal.angle(&expected.normal);
    assert!(angle < 0.02, "the plane's normal is {:.2}° off the ray-cast points' plane", angle.to_degrees());
    // It supports the hull: no vertex beyond it, one on it.
    let beyond =
        props.hull.vertices.iter().map(|v| plane.normal.dot(&(v - plane.point))).fold(f64::MIN, f64::max);
    assert!(beyond.abs() < 1e-9, "the farthest hull vertex is {beyond:e} m beyond the plane");
    assert!(plane.normal.dot(&(props.center_of_mass - plane.point)) < 0.0, "the centre of mass is inside");
    assert_eq!(app.stable_planes().len(), computed + 1);
    h.get_by_label(&format!("plane {computed}: by hand 1 (by hand)"));
}
