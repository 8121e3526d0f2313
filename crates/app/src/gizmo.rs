//! The transform gizmo on the selected primitive: move, rotate, scale by dragging its handles.
//!
//! In: the camera, the viewport rectangle, pointer state, the primitive. Out: the primitive as
//! dragged so far (a preview), and when the drag ends one edit for the undo history. The
//! transform-gizmo core crate does the geometry; its own emath/ecolor values and mint matrices
//! are converted here, at the boundary, and it is drawn through egui's painter.

use nalgebra::{Isometry3, Matrix4, Quaternion, Translation3, UnitQuaternion, Vector3};
use semgrasp_core::semantics::annotation::Annotation;
use semgrasp_core::semantics::primitive::PrimitiveShape;
use semgrasp_render::Camera;
use transform_gizmo::math::Transform;
use transform_gizmo::prelude::{
    EnumSet, Gizmo, GizmoConfig, GizmoInteraction, GizmoMode, GizmoOrientation, GizmoResult, Rect, mint,
};

/// Which handles the gizmo shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GizmoKind {
    /// Arrows and planes.
    Move,
    /// Rings.
    Rotate,
    /// Boxes on the axes.
    Scale,
}

impl GizmoKind {
    fn modes(self) -> EnumSet<GizmoMode> {
        match self {
            GizmoKind::Move => GizmoMode::all_translate(),
            GizmoKind::Rotate => GizmoMode::all_rotate(),
            GizmoKind::Scale => GizmoMode::all_scale(),
        }
    }
}

fn rows(m: &Matrix4<f32>) -> mint::RowMatrix4<f64> {
    let r = |i: usize| mint::Vector4 {
        x: f64::from(m[(i, 0)]),
        y: f64::from(m[(i, 1)]),
        z: f64::from(m[(i, 2)]),
        w: f64::from(m[(i, 3)]),
    };
    mint::RowMatrix4 { x: r(0), y: r(1), z: r(2), w: r(3) }
}

/// A drag in progress: the primitive at its start and as dragged so far.
#[derive(Debug, Clone)]
pub struct Drag {
    /// Which primitive.
    pub index: usize,
    /// At the start of the drag.
    pub start: Annotation,
    /// Now.
    pub current: Annotation,
}

/// The gizmo and its drag.
pub struct PrimitiveGizmo {
    gizmo: Gizmo,
    /// Handles shown.
    pub kind: GizmoKind,
    /// The drag in progress.
    pub drag: Option<Drag>,
}

impl std::fmt::Debug for PrimitiveGizmo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "PrimitiveGizmo({:?}, dragging: {})", self.kind, self.drag.is_some())
    }
}

impl Default for PrimitiveGizmo {
    fn default() -> Self {
        PrimitiveGizmo { gizmo: Gizmo::default(), kind: GizmoKind::Move, drag: None }
    }
}

/// Pointer state over the viewport this frame (points, window coordinates).
#[derive(Debug, Clone, Copy)]
pub struct Pointer {
    /// Cursor position.
    pub pos: [f32; 2],
    /// Over the viewport.
    pub hovered: bool,
    /// The primary button went down this frame.
    pub pressed: bool,
    /// The primary button is down.
    pub down: bool,
}

/// A primitive's shape scaled per axis (a radius by the mean of x and y, lengths by z).
pub fn scaled(shape: &PrimitiveShape, s: Vector3<f64>) -> PrimitiveShape {
    let s = s.map(|v| v.clamp(0.05, 20.0));
    let r = (s.x + s.y) * 0.5;
    match *shape {
        PrimitiveShape::Box { half_extents: h } => {
            PrimitiveShape::Box { half_extents: [h[0] * s.x, h[1] * s.y, h[2] * s.z] }
        }
        PrimitiveShape::Sphere { radius } => {
            PrimitiveShape::Sphere { radius: radius * (s.x + s.y + s.z) / 3.0 }
        }
        PrimitiveShape::Cylinder { radius, half_height } => {
            PrimitiveShape::Cylinder { radius: radius * r, half_height: half_height * s.z }
        }
        PrimitiveShape::Cone { radius, half_height } => {
            PrimitiveShape::Cone { radius: radius * r, half_height: half_height * s.z }
        }
        PrimitiveShape::Capsule { radius, half_height } => {
            PrimitiveShape::Capsule { radius: radius * r, half_height: half_height * s.z }
        }
    }
}

