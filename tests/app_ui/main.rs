//! The modeling app driven without a window (egui_kittest over the real app state and its
//! background planner): an obstacle over the YCB mug's opening replans, cancelling the run in
//! progress, and none of the new grasps enters it; undo (the toolbar button, then Ctrl+Z for a
//! second edit) brings back exactly the grasps a direct plan of the earlier document gives.
//! The planes the teacher chooses (bimanual middle planes, tables under the stable planes)
//! are in [`planes`].
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "tests and benches: unwrap, expect and panic are their assertions, and not every helper is used by every test"
)]

#[path = "../common/mod.rs"]
mod common;
mod planes;
use common::hand_vertices;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion};
use semgrasp_app::loaded::LoadedObject;
use semgrasp_app::state::{Action, App, RunState};
use semgrasp_app::ui::AppUi;
use semgrasp_core::grasp::planner::{CancelToken, PlannedGrasp, Problem, plan};
use semgrasp_core::semantics::annotation::{Annotation, Role};
use semgrasp_core::semantics::primitive::PrimitiveShape;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A flat cylinder over the top rim of the mug's body.
fn opening(model: &semgrasp_core::semantics::ObjectModel) -> (Annotation, Point3<f64>, f64, f64) {
    let v = &model.mesh.positions;
    let top = v.iter().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max);
    let rim: Vec<&Point3<f64>> = v.iter().filter(|p| p.z > top - 0.004).collect();
    let c = rim.iter().fold(Point3::origin(), |a, p| a + p.coords / rim.len() as f64);
    let radius = rim.iter().map(|p| (p.xy() - c.xy()).norm()).fold(0.0, f64::max) + 0.004;
    let centre = Point3::new(c.x, c.y, top);
    let half = 0.01;
    let a = Annotation {
        name: "opening".into(),
        shape: PrimitiveShape::Cylinder { radius, half_height: half },
        pose: Isometry3::from_parts(Translation3::from(centre.coords), UnitQuaternion::identity()),
        role: Role::Obstacle,
        tag: "opening".into(),
    };
    (a, centre, radius, half)
}

