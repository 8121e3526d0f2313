//! The side panels and the top bar. Every change they make is an [`Action`] queued for the sync
//! point; they read the state as the last sync left it.
//!
//! In: [`AppUi`]. Out: actions; the placing mode.

use super::document::SideChoice;
use super::state::{Action, RunState};
use super::ui::{AppUi, PlaceKind};
use nalgebra::{Translation3, UnitQuaternion};
use semgrasp_core::semantics::annotation::{Annotation, Role};
use semgrasp_core::semantics::primitive::PrimitiveShape;

/// Open, save, undo, redo, frame, overlays.
pub fn top_bar(s: &mut AppUi, ui: &mut egui::Ui) {
    egui::Panel::top("top").show(ui, |ui| {
        ui.horizontal_wrapped(|ui| {
            if ui.button("Open…").clicked()
                && let Some(p) =
                    rfd::FileDialog::new().add_filter("mesh", &["obj", "ply", "stl", "iv", "xml"]).pick_file()
            {
                s.app.push(Action::Open(p));
            }
            ui.menu_button("Recent", |ui| {
                if s.app.recent().is_empty() {
                    ui.label("nothing yet");
                }
                for p in s.app.recent().to_vec() {
                    if ui.button(p.display().to_string()).clicked() {
                        s.app.push(Action::Open(p));
                    }
                }
            });
            if ui.button("Open from database…").clicked()
                && let Some(p) =
                    rfd::FileDialog::new().add_filter("semgrasp database", &["db", "sqlite"]).pick_file()
            {
                let name = s.app.object().name.clone();
                s.app.push(Action::OpenFromStore(p, name));
            }
            if ui.button("Save to database…").clicked()
                && let Some(p) = rfd::FileDialog::new().add_filter("semgrasp database", &["db"]).save_file()
            {
                s.app.push(Action::SaveToStore(p));
            }
            ui.separator();
            if ui.add_enabled(s.app.history().can_undo(), egui::Button::new("Undo")).clicked() {
                s.app.push(Action::Undo);
            }
            if ui.add_enabled(s.app.history().can_redo(), egui::Button::new("Redo")).clicked() {
                s.app.push(Action::Redo);
            }
            if ui.button("Frame").clicked() {
                s.app.push(Action::Frame);
            }
            ui.separator();
            let mut show = s.app.show();
            ui.checkbox(&mut show.stable_planes, "stable planes");
            ui.checkbox(&mut show.middle_planes, "middle planes");
            ui.checkbox(&mut show.superquadrics, "superquadrics");
            ui.checkbox(&mut show.primitives, "primitives");
            ui.checkbox(&mut show.contacts, "contacts");
            ui.checkbox(&mut show.cones, "cones");
            ui.checkbox(&mut show.approaches, "approaches");
            ui.checkbox(&mut show.hands, "hands");
            ui.checkbox(&mut show.grid, "grid");
            if show != s.app.show() {
                s.app.push(Action::SetShow(show));
            }
            if let Some(link) = &s.app.store() {
                ui.separator();
                ui.label(format!("database: {}", link.path.display()));
            }
        });
        if !s.app.status().is_empty() {
            ui.label(egui::RichText::new(s.app.status()).small());
        }
    });
}

