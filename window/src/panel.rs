//! The side panel: time, frame figures, the cost of each object against
//! the profile's limits, and every parameter of every object with its type
//! and frequency, with a control where the value can change without
//! recompiling (sliders, colour pickers, vector editors, texture pickers),
//! the lights' positions and parameters, and saving values to the scene.

use eframe::egui;
use rtsl_compiler::backend::cost::{Limits, StageCost};
use rtsl_compiler::ir::numerics::Value;
use rtsl_compiler::ir::Type;
use rtsl_preview::scene::Source;

use crate::app::Preview;
use crate::save::Edit;

/// One stage's figures against its limits; red when over one.
fn stage_line(ui: &mut egui::Ui, stage: &str, c: &StageCost, l: &Limits) {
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

/// What to show for a parameter: a control's change, if any.
enum Change {
    Value(Value),
    Texture(usize),
    /// A PNG file to load as a new texture of the scene, bound here.
    Png(std::path::PathBuf),
}

/// A control named `name` for accessibility (and the UI tests).
fn named(r: egui::Response, kind: egui::Role, name: &str) -> egui::Response {
    r.widget_info(|| egui::WidgetInfo::labeled(kind, true, name));
    r
}

/// A vector's components as drag values; the new components if one moved.
fn vector(ui: &mut egui::Ui, name: &str, comps: &[f64]) -> Option<Vec<f64>> {
    let mut c = comps.to_vec();
    let mut changed = false;
    for (i, x) in c.iter_mut().enumerate() {
        let r = ui.add(egui::DragValue::new(x).speed(0.01));
        changed |= named(r, egui::Role::SpinButton, &format!("{name}[{i}]")).changed();
    }
    changed.then_some(c)
}

/// The control of one parameter's value.
fn control(
    ui: &mut egui::Ui,
    object: usize,
    name: &str,
    ty: Type,
    source: &Source,
    range: Option<[f64; 2]>,
    textures: &[String],
) -> Option<Change> {
    match (source, ty) {
        (Source::Value(Value::Float(v)), Type::Float(1) | Type::Clampf(1)) => {
            let mut x = v.as_slice()[0];
            let [lo, hi] = range.unwrap_or_else(|| rtsl_preview::scene::slider_range(ty, x));
            let r = ui.add(egui::Slider::new(&mut x, lo..=hi).clamping(egui::SliderClamping::Never));
            named(r, egui::Role::Slider, name).changed().then(|| Change::Value(Value::scalar(x)))
        }
        (Source::Value(Value::Float(v)), Type::Clampf(n @ (3 | 4))) => {
            let c = v.as_slice();
            let mut rgba = [c[0] as f32, c[1] as f32, c[2] as f32, c.get(3).copied().unwrap_or(1.0) as f32];
            let r = if n == 3 {
                let mut rgb = [rgba[0], rgba[1], rgba[2]];
                let r = ui.color_edit_button_rgb(&mut rgb);
                rgba[..3].copy_from_slice(&rgb);
                r
            } else {
                ui.color_edit_button_rgba_unmultiplied(&mut rgba)
            };
            let out: Vec<f64> = rgba[..n as usize].iter().map(|&x| x as f64).collect();
            named(r, egui::Role::ColorWell, name).changed().then(|| Value::vector(&out)).flatten().map(Change::Value)
        }
        (Source::Value(Value::Float(v)), _) => {
            vector(ui, name, v.as_slice()).and_then(|c| Value::vector(&c)).map(Change::Value)
        }
        (Source::Value(Value::Matrix(_)), _) => {
            ui.label("matrix (from the scene)");
            None
        }
        (Source::Value(_), _) => {
            ui.label("a boolean (from the scene)");
            None
        }
        (Source::Texture(i), _) => {
            let mut chosen = *i;
            let current = textures.get(*i).map_or("?", String::as_str);
            let mut png = None;
            egui::ComboBox::from_id_salt(("texture", object, name)).selected_text(current).show_ui(ui, |ui| {
                for (j, t) in textures.iter().enumerate() {
                    ui.selectable_value(&mut chosen, j, t);
                }
                ui.separator();
                // The path typed so far, kept by egui between frames.
                let id = egui::Id::unique(("png", object, name));
                let mut path: String = ui.data_mut(|d| d.get_temp(id)).unwrap_or_default();
                ui.horizontal(|ui| {
                    ui.add(egui::TextEdit::singleline(&mut path).hint_text("a PNG file").desired_width(160.0));
                    if ui.button("load").clicked() && !path.is_empty() {
                        png = Some(std::path::PathBuf::from(&path));
                    }
                });
                ui.data_mut(|d| d.insert_temp(id, path));
            });
            png.map(Change::Png).or((chosen != *i).then_some(Change::Texture(chosen)))
        }
        (Source::Time, _) => {
            ui.label("the time");
            None
        }
        (Source::Stream(s), _) => {
            ui.label(format!("per vertex: {s:?}"));
            None
        }
        (Source::VoxelsPerSlice, _) => {
            ui.label("the slices' spacing in voxels");
            None
        }
    }
}

impl Preview {
    pub(crate) fn panel(&mut self, ui: &mut egui::Ui) {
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
            let scene_file = rtsl_preview::scene::is_scene(&self.options.input);
            if scene_file && ui.add_enabled(!self.edits.is_empty(), egui::Button::new("save values")).clicked() {
                self.status = match crate::save::save(&self.options.input, &self.edits) {
                    Ok(()) => format!("{} value(s) saved to {}", self.edits.len(), self.options.input.display()),
                    Err(e) => e,
                };
            }
        });
        if !self.status.is_empty() {
            ui.label(&self.status);
        }
        ui.label("drag: orbit · right or shift drag: pan · scroll: zoom · click: inspect a pixel");
        ui.separator();
        self.costs_section(ui);
        self.hazards_section(ui);
        ui.separator();
        self.parameters(ui);
        self.lights(ui);
    }

    fn costs_section(&mut self, ui: &mut egui::Ui) {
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
    }

    /// The hazard warnings under the scene's ranges (collapsed: they are
    /// not problems of the frame).
    fn hazards_section(&mut self, ui: &mut egui::Ui) {
        if self.hazards.is_empty() {
            return;
        }
        egui::CollapsingHeader::new(format!("hazards ({})", self.hazards.len())).default_open(false).show(ui, |ui| {
            for h in &self.hazards {
                ui.label(egui::RichText::new(h).small());
            }
        });
    }

    /// Every object's parameters: name, type and frequency, and a control.
    fn parameters(&mut self, ui: &mut egui::Ui) {
        let Some(scene) = &self.scene else { return };
        let textures: Vec<String> = scene.textures.iter().map(|t| t.name.clone()).collect();
        let mut changes = Vec::new();
        for (oi, o) in scene.objects.iter().enumerate() {
            ui.label(egui::RichText::new(&o.name).strong());
            egui::Grid::new(("params", oi)).num_columns(3).striped(true).show(ui, |ui| {
                for (pi, (name, ty, level)) in o.program.params.iter().enumerate() {
                    ui.label(name);
                    ui.label(format!("{ty} · {}", level.as_str()));
                    match &o.params[pi] {
                        Some(source) => {
                            // One grid cell, however many widgets.
                            let range = o.ranges.get(name).copied();
                            let c = ui.horizontal(|ui| control(ui, oi, name, *ty, source, range, &textures)).inner;
                            if let Some(c) = c {
                                changes.push((oi, pi, c));
                            }
                        }
                        None => {
                            ui.label("not read");
                        }
                    }
                    ui.end_row();
                }
            });
        }
        for (oi, pi, change) in changes {
            let name = self.scene.as_ref().map(|s| s.objects[oi].program.params[pi].0.clone()).unwrap_or_default();
            match change {
                Change::Value(v) => self.set_param(oi, &name, v),
                Change::Texture(t) => {
                    if let Some(o) = self.scene.as_mut().map(|s| &mut s.objects[oi]) {
                        o.params[pi] = Some(Source::Texture(t));
                        self.revision += 1;
                    }
                }
                Change::Png(path) => {
                    self.status = match self.load_png(oi, pi, &path) {
                        Ok(()) => format!("{} bound to `{name}`", path.display()),
                        Err(e) => format!("{}: {e}", path.display()),
                    }
                }
            }
        }
    }

    /// Loads a PNG file as a new texture of the scene (sampled as the
    /// texture it replaces) and binds it to parameter `pi` of object `oi`.
    pub(crate) fn load_png(&mut self, oi: usize, pi: usize, path: &std::path::Path) -> Result<(), String> {
        const MAX_FILE: u64 = 64 << 20;
        let scene = self.scene.as_mut().ok_or("no scene")?;
        let Some(Source::Texture(current)) = scene.objects[oi].params[pi] else {
            return Err("not a texture parameter".into());
        };
        let size = std::fs::metadata(path).map_err(|e| e.to_string())?.len();
        if size > MAX_FILE {
            return Err(format!("{} MiB; the limit is {} MiB", size >> 20, MAX_FILE >> 20));
        }
        let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
        let texture = rtsl_preview::texgen::png(&bytes, 1)?;
        let old = &scene.textures[current];
        if texture.dims != old.texture.dims {
            return Err(format!("`{}` is a {:?} texture; a PNG file is 2D", old.name, old.texture.dims));
        }
        let sampler = old.sampler;
        let name = path.display().to_string();
        let texture = std::sync::Arc::new(texture);
        scene.textures.push(rtsl_preview::scene::SceneTexture { name, texture, sampler, packed_depth: None });
        scene.objects[oi].params[pi] = Some(Source::Texture(scene.textures.len() - 1));
        self.revision += 1;
        Ok(())
    }

    /// The scene's lights: position (or the headlight) and each parameter
    /// the bound light shader has, as every object binds it.
    fn lights(&mut self, ui: &mut egui::Ui) {
        let Some(scene) = &mut self.scene else { return };
        let mut edits = Vec::new();
        for (li, light) in scene.lights.iter_mut().enumerate() {
            ui.separator();
            ui.label(egui::RichText::new(format!("light {}: {}", li + 1, light.shader)).strong());
            ui.horizontal(|ui| {
                ui.label("position");
                match light.position {
                    Some(p) => {
                        if let Some(c) = vector(ui, &format!("light {} position", li + 1), &p) {
                            let position = [c[0], c[1], c[2], c[3]];
                            light.position = Some(position);
                            edits.push(Edit::LightPosition { light: li, position });
                        }
                    }
                    None => {
                        ui.label("the headlight (at the eye)");
                    }
                }
            });
            // The values as the first object binding this light has them.
            let Some(first) = scene.objects.iter().find(|o| o.program.lights.len() > li) else { continue };
            let values: Vec<(usize, String, Vec<f64>)> = first.program.lights[li]
                .params
                .iter()
                .enumerate()
                .filter_map(|(k, (n, _, _))| {
                    let v = first.light_params.get(li)?.get(k)?;
                    Some((k, n.clone(), crate::save::numbers(v)?))
                })
                .collect();
            for (k, name, current) in values {
                let changed = ui.horizontal(|ui| {
                    ui.label(&name);
                    vector(ui, &format!("light {} {name}", li + 1), &current)
                });
                let Some(c) = changed.inner else { continue };
                let Some(v) = Value::vector(&c) else { continue };
                for o in &mut scene.objects {
                    if let Some(slot) = o.light_params.get_mut(li).and_then(|p| p.get_mut(k)) {
                        *slot = v;
                    }
                }
                edits.push(Edit::LightParam { light: li, name: name.clone(), value: c });
            }
        }
        for e in edits {
            self.record(e);
        }
    }
}
