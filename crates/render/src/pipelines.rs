//! Shader modules, bind group layouts and render pipelines, created once per device.
//!
//! In: a device. Out: [`Pipelines`]: opaque and translucent mesh pipelines and the line
//! pipeline for the multisampled colour pass, the picking pipeline, the mip-level pipeline,
//! and the vertex layouts they share with the buffers in `gpu.rs`.

use bytemuck::{Pod, Zeroable};

/// Samples per pixel of the colour pass on GPUs. Software rasterisers (llvmpipe) pay for every
/// sample in CPU time, so they draw with one ([`super::RenderContext::samples`]).
pub const SAMPLES: u32 = 4;
/// The colour target format (linear shading, sRGB-encoded storage).
pub const COLOUR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// The depth format.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
/// Pick targets: ID, world point, normal (half floats: the attachments may hold 32 bytes per
/// sample in all).
pub const PICK_FORMATS: [wgpu::TextureFormat; 3] =
    [wgpu::TextureFormat::R32Uint, wgpu::TextureFormat::Rgba32Float, wgpu::TextureFormat::Rgba16Float];

/// Per-frame uniforms (matches `Globals` in the shaders).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct Globals {
    /// World to clip.
    pub view_proj: [[f32; 4]; 4],
    /// Eye position, w unused.
    pub eye: [f32; 4],
    /// x: ambient.
    pub params: [f32; 4],
}

/// A mesh vertex.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct Vertex {
    /// Position.
    pub position: [f32; 3],
    /// Normal.
    pub normal: [f32; 3],
    /// Texture coordinate.
    pub uv: [f32; 2],
}

/// Per-instance data.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuInstance {
    /// Model matrix columns.
    pub model: [[f32; 4]; 4],
    /// Normal matrix columns (w unused).
    pub normal: [[f32; 4]; 3],
    /// Linear colour and alpha.
    pub colour: [f32; 4],
    /// x: lit flag, y: pick ID.
    pub info: [u32; 4],
}

/// A line vertex.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct LineVertex {
    /// Position.
    pub position: [f32; 3],
    /// Linear colour and alpha.
    pub colour: [f32; 4],
}

const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2];
const INSTANCE_ATTRIBUTES: [wgpu::VertexAttribute; 9] = wgpu::vertex_attr_array![
    3 => Float32x4, 4 => Float32x4, 5 => Float32x4, 6 => Float32x4,
    7 => Float32x4, 8 => Float32x4, 9 => Float32x4, 10 => Float32x4, 11 => Uint32x4
];
const LINE_ATTRIBUTES: [wgpu::VertexAttribute; 2] = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];

/// The render pipelines and layouts.
#[derive(Debug)]
pub struct Pipelines {
    /// Group 0: the globals uniform.
    pub globals_layout: wgpu::BindGroupLayout,
    /// Group 1 of the mesh pipelines, and group 0 of the mip pipeline: texture + sampler.
    pub texture_layout: wgpu::BindGroupLayout,
    /// Opaque meshes (no culling, depth write).
    pub opaque: wgpu::RenderPipeline,
    /// Translucent meshes (back faces culled, alpha blended, no depth write).
    pub translucent: wgpu::RenderPipeline,
    /// Lines.
    pub lines: wgpu::RenderPipeline,
    /// Picking (single sample, three targets).
    pub pick: wgpu::RenderPipeline,
    /// One mip level from the previous.
    pub mipmap: wgpu::RenderPipeline,
}

fn shader(device: &wgpu::Device, label: &str, source: &str) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}

/// The WGSL sources, by file name (the validation test reads the files themselves).
pub const SHADERS: [(&str, &str); 3] = [
    ("mesh.wgsl", include_str!("../../../shaders/mesh.wgsl")),
    ("line.wgsl", include_str!("../../../shaders/line.wgsl")),
    ("mipmap.wgsl", include_str!("../../../shaders/mipmap.wgsl")),
];