/// Object, stable planes and primitives.
pub fn left(s: &mut AppUi, ui: &mut egui::Ui) {
    egui::Panel::left("left").default_size(280.0).show(ui, |ui| {
        egui::ScrollArea::vertical().show(ui, |ui| {
            let o = &s.app.object();
            ui.heading(&o.name);
            ui.label(format!(
                "{} triangles, {} superquadrics",
                o.model.mesh.triangles.len(),
                o.superquadrics.len()
            ));
            super::mass_panel::mass(&mut s.app, ui);
            ui.separator();
            if super::plane_panel::stable_planes(&mut s.app, ui, s.plane_points.is_some()) {
                s.plane_points = if s.plane_points.is_some() { None } else { Some(Vec::new()) };
                s.placing = None;
            }
            ui.separator();
            ui.strong("Primitives");
            ui.horizontal_wrapped(|ui| {
                ui.label("place:");
                for kind in PlaceKind::ALL {
                    if ui.selectable_label(s.placing == Some(kind), kind.label()).clicked() {
                        s.placing = if s.placing == Some(kind) { None } else { Some(kind) };
                    }
                }
            });
            let rows: Vec<String> = s
                .app
                .doc()
                .annotations
                .iter()
                .map(|a| format!("{} ({}, {})", a.name, role_name(a.role), a.tag))
                .collect();
            for (i, text) in rows.into_iter().enumerate() {
                if ui.selectable_label(s.app.selected_primitive() == Some(i), text).clicked() {
                    s.app.push(Action::SelectPrimitive(Some(i)));
                }
            }
            if let Some(i) = s.app.selected_primitive()
                && let Some(a) = s.app.doc().annotations.get(i)
            {
                ui.separator();
                ui.horizontal(|ui| {
                    ui.label("gizmo:");
                    for (kind, label) in [
                        (super::gizmo::GizmoKind::Move, "move"),
                        (super::gizmo::GizmoKind::Rotate, "rotate"),
                        (super::gizmo::GizmoKind::Scale, "scale"),
                    ] {
                        if ui.selectable_label(s.gizmo.kind == kind, label).clicked() {
                            s.gizmo.kind = kind;
                        }
                    }
                });
                let mut edited = a.clone();
                editor(ui, &mut edited);
                if edited != *a {
                    s.app.push(Action::UpdatePrimitive(i, edited));
                }
                if ui.button("Delete").clicked() {
                    s.app.push(Action::DeletePrimitive(i));
                }
            }
        });
    });
}

fn role_name(r: Role) -> &'static str {
    match r {
        Role::Obstacle => "obstacle",
        Role::MustTouch => "must touch",
    }
}

/// Numeric editing of one primitive: name, role, tag, dimensions, position (mm), rotation (°).
fn editor(ui: &mut egui::Ui, a: &mut Annotation) {
    ui.horizontal(|ui| {
        let l = ui.label("name");
        ui.text_edit_singleline(&mut a.name).labelled_by(l.id);
    });
    ui.horizontal(|ui| {
        ui.radio_value(&mut a.role, Role::Obstacle, "obstacle");
        ui.radio_value(&mut a.role, Role::MustTouch, "must touch");
    });
    ui.horizontal(|ui| {
        let l = ui.label("tag");
        ui.text_edit_singleline(&mut a.tag).labelled_by(l.id);
    });
    let mm = |ui: &mut egui::Ui, label: &str, v: &mut f64| {
        let mut x = *v * 1e3;
        let l = ui.label(label);
        if ui
            .add(egui::DragValue::new(&mut x).speed(0.5).range(0.1..=1000.0).suffix(" mm"))
            .labelled_by(l.id)
            .changed()
        {
            *v = x * 1e-3;
        }
    };
    ui.horizontal_wrapped(|ui| match &mut a.shape {
        PrimitiveShape::Box { half_extents } => {
            for (k, l) in ["hx", "hy", "hz"].iter().enumerate() {
                mm(ui, l, &mut half_extents[k]);
            }
        }
        PrimitiveShape::Sphere { radius } => mm(ui, "r", radius),
        PrimitiveShape::Cylinder { radius, half_height }
        | PrimitiveShape::Cone { radius, half_height }
        | PrimitiveShape::Capsule { radius, half_height } => {
            mm(ui, "r", radius);
            mm(ui, "h/2", half_height);
        }
    });
    let mut t = a.pose.translation.vector * 1e3;
    let (r, p, y) = a.pose.rotation.euler_angles();
    let mut e = [r.to_degrees(), p.to_degrees(), y.to_degrees()];
    let mut moved = false;
    ui.horizontal(|ui| {
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            let l = ui.label(*axis);
            moved |=
                ui.add(egui::DragValue::new(&mut t[k]).speed(0.5).suffix(" mm")).labelled_by(l.id).changed();
        }
    });
    ui.horizontal(|ui| {
        for (v, axis) in e.iter_mut().zip(["roll", "pitch", "yaw"]) {
            let l = ui.label(axis);
            moved |= ui.add(egui::DragValue::new(v).speed(1.0).suffix("°")).labelled_by(l.id).changed();
        }
    });
    if moved {
        a.pose.translation = Translation3::from(t * 1e-3);
        a.pose.rotation =
            UnitQuaternion::from_euler_angles(e[0].to_radians(), e[1].to_radians(), e[2].to_radians());
    }
}

