//! Draws a [`RenderScene`] from a [`Camera`] into a [`Target`].
//!
//! In: the draw list, a camera, a target. Out: the resolved colour image in the target (read it
//! back with [`Target::read`]) and [`FrameStats`]. Order within the one colour pass: opaque
//! instances, lines, then translucent instances sorted far to near by their centroid's view
//! depth. Meshes and textures are uploaded on first sight and kept while the draw list's `Arc`s
//! to them live.

use super::RenderError;
use super::camera::Camera;
use super::context::RenderContext;
use super::gpu::{Cache, GpuMesh, GpuTexture, bind_texture, texture_sampler, upload_mesh, upload_texture};
use super::pipelines::{Globals, GpuInstance, LineVertex, Pipelines};
use super::scene::{AMBIENT, Instance, MeshData, RenderScene, Shading, TextureData};
use super::target::Target;
use nalgebra::{Matrix3, Matrix4};
use std::collections::HashMap;
use std::sync::Arc;

/// What a frame drew.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FrameStats {
    /// Instances drawn.
    pub instances: usize,
    /// Triangles drawn.
    pub triangles: usize,
    /// Line segments drawn.
    pub lines: usize,
    /// Draw calls for the instances (one per run of instances sharing mesh and texture).
    pub draws: usize,
}

/// The renderer: pipelines, per-frame buffers and the mesh and texture caches.
#[derive(Debug)]
pub struct Renderer {
    pub(crate) pipelines: Pipelines,
    pub(crate) globals: wgpu::Buffer,
    pub(crate) globals_bind: wgpu::BindGroup,
    sampler: wgpu::Sampler,
    white: wgpu::BindGroup,
    pub(crate) meshes: Cache<MeshData, GpuMesh>,
    pub(crate) textures: Cache<TextureData, GpuTexture>,
    pub(crate) instances: Option<(wgpu::Buffer, u64)>,
    lines: Option<(wgpu::Buffer, u64)>,
}

/// Column-major 4×4.
fn columns(m: &Matrix4<f32>) -> [[f32; 4]; 4] {
    (*m).into()
}

pub(crate) fn gpu_instance(i: &Instance) -> GpuInstance {
    let linear: Matrix3<f32> = i.transform.fixed_view::<3, 3>(0, 0).into();
    let normal = linear.try_inverse().map(|m| m.transpose()).unwrap_or(linear);
    let n: [[f32; 3]; 3] = normal.into();
    GpuInstance {
        model: columns(&i.transform),
        normal: n.map(|c| [c[0], c[1], c[2], 0.0]),
        colour: i.colour,
        info: [u32::from(i.shading == Shading::Lit), i.pick, 0, 0],
    }
}

/// Grows `slot` to at least `bytes` and writes them.
pub(crate) fn write_buffer(
    ctx: &RenderContext,
    slot: &mut Option<(wgpu::Buffer, u64)>,
    usage: wgpu::BufferUsages,
    bytes: &[u8],
) {
    let needed = (bytes.len() as u64).max(64);
    if slot.as_ref().is_none_or(|(_, cap)| *cap < needed) {
        let cap = needed.next_power_of_two();
        let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("per-frame"),
            size: cap,
            usage: usage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        *slot = Some((buffer, cap));
    }
    if let Some((buffer, _)) = slot {
        ctx.queue.write_buffer(buffer, 0, bytes);
    }
}

