//! `rtsl preview`: the live window. eframe (wgpu) shows the renderer's
//! offscreen target as a native texture. The scene is reloaded on a thread
//! of its own when a file it is made of changes on disk or in an editor (the
//! language server sends unsaved buffers over the window's socket); the
//! last good frame stays, with the problems listed under it. A side panel
//! has the time, the costs and every parameter; a click inspects a pixel.

mod app;
mod camera;
mod inspector;
mod panel;
pub mod remote;
mod save;
#[cfg(test)]
mod tests;

use std::path::PathBuf;
use std::sync::Arc;

pub use app::Preview;
use eframe::egui;

/// What to show and how.
#[derive(Clone, Debug)]
pub struct Options {
    pub input: PathBuf,
    pub shader: Option<String>,
    pub size: Option<[u32; 2]>,
    /// Save a screenshot of the window to this PNG after `after` frames,
    /// then close (for tests).
    pub screenshot: Option<(PathBuf, u32)>,
    /// Start at this time (default: the scene's).
    pub time: Option<f64>,
    pub paused: bool,
    /// Say on standard error when the first frame is shown and when the
    /// scene is reloaded.
    pub verbose: bool,
    /// The hardware profile the cost panel measures against (`nv30`...).
    pub profile: String,
    /// Open the error view with the first frame.
    pub error_view: bool,
    /// Listen for editors and tools on a socket in the runtime directory.
    pub listen: bool,
}

const FONT: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

/// Sets the window's font (the trimmed eframe has none of its own).
pub fn fonts(ctx: &egui::Context) -> Result<(), String> {
    let font = std::fs::read(FONT).map_err(|e| format!("{FONT}: {e} (Debian: `apt install fonts-dejavu-core`)"))?;
    let mut fonts = egui::FontDefinitions::empty();
    fonts.font_data.insert("dejavu".into(), Arc::new(egui::FontData::from_owned(font)));
    for family in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
        fonts.families.entry(family).or_default().push("dejavu".into());
    }
    ctx.set_fonts(fonts);
    Ok(())
}

/// Opens the window and runs until it is closed.
pub fn run(options: Options) -> Result<(), String> {
    let mut native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default().with_inner_size([900.0, 620.0]).with_title("rtsl preview"),
        ..Default::default()
    };
    let mut setup = eframe::egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    setup.instance_descriptor.backends = wgpu::Backends::VULKAN;
    setup.device_descriptor = Arc::new(|adapter| wgpu::DeviceDescriptor {
        required_features: rtsl_preview::device::wanted_features(adapter),
        ..Default::default()
    });
    native.wgpu_options.wgpu_setup = eframe::egui_wgpu::WgpuSetup::CreateNew(setup);
    eframe::run_native(
        "rtsl preview",
        native,
        Box::new(move |cc| {
            let state = cc.wgpu_render_state.as_ref().ok_or("the window has no wgpu device")?;
            fonts(&cc.egui_ctx)?;
            let gpu = rtsl_preview::device::Device::from_parts(
                state.device.clone(),
                state.queue.clone(),
                state.adapter.get_info().name,
            );
            let renderer = rtsl_preview::gpu::Renderer::with_device(gpu);
            Ok(Box::new(Preview::new(&cc.egui_ctx, options, renderer)?))
        }),
    )
    .map_err(|e| match e {
        eframe::Error::WinitEventLoop(_) => {
            format!("no display to open a window on ({e}); `rtsl render` draws without one")
        }
        e => e.to_string(),
    })
}
