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
use rtsl_compiler::ir::builtin::TexDim;
use rtsl_compiler::ir::eval::{evaluate, Inputs};
use rtsl_compiler::ir::numerics::{Filter, FragmentInputs, Precision, Sampler, Texture, Value, Wrap};
use rtsl_compiler::ir::{Program, SourceLines};

/// `__mvp` rows that put any point with w = 1 at the centre of the pixel,
/// depth 0.5.
pub const POINT_MVP: [[f64; 4]; 4] = [[0.0; 4], [0.0; 4], [0.0, 0.0, 0.0, 0.5], [0.0, 0.0, 0.0, 1.0]];

/// `xyz_screen()` at that pixel (the viewport is 1×1).
pub const POINT_XYZ_SCREEN: [f64; 4] = [0.5, 0.5, 0.5, 1.0];

pub struct Headless {
    device: wgpu::Device,
    queue: wgpu::Queue,
    /// The adapter's name, for reports ("llvmpipe (LLVM 15.0.6, 256 bits)").
    pub adapter: String,
    /// Whether `Rgba32Float` textures can be sampled with a linear filter
    /// (`FLOAT32_FILTERABLE`; lavapipe has it).
    pub linear: bool,
}

impl Headless {
    /// A device on the first Vulkan adapter (lavapipe in CI).
    pub fn new() -> Result<Headless, String> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends: wgpu::Backends::VULKAN,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
            .map_err(|e| format!("no Vulkan adapter ({e}); install mesa-vulkan-drivers"))?;
        let name = adapter.get_info().name;
        let required_features = adapter.features() & wgpu::Features::FLOAT32_FILTERABLE;
        let desc = wgpu::DeviceDescriptor { required_features, ..Default::default() };
        let (device, queue) = pollster::block_on(adapter.request_device(&desc)).map_err(|e| format!("{name}: {e}"))?;
        Ok(Headless { device, queue, adapter: name, linear: !required_features.is_empty() })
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
        let uniforms = uniform_bytes(&plan, &values);
        let (vertex, layout) = vertex_bytes(&plan, &values);
        let (wgsl, _, _) = emit(p, sources, Target::Wgsl);
        let mut bound = Vec::new();
        for t in &plan.textures {
            let unit = values
                .get(t.node.0 as usize)
                .and_then(|v| v.as_ref()?.as_texref())
                .ok_or_else(|| format!("texture `{}` has no unit", t.name))?;
            let (tex, sampler) = textures.get(unit as usize).ok_or_else(|| format!("no texture in unit {unit}"))?;
            if sampler.filter == Filter::Linear && !self.linear {
                return Err(format!("{} cannot filter Rgba32Float textures linearly", self.adapter));
            }
            bound.push((t.binding, tex, sampler));
        }
        self.draw(&wgsl, &uniforms, &vertex, &layout, &bound)
    }

    /// A texture's view and sampler, bound at `binding` and `binding + 1`.
    fn upload(
        &self,
        tex: &Texture,
        sampler: &Sampler,
    ) -> (wgpu::TextureView, wgpu::Sampler, wgpu::TextureViewDimension) {
        let (dimension, view) = match tex.dims {
            TexDim::D2 => (wgpu::TextureDimension::D2, wgpu::TextureViewDimension::D2),
            TexDim::D3 => (wgpu::TextureDimension::D3, wgpu::TextureViewDimension::D3),
            TexDim::Cube => (wgpu::TextureDimension::D2, wgpu::TextureViewDimension::Cube),
        };
        let size = wgpu::Extent3d { width: tex.width, height: tex.height, depth_or_array_layers: tex.depth };
        let texture = self.device.create_texture(&wgpu::TextureDescriptor {
            label: None,
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension,
            format: wgpu::TextureFormat::Rgba32Float,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let bytes: Vec<u8> = tex.texels.iter().flat_map(|t| t.iter().flat_map(|c| c.to_le_bytes())).collect();
        self.queue.write_texture(
            texture.as_image_copy(),
            &bytes,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(16 * tex.width),
                rows_per_image: Some(tex.height),
            },
            size,
        );
        let view_desc = wgpu::TextureViewDescriptor { dimension: Some(view), ..Default::default() };
        let address = |w: Wrap| match w {
            Wrap::Repeat => wgpu::AddressMode::Repeat,
            Wrap::ClampToEdge => wgpu::AddressMode::ClampToEdge,
            Wrap::MirroredRepeat => wgpu::AddressMode::MirrorRepeat,
        };
        let filter = match sampler.filter {
            Filter::Nearest => wgpu::FilterMode::Nearest,
            Filter::Linear => wgpu::FilterMode::Linear,
        };
        let smp = self.device.create_sampler(&wgpu::SamplerDescriptor {
            address_mode_u: address(sampler.wrap_s),
            address_mode_v: address(sampler.wrap_t),
            address_mode_w: address(sampler.wrap_r),
            mag_filter: filter,
            min_filter: filter,
            ..Default::default()
        });
        (texture.create_view(&view_desc), smp, view)
    }

    fn draw(
        &self,
        wgsl: &str,
        uniforms: &[u8],
        vertex: &[u8],
        attrs: &[wgpu::VertexAttribute],
        textures: &[(u32, &Texture, &Sampler)],
    ) -> Result<[f32; 4], String> {
        let d = &self.device;
        let scope = d.push_error_scope(wgpu::ErrorFilter::Validation);
        let uploaded: Vec<_> =
            textures.iter().map(|(b, t, s)| (*b, s.filter == Filter::Linear, self.upload(t, s))).collect();
        let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: None,
            source: wgpu::ShaderSource::Wgsl(wgsl.into()),
        });
        let ubuf = d.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: uniforms.len().max(16) as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        self.queue.write_buffer(&ubuf, 0, uniforms);
        let mut layout_entries = vec![wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }];
        let mut entries = vec![wgpu::BindGroupEntry { binding: 0, resource: ubuf.as_entire_binding() }];
        for (binding, linear, (view, smp, dim)) in &uploaded {
            layout_entries.push(wgpu::BindGroupLayoutEntry {
                binding: *binding,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: *linear },
                    view_dimension: *dim,
                    multisampled: false,
                },
                count: None,
            });
            layout_entries.push(wgpu::BindGroupLayoutEntry {
                binding: binding + 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(if *linear {
                    wgpu::SamplerBindingType::Filtering
                } else {
                    wgpu::SamplerBindingType::NonFiltering
                }),
                count: None,
            });
            entries
                .push(wgpu::BindGroupEntry { binding: *binding, resource: wgpu::BindingResource::TextureView(view) });
            entries.push(wgpu::BindGroupEntry { binding: binding + 1, resource: wgpu::BindingResource::Sampler(smp) });
        }
        let bgl =
            d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: None, entries: &layout_entries });
        let bind = d.create_bind_group(&wgpu::BindGroupDescriptor { label: None, layout: &bgl, entries: &entries });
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
        let vbuf = d.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: stride,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        if !vertex.is_empty() {
            self.queue.write_buffer(&vbuf, 0, vertex);
        }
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
        self.queue.submit([enc.finish()]);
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

