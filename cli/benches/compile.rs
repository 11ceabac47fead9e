//! Criterion, one run: the flame's parse + full check, the whole flame
//! compile to WGSL and to GLSL (parse, check, lower with the default light,
//! emit), and, as whole processes, `rtsl build --target wgsl` against the
//! peer, `glslangValidator -V` on the same shader hand-ported to GLSL
//! (bench/peer/flame.frag). After the groups it prints `rtsl.bench.compile/1`
//! JSON with the typical times of this run and their ratios. Run with
//! `cargo bench -p rtsl --bench compile`.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use criterion::Criterion;
use rtsl_compiler::backend::{emit, Target};
use rtsl_compiler::lower::LightBinding;

// The binary's allocator, so that in-process figures are the ones it gets.
#[global_allocator]
static ALLOC: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn which(name: &str) -> Option<PathBuf> {
    std::env::var_os("PATH")?.to_str()?.split(':').map(|d| Path::new(d).join(name)).find(|p| p.is_file())
}

fn run(cmd: &Path, args: &[&str]) -> bool {
    Command::new(cmd)
        .args(args)
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// The typical time criterion reported for `id` in this run (its slope
/// estimate, else its mean), in nanoseconds.
fn typical_ns(id: &str) -> Option<f64> {
    let target = std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root().join("target"), PathBuf::from);
    let path = target.join("criterion").join(id).join("new/estimates.json");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).ok()?).ok()?;
    v["slope"]["point_estimate"].as_f64().or_else(|| v["mean"]["point_estimate"].as_f64())
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    let text = std::fs::read_to_string(root().join("examples/flame.rtsl")).expect("flame");
    let compile = |target: Target| {
        let a = rtsl_compiler::analyze_str(black_box(&text));
        let s = a.select_shader(None).expect("one surface shader");
        let p = a.lower(s, &[LightBinding::default_light()]).expect("checks");
        emit(&p, &a.sources, target)
    };
    let mut g = c.benchmark_group("compile");
    g.bench_function("flame_check", |b| b.iter(|| rtsl_compiler::analyze_str(black_box(&text))));
    g.bench_function("flame_wgsl", |b| b.iter(|| compile(Target::Wgsl)));
    g.bench_function("flame_glsl", |b| b.iter(|| compile(Target::Glsl)));
    g.finish();
    let rtsl = Path::new(env!("CARGO_BIN_EXE_rtsl"));
    let glslang = which("glslangValidator");
    let mut g = c.benchmark_group("process");
    g.sample_size(10);
    let out_dir = std::env::temp_dir().join(format!("rtsl-bench-compile-{}", std::process::id()));
    let out_dir = out_dir.to_str().expect("a UTF-8 temporary directory");
    let build = ["build", "examples/flame.rtsl", "--target", "wgsl", "-o", out_dir];
    assert!(run(rtsl, &build), "rtsl build runs");
    g.bench_function("rtsl_build_flame_wgsl", |b| b.iter(|| run(rtsl, &build)));
    let peer = ["-V", "bench/peer/flame.frag", "-o", "/dev/null"];
    if let Some(gv) = glslang.as_deref().filter(|g| run(g, &peer)) {
        g.bench_function("glslangValidator_flame", |b| b.iter(|| run(gv, &peer)));
    }
    g.finish();
    c.final_summary();
    std::fs::remove_dir_all(out_dir).ok();
    let us = |id: &str| typical_ns(id).map(|n| n / 1e3);
    let (check, wgsl, glsl) = (us("compile/flame_check"), us("compile/flame_wgsl"), us("compile/flame_glsl"));
    let (build, peer) = (us("process/rtsl_build_flame_wgsl"), us("process/glslangValidator_flame"));
    let ratio = |a: Option<f64>, b: Option<f64>| Some(a? / b?);
    let out = serde_json::json!({
        "schema": "rtsl.bench.compile/1",
        "cores": std::thread::available_parallelism().map_or(0, |n| n.get()),
        "flame_check_us": check,
        "flame_to_wgsl_us": wgsl,
        "flame_to_glsl_us": glsl,
        "rtsl_build_flame_wgsl_process_ms": build.map(|u| u / 1e3),
        "glslangValidator_flame_process_ms": peer.map(|u| u / 1e3),
        "glslang_process_over_rtsl_process": ratio(peer, build),
        "glslang_process_over_rtsl_in_process_wgsl": ratio(peer, wgsl),
    });
    println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
}
