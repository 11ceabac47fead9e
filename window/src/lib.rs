//! `rtsl preview`: the live window. eframe (wgpu) shows the renderer's
//! offscreen target as a native texture; the scene is reloaded on a thread
//! of its own when a file it is made of changes (the last good frame stays,
//! with the problems listed under it); a side panel has the time and the
//! primitive-group float parameters, whose changes re-run only the host
//! program. A click on the picture inspects that pixel (the CPU reference's
//! variables, on another thread, beside the GPU's pixel).

use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, Receiver};
use std::sync::Arc;
use std::time::{Instant, SystemTime};

use eframe::egui;
use rtsl_compiler::ir::numerics::{Precision, Value};
use rtsl_compiler::ir::{Level, Type};
use rtsl_preview::cpu::Inspection;
use rtsl_preview::gpu::Renderer;
use rtsl_preview::scene::{self, Report, Scene, Source, TextureCache};

type Loaded = (Result<(Scene, Report), Report>, TextureCache);
type Inspected = Result<Option<Inspection>, String>;
type Compared = Result<rtsl_preview::image::Difference, String>;

/// Loads the input: a scene file, or a shader on the default scene.
fn load(input: &Path, shader: Option<&str>, cache: &mut TextureCache) -> Result<(Scene, Report), Report> {
    if input.extension().is_some_and(|e| e == "toml") {
        scene::load_cached(input, cache)
    } else {
        scene::default_for(input, shader)
    }
}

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
}

const FONT: &str = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";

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
        Box::new(move |cc| Ok(Box::new(Preview::new(cc, options).map_err(|e| e.into_boxed_str().into_string())?))),
    )
    .map_err(|e| match e {
        eframe::Error::WinitEventLoop(_) => {
            format!("no display to open a window on ({e}); `rtsl render` draws without one")
        }
        e => e.to_string(),
    })
}

/// A diagnostic report as lines (file:line: message), for the overlay.
fn problems(r: &Report) -> Vec<String> {
    let line = |at: usize| r.text.as_bytes().iter().take(at).filter(|&&b| b == b'\n').count() + 1;
    let mut out: Vec<String> = r
        .diagnostics
        .iter()
        .map(|d| format!("{}:{}: [{}] {}", r.path.display(), line(d.span.start), d.code, d.message))
        .collect();
    for a in &r.shaders {
        for d in &a.diagnostics {
            let (l, _) = a.sources.line_col(d.primary.span);
            let file = a.sources.get(d.primary.span.file).path.display().to_string();
            out.push(format!("{file}:{l}: [{}] {}", d.code.as_str(), d.message));
        }
    }
    out
}

/// Each object's cost on `profile`, from the numbers `rtsl cost` and the
/// language server show.
fn costs(scene: &Scene, profile: &str) -> Vec<(String, Result<rtsl_compiler::backend::cost::Cost, String>)> {
    let Some(prof) = rtsl_compiler::backend::cost::profile(profile) else {
        return vec![(profile.to_string(), Err(format!("no profile `{profile}`")))];
    };
    scene
        .objects
        .iter()
        .map(|o| {
            let cost = match &o.sources {
                Some(src) => {
                    let (c, e) = rtsl_compiler::backend::cost::measure(&o.program, &prof, &**src);
                    match e {
                        Some(e) => Err(e.to_string()),
                        None => Ok(c),
                    }
                }
                None => Err("no sources".to_string()),
            };
            (o.name.clone(), cost)
        })
        .collect()
}

/// Turns the camera about its target by `yaw` (about the up axis) and
/// `pitch` degrees, and moves it towards the target by `zoom` (scroll
/// units, positive closer), keeping it off the target and the up axis.
fn orbit(c: &mut rtsl_preview::scene::Camera, yaw: f64, pitch: f64, zoom: f64) {
    use rtsl_preview::math::{add, cross, dot, length, normalize, scale, sub};
    let offset = sub(c.eye, c.target);
    let up = normalize(c.up);
    let r = length(offset).max(1e-6);
    let rotate = |v: [f64; 3], axis: [f64; 3], deg: f64| {
        let (s, co) = deg.to_radians().sin_cos();
        add(add(scale(v, co), scale(cross(axis, v), s)), scale(axis, dot(axis, v) * (1.0 - co)))
    };
    let mut v = rotate(offset, up, -yaw);
    let side = normalize(cross(up, v));
    let pitched = rotate(v, side, -pitch);
    // Not over the pole: the view would lose its up direction.
    if dot(normalize(pitched), up).abs() < 0.99 {
        v = pitched;
    }
    let r2 = (r * (-zoom * 0.002).exp()).clamp(c.near * 1.5, c.far * 0.9);
    c.eye = add(c.target, scale(normalize(v), r2));
}

