//! Golden images: every example scene and every hard case rendered by the
//! GPU (wgpu, lavapipe in CI) and by the CPU reference (the IR interpreter
//! in f32), compared in 8-bit levels. No adapter is a failure, not a skip.
//! On failure the two pictures and their difference (×8) are written under
//! the test's temporary directory and the paths printed.
//!
//! Tolerance, per scene: the 99.9th percentile of the per-pixel difference
//! at most [`P999`] levels and no more than [`OUTLIERS`] of the pixels over
//! 2 levels. Why not zero: the GPU evaluates in f32 with its own `exp2`,
//! `rsqrt` and division (WGSL allows ≤ 2.5 ulp for division, more for
//! `inversesqrt`), interpolates with its own barycentric arithmetic, and a
//! `floor`, `select` or texel boundary can turn a last-bit difference into
//! a step; the rare pixels where that happens are what `OUTLIERS` bounds.
//! `max` is reported, not bounded, for that reason. Measured on lavapipe:
//! max ≤ 1 level and p99.9 ≤ 1 on every scene (the CPU blends 8-bit
//! operands as an 8-bit target does; before it converted the source first,
//! the 160 blended slices of the volume drifted up to 3 levels apart).

use std::path::{Path, PathBuf};

use rtsl_compiler::ir::numerics::{Precision, Value};
use rtsl_preview::image::{compare, Difference, Image};
use rtsl_preview::scene::{self, Scene};

const P999: u8 = 2;
/// Fraction of the pixels allowed to differ by more than 2 levels.
const OUTLIERS: f64 = 0.001;
const SIZE: [u32; 2] = [128, 128];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn load(path: &Path) -> Scene {
    match scene::load(path) {
        Ok((s, report)) => {
            assert!(report.diagnostics.is_empty(), "{}: {:?}", path.display(), report.diagnostics);
            s
        }
        Err(r) => panic!(
            "{}: {:?} {:?}",
            path.display(),
            r.diagnostics,
            r.shaders.iter().map(|a| &a.diagnostics).collect::<Vec<_>>()
        ),
    }
}

fn save(name: &str, what: &str, img: &Image) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("golden");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.{what}.png"));
    std::fs::write(&path, img.png(true).unwrap()).unwrap();
    path
}

/// Renders `scene` at `t` both ways; returns a failure message, if any.
fn gpu_and_cpu_agree(r: &mut rtsl_preview::gpu::Renderer, name: &str, scene: &Scene, t: f64) -> Option<String> {
    let gpu = r.render(scene, t, SIZE).unwrap_or_else(|e| panic!("{name}: gpu: {e}"));
    let cpu = rtsl_preview::cpu::render(scene, t, SIZE, Precision::F32).unwrap_or_else(|e| panic!("{name}: cpu: {e}"));
    let d: Difference = compare(&gpu, &cpu).unwrap();
    let pixels = (SIZE[0] * SIZE[1]) as f64;
    eprintln!(
        "{name:<24} max {:>3}  p99.9 {:>3}  over 2 levels {:>5} px ({:.3} %)",
        d.max,
        d.p999,
        d.over2,
        100.0 * d.over2 as f64 / pixels
    );
    let lit = gpu.pixels.iter().filter(|p| p[..3].iter().any(|&c| c > 24)).count();
    if lit < (pixels * 0.05) as usize {
        return Some(format!("{name}: the GPU picture is almost black ({lit} lit pixels): nothing was drawn?"));
    }
    if d.p999 > P999 || d.over2 as f64 > OUTLIERS * pixels {
        let paths = [save(name, "gpu", &gpu), save(name, "cpu", &cpu), save(name, "diff", &d.image)];
        return Some(format!(
            "{name}: p99.9 {} (≤ {P999}), {} px over 2 levels (≤ {:.0}); see {paths:?}",
            d.p999,
            d.over2,
            OUTLIERS * pixels
        ));
    }
    None
}

fn scenes_in(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    v.sort();
    v
}

