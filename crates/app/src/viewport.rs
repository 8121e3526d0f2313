//! The 3D viewport: the draw list of the app state (seen by [`OrbitCamera`]), and rendering it into the
//! renderer's own target registered as an egui texture (egui's custom-3D pattern: our colour +
//! depth target, composited by egui as an image).
//!
//! In: the app state, pointer input, the egui-wgpu render state. Out: a texture to show, picks
//! under the cursor, and the camera for a stable-plane pose.

use super::state::App;
use nalgebra::{Unit, Vector3};
use semgrasp_render::{Camera, Pick, RenderContext, RenderError, RenderScene, Renderer, Target};
use semgrasp_view::{Arrow, ObjectView, PickTarget, PlaneLabel, compose_labelled};
use std::sync::Arc;

/// Approach arrows are drawn for this many of the best grasps.
pub const ARROWS: usize = 20;

/// Builds the app state's draw list (with `preview` standing in for a primitive being dragged):
/// the object and overlays, the selected grasp's hand (or the best one), and for the
/// [`ARROWS`] best grasps (the list is ranked by ε) an approach arrow ending at the grasp's
/// contacts, coloured by ε relative to the best (legend: [`legend`]). Also the stable planes'
/// labels to write over it.
pub fn build_scene(
    app: &App,
    preview: Option<(usize, &semgrasp_core::semantics::annotation::Annotation)>,
) -> (RenderScene, Vec<PlaneLabel>) {
    let o = &app.object();
    let mut annotations = std::borrow::Cow::Borrowed(&app.doc().annotations);
    if let Some((i, a)) = preview
        && i < annotations.len()
    {
        annotations.to_mut()[i] = a.clone();
    }
    let planes = app.stable_planes();
    let middle = app.middle_planes();
    let grasps = &app.run().grasps;
    let top: Vec<usize> = visible(app).into_iter().take(ARROWS).collect();
    let best = top.iter().map(|&i| grasps[i].epsilon).fold(0.0, f64::max);
    let (reach, shape) = (o.model.mesh.diagonal(), &o.plan.shape);
    let arrows = top
        .iter()
        .filter_map(|&i| {
            let g = &grasps[i];
            let contacts: Vec<Vector3<f64>> = g.contacts.iter().map(|c| c.point.coords).collect();
            Arrow::of(&contacts, g.palm_pose.translation.vector, g.approach, g.epsilon, best)
                .map(|a| a.onto_surface(reach, |p, d, max| shape.ray_hit(p, d, max)))
        })
        .collect();
    let mut view = ObjectView {
        model: &o.model,
        mesh: &o.mesh,
        texture: o.texture.as_ref(),
        annotations: &annotations,
        superquadrics: &o.superquadrics,
        grasps: Vec::new(),
        friction: app.run().result.as_ref().and_then(|r| r.friction.first().copied()).unwrap_or(0.5),
        stable_planes: &planes,
        stable_plane: app.stable_plane(),
        patches: Some(app.patches()),
        middle_planes: &middle,
        arrows,
        selected_primitive: app.selected_primitive(),
        show: app.show(),
    };
    if app.stable_plane().is_some() {
        view.show.stable_planes = true;
    }
    let shown = app.selected_grasp().or(top.first().copied());
    if let Some(i) = shown
        && let Some(g) = grasps.get(i)
    {
        super::partners::push_hands(app, &mut view, i, g);
    }
    let (mut scene, labels) = compose_labelled(&view, app.assets());
    super::partners::add_regrasp_copy(app, &view, &mut scene);
    (scene, labels)
}

/// The grasps the view shows, best first (indices into the run's list): all of them, or, with
/// the object standing on a plane and the grasps tagged with their feasible planes (planned with
/// tables), those feasible on it.
pub fn visible(app: &App) -> Vec<usize> {
    let grasps = &app.run().grasps;
    let tagged = grasps.iter().any(|g| !g.stable_planes.is_empty());
    let on = |g: &semgrasp_core::grasp::planner::PlannedGrasp| match app.stable_plane() {
        Some(k) if tagged => g.stable_planes.contains(&k),
        _ => true,
    };
    (0..grasps.len()).filter(|&i| on(&grasps[i])).collect()
}

/// The approach arrows' legend: (text, sRGB colour) from the worst to the best shown.
pub fn legend(app: &App) -> Option<(String, Vec<[u8; 3]>)> {
    let grasps = &app.run().grasps;
    let top: Vec<usize> = visible(app).into_iter().take(ARROWS).collect();
    if top.is_empty() || !app.show().approaches {
        return None;
    }
    let n = top.len();
    let best = top.iter().map(|&i| grasps[i].epsilon).fold(0.0, f64::max);
    let tagged = grasps.iter().any(|g| !g.stable_planes.is_empty());
    let on = match app.stable_plane() {
        Some(k) if tagged => format!(" feasible on plane {k}"),
        _ => String::new(),
    };
    let text = format!("approach of the {n} best grasps{on}: ε 0 … {best:.3}");
    Some((text, (0..=8).map(|k| semgrasp_view::palette::quality_srgb(f64::from(k) / 8.0)).collect()))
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