/// One stage's figures against its limits; red when over one.
fn stage_line(
    ui: &mut egui::Ui,
    stage: &str,
    c: &rtsl_compiler::backend::cost::StageCost,
    l: &rtsl_compiler::backend::cost::Limits,
) {
    let of = |n: u32, limit: Option<u32>| limit.map_or(n.to_string(), |m| format!("{n}/{m}"));
    let over = l.instructions.is_some_and(|m| c.instructions > m)
        || l.temporaries.is_some_and(|m| c.temporaries > m)
        || l.interpolants.is_some_and(|m| c.interpolants > m)
        || l.textures.is_some_and(|m| c.textures > m);
    let text = format!(
        "{stage}: {} instructions ({} tex), {} temporaries, {} interpolants, {} textures",
        of(c.instructions, l.instructions),
        c.tex,
        of(c.temporaries, l.temporaries),
        of(c.interpolants, l.interpolants),
        of(c.textures, l.textures)
    );
    let colour = if over { egui::Color32::from_rgb(255, 110, 90) } else { ui.visuals().text_color() };
    ui.label(egui::RichText::new(text).color(colour));
}

pub struct Preview {
    options: Options,
    /// `None` while a load running on its thread holds it.
    cache: Option<TextureCache>,
    loading: Option<Receiver<Loaded>>,
    /// A change seen while loading: load again when that load is done.
    stale: bool,
    inspecting: Option<Receiver<Inspected>>,
    /// The last inspection: the pixel, the GPU's colour there, what the
    /// reference computed.
    inspected: Option<([u32; 2], Option<[u8; 4]>, Inspected)>,
    status: String,
    /// The error view: |GPU − f64 reference| being computed, then shown.
    comparing: Option<Receiver<Compared>>,
    compared: Option<(Compared, Option<egui::TextureHandle>)>,
    /// The camera as the user moved it: kept across reloads.
    camera: Option<rtsl_preview::scene::Camera>,
    /// Per object: its name and what it costs on the profile (or why not).
    costs: Vec<(String, Result<rtsl_compiler::backend::cost::Cost, String>)>,
    scene: Option<Scene>,
    /// What the last load or frame found (empty when all is well).
    problems: Vec<String>,
    renderer: Renderer,
    texture: Option<(egui::TextureId, [u32; 2])>,
    time: f64,
    playing: bool,
    speed: f64,
    last_tick: Instant,
    watched: Vec<(PathBuf, Option<SystemTime>)>,
    last_poll: Instant,
    frame_ms: f64,
    frames: u32,
    shot_requested: bool,
}

fn modified(p: &Path) -> Option<SystemTime> {
    std::fs::metadata(p).and_then(|m| m.modified()).ok()
}

impl Preview {
    pub fn new(cc: &eframe::CreationContext<'_>, options: Options) -> Result<Preview, String> {
        let state = cc.wgpu_render_state.as_ref().ok_or("the window has no wgpu device")?;
        let font = std::fs::read(FONT).map_err(|e| format!("{FONT}: {e} (Debian: `apt install fonts-dejavu-core`)"))?;
        let mut fonts = egui::FontDefinitions::empty();
        fonts.font_data.insert("dejavu".into(), Arc::new(egui::FontData::from_owned(font)));
        for family in [egui::FontFamily::Proportional, egui::FontFamily::Monospace] {
            fonts.families.entry(family).or_default().push("dejavu".into());
        }
        cc.egui_ctx.set_fonts(fonts);
        let gpu = rtsl_preview::device::Device::from_parts(
            state.device.clone(),
            state.queue.clone(),
            state.adapter.get_info().name,
        );
        let mut p = Preview {
            options,
            cache: Some(TextureCache::default()),
            loading: None,
            stale: false,
            inspecting: None,
            inspected: None,
            status: String::new(),
            costs: Vec::new(),
            camera: None,
            comparing: None,
            compared: None,
            scene: None,
            problems: Vec::new(),
            renderer: Renderer::with_device(gpu),
            texture: None,
            time: 0.0,
            playing: true,
            speed: 1.0,
            last_tick: Instant::now(),
            watched: Vec::new(),
            last_poll: Instant::now(),
            frame_ms: 0.0,
            frames: 0,
            shot_requested: false,
        };
        p.reload();
        p.time = p.options.time.or(p.scene.as_ref().map(|s| s.time)).unwrap_or(0.0);
        p.playing = !p.options.paused;
        Ok(p)
    }

