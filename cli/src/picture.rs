//! `rtsl render`: a scene (or a bare shader on the default scene) rendered
//! to PNG on the GPU (wgpu) or on the CPU reference.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::ValueEnum;
use codespan_reporting::diagnostic::{Diagnostic as CsDiagnostic, Label, Severity as CsSeverity};
use codespan_reporting::files::SimpleFile;
use codespan_reporting::term::{self, termcolor::Buffer, Config};
use rtsl_compiler::ir::numerics::Precision;
use rtsl_compiler::Severity;
use rtsl_preview::image::{encode, write_file, Image};
use rtsl_preview::scene::{self, Report, Scene, MAX_SIZE};

use crate::render;

#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
pub enum Backend {
    /// wgpu on the first Vulkan adapter (Mesa lavapipe without a GPU).
    Gpu,
    /// The reference interpreter rasterising the same triangles.
    Cpu,
}

#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
pub enum Numbers {
    F32,
    F64,
}

#[derive(clap::Args)]
pub struct RenderArgs {
    /// A scene file (`.toml`) or a shader (`.rtsl`, on the default scene).
    input: PathBuf,
    /// The PNG to write; with `--frames`, `NAME-0000.png`… beside it
    /// (or one animated PNG with `--animate`).
    #[arg(short = 'o', long = "output", value_name = "FILE", required_unless_present = "inspect")]
    output: Option<PathBuf>,
    /// Print every variable of the shader at pixel X,Y (from the top left)
    /// as the CPU reference computes it, beside the GPU's pixel.
    #[arg(long, value_name = "X,Y", value_parser = parse_pixel)]
    inspect: Option<[u32; 2]>,
    /// `--inspect` as JSON (`rtsl.inspect/1`) instead of a table.
    #[arg(long, requires = "inspect")]
    json: bool,
    /// Picture size, e.g. `512x512` (default: the scene's).
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    size: Option<[u32; 2]>,
    /// Time in seconds (default: the scene's).
    #[arg(long, value_name = "T")]
    time: Option<f64>,
    /// Frames to render from the time on.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=10000))]
    frames: u32,
    /// Frames per second of `--frames`.
    #[arg(long, value_name = "F", default_value_t = 24.0)]
    fps: f64,
    /// Write the frames as one animated PNG at the output path.
    #[arg(long)]
    animate: bool,
    #[arg(long, value_enum, default_value = "gpu")]
    backend: Backend,
    /// Arithmetic of the CPU backend.
    #[arg(long, value_enum, default_value = "f32")]
    precision: Numbers,
    /// The surface shader of a `.rtsl` file that has several.
    #[arg(long, value_name = "NAME")]
    shader: Option<String>,
    /// Also write a heat map of |GPU − f64 reference| (8-bit levels) to
    /// this PNG, and print the largest and 99.9th-percentile difference.
    #[arg(long, value_name = "FILE")]
    error_map: Option<PathBuf>,
    /// Print the adapter and timings on standard error.
    #[arg(short = 'v', long)]
    verbose: bool,
}

/// The frames `--animate` may hold before encoding.
const MAX_ANIMATION: u64 = 1 << 30;

pub fn parse_size(s: &str) -> Result<[u32; 2], String> {
    let (w, h) = s.split_once(['x', 'X']).ok_or("expected WIDTHxHEIGHT, e.g. 512x512")?;
    let side = |t: &str| -> Result<u32, String> {
        let v: u32 = t.trim().parse().map_err(|_| format!("`{t}` is not a whole number"))?;
        if v == 0 || v > MAX_SIZE {
            return Err(format!("each side must be 1 to {MAX_SIZE} pixels"));
        }
        Ok(v)
    };
    Ok([side(w)?, side(h)?])
}

fn parse_pixel(s: &str) -> Result<[u32; 2], String> {
    let (x, y) = s.split_once(',').ok_or("expected X,Y, e.g. 256,300")?;
    let n = |t: &str| t.trim().parse::<u32>().map_err(|_| format!("`{t}` is not a whole number"));
    Ok([n(x)?, n(y)?])
}