struct MeshPipe<'a> {
    label: &'a str,
    fragment: &'a str,
    targets: &'a [Option<wgpu::ColorTargetState>],
    cull: Option<wgpu::Face>,
    depth_write: bool,
    samples: u32,
}

impl Pipelines {
    /// Creates every pipeline on the device.
    pub fn new(device: &wgpu::Device, samples: u32) -> Pipelines {
        let mesh = shader(device, "mesh.wgsl", SHADERS[0].1);
        let line = shader(device, "line.wgsl", SHADERS[1].1);
        let mip = shader(device, "mipmap.wgsl", SHADERS[2].1);
        let globals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("globals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let texture_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("texture"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let mesh_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("mesh"),
            bind_group_layouts: &[Some(&globals_layout), Some(&texture_layout)],
            immediate_size: 0,
        });
        let mesh_buffers = [
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Vertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &VERTEX_ATTRIBUTES,
            }),
            Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<GpuInstance>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &INSTANCE_ATTRIBUTES,
            }),
        ];
        let colour = |blend| {
            [Some(wgpu::ColorTargetState {
                format: COLOUR_FORMAT,
                blend,
                write_mask: wgpu::ColorWrites::ALL,
            })]
        };
        let opaque_targets = colour(None);
        let blend_targets = colour(Some(wgpu::BlendState::ALPHA_BLENDING));
        let pick_targets = PICK_FORMATS.map(|format| {
            Some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL })
        });
        let make = |p: MeshPipe| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(p.label),
                layout: Some(&mesh_layout),
                vertex: wgpu::VertexState {
                    module: &mesh,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &mesh_buffers,
                },
                primitive: wgpu::PrimitiveState { cull_mode: p.cull, ..Default::default() },
                depth_stencil: Some(depth_state(p.depth_write)),
                multisample: wgpu::MultisampleState { count: p.samples, ..Default::default() },
                fragment: Some(wgpu::FragmentState {
                    module: &mesh,
                    entry_point: Some(p.fragment),
                    compilation_options: Default::default(),
                    targets: p.targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let opaque = make(MeshPipe {
            label: "opaque",
            fragment: "fs_main",
            targets: &opaque_targets,
            cull: None,
            depth_write: true,
            samples,
        });
        let translucent = make(MeshPipe {
            label: "translucent",
            fragment: "fs_main",
            targets: &blend_targets,
            cull: Some(wgpu::Face::Back),
            depth_write: false,
            samples,
        });
        let pick = make(MeshPipe {
            label: "pick",
            fragment: "fs_pick",
            targets: &pick_targets,
            cull: None,
            depth_write: true,
            samples: 1,
        });
        let line_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("lines"),
            bind_group_layouts: &[Some(&globals_layout)],
            immediate_size: 0,
        });
        let lines = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("lines"),
            layout: Some(&line_layout),
            vertex: wgpu::VertexState {
                module: &line,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<LineVertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &LINE_ATTRIBUTES,
                })],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::LineList,
                ..Default::default()
            },
            depth_stencil: Some(depth_state(true)),
            multisample: wgpu::MultisampleState { count: samples, ..Default::default() },
            fragment: Some(wgpu::FragmentState {
                module: &line,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &blend_targets,
            }),
            multiview_mask: None,
            cache: None,
        });
        let mip_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("mipmap"),
            bind_group_layouts: &[Some(&texture_layout)],
            immediate_size: 0,
        });
        let mipmap = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("mipmap"),
            layout: Some(&mip_layout),
            vertex: wgpu::VertexState {
                module: &mip,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &mip,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &opaque_targets,
            }),
            multiview_mask: None,
            cache: None,
        });
        Pipelines { globals_layout, texture_layout, opaque, translucent, lines, pick, mipmap }
    }
}

fn depth_state(write: bool) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format: DEPTH_FORMAT,
        depth_write_enabled: Some(write),
        depth_compare: Some(wgpu::CompareFunction::LessEqual),
        stencil: Default::default(),
        bias: Default::default(),
    }
}