impl PrimitiveGizmo {
    /// Updates the gizmo for primitive `index` (as the document has it) and the pointer.
    /// Returns whether the gizmo has the pointer (then the camera must not move), and the
    /// finished edit when a drag ended.
    pub fn update(
        &mut self,
        index: usize,
        primitive: &Annotation,
        camera: &Camera,
        viewport: [[f32; 2]; 2],
        pixels_per_point: f32,
        pointer: Pointer,
    ) -> (bool, Option<(usize, Annotation)>) {
        let [lo, hi] = viewport;
        let aspect = (hi[0] - lo[0]) / (hi[1] - lo[1]).max(1.0);
        let config = GizmoConfig {
            view_matrix: rows(&camera.view()),
            projection_matrix: rows(&camera.projection(aspect)),
            viewport: Rect { min: lo.into(), max: hi.into() },
            modes: self.kind.modes(),
            orientation: GizmoOrientation::Local,
            pixels_per_point,
            ..Default::default()
        };
        self.gizmo.update_config(config);
        if self.drag.as_ref().is_some_and(|d| d.index != index) {
            self.drag = None;
        }
        let base = self.drag.as_ref().map_or(primitive, |d| &d.current);
        let q = base.pose.rotation.quaternion();
        let target = Transform::from_scale_rotation_translation(
            mint::Vector3 { x: 1.0, y: 1.0, z: 1.0 },
            mint::Quaternion { v: mint::Vector3 { x: q.i, y: q.j, z: q.k }, s: q.w },
            mint::Vector3::from(<[f64; 3]>::from(base.pose.translation.vector)),
        );
        let interaction = GizmoInteraction {
            cursor_pos: (pointer.pos[0], pointer.pos[1]),
            hovered: pointer.hovered,
            drag_started: pointer.pressed,
            dragging: pointer.down,
        };
        match self.gizmo.update(interaction, &[target]) {
            Some((result, transforms)) if pointer.down => {
                let start = self.drag.as_ref().map_or_else(|| primitive.clone(), |d| d.start.clone());
                let mut current = start.clone();
                if let Some(t) = transforms.first() {
                    let r = t.rotation;
                    current.pose = Isometry3::from_parts(
                        Translation3::new(t.translation.x, t.translation.y, t.translation.z),
                        UnitQuaternion::from_quaternion(Quaternion::new(r.s, r.v.x, r.v.y, r.v.z)),
                    );
                }
                if let GizmoResult::Scale { total } = result {
                    current.pose = start.pose;
                    current.shape = scaled(&start.shape, Vector3::new(total.x, total.y, total.z));
                }
                self.drag = Some(Drag { index, start, current });
                (true, None)
            }
            _ => {
                let done = self.drag.take().filter(|_| !pointer.down).map(|d| (d.index, d.current));
                (done.is_some(), done)
            }
        }
    }

    /// The primitive as dragged so far.
    pub fn preview(&self) -> Option<(usize, &Annotation)> {
        self.drag.as_ref().map(|d| (d.index, &d.current))
    }

    /// The gizmo's handles as an egui mesh (positions in points, colours from linear RGBA).
    pub fn shape(&self) -> egui::Shape {
        let data = self.gizmo.draw();
        let mut mesh = egui::Mesh::default();
        for (p, c) in data.vertices.iter().zip(&data.colors) {
            let colour: egui::Color32 = egui::Rgba::from_rgba_premultiplied(c[0], c[1], c[2], c[3]).into();
            mesh.colored_vertex(egui::pos2(p[0], p[1]), colour);
        }
        mesh.indices = data.indices;
        egui::Shape::mesh(mesh)
    }
}