    /// Loads the scene now (the first frame waits for it).
    fn reload(&mut self) {
        let mut cache = self.cache.take().unwrap_or_default();
        let loaded = load(&self.options.input, self.options.shader.as_deref(), &mut cache);
        self.apply((loaded, cache));
    }

    /// Loads the scene again on a thread; the frame goes on meanwhile.
    fn reload_in_background(&mut self, ctx: &egui::Context) {
        if self.loading.is_some() {
            self.stale = true;
            return;
        }
        let mut cache = self.cache.take().unwrap_or_default();
        let (input, shader) = (self.options.input.clone(), self.options.shader.clone());
        let (tx, rx) = channel();
        let ctx = ctx.clone();
        std::thread::spawn(move || {
            let loaded = load(&input, shader.as_deref(), &mut cache);
            let _ = tx.send((loaded, cache));
            ctx.request_repaint();
        });
        self.loading = Some(rx);
    }

    /// Takes a finished load, if one is.
    fn poll_load(&mut self, ctx: &egui::Context) {
        let Some(rx) = &self.loading else { return };
        let Ok(loaded) = rx.try_recv() else { return };
        self.loading = None;
        self.apply(loaded);
        if self.options.verbose {
            eprintln!("reloaded: {} problem(s)", self.problems.len());
        }
        if std::mem::take(&mut self.stale) {
            self.reload_in_background(ctx);
        }
    }

    /// A load's result: a new scene, or its problems and the last good one.
    fn apply(&mut self, (loaded, cache): Loaded) {
        self.cache = Some(cache);
        match loaded {
            Ok((mut s, warnings)) => {
                self.problems = problems(&warnings);
                self.costs = costs(&s, &self.options.profile);
                if let Some(c) = &self.camera {
                    s.camera = c.clone();
                }
                self.scene = Some(s);
            }
            Err(report) => self.problems = problems(&report),
        }
        self.watch();
    }

    /// Inspects pixel `at` of the current frame: the GPU's pixel now, the
    /// reference's variables on a thread.
    fn inspect(&mut self, at: [u32; 2], size: [u32; 2], ctx: &egui::Context) {
        let Some(scene) = self.scene.clone() else { return };
        let gpu = self
            .renderer
            .render(&scene, self.time, size)
            .ok()
            .map(|img| img.pixels[(at[1] * size[0] + at[0]) as usize]);
        let (tx, rx) = channel();
        let (t, ctx) = (self.time, ctx.clone());
        std::thread::spawn(move || {
            let _ = tx.send(rtsl_preview::cpu::inspect(&scene, t, size, Precision::F32, at));
            ctx.request_repaint();
        });
        self.inspecting = Some(rx);
        self.inspected = Some((at, gpu, Ok(None)));
    }

    fn inspector(&mut self, ctx: &egui::Context) {
        if let Some(rx) = &self.inspecting {
            if let Ok(r) = rx.try_recv() {
                if let Some(i) = &mut self.inspected {
                    i.2 = r;
                }
                self.inspecting = None;
            }
        }
        let Some((at, gpu, result)) = &self.inspected else { return };
        let mut open = true;
        egui::Window::new(format!("pixel {}, {}", at[0], at[1])).open(&mut open).show(ctx, |ui| {
            if self.inspecting.is_some() {
                ui.label("the reference is computing…");
            }
            match result {
                Err(e) => {
                    ui.label(e);
                }
                Ok(None) if self.inspecting.is_none() => {
                    ui.label("no fragment here (the background)");
                }
                Ok(None) => {}
                Ok(Some(i)) => {
                    ui.label(format!("`{}`, depth {}", i.object, i.depth));
                    ui.label(format!("reference pixel {:?}, GPU pixel {:?}", i.pixel, gpu.unwrap_or_default()));
                    egui::ScrollArea::vertical().max_height(360.0).show(ui, |ui| {
                        egui::Grid::new("variables").striped(true).show(ui, |ui| {
                            for v in &i.variables {
                                ui.label(v.stage.as_str());
                                ui.label(&v.name);
                                ui.label(&v.at);
                                ui.label(format!("{:?}", v.value));
                                ui.end_row();
                            }
                        });
                    });
                }
            }
        });
        if !open {
            self.inspected = None;
        }
    }

