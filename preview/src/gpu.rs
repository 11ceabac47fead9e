//! The scene renderer on wgpu: one offscreen target (colour `Rgba8Unorm`,
//! optional 4× multisampling, `Depth32Float`), pipelines cached by program
//! and state, vertex buffers holding only the attributes the program reads,
//! textures uploaded once (a packed depth each frame).

use std::collections::HashMap;
use std::hash::{Hash, Hasher};
use std::sync::Arc;

use rtsl_compiler::ir::numerics::{Filter, Precision, Texture};
use rtsl_compiler::ir::Op;

use crate::device::{columns, uniform_bytes, Device};
use crate::frame::{frame, Draw};
use crate::image::Image;
use crate::scene::{Blend, Scene};

const COLOR: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
const DEPTH: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The offscreen target: what the window shows too.
pub struct Target {
    pub size: [u32; 2],
    pub samples: u32,
    /// The single-sample colour (resolved into when multisampled).
    pub color: wgpu::Texture,
    msaa: Option<wgpu::Texture>,
    pub depth: wgpu::Texture,
}

impl Target {
    pub fn new(d: &wgpu::Device, size: [u32; 2], samples: u32) -> Target {
        let extent = wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: 1 };
        let make = |format, samples, usage| {
            d.create_texture(&wgpu::TextureDescriptor {
                label: None,
                size: extent,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        use wgpu::TextureUsages as U;
        let color = make(COLOR, 1, U::RENDER_ATTACHMENT | U::COPY_SRC | U::TEXTURE_BINDING);
        let msaa = (samples > 1).then(|| make(COLOR, samples, U::RENDER_ATTACHMENT));
        let depth = make(
            DEPTH,
            samples,
            if samples > 1 { U::RENDER_ATTACHMENT } else { U::RENDER_ATTACHMENT | U::TEXTURE_BINDING },
        );
        Target { size, samples, color, msaa, depth }
    }
}

/// Pipelines by program and state, shared by renderers on one device (a
/// window's load thread builds them, its UI thread draws with them).
type Pipelines = Arc<std::sync::Mutex<HashMap<u64, wgpu::RenderPipeline>>>;

struct Uploaded {
    /// The device's texture (a packed depth is written into it each frame).
    gpu: wgpu::Texture,
    view: wgpu::TextureView,
    sampler: wgpu::Sampler,
    dim: wgpu::TextureViewDimension,
    texture: Arc<Texture>,
}

/// Pipeline cache use since the renderer was made, for the benchmarks.
#[derive(Clone, Debug, Default)]
pub struct Counters {
    pub pipelines_built: usize,
    pub pipelines_reused: usize,
}

/// A mesh's buffers for one attribute layout, kept while the mesh lives.
struct MeshBuffers {
    mesh: std::sync::Weak<crate::mesh::Mesh>,
    signature: u64,
    vbuf: wgpu::Buffer,
    ibuf: wgpu::Buffer,
    layout: Vec<wgpu::VertexAttribute>,
    stride: u64,
}

pub struct Renderer {
    pub gpu: Device,
    pipelines: Pipelines,
    meshes: HashMap<(usize, u64), MeshBuffers>,
    packer: Option<crate::packing::Packer>,
    textures: HashMap<usize, Uploaded>,
    target: Option<Target>,
    pub counters: Counters,
}

fn row_pitch(width: u32, bytes: u32) -> u32 {
    (width * bytes).div_ceil(256) * 256
}

impl Renderer {
    pub fn new() -> Result<Renderer, String> {
        Ok(Renderer::with_device(Device::new()?))
    }

    /// A renderer on a device made elsewhere (the window's).
    pub fn with_device(gpu: Device) -> Renderer {
        Renderer {
            gpu,
            pipelines: Pipelines::default(),
            meshes: HashMap::new(),
            packer: None,
            textures: HashMap::new(),
            target: None,
            counters: Counters::default(),
        }
    }

    /// A renderer on the same device sharing this one's pipelines (and
    /// nothing else): [`Renderer::prepare`] on another thread.
    pub fn sharing(&self) -> Renderer {
        Renderer { pipelines: self.pipelines.clone(), ..Renderer::with_device(self.gpu.clone()) }
    }

    /// Builds the pipelines the frame at `t` needs without drawing it, so
    /// that the renderer drawing it (sharing them) finds them made: shader
    /// compilation is the slow part of a first frame.
    pub fn prepare(&mut self, scene: &Scene, t: f64, size: [u32; 2]) -> Result<(), String> {
        self.alive()?;
        let draws = frame(scene, t, size, Precision::F32)?;
        let scope = self.gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
        for draw in &draws {
            let (layout, stride) = vertex_layout(draw)?;
            let bound = bound_textures(scene, draw)?;
            let kinds: Vec<_> = bound.iter().map(|b| (b.0, b.1, b.2)).collect();
            let bgl = self.gpu.bind_group_layout(&kinds);
            self.pipeline(draw, &layout, stride, (&bgl, &kinds), scene.samples);
        }
        match pollster::block_on(scope.pop()) {
            Some(e) => Err(format!("wgpu rejects the pipeline: {e}")),
            None => Ok(()),
        }
    }

    fn alive(&self) -> Result<(), String> {
        match self.gpu.lost() {
            Some(why) => Err(format!("the GPU device was lost ({why}); nothing more can be drawn on it")),
            None => Ok(()),
        }
    }

    /// The target the last frame was drawn into.
    pub fn target(&self) -> Option<&Target> {
        self.target.as_ref()
    }

    /// Textures on the device now.
    pub fn uploaded_textures(&self) -> usize {
        self.textures.len()
    }

    fn target_for(&mut self, size: [u32; 2], samples: u32) -> &Target {
        if self.target.as_ref().is_none_or(|t| t.size != size || t.samples != samples) {
            self.target = Some(Target::new(&self.gpu.device, size, samples));
        }
        self.target.as_ref().expect("made above")
    }

    fn texture(&mut self, scene: &Scene, index: usize) -> Result<(), String> {
        let st = &scene.textures[index];
        if self.textures.get(&index).is_some_and(|u| Arc::ptr_eq(&u.texture, &st.texture)) {
            return Ok(());
        }
        if st.sampler.filter == Filter::Linear && !self.gpu.linear {
            return Err(format!("{} cannot filter float textures linearly (texture `{}`)", self.gpu.adapter, st.name));
        }
        let (gpu, (view, sampler, dim)) = if let Some(side) = st.packed_depth {
            // Written by the packing pass, never uploaded.
            let texture = crate::packing::Packer::texture(&self.gpu.device, side);
            let view = texture.create_view(&Default::default());
            let sampler = self.gpu.device.create_sampler(&wgpu::SamplerDescriptor::default());
            (texture, (view, sampler, wgpu::TextureViewDimension::D2))
        } else {
            self.gpu.upload(&st.texture, &st.sampler)
        };
        self.textures.insert(index, Uploaded { gpu, view, sampler, dim, texture: st.texture.clone() });
        Ok(())
    }

    /// Renders the scene at time `t` into a picture of `size`.
    pub fn render(&mut self, scene: &Scene, t: f64, size: [u32; 2]) -> Result<Image, String> {
        self.draw(scene, t, size)?;
        self.read_color(size)
    }

    /// Draws the frame into the target (`Renderer::target`), reading
    /// nothing back: what a window shows.
    pub fn draw(&mut self, scene: &Scene, t: f64, size: [u32; 2]) -> Result<(), String> {
        self.alive()?;
        let draws = frame(scene, t, size, Precision::F32)?;
        let scope = self.gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
        for i in draws.iter().flat_map(|d| d.units.iter().copied()).collect::<Vec<_>>() {
            self.texture(scene, i)?;
        }
        let samples = scene.samples;
        self.target_for(size, samples);
        let mut cleared = false;
        let mut packed: Vec<usize> = Vec::new();
        let mut start = 0;
        // Drawn in runs: a run ends where the next object reads a packed
        // depth that has not been made yet from what is drawn so far.
        while start <= draws.len() {
            let end = (start..draws.len())
                .find(|&i| {
                    draws[i].units.iter().any(|&u| scene.textures[u].packed_depth.is_some() && !packed.contains(&u))
                })
                .unwrap_or(draws.len());
            if end > start || !cleared {
                self.draw_run(scene, &draws[start..end], size, !cleared)?;
                cleared = true;
            }
            if end == draws.len() {
                break;
            }
            if samples > 1 {
                return Err("a packed depth texture needs `samples = 1`".into());
            }
            for u in draws[end].units.clone() {
                if scene.textures[u].packed_depth.is_some() && !packed.contains(&u) {
                    let packer = self.packer.get_or_insert_with(|| crate::packing::Packer::new(&self.gpu.device));
                    let target = self.target.as_ref().ok_or("no target")?;
                    packer.run(&self.gpu, &target.depth, &self.textures[&u].gpu, size);
                    packed.push(u);
                }
            }
            start = end;
        }
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(format!("wgpu rejects the frame: {e}"));
        }
        Ok(())
    }

    fn pipeline(
        &mut self,
        draw: &Draw,
        layout: &[wgpu::VertexAttribute],
        stride: u64,
        (bgl, bound): (&wgpu::BindGroupLayout, &[(u32, bool, wgpu::TextureViewDimension)]),
        samples: u32,
    ) -> wgpu::RenderPipeline {
        let o = draw.object;
        let mut h = std::collections::hash_map::DefaultHasher::new();
        o.wgsl.hash(&mut h);
        for a in layout {
            (a.shader_location, a.offset, a.format as u32).hash(&mut h);
        }
        (stride, o.blend, o.depth_write, samples).hash(&mut h);
        // The bind group layout: each texture's dimension and filtering.
        for (binding, linear, dim) in bound {
            (*binding, *dim as u32, *linear).hash(&mut h);
        }
        let key = h.finish();
        if let Some(p) = self.pipelines.lock().ok().and_then(|p| p.get(&key).cloned()) {
            self.counters.pipelines_reused += 1;
            return p;
        }
        self.counters.pipelines_built += 1;
        let d = &self.gpu.device;
        let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(&o.name),
            source: wgpu::ShaderSource::Wgsl(o.wgsl.as_str().into()),
        });
        let pl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: None,
            bind_group_layouts: &[Some(bgl)],
            immediate_size: 0,
        });
        let buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: stride,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: layout,
        })];
        use wgpu::{BlendComponent as C, BlendFactor as F, BlendOperation as Op};
        let blend = match o.blend {
            Blend::None => None,
            Blend::Alpha => Some(wgpu::BlendState {
                color: C { src_factor: F::SrcAlpha, dst_factor: F::OneMinusSrcAlpha, operation: Op::Add },
                alpha: C { src_factor: F::One, dst_factor: F::OneMinusSrcAlpha, operation: Op::Add },
            }),
            Blend::Premultiplied => Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
            Blend::Add => Some(wgpu::BlendState {
                color: C { src_factor: F::One, dst_factor: F::One, operation: Op::Add },
                alpha: C { src_factor: F::One, dst_factor: F::One, operation: Op::Add },
            }),
        };
        let pipeline = d.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(&o.name),
            layout: Some(&pl),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: if layout.is_empty() { &[] } else { &buffers },
            },
            primitive: wgpu::PrimitiveState { topology: wgpu::PrimitiveTopology::TriangleList, ..Default::default() },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH,
                depth_write_enabled: Some(o.depth_write),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState { count: samples, ..Default::default() },
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState { format: COLOR, blend, write_mask: wgpu::ColorWrites::ALL })],
            }),
            multiview_mask: None,
            cache: None,
        });
        if let Ok(mut p) = self.pipelines.lock() {
            p.insert(key, pipeline.clone());
        }
        pipeline
    }

    fn draw_run(&mut self, scene: &Scene, draws: &[Draw], size: [u32; 2], clear: bool) -> Result<(), String> {
        struct Prepared {
            pipeline: wgpu::RenderPipeline,
            bind: wgpu::BindGroup,
            vbuf: wgpu::Buffer,
            ibuf: wgpu::Buffer,
            count: u32,
            has_attrs: bool,
        }
        let mut prepared = Vec::new();
        for draw in draws {
            let plan = &draw.object.plan;
            let uniforms = uniform_bytes(plan, &draw.host, size);
            let ubuf = self.gpu.buffer(&uniforms, wgpu::BufferUsages::UNIFORM);
            let mut bound = Vec::new();
            for (binding, linear, _, index) in bound_textures(scene, draw)? {
                let up = self.textures.get(&index).ok_or_else(|| format!("texture {index} was not uploaded"))?;
                bound.push((binding, linear, (up.view.clone(), up.sampler.clone(), up.dim)));
            }
            let (bgl, bind) = self.gpu.bindings(&ubuf, &bound);
            let signature = attribute_signature(draw);
            let ptr = Arc::as_ptr(&draw.mesh) as usize;
            let fresh = self
                .meshes
                .get(&(ptr, signature))
                .is_none_or(|m| m.mesh.upgrade().is_none_or(|live| !Arc::ptr_eq(&live, &draw.mesh)));
            if fresh {
                let (vertex, layout, stride) = vertex_buffer(draw)?;
                let vbuf = self.gpu.buffer(&vertex, wgpu::BufferUsages::VERTEX);
                let indices: Vec<u8> = draw.mesh.triangles.iter().flatten().flat_map(|i| i.to_le_bytes()).collect();
                let ibuf = self.gpu.buffer(&indices, wgpu::BufferUsages::INDEX);
                // Meshes made per frame (slices) die with it: drop their buffers.
                self.meshes.retain(|_, m| m.mesh.strong_count() > 0);
                let mesh = Arc::downgrade(&draw.mesh);
                self.meshes.insert((ptr, signature), MeshBuffers { mesh, signature, vbuf, ibuf, layout, stride });
            }
            let m = &self.meshes[&(ptr, signature)];
            let (vbuf, ibuf, layout, stride) = (m.vbuf.clone(), m.ibuf.clone(), m.layout.clone(), m.stride);
            debug_assert_eq!(m.signature, signature);
            let kinds: Vec<_> = bound.iter().map(|(binding, linear, (_, _, dim))| (*binding, *linear, *dim)).collect();
            let pipeline = self.pipeline(draw, &layout, stride, (&bgl, &kinds), scene.samples);
            prepared.push(Prepared {
                pipeline,
                bind,
                vbuf,
                ibuf,
                count: draw.mesh.triangles.len() as u32 * 3,
                has_attrs: !layout.is_empty(),
            });
        }
        let target = self.target.as_ref().ok_or("no target")?;
        let color_view = target.color.create_view(&Default::default());
        let msaa_view = target.msaa.as_ref().map(|m| m.create_view(&Default::default()));
        let depth_view = target.depth.create_view(&Default::default());
        let bg = scene.background;
        let mut enc = self.gpu.device.create_command_encoder(&Default::default());
        {
            let (view, resolve) = match &msaa_view {
                Some(m) => (m, Some(&color_view)),
                None => (&color_view, None),
            };
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: None,
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: resolve,
                    ops: wgpu::Operations {
                        load: if clear {
                            wgpu::LoadOp::Clear(wgpu::Color { r: bg[0], g: bg[1], b: bg[2], a: bg[3] })
                        } else {
                            wgpu::LoadOp::Load
                        },
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: if clear { wgpu::LoadOp::Clear(1.0) } else { wgpu::LoadOp::Load },
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                ..Default::default()
            });
            for p in &prepared {
                pass.set_pipeline(&p.pipeline);
                pass.set_bind_group(0, &p.bind, &[]);
                if p.has_attrs {
                    pass.set_vertex_buffer(0, p.vbuf.slice(..));
                }
                pass.set_index_buffer(p.ibuf.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..p.count, 0, 0..1);
            }
        }
        self.gpu.queue.submit([enc.finish()]);
        Ok(())
    }

    fn read(&self, texture: &wgpu::Texture, size: [u32; 2]) -> Result<Vec<u8>, String> {
        let pitch = row_pitch(size[0], 4);
        let d = &self.gpu.device;
        let buf = d.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: pitch as u64 * size[1] as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = d.create_command_encoder(&Default::default());
        enc.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buf,
                layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(pitch), rows_per_image: None },
            },
            wgpu::Extent3d { width: size[0], height: size[1], depth_or_array_layers: 1 },
        );
        self.gpu.queue.submit([enc.finish()]);
        let slice = buf.slice(..);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        d.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| e.to_string())?;
        let bytes = slice.get_mapped_range().map_err(|e| format!("{e:?}"))?;
        let mut out = Vec::with_capacity((size[0] * size[1] * 4) as usize);
        for row in 0..size[1] as usize {
            let at = row * pitch as usize;
            out.extend_from_slice(&bytes[at..at + size[0] as usize * 4]);
        }
        Ok(out)
    }

    fn read_color(&self, size: [u32; 2]) -> Result<Image, String> {
        let target = self.target.as_ref().ok_or("no target")?;
        let bytes = self.read(&target.color, size)?;
        let pixels = bytes.chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]).collect();
        Ok(Image { width: size[0], height: size[1], pixels })
    }
}