/// The scene (or the shader on the default scene) `input`, its warnings
/// shown; or its problems shown and the exit code, "nothing `done`".
pub(crate) fn load(input: &Path, shader: Option<&str>, color: bool, done: &str) -> Result<Scene, ExitCode> {
    let loaded = scene::load_input(input, shader, &mut scene::TextureCache::default(), &scene::Buffers::default());
    match loaded {
        Ok((scene, warnings)) => {
            show(&warnings, color);
            Ok(scene)
        }
        Err(report) => {
            show(&report, color);
            Err(fail(1, format!("{}: {} error(s); nothing {done}", input.display(), report.errors())))
        }
    }
}

pub(crate) fn fail(code: u8, msg: impl std::fmt::Display) -> ExitCode {
    eprintln!("error: {msg}");
    ExitCode::from(code)
}

/// Scene diagnostics as rustc-style snippets of the scene file, then the
/// diagnostics of shaders that did not compile.
fn show(report: &Report, color: bool) {
    let mut buf = if color { Buffer::ansi() } else { Buffer::no_color() };
    let file = SimpleFile::new(report.path.display().to_string(), report.text.as_str());
    for d in &report.diagnostics {
        let severity = if d.severity == Severity::Error { CsSeverity::Error } else { CsSeverity::Warning };
        let mut cs = CsDiagnostic::new(severity).with_code(d.code).with_message(&d.message);
        if !report.text.is_empty() && d.span.end <= report.text.len() {
            cs = cs.with_labels(vec![Label::primary((), d.span.clone())]);
        }
        cs = cs.with_notes(d.notes.iter().map(|n| format!("note: {n}")).collect());
        let _ = term::emit_to_write_style(&mut buf, &Config::default(), &file, &cs);
    }
    eprint!("{}", String::from_utf8_lossy(buf.as_slice()));
    if !report.shaders.is_empty() {
        eprint!("{}", render::human::render(&report.shaders, color));
    }
}

fn numbered(output: &Path, i: u32) -> PathBuf {
    let stem = output.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "frame".into());
    output.with_file_name(format!("{stem}-{i:04}.png"))
}