/// The components of a value as the GPU stores them: booleans as 0/1, a
/// matrix as its columns, each column padded to `pad` components.
fn columns(v: &Value, pad: usize) -> Vec<Vec<f32>> {
    match v {
        Value::Float(x) => vec![x.as_slice().iter().map(|&c| c as f32).collect()],
        Value::Bool(b) => vec![vec![f32::from(u8::from(*b))]],
        Value::Matrix(m) => {
            let k = m.size();
            let rows: Vec<Vec<f64>> =
                (0..k).map(|i| m.row(i).map(|r| r.as_slice().to_vec()).unwrap_or_default()).collect();
            (0..k)
                .map(|j| {
                    let mut col: Vec<f32> = rows.iter().map(|r| r.get(j).copied().unwrap_or(0.0) as f32).collect();
                    col.resize(pad.max(k), 0.0);
                    col
                })
                .collect()
        }
        Value::Texref(_) => Vec::new(),
    }
}

fn put(bytes: &mut [u8], at: usize, xs: &[f32]) {
    for (i, x) in xs.iter().enumerate() {
        if let Some(dst) = bytes.get_mut(at + 4 * i..at + 4 * i + 4) {
            dst.copy_from_slice(&x.to_le_bytes());
        }
    }
}

/// The uniform block: each uniform at its std140 offset (matrix columns 16
/// bytes apart); the viewport is 1×1.
fn uniform_bytes(plan: &Plan, values: &[Option<Value>]) -> Vec<u8> {
    let mut bytes = vec![0u8; plan.uniform_size as usize];
    for u in &plan.uniforms {
        let at = u.offset as usize;
        match u.node.and_then(|h| values.get(h.0 as usize).cloned().flatten()) {
            Some(v) => {
                for (j, col) in columns(&v, 4).iter().enumerate() {
                    put(&mut bytes, at + 16 * j, col);
                }
            }
            None if u.source == "viewport" => put(&mut bytes, at, &[1.0, 1.0, 0.0, 0.0]),
            None => {}
        }
    }
    bytes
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
