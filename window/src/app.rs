//! The window's state and frame: loading on a thread (with the pipelines
//! the new scene needs built there too), the tools' messages, drawing the
//! frame and showing it.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, Receiver};
use std::time::{Instant, SystemTime};

use eframe::egui;
use rtsl_compiler::ir::numerics::Value;
use rtsl_preview::cpu::Inspection;
use rtsl_preview::gpu::Renderer;
use rtsl_preview::scene::{self, Buffers, Report, Scene, TextureCache};
use serde_json::json;

use crate::remote::{Client, Message, Remote};
use crate::save::Edit;
use crate::{camera, Options};

pub(crate) type Inspected = Result<Option<Inspection>, String>;
type Compared = Result<rtsl_preview::image::Difference, String>;

/// What a load thread gives back: the scene (or why not), whether its
/// pipelines could be built, the caches it took, and the buffer versions
/// it read.
struct Loaded {
    scene: Result<(Scene, Report), Report>,
    prepared: Result<(), String>,
    cache: TextureCache,
    preparer: Renderer,
    versions: Vec<(PathBuf, i64)>,
}

/// Each object's cost on `profile`, from the numbers `rtsl cost` and the
/// language server show.
pub(crate) type Costs = Vec<(String, Result<rtsl_compiler::backend::cost::Cost, String>)>;

