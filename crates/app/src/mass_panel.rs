//! The object's mass in the left panel: the model's figure and how it is spread (the file's,
//! else the material table's body), or the teacher's own ("given mass"), an undoable planner
//! setting that the grip holds and saving stores.
//!
//! In: the [`App`] as the last sync left it. Out: an [`Action::SetSettings`] when the teacher
//! changes it.

use super::state::{Action, App};

/// Draws the mass row and pushes the change.
pub fn mass(app: &mut App, ui: &mut egui::Ui) {
    let p = &app.object().model.properties;
    let (model_mass, body) = (p.mass, p.mass_body.clone());
    let mut st = app.doc().settings.clone();
    ui.horizontal(|ui| {
        let mut given = st.mass.is_some();
        let check = ui.checkbox(&mut given, "given mass");
        let mut kg = st.mass.unwrap_or(model_mass);
        ui.add_enabled(given, egui::DragValue::new(&mut kg).speed(0.001).range(0.001..=1000.0).suffix(" kg"))
            .labelled_by(check.id);
        st.mass = given.then_some(kg);
    });
    if st.mass.is_none() {
        ui.label(egui::RichText::new(format!("{model_mass:.3} kg ({body})")).small());
    }
    if st != app.doc().settings {
        app.push(Action::SetSettings(st));
    }
}
