//! The app's planes driven without a window: the bimanual middle plane the teacher chose, the
//! per-plane grasp counts with tables under the stable planes, and how bimanual pairs and
//! regrasps are drawn.

use super::{harness, step_until};
use egui_kittest::kittest::Queryable;
use semgrasp_app::loaded::LoadedObject;
use semgrasp_app::state::{Action, App, RunState};
use std::sync::Arc;

#[test]
fn bimanual_planning_uses_the_middle_plane_the_teacher_chose() {
    let object = LoadedObject::open(None).unwrap();
    let planes = object.model.properties.middle_planes.clone();
    let app = App::new(object, Arc::new(|| {})).unwrap();
    let mut h = harness(app);
    let mut settings = h.state().app.doc().settings.clone();
    settings.candidates = 600;
    h.state_mut().app.push(Action::SetSettings(settings));
    h.step();
    // The checkbox turns bimanual planning on, on middle plane 0 at first.
    h.get_by_role_and_label(egui::accesskit::Role::CheckBox, "bimanual on middle plane").click();
    h.step();
    h.step();
    assert_eq!(h.state().app.doc().settings.bimanual, Some(0));
    // Middle plane 1 (across the box's middle axis), as the combo box sets it.
    let mut settings = h.state().app.doc().settings.clone();
    settings.bimanual = Some(1);
    let before = h.state().app.run().generation;
    h.state_mut().app.push(Action::SetSettings(settings));
    h.step();
    step_until(&mut h, "the bimanual run", |a| {
        a.run().generation > before && a.run().state == RunState::Done
    });
    let grasps = &h.state().app.run().grasps;
    let r = h.state().app.run().result.as_ref().map(|r| (r.candidates, r.force_closure));
    assert!(!grasps.is_empty(), "a bimanual set on middle plane 1: {r:?}, {:?}", h.state().app.run().state);
    // Every contact lies on its grasp's half of plane 1 (a right hand: the negative half).
    let p = &planes[1];
    for g in grasps {
        let half = g.half.unwrap_or_else(|| panic!("grasp {} has no half", g.id));
        for c in &g.contacts {
            let s = (c.point - p.point).dot(&p.normal);
            let on = match half {
                semgrasp_core::grasp::planner::Half::Positive => s > -1e-6,
                semgrasp_core::grasp::planner::Half::Negative => s < 1e-6,
            };
            assert!(on, "grasp {} contact {:.1} mm on the wrong side of middle plane 1", g.id, s * 1e3);
        }
    }
    // The teacher moves a middle plane (0 of the bleach bottle, big enough for a hand on either
    // half) into the right hand's half, past the twentieth of the contacts found on the box's own
    // plane: the new run keeps every contact behind the moved plane (a planner still on the box's
    // plane would give the old set back, those nearest contacts included).
    let path = semgrasp_testdata::require("objects/ycb_021_bleach_cleanser/textured.obj");
    h.state_mut().app.push(Action::Open(path));
    h.step();
    let mut settings = h.state().app.doc().settings.clone();
    settings.candidates = 300;
    settings.bimanual = Some(0);
    let before = h.state().app.run().generation;
    h.state_mut().app.push(Action::SetSettings(settings));
    h.step();
    step_until(&mut h, "the run on the bottle", |a| {
        a.run().generation > before && a.run().state == RunState::Done
    });
    let p = h.state().app.object().model.properties.middle_planes[0].clone();
    let grasps = &h.state().app.run().grasps;
    let mut depth: Vec<f64> =
        grasps.iter().flat_map(|g| g.contacts.iter().map(|c| (c.point - p.point).dot(&p.normal))).collect();
    depth.sort_by(f64::total_cmp);
    assert!(depth.len() > 20, "{} contacts on the bottle's right half", depth.len());
    let q = depth[depth.len() * 19 / 20];
    let moved = semgrasp_core::semantics::obb::Plane { point: p.point + p.normal * q, normal: p.normal };
    let mut settings = h.state().app.doc().settings.clone();
    settings.middle_planes[0] = Some(moved.clone());
    let before = h.state().app.run().generation;
    h.state_mut().app.push(Action::SetSettings(settings));
    h.step();
    step_until(&mut h, "the run on the moved plane", |a| {
        a.run().generation > before && a.run().state == RunState::Done
    });
    assert_eq!(h.state().app.middle_planes()[0], moved);
    let grasps = &h.state().app.run().grasps;
    assert!(
        !grasps.is_empty(),
        "no grasp behind the moved plane (q {q}): {:?}",
        h.state().app.run().result.as_ref().map(|r| (r.candidates, r.force_closure, &r.stats.rejections))
    );
    for g in grasps {
        for c in &g.contacts {
            let s = (c.point - moved.point).dot(&moved.normal);
            assert!(
                s < 1e-6,
                "grasp {} contact {:.1} mm on the wrong side of the moved plane",
                g.id,
                s * 1e3
            );
        }
    }
}

