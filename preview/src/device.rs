//! The wgpu device both the renderer and the one-pixel oracle draw with,
//! and what they share: texture upload and the uniform block's bytes.

use rtsl_compiler::backend::plan::Plan;
use rtsl_compiler::ir::builtin::TexDim;
use rtsl_compiler::ir::numerics::{Filter, Sampler, Texture, Value, Wrap};

#[derive(Clone)]
pub struct Device {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    /// The adapter's name, for reports ("llvmpipe (LLVM 15.0.6, 256 bits)").
    pub adapter: String,
    /// Whether `Rgba32Float` textures can be sampled with a linear filter
    /// (`FLOAT32_FILTERABLE`; lavapipe has it).
    pub linear: bool,
    /// Why the device was lost, once it is (nothing drawn after that).
    lost: std::sync::Arc<std::sync::Mutex<Option<String>>>,
}

/// What to install when there is no adapter at all.
pub const NO_ADAPTER_HELP: &str =
    "no Vulkan adapter; on Debian/Ubuntu `apt install mesa-vulkan-drivers libvulkan1` provides lavapipe (a CPU Vulkan driver)";

/// The device features the renderer uses when the adapter has them.
pub fn wanted_features(adapter: &wgpu::Adapter) -> wgpu::Features {
    adapter.features() & wgpu::Features::FLOAT32_FILTERABLE
}

impl Device {
    /// A device made elsewhere (a window's), with the features it was
    /// created with.
    pub fn from_parts(device: wgpu::Device, queue: wgpu::Queue, adapter: String) -> Device {
        let linear = device.features().contains(wgpu::Features::FLOAT32_FILTERABLE);
        Device::watched(device, queue, adapter, linear)
    }

    /// Records the loss of the device, and errors outside an error scope
    /// (wgpu's default for those is a panic), instead of dying of either.
    fn watched(device: wgpu::Device, queue: wgpu::Queue, adapter: String, linear: bool) -> Device {
        let lost = std::sync::Arc::new(std::sync::Mutex::new(None));
        let l = lost.clone();
        device.set_device_lost_callback(move |reason, message| {
            if let Ok(mut l) = l.lock() {
                *l = Some(format!("{reason:?}: {message}"));
            }
        });
        device.on_uncaptured_error(std::sync::Arc::new(|e| eprintln!("wgpu: {e}")));
        Device { device, queue, adapter, linear, lost }
    }

    /// Why the device was lost, if it was.
    pub fn lost(&self) -> Option<String> {
        self.lost.lock().ok().and_then(|l| l.clone())
    }

    /// A device on the first Vulkan adapter (lavapipe in CI).
    pub fn new() -> Result<Device, String> {
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends: wgpu::Backends::VULKAN,
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
            .map_err(|e| format!("{NO_ADAPTER_HELP} ({e})"))?;
        let name = adapter.get_info().name;
        let required_features = wanted_features(&adapter);
        let desc = wgpu::DeviceDescriptor { required_features, ..Default::default() };
        let (device, queue) = pollster::block_on(adapter.request_device(&desc)).map_err(|e| format!("{name}: {e}"))?;
        Ok(Device::watched(device, queue, name, !required_features.is_empty()))
    }

