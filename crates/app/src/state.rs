//! The app's state and the one place it changes: UI actions are data ([`Action`]) queued by the
//! panels and applied by [`App::sync`] once per frame, together with the planner worker's
//! events.
//!
//! In: actions, worker events. Out: the document (with undo), the live grasp set of the newest
//! generation, the view, status text, and writes to the attached object database (annotations
//! as they change, grasps when a run finishes).

mod access;
mod persist;
mod planes;
mod run;

pub use run::{RunState, RunView};

use super::camera::OrbitCamera;
use super::document::{Document, History, PlanSettings};
use super::loaded::{AppError, HandSet, LoadedObject};
use super::worker::{DEBOUNCE, PlanRequest, PlannerWorker, Wake};
use semgrasp_core::semantics::annotation::Annotation;
use semgrasp_store::Store;
use semgrasp_view::{Assets, Show};
use std::path::PathBuf;
use std::sync::Arc;

/// What the teacher did.
#[derive(Debug, Clone)]
pub enum Action {
    /// Add a primitive (and select it).
    AddPrimitive(Annotation),
    /// Replace primitive `0`.
    UpdatePrimitive(usize, Annotation),
    /// Delete primitive `0`.
    DeletePrimitive(usize),
    /// Add a stable plane modelled by hand.
    AddPlane(super::document::ManualPlane),
    /// Delete manual plane `0` (an index into the document's planes; for an edit of a computed
    /// plane, the computed one comes back).
    DeletePlane(usize),
    /// Tilt stable plane `0` (an index into [`App::stable_planes`]) to outward normal `1`; it is
    /// moved to support the hull. A computed plane is edited (a manual plane replaces it at its
    /// index, keeping its probability), a manual one changes.
    SetPlaneNormal(usize, nalgebra::Vector3<f64>),
    /// New planner settings.
    SetSettings(PlanSettings),
    /// Undo the last edit.
    Undo,
    /// Redo the last undone edit.
    Redo,
    /// Select a primitive.
    SelectPrimitive(Option<usize>),
    /// Select a grasp (index into the shown list).
    SelectGrasp(Option<usize>),
    /// Stand the object on stable plane `0` (None: show all planes as overlay settings say).
    ShowStablePlane(Option<usize>),
    /// Overlays.
    SetShow(Show),
    /// Open a mesh file.
    Open(PathBuf),
    /// Open an object from a database.
    OpenFromStore(PathBuf, String),
    /// Save the object, annotations and grasps into a database (and keep it attached).
    SaveToStore(PathBuf),
    /// Frame the object.
    Frame,
    /// Orbit the camera by a pointer drag (points).
    Orbit(f32, f32),
    /// Pan the camera by a pointer drag (points) in a viewport this many points high.
    Pan(f32, f32, f32),
    /// Zoom the camera by wheel steps.
    Zoom(f32),
    /// Tell the teacher something in the status line (a viewport's GPU failure, a picking
    /// error, a plane that cannot be made).
    Report(String),
}

/// An attached object database.
#[derive(Debug)]
pub struct StoreLink {
    /// Its file.
    pub path: PathBuf,
    /// The open database.
    pub store: Store,
}

/// The whole app state. Its fields are read through accessors ([`access`]) and change only
/// through [`Action`]s applied at [`App::sync`] (and the worker's events there).
#[derive(Debug)]
pub struct App {
    /// The object.
    object: LoadedObject,
    /// The teacher's document.
    doc: Document,
    /// Its undo history.
    history: History,
    /// Hands of the current settings.
    hands: HandSet,
    /// Shared unit meshes.
    assets: Assets,
    /// The planner worker.
    worker: PlannerWorker,
    /// The run shown.
    run: RunView,
    /// Camera.
    camera: OrbitCamera,
    /// Overlays.
    show: Show,
    /// Selected primitive.
    selected_primitive: Option<usize>,
    /// Selected grasp.
    selected_grasp: Option<usize>,
    /// The stable plane the object stands on in the view.
    stable_plane: Option<usize>,
    /// The attached database.
    store: Option<StoreLink>,
    /// Status line (last error or notice).
    status: String,
    /// Recently opened files, newest first.
    recent: Vec<PathBuf>,
    /// The contact patches of [`App::stable_planes`], made again at the sync point when those
    /// change (so the viewport's meshes are not remade every frame).
    patches: semgrasp_view::Patches,
    pending: Vec<Action>,
}

