//! The app's whole UI as one function of the state, so the window shell and the UI tests
//! drive the same code: panels queue [`Action`]s, the viewport handles the camera, picking and
//! placing, and [`AppUi::ui`] calls the sync point first.
//!
//! In: an egui `Ui` (the window's or a test harness's), the app state, the viewport's GPU side
//! when there is one. Out: actions applied at the next sync point; frame-time figures.

use super::gizmo::{Pointer, PrimitiveGizmo};
use super::panels;
use super::state::{Action, App};
use super::viewport::{ViewportGpu, align_z, build_scene};
use nalgebra::{Isometry3, Translation3};
use semgrasp_core::semantics::annotation::{Annotation, Role};
use semgrasp_core::semantics::primitive::PrimitiveShape;
use semgrasp_view::PickTarget;
use std::time::Instant;

/// What the next click on the object places.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlaceKind {
    /// A thin cylinder along the normal, tag `rotation_axis`.
    RotationAxis,
    /// A flat cylinder over the surface, tag `opening`, obstacle.
    Opening,
    /// A box, tag `part`.
    Part,
    /// A box, tag `handle`, must-touch.
    Handle,
    /// A plain box.
    Box,
    /// A plain sphere.
    Sphere,
    /// A plain cylinder.
    Cylinder,
    /// A plain cone.
    Cone,
    /// A plain capsule.
    Capsule,
}

impl PlaceKind {
    /// Every kind, in menu order.
    pub const ALL: [PlaceKind; 9] = [
        PlaceKind::RotationAxis,
        PlaceKind::Opening,
        PlaceKind::Part,
        PlaceKind::Handle,
        PlaceKind::Box,
        PlaceKind::Sphere,
        PlaceKind::Cylinder,
        PlaceKind::Cone,
        PlaceKind::Capsule,
    ];

    /// Menu label.
    pub fn label(self) -> &'static str {
        match self {
            PlaceKind::RotationAxis => "rotation axis",
            PlaceKind::Opening => "opening",
            PlaceKind::Part => "part",
            PlaceKind::Handle => "handle",
            PlaceKind::Box => "box",
            PlaceKind::Sphere => "sphere",
            PlaceKind::Cylinder => "cylinder",
            PlaceKind::Cone => "cone",
            PlaceKind::Capsule => "capsule",
        }
    }

    /// The primitive this kind makes at a surface point with outward `normal`, sized for an
    /// object of diagonal `size`.
    pub fn make(self, point: [f64; 3], normal: [f64; 3], size: f64, index: usize) -> Annotation {
        let s = size * 0.1;
        let (shape, role, tag) = match self {
            PlaceKind::RotationAxis => (
                PrimitiveShape::Cylinder { radius: s * 0.1, half_height: s * 4.0 },
                Role::Obstacle,
                "rotation_axis",
            ),
            PlaceKind::Opening => (
                PrimitiveShape::Cylinder { radius: s * 2.0, half_height: s * 0.3 },
                Role::Obstacle,
                "opening",
            ),
            PlaceKind::Part => (PrimitiveShape::Box { half_extents: [s; 3] }, Role::Obstacle, "part"),
            PlaceKind::Handle => {
                (PrimitiveShape::Box { half_extents: [s, s * 0.6, s * 1.5] }, Role::MustTouch, "handle")
            }
            PlaceKind::Box => (PrimitiveShape::Box { half_extents: [s; 3] }, Role::Obstacle, ""),
            PlaceKind::Sphere => (PrimitiveShape::Sphere { radius: s }, Role::Obstacle, ""),
            PlaceKind::Cylinder => {
                (PrimitiveShape::Cylinder { radius: s, half_height: s }, Role::Obstacle, "")
            }
            PlaceKind::Cone => (PrimitiveShape::Cone { radius: s, half_height: s }, Role::Obstacle, ""),
            PlaceKind::Capsule => {
                (PrimitiveShape::Capsule { radius: s * 0.7, half_height: s }, Role::Obstacle, "")
            }
        };
        Annotation {
            name: format!("{} {}", self.label(), index + 1),
            shape,
            pose: Isometry3::from_parts(Translation3::from(point), align_z(normal.into())),
            role,
            tag: tag.into(),
        }
    }
}

/// Frame times with the planner idle and running (seconds, recent frames).
#[derive(Debug, Clone, Default)]
pub struct FrameTimes {
    /// Idle frames.
    pub idle: Vec<f64>,
    /// Frames while a run is in progress.
    pub planning: Vec<f64>,
}