pub(crate) fn step_until(h: &mut Harness<'_, AppUi>, what: &str, done: impl Fn(&App) -> bool) {
    let t = Instant::now();
    while !done(&h.state().app) {
        assert!(t.elapsed() < Duration::from_secs(120), "timed out waiting for {what}");
        h.step();
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// The app's whole UI in a 1400×900 harness, without a viewport renderer.
pub(crate) fn harness(app: App) -> Harness<'static, AppUi> {
    Harness::builder()
        .with_size([1400.0, 900.0])
        .build_ui_state(|ui, s: &mut AppUi| s.ui(ui), AppUi::new(app, None))
}

fn ids(grasps: &[Arc<PlannedGrasp>]) -> Vec<(u64, u64)> {
    grasps.iter().map(|g| (g.id, g.epsilon.to_bits())).collect()
}

#[test]
fn an_obstacle_over_the_mug_opening_replans_without_touching_it_and_undo_restores_the_set() {
    let path = semgrasp_testdata::require("objects/ycb_025_mug/textured.obj");
    let object = LoadedObject::open(Some(&path)).unwrap();
    let model = object.model.clone();
    let app = App::new(object, Arc::new(|| {})).unwrap();
    let mut h = harness(app);
    // A smaller search than the default keeps the test short.
    let mut settings = h.state().app.doc().settings.clone();
    settings.candidates = 240;
    settings.max_grasps = 60;
    h.state_mut().app.push(Action::SetSettings(settings));
    step_until(&mut h, "the first run", |a| a.run().state == RunState::Done && a.run().generation >= 2);
    let before = h.state().app.run().grasps.clone();
    let before_doc = h.state().app.doc().clone();
    assert!(!before.is_empty());

    // The obstacle arrives while a run is in progress: start one, wait for its first grasps.
    let mut slower = before_doc.settings.clone();
    slower.candidates = 2000;
    h.state_mut().app.push(Action::SetSettings(slower));
    step_until(&mut h, "a run in progress", |a| {
        a.run().state == RunState::Running && !a.run().grasps.is_empty()
    });
    let running = h.state().app.run().generation;
    let (obstacle, centre, radius, half) = opening(&model);
    h.state_mut().app.push(Action::AddPrimitive(obstacle.clone()));
    h.step();
    assert!(h.state().app.run().generation > running, "the edit started a new generation");
    step_until(&mut h, "the replan", |a| a.run().state == RunState::Done);
    let app = &h.state().app;
    assert!(app.run().cancelled_generations.contains(&running), "run {running} was not cancelled");
    assert!(!app.run().grasps.is_empty(), "no grasps avoid the opening");
    for g in &app.run().grasps {
        let hand = &app.hands().hands[g.hand].hand;
        for p in hand_vertices(hand, &g.palm_pose, &g.dofs) {
            let inside =
                (p.xy() - centre.xy()).norm() < radius - 1e-4 && (p.z - centre.z).abs() < half - 1e-4;
            assert!(!inside, "grasp {} puts a link vertex {p} inside the opening", g.id);
        }
    }
    // The primitive is in the document and listed in the panel.
    assert_eq!(app.doc().annotations, vec![obstacle]);
    h.get_by_label("opening (obstacle, opening)");

    // Undo with the toolbar button: the primitive goes; then Ctrl+Z undoes the slower settings.
    // (Actions a frame queues are applied at the next frame's sync point.)
    h.get_by_label("Undo").click();
    h.step();
    h.step();
    assert!(h.state().app.doc().annotations.is_empty());
    h.key_combination_modifiers(egui::Modifiers::COMMAND, &[egui::Key::Z]);
    h.step();
    h.step();
    assert_eq!(*h.state().app.doc(), before_doc, "two undos restore the document");
    step_until(&mut h, "the replan after undo", |a| a.run().state == RunState::Done);
    let after = h.state().app.run().grasps.clone();
    assert_eq!(ids(&after), ids(&before), "undo restores the grasp set");

    // And that set is what the planner gives for this document directly.
    let app = &h.state().app;
    let problem = Problem {
        object: &app.object().plan,
        hands: &app.hands().hands,
        annotations: &[],
        options: before_doc.settings.options(),
    };
    let direct = plan(&problem, &CancelToken::new(), |_| {}).unwrap();
    let direct: Vec<Arc<PlannedGrasp>> = direct.grasps.into_iter().map(Arc::new).collect();
    assert_eq!(ids(&after), ids(&direct));
}

#[test]
fn a_stable_plane_modelled_from_three_points_is_used_by_the_planner_like_a_computed_one() {
    use semgrasp_app::document::ManualPlane;
    use semgrasp_core::semantics::default_object::RADIUS;
    let object = LoadedObject::open(None).unwrap();
    let props = object.model.properties.clone();
    let computed = props.stable_planes.len();
    let app = App::new(object, Arc::new(|| {})).unwrap();
    let mut h = harness(app);
    // Three points picked on the side of the body away from the handle (x = −R).
    let picked = [
        Point3::new(-RADIUS, -0.01, 0.02),
        Point3::new(-RADIUS, 0.01, 0.02),
        Point3::new(-RADIUS, 0.0, 0.07),
    ];
    let plane =
        ManualPlane::from_points("by hand 1", picked, &props.hull.vertices, &props.center_of_mass).unwrap();
    assert!((plane.normal + nalgebra::Vector3::x()).norm() < 1e-9, "outward: −x");
    let hull_min = props.hull.vertices.iter().map(|v| v.x).fold(f64::INFINITY, f64::min);
    assert!((plane.point.x - hull_min).abs() < 1e-12, "the plane supports the hull");
    let mut settings = h.state().app.doc().settings.clone();
    settings.candidates = 240;
    settings.stable_planes = true;
    h.state_mut().app.push(Action::SetSettings(settings));
    h.state_mut().app.push(Action::AddPlane(plane.clone()));
    h.step();
    assert_eq!(h.state().app.stable_planes().len(), computed + 1);
    h.get_by_label(&format!("plane {computed}: by hand 1 (by hand)"));
    step_until(&mut h, "the run with the manual plane", |a| a.run().state == RunState::Done);
    let app = &h.state().app;
    let on_it: Vec<&Arc<PlannedGrasp>> =
        app.run().grasps.iter().filter(|g| g.stable_planes.contains(&computed)).collect();
    assert!(!on_it.is_empty(), "no grasp is feasible on the manual plane");
    assert!(on_it.len() < app.run().grasps.len(), "the manual plane rules some grasps out");
    for g in on_it {
        let hand = &app.hands().hands[g.hand].hand;
        for p in hand_vertices(hand, &g.palm_pose, &g.dofs).into_iter().chain(hand_vertices(
            hand,
            &g.start_pose,
            &g.start_dofs,
        )) {
            assert!(
                p.x > plane.point.x - 1e-4,
                "grasp {} reaches {p} beyond the table at x = {}",
                g.id,
                plane.point.x
            );
        }
    }
    // Deleting it (the list's button) takes it out of the planner's planes again.
    h.get_by_label("delete").click();
    h.step();
    h.step();
    assert!(h.state().app.doc().planes.is_empty());
    assert_eq!(h.state().app.stable_planes().len(), computed);
}

#[test]
fn saved_to_a_database_annotations_are_written_as_they_change_and_reopening_restores_everything() {
    use semgrasp_app::state::StoreLink;
    use semgrasp_store::Store;
    let dir = std::env::temp_dir().join(format!("semgrasp-app-db-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let db = dir.join("objects.db");
    let path = semgrasp_testdata::require("objects/ycb_005_tomato_soup_can/textured.obj");
    let object = LoadedObject::open(Some(&path)).unwrap();
    let name = object.name.clone();
    let model = object.model.clone();
    let app = App::new(object, Arc::new(|| {})).unwrap();
    let mut h = harness(app);
    let mut settings = h.state().app.doc().settings.clone();
    settings.candidates = 160;
    h.state_mut().app.push(Action::SetSettings(settings.clone()));
    step_until(&mut h, "the first run", |a| a.run().state == RunState::Done && a.run().generation >= 2);
    h.state_mut().app.push(Action::SaveToStore(db.clone()));
    h.step();
    assert!(h.state().app.status().starts_with("saved"), "{}", h.state().app.status());
    // An edit: in the database at once, before any run finishes or the app exits.
    let (lid, ..) = opening(&model);
    h.state_mut().app.push(Action::AddPrimitive(lid.clone()));
    h.step();
    let reader = Store::open_read_only(&db).unwrap();
    assert_eq!(reader.annotations(&name).unwrap(), vec![lid.clone()]);
    // The teacher's stable planes too: one made by hand (the can on its side, across the
    // rolling family) and the most probable computed plane tilted by 5° in the panel's terms.
    let props = &model.properties;
    let side = semgrasp_core::semantics::manual_plane::ManualPlane::supporting(
        "on its side",
        nalgebra::Vector3::new(0.3, 1.0, 0.0),
        &props.hull.vertices,
        &props.center_of_mass,
    )
    .unwrap();
    h.state_mut().app.push(Action::AddPlane(side.clone()));
    let (tilt, azimuth) = semgrasp_app::plane_panel::angles(&props.stable_planes[0].normal);
    let tilted = semgrasp_app::plane_panel::normal(tilt + 5.0, azimuth);
    h.state_mut().app.push(Action::SetPlaneNormal(0, tilted));
    h.step();
    let planes = h.state().app.doc().planes.clone();
    assert_eq!(planes.len(), 2);
    assert_eq!((planes[1].replaces, planes[1].name.as_str()), (Some(0), "edit of plane 0"));
    assert!((planes[1].normal - tilted).norm() < 1e-12);
    let all = h.state().app.stable_planes();
    assert_eq!(all.len(), props.stable_planes.len() + 1, "the edit replaces plane 0 in place");
    assert!(
        (all[0].normal - tilted).norm() < 1e-12 && all[0].probability == props.stable_planes[0].probability
    );
    let beyond = props.hull.vertices.iter().map(|v| tilted.dot(&(v - all[0].point))).fold(f64::MIN, f64::max);
    assert!(beyond.abs() < 1e-9, "the tilted plane supports the hull ({beyond:e})");
    assert_eq!(reader.manual_planes(&name).unwrap(), planes, "stored as they change");
    // The saved run records every planner parameter and the fingerprint `plan --db` computes.
    let (run, _) = reader.grasps(&name).unwrap().unwrap();
    let mut params = run.params.clone();
    let fingerprint = params.as_object_mut().unwrap().remove("fingerprint").unwrap();
    assert_eq!(params, semgrasp_store::fingerprint::run_params(&settings.options()));
    assert_eq!(params["candidates"], 160);
    let hashes: Vec<String> = h
        .state()
        .app
        .hands()
        .hands
        .iter()
        .map(|x| semgrasp_store::fingerprint::hand_hash(&x.hand).unwrap())
        .collect();
    let source = reader.object_source_hash(&name).unwrap();
    let stamped = semgrasp_store::fingerprint::stamp(params, &source, &run.constraints, &hashes);
    assert_eq!(stamped["fingerprint"], fingerprint);
    step_until(&mut h, "the run with the lid", |a| a.run().state == RunState::Done);
    let shown: Vec<(u64, u64)> = h
        .state()
        .app
        .run()
        .grasps
        .iter()
        .map(|g| (g.palm_pose.translation.x.to_bits(), g.epsilon.to_bits()))
        .collect();
    assert!(!shown.is_empty());
    drop(h);

    // Reopen from the database: object, annotations and the grasps of the last run.
    let store = Store::open(&db).unwrap();
    let object = LoadedObject::from_store(&store, &db, &name).unwrap();
    assert_eq!(object.model.mesh.triangles.len(), model.mesh.triangles.len());
    assert!(object.texture.is_some(), "the texture came back");
    let annotations = store.annotations(&name).unwrap();
    let mut app = App::new(object, Arc::new(|| {})).unwrap();
    app.attach(StoreLink { path: db.clone(), store }, annotations);
    assert_eq!(app.doc().annotations, vec![lid]);
    assert_eq!(app.doc().planes, planes, "the stable planes came back");
    assert_eq!(app.run().state, RunState::Done);
    let restored: Vec<(u64, u64)> =
        app.run().grasps.iter().map(|g| (g.palm_pose.translation.x.to_bits(), g.epsilon.to_bits())).collect();
    assert_eq!(restored, shown);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn dragging_the_gizmo_moves_the_selected_primitive_with_the_cursor_in_one_undo_step() {
    let object = LoadedObject::open(None).unwrap();
    let app = App::new(object, Arc::new(|| {})).unwrap();
    let mut h = harness(app);
    let block = Annotation {
        name: "block".into(),
        shape: PrimitiveShape::Box { half_extents: [0.01, 0.01, 0.01] },
        pose: Isometry3::translation(0.0, 0.0, 0.12),
        role: Role::Obstacle,
        tag: "part".into(),
    };
    h.state_mut().app.push(Action::AddPrimitive(block.clone()));
    h.run_steps(3);
    assert_eq!(h.state().app.selected_primitive(), Some(0));
    let rect = h.state().viewport_rect.unwrap();
    let camera = h.state().app.camera().camera(None);
    let (w, hh) = (rect.width() as u32, rect.height() as u32);
    let at = |p: nalgebra::Vector3<f64>| {
        let (px, _) = camera.project(&Point3::from(p.cast::<f32>()), w, hh).unwrap();
        egui::pos2(rect.min.x + px[0], rect.min.y + px[1])
    };
    // Grab the gizmo's centre (translation in the view plane) and move 60 points right.
    let c = at(block.pose.translation.vector);
    let target = c + egui::vec2(60.0, 0.0);
    h.hover_at(c);
    h.step();
    h.drag_at(c);
    h.step();
    for k in 1..=6 {
        h.hover_at(c + egui::vec2(10.0 * k as f32, 0.0));
        h.step();
    }
    h.drop_at(target);
    h.run_steps(3);
    let moved = h.state().app.doc().annotations[0].clone();
    let now = at(moved.pose.translation.vector);
    assert!((now - target).length() < 3.0, "the primitive is at {now:?}, the cursor at {target:?}");
    assert_eq!(moved.shape, block.shape);
    // The camera did not orbit while the gizmo had the pointer.
    assert_eq!(h.state().app.camera().camera(None), camera);
    // One undo step for the whole drag.
    h.state_mut().app.push(Action::Undo);
    h.run_steps(2);
    assert_eq!(h.state().app.doc().annotations, vec![block]);
}
