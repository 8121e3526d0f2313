//! The 3D viewport: the draw list of the app state (seen by [`OrbitCamera`]), and rendering it into the
//! renderer's own target registered as an egui texture (egui's custom-3D pattern: our colour +
//! depth target, composited by egui as an image).
//!
//! In: the app state, pointer input, the egui-wgpu render state. Out: a texture to show, picks
//! under the cursor, and the camera for a stable-plane pose.

use super::state::App;
use nalgebra::{Unit, Vector3};
use semgrasp_render::{Camera, Line, Pick, RenderContext, RenderError, RenderScene, Renderer, Target, srgb};
use semgrasp_view::{GraspView, ObjectView, PickTarget, compose};
use std::sync::Arc;

/// Builds the app state's draw list (with `preview` standing in for a primitive being dragged):
/// the object and overlays, the selected grasp's hand (or the
/// best one), and every other grasp as its palm's approach line so streaming results show.
pub fn build_scene(
    app: &App,
    preview: Option<(usize, &semgrasp_core::semantics::annotation::Annotation)>,
) -> RenderScene {
    let o = &app.object();
    let mut annotations = std::borrow::Cow::Borrowed(&app.doc().annotations);
    if let Some((i, a)) = preview
        && i < annotations.len()
    {
        annotations.to_mut()[i] = a.clone();
    }
    let mut view = ObjectView {
        model: &o.model,
        mesh: &o.mesh,
        texture: o.texture.as_ref(),
        annotations: &annotations,
        superquadrics: &o.superquadrics,
        grasps: Vec::new(),
        friction: app.run().result.as_ref().and_then(|r| r.friction.first().copied()).unwrap_or(0.5),
        stable_plane: app.stable_plane(),
        selected_primitive: app.selected_primitive(),
        show: app.show(),
    };
    if app.stable_plane().is_some() {
        view.show.stable_planes = true;
    }
    let shown = app.selected_grasp().or(if app.run().grasps.is_empty() { None } else { Some(0) });
    if let Some(i) = shown
        && let Some(g) = app.run().grasps.get(i)
        && let (Some(h), Some(m)) = (app.hands().hands.get(g.hand), app.hands().meshes.get(g.hand))
    {
        view.grasps.push(GraspView {
            hand: &h.hand,
            meshes: m,
            palm_pose: g.palm_pose,
            dofs: &g.dofs,
            contacts: g.contacts.iter().map(|c| (c.point.coords.into(), c.normal.into())).collect(),
            index: i,
            selected: app.selected_grasp() == Some(i),
        });
    }
    let mut scene = compose(&view, app.assets());
    // The teacher's own stable planes, after the computed ones (pick IDs continue their indices).
    let computed = o.model.properties.stable_planes.len();
    let half = (o.model.mesh.diagonal() * 0.5) as f32;
    for (j, p) in app.doc().planes.iter().enumerate() {
        let k = computed + j;
        if view.show.stable_planes && app.stable_plane().is_none_or(|s| s == k) {
            let point = [p.point.x as f32, p.point.y as f32, p.point.z as f32];
            let colour = srgb(60, 170, 210, 0.3);
            semgrasp_view::add_plane_quad(
                &mut scene,
                app.assets(),
                point,
                p.normal.cast(),
                half,
                colour,
                PickTarget::StablePlane(k).id(),
            );
        }
    }
    let len = (o.model.mesh.diagonal() * 0.15) as f32;
    let colour = srgb(60, 110, 200, 1.0);
    for g in &app.run().grasps {
        let p = g.palm_pose.translation.vector.cast::<f32>();
        let a = g.approach.cast::<f32>();
        scene.lines.push(Line { a: (p - a * len).into(), b: p.into(), colour });
    }
    scene
}

/// GPU side of the viewport.
pub struct ViewportGpu {
    ctx: RenderContext,
    renderer: Renderer,
    target: Option<Target>,
    texture: Option<egui::TextureId>,
    egui_renderer: Arc<egui::mutex::RwLock<egui_wgpu::Renderer>>,
}

impl std::fmt::Debug for ViewportGpu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "ViewportGpu({:?})", self.ctx)
    }
}

impl ViewportGpu {
    /// On egui-wgpu's device.
    pub fn new(rs: &egui_wgpu::RenderState) -> ViewportGpu {
        let ctx = RenderContext::from_parts(rs.device.clone(), rs.queue.clone(), rs.adapter.get_info());
        let renderer = Renderer::new(&ctx);
        ViewportGpu { ctx, renderer, target: None, texture: None, egui_renderer: rs.renderer.clone() }
    }

    /// On a context of its own, with its own egui renderer to register the image with (benches,
    /// tests: there is no window to composite into).
    pub fn headless(ctx: RenderContext) -> ViewportGpu {
        let renderer = Renderer::new(&ctx);
        let er = egui_wgpu::Renderer::new(
            &ctx.device,
            semgrasp_render::COLOUR_FORMAT,
            egui_wgpu::RendererOptions::default(),
        );
        ViewportGpu {
            ctx,
            renderer,
            target: None,
            texture: None,
            egui_renderer: Arc::new(egui::mutex::RwLock::new(er)),
        }
    }

    /// Waits for the GPU to finish the frames submitted.
    pub fn wait(&self) {
        let _ = self.ctx.wait();
    }

    /// The adapter.
    pub fn describe(&self) -> String {
        self.ctx.describe()
    }

    /// Renders the scene at `size` pixels and returns the egui texture showing it, or the
    /// renderer's error (the UI shows it in the status line and the viewport).
    pub fn paint(
        &mut self,
        scene: &RenderScene,
        camera: &Camera,
        size: [u32; 2],
    ) -> Result<egui::TextureId, RenderError> {
        let [w, h] = [size[0].max(1), size[1].max(1)];
        if self.target.as_ref().is_none_or(|t| t.width != w || t.height != h) {
            let target = Target::new(&self.ctx, w, h)?;
            let mut er = self.egui_renderer.write();
            match self.texture {
                Some(id) => er.update_egui_texture_from_wgpu_texture(
                    &self.ctx.device,
                    &target.encoded_view,
                    wgpu::FilterMode::Linear,
                    id,
                ),
                None => {
                    self.texture = Some(er.register_native_texture(
                        &self.ctx.device,
                        &target.encoded_view,
                        wgpu::FilterMode::Linear,
                    ))
                }
            }
            self.target = Some(target);
        }
        let (Some(target), Some(texture)) = (self.target.as_ref(), self.texture) else {
            return Err(RenderError::Size(format!("{w}x{h}: no target to render into")));
        };
        self.renderer.render(&self.ctx, scene, camera, target)?;
        Ok(texture)
    }

    /// What lies under a pixel of the last size painted (nothing before the first paint).
    pub fn pick(
        &mut self,
        scene: &RenderScene,
        camera: &Camera,
        pixel: [u32; 2],
    ) -> Result<Option<(PickTarget, Pick)>, RenderError> {
        let Some(target) = self.target.as_mut() else { return Ok(None) };
        let picks = self.renderer.pick(&self.ctx, scene, camera, target, &[pixel])?;
        Ok(picks.into_iter().next().flatten().and_then(|p| Some((PickTarget::from_id(p.id)?, p))))
    }
}

/// A rotation taking local +z to the unit `normal`.
pub fn align_z(normal: Vector3<f64>) -> nalgebra::UnitQuaternion<f64> {
    let n = Unit::try_new(normal, 1e-12).unwrap_or(Vector3::z_axis());
    nalgebra::UnitQuaternion::rotation_between_axis(&Vector3::z_axis(), &n).unwrap_or_else(|| {
        nalgebra::UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    })
}