    /// A texture's view and sampler, bound at `binding` and `binding + 1`.
    pub fn upload(
        &self,
        tex: &Texture,
        sampler: &Sampler,
    ) -> (wgpu::Texture, (wgpu::TextureView, wgpu::Sampler, wgpu::TextureViewDimension)) {
        let view = view_dimension(tex.dims);
        let dimension = match tex.dims {
            TexDim::D3 => wgpu::TextureDimension::D3,
            TexDim::D2 | TexDim::Cube => wgpu::TextureDimension::D2,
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
        let v = texture.create_view(&view_desc);
        (texture, (v, smp, view))
    }

    /// A buffer holding `bytes` (at least 16 bytes long, the smallest
    /// uniform block), for `usage` (`COPY_DST` added).
    pub fn buffer(&self, bytes: &[u8], usage: wgpu::BufferUsages) -> wgpu::Buffer {
        let buf = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: None,
            size: (bytes.len() as u64).max(16),
            usage: usage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        self.queue.write_buffer(&buf, 0, bytes);
        buf
    }

    /// The bind group layout of a draw: the uniforms, then each texture
    /// (binding, linear filtering, dimension) and its sampler.
    pub fn bind_group_layout(&self, textures: &[(u32, bool, wgpu::TextureViewDimension)]) -> wgpu::BindGroupLayout {
        let mut entries = vec![wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        }];
        for &(binding, linear, dim) in textures {
            entries.push(wgpu::BindGroupLayoutEntry {
                binding,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: linear },
                    view_dimension: dim,
                    multisampled: false,
                },
                count: None,
            });
            entries.push(wgpu::BindGroupLayoutEntry {
                binding: binding + 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(if linear {
                    wgpu::SamplerBindingType::Filtering
                } else {
                    wgpu::SamplerBindingType::NonFiltering
                }),
                count: None,
            });
        }
        self.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: None, entries: &entries })
    }

    /// The bind group of one draw: the uniform block at binding 0, each
    /// texture at its binding and its sampler at the next.
    pub fn bindings(
        &self,
        ubuf: &wgpu::Buffer,
        uploaded: &[(u32, bool, (wgpu::TextureView, wgpu::Sampler, wgpu::TextureViewDimension))],
    ) -> (wgpu::BindGroupLayout, wgpu::BindGroup) {
        let kinds: Vec<_> = uploaded.iter().map(|(b, linear, (_, _, dim))| (*b, *linear, *dim)).collect();
        let bgl = self.bind_group_layout(&kinds);
        let mut entries = vec![wgpu::BindGroupEntry { binding: 0, resource: ubuf.as_entire_binding() }];
        for (binding, _, (view, smp, _)) in uploaded {
            entries
                .push(wgpu::BindGroupEntry { binding: *binding, resource: wgpu::BindingResource::TextureView(view) });
            entries.push(wgpu::BindGroupEntry { binding: binding + 1, resource: wgpu::BindingResource::Sampler(smp) });
        }
        let bind =
            self.device.create_bind_group(&wgpu::BindGroupDescriptor { label: None, layout: &bgl, entries: &entries });
        (bgl, bind)
    }
}

/// How a texture of these dimensions is bound.
pub fn view_dimension(dims: TexDim) -> wgpu::TextureViewDimension {
    match dims {
        TexDim::D2 => wgpu::TextureViewDimension::D2,
        TexDim::D3 => wgpu::TextureViewDimension::D3,
        TexDim::Cube => wgpu::TextureViewDimension::Cube,
    }
}

/// The components of a value as the GPU stores them: booleans as 0/1, a
/// matrix as its columns, each column padded to `pad` components.
pub fn columns(v: &Value, pad: usize) -> Vec<Vec<f32>> {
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

pub fn put(bytes: &mut [u8], at: usize, xs: &[f32]) {
    for (i, x) in xs.iter().enumerate() {
        if let Some(dst) = bytes.get_mut(at + 4 * i..at + 4 * i + 4) {
            dst.copy_from_slice(&x.to_le_bytes());
        }
    }
}

/// The uniform block: each uniform at its std140 offset (matrix columns 16
/// bytes apart), the viewport `{width, height}`.
pub fn uniform_bytes(plan: &Plan, values: &[Option<Value>], viewport: [u32; 2]) -> Vec<u8> {
    let mut bytes = vec![0u8; plan.uniform_size as usize];
    for u in &plan.uniforms {
        let at = u.offset as usize;
        match u.node.and_then(|h| values.get(h.0 as usize).cloned().flatten()) {
            Some(v) => {
                for (j, col) in columns(&v, 4).iter().enumerate() {
                    put(&mut bytes, at + 16 * j, col);
                }
            }
            None if u.source == "viewport" => put(&mut bytes, at, &[viewport[0] as f32, viewport[1] as f32, 0.0, 0.0]),
            None => {}
        }
    }
    bytes
}