/// The UI state around the app state.
#[derive(Debug)]
pub struct AppUi {
    /// The app state.
    pub app: App,
    /// The viewport's GPU side (None: no device, e.g. in UI tests).
    pub gpu: Option<ViewportGpu>,
    /// What the next click places.
    pub placing: Option<PlaceKind>,
    /// Surface points picked so far for a manual stable plane (Some: picking them).
    pub plane_points: Option<Vec<nalgebra::Point3<f64>>>,
    /// The transform gizmo on the selected primitive.
    pub gizmo: PrimitiveGizmo,
    /// Where the viewport was last drawn (points).
    pub viewport_rect: Option<egui::Rect>,
    /// Frame-time figures.
    pub frames: FrameTimes,
    last_frame: Option<Instant>,
}

impl AppUi {
    /// Wraps the state.
    pub fn new(app: App, gpu: Option<ViewportGpu>) -> AppUi {
        AppUi {
            app,
            gpu,
            placing: None,
            plane_points: None,
            gizmo: PrimitiveGizmo::default(),
            viewport_rect: None,
            frames: FrameTimes::default(),
            last_frame: None,
        }
    }

    /// One frame of the UI.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let now = Instant::now();
        if let Some(t) = self.last_frame.replace(now) {
            let dt = now.duration_since(t).as_secs_f64();
            let running = matches!(self.app.run().state, super::state::RunState::Running);
            let v = if running { &mut self.frames.planning } else { &mut self.frames.idle };
            v.push(dt);
            if v.len() > 600 {
                v.remove(0);
            }
        }
        if self.app.sync() {
            ui.ctx().request_repaint();
        }
        let (undo, redo) = ui.input_mut(|i| {
            let redo = i.consume_key(egui::Modifiers::COMMAND | egui::Modifiers::SHIFT, egui::Key::Z);
            (i.consume_key(egui::Modifiers::COMMAND, egui::Key::Z), redo)
        });
        if redo {
            self.app.push(Action::Redo);
        } else if undo {
            self.app.push(Action::Undo);
        }
        for file in ui.input(|i| i.raw.dropped_files.clone()) {
            let p = file.path();
            if !p.as_os_str().is_empty() {
                self.app.push(Action::Open(p.to_path_buf()));
            }
        }
        panels::top_bar(self, ui);
        panels::left(self, ui);
        panels::right(self, ui);
        egui::CentralPanel::default().show(ui, |ui| self.viewport(ui));
    }

    fn viewport(&mut self, ui: &mut egui::Ui) {
        let rect = ui.available_rect_before_wrap();
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        self.viewport_rect = Some(rect);
        let app = &mut self.app;
        let stand = app.stable_plane().and_then(|k| app.stable_planes().get(k).map(|p| p.normal));
        let camera = app.camera().camera(stand);
        let ppp = ui.ctx().pixels_per_point();
        // The gizmo first: a drag on its handles moves the primitive, not the camera.
        let mut gizmo_has_pointer = false;
        if let Some(i) = app.selected_primitive()
            && let Some(a) = app.doc().annotations.get(i)
        {
            let pointer = ui.input(|inp| Pointer {
                pos: inp.pointer.latest_pos().map_or([0.0, 0.0], |p| [p.x, p.y]),
                hovered: response.hovered() || response.dragged(),
                pressed: inp.pointer.primary_pressed(),
                down: inp.pointer.primary_down(),
            });
            let viewport = [[rect.min.x, rect.min.y], [rect.max.x, rect.max.y]];
            let (taken, done) = self.gizmo.update(i, a, &camera, viewport, ppp, pointer);
            gizmo_has_pointer = taken;
            if let Some((i, edited)) = done {
                app.push(Action::UpdatePrimitive(i, edited));
            }
        } else {
            self.gizmo.drag = None;
        }
        if !gizmo_has_pointer && response.dragged_by(egui::PointerButton::Primary) {
            let d = response.drag_delta();
            app.push(Action::Orbit(d.x, d.y));
        }
        if response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle)
        {
            let d = response.drag_delta();
            app.push(Action::Pan(d.x, d.y, rect.height()));
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                app.push(Action::Zoom(scroll));
            }
        }
        let (scene, labels) = build_scene(app, self.gizmo.preview());
        let size = [(rect.width() * ppp).round() as u32, (rect.height() * ppp).round() as u32];
        let Some(gpu) = self.gpu.as_mut() else {
            placeholder(ui, rect, "no GPU device", egui::Color32::GRAY);
            return;
        };
        match gpu.paint(&scene, &camera, size) {
            Ok(id) => {
                let uv = egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0));
                ui.painter().image(id, rect, uv, egui::Color32::WHITE);
            }
            Err(e) => {
                // A GPU failure is told, not hidden behind a blank view.
                let message = format!("viewport: {e}");
                placeholder(ui, rect, &message, egui::Color32::DARK_RED);
                if app.status() != message {
                    app.push(Action::Report(message));
                }
            }
        }
        if app.selected_primitive().is_some() {
            ui.painter().with_clip_rect(rect).add(self.gizmo.shape());
        }
        // A label whose patch is on the object's far side is hidden by the object.
        let shape = &app.object().plan.shape;
        let eye = camera.eye.cast::<f64>();
        let hidden = |at: &nalgebra::Point3<f32>| {
            let to = at.cast::<f64>() - eye;
            let d = to.norm();
            d > 0.0 && shape.ray_hit(&eye, &(to / d), d).is_some_and(|t| t < d * 0.999)
        };
        super::overlay::labels(ui, rect, &camera, &labels, hidden);
        super::overlay::legend(ui, rect, app);
        if response.clicked()
            && !gizmo_has_pointer
            && let Some(pos) = response.interact_pointer_pos()
        {
            let px = [((pos.x - rect.min.x) * ppp) as u32, ((pos.y - rect.min.y) * ppp) as u32];
            let picked = match gpu.pick(&scene, &camera, px) {
                Ok(p) => p,
                Err(e) => {
                    app.push(Action::Report(format!("picking: {e}")));
                    None
                }
            };
            if let (Some((PickTarget::Object, p)), Some(points)) = (&picked, self.plane_points.as_mut()) {
                points.push(nalgebra::Point3::from(p.point.map(f64::from)));
                if points.len() == 3 {
                    let props = &app.object().model.properties;
                    let pts = [points[0], points[1], points[2]];
                    let taken = |n: &str| app.doc().planes.iter().any(|p| p.name == n);
                    let name = (1..).map(|i| format!("by hand {i}")).find(|n| !taken(n)).unwrap_or_default();
                    match super::document::ManualPlane::from_points(
                        name,
                        pts,
                        &props.hull.vertices,
                        &props.center_of_mass,
                    ) {
                        Ok(plane) => app.push(Action::AddPlane(plane)),
                        Err(e) => app.push(Action::Report(e.to_string())),
                    }
                    self.plane_points = None;
                }
                return;
            }
            match (picked, self.placing) {
                (Some((PickTarget::Object, p)), Some(kind)) => {
                    let size = app.object().model.mesh.diagonal();
                    let a = kind.make(
                        p.point.map(f64::from),
                        p.normal.map(f64::from),
                        size,
                        app.doc().annotations.len(),
                    );
                    app.push(Action::AddPrimitive(a));
                    self.placing = None;
                }
                (Some((PickTarget::Primitive(i), _)), _) => app.push(Action::SelectPrimitive(Some(i))),
                (Some((PickTarget::Grasp(i), _)), _) => app.push(Action::SelectGrasp(Some(i))),
                (Some((PickTarget::StablePlane(k), _)), _) => app.push(Action::ShowStablePlane(Some(k))),
                (None, _) => app.push(Action::SelectPrimitive(None)),
                _ => {}
            }
        }
        if let Some(points) = &self.plane_points {
            ui.painter().text(
                rect.left_top() + egui::vec2(8.0, 26.0),
                egui::Align2::LEFT_TOP,
                format!("stable plane: pick point {} of 3 on the object", points.len() + 1),
                egui::FontId::proportional(14.0),
                egui::Color32::DARK_BLUE,
            );
        }
        if self.placing.is_some() {
            ui.painter().text(
                rect.left_top() + egui::vec2(8.0, 8.0),
                egui::Align2::LEFT_TOP,
                "click the object to place",
                egui::FontId::proportional(14.0),
                egui::Color32::DARK_BLUE,
            );
        }
    }
}

/// A viewport with nothing rendered in it: a grey field and why.
fn placeholder(ui: &egui::Ui, rect: egui::Rect, text: &str, colour: egui::Color32) {
    ui.painter().rect_filled(rect, 0.0, egui::Color32::from_gray(235));
    ui.painter().text(rect.center(), egui::Align2::CENTER_CENTER, text, egui::FontId::default(), colour);
}
