//! The depth pre-pass on the GPU: the depth of what is drawn so far packed
//! into a texture the way the chapter's flame unpacks it, by one
//! full-screen pass (no round trip through the CPU). The arithmetic is
//! exact in f32 (scalings by powers of two, integer parts subtracted), so it
//! gives the bits [`crate::texgen::pack_depth`] gives.

const SHADER: &str = r#"
@group(0) @binding(0) var depth: texture_depth_2d;
@group(0) @binding(1) var<uniform> picture: vec4<u32>;

@vertex
fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let p = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(p * 2.0 - 1.0, 0.0, 1.0);
}

fn pack(d0: f32) -> vec4<f32> {
    let d = clamp(d0, 0.0, 1.0);
    let r = min(floor(d * 256.0), 255.0);
    let rest = d * 256.0 - r;
    let g = min(floor(rest * 256.0), 255.0);
    let b = min(round((rest * 256.0 - g) * 256.0), 255.0);
    return vec4<f32>(r / 256.0, g / 256.0, b / 256.0, 1.0);
}

// Texel (x, y) of the packed texture is pixel (x, y) counted from the lower
// left (as xyz_screen() counts); texels beyond the picture hold the far plane.
@fragment
fn fs(@builtin(position) at: vec4<f32>) -> @location(0) vec4<f32> {
    let t = vec2<u32>(at.xy);
    if t.x >= picture.x || t.y >= picture.y {
        return pack(1.0);
    }
    return pack(textureLoad(depth, vec2<u32>(t.x, picture.y - 1u - t.y), 0));
}
"#;

pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;

pub struct Packer {
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
}

impl Packer {
    pub fn new(d: &wgpu::Device) -> Packer {
        let module = d.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("depth packing"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let layout = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: None,
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
            ],
        });
        let pl = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: None,
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = d.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("depth packing"),
            layout: Some(&pl),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        Packer { pipeline, layout }
    }

    /// A texture of side `n` the pass can write and shaders can read.
    pub fn texture(d: &wgpu::Device, n: u32) -> wgpu::Texture {
        d.create_texture(&wgpu::TextureDescriptor {
            label: Some("packed depth"),
            size: wgpu::Extent3d { width: n, height: n, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        })
    }

    /// Packs `depth` (the picture's depth buffer, `size`) into `into`.
    pub fn run(&self, gpu: &crate::device::Device, depth: &wgpu::Texture, into: &wgpu::Texture, size: [u32; 2]) {
        let d = &gpu.device;
        let picture = gpu.buffer(&[size[0], size[1], 0, 0].map(u32::to_le_bytes).concat(), wgpu::BufferUsages::UNIFORM);
        let depth_view = depth
            .create_view(&wgpu::TextureViewDescriptor { aspect: wgpu::TextureAspect::DepthOnly, ..Default::default() });
        let bind = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&depth_view) },
                wgpu::BindGroupEntry { binding: 1, resource: picture.as_entire_binding() },
            ],
        });
        let view = into.create_view(&Default::default());
        let mut enc = d.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("depth packing"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                ..Default::default()
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.draw(0..3, 0..1);
        }
        gpu.queue.submit([enc.finish()]);
    }
}