impl App {
    /// Opens `object` and starts planning it; `wake` repaints the UI.
    pub fn new(object: LoadedObject, wake: Wake) -> Result<App, AppError> {
        let doc = Document::default();
        let assets = Assets::default();
        let hands = HandSet::load(&doc.settings, &assets)?;
        let worker = PlannerWorker::spawn(wake, DEBOUNCE, PlannerWorker::default_threads())
            .map_err(|e| AppError::Open { name: "the planner thread".into(), source: e.into() })?;
        let camera = OrbitCamera::framing(&object.model);
        let mut app = App {
            object,
            doc,
            history: History::default(),
            hands,
            assets,
            worker,
            run: RunView::queued(0, 0, Vec::new()),
            camera,
            show: Show::default(),
            selected_primitive: None,
            selected_grasp: None,
            stable_plane: None,
            store: None,
            status: String::new(),
            recent: Vec::new(),
            patches: semgrasp_view::Patches::new(&[], 0.0, &[]),
            pending: Vec::new(),
        };
        app.refresh_patches();
        app.replan();
        Ok(app)
    }

    /// Attaches an object database holding this object, with its stored annotations (and the
    /// stable planes stored for it).
    pub fn attach(&mut self, link: StoreLink, annotations: Vec<Annotation>) {
        match link.store.manual_planes(&self.object.name) {
            Ok(planes) => self.doc.planes = planes,
            Err(e) => self.status = format!("{}: stable planes not read: {e}", link.path.display()),
        }
        self.store = Some(link);
        self.doc.annotations = annotations;
        self.history = History::default();
        self.replan();
        self.restore_grasps();
    }

    /// Queues an action for the next sync point.
    pub fn push(&mut self, action: Action) {
        self.pending.push(action);
    }

    /// Every stable plane: the computed ones with the teacher's edits in place, then the
    /// teacher's new ones (`manual_plane::effective`; the document only holds valid ones).
    pub fn stable_planes(&self) -> Vec<semgrasp_core::semantics::stable::StablePlane> {
        let computed = &self.object.model.properties.stable_planes;
        semgrasp_core::semantics::manual_plane::effective(computed, &self.doc.planes)
            .unwrap_or_else(|_| computed.clone())
    }

    /// The middle planes: the bounding box's, with the teacher's moved ones in their place.
    pub fn middle_planes(&self) -> [semgrasp_core::semantics::obb::Plane; 3] {
        let computed = &self.object.model.properties.middle_planes;
        std::array::from_fn(|i| {
            self.doc.settings.middle_planes[i].clone().unwrap_or_else(|| computed[i].clone())
        })
    }

    /// The planner's object resting on [`App::stable_planes`], split by [`App::middle_planes`].
    fn plan_object(&self) -> Arc<semgrasp_core::grasp::planner::PlanObject> {
        let moved = self.doc.settings.middle_planes.iter().any(Option::is_some);
        if self.doc.planes.is_empty() && !moved {
            return self.object.plan.clone();
        }
        let mut o = (*self.object.plan).clone();
        if !self.doc.planes.is_empty() {
            o = o.with_stable_planes(self.stable_planes());
        }
        o.middle_planes = self.middle_planes();
        Arc::new(o)
    }

    /// Asks the worker for a new search of the current document.
    pub fn replan(&mut self) {
        let request = PlanRequest {
            object: self.plan_object(),
            hands: self.hands.hands.clone(),
            annotations: self.doc.annotations.clone(),
            options: self.doc.settings.options(),
        };
        let generation = self.worker.submit(request);
        if matches!(self.run.state, RunState::Running | RunState::Queued) && self.run.generation != 0 {
            self.run.cancelled += 1;
        }
        let cancelled_generations = std::mem::take(&mut self.run.cancelled_generations);
        self.run = RunView::queued(generation, self.run.cancelled, cancelled_generations);
        self.selected_grasp = None;
    }

    fn edit(&mut self, next: Document) {
        if next == self.doc {
            return;
        }
        let previous = std::mem::replace(&mut self.doc, next);
        self.history.record(previous);
        self.document_changed();
    }

    /// An edit of a copy of the document (one undo step when it changes anything).
    fn edit_with(&mut self, change: impl FnOnce(&mut Document)) {
        let mut d = self.doc.clone();
        change(&mut d);
        self.edit(d);
    }

    /// Puts back a document from the history (undo, redo), dropping selections it no longer has.
    fn restore(&mut self, d: Document) {
        self.doc = d;
        self.selected_primitive = self.selected_primitive.filter(|&i| i < self.doc.annotations.len());
        self.document_changed();
    }

