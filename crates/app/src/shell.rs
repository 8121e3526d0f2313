//! The window: winit 0.30 + egui-winit + egui-wgpu's painter, the app UI inside.
//!
//! In: what to open. Out: a running window until it is closed. The planner worker wakes the
//! event loop through a proxy (a user event), and so do egui's repaint requests. On the first
//! frame that draws grasps it prints one line (`first grasps drawn ...`), which the window
//! test under Xvfb waits for; on exit it prints the frame-time figures.

use super::loaded::LoadedObject;
use super::state::{Action, App};
use super::ui::AppUi;
use super::viewport::ViewportGpu;
use std::num::NonZeroU32;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoop, EventLoopProxy};
use winit::window::{Window, WindowId};

/// What the window opens.
#[derive(Debug, Clone, Default)]
pub struct ShellOptions {
    /// A mesh file (None: the embedded mug).
    pub object: Option<PathBuf>,
    /// An object database and the object's name in it.
    pub store: Option<(PathBuf, String)>,
    /// Overlays to start with (None: the app's defaults).
    pub show: Option<semgrasp_view::Show>,
    /// The stable plane the object stands on at the start.
    pub stand: Option<usize>,
}

/// Window errors.
#[derive(Debug, thiserror::Error)]
pub enum ShellError {
    /// The event loop or window could not be created (no display?).
    #[error("cannot open a window: {0}")]
    Window(#[source] Box<dyn std::error::Error + Send + Sync>),
    /// The object could not be opened.
    #[error(transparent)]
    App(#[from] super::loaded::AppError),
}

#[derive(Debug, Clone, Copy)]
enum UserEvent {
    Wake,
}

struct Running {
    window: Arc<Window>,
    painter: egui_wgpu::winit::Painter,
    state: egui_winit::State,
    ui: AppUi,
}

struct Shell {
    options: ShellOptions,
    proxy: EventLoopProxy<UserEvent>,
    ctx: egui::Context,
    running: Option<Running>,
    error: Option<ShellError>,
    started: Instant,
    reported: bool,
}

/// Whether a display server is reachable (X11 or Wayland).
pub fn has_display() -> bool {
    std::env::var_os("DISPLAY").is_some_and(|d| !d.is_empty())
        || std::env::var_os("WAYLAND_DISPLAY").is_some_and(|d| !d.is_empty())
}

/// Opens the window and runs until it is closed.
pub fn run(options: ShellOptions) -> Result<(), ShellError> {
    let event_loop =
        EventLoop::<UserEvent>::with_user_event().build().map_err(|e| ShellError::Window(Box::new(e)))?;
    let proxy = event_loop.create_proxy();
    let ctx = egui::Context::default();
    let repaint = proxy.clone();
    ctx.set_request_repaint_callback(move |_| {
        let _ = repaint.send_event(UserEvent::Wake);
    });
    let mut shell =
        Shell { options, proxy, ctx, running: None, error: None, started: Instant::now(), reported: false };
    event_loop.run_app(&mut shell).map_err(|e| ShellError::Window(Box::new(e)))?;
    if let Some(r) = &shell.running {
        let median = |v: &[f64]| {
            let mut v = v.to_vec();
            v.sort_by(f64::total_cmp);
            v.get(v.len() / 2).copied().unwrap_or(f64::NAN) * 1e3
        };
        let f = &r.ui.frames;
        println!(
            "frame times: idle median {:.1} ms over {} frames, planning median {:.1} ms over {} frames",
            median(&f.idle),
            f.idle.len(),
            median(&f.planning),
            f.planning.len()
        );
    }
    match shell.error {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

impl Shell {
    fn start(&mut self, el: &ActiveEventLoop) -> Result<Running, ShellError> {
        let mut attach = None;
        let object = match &self.options.store {
            Some((path, name)) => {
                let err = |e: semgrasp_store::StoreError| super::loaded::AppError::Store {
                    path: path.clone(),
                    source: e.into(),
                };
                let store = semgrasp_store::Store::open(path).map_err(err)?;
                let object = LoadedObject::from_store(&store, path, name)?;
                let annotations = store.annotations(name).map_err(err)?;
                attach = Some((super::state::StoreLink { path: path.clone(), store }, annotations));
                object
            }
            None => LoadedObject::open(self.options.object.as_deref())?,
        };
        let attrs = Window::default_attributes()
            .with_title(format!("semgrasp — {}", object.name))
            .with_inner_size(winit::dpi::LogicalSize::new(1400.0, 900.0));
        let window = Arc::new(el.create_window(attrs).map_err(|e| ShellError::Window(Box::new(e)))?);
        let mut painter = pollster::block_on(egui_wgpu::winit::Painter::new(
            self.ctx.clone(),
            egui_wgpu::WgpuConfiguration::default(),
            false,
            egui_wgpu::RendererOptions::default(),
        ));
        pollster::block_on(painter.set_window(egui::ViewportId::ROOT, Some(window.clone())))
            .map_err(|e| ShellError::Window(Box::new(e)))?;
        let gpu = painter.render_state().map(|rs| ViewportGpu::new(&rs));
        let state = egui_winit::State::new(
            self.ctx.clone(),
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            painter.max_texture_side(),
        );
        let proxy = self.proxy.clone();
        let wake: super::worker::Wake = Arc::new(move || {
            let _ = proxy.send_event(UserEvent::Wake);
        });
        let mut app = App::new(object, wake)?;
        if let Some((link, annotations)) = attach {
            app.attach(link, annotations);
        }
        if let Some(show) = self.options.show {
            app.push(Action::SetShow(show));
        }
        if let Some(k) = self.options.stand {
            app.push(Action::ShowStablePlane(Some(k)));
        }
        if let Some(g) = &gpu {
            app.push(Action::Report(format!("rendering on {}", g.describe())));
        }
        Ok(Running { window, painter, state, ui: AppUi::new(app, gpu) })
    }

    fn redraw(&mut self) {
        let Some(r) = self.running.as_mut() else { return };
        let input = r.state.take_egui_input(&r.window);
        let output = self.ctx.run_ui(input, |ui| r.ui.ui(ui));
        r.state.handle_platform_output(&r.window, output.platform_output);
        let primitives = self.ctx.tessellate(output.shapes, output.pixels_per_point);
        let mut textures = output.textures_delta;
        r.painter.paint_and_update_textures(
            egui::ViewportId::ROOT,
            output.pixels_per_point,
            [0.95, 0.95, 0.96, 1.0],
            &primitives,
            &mut textures,
            Vec::new(),
            &r.window,
        );
        if !self.reported && !r.ui.app.run().grasps.is_empty() {
            self.reported = true;
            // The viewport's rect in physical pixels, for screenshots of it.
            let v = r.ui.viewport_rect.unwrap_or(egui::Rect::NOTHING) * output.pixels_per_point;
            println!(
                "first grasps drawn: {} grasps, {:.0} ms after the edit, {:.1} s after start; viewport {} {} {} {}",
                r.ui.app.run().grasps.len(),
                r.ui.app.run().first_grasp.unwrap_or(f64::NAN) * 1e3,
                self.started.elapsed().as_secs_f64(),
                v.min.x.round(),
                v.min.y.round(),
                v.width().round(),
                v.height().round()
            );
        }
    }
}

impl ApplicationHandler<UserEvent> for Shell {
    fn resumed(&mut self, el: &ActiveEventLoop) {
        if self.running.is_some() {
            return;
        }
        match self.start(el) {
            Ok(r) => {
                r.window.request_redraw();
                self.running = Some(r);
            }
            Err(e) => {
                self.error = Some(e);
                el.exit();
            }
        }
    }

    fn user_event(&mut self, _el: &ActiveEventLoop, _event: UserEvent) {
        if let Some(r) = &self.running {
            r.window.request_redraw();
        }
    }

    fn window_event(&mut self, el: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(r) = self.running.as_mut() else { return };
        let response = r.state.on_window_event(&r.window, &event);
        match event {
            WindowEvent::CloseRequested => el.exit(),
            WindowEvent::Resized(size) => {
                if let (Some(w), Some(h)) = (NonZeroU32::new(size.width), NonZeroU32::new(size.height)) {
                    r.painter.on_window_resized(egui::ViewportId::ROOT, w, h);
                }
                r.window.request_redraw();
            }
            WindowEvent::RedrawRequested => self.redraw(),
            _ => {
                if response.repaint {
                    r.window.request_redraw();
                }
            }
        }
    }
}