#[test]
fn every_scene_renders_the_same_on_the_gpu_and_the_cpu_reference() {
    let mut r = rtsl_preview::gpu::Renderer::new().unwrap_or_else(|e| panic!("{e}"));
    eprintln!("adapter: {}", r.gpu.adapter);
    let mut failures = Vec::new();
    let examples = scenes_in(&root().join("examples/scenes"));
    assert!(examples.len() >= 5, "{examples:?}");
    let hard = scenes_in(&root().join("preview/tests/scenes"));
    for path in examples.iter().chain(&hard) {
        let scene = load(path);
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        failures.extend(gpu_and_cpu_agree(&mut r, &name, &scene, scene.time));
    }
    // The flame a day in: `time` = 86 400 s has a resolution of 1/128 s in
    // f32, and the shader's `time * 6` and `floor` see that.
    let flame = load(&root().join("examples/scenes/flame.toml"));
    failures.extend(gpu_and_cpu_agree(&mut r, "flame_one_day", &flame, 86_400.0));
    // And it moves: a fifth of a second later, a different picture.
    let now = r.render(&flame, flame.time, SIZE).unwrap();
    let later = r.render(&flame, flame.time + 0.2, SIZE).unwrap();
    let moved = compare(&now, &later).unwrap();
    if moved.over2 < 100 {
        failures.push(format!("the flame does not animate: {} pixels changed", moved.over2));
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_two_anisotropic_implementations_draw_the_same_sphere() {
    let mut r = rtsl_preview::gpu::Renderer::new().unwrap_or_else(|e| panic!("{e}"));
    let a1 = load(&root().join("examples/scenes/anisotropic1.toml"));
    let a2 = load(&root().join("examples/scenes/anisotropic2.toml"));
    let one = r.render(&a1, 0.0, SIZE).unwrap();
    let two = r.render(&a2, 0.0, SIZE).unwrap();
    let d = compare(&one, &two).unwrap();
    eprintln!("anisotropic1 vs 2: max {} p99.9 {} over2 {}", d.max, d.p999, d.over2);
    // `a/b` against `a*(1/b)` and per-vertex against uniform light values:
    // a level here and there, nothing more.
    if d.max > 2 {
        let paths = [save("aniso1", "gpu", &one), save("aniso2", "gpu", &two), save("aniso", "diff", &d.image)];
        panic!("the implementations differ by up to {} levels; see {paths:?}", d.max);
    }
}

#[test]
fn steady_frames_reuse_pipelines_and_only_read_textures_are_uploaded() {
    let mut r = rtsl_preview::gpu::Renderer::new().unwrap_or_else(|e| panic!("{e}"));
    // The flame reads three of the scene's four textures (the stone's grain
    // is read by the wall and the floor).
    let flame = load(&root().join("examples/scenes/flame.toml"));
    r.render(&flame, 0.0, [32, 32]).unwrap();
    assert_eq!(r.uploaded_textures(), 4);
    let built = r.counters.pipelines_built;
    assert_eq!(built, 2, "one for stone (wall and floor share it), one for the flame");
    for i in 0..3 {
        r.render(&flame, i as f64, [32, 32]).unwrap();
    }
    assert_eq!(r.counters.pipelines_built, built, "steady frames build no pipeline");
    assert_eq!(r.counters.pipelines_reused, 3 * 3 + 1);
    // A bare shader: only its own placeholder texture.
    let mut r = rtsl_preview::gpu::Renderer::new().unwrap();
    let (s, _) = scene::default_for(&root().join("examples/applytexture.rtsl"), None, &Default::default()).unwrap();
    r.render(&s, 0.0, [16, 16]).unwrap();
    assert_eq!(r.uploaded_textures(), 1);
}

#[test]
fn the_cpu_reference_in_f64_agrees_with_f32() {
    // Not a GPU comparison: how much f32 itself costs, on the flame (the
    // scene with the most arithmetic per pixel).
    let flame = load(&root().join("examples/scenes/flame.toml"));
    let f32 = rtsl_preview::cpu::render(&flame, flame.time, [64, 64], Precision::F32).unwrap();
    let f64 = rtsl_preview::cpu::render(&flame, flame.time, [64, 64], Precision::F64).unwrap();
    let d = compare(&f32, &f64).unwrap();
    eprintln!("flame f32 vs f64: max {} p99.9 {} over2 {}", d.max, d.p999, d.over2);
    assert!(d.p999 <= P999 && d.over2 as f64 <= OUTLIERS * 64.0 * 64.0 + 1.0, "{d:?}");
}

#[test]
fn multisampling_smooths_edges_only() {
    let mut r = rtsl_preview::gpu::Renderer::new().unwrap_or_else(|e| panic!("{e}"));
    let mut s = load(&root().join("examples/scenes/anisotropic2.toml"));
    let one = r.render(&s, 0.0, SIZE).unwrap();
    s.samples = 4;
    let four = r.render(&s, 0.0, SIZE).unwrap();
    let d = compare(&one, &four).unwrap();
    eprintln!("1 vs 4 samples: max {} p99.9 {} over2 {}", d.max, d.p999, d.over2);
    // The silhouette changes (coverage), the inside does not: the
    // sphere's outline is a few hundred of the 16 384 pixels.
    assert!(d.max > 16, "no pixel of the outline changed: {d:?}");
    assert!(d.over2 < 800, "{} pixels changed", d.over2);
}

#[test]
fn a_parameter_change_needs_no_new_pipeline() {
    let mut r = rtsl_preview::gpu::Renderer::new().unwrap_or_else(|e| panic!("{e}"));
    let mut s = load(&root().join("examples/scenes/flame.toml"));
    let before = r.render(&s, 0.0, [32, 32]).unwrap();
    let built = r.counters.pipelines_built;
    let wall = &mut s.objects[0];
    wall.set_param("tint", Value::vector(&[0.2, 0.9, 0.2, 1.0]).unwrap()).unwrap();
    let after = r.render(&s, 0.0, [32, 32]).unwrap();
    assert_eq!(r.counters.pipelines_built, built, "a value change rebuilt a pipeline");
    let d = compare(&before, &after).unwrap();
    assert!(d.over2 > 100, "the wall did not change colour: {d:?}");
    // The GPU follows the reference after the change too.
    let cpu = rtsl_preview::cpu::render(&s, 0.0, [32, 32], Precision::F32).unwrap();
    assert!(compare(&after, &cpu).unwrap().max <= P999);
    // Wrong names and types are refused.
    let wall = &mut s.objects[0];
    assert!(wall.set_param("tnt", Value::scalar(1.0)).unwrap_err().contains("has no parameter"));
    assert!(wall.set_param("tint", Value::scalar(1.0)).unwrap_err().contains("is a `float4`"));
    assert!(wall.set_param("grain", Value::Texref(0)).is_err());
}
