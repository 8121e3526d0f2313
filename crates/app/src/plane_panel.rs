//! The stable-plane section of the left panel: every plane the object rests on (computed, the
//! teacher's edits of them, the teacher's new ones), which one the object stands on in the view,
//! and the edits — tilt the plane shown, reset an edit, delete a plane made by hand, make one
//! from three picked points.
//!
//! In: the [`App`] as the last sync left it. Out: [`Action`]s; whether the three-point picking
//! mode was toggled.

use super::state::{Action, App};
use nalgebra::Vector3;

/// A normal's direction as (tilt from straight down, azimuth about z), degrees.
pub fn angles(n: &Vector3<f64>) -> (f64, f64) {
    let n = n.normalize();
    let tilt = (-n.z).clamp(-1.0, 1.0).acos().to_degrees();
    let azimuth = if n.x.hypot(n.y) < 1e-12 { 0.0 } else { n.y.atan2(n.x).to_degrees() };
    (tilt, azimuth)
}

/// The unit normal of (tilt from straight down, azimuth about z), degrees.
pub fn normal(tilt: f64, azimuth: f64) -> Vector3<f64> {
    let (t, a) = (tilt.to_radians(), azimuth.to_radians());
    Vector3::new(t.sin() * a.cos(), t.sin() * a.sin(), -t.cos())
}

/// Draws the section; returns true when "add a plane from 3 picked points" was clicked.
pub fn stable_planes(app: &mut App, ui: &mut egui::Ui, picking: bool) -> bool {
    ui.strong("Stable planes");
    let mut stand = app.stable_plane();
    ui.radio_value(&mut stand, None, "object frame");
    let computed = app.object().model.properties.stable_planes.len();
    let planes = app.stable_planes();
    let doc_planes = app.doc().planes.clone();
    let mut actions = Vec::new();
    let mut new_planes = doc_planes.iter().enumerate().filter(|(_, p)| p.replaces.is_none());
    for (k, plane) in planes.iter().enumerate() {
        ui.horizontal(|ui| {
            let (edit, label) = if k < computed {
                let edit = doc_planes.iter().position(|p| p.replaces == Some(k));
                let mark = if edit.is_some() { " (edited)" } else { "" };
                (edit, format!("plane {k}: p = {:.3}{mark}", plane.probability))
            } else {
                let (j, p) = new_planes.next().map_or((None, "?".into()), |(j, p)| (Some(j), p.name.clone()));
                (j, format!("plane {k}: {p} (by hand)"))
            };
            ui.radio_value(&mut stand, Some(k), label);
            if let Some(j) = edit {
                let button = if k < computed { "reset" } else { "delete" };
                if ui.small_button(button).clicked() {
                    actions.push(Action::DeletePlane(j));
                }
            }
        });
    }
    if let Some(k) = stand
        && let Some(plane) = planes.get(k)
    {
        let (mut tilt, mut azimuth) = angles(&plane.normal);
        let before = (tilt, azimuth);
        ui.horizontal(|ui| {
            ui.label(format!("plane {k} normal:"));
            ui.add(egui::DragValue::new(&mut tilt).range(0.0..=180.0).speed(0.5).suffix("° tilt"));
            ui.add(egui::DragValue::new(&mut azimuth).range(-180.0..=180.0).speed(0.5).suffix("° azimuth"));
        });
        if (tilt, azimuth) != before {
            actions.push(Action::SetPlaneNormal(k, normal(tilt, azimuth)));
        }
    }
    if actions.is_empty() && stand != app.stable_plane() {
        actions.push(Action::ShowStablePlane(stand));
    }
    for a in actions {
        app.push(a);
    }
    ui.selectable_label(picking, "add a plane from 3 picked points").clicked()
}

/// The bimanual middle plane `k` moved and turned from the bounding box's own (`computed`):
/// drag values for its offset along the box's normal (mm) and its normal's tilt and azimuth, and
/// a reset. Changes `settings` (the caller queues them).
pub fn middle_plane(
    ui: &mut egui::Ui,
    settings: &mut super::document::PlanSettings,
    k: usize,
    computed: &semgrasp_core::semantics::obb::Plane,
) {
    let k = k.min(2);
    let current = settings.middle_planes[k].clone().unwrap_or_else(|| computed.clone());
    let mut offset = (current.point - computed.point).dot(&computed.normal) * 1e3;
    let (mut tilt, mut azimuth) = angles(&current.normal);
    let before = (offset, tilt, azimuth);
    ui.horizontal(|ui| {
        ui.label(format!("middle plane {k}:"));
        ui.add(egui::DragValue::new(&mut offset).speed(0.5).suffix(" mm"));
        ui.add(egui::DragValue::new(&mut tilt).range(0.0..=180.0).speed(0.5).suffix("° tilt"));
        ui.add(egui::DragValue::new(&mut azimuth).range(-180.0..=180.0).speed(0.5).suffix("° azimuth"));
        if settings.middle_planes[k].is_some() && ui.small_button("reset").clicked() {
            settings.middle_planes[k] = None;
        }
    });
    if (offset, tilt, azimuth) != before {
        let n = if (tilt, azimuth) == (before.1, before.2) { current.normal } else { normal(tilt, azimuth) };
        settings.middle_planes[k] = Some(semgrasp_core::semantics::obb::Plane {
            point: computed.point + computed.normal * (offset * 1e-3),
            normal: n,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_and_normals_are_inverse() {
        for n in [Vector3::new(0.3, -0.2, -0.9), Vector3::new(-1.0, 0.0, 0.0), Vector3::new(0.0, 0.5, 0.7)] {
            let (t, a) = angles(&n);
            assert!((normal(t, a) - n.normalize()).norm() < 1e-12, "{n}");
        }
        assert_eq!(angles(&-Vector3::z()), (0.0, 0.0));
        assert!((normal(90.0, 90.0) - Vector3::y()).norm() < 1e-12);
    }
}
