//! The GPU device the renderer draws with: headless (no window, any adapter, a software one
//! when there is no GPU) or handed over by a windowing shell (egui-wgpu's device).
//!
//! In: nothing, or a device and queue. Out: [`RenderContext`] with the adapter's description.
//! Software adapters are lavapipe (Vulkan, `mesa-vulkan-drivers`) or llvmpipe (GL): wgpu
//! reports both as [`wgpu::DeviceType::Cpu`].

use super::RenderError;
use super::pipelines::SAMPLES;

/// Which adapter a headless context prefers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AdapterChoice {
    /// A GPU when there is one, else a software adapter.
    PreferHardware,
    /// A software adapter when there is one (screenshot goldens come from it), else any.
    PreferSoftware,
}

/// A device, its queue and what adapter they came from.
pub struct RenderContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter's name, backend and type.
    pub adapter: wgpu::AdapterInfo,
    /// Samples per pixel of the colour pass: [`SAMPLES`] on GPUs, 1 on software adapters.
    pub samples: u32,
}

impl std::fmt::Debug for RenderContext {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "RenderContext({}, {} samples)", self.describe(), self.samples)
    }
}

fn rank(info: &wgpu::AdapterInfo, choice: AdapterChoice) -> u32 {
    use wgpu::DeviceType::*;
    let kind = match (choice, info.device_type) {
        (AdapterChoice::PreferHardware, DiscreteGpu) => 0,
        (AdapterChoice::PreferHardware, IntegratedGpu) => 1,
        (AdapterChoice::PreferHardware, Cpu) => 3,
        (AdapterChoice::PreferSoftware, Cpu) => 0,
        (AdapterChoice::PreferSoftware, DiscreteGpu | IntegratedGpu) => 2,
        _ => 4,
    };
    // Vulkan before GL: lavapipe is the adapter the goldens were made with.
    let backend = if info.backend == wgpu::Backend::Vulkan { 0 } else { 1 };
    kind * 2 + backend
}

impl RenderContext {
    /// A context for the screenshot tests and benches: the software adapter when present.
    pub fn new_test() -> Result<RenderContext, RenderError> {
        Self::headless(AdapterChoice::PreferSoftware)
    }

    /// A windowless context on the preferred adapter. `WGPU_BACKEND` (e.g. `vulkan`, `gl`)
    /// restricts the backends searched.
    pub fn headless(choice: AdapterChoice) -> Result<RenderContext, RenderError> {
        // Vulkan first (lavapipe, and GPUs); the other backends only when it finds nothing, as
        // initialising GL without a display prints errors of its own.
        let find = |backends: wgpu::Backends| {
            let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
            desc.backends = backends;
            let instance = wgpu::Instance::new(desc);
            pollster::block_on(instance.enumerate_adapters(backends))
        };
        let mut adapters = match wgpu::Backends::from_env() {
            Some(b) => find(b),
            None => {
                let vulkan = find(wgpu::Backends::VULKAN);
                if vulkan.is_empty() { find(wgpu::Backends::all()) } else { vulkan }
            }
        };
        adapters.sort_by_key(|a| rank(&a.get_info(), choice));
        let Some(adapter) = adapters.into_iter().next() else {
            return Err(RenderError::NoAdapter(
                "no graphics adapter found (on Debian, install mesa-vulkan-drivers for the lavapipe \
                 software adapter)"
                    .into(),
            ));
        };
        let limits = adapter.limits();
        let required_limits = wgpu::Limits {
            max_texture_dimension_2d: limits.max_texture_dimension_2d.min(16384),
            ..wgpu::Limits::downlevel_defaults()
        };
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("semgrasp render"),
            required_features: wgpu::Features::empty(),
            required_limits,
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(RenderError::Device)?;
        let info = adapter.get_info();
        let samples = if info.device_type == wgpu::DeviceType::Cpu { 1 } else { SAMPLES };
        Ok(RenderContext { device, queue, adapter: info, samples })
    }

    /// Wraps a device created elsewhere (the app's egui-wgpu device).
    pub fn from_parts(device: wgpu::Device, queue: wgpu::Queue, adapter: wgpu::AdapterInfo) -> RenderContext {
        let samples = if adapter.device_type == wgpu::DeviceType::Cpu { 1 } else { SAMPLES };
        RenderContext { device, queue, adapter, samples }
    }

    /// Whether the adapter is a software rasteriser.
    pub fn is_software(&self) -> bool {
        self.adapter.device_type == wgpu::DeviceType::Cpu
    }

    /// "name (backend, type)".
    pub fn describe(&self) -> String {
        format!("{} ({:?}, {:?})", self.adapter.name, self.adapter.backend, self.adapter.device_type)
    }

    /// Blocks until the GPU has finished all submitted work.
    pub fn wait(&self) -> Result<(), RenderError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| RenderError::Gpu { what: "waiting for the GPU", source: Box::new(e) })
    }
}
