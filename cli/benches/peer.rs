//! Side-by-side timing against the peer tool, printed as JSON:
//! `rtsl check` on the chapter's flame versus `glslangValidator -V` on the
//! same shader hand-ported to GLSL (bench/peer/flame.frag), both as whole
//! processes, plus the in-process front end. Run with
//! `cargo bench -p rtsl --bench peer`.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use rtsl_compiler::backend::{emit, Target};
use rtsl_compiler::lower::LightBinding;

// The binary's allocator, so that in-process figures are the ones it gets.
#[global_allocator]
static ALLOC: mimalloc::MiMalloc = mimalloc::MiMalloc;

const RUNS: usize = 30;

fn median(mut v: Vec<Duration>) -> Duration {
    v.sort();
    v[v.len() / 2]
}

/// Median wall time of a command over RUNS runs, or None if it cannot run.
fn time_process(cmd: &Path, args: &[&str], cwd: &Path) -> Option<Duration> {
    let mut times = Vec::with_capacity(RUNS);
    for _ in 0..RUNS {
        let t = Instant::now();
        let status =
            Command::new(cmd).args(args).current_dir(cwd).stdout(Stdio::null()).stderr(Stdio::null()).status().ok()?;
        times.push(t.elapsed());
        if !status.success() {
            return None;
        }
    }
    Some(median(times))
}

fn which(name: &str) -> Option<PathBuf> {
    std::env::var_os("PATH")?.to_str()?.split(':').map(|d| Path::new(d).join(name)).find(|p| p.is_file())
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let rtsl = Path::new(env!("CARGO_BIN_EXE_rtsl"));
    let text = std::fs::read_to_string(root.join("examples/flame.rtsl")).expect("flame");
    // In process: parse + full check.
    let mut times = Vec::new();
    for _ in 0..200 {
        let t = Instant::now();
        let a = rtsl_compiler::analyze_str(&text);
        times.push(t.elapsed());
        assert!(a.diagnostics.is_empty());
    }
    let in_process = median(times);
    let rtsl_proc = time_process(rtsl, &["check", "examples/flame.rtsl"], &root);
    let glslang = which("glslangValidator")
        .and_then(|g| time_process(&g, &["-V", "bench/peer/flame.frag", "-o", "/dev/null"], &root));
    let ms = |d: Option<Duration>| d.map(|d| d.as_secs_f64() * 1e3);
    // Source to WGSL and GLSL, in process, per corpus shader; and the
    // emitted GLSL through glslangValidator, whole processes, same run.
    let tmp = std::env::temp_dir().join(format!("rtsl-bench-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).expect("temp dir");
    let glslang_bin = which("glslangValidator");
    let mut compile = Vec::new();
    for stem in ["anisotropic1", "anisotropic2", "applytexture", "flame", "volume"] {
        let text = std::fs::read_to_string(root.join(format!("examples/{stem}.rtsl"))).expect("corpus");
        let time = |target: Target| {
            let mut v = Vec::new();
            for _ in 0..100 {
                let t = Instant::now();
                let a = rtsl_compiler::analyze_str(&text);
                let s = a.select_shader(None).expect("one surface shader");
                let p = a.lower(s, &[LightBinding::default_light()]).expect("checks");
                std::hint::black_box(emit(&p, &a.sources, target));
                v.push(t.elapsed());
            }
            median(v)
        };
        let (wgsl, glsl) = (time(Target::Wgsl), time(Target::Glsl));
        let a = rtsl_compiler::analyze_str(&text);
        let p = a.lower(a.select_shader(None).unwrap(), &[LightBinding::default_light()]).unwrap();
        let (v, f, _) = emit(&p, &a.sources, Target::Glsl);
        let (vp, fp) = (tmp.join(format!("{stem}.vert")), tmp.join(format!("{stem}.frag")));
        std::fs::write(&vp, v).unwrap();
        std::fs::write(&fp, f).unwrap();
        let peer = glslang_bin.as_ref().and_then(|g| {
            let vs = time_process(g, &["-V", vp.to_str()?, "-o", "/dev/null"], &root)?;
            let fs = time_process(g, &["-V", fp.to_str()?, "-o", "/dev/null"], &root)?;
            Some(vs + fs)
        });
        let whole = time_process(rtsl, &["build", &format!("examples/{stem}.rtsl"), "--target", "glsl"], &root);
        compile.push(serde_json::json!({
            "shader": stem,
            "source_to_wgsl_us": wgsl.as_secs_f64() * 1e6,
            "source_to_glsl_us": glsl.as_secs_f64() * 1e6,
            "rtsl_build_glsl_process_ms": ms(whole),
            "glslangValidator_on_emitted_glsl_ms": ms(peer),
            "glslang_over_rtsl_build": match (peer, whole) { (Some(p), Some(w)) => Some(p.as_secs_f64() / w.as_secs_f64()), _ => None },
        }));
    }
    let ratio = match (rtsl_proc, glslang) {
        (Some(a), Some(b)) => Some(b.as_secs_f64() / a.as_secs_f64()),
        _ => None,
    };
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let out = serde_json::json!({
        "schema": "rtsl.bench/1",
        "cores": cores,
        "runs": RUNS,
        "flame_in_process_us": in_process.as_secs_f64() * 1e6,
        "rtsl_check_flame_process_ms": ms(rtsl_proc),
        "glslangValidator_flame_process_ms": ms(glslang),
        "glslang_over_rtsl": ratio,
        "compile": compile,
    });
    println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
}