impl Renderer {
    /// Creates the pipelines on the context's device.
    pub fn new(ctx: &RenderContext) -> Renderer {
        let pipelines = Pipelines::new(&ctx.device, ctx.samples);
        let globals = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let globals_bind = ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("globals"),
            layout: &pipelines.globals_layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: globals.as_entire_binding() }],
        });
        let sampler = texture_sampler(&ctx.device);
        let white_texture = TextureData { width: 1, height: 1, rgba: vec![255; 4] };
        let white = match upload_texture(&ctx.device, &ctx.queue, &pipelines, &sampler, &white_texture) {
            Ok(t) => t.bind_group,
            // A 1×1 texture is within every device's limits; keep a valid group regardless.
            Err(_) => {
                let t = ctx.device.create_texture(&wgpu::TextureDescriptor {
                    label: Some("white"),
                    size: wgpu::Extent3d { width: 1, height: 1, depth_or_array_layers: 1 },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format: super::pipelines::COLOUR_FORMAT,
                    usage: wgpu::TextureUsages::TEXTURE_BINDING,
                    view_formats: &[],
                });
                bind_texture(&ctx.device, &pipelines, &t.create_view(&Default::default()), &sampler)
            }
        };
        Renderer {
            pipelines,
            globals,
            globals_bind,
            sampler,
            white,
            meshes: Cache::default(),
            textures: Cache::default(),
            instances: None,
            lines: None,
        }
    }

    /// Binds an instance's mesh and texture (white when it has none) and draws the instance
    /// slots `instances` of the per-frame instance buffer. Returns the mesh's index count, or
    /// None when the mesh was never uploaded.
    pub(crate) fn draw_run(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        inst: &Instance,
        instances: std::ops::Range<u32>,
    ) -> Option<u32> {
        let mesh = self.meshes.get(&inst.mesh)?;
        let bind =
            inst.texture.as_ref().and_then(|t| self.textures.get(t)).map_or(&self.white, |t| &t.bind_group);
        pass.set_bind_group(1, bind, &[]);
        pass.set_vertex_buffer(0, mesh.vertices.slice(..));
        pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..mesh.count, 0, instances);
        Some(mesh.count)
    }

    /// Meshes and textures held on the GPU.
    pub fn cached(&self) -> (usize, usize) {
        (self.meshes.count(), self.textures.count())
    }

    /// Uploads what the scene needs that is not cached yet and frees what no scene holds.
    pub(crate) fn sync(&mut self, ctx: &RenderContext, scene: &RenderScene) -> Result<(), RenderError> {
        self.meshes.purge();
        self.textures.purge();
        for i in &scene.instances {
            self.meshes.get_or_try_insert(&i.mesh, |m| upload_mesh(&ctx.device, m))?;
            if let Some(t) = &i.texture {
                let (p, s) = (&self.pipelines, &self.sampler);
                self.textures.get_or_try_insert(t, |t| upload_texture(&ctx.device, &ctx.queue, p, s, t))?;
            }
        }
        Ok(())
    }

    pub(crate) fn write_globals(&self, ctx: &RenderContext, camera: &Camera, target: &Target) {
        let g = Globals {
            view_proj: columns(&camera.view_proj(target.width as f32 / target.height as f32)),
            eye: [camera.eye.x, camera.eye.y, camera.eye.z, 1.0],
            params: [AMBIENT, 0.0, 0.0, 0.0],
        };
        ctx.queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&g));
    }

    /// Draws the scene and waits for nothing: the image is ready once the queue has run
    /// (reading it back waits).
    pub fn render(
        &mut self,
        ctx: &RenderContext,
        scene: &RenderScene,
        camera: &Camera,
        target: &Target,
    ) -> Result<FrameStats, RenderError> {
        let mut encoder =
            ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        let stats = self.encode(ctx, &mut encoder, scene, camera, target)?;
        ctx.queue.submit([encoder.finish()]);
        Ok(stats)
    }

    /// Records the colour pass into `encoder` (for callers that own the encoder, e.g. egui-wgpu).
    pub fn encode(
        &mut self,
        ctx: &RenderContext,
        encoder: &mut wgpu::CommandEncoder,
        scene: &RenderScene,
        camera: &Camera,
        target: &Target,
    ) -> Result<FrameStats, RenderError> {
        self.sync(ctx, scene)?;
        self.write_globals(ctx, camera, target);
        let view = camera.view();
        let depth_of = |i: &Instance| {
            let c = i.transform.transform_point(&i.mesh.centroid());
            (view * c.to_homogeneous()).z
        };
        // Opaque instances grouped by (mesh, texture) in order of first appearance, so that each
        // group is one instanced draw; the order is the same every run (no addresses in it).
        let key = |i: &Instance| {
            (Arc::as_ptr(&i.mesh) as usize, i.texture.as_ref().map_or(0, |t| Arc::as_ptr(t) as usize))
        };
        let mut first_seen: HashMap<(usize, usize), usize> = HashMap::new();
        let mut order: Vec<(usize, usize)> = (0..scene.instances.len())
            .filter(|&k| scene.instances[k].colour[3] >= 1.0)
            .map(|k| {
                let n = first_seen.len();
                (*first_seen.entry(key(&scene.instances[k])).or_insert(n), k)
            })
            .collect();
        order.sort_unstable();
        let mut order: Vec<usize> = order.into_iter().map(|(_, k)| k).collect();
        let opaque = order.len();
        let mut translucent: Vec<(usize, f32)> = (0..scene.instances.len())
            .filter(|&k| scene.instances[k].colour[3] < 1.0)
            .map(|k| (k, depth_of(&scene.instances[k])))
            .collect();
        // View-space z is negative in front of the eye: most negative (farthest) first; ties by index.
        translucent.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        order.extend(translucent.iter().map(|t| t.0));
        let data: Vec<GpuInstance> = order.iter().map(|&k| gpu_instance(&scene.instances[k])).collect();
        write_buffer(ctx, &mut self.instances, wgpu::BufferUsages::VERTEX, bytemuck::cast_slice(&data));
        let lines: Vec<LineVertex> = scene
            .lines
            .iter()
            .flat_map(|l| {
                [
                    LineVertex { position: l.a, colour: l.colour },
                    LineVertex { position: l.b, colour: l.colour },
                ]
            })
            .collect();
        write_buffer(ctx, &mut self.lines, wgpu::BufferUsages::VERTEX, bytemuck::cast_slice(&lines));
        let bg = scene.background;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("colour"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target.msaa.as_ref().unwrap_or(&target.resolved_view),
                depth_slice: None,
                resolve_target: target.msaa.as_ref().map(|_| &target.resolved_view),
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: bg[0].into(),
                        g: bg[1].into(),
                        b: bg[2].into(),
                        a: 1.0,
                    }),
                    store: if target.msaa.is_some() { wgpu::StoreOp::Discard } else { wgpu::StoreOp::Store },
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &target.depth,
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
        pass.set_bind_group(0, &self.globals_bind, &[]);
        let mut stats = FrameStats { lines: scene.lines.len(), ..Default::default() };
        let Some((instances, _)) = &self.instances else { return Ok(stats) };
        pass.set_vertex_buffer(1, instances.slice(..));
        let mut slot = 0;
        while slot < order.len() {
            if slot == 0 && opaque > 0 {
                pass.set_pipeline(&self.pipelines.opaque);
            }
            if slot == opaque {
                if let Some((lines_buffer, _)) = &self.lines
                    && !lines.is_empty()
                {
                    pass.set_pipeline(&self.pipelines.lines);
                    pass.set_vertex_buffer(0, lines_buffer.slice(..));
                    pass.draw(0..lines.len() as u32, 0..1);
                    pass.set_vertex_buffer(1, instances.slice(..));
                }
                pass.set_pipeline(&self.pipelines.translucent);
            }
            // A run of consecutive slots with the same mesh and texture, not crossing the
            // opaque/translucent boundary: one instanced draw.
            let inst = &scene.instances[order[slot]];
            let end = if slot < opaque { opaque } else { order.len() };
            let mut run = slot + 1;
            while run < end && key(&scene.instances[order[run]]) == key(inst) {
                run += 1;
            }
            if let Some(count) = self.draw_run(&mut pass, inst, slot as u32..run as u32) {
                stats.instances += run - slot;
                stats.triangles += (run - slot) * count as usize / 3;
                stats.draws += 1;
            }
            slot = run;
        }
        if opaque == order.len()
            && let Some((lines_buffer, _)) = &self.lines
            && !lines.is_empty()
        {
            pass.set_pipeline(&self.pipelines.lines);
            pass.set_vertex_buffer(0, lines_buffer.slice(..));
            pass.draw(0..lines.len() as u32, 0..1);
        }
        Ok(stats)
    }
}