    /// The files the scene is made of: the input, and each object's sources.
    fn watch(&mut self) {
        let mut files = vec![self.options.input.clone()];
        for o in self.scene.iter().flat_map(|s| &s.objects) {
            if let Some(src) = &o.sources {
                files.extend(src.files().map(|(_, f)| f.path.clone()));
            }
        }
        files.sort();
        files.dedup();
        self.watched = files
            .into_iter()
            .map(|f| {
                let m = modified(&f);
                (f, m)
            })
            .collect();
    }

    fn changed(&mut self) -> bool {
        if self.last_poll.elapsed().as_millis() < 200 {
            return false;
        }
        self.last_poll = Instant::now();
        self.watched.iter().any(|(f, m)| modified(f) != *m)
    }

    fn draw(&mut self, size: [u32; 2], frame: &eframe::Frame) {
        let Some(scene) = &self.scene else { return };
        let start = Instant::now();
        if let Err(e) = self.renderer.draw(scene, self.time, size) {
            self.problems = vec![e];
            return;
        }
        self.frame_ms = start.elapsed().as_secs_f64() * 1e3;
        let (Some(state), Some(target)) = (frame.wgpu_render_state(), self.renderer.target()) else { return };
        let view = target.color.create_view(&Default::default());
        let mut r = state.renderer.write();
        match self.texture {
            Some((id, s)) if s == size => {
                r.update_egui_texture_from_wgpu_texture(&state.device, &view, wgpu::FilterMode::Nearest, id)
            }
            _ => {
                if let Some((id, _)) = self.texture {
                    r.free_texture(&id);
                }
                let id = r.register_native_texture(&state.device, &view, wgpu::FilterMode::Nearest);
                self.texture = Some((id, size));
            }
        }
    }

    /// Starts the error view: this frame on the GPU now, the f64 reference
    /// on a thread.
    fn compare(&mut self, ctx: &egui::Context) {
        let (Some(scene), Some((_, size))) = (self.scene.clone(), self.texture) else { return };
        let gpu = self.renderer.render(&scene, self.time, size);
        let (tx, rx) = channel();
        let (t, ctx) = (self.time, ctx.clone());
        std::thread::spawn(move || {
            let result = gpu.and_then(|g| {
                let reference = rtsl_preview::cpu::render(&scene, t, size, Precision::F64)?;
                rtsl_preview::image::compare(&g, &reference).ok_or_else(|| "the pictures differ in size".to_string())
            });
            let _ = tx.send(result);
            ctx.request_repaint();
        });
        self.comparing = Some(rx);
    }

    fn error_view(&mut self, ctx: &egui::Context) {
        if let Some(rx) = &self.comparing {
            if let Ok(result) = rx.try_recv() {
                let texture = result.as_ref().ok().map(|d| {
                    let heat = d.heatmap();
                    let bytes: Vec<u8> = heat.pixels.iter().flatten().copied().collect();
                    let size = [heat.width as usize, heat.height as usize];
                    let image = egui::ColorImage::from_rgba_unmultiplied(size, &bytes);
                    ctx.load_texture("error view", image, egui::TextureOptions::NEAREST)
                });
                self.compared = Some((result, texture));
                self.comparing = None;
            }
        }
        if self.comparing.is_none() && self.compared.is_none() {
            return;
        }
        let mut open = true;
        egui::Window::new("|GPU − f64 reference|").open(&mut open).show(ctx, |ui| match &self.compared {
            None => {
                ui.label("the reference is rendering…");
            }
            Some((Err(e), _)) => {
                ui.label(e);
            }
            Some((Ok(d), texture)) => {
                let share = 100.0 * d.over2 as f64 / d.levels.len().max(1) as f64;
                ui.label(format!("max {} levels, 99.9th percentile {}, {share:.3} % over 2", d.max, d.p999));
                ui.label("black: equal; blue 1, red 2-3, yellow 4-7, white 8+ levels");
                if let Some(t) = texture {
                    ui.image(t);
                }
            }
        });
        if !open {
            self.compared = None;
            self.comparing = None;
        }
    }