fn costs(scene: &Scene, profile: &str) -> Costs {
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

fn modified(p: &Path) -> Option<SystemTime> {
    std::fs::metadata(p).and_then(|m| m.modified()).ok()
}

/// The picture on screen: the renderer's target itself, or (without a
/// wgpu painter: tests) a copy read back into an egui texture.
enum Picture {
    Native(egui::TextureId),
    Copy(egui::TextureHandle),
}

/// What the next `rtsl/shown` tells: the buffers a new scene was loaded
/// from and its problems, the last parameter set.
#[derive(Default)]
struct Shown {
    buffers: Option<Vec<(PathBuf, i64)>>,
    problems: Option<Vec<String>>,
    parameter: Option<u64>,
}

pub struct Preview {
    pub(crate) options: Options,
    /// `None` while a load running on its thread holds them.
    cache: Option<TextureCache>,
    preparer: Option<Renderer>,
    /// Unsaved text of files, from editors.
    pub(crate) buffers: Buffers,
    loading: Option<Receiver<Loaded>>,
    /// A change seen while loading: load again when that load is done.
    stale: bool,
    pub(crate) inspecting: Option<Receiver<Inspected>>,
    /// The last inspection: the pixel, the GPU's colour there, what the
    /// reference computed.
    pub(crate) inspected: Option<([u32; 2], Option<[u8; 4]>, Inspected)>,
    pub(crate) status: String,
    /// The error view: |GPU − f64 reference| being computed, then shown.
    pub(crate) comparing: Option<Receiver<Compared>>,
    pub(crate) compared: Option<(Compared, Option<egui::TextureHandle>)>,
    /// The camera as the user moved it: kept across reloads.
    camera: Option<rtsl_preview::scene::Camera>,
    pub(crate) costs: Costs,
    /// The numerical hazards under the scene's ranges (`Scene::hazards`).
    pub(crate) hazards: Vec<String>,
    pub(crate) scene: Option<Scene>,
    /// Values set in the window since the scene was loaded (to save).
    pub(crate) edits: Vec<Edit>,
    /// What the last load or frame found (empty when all is well).
    pub(crate) problems: Vec<String>,
    pub(crate) renderer: Renderer,
    picture: Option<(Picture, [u32; 2])>,
    pub(crate) time: f64,
    pub(crate) playing: bool,
    pub(crate) speed: f64,
    last_tick: Instant,
    watched: Vec<(PathBuf, Option<SystemTime>)>,
    last_poll: Instant,
    pub(crate) frame_ms: f64,
    frames: u32,
    shot_requested: bool,
    remote: Option<Remote>,
    /// Told once the frame that shows it has been painted.
    pending: Shown,
    drawn: Option<Shown>,
    /// The longest UI frame since the last `rtsl/shown` (milliseconds).
    longest_ms: f64,
    /// Bumped by every change to what the frame shows but the time and the
    /// size (scene, values, camera): the frame is drawn only when one of
    /// the three moved.
    pub(crate) revision: u64,
    drawn_key: Option<(u64, [u32; 2], u64)>,
}

impl Preview {
    /// The window's state on `renderer` (the window's device, or a headless
    /// one in tests), with the scene loaded.
    pub fn new(ctx: &egui::Context, options: Options, renderer: Renderer) -> Result<Preview, String> {
        let remote = if options.listen {
            let wake = ctx.clone();
            let r = Remote::listen(move || wake.request_repaint())?;
            if options.verbose {
                eprintln!("listening on {}", r.path.display());
            }
            Some(r)
        } else {
            None
        };
        let mut p = Preview {
            options,
            cache: Some(TextureCache::default()),
            preparer: Some(renderer.sharing()),
            buffers: Buffers::default(),
            loading: None,
            stale: false,
            inspecting: None,
            inspected: None,
            status: String::new(),
            costs: Vec::new(),
            hazards: Vec::new(),
            camera: None,
            comparing: None,
            compared: None,
            scene: None,
            edits: Vec::new(),
            problems: Vec::new(),
            renderer,
            picture: None,
            time: 0.0,
            playing: true,
            speed: 1.0,
            last_tick: Instant::now(),
            watched: Vec::new(),
            last_poll: Instant::now(),
            frame_ms: 0.0,
            frames: 0,
            shot_requested: false,
            remote,
            pending: Shown::default(),
            drawn: None,
            longest_ms: 0.0,
            revision: 0,
            drawn_key: None,
        };
        let mut cache = p.cache.take().unwrap_or_default();
        let loaded = scene::load_input(&p.options.input, p.options.shader.as_deref(), &mut cache, &p.buffers);
        p.cache = Some(cache);
        p.apply(loaded, Ok(()), Vec::new());
        p.time = p.options.time.or(p.scene.as_ref().map(|s| s.time)).unwrap_or(0.0);
        p.playing = !p.options.paused;
        Ok(p)
    }

    /// The size of the picture shown now.
    pub(crate) fn shown_size(&self) -> Option<[u32; 2]> {
        self.picture.as_ref().map(|(_, s)| *s)
    }

    /// Loads the scene again on a thread, and builds its pipelines there;
    /// the frame goes on meanwhile.
    fn reload_in_background(&mut self, ctx: &egui::Context) {
        let (Some(mut cache), Some(mut preparer)) = (self.cache.take(), self.preparer.take()) else {
            self.stale = true;
            return;
        };
        let (input, shader, buffers) = (self.options.input.clone(), self.options.shader.clone(), self.buffers.clone());
        let (t, size) = (self.time, self.shown_size().unwrap_or([256, 256]));
        let (tx, rx) = channel();
        let ctx = ctx.clone();
        std::thread::spawn(move || {
            let scene = scene::load_input(&input, shader.as_deref(), &mut cache, &buffers);
            let prepared = match &scene {
                Ok((s, _)) => preparer.prepare(s, t, size),
                Err(_) => Ok(()),
            };
            let versions = buffers.versions().map(|(p, v)| (p.to_path_buf(), v)).collect();
            let _ = tx.send(Loaded { scene, prepared, cache, preparer, versions });
            ctx.request_repaint();
        });
        self.loading = Some(rx);
    }

    /// Takes a finished load, if one is.
    fn poll_load(&mut self, ctx: &egui::Context) {
        let Some(rx) = &self.loading else { return };
        let Ok(l) = rx.try_recv() else { return };
        self.loading = None;
        self.cache = Some(l.cache);
        self.preparer = Some(l.preparer);
        self.apply(l.scene, l.prepared, l.versions);
        if self.options.verbose {
            eprintln!("reloaded: {} problem(s)", self.problems.len());
        }
        if std::mem::take(&mut self.stale) {
            self.reload_in_background(ctx);
        }
    }

    /// A load's result: a new scene, or its problems and the last good one.
    fn apply(
        &mut self,
        loaded: Result<(Scene, Report), Report>,
        prepared: Result<(), String>,
        versions: Vec<(PathBuf, i64)>,
    ) {
        self.revision += 1;
        match (loaded, prepared) {
            (Ok((mut s, warnings)), Ok(())) => {
                self.problems = warnings.lines();
                self.costs = costs(&s, &self.options.profile);
                self.hazards = s.hazards();
                if let Some(c) = &self.camera {
                    s.camera = c.clone();
                }
                self.scene = Some(s);
                self.edits.clear();
            }
            // The last good scene draws on.
            (Ok(_), Err(e)) => self.problems = vec![e],
            (Err(report), _) => self.problems = report.lines(),
        }
        self.pending.buffers = Some(versions);
        self.pending.problems = Some(self.problems.clone());
        self.watch();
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

    /// Whether `path` is one of the files the scene is made of.
    fn reads(&self, path: &Path) -> bool {
        let canonical = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
        let path = canonical(path);
        self.watched.iter().any(|(f, _)| canonical(f) == path)
    }

    /// Sets a primitive-group value of `object` (by index), remembered for
    /// saving.
    pub(crate) fn set_param(&mut self, object: usize, name: &str, value: Value) {
        let Some(o) = self.scene.as_mut().and_then(|s| s.objects.get_mut(object)) else { return };
        self.revision += 1;
        let numbers = crate::save::numbers(&value);
        match o.set_param(name, value) {
            Ok(()) => {
                if let Some(value) = numbers {
                    self.record(Edit::Param { object, name: name.to_string(), value });
                }
            }
            Err(e) => self.problems = vec![e],
        }
    }

    /// Remembers a value set in the window (the latest for each place).
    pub(crate) fn record(&mut self, edit: Edit) {
        self.revision += 1;
        self.edits.retain(|old| !old.same_place(&edit));
        self.edits.push(edit);
    }

    /// Handles what the tools sent since the last frame.
    fn messages(&mut self, ctx: &egui::Context) {
        let Some(remote) = &self.remote else { return };
        let mut reload = false;
        for m in remote.take() {
            match m.message {
                Ok(Message::Buffer { path, version, text }) => {
                    if self.buffers.set(&path, version, text.as_deref()) && self.reads(&path) {
                        reload = true;
                    }
                }
                Ok(Message::Follow { path }) => {
                    let shader = path.extension().is_some_and(|e| e == "rtsl");
                    if shader && !scene::is_scene(&self.options.input) && path != self.options.input {
                        self.options.input = path;
                        self.options.shader = None;
                        self.camera = None;
                        reload = true;
                    }
                }
                Ok(Message::SetParameter { object, name, value, seq }) => {
                    let Some(v) = Value::vector(&value) else { continue };
                    let targets =
                        self.scene.as_ref().map(|s| s.objects_with_param(object.as_deref(), &name)).unwrap_or_default();
                    if targets.is_empty() {
                        self.problems = vec![format!("no object has a parameter `{name}`")];
                    }
                    for i in targets {
                        self.set_param(i, &name, v);
                    }
                    self.pending.parameter = seq.or(self.pending.parameter);
                }
                Ok(Message::Screenshot { path }) => self.screenshot(ctx, path, Some((m.from, m.id)), false),
                Ok(Message::Close) => ctx.send_viewport_cmd(egui::ViewportCommand::Close),
                Err(e) => match &m.id {
                    Some(id) => m.from.reply(id, Err(e)),
                    None if self.options.verbose => eprintln!("socket: {e}"),
                    None => {}
                },
            }
        }
        if reload {
            self.reload_in_background(ctx);
        }
    }

    /// Tells the tools what the frame painted since the last one shows.
    fn announce(&mut self) {
        let (Some(remote), Some(shown)) = (&self.remote, self.drawn.take()) else { return };
        let mut params = json!({
            "input": self.options.input,
            "frameMs": self.frame_ms,
            "longestFrameMs": self.longest_ms,
        });
        if let Some(b) = shown.buffers {
            let map: serde_json::Map<String, serde_json::Value> =
                b.into_iter().map(|(p, v)| (p.display().to_string(), json!(v))).collect();
            params["buffers"] = map.into();
        }
        if let Some(p) = shown.problems {
            params["problems"] = json!(p);
        }
        if let Some(seq) = shown.parameter {
            params["parameter"] = json!(seq);
        }
        remote.broadcast("rtsl/shown", params);
        self.longest_ms = 0.0;
    }

    /// Asks for a screenshot of the window into `path`; answers `to` when
    /// written, or closes the window after (`--screenshot`).
    fn screenshot(
        &mut self,
        ctx: &egui::Context,
        path: PathBuf,
        to: Option<(Client, Option<serde_json::Value>)>,
        close: bool,
    ) {
        let c = ctx.clone();
        ctx.send_viewport_cmd(egui::ViewportCommand::Screenshot(egui::ScreenshotCallback::new(move |img| {
            let pixels = img.pixels().iter().map(|p| p.to_array()).collect();
            let image = rtsl_preview::image::Image {
                width: img.resolution()[0] as u32,
                height: img.resolution()[1] as u32,
                pixels,
            };
            let written = image.png(true).and_then(|bytes| {
                rtsl_preview::image::write_file(&path, &bytes).map_err(|e| format!("{}: {e}", path.display()))
            });
            if let Some((client, Some(id))) = to {
                client.reply(&id, written.map(|()| json!({ "path": path })));
            }
            if close {
                c.send_viewport_cmd(egui::ViewportCommand::Close);
            }
            c.request_repaint();
        })));
    }

    /// Draws the frame into the renderer's target and shows it in egui.
    fn draw(&mut self, size: [u32; 2], ctx: &egui::Context, painter: Option<&eframe::egui_wgpu::RenderState>) {
        let Some(scene) = &self.scene else { return };
        let key = (self.time.to_bits(), size, self.revision);
        if self.drawn_key == Some(key) && self.picture.is_some() {
            return;
        }
        self.drawn_key = Some(key);
        let start = Instant::now();
        // Without a painter to lend the target to, it is read back.
        let drawn = match painter {
            Some(_) => self.renderer.draw(scene, self.time, size).map(|()| None),
            None => self.renderer.render(scene, self.time, size).map(Some),
        };
        let copy = match drawn {
            Ok(c) => c,
            Err(e) => {
                self.problems = vec![e];
                return;
            }
        };
        self.frame_ms = start.elapsed().as_secs_f64() * 1e3;
        let Some(target) = self.renderer.target() else { return };
        let (Some(state), None) = (painter, &copy) else {
            let Some(img) = copy else { return };
            let bytes: Vec<u8> = img.pixels.iter().flatten().copied().collect();
            let image = egui::ColorImage::from_rgba_unmultiplied([size[0] as usize, size[1] as usize], &bytes);
            match &mut self.picture {
                Some((Picture::Copy(h), s)) => {
                    h.set(image, egui::TextureOptions::NEAREST);
                    *s = size;
                }
                _ => {
                    let h = ctx.load_texture("frame", image, egui::TextureOptions::NEAREST);
                    self.picture = Some((Picture::Copy(h), size));
                }
            }
            return;
        };
        let view = target.color.create_view(&Default::default());
        let mut r = state.renderer.write();
        match &self.picture {
            Some((Picture::Native(id), s)) if *s == size => {
                r.update_egui_texture_from_wgpu_texture(&state.device, &view, wgpu::FilterMode::Nearest, *id)
            }
            _ => {
                if let Some((Picture::Native(id), _)) = &self.picture {
                    r.free_texture(id);
                }
                let id = r.register_native_texture(&state.device, &view, wgpu::FilterMode::Nearest);
                self.picture = Some((Picture::Native(id), size));
            }
        }
    }

    /// The current frame, as `rtsl render` would write it, beside the input.
    pub(crate) fn save_png(&mut self) -> String {
        let (Some(scene), Some(size)) = (&self.scene, self.shown_size()) else { return "nothing to save".into() };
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

    /// The picture, with orbit (drag), pan (right or shift drag), zoom
    /// (scroll) and inspect (click).
    fn picture(&mut self, ui: &mut egui::Ui, painter: Option<&eframe::egui_wgpu::RenderState>) {
        let avail = ui.available_size();
        let size = self.options.size.unwrap_or_else(|| {
            let side = avail.x.min(avail.y).max(16.0) as u32;
            [side, side]
        });
        let ctx = ui.ctx().clone();
        self.draw(size, &ctx, painter);
        if let Some((picture, s)) = &self.picture {
            let s = *s;
            let id = match picture {
                Picture::Native(id) => *id,
                Picture::Copy(h) => h.id(),
            };
            let image =
                egui::Image::new((id, egui::vec2(s[0] as f32, s[1] as f32))).sense(egui::Sense::click_and_drag());
            let response = ui.add(image);
            let drag = response.drag_delta();
            let panning = response.dragged_by(egui::PointerButton::Secondary) || ui.input(|i| i.modifiers.shift);
            let scroll = if response.hovered() { ui.input(|i| i.smooth_scroll_delta.y) } else { 0.0 };
            if let Some(scene) = self.scene.as_mut().filter(|_| drag != egui::Vec2::ZERO || scroll != 0.0) {
                if panning {
                    camera::pan(&mut scene.camera, drag.x as f64, drag.y as f64);
                } else {
                    camera::orbit(&mut scene.camera, drag.x as f64 * 0.4, drag.y as f64 * 0.4, scroll as f64);
                }
                self.camera = Some(scene.camera.clone());
                self.revision += 1;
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
    }

    /// One frame of the window: `painter` is eframe's wgpu state (none in
    /// tests, where the frame is read back instead).
    pub fn frame(&mut self, ui: &mut egui::Ui, painter: Option<&eframe::egui_wgpu::RenderState>) {
        let started = Instant::now();
        let ctx = ui.ctx().clone();
        self.announce();
        self.messages(&ctx);
        self.poll_load(&ctx);
        if self.changed() {
            self.reload_in_background(&ctx);
        }
        let now = Instant::now();
        if self.playing {
            self.time += now.duration_since(self.last_tick).as_secs_f64() * self.speed;
        }
        self.last_tick = now;
        // Neither panel is filled: the clear colour is their fill (a
        // software rasteriser pays for every filled pixel of the window).
        let side = egui::Frame::side_top_panel(ui.style()).fill(egui::Color32::TRANSPARENT);
        egui::Panel::left("controls").default_size(300.0).frame(side).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| self.panel(ui));
        });
        let central = egui::Frame::central_panel(ui.style()).fill(egui::Color32::TRANSPARENT);
        egui::CentralPanel::default().frame(central).show(ui, |ui| self.picture(ui, painter));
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
                self.screenshot(&ctx, path, None, true);
            }
        }
        // Painted after this returns: told at the start of the next frame.
        let pending = std::mem::take(&mut self.pending);
        if pending.buffers.is_some() || pending.problems.is_some() || pending.parameter.is_some() {
            self.drawn = Some(pending);
        }
        self.longest_ms = self.longest_ms.max(started.elapsed().as_secs_f64() * 1e3);
        // Paused, a frame is made when something happens (input, a message,
        // a finished load wake it), and to watch the files.
        if self.playing || self.drawn.is_some() || self.options.screenshot.is_some() {
            ctx.request_repaint();
        } else {
            ctx.request_repaint_after(std::time::Duration::from_millis(200));
        }
    }
}

impl eframe::App for Preview {
    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        visuals.panel_fill.to_normalized_gamma_f32()
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let painter = frame.wgpu_render_state().cloned();
        self.frame(ui, painter.as_ref());
    }
}
