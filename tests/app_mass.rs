//! The mass the teacher gives in the app's object panel: the planner's grip holds that mass
//! (every kept grasp's contact forces carry its weight), and saving stores it with the inertia
//! scaled to it, so a robot's query and a reopened session use it too.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    missing_docs,
    reason = "tests: unwrap, expect and panic are their assertions"
)]

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use semgrasp_app::loaded::LoadedObject;
use semgrasp_app::state::{Action, App, RunState};
use semgrasp_app::ui::AppUi;
use std::sync::Arc;
use std::time::{Duration, Instant};

fn step_until(h: &mut Harness<'_, AppUi>, what: &str, done: impl Fn(&App) -> bool) {
    let t = Instant::now();
    while !done(&h.state().app) {
        assert!(t.elapsed() < Duration::from_secs(120), "timed out waiting for {what}");
        h.step();
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// A mass far from the model's 0.32 kg (the can's volume at 1000 kg/m³; it weighs 0.349 kg):
/// a can of something dense. And gravity's magnitude.
const GIVEN_KG: f64 = 0.9;
const G: f64 = 9.81;

#[test]
fn a_mass_given_in_the_object_panel_is_held_by_the_grasps_and_stored() {
    let dir = std::env::temp_dir().join(format!("semgrasp-app-mass-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let db = dir.join("objects.db");
    let path = semgrasp_testdata::require("objects/ycb_005_tomato_soup_can/textured.obj");
    let object = LoadedObject::open(Some(&path)).unwrap();
    let (name, model) = (object.name.clone(), object.model.clone());
    let model_kg = model.properties.mass;
    assert!((model_kg - GIVEN_KG).abs() > 0.1, "the model's {model_kg} kg would hide the change");
    let app = App::new(object, Arc::new(|| {})).unwrap();
    let mut h = Harness::builder()
        .with_size([1400.0, 900.0])
        .build_ui_state(|ui, s: &mut AppUi| s.ui(ui), AppUi::new(app, None));
    let mut settings = h.state().app.doc().settings.clone();
    settings.candidates = 200;
    h.state_mut().app.push(Action::SetSettings(settings));
    h.step();
    // The checkbox gives the model's mass at first; then the teacher types the real one.
    h.get_by_role_and_label(egui::accesskit::Role::CheckBox, "given mass").click();
    h.step();
    h.step();
    assert_eq!(h.state().app.doc().settings.mass, Some(model_kg));
    let mut settings = h.state().app.doc().settings.clone();
    settings.mass = Some(GIVEN_KG);
    let before = h.state().app.run().generation;
    h.state_mut().app.push(Action::SetSettings(settings));
    h.step();
    step_until(&mut h, "the run at the given mass", |a| {
        a.run().generation > before && a.run().state == RunState::Done
    });
    let grasps = &h.state().app.run().grasps;
    assert!(!grasps.is_empty());
    for g in grasps {
        // Gravity −z in the object frame: the contact forces on the object carry m·g up.
        let up: f64 = g.forces.iter().map(|f| f[2]).sum();
        assert!((up - GIVEN_KG * G).abs() < 1e-6 * GIVEN_KG * G, "grasp {}: {up} N", g.id);
    }
    h.state_mut().app.push(Action::SaveToStore(db.clone()));
    h.step();
    assert!(h.state().app.status().starts_with("saved"), "{}", h.state().app.status());
    let store = semgrasp_store::Store::open_read_only(&db).unwrap();
    let rec = store.object(&name).unwrap();
    assert_eq!(rec.mass, GIVEN_KG);
    assert_eq!(rec.properties.mass, GIVEN_KG);
    assert_eq!(rec.properties.mass_source, "given");
    let scale = GIVEN_KG / model_kg;
    for r in 0..3 {
        for c in 0..3 {
            let want = model.properties.inertia[(r, c)] * scale;
            assert!(
                (rec.properties.inertia[r][c] - want).abs() <= 1e-12 * want.abs().max(1e-9),
                "I[{r}][{c}]"
            );
        }
    }
    // A reopened session plans at the stored mass without the panel's setting.
    drop(store);
    h.state_mut().app.push(Action::OpenFromStore(db.clone(), name.clone()));
    h.step();
    assert_eq!(h.state().app.object().model.properties.mass, GIVEN_KG);
    let _ = std::fs::remove_dir_all(&dir);
}