pub fn run(args: &RenderArgs) -> ExitCode {
    let color = std::io::stderr().is_terminal();
    let started = Instant::now();
    if scene::is_scene(&args.input) && args.shader.is_some() {
        return fail(2, "--shader applies to a `.rtsl` file; a scene names each object's shader");
    }
    if let Some(output) = &args.output {
        let dir = output.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        if !dir.is_dir() {
            return fail(2, format!("cannot write {}: {} is not a directory", output.display(), dir.display()));
        }
    }
    let scene: Scene = match load(&args.input, args.shader.as_deref(), color, "rendered") {
        Ok(s) => s,
        Err(code) => return code,
    };
    let size = args.size.unwrap_or(scene.size);
    if !(args.fps.is_finite() && args.fps > 0.0) {
        return fail(2, format!("--fps must be a positive number, not {}", args.fps));
    }
    // An animation is encoded once every frame is rendered: bound what it holds.
    let held = args.frames as u64 * size[0] as u64 * size[1] as u64 * 4;
    if args.animate && held > MAX_ANIMATION {
        return fail(
            2,
            format!("--animate holds every frame: {} MiB here, the limit is {} MiB", held >> 20, MAX_ANIMATION >> 20),
        );
    }
    let t0 = args.time.unwrap_or(scene.time);
    let precision = if args.precision == Numbers::F64 { Precision::F64 } else { Precision::F32 };
    let mut gpu = None;
    if args.backend == Backend::Gpu {
        match rtsl_preview::gpu::Renderer::new() {
            Ok(r) => {
                if args.verbose {
                    eprintln!("adapter: {}", r.gpu.adapter);
                }
                gpu = Some(r);
            }
            Err(e) => return fail(2, e),
        }
    } else if args.verbose {
        eprintln!("backend: CPU reference ({})", if precision == Precision::F64 { "f64" } else { "f32" });
    }
    if args.verbose {
        eprintln!("loaded in {:.1} ms", started.elapsed().as_secs_f64() * 1e3);
    }
    if let Some(at) = args.inspect {
        return inspect(&scene, t0, size, precision, at, gpu.as_mut(), args);
    }
    let Some(output) = &args.output else { return fail(2, "--output is needed") };
    let mut frames: Vec<Image> = Vec::new();
    for i in 0..args.frames {
        let t = t0 + i as f64 / args.fps.max(1e-6);
        let frame_start = Instant::now();
        let image = match &mut gpu {
            Some(r) => r.render(&scene, t, size),
            None => rtsl_preview::cpu::render(&scene, t, size, precision),
        };
        let image = match image {
            Ok(img) => img,
            Err(e) => return fail(1, format!("{}: {e}", args.input.display())),
        };
        if args.verbose {
            eprintln!("frame {i} (t = {t:.3} s): {:.1} ms", frame_start.elapsed().as_secs_f64() * 1e3);
        }
        if let (Some(map), 0) = (&args.error_map, i) {
            if let Err(code) = error_map(&scene, t, size, &image, map, args.backend) {
                return code;
            }
        }
        if args.animate {
            frames.push(image);
            continue;
        }
        let path = if args.frames > 1 { numbered(output, i) } else { output.clone() };
        let bytes = match image.png(true) {
            Ok(b) => b,
            Err(e) => return fail(2, format!("{}: {e}", path.display())),
        };
        if let Err(e) = write_file(&path, &bytes) {
            return fail(2, format!("cannot write {}: {e}", path.display()));
        }
    }
    if args.animate {
        let bytes = match encode(&frames.iter().collect::<Vec<_>>(), true, args.fps) {
            Ok(b) => b,
            Err(e) => return fail(2, format!("{}: {e}", output.display())),
        };
        if let Err(e) = write_file(output, &bytes) {
            return fail(2, format!("cannot write {}: {e}", output.display()));
        }
    }
    ExitCode::SUCCESS
}

fn show_value(v: &rtsl_compiler::ir::numerics::Value) -> String {
    use rtsl_compiler::ir::numerics::Value;
    let list = |xs: &[f64]| xs.iter().map(|x| format!("{x}")).collect::<Vec<_>>().join(", ");
    match v {
        Value::Float(x) if x.len() == 1 => list(x.as_slice()),
        Value::Float(x) => format!("{{{}}}", list(x.as_slice())),
        Value::Bool(b) => b.to_string(),
        Value::Matrix(m) => {
            let rows: Vec<String> =
                (0..m.size()).filter_map(|i| m.row(i)).map(|r| format!("{{{}}}", list(r.as_slice()))).collect();
            format!("{{{}}}", rows.join(", "))
        }
        Value::Texref(u) => format!("texture unit {u}"),
    }
}

