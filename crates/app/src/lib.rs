//! semgrasp-app, the modeling app: the teacher's viewport, semantic primitive placement, live background
//! replanning, database save.
//!
//! Model, simulation and UI apart: [`state`] holds the app state and applies UI actions (data)
//! at one sync point per frame; [`worker`] plans on a named background thread with bounded
//! channels and generation-counter cancellation; [`ui`] and [`panels`] draw egui and queue
//! actions; [`viewport`] renders the draw list (`semgrasp-view`, which imports neither egui nor
//! winit, so the CLI uses it too) into the renderer's own target shown as an egui image; [`shell`] is
//! the winit + egui-wgpu window.

pub mod camera;
pub mod document;
pub mod gizmo;
pub mod loaded;
pub mod mass_panel;
pub mod overlay;
pub mod panels;
pub mod partners;
pub mod plane_panel;
pub mod shell;
pub mod state;
pub mod ui;
pub mod viewport;
pub mod worker;