/// Planner settings, run status, grasp list, quality histogram, grasp details.
pub fn right(s: &mut AppUi, ui: &mut egui::Ui) {
    egui::Panel::right("right").default_size(320.0).show(ui, |ui| {
        egui::ScrollArea::vertical().show(ui, |ui| {
            ui.strong("Plan");
            let mut st = s.app.doc().settings.clone();
            ui.horizontal(|ui| {
                egui::ComboBox::from_label("hand").selected_text(&st.hand).show_ui(ui, |ui| {
                    for (name, _) in semgrasp_core::grasp::hand::builtin::builtin().unwrap_or_default() {
                        let family = name
                            .strip_suffix("_right")
                            .or(name.strip_suffix("_left"))
                            .unwrap_or(&name)
                            .to_string();
                        ui.selectable_value(&mut st.hand, family.clone(), family);
                    }
                });
            });
            ui.horizontal(|ui| {
                ui.radio_value(&mut st.side, SideChoice::Right, "right");
                ui.radio_value(&mut st.side, SideChoice::Left, "left");
                ui.radio_value(&mut st.side, SideChoice::Both, "both");
            });
            if let Some(h) = s.app.hands().hands.first() {
                ui.horizontal_wrapped(|ui| {
                    ui.label("preshapes");
                    for p in &h.hand.preshapes {
                        let mut on = st.preshapes.is_empty() || st.preshapes.contains(&p.name);
                        if ui.checkbox(&mut on, &p.name).changed() {
                            let mut set: Vec<String> = if st.preshapes.is_empty() {
                                h.hand.preshapes.iter().map(|q| q.name.clone()).collect()
                            } else {
                                st.preshapes.clone()
                            };
                            set.retain(|n| n != &p.name);
                            if on {
                                set.push(p.name.clone());
                            }
                            st.preshapes = if set.len() == h.hand.preshapes.len() { Vec::new() } else { set };
                        }
                    }
                });
            }
            let mut custom = st.friction.is_some();
            ui.horizontal(|ui| {
                ui.checkbox(&mut custom, "friction");
                let mut mu = st.friction.unwrap_or(0.5);
                let l = ui.label("μ");
                ui.add_enabled(custom, egui::DragValue::new(&mut mu).speed(0.01).range(0.05..=2.0))
                    .labelled_by(l.id);
                st.friction = custom.then_some(mu);
            });
            ui.checkbox(&mut st.stable_planes, "tables under stable planes");
            ui.horizontal(|ui| {
                let mut on = st.bimanual.is_some();
                let check = ui.checkbox(&mut on, "bimanual on middle plane");
                let mut k = st.bimanual.unwrap_or(0);
                ui.add_enabled_ui(on, |ui| {
                    egui::ComboBox::from_id_salt("bimanual plane")
                        .selected_text(k.to_string())
                        .show_ui(ui, |ui| {
                            for (i, axis) in ["longest", "middle", "shortest"].iter().enumerate() {
                                ui.selectable_value(&mut k, i, format!("{i} (across the {axis} axis)"));
                            }
                        })
                        .response
                        .labelled_by(check.id);
                });
                st.bimanual = on.then_some(k);
            });
            if let Some(k) = st.bimanual {
                let computed = s.app.object().model.properties.middle_planes[k.min(2)].clone();
                super::plane_panel::middle_plane(ui, &mut st, k, &computed);
            }
            ui.horizontal(|ui| {
                let l = ui.label("candidates");
                ui.add(egui::DragValue::new(&mut st.candidates).range(16..=20000)).labelled_by(l.id);
                let l = ui.label("keep");
                ui.add(egui::DragValue::new(&mut st.max_grasps).range(1..=1000)).labelled_by(l.id);
            });
            if st != s.app.doc().settings {
                s.app.push(Action::SetSettings(st));
            }
            ui.separator();
            run_status(s, ui);
            ui.separator();
            grasps(s, ui);
        });
    });
}

