//! semgrasp-render, the GPU renderer (wgpu): textured scans, translucent primitives and planes, hands, contacts,
//! cones, wireframes, grid and axes; offscreen or inside the app's viewport; object-ID picking.
//!
//! In: a plain draw list ([`RenderScene`]: meshes, textures, instances with colours and pick
//! IDs, lines) and a [`Camera`]. Out: an image in the renderer's own colour + depth
//! [`Target`] (read back as RGBA8, sRGB), and [`Pick`]s. It knows nothing of objects, hands or
//! grasps: the caller (the app, the `render` command) builds the draw list. Headless use needs
//! no window: [`RenderContext::new_test`] picks the software adapter (lavapipe) where present.

mod camera;
mod context;
mod gpu;
mod pick;
mod pipelines;
mod renderer;
mod scene;
pub mod shapes;
mod target;

pub use camera::{Camera, View};
pub use context::{AdapterChoice, RenderContext};
pub use pick::Pick;
pub use pipelines::{COLOUR_FORMAT, SAMPLES, SHADERS};
pub use renderer::{FrameStats, Renderer};
pub use scene::{
    AMBIENT, BACKGROUND, Instance, Line, MeshData, RenderScene, Shading, TextureData, linear_to_srgb, srgb,
    srgb_to_linear,
};
pub use target::{Target, padded_row};

/// Renderer errors.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter could be found.
    #[error("{0}")]
    NoAdapter(String),
    /// The device could not be created.
    #[error("could not create the GPU device: {0}")]
    Device(#[source] wgpu::RequestDeviceError),
    /// The GPU failed while working or handing back a result.
    #[error("{what}: {source}")]
    Gpu {
        /// What was being done.
        what: &'static str,
        /// wgpu's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A mesh in the draw list is inconsistent.
    #[error("invalid mesh in the draw list: {0}")]
    InvalidMesh(String),
    /// A texture cannot be uploaded.
    #[error("texture cannot be uploaded: {0}")]
    Texture(String),
    /// A target size is out of range.
    #[error("image size {0}")]
    Size(String),
    /// Reading back from the GPU failed.
    #[error("reading back from the GPU failed: {0}")]
    Readback(String),
}