/// What the vertex data of a draw depends on besides the mesh: the
/// attributes read and the streams the object maps its parameters to.
fn attribute_signature(draw: &Draw) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    let p = &draw.object.program;
    for a in &draw.object.plan.attributes {
        let op = &p.node(a.node).op;
        (a.location, op).hash(&mut h);
        // Only a parameter an attribute reads shapes the vertices (a
        // primitive-group value set by a slider does not).
        if let Op::Input(rtsl_compiler::ir::Input::Param { index, .. }) = op {
            format!("{:?}", draw.object.params.get(*index)).hash(&mut h);
        }
    }
    h.finish()
}

/// The textures a draw binds: binding, linear filtering, dimension and
/// scene texture index, in the plan's order.
fn bound_textures(scene: &Scene, draw: &Draw) -> Result<Vec<(u32, bool, wgpu::TextureViewDimension, usize)>, String> {
    let mut bound = Vec::new();
    for t in &draw.object.plan.textures {
        let unit = draw
            .host
            .get(t.node.0 as usize)
            .and_then(|v| v.as_ref()?.as_texref())
            .ok_or_else(|| format!("texture `{}` has no unit", t.name))?;
        let index = *draw.units.get(unit as usize).ok_or_else(|| format!("no texture in unit {unit}"))?;
        let st = &scene.textures[index];
        let dim = match st.packed_depth {
            Some(_) => wgpu::TextureViewDimension::D2,
            None => crate::device::view_dimension(st.texture.dims),
        };
        bound.push((t.binding, st.sampler.filter == Filter::Linear, dim, index));
    }
    Ok(bound)
}