fn run_status(s: &mut AppUi, ui: &mut egui::Ui) {
    let r = &s.app.run();
    let (done, total, fc) = r.progress;
    let state = match &r.state {
        RunState::Queued => "queued".to_string(),
        RunState::Running => format!("planning: {done} / {total} candidates, {fc} force closure"),
        RunState::Done => format!("done: {} grasps from {total} candidates", r.grasps.len()),
        RunState::Failed(m) => format!("failed: {m}"),
    };
    ui.label(state);
    if total > 0 {
        ui.add(egui::ProgressBar::new(done as f32 / total as f32));
    }
    if let Some(t) = r.first_grasp {
        ui.label(format!("first grasp {:.0} ms after the edit; {} runs cancelled", t * 1e3, r.cancelled));
    }
    if s.app.doc().settings.stable_planes {
        ui.label(per_plane(&r.grasps, s.app.stable_planes().len()));
    }
}

/// "grasps per stable plane: 0: 12 · 1: 3 · ...": how many grasps are feasible on each.
pub fn per_plane(
    grasps: &[std::sync::Arc<semgrasp_core::grasp::planner::PlannedGrasp>],
    planes: usize,
) -> String {
    let counts: Vec<String> = (0..planes)
        .map(|k| format!("{k}: {}", grasps.iter().filter(|g| g.stable_planes.contains(&k)).count()))
        .collect();
    format!("grasps per stable plane: {}", counts.join(" · "))
}

fn grasps(s: &mut AppUi, ui: &mut egui::Ui) {
    let list = s.app.run().grasps.clone();
    ui.strong(format!("Grasps ({})", list.len()));
    if !list.is_empty() {
        let max = list.iter().map(|g| g.epsilon).fold(0.0, f64::max).max(1e-9);
        let bins = 20;
        let mut counts = vec![0usize; bins];
        for g in &list {
            counts[((g.epsilon / max * bins as f64) as usize).min(bins - 1)] += 1;
        }
        let bars: Vec<egui_plot::Bar> = counts
            .iter()
            .enumerate()
            .map(|(i, &c)| {
                egui_plot::Bar::new((i as f64 + 0.5) * max / bins as f64, c as f64).width(max / bins as f64)
            })
            .collect();
        egui_plot::Plot::new("epsilon histogram").height(90.0).allow_zoom(false).allow_drag(false).show(
            ui,
            |p| {
                p.bar_chart(egui_plot::BarChart::new("epsilon", bars));
            },
        );
    }
    egui::ScrollArea::vertical().id_salt("grasp list").max_height(220.0).show(ui, |ui| {
        for (i, g) in list.iter().enumerate() {
            let hand = s.app.hands().hands.get(g.hand).map_or("?", |h| h.hand.name.as_str());
            let text = format!("#{i} ε {:.4}  {hand} {}", g.epsilon, g.preshape);
            if ui.selectable_label(s.app.selected_grasp() == Some(i), text).clicked() {
                s.app.push(Action::SelectGrasp(Some(i)));
            }
        }
    });
    if let Some(i) = s.app.selected_grasp()
        && let Some(g) = list.get(i)
    {
        ui.separator();
        ui.label(format!("ε = {:.5} (upper {:.5}), volume {:.3e}", g.epsilon, g.epsilon_upper, g.volume));
        ui.label(format!("{} contacts; stable planes {:?}", g.contacts.len(), g.stable_planes));
        for (k, f) in g.forces.iter().enumerate() {
            ui.label(format!("f{k} = ({:.2}, {:.2}, {:.2}) N", f[0], f[1], f[2]));
        }
        if let Some(h) = s.app.hands().hands.get(g.hand) {
            egui::Grid::new("dofs").striped(true).show(ui, |ui| {
                ui.label("DOF");
                ui.label("θ");
                ui.label("τ (N·m)");
                ui.label("θ_ref");
                ui.end_row();
                for (k, d) in h.hand.dofs.iter().enumerate() {
                    ui.label(&d.name);
                    ui.label(format!("{:.3}", g.dofs.get(k).copied().unwrap_or(f64::NAN)));
                    ui.label(format!("{:.4}", g.torques.get(k).copied().unwrap_or(f64::NAN)));
                    ui.label(format!("{:.3}", g.theta_ref.get(k).copied().unwrap_or(f64::NAN)));
                    ui.end_row();
                }
            });
        }
    }
}