    /// The current frame, as `rtsl render` would write it, beside the input.
    fn save_png(&mut self) -> String {
        let (Some(scene), Some((_, size))) = (&self.scene, self.texture) else { return "nothing to save".into() };
        let stem = self.options.input.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let path = PathBuf::from(format!("{stem}-{:.3}s.png", self.time));
        match self.renderer.render(scene, self.time, size).and_then(|img| img.png(true)) {
            Ok(bytes) => match rtsl_preview::image::write_file(&path, &bytes) {
                Ok(()) => format!("saved {}", path.display()),
                Err(e) => format!("cannot write {}: {e}", path.display()),
            },
            Err(e) => e,
        }
    }

    fn panel(&mut self, ui: &mut egui::Ui) {
        ui.heading(self.options.input.display().to_string());
        ui.horizontal(|ui| {
            if ui.button(if self.playing { "pause" } else { "play" }).clicked() {
                self.playing = !self.playing;
            }
            ui.add(egui::DragValue::new(&mut self.time).speed(0.01).prefix("t = ").suffix(" s"));
            ui.add(egui::DragValue::new(&mut self.speed).speed(0.01).range(0.0..=16.0).prefix("×"));
        });
        ui.label(format!("frame submitted in {:.1} ms on {}", self.frame_ms, self.renderer.gpu.adapter));
        ui.horizontal(|ui| {
            if ui.button("save PNG").clicked() {
                self.status = self.save_png();
            }
            if ui.button("error view").clicked() {
                self.compare(ui.ctx());
            }
        });
        if !self.status.is_empty() {
            ui.label(&self.status);
        }
        ui.label("click the picture to inspect a pixel");
        ui.separator();
        let profile = rtsl_compiler::backend::cost::profile(&self.options.profile);
        egui::CollapsingHeader::new(format!("cost ({})", self.options.profile)).default_open(true).show(ui, |ui| {
            for (name, cost) in &self.costs {
                ui.label(egui::RichText::new(name).strong());
                match (cost, &profile) {
                    (Ok(c), Some(p)) => {
                        stage_line(ui, "vertex", &c.vertex, &p.vertex);
                        stage_line(ui, "fragment", &c.fragment, &p.fragment);
                        ui.label(format!("host: {} operations per draw", c.host_operations));
                    }
                    (Err(e), _) => {
                        ui.label(e);
                    }
                    (Ok(_), None) => {}
                }
            }
        });
        ui.separator();
        let Some(scene) = &mut self.scene else { return };
        for o in &mut scene.objects {
            ui.label(egui::RichText::new(&o.name).strong());
            let params: Vec<(usize, String, Type, Level)> =
                o.program.params.iter().enumerate().map(|(i, (n, t, l))| (i, n.clone(), *t, *l)).collect();
            for (i, name, ty, level) in params {
                let Some(Source::Value(Value::Float(v))) = o.params[i] else { continue };
                if level == Level::Vertex || !matches!(ty, Type::Float(_) | Type::Clampf(_)) {
                    continue;
                }
                let mut comps = v.as_slice().to_vec();
                let mut changed = false;
                ui.horizontal(|ui| {
                    ui.label(&name);
                    for c in &mut comps {
                        changed |= ui.add(egui::DragValue::new(c).speed(0.01)).changed();
                    }
                });
                if changed {
                    if let Some(value) = Value::vector(&comps) {
                        if let Err(e) = o.set_param(&name, value) {
                            self.problems = vec![e];
                        }
                    }
                }
            }
        }
    }
}