    fn document_changed(&mut self) {
        if self.hands.key != (self.doc.settings.hand.clone(), self.doc.settings.side) {
            match HandSet::load(&self.doc.settings, &self.assets) {
                Ok(h) => self.hands = h,
                Err(e) => self.status = e.to_string(),
            }
        }
        if let Some(link) = &mut self.store {
            if let Err(e) = link.store.set_annotations(&self.object.name, &self.doc.annotations) {
                self.status = format!("{}: annotations not saved: {e}", link.path.display());
            } else if let Err(e) = link.store.set_manual_planes(&self.object.name, &self.doc.planes) {
                self.status = format!("{}: stable planes not saved: {e}", link.path.display());
            } else if let Some(Err(e)) =
                self.doc.settings.mass.map(|m| link.store.set_mass(&self.object.name, m))
            {
                self.status = format!("{}: mass not saved: {e}", link.path.display());
            }
        }
        self.replan();
    }

    /// The sync point: applies queued actions, then the worker's events. Returns whether
    /// anything changed.
    pub fn sync(&mut self) -> bool {
        let actions = std::mem::take(&mut self.pending);
        let mut changed = !actions.is_empty();
        for a in actions {
            self.apply(a);
        }
        for e in self.worker.poll() {
            changed = true;
            self.on_event(e);
        }
        self.refresh_patches();
        changed
    }

    /// Remakes the contact patches when the stable planes changed.
    fn refresh_patches(&mut self) {
        let planes = self.stable_planes();
        if !self.patches.is_for(&planes) {
            let m = &self.object.model;
            self.patches =
                semgrasp_view::Patches::new(&m.properties.hull.vertices, m.mesh.diagonal(), &planes);
        }
    }

    fn apply(&mut self, action: Action) {
        match action {
            Action::AddPrimitive(a) => {
                self.selected_primitive = Some(self.doc.annotations.len());
                self.edit_with(|d| d.annotations.push(a));
            }
            Action::UpdatePrimitive(i, a) if i < self.doc.annotations.len() => {
                self.edit_with(|d| d.annotations[i] = a)
            }
            Action::DeletePrimitive(i) if i < self.doc.annotations.len() => {
                self.selected_primitive = None;
                self.edit_with(|d| {
                    d.annotations.remove(i);
                });
            }
            Action::AddPlane(p) => self.edit_with(|d| d.planes.push(p)),
            Action::DeletePlane(k) if k < self.doc.planes.len() => {
                self.stable_plane = None;
                self.edit_with(|d| {
                    d.planes.remove(k);
                });
            }
            Action::SetPlaneNormal(k, n) => self.set_plane_normal(k, n),
            Action::UpdatePrimitive(..) | Action::DeletePrimitive(_) | Action::DeletePlane(_) => {}
            Action::SetSettings(s) => self.edit_with(|d| d.settings = s),
            Action::Undo => {
                if let Some(d) = self.history.undo(&self.doc) {
                    self.restore(d);
                }
            }
            Action::Redo => {
                if let Some(d) = self.history.redo(&self.doc) {
                    self.restore(d);
                }
            }
            Action::SelectPrimitive(i) => self.selected_primitive = i,
            Action::SelectGrasp(i) => self.selected_grasp = i.filter(|&i| i < self.run.grasps.len()),
            Action::ShowStablePlane(k) => {
                let n = self.stable_planes().len();
                match k {
                    Some(k) if k >= n => {
                        self.status = format!(
                            "{} has no stable plane {k}: its planes are 0 to {}",
                            self.object.name,
                            n.saturating_sub(1)
                        );
                    }
                    _ => self.stable_plane = k,
                }
            }
            Action::SetShow(s) => self.show = s,
            Action::Frame => self.camera = OrbitCamera::framing(&self.object.model),
            Action::Orbit(dx, dy) => self.camera.orbit(dx, dy),
            Action::Pan(dx, dy, height) => self.camera.pan(dx, dy, height),
            Action::Zoom(steps) => self.camera.zoom(steps),
            Action::Report(message) => self.status = message,
            Action::Open(path) => match LoadedObject::open(Some(&path)) {
                Ok(o) => self.replace_object(o, Vec::new(), Vec::new(), Some(path)),
                Err(e) => self.status = e.to_string(),
            },
            Action::OpenFromStore(path, name) => self.open_from_store(path, &name),
            Action::SaveToStore(path) => self.save_to_store(path),
        }
    }

    pub(super) fn replace_object(
        &mut self,
        object: LoadedObject,
        annotations: Vec<Annotation>,
        planes: Vec<super::document::ManualPlane>,
        recent: Option<PathBuf>,
    ) {
        self.camera = OrbitCamera::framing(&object.model);
        self.object = object;
        self.doc.annotations = annotations;
        self.doc.planes = planes;
        self.history = History::default();
        self.selected_primitive = None;
        self.stable_plane = None;
        if let Some(p) = recent {
            self.recent.retain(|r| r != &p);
            self.recent.insert(0, p);
            self.recent.truncate(10);
            self.store = None;
        }
        self.status = format!("opened {} in {:.2} s", self.object.name, self.object.seconds);
        self.replan();
    }
}
