//! GPU copies of the draw list's meshes and textures, cached by `Arc` identity.
//!
//! In: `Arc<MeshData>` / `Arc<TextureData>` from the draw list. Out: vertex and index buffers,
//! mipmapped sRGB textures with their bind groups. An entry holds a `Weak` to its source, which
//! keeps the address from being reused; entries whose source was dropped are freed by
//! [`Cache::purge`].

use super::RenderError;
use super::pipelines::{COLOUR_FORMAT, Pipelines, Vertex};
use super::scene::{MeshData, TextureData};
use std::collections::HashMap;
use std::sync::{Arc, Weak};
use wgpu::util::DeviceExt;

/// A mesh on the GPU.
#[derive(Debug)]
pub struct GpuMesh {
    /// Interleaved vertices.
    pub vertices: wgpu::Buffer,
    /// u32 indices.
    pub indices: wgpu::Buffer,
    /// Number of indices.
    pub count: u32,
}

/// A texture on the GPU with its bind group (texture + sampler).
#[derive(Debug)]
pub struct GpuTexture {
    /// The bind group for group 1 of the mesh pipelines.
    pub bind_group: wgpu::BindGroup,
}

/// A cache keyed by the source's address.
#[derive(Debug)]
pub struct Cache<S, G> {
    entries: HashMap<usize, (Weak<S>, G)>,
}

impl<S, G> Default for Cache<S, G> {
    fn default() -> Self {
        Cache { entries: HashMap::new() }
    }
}

impl<S, G> Cache<S, G> {
    /// The GPU copy of `source`, made by `make` when missing.
    pub fn get_or_try_insert(
        &mut self,
        source: &Arc<S>,
        make: impl FnOnce(&S) -> Result<G, RenderError>,
    ) -> Result<&G, RenderError> {
        let key = Arc::as_ptr(source) as *const () as usize;
        let entry = match self.entries.entry(key) {
            std::collections::hash_map::Entry::Occupied(e) => e.into_mut(),
            std::collections::hash_map::Entry::Vacant(v) => v.insert((Arc::downgrade(source), make(source)?)),
        };
        Ok(&entry.1)
    }

    /// The GPU copy, when cached.
    pub fn get(&self, source: &Arc<S>) -> Option<&G> {
        self.entries.get(&(Arc::as_ptr(source) as *const () as usize)).map(|e| &e.1)
    }

    /// Frees the entries whose source is gone.
    pub fn purge(&mut self) {
        self.entries.retain(|_, (w, _)| w.strong_count() > 0);
    }

    /// Number of entries.
    pub fn count(&self) -> usize {
        self.entries.len()
    }
}

/// Uploads a mesh.
pub fn upload_mesh(device: &wgpu::Device, m: &MeshData) -> Result<GpuMesh, RenderError> {
    m.validate().map_err(RenderError::InvalidMesh)?;
    let vertices: Vec<Vertex> = (0..m.positions.len())
        .map(|i| Vertex {
            position: m.positions[i],
            normal: m.normals[i],
            uv: m.uvs.get(i).copied().unwrap_or([0.0, 0.0]),
        })
        .collect();
    // wgpu refuses zero-sized buffers: an empty mesh gets one dummy vertex and no indices.
    let vbytes: &[u8] =
        if vertices.is_empty() { bytemuck::bytes_of(&[0.0f32; 8]) } else { bytemuck::cast_slice(&vertices) };
    let ibytes: &[u8] =
        if m.indices.is_empty() { bytemuck::bytes_of(&[0u32; 3]) } else { bytemuck::cast_slice(&m.indices) };
    Ok(GpuMesh {
        vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("mesh vertices"),
            contents: vbytes,
            usage: wgpu::BufferUsages::VERTEX,
        }),
        indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("mesh indices"),
            contents: ibytes,
            usage: wgpu::BufferUsages::INDEX,
        }),
        count: m.indices.len() as u32,
    })
}

/// The trilinear, repeating sampler textures are drawn with.
pub fn texture_sampler(device: &wgpu::Device) -> wgpu::Sampler {
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("texture"),
        address_mode_u: wgpu::AddressMode::Repeat,
        address_mode_v: wgpu::AddressMode::Repeat,
        mag_filter: wgpu::FilterMode::Linear,
        min_filter: wgpu::FilterMode::Linear,
        mipmap_filter: wgpu::MipmapFilterMode::Linear,
        ..Default::default()
    })
}

/// Uploads an sRGB texture and fills its mip chain on the GPU (each level the linear-light
/// average of the one above).
pub fn upload_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    pipelines: &Pipelines,
    sampler: &wgpu::Sampler,
    t: &TextureData,
) -> Result<GpuTexture, RenderError> {
    let max = device.limits().max_texture_dimension_2d;
    if t.width == 0 || t.height == 0 || t.width > max || t.height > max {
        return Err(RenderError::Texture(format!("{}×{} is outside 1..={max} pixels", t.width, t.height)));
    }
    if t.rgba.len() != (t.width as usize) * (t.height as usize) * 4 {
        return Err(RenderError::Texture(format!(
            "{} bytes for a {}×{} RGBA image",
            t.rgba.len(),
            t.width,
            t.height
        )));
    }
    let levels = 32 - t.width.max(t.height).leading_zeros();
    let size = wgpu::Extent3d { width: t.width, height: t.height, depth_or_array_layers: 1 };
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some("texture"),
        size,
        mip_level_count: levels,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: COLOUR_FORMAT,
        usage: wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_DST
            | wgpu::TextureUsages::RENDER_ATTACHMENT,
        view_formats: &[],
    });
    queue.write_texture(
        wgpu::TexelCopyTextureInfo {
            texture: &texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        &t.rgba,
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(4 * t.width),
            rows_per_image: Some(t.height),
        },
        size,
    );
    let level_view = |l: u32| {
        texture.create_view(&wgpu::TextureViewDescriptor {
            label: Some("mip level"),
            base_mip_level: l,
            mip_level_count: Some(1),
            ..Default::default()
        })
    };
    let mut encoder =
        device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("mipmaps") });
    for l in 1..levels {
        let source = level_view(l - 1);
        let target = level_view(l);
        let bind = bind_texture(device, pipelines, &source, sampler);
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("mip level"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&pipelines.mipmap);
        pass.set_bind_group(0, &bind, &[]);
        pass.draw(0..3, 0..1);
    }
    queue.submit([encoder.finish()]);
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    Ok(GpuTexture { bind_group: bind_texture(device, pipelines, &view, sampler) })
}

/// A texture + sampler bind group.
pub fn bind_texture(
    device: &wgpu::Device,
    pipelines: &Pipelines,
    view: &wgpu::TextureView,
    sampler: &wgpu::Sampler,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("texture"),
        layout: &pipelines.texture_layout,
        entries: &[
            wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(view) },
            wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::Sampler(sampler) },
        ],
    })
}