/// `--inspect`: the reference's variables at one pixel, and the GPU's pixel.
fn inspect(
    scene: &Scene,
    t: f64,
    size: [u32; 2],
    precision: Precision,
    at: [u32; 2],
    gpu: Option<&mut rtsl_preview::gpu::Renderer>,
    args: &RenderArgs,
) -> ExitCode {
    let (output, json) = (args.output.as_deref(), args.json);
    let found = match rtsl_preview::cpu::inspect(scene, t, size, precision, at) {
        Ok(f) => f,
        Err(e) => return fail(2, e),
    };
    let gpu_pixel = match gpu {
        Some(r) => match r.render(scene, t, size) {
            Ok(img) => {
                if let Some(path) = output {
                    if let Err(e) = img
                        .png(true)
                        .map_err(|e| e.to_string())
                        .and_then(|b| write_file(path, &b).map_err(|e| e.to_string()))
                    {
                        return fail(2, format!("cannot write {}: {e}", path.display()));
                    }
                }
                Some(img.pixels[(at[1] * size[0] + at[0]) as usize])
            }
            Err(e) => return fail(1, e),
        },
        None => None,
    };
    if json {
        println!("{}", inspection_json(at, found.as_ref(), gpu_pixel));
        return ExitCode::SUCCESS;
    }
    let Some(i) = found else {
        println!("pixel {},{}: no fragment (background)", at[0], at[1]);
        return ExitCode::SUCCESS;
    };
    println!("pixel {},{} of `{}`, depth {}", at[0], at[1], i.object, i.depth);
    println!("  colour {} -> pixel {:?} (reference)", show_value(&i.color), i.pixel);
    if let Some(p) = gpu_pixel {
        let worst = (0..4).map(|c| p[c].abs_diff(i.pixel[c])).max().unwrap_or(0);
        println!("  GPU pixel {p:?} ({worst} level(s) from the reference)");
    }
    let width = i.variables.iter().map(|v| v.name.len()).max().unwrap_or(0);
    let at_width = i.variables.iter().map(|v| v.at.len()).max().unwrap_or(0);
    for v in &i.variables {
        println!("  {:<15} {:<width$}  {:<at_width$}  {}", v.stage.as_str(), v.name, v.at, show_value(&v.value));
    }
    ExitCode::SUCCESS
}

/// `--error-map`: the frame against the f64 reference.
fn error_map(
    scene: &Scene,
    t: f64,
    size: [u32; 2],
    image: &Image,
    path: &Path,
    backend: Backend,
) -> Result<(), ExitCode> {
    if backend == Backend::Cpu {
        return Err(fail(2, "--error-map compares the GPU with the reference: use the gpu backend"));
    }
    let reference = rtsl_preview::cpu::render(scene, t, size, Precision::F64).map_err(|e| fail(1, e))?;
    let d = rtsl_preview::image::compare(image, &reference).ok_or_else(|| fail(1, "the pictures differ in size"))?;
    let bytes = d.heatmap().png(true).map_err(|e| fail(2, e))?;
    write_file(path, &bytes).map_err(|e| fail(2, format!("cannot write {}: {e}", path.display())))?;
    let share = 100.0 * d.over2 as f64 / d.levels.len().max(1) as f64;
    println!("GPU vs f64 reference: max {} levels, p99.9 {}, {share:.3} % of pixels over 2 levels", d.max, d.p999);
    Ok(())
}

fn value_json(v: &rtsl_compiler::ir::numerics::Value) -> serde_json::Value {
    use rtsl_compiler::ir::numerics::Value;
    match v {
        Value::Float(x) => serde_json::json!(x.as_slice()),
        Value::Bool(b) => serde_json::json!(b),
        Value::Matrix(m) => {
            serde_json::json!((0..m.size()).filter_map(|i| m.row(i)).map(|r| r.as_slice().to_vec()).collect::<Vec<_>>())
        }
        Value::Texref(u) => serde_json::json!({ "texture_unit": u }),
    }
}

/// `rtsl.inspect/1`: see docs/json.md.
fn inspection_json(at: [u32; 2], i: Option<&rtsl_preview::cpu::Inspection>, gpu: Option<[u8; 4]>) -> serde_json::Value {
    let fragment = i.map(|i| {
        serde_json::json!({
            "object": i.object,
            "depth": i.depth,
            "color": value_json(&i.color),
            "pixel": i.pixel,
            "variables": i.variables.iter().map(|v| serde_json::json!({
                "name": v.name,
                "at": v.at,
                "stage": v.stage.as_str(),
                "type": v.value.ty().to_string(),
                "value": value_json(&v.value),
            })).collect::<Vec<_>>(),
        })
    });
    serde_json::json!({ "schema": "rtsl.inspect/1", "pixel": at, "gpu_pixel": gpu, "fragment": fragment })
}