/// The vertex layout of a draw: each attribute the plan lists, packed, and
/// the stride; with the inputs that feed them.
fn vertex_inputs(draw: &Draw) -> Result<(Vec<wgpu::VertexAttribute>, u64, Vec<rtsl_compiler::ir::Input>), String> {
    let plan = &draw.object.plan;
    let p = &draw.object.program;
    let mut layout = Vec::new();
    let mut offset = 0u64;
    let mut inputs = Vec::new();
    for a in &plan.attributes {
        let Op::Input(input) = &p.node(a.node).op else {
            return Err(format!("attribute `{}` is not an input", a.name));
        };
        let sample = draw.attribute(input, 0).ok_or_else(|| format!("no geometry feeds attribute `{}`", a.name))?;
        let cols = columns(&sample, 0);
        if cols.len() != 1 {
            return Err(format!("attribute `{}`: matrices per vertex are not supported", a.name));
        }
        let n = cols[0].len();
        let format = match n {
            1 => wgpu::VertexFormat::Float32,
            2 => wgpu::VertexFormat::Float32x2,
            3 => wgpu::VertexFormat::Float32x3,
            _ => wgpu::VertexFormat::Float32x4,
        };
        layout.push(wgpu::VertexAttribute { format, offset, shader_location: a.location });
        offset += 4 * n as u64;
        inputs.push(input.clone());
    }
    Ok((layout, offset.max(4), inputs))
}

