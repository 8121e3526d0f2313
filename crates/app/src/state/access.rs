//! Read access to the app state: every field of [`App`] has a getter here, and none a setter
//! (changes go through [`super::Action`]s).

use super::{App, RunView, StoreLink};
use crate::camera::OrbitCamera;
use crate::document::{Document, History};
use crate::loaded::{HandSet, LoadedObject};
use crate::worker::PlannerWorker;
use semgrasp_view::{Assets, Show};
use std::path::PathBuf;

impl App {
    /// The open object.
    pub fn object(&self) -> &LoadedObject {
        &self.object
    }

    /// The teacher's document (annotations, manual planes, planner settings).
    pub fn doc(&self) -> &Document {
        &self.doc
    }

    /// Undo and redo.
    pub fn history(&self) -> &History {
        &self.history
    }

    /// The hands planned for.
    pub fn hands(&self) -> &HandSet {
        &self.hands
    }

    /// Shared render meshes.
    pub fn assets(&self) -> &Assets {
        &self.assets
    }

    /// The planner worker.
    pub fn worker(&self) -> &PlannerWorker {
        &self.worker
    }

    /// The newest run's grasps as they stream in.
    pub fn run(&self) -> &RunView {
        &self.run
    }

    /// The viewport camera.
    pub fn camera(&self) -> &OrbitCamera {
        &self.camera
    }

    /// The overlays shown.
    pub fn show(&self) -> Show {
        self.show
    }

    /// The selected primitive.
    pub fn selected_primitive(&self) -> Option<usize> {
        self.selected_primitive
    }

    /// The selected grasp (index into the shown list).
    pub fn selected_grasp(&self) -> Option<usize> {
        self.selected_grasp
    }

    /// The stable plane the object stands on in the view.
    pub fn stable_plane(&self) -> Option<usize> {
        self.stable_plane
    }

    /// The attached object database.
    pub fn store(&self) -> Option<&StoreLink> {
        self.store.as_ref()
    }

    /// The status line.
    pub fn status(&self) -> &str {
        &self.status
    }

    /// Recently opened files, newest first.
    pub fn recent(&self) -> &[PathBuf] {
        &self.recent
    }

    /// The contact patches of the stable planes (as the last sync left them).
    pub fn patches(&self) -> &semgrasp_view::Patches {
        &self.patches
    }
}
