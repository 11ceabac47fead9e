//! The pixel inspector (the CPU reference's variables at a pixel, beside
//! the GPU's colour) and the error view (|GPU − f64 reference| as a heat
//! map); both compute on a thread and show when done.

use std::sync::mpsc::channel;

use eframe::egui;
use rtsl_compiler::ir::numerics::Precision;

use crate::app::Preview;

impl Preview {
    /// Inspects pixel `at` of the current frame: the GPU's pixel now, the
    /// reference's variables on a thread.
    pub(crate) fn inspect(&mut self, at: [u32; 2], size: [u32; 2], ctx: &egui::Context) {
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

    pub(crate) fn inspector(&mut self, ctx: &egui::Context) {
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

    /// Starts the error view: this frame on the GPU now, the f64 reference
    /// on a thread.
    pub(crate) fn compare(&mut self, ctx: &egui::Context) {
        let (Some(scene), Some(size)) = (self.scene.clone(), self.shown_size()) else { return };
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

    pub(crate) fn error_view(&mut self, ctx: &egui::Context) {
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
}