#[test]
fn with_tables_under_the_stable_planes_the_status_counts_the_grasps_of_each_plane() {
    let object = LoadedObject::open(None).unwrap();
    let planes = object.model.properties.stable_planes.len();
    let app = App::new(object, Arc::new(|| {})).unwrap();
    let mut h = harness(app);
    let mut settings = h.state().app.doc().settings.clone();
    settings.candidates = 300;
    settings.stable_planes = true;
    let before = h.state().app.run().generation;
    h.state_mut().app.push(Action::SetSettings(settings));
    h.step();
    step_until(&mut h, "the run on the tables", |a| {
        a.run().generation > before && a.run().state == RunState::Done
    });
    h.step();
    let grasps = h.state().app.run().grasps.clone();
    let counts: Vec<usize> =
        (0..planes).map(|k| grasps.iter().filter(|g| g.stable_planes.contains(&k)).count()).collect();
    assert!(counts.iter().sum::<usize>() > 0, "{counts:?}");
    let want = format!(
        "grasps per stable plane: {}",
        counts.iter().enumerate().map(|(k, n)| format!("{k}: {n}")).collect::<Vec<_>>().join(" · ")
    );
    h.get_by_label(&want);
}

#[test]
fn a_bimanual_pair_is_drawn_as_two_hands_and_a_regrasp_as_the_object_on_both_planes() {
    use semgrasp_app::viewport::build_scene;
    use semgrasp_view::PickTarget;
    // The bleach bottle: big enough for a hand on each half of its middle plane 0.
    let path = semgrasp_testdata::require("objects/ycb_021_bleach_cleanser/textured.obj");
    let object = LoadedObject::open(Some(&path)).unwrap();
    let app = App::new(object, Arc::new(|| {})).unwrap();
    let mut h = harness(app);
    let mut settings = h.state().app.doc().settings.clone();
    settings.candidates = 300;
    settings.side = semgrasp_app::document::SideChoice::Both;
    settings.bimanual = Some(0);
    h.state_mut().app.push(Action::SetSettings(settings.clone()));
    h.step();
    step_until(&mut h, "the bimanual run", |a| a.run().state == RunState::Done && a.run().generation >= 2);
    let grasps = h.state().app.run().grasps.clone();
    let (i, g) =
        grasps.iter().enumerate().find(|(_, g)| !g.bimanual_pairs.is_empty()).expect("a bimanual pair");
    let j = g.bimanual_pairs[0];
    assert_ne!(grasps[j].half, g.half, "partners grasp opposite halves");
    h.state_mut().app.push(Action::SelectGrasp(Some(i)));
    h.step();
    let (scene, _) = build_scene(&h.state().app, None);
    let hands = |scene: &semgrasp_render::RenderScene, k: usize| {
        scene.instances.iter().filter(|x| x.pick == PickTarget::Grasp(k).id()).count()
    };
    assert!(hands(&scene, i) > 0 && hands(&scene, j) > 0, "grasp {i} and its partner {j} are both drawn");

    // Regrasps (on the cracker box: its grasps are often feasible on two faces): tables under the
    // stable planes; a grasp feasible on planes K and L, the object standing on K: the object on
    // L is drawn beside it, its plane L turned down onto the table.
    let path = semgrasp_testdata::require("objects/ycb_003_cracker_box/textured.obj");
    h.state_mut().app.push(Action::Open(path));
    h.step();
    settings.side = semgrasp_app::document::SideChoice::Right;
    settings.bimanual = None;
    settings.stable_planes = true;
    settings.candidates = 1200;
    h.state_mut().app.push(Action::SetSettings(settings));
    h.step();
    step_until(&mut h, "the run with tables", |a| {
        a.run().state == RunState::Done && a.run().grasps.iter().all(|g| g.half.is_none())
    });
    let grasps = h.state().app.run().grasps.clone();
    let (i, g) = grasps.iter().enumerate().find(|(_, g)| !g.regrasp_pairs.is_empty()).expect("a regrasp");
    let [k, l] = g.regrasp_pairs[0];
    h.state_mut().app.push(Action::SelectGrasp(Some(i)));
    h.state_mut().app.push(Action::ShowStablePlane(Some(k)));
    h.step();
    let planes = h.state().app.stable_planes();
    let (scene, _) = build_scene(&h.state().app, None);
    let objects: Vec<_> = scene.instances.iter().filter(|x| x.pick == PickTarget::Object.id()).collect();
    assert_eq!(objects.len(), 2, "the object on plane {k} and, beside it, on plane {l}");
    let m = objects[1].transform.cast::<f64>();
    let down = m.transform_vector(&planes[l].normal);
    assert!((down - planes[k].normal).norm() < 1e-5, "plane {l} is turned onto plane {k}'s table: {down}");
    let at = m.transform_point(&planes[l].point);
    let d = (at - planes[k].point).dot(&planes[k].normal);
    assert!(d.abs() < 1e-5, "the copy rests on the same table ({:.3} mm off)", d * 1e3);
    assert!(hands(&scene, i) >= 2, "the same hand on both");
    h.state_mut().app.push(Action::ShowStablePlane(None));
    h.step();
    let (scene, _) = build_scene(&h.state().app, None);
    assert_eq!(scene.instances.iter().filter(|x| x.pick == PickTarget::Object.id()).count(), 1);
}
