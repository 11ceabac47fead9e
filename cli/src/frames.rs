//! `rtsl/frame` for the language server: the document (or a scene) drawn by
//! the preview's renderer with the editor's unsaved text, as a PNG, with
//! the problems and the parameters a preview pane shows as controls.

use std::sync::{Arc, Mutex};

use base64::Engine as _;
use rtsl_compiler::ir::numerics::{Precision, Value};
use rtsl_lsp::frames::{FrameRequest, Frames};
use rtsl_preview::cpu;
use rtsl_preview::gpu::Renderer;
use rtsl_preview::image::compare;
use rtsl_preview::scene::{self, Buffers, Scene, Source, TextureCache};
use serde_json::{json, Value as Json};

/// The renderer (made on the first frame) and the textures kept between
/// frames; one frame at a time. `errors`: the error figures of the
/// frequency actions, by (path, before, after) hash, the latest few; one
/// being measured has no figure yet.
#[derive(Default)]
pub struct Preview {
    state: Mutex<(Option<Renderer>, TextureCache)>,
    errors: Arc<Mutex<Vec<(u64, Figure)>>>,
}

#[derive(Clone)]
enum Figure {
    Measuring,
    Done(Option<String>),
}

/// How many figures are kept.
const FIGURES_KEPT: usize = 32;

/// The side of the picture an action's error figure is measured over.
const ERROR_SIDE: u32 = 64;

/// The shader `text` (at `path`) drawn on its default scene on the CPU.
fn draw(path: &std::path::Path, text: &str, precision: Precision) -> Option<rtsl_preview::image::Image> {
    let mut buffers = Buffers::default();
    buffers.set(path, 0, Some(text));
    let (scene, _) = scene::default_for(path, None, &buffers).ok()?;
    cpu::render(&scene, scene.time, [ERROR_SIDE; 2], precision).ok()
}

/// Every float value an object's program reads from the scene, with its
/// type, frequency and a slider range.
fn parameters(scene: &Scene) -> Vec<Json> {
    let mut out = Vec::new();
    for o in &scene.objects {
        for (i, (name, ty, level)) in o.program.params.iter().enumerate() {
            let Some(Source::Value(Value::Float(v))) = &o.params[i] else { continue };
            let value = v.as_slice().to_vec();
            let range = o.ranges.get(name).copied().unwrap_or_else(|| scene::slider_range(*ty, value[0]));
            out.push(json!({
                "object": o.name, "name": name, "type": ty.to_string(), "frequency": level.as_str(),
                "value": value, "range": range,
            }));
        }
    }
    out
}

impl Frames for Preview {
    /// The figure when it is known; otherwise `None`, with the two frames
    /// drawn on a thread of their own, so that the request asking (a code
    /// action, on the server's main loop) never waits for them: the next
    /// request for the same rewrite has the figure.
    fn error(&self, path: &std::path::Path, before: &str, after: &str) -> Option<String> {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        (path, before, after).hash(&mut h);
        let key = h.finish();
        let mut cache = self.errors.lock().ok()?;
        if let Some((_, f)) = cache.iter().find(|(k, _)| *k == key) {
            return match f {
                Figure::Done(e) => e.clone(),
                Figure::Measuring => None,
            };
        }
        cache.push((key, Figure::Measuring));
        if cache.len() > FIGURES_KEPT {
            cache.remove(0);
        }
        drop(cache);
        let (errors, path, before, after) =
            (self.errors.clone(), path.to_path_buf(), before.to_string(), after.to_string());
        std::thread::spawn(move || {
            let found = (|| {
                let d = compare(&draw(&path, &before, Precision::F64)?, &draw(&path, &after, Precision::F32)?)?;
                Some(format!("max error {} (p99.9 {}) 8-bit levels", d.max, d.p999))
            })();
            if let Ok(mut cache) = errors.lock() {
                if let Some(slot) = cache.iter_mut().find(|(k, _)| *k == key) {
                    slot.1 = Figure::Done(found);
                }
            }
        });
        None
    }

    fn frame(&self, r: FrameRequest) -> Result<Json, String> {
        let mut buffers = Buffers::default();
        for (path, version, text) in &r.buffers {
            buffers.set(path, i64::from(*version), Some(text));
        }
        let mut guard = self.state.lock().map_err(|_| "an earlier frame failed midway".to_string())?;
        let (renderer, cache) = &mut *guard;
        let loaded = scene::load_input(r.scene.as_deref().unwrap_or(&r.path), None, cache, &buffers);
        let (mut scene, warnings) = match loaded {
            Ok(l) => l,
            // No picture: the pane keeps its last one and lists these.
            Err(report) => return Ok(json!({ "png": null, "problems": report.lines() })),
        };
        let mut problems = warnings.lines();
        for (object, name, value) in &r.params {
            let Some(v) = Value::vector(value) else { continue };
            for i in scene.objects_with_param(object.as_deref(), name) {
                if let Err(e) = scene.objects[i].set_param(name, v) {
                    problems.push(e);
                }
            }
        }
        let time = r.time.unwrap_or(scene.time);
        let renderer = match renderer {
            Some(r) => r,
            None => renderer.insert(Renderer::new()?),
        };
        let image = renderer.render(&scene, time, r.size)?;
        let png = base64::engine::general_purpose::STANDARD.encode(image.png(true)?);
        Ok(json!({
            "png": png, "width": image.width, "height": image.height, "time": time,
            "problems": problems, "hazards": scene.hazards(), "parameters": parameters(&scene),
        }))
    }
}
