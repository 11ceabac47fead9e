//! A headless wgpu device that runs a compiled program for one pixel: the
//! GPU oracle of the differential tests, and the start of the renderer.
//!
//! One vertex is drawn as a point into a 1×1 `Rgba32Float` target, so every
//! interpolant arrives with its vertex's value and the fragment's colour is
//! the value the CPU interpreter computes at that one point. The caller sets
//! `__mvp` so that the point lands on the pixel (see [`POINT_MVP`]) and
//! `__position.w = 1`; the uniforms and the vertex come from the plan's
//! layout, with the values the IR interpreter computes for those nodes.

use rtsl_compiler::backend::plan::{plan, Plan};
use rtsl_compiler::backend::{emit, Target};
use rtsl_compiler::ir::eval::{evaluate, Inputs};
use rtsl_compiler::ir::numerics::{Filter, FragmentInputs, Precision, Sampler, Texture, Value};

use crate::device::{columns, uniform_bytes, Device};
use rtsl_compiler::ir::{Program, SourceLines};

/// `__mvp` rows that put any point with w = 1 at the centre of the pixel,
/// depth 0.5.
pub const POINT_MVP: [[f64; 4]; 4] = [[0.0; 4], [0.0; 4], [0.0, 0.0, 0.0, 0.5], [0.0, 0.0, 0.0, 1.0]];

/// `xyz_screen()` at that pixel (the viewport is 1×1).
pub const POINT_XYZ_SCREEN: [f64; 4] = [0.5, 0.5, 0.5, 1.0];

pub struct Headless {
    pub gpu: Device,
}

impl Headless {
    /// A device on the first Vulkan adapter (lavapipe in CI).
    pub fn new() -> Result<Headless, String> {
        Device::new().map(|gpu| Headless { gpu })
    }

    /// The colour `p` computes on the GPU for `inputs`; a texref parameter
    /// `Value::Texref(unit)` reads `textures[unit]` (uploaded as
    /// `Rgba32Float`; a linear filter needs [`Headless::linear`]).
    pub fn shade_point(
        &self,
        p: &Program,
        sources: &dyn SourceLines,
        inputs: &Inputs,
        textures: &[(Texture, Sampler)],
    ) -> Result<[f32; 4], String> {
        let plan = plan(p);
        let frag = FragmentInputs { xyz_screen: POINT_XYZ_SCREEN };
        let units = textures.to_vec();
        let values = evaluate(p, inputs, Precision::F32, &units, &frag).map_err(|e| e.to_string())?;
        let uniforms = uniform_bytes(&plan, &values, [1, 1]);
        let (vertex, layout) = vertex_bytes(&plan, &values);
        let (wgsl, _, _) = emit(p, sources, Target::Wgsl);
        let mut bound = Vec::new();
        for t in &plan.textures {
            let unit = values
                .get(t.node.0 as usize)
                .and_then(|v| v.as_ref()?.as_texref())
                .ok_or_else(|| format!("texture `{}` has no unit", t.name))?;
            let (tex, sampler) = textures.get(unit as usize).ok_or_else(|| format!("no texture in unit {unit}"))?;
            if sampler.filter == Filter::Linear && !self.gpu.linear {
                return Err(format!("{} cannot filter Rgba32Float textures linearly", self.gpu.adapter));
            }
            bound.push((t.binding, tex, sampler));
        }
        self.draw(&wgsl, &uniforms, &vertex, &layout, &bound)
    }

    fn draw(
        &self,
        wgsl: &str,
        uniforms: &[u8],
        vertex: &[u8],
        attrs: &[wgpu::VertexAttribute],
        textures: &[(u32, &Texture, &Sampler)],
    ) -> Result<[f32; 4], String> {
        let d = &self.gpu.device;
        let scope = d.push_error_scope(wgpu::ErrorFilter::Validation);
        let uploaded: Vec<_> =
            textures.iter().map(|(b, t, s)| (*b, s.filter == Filter::Linear, self.gpu.upload(t, s).1)).collect();
        let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: None,
            source: wgpu::ShaderSource::Wgsl(wgsl.into()),
        });
        let ubuf = self.gpu.buffer(uniforms, wgpu::BufferUsages::UNIFORM);
        let (bgl, bind) = self.gpu.bindings(&ubuf, &uploaded);
        let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: None,
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        let stride = vertex.len().max(4) as u64;
        let buffers = [Some(wgpu::VertexBufferLayout {
            array_stride: stride,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: attrs,
        })];
        let format = wgpu::TextureFormat::Rgba32Float;
        let pipeline = d.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: None,
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: if attrs.is_empty() { &[] } else { &buffers },
            },
            primitive: wgpu::PrimitiveState { topology: wgpu::PrimitiveTopology::PointList, ..Default::default() },
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let vbuf = self.gpu.buffer(vertex, wgpu::BufferUsages::VERTEX);
        let target = d.create_texture(&wgpu::TextureDescriptor {
            label: None,
            size: wgpu::Extent3d { width: 1, height: 1, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = target.create_view(&wgpu::TextureViewDescriptor::default());
        let readback = d.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: 256,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor::default());
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: None,
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                ..Default::default()
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bind, &[]);
            if !attrs.is_empty() {
                pass.set_vertex_buffer(0, vbuf.slice(..));
            }
            pass.draw(0..1, 0..1);
        }
        enc.copy_texture_to_buffer(
            target.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &readback,
                layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(256), rows_per_image: None },
            },
            wgpu::Extent3d { width: 1, height: 1, depth_or_array_layers: 1 },
        );
        self.gpu.queue.submit([enc.finish()]);
        if let Some(e) = pollster::block_on(scope.pop()) {
            return Err(format!("wgpu rejects the program: {e}"));
        }
        let slice = readback.slice(..);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        d.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| e.to_string())?;
        let bytes = slice.get_mapped_range().map_err(|e| format!("{e:?}"))?;
        let mut out = [0f32; 4];
        for (i, c) in out.iter_mut().enumerate() {
            *c = f32::from_le_bytes([bytes[4 * i], bytes[4 * i + 1], bytes[4 * i + 2], bytes[4 * i + 3]]);
        }
        Ok(out)
    }
}

/// One vertex holding every attribute (a matrix as consecutive columns),
/// and the attribute layout.
fn vertex_bytes(plan: &Plan, values: &[Option<Value>]) -> (Vec<u8>, Vec<wgpu::VertexAttribute>) {
    let mut bytes = Vec::new();
    let mut attrs = Vec::new();
    for a in &plan.attributes {
        let value = values.get(a.node.0 as usize).cloned().flatten();
        let cols = value.map(|v| columns(&v, 0)).unwrap_or_default();
        for (j, col) in cols.iter().enumerate() {
            let format = match col.len() {
                1 => wgpu::VertexFormat::Float32,
                2 => wgpu::VertexFormat::Float32x2,
                3 => wgpu::VertexFormat::Float32x3,
                _ => wgpu::VertexFormat::Float32x4,
            };
            attrs.push(wgpu::VertexAttribute {
                format,
                offset: bytes.len() as u64,
                shader_location: a.location + j as u32,
            });
            for x in col {
                bytes.extend_from_slice(&x.to_le_bytes());
            }
        }
    }
    (bytes, attrs)
}