fn vertex_layout(draw: &Draw) -> Result<(Vec<wgpu::VertexAttribute>, u64), String> {
    vertex_inputs(draw).map(|(layout, stride, _)| (layout, stride))
}

/// The interleaved vertices: each attribute the plan lists, from the mesh.
fn vertex_buffer(draw: &Draw) -> Result<(Vec<u8>, Vec<wgpu::VertexAttribute>, u64), String> {
    let (layout, stride, inputs) = vertex_inputs(draw)?;
    let count = draw.mesh.positions.len();
    let mut bytes = Vec::with_capacity(count * stride as usize);
    for i in 0..count {
        for input in &inputs {
            let v = draw.attribute(input, i).ok_or("a vertex without an attribute")?;
            for x in columns(&v, 0).concat() {
                bytes.extend_from_slice(&x.to_le_bytes());
            }
        }
        if inputs.is_empty() {
            bytes.extend_from_slice(&[0; 4]);
        }
    }
    Ok((bytes, layout, stride))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(stem: &str) -> Scene {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
        crate::scene::default_for(&root.join(format!("{stem}.rtsl")), None, &Default::default()).unwrap().0
    }

    #[test]
    fn pipelines_prepared_on_another_thread_are_the_ones_drawn_with() {
        let mut r = Renderer::new().unwrap();
        let s = scene("applytexture");
        let mut helper = r.sharing();
        let s2 = s.clone();
        let helper = std::thread::spawn(move || {
            helper.prepare(&s2, 0.0, [32, 32]).unwrap();
            helper
        })
        .join()
        .unwrap();
        assert_eq!(helper.counters.pipelines_built, 1);
        assert_eq!(helper.uploaded_textures(), 0, "preparing uploads nothing");
        r.render(&s, 0.0, [32, 32]).unwrap();
        assert_eq!((r.counters.pipelines_built, r.counters.pipelines_reused), (0, 1));
    }

    #[test]
    fn a_lost_device_is_a_message_not_a_panic() {
        let mut r = Renderer::new().unwrap();
        let s = scene("applytexture");
        r.render(&s, 0.0, [16, 16]).unwrap();
        r.gpu.device.destroy();
        let _ = r.gpu.device.poll(wgpu::PollType::wait_indefinitely());
        let e = r.render(&s, 0.0, [16, 16]).unwrap_err();
        assert!(e.contains("device was lost"), "{e}");
    }

    #[test]
    fn vertices_hold_only_the_attributes_the_program_reads() {
        // applytexture reads `uv` and the position: two float4s, while the
        // sphere also has normals, tangents and binormals.
        let s = scene("applytexture");
        let draws = frame(&s, 0.0, [4, 4], Precision::F32).unwrap();
        let (bytes, layout, stride) = vertex_buffer(&draws[0]).unwrap();
        assert_eq!((layout.len(), stride), (2, 32));
        assert_eq!(bytes.len(), 32 * draws[0].mesh.positions.len());
        // anisotropic1 reads the normal and the binormal, and its unqualified
        // parameters `lightpos` and `lightcolor` are per vertex: five.
        let s = scene("anisotropic1");
        let draws = frame(&s, 0.0, [4, 4], Precision::F32).unwrap();
        let (_, layout, _) = vertex_buffer(&draws[0]).unwrap();
        let formats: Vec<_> = layout.iter().map(|a| a.format).collect();
        assert_eq!(formats.len(), 5, "{formats:?}");
        assert_eq!(formats.iter().filter(|f| **f == wgpu::VertexFormat::Float32x3).count(), 2, "{formats:?}");
    }
}
