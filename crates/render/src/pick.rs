//! Object-ID picking: which pickable instance is under a pixel, with the world point and the
//! triangle's normal there.
//!
//! In: the draw list, camera, target and pixels. Out: [`Pick`]s, or a whole ID image. The pick
//! pass draws every instance with a non-zero pick ID opaque (translucent ones included, so a
//! primitive in front of the surface is what the cursor selects) into an R32Uint ID target, a
//! world-point target and a normal target, single-sampled, then copies back only what is asked.

use super::RenderError;
use super::camera::Camera;
use super::context::RenderContext;
use super::pipelines::GpuInstance;
use super::renderer::{Renderer, gpu_instance, write_buffer};
use super::scene::RenderScene;
use super::target::{Target, map_read, read_texture};

/// What lies under a pixel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pick {
    /// The instance's pick ID.
    pub id: u32,
    /// The surface point (world).
    pub point: [f32; 3],
    /// The unit normal of the triangle hit, on the side of its vertex normals (world).
    pub normal: [f32; 3],
}

/// IEEE half to single precision.
fn f16_to_f32(h: u16) -> f32 {
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exp = i32::from((h >> 10) & 0x1f);
    let frac = f32::from(h & 0x3ff);
    match exp {
        0 => sign * frac * 2f32.powi(-24),
        31 => {
            if frac == 0.0 {
                sign * f32::INFINITY
            } else {
                f32::NAN
            }
        }
        _ => sign * (1.0 + frac / 1024.0) * 2f32.powi(exp - 15),
    }
}

impl Renderer {
    fn pick_pass(
        &mut self,
        ctx: &RenderContext,
        scene: &RenderScene,
        camera: &Camera,
        target: &mut Target,
    ) -> Result<wgpu::CommandEncoder, RenderError> {
        self.sync(ctx, scene)?;
        self.write_globals(ctx, camera, target);
        let pickable: Vec<usize> =
            (0..scene.instances.len()).filter(|&k| scene.instances[k].pick != 0).collect();
        let data: Vec<GpuInstance> = pickable.iter().map(|&k| gpu_instance(&scene.instances[k])).collect();
        write_buffer(ctx, &mut self.instances, wgpu::BufferUsages::VERTEX, bytemuck::cast_slice(&data));
        let pick = target.pick_targets(ctx);
        let mut encoder =
            ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("pick") });
        {
            let clear = wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                store: wgpu::StoreOp::Store,
            };
            let attachments: Vec<Option<wgpu::RenderPassColorAttachment>> = pick
                .views
                .iter()
                .map(|view| {
                    Some(wgpu::RenderPassColorAttachment {
                        view,
                        depth_slice: None,
                        resolve_target: None,
                        ops: clear,
                    })
                })
                .collect();
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("pick"),
                color_attachments: &attachments,
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &pick.depth,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipelines.pick);
            pass.set_bind_group(0, &self.globals_bind, &[]);
            if let Some((instances, _)) = &self.instances {
                pass.set_vertex_buffer(1, instances.slice(..));
            }
            // Textures do not matter to picking, but group 1 is bound all the same.
            for (slot, &k) in pickable.iter().enumerate() {
                self.draw_run(&mut pass, &scene.instances[k], slot as u32..slot as u32 + 1);
            }
        }
        Ok(encoder)
    }

    /// The picks at pixel positions (x right, y down; integer pixels), `None` where no
    /// pickable instance covers the pixel or it is outside the target.
    pub fn pick(
        &mut self,
        ctx: &RenderContext,
        scene: &RenderScene,
        camera: &Camera,
        target: &mut Target,
        pixels: &[[u32; 2]],
    ) -> Result<Vec<Option<Pick>>, RenderError> {
        let mut encoder = self.pick_pass(ctx, scene, camera, target)?;
        let Some(pick) = &target.pick else { return Err(RenderError::Readback("no pick targets".into())) };
        // One 256-byte slot per pixel and target: ID (4 bytes), point (16), normal (16).
        const SLOT: u64 = 256;
        let n = pixels.len().max(1) as u64;
        let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("pick readback"),
            size: SLOT * 3 * n,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let inside: Vec<bool> = pixels.iter().map(|p| p[0] < target.width && p[1] < target.height).collect();
        for (k, p) in pixels.iter().enumerate() {
            if !inside[k] {
                continue;
            }
            for (t, texture) in pick.textures.iter().enumerate() {
                encoder.copy_texture_to_buffer(
                    wgpu::TexelCopyTextureInfo {
                        texture,
                        mip_level: 0,
                        origin: wgpu::Origin3d { x: p[0], y: p[1], z: 0 },
                        aspect: wgpu::TextureAspect::All,
                    },
                    wgpu::TexelCopyBufferInfo {
                        buffer: &buffer,
                        layout: wgpu::TexelCopyBufferLayout {
                            offset: SLOT * (3 * k as u64 + t as u64),
                            bytes_per_row: None,
                            rows_per_image: None,
                        },
                    },
                    wgpu::Extent3d { width: 1, height: 1, depth_or_array_layers: 1 },
                );
            }
        }
        ctx.queue.submit([encoder.finish()]);
        map_read(ctx, &buffer, |data| {
            let f = |o: usize| f32::from_le_bytes([data[o], data[o + 1], data[o + 2], data[o + 3]]);
            let h = |o: usize| f16_to_f32(u16::from_le_bytes([data[o], data[o + 1]]));
            (0..pixels.len())
                .map(|k| {
                    let base = (SLOT as usize) * 3 * k;
                    let id = u32::from_le_bytes([data[base], data[base + 1], data[base + 2], data[base + 3]]);
                    let (p, q) = (base + SLOT as usize, base + 2 * SLOT as usize);
                    (inside[k] && id != 0).then(|| Pick {
                        id,
                        point: [f(p), f(p + 4), f(p + 8)],
                        normal: [h(q), h(q + 2), h(q + 4)],
                    })
                })
                .collect()
        })
    }

    /// The pick ID of every pixel, rows top to bottom (0 where nothing pickable is).
    pub fn id_image(
        &mut self,
        ctx: &RenderContext,
        scene: &RenderScene,
        camera: &Camera,
        target: &mut Target,
    ) -> Result<Vec<u32>, RenderError> {
        let encoder = self.pick_pass(ctx, scene, camera, target)?;
        ctx.queue.submit([encoder.finish()]);
        let Some(pick) = &target.pick else { return Err(RenderError::Readback("no pick targets".into())) };
        let bytes = read_texture(ctx, &pick.textures[0], [0, 0], [target.width, target.height], 4)?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn half_floats_decode() {
        assert_eq!(super::f16_to_f32(0x3c00), 1.0);
        assert_eq!(super::f16_to_f32(0xc000), -2.0);
        assert_eq!(super::f16_to_f32(0x3555), 0.333_251_95);
        assert_eq!(super::f16_to_f32(0x0001), 2f32.powi(-24));
    }
}