impl eframe::App for Preview {
    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        self.poll_load(&ctx);
        if self.changed() {
            self.reload_in_background(&ctx);
        }
        let now = Instant::now();
        if self.playing {
            self.time += now.duration_since(self.last_tick).as_secs_f64() * self.speed;
        }
        self.last_tick = now;
        egui::Panel::left("controls").default_size(280.0).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| self.panel(ui));
        });
        egui::CentralPanel::default().show(ui, |ui| {
            let avail = ui.available_size();
            let size = self.options.size.unwrap_or_else(|| {
                let side = avail.x.min(avail.y).max(16.0) as u32;
                [side, side]
            });
            self.draw(size, frame);
            if let Some((id, s)) = self.texture {
                let image =
                    egui::Image::new((id, egui::vec2(s[0] as f32, s[1] as f32))).sense(egui::Sense::click_and_drag());
                let response = ui.add(image);
                // Drag: orbit about the target; scroll: move towards it.
                let drag = response.drag_delta();
                let scroll = if response.hovered() { ui.input(|i| i.smooth_scroll_delta.y) } else { 0.0 };
                if let Some(scene) = self.scene.as_mut().filter(|_| drag != egui::Vec2::ZERO || scroll != 0.0) {
                    orbit(&mut scene.camera, drag.x as f64 * 0.4, drag.y as f64 * 0.4, scroll as f64);
                    self.camera = Some(scene.camera.clone());
                }
                if let Some(pos) = response.interact_pointer_pos().filter(|_| response.clicked()) {
                    let rel = (pos - response.rect.min) / response.rect.size();
                    let at = [(rel.x * s[0] as f32) as u32, (rel.y * s[1] as f32) as u32];
                    self.inspect([at[0].min(s[0] - 1), at[1].min(s[1] - 1)], s, &ctx);
                }
            }
            if !self.problems.is_empty() {
                let text = self.problems.join("\n");
                ui.label(egui::RichText::new(text).color(egui::Color32::from_rgb(255, 110, 90)).monospace());
            }
        });
        self.inspector(&ctx);
        if self.frames == 1 && self.options.error_view {
            self.compare(&ctx);
        }
        self.error_view(&ctx);
        self.frames += 1;
        if self.frames == 1 && self.options.verbose {
            eprintln!("first frame shown");
        }
        if let Some((path, after)) = self.options.screenshot.clone() {
            if self.frames >= after && !self.shot_requested {
                self.shot_requested = true;
                let c = ctx.clone();
                ctx.send_viewport_cmd(egui::ViewportCommand::Screenshot(egui::ScreenshotCallback::new(move |img| {
                    let pixels = img.pixels().iter().map(|p| p.to_array()).collect();
                    let image = rtsl_preview::image::Image {
                        width: img.resolution()[0] as u32,
                        height: img.resolution()[1] as u32,
                        pixels,
                    };
                    if let Ok(bytes) = image.png(true) {
                        let _ = rtsl_preview::image::write_file(&path, &bytes);
                    }
                    c.send_viewport_cmd(egui::ViewportCommand::Close);
                    c.request_repaint();
                })));
            }
        }
        ctx.request_repaint();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rtsl_preview::math::{length, sub};

    fn camera() -> rtsl_preview::scene::Camera {
        rtsl_preview::scene::Camera { eye: [0.0, 0.0, 3.0], ..Default::default() }
    }

    #[test]
    fn orbiting_keeps_the_distance_and_zooming_changes_it() {
        let mut c = camera();
        orbit(&mut c, 90.0, 0.0, 0.0);
        assert!((length(sub(c.eye, c.target)) - 3.0).abs() < 1e-9);
        assert!((c.eye[0].abs() - 3.0).abs() < 1e-9 && c.eye[2].abs() < 1e-9, "{:?}", c.eye);
        orbit(&mut c, 0.0, 0.0, 200.0);
        assert!(length(sub(c.eye, c.target)) < 3.0);
        // Never through the pole, never into the near plane.
        let mut c = camera();
        orbit(&mut c, 0.0, 120.0, 0.0);
        assert!(rtsl_preview::math::look_at(c.eye, c.target, c.up).is_some(), "{:?}", c.eye);
        orbit(&mut c, 0.0, 0.0, 1e6);
        assert!(length(sub(c.eye, c.target)) >= c.near * 1.5 - 1e-9);
    }
}
