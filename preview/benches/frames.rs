//! Frame times of the example scenes and the edit-to-pixels latency, as
//! JSON on standard output:
//!
//! ```sh
//! cargo bench -p rtsl-preview --bench frames             # 512×512, 20 steady frames
//! cargo bench -p rtsl-preview --bench frames -- 256 5    # size, steady frames
//! ```
//!
//! Per scene: the first frame of a fresh renderer (pipelines built, textures
//! uploaded), the median and worst of the steady frames after it, and the
//! CPU reference for the same frame (f32). Then the flame's source edited
//! and rendered again, as the live preview does on each keystroke: the
//! scene reloaded (shader analysed, bound, lowered, WGSL emitted; unchanged
//! textures kept), a new pipeline, the frame read back; p50 and p99 over the
//! edits, and the load and render parts' medians. Last a parameter changed
//! as a slider would (the wall's tint): no recompilation, a frame.

use std::path::Path;
use std::time::Instant;

use rtsl_compiler::ir::numerics::Precision;
use rtsl_preview::gpu::Renderer;
use rtsl_preview::scene;

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

fn percentile(v: &mut [f64], p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    v[((v.len() as f64 * p).ceil() as usize).clamp(1, v.len()) - 1]
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let side: u32 = args.first().and_then(|a| a.parse().ok()).unwrap_or(512);
    let steady: usize = args.get(1).and_then(|a| a.parse().ok()).unwrap_or(20);
    let size = [side, side];
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut scenes = Vec::new();
    let mut adapter = String::new();
    for stem in ["anisotropic1", "anisotropic2", "applytexture", "flame", "volume"] {
        let path = root.join(format!("examples/scenes/{stem}.toml"));
        let t = Instant::now();
        let (s, _) = scene::load(&path).unwrap_or_else(|r| panic!("{stem}: {:?}", r.diagnostics));
        let load_ms = ms(t);
        let mut r = Renderer::new().unwrap_or_else(|e| panic!("{e}"));
        adapter = r.gpu.adapter.clone();
        let t = Instant::now();
        r.render(&s, s.time, size).unwrap();
        let first_ms = ms(t);
        let mut times: Vec<f64> = (0..steady)
            .map(|i| {
                let t = Instant::now();
                r.render(&s, s.time + i as f64 / 30.0, size).unwrap();
                ms(t)
            })
            .collect();
        let t = Instant::now();
        rtsl_preview::cpu::render(&s, s.time, size, Precision::F32).unwrap();
        let cpu_ms = ms(t);
        let p50 = percentile(&mut times, 0.5);
        let worst = percentile(&mut times, 1.0);
        scenes.push(format!(
            "{{\"scene\": \"{stem}\", \"load_ms\": {load_ms:.1}, \"first_frame_ms\": {first_ms:.1}, \"steady_p50_ms\": {p50:.2}, \"steady_max_ms\": {worst:.2}, \"cpu_reference_ms\": {cpu_ms:.0}, \"cpu_over_gpu\": {:.0}}}",
            cpu_ms / p50
        ));
        eprintln!("{}", scenes.last().unwrap());
    }
    // Edit -> pixels: the flame's colour constant changed each time, so the
    // program (and its pipeline) is new on every edit.
    let dir = std::env::temp_dir().join(format!("rtsl-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let flame = std::fs::read_to_string(root.join("examples/flame.rtsl")).unwrap();
    let scene_text = std::fs::read_to_string(root.join("examples/scenes/flame.toml"))
        .unwrap()
        .replace("../flame.rtsl", "flame.rtsl");
    std::fs::write(dir.join("stone.rtsl"), std::fs::read_to_string(root.join("examples/scenes/stone.rtsl")).unwrap())
        .unwrap();
    std::fs::write(dir.join("flame.toml"), scene_text).unwrap();
    let mut r = Renderer::new().unwrap();
    let mut cache = scene::TextureCache::default();
    let edits = 30;
    let (mut latency, mut loads, mut renders) = (Vec::new(), Vec::new(), Vec::new());
    for k in 0..=edits {
        let edited = flame.replace(
            "float FlameTemperature = 0.6;",
            &format!("float FlameTemperature = 0.6 + {};", k as f64 / 1000.0),
        );
        std::fs::write(dir.join("flame.rtsl"), edited).unwrap();
        let t = Instant::now();
        let (s, _) = scene::load_cached(&dir.join("flame.toml"), &mut cache, &scene::Buffers::default())
            .unwrap_or_else(|r| panic!("{:?}", r.diagnostics));
        let loaded = ms(t);
        let t2 = Instant::now();
        r.render(&s, s.time, size).unwrap();
        if k > 0 {
            latency.push(ms(t));
            loads.push(loaded);
            renders.push(ms(t2));
        }
    }
    let built = r.counters.pipelines_built;
    // A slider: the wall's tint changed, nothing recompiled.
    let (mut s, _) = scene::load_cached(&dir.join("flame.toml"), &mut cache, &scene::Buffers::default())
        .unwrap_or_else(|r| panic!("{:?}", r.diagnostics));
    let mut slider = Vec::new();
    let before = r.counters.pipelines_built;
    for k in 0..=edits {
        let t = Instant::now();
        let g = 0.5 + k as f64 / 100.0;
        s.objects[0]
            .set_param("tint", rtsl_compiler::ir::numerics::Value::vector(&[0.7, g, 0.6, 1.0]).unwrap())
            .unwrap();
        r.render(&s, s.time, size).unwrap();
        if k > 0 {
            slider.push(ms(t));
        }
    }
    let slider_built = r.counters.pipelines_built - before;
    let slider_p50 = percentile(&mut slider, 0.5);
    let slider_p99 = percentile(&mut slider, 0.99);
    let _ = std::fs::remove_dir_all(&dir);
    let p50 = percentile(&mut latency, 0.5);
    let p99 = percentile(&mut latency, 0.99);
    let load_p50 = percentile(&mut loads, 0.5);
    let render_p50 = percentile(&mut renders, 0.5);
    println!(
        "{{\"schema\": \"rtsl.bench.frames/1\", \"adapter\": \"{adapter}\", \"size\": [{side}, {side}], \"steady_frames\": {steady}, \"scenes\": [\n  {}\n], \"edit_to_pixels\": {{\"edits\": {edits}, \"p50_ms\": {p50:.1}, \"p99_ms\": {p99:.1}, \"load_p50_ms\": {load_p50:.1}, \"render_p50_ms\": {render_p50:.1}, \"pipelines_built\": {built}}}, \"parameter_to_pixels\": {{\"changes\": {edits}, \"p50_ms\": {slider_p50:.1}, \"p99_ms\": {slider_p99:.1}, \"pipelines_built\": {slider_built}}}}}",
        scenes.join(",\n  ")
    );
}
