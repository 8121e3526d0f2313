//! The renderer's own targets: a colour + depth pair (multisampled and resolved into a
//! single-sample sRGB image on GPUs), and (made on first use) the picking targets; and reading textures back.
//!
//! In: a size. Out: texture views to render into, and CPU images read back row by row from
//! buffers whose rows are padded to wgpu's 256-byte copy alignment.

use super::RenderError;
use super::context::RenderContext;
use super::pipelines::{COLOUR_FORMAT, DEPTH_FORMAT, PICK_FORMATS};

/// Colour and depth targets of one size.
#[derive(Debug)]
pub struct Target {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Multisampled colour (`None` with one sample: the pass draws into `resolved`).
    pub msaa: Option<wgpu::TextureView>,
    /// Depth (multisampled like the colour).
    pub depth: wgpu::TextureView,
    /// The resolved image (sampled by the app's compositor, copied by [`Target::read`]).
    pub resolved: wgpu::Texture,
    /// A view of `resolved`.
    pub resolved_view: wgpu::TextureView,
    /// The same pixels viewed as plain `Rgba8Unorm` (sRGB-encoded bytes sampled undecoded), for
    /// compositors such as egui that expect textures holding gamma-encoded values.
    pub encoded_view: wgpu::TextureView,
    pub(crate) pick: Option<PickTargets>,
}

/// The picking targets: ID, point, normal, depth.
#[derive(Debug)]
pub(crate) struct PickTargets {
    pub textures: [wgpu::Texture; 3],
    pub views: [wgpu::TextureView; 3],
    pub depth: wgpu::TextureView,
}

fn texture(
    ctx: &RenderContext,
    label: &str,
    (width, height): (u32, u32),
    format: wgpu::TextureFormat,
    samples: u32,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    let encoded = [wgpu::TextureFormat::Rgba8Unorm];
    ctx.device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: samples,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: if format == COLOUR_FORMAT && samples == 1 { &encoded } else { &[] },
    })
}

fn view(t: &wgpu::Texture) -> wgpu::TextureView {
    t.create_view(&wgpu::TextureViewDescriptor::default())
}

impl Target {
    /// Targets of the given size (each side 1..=8192).
    pub fn new(ctx: &RenderContext, width: u32, height: u32) -> Result<Target, RenderError> {
        let max = ctx.device.limits().max_texture_dimension_2d.min(8192);
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::Size(format!("{width}×{height} is outside 1..={max} pixels")));
        }
        let attach = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let size = (width, height);
        let samples = ctx.samples;
        let msaa =
            (samples > 1).then(|| view(&texture(ctx, "colour msaa", size, COLOUR_FORMAT, samples, attach)));
        let depth = texture(ctx, "depth", size, DEPTH_FORMAT, samples, attach);
        let resolved = texture(
            ctx,
            "colour",
            size,
            COLOUR_FORMAT,
            1,
            attach | wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        Ok(Target {
            width,
            height,
            msaa,
            depth: view(&depth),
            resolved_view: view(&resolved),
            encoded_view: resolved.create_view(&wgpu::TextureViewDescriptor {
                format: Some(wgpu::TextureFormat::Rgba8Unorm),
                ..Default::default()
            }),
            resolved,
            pick: None,
        })
    }

    pub(crate) fn pick_targets(&mut self, ctx: &RenderContext) -> &PickTargets {
        let size = (self.width, self.height);
        self.pick.get_or_insert_with(|| {
            let usage = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
            let textures = PICK_FORMATS.map(|f| texture(ctx, "pick", size, f, 1, usage));
            let depth =
                texture(ctx, "pick depth", size, DEPTH_FORMAT, 1, wgpu::TextureUsages::RENDER_ATTACHMENT);
            PickTargets {
                views: [view(&textures[0]), view(&textures[1]), view(&textures[2])],
                textures,
                depth: view(&depth),
            }
        })
    }

    /// Reads the resolved image back (sRGB bytes, rows top to bottom).
    pub fn read(&self, ctx: &RenderContext) -> Result<image::RgbaImage, RenderError> {
        let bytes = read_texture(ctx, &self.resolved, [0, 0], [self.width, self.height], 4)?;
        image::RgbaImage::from_raw(self.width, self.height, bytes)
            .ok_or_else(|| RenderError::Readback("image size mismatch".into()))
    }
}

/// Bytes per row of a copy, padded to `COPY_BYTES_PER_ROW_ALIGNMENT` (256).
pub fn padded_row(bytes: u32) -> u32 {
    let a = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    bytes.div_ceil(a) * a
}

/// Copies a rectangle of a texture to the CPU, unpadded (`texel` bytes per pixel).
pub fn read_texture(
    ctx: &RenderContext,
    texture: &wgpu::Texture,
    origin: [u32; 2],
    size: [u32; 2],
    texel: u32,
) -> Result<Vec<u8>, RenderError> {
    let row = texel * size[0];
    let padded = padded_row(row);
    let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: u64::from(padded) * u64::from(size[1]),
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder =
        ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("readback") });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d { x: origin[0], y: origin[1], z: 0 },
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: Some(size[1]),
            },
        },
        wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: 1 },
    );
    ctx.queue.submit([encoder.finish()]);
    map_read(ctx, &buffer, |data| {
        let mut out = Vec::with_capacity((row * size[1]) as usize);
        for r in 0..size[1] as usize {
            let start = r * padded as usize;
            out.extend_from_slice(&data[start..start + row as usize]);
        }
        out
    })
}

/// Maps a buffer for reading, waits, and hands its bytes to `f`.
pub fn map_read<T>(
    ctx: &RenderContext,
    buffer: &wgpu::Buffer,
    f: impl FnOnce(&[u8]) -> T,
) -> Result<T, RenderError> {
    let slice = buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    ctx.wait()?;
    rx.recv()
        .map_err(|e| RenderError::Gpu { what: "reading back from the GPU", source: Box::new(e) })?
        .map_err(|e| RenderError::Gpu { what: "mapping the read-back buffer", source: Box::new(e) })?;
    let out = {
        let view = slice
            .get_mapped_range()
            .map_err(|e| RenderError::Gpu { what: "reading the mapped buffer", source: Box::new(e) })?;
        f(&view)
    };
    buffer.unmap();
    Ok(out)
}
