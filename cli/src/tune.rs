//! `rtsl tune`: speed against error. The variants of one object's shader
//! (`rtsl_compiler::tune`), each costed on a profile and rendered on the
//! CPU reference (f32, or f16 fragments), against the original rendered in
//! f64 over the scene's pixels: max and 99.9th-percentile difference in
//! 8-bit levels, PSNR and bits of error, and the Pareto front of fragment
//! instructions against error, as a table, JSON or an SVG plot.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;

use clap::ValueEnum;
use rtsl_compiler::backend::cost::{measure, Profile, StageCost};
use rtsl_compiler::ir::eval::Stages;
use rtsl_compiler::ir::numerics::{Filter, Precision, Sampler, Texture, Wrap};
use rtsl_compiler::ir::range::{analyse, f16_hazards};
use rtsl_compiler::ir::{Node, Program};
use rtsl_compiler::tune::{variants, Variant};
use rtsl_preview::cpu;
use rtsl_preview::image::{compare, Image};
use rtsl_preview::scene::{self, Scene, SceneTexture, Source};

use crate::picture::{fail, load};

#[derive(Copy, Clone, PartialEq, Eq, ValueEnum)]
pub enum Format {
    Table,
    Json,
}

#[derive(clap::Args)]
pub struct TuneArgs {
    /// A scene file (`.toml`) or a shader (`.rtsl`, on the default scene).
    input: PathBuf,
    /// The object whose shader is tuned (default: the costliest).
    #[arg(long, value_name = "NAME")]
    object: Option<String>,
    /// The surface shader of a `.rtsl` file that has several.
    #[arg(long, value_name = "NAME")]
    shader: Option<String>,
    /// Hardware profile the variants are costed on.
    #[arg(long, default_value = "nv30")]
    profile: String,
    /// Side of the square picture the errors are measured over.
    #[arg(long, value_name = "PIXELS", default_value_t = 256, value_parser = clap::value_parser!(u32).range(8..=2048))]
    size: u32,
    /// Time in seconds (default: the scene's).
    #[arg(long, value_name = "T")]
    time: Option<f64>,
    #[arg(long, value_enum, default_value = "table")]
    format: Format,
    /// Also write the cost-against-error plot (Pareto front) to this SVG.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
}

/// How far a picture is from the reference, over every pixel and channel.
#[derive(Clone, Debug)]
struct Error {
    max: u8,
    p999: u8,
    psnr: f64,
    /// Mean of log2(1 + |difference in levels|) per pixel (its worst channel).
    bits: f64,
}

struct Row {
    kind: &'static str,
    description: String,
    /// Largest difference from the original's f32 picture, in levels.
    from_original: u8,
    vertex: StageCost,
    fragment: StageCost,
    error: Error,
    f16_hazards: usize,
    pareto: bool,
}

fn error(reference: &Image, image: &Image) -> Option<Error> {
    let d = compare(reference, image)?;
    let mut sq = 0.0;
    for (p, q) in reference.pixels.iter().zip(&image.pixels) {
        for c in 0..4 {
            sq += (p[c] as f64 - q[c] as f64).powi(2);
        }
    }
    let mse = sq / (reference.pixels.len().max(1) * 4) as f64;
    let psnr = if mse == 0.0 { f64::INFINITY } else { 10.0 * (255.0 * 255.0 / mse).log10() };
    let bits = d.levels.iter().map(|&l| (1.0 + l as f64).log2()).sum::<f64>() / d.levels.len().max(1) as f64;
    Some(Error { max: d.max, p999: d.p999, psnr, bits })
}

/// The scene with object `i` drawn by variant `v` (its lookup table added
/// to the scene's textures).
fn with_variant(scene: &Scene, i: usize, v: &Variant) -> Result<Scene, String> {
    let mut s = scene.clone();
    let o = &mut s.objects[i];
    o.program = Arc::new(v.program.clone());
    o.stages = Arc::new(Stages::new(&v.program));
    if let Some(lut) = &v.lut {
        let texels: Vec<[f32; 4]> = lut.samples.iter().map(|&x| [x as f32, 0.0, 0.0, 1.0]).collect();
        let rows = (lut.samples.len() / lut.n.max(1)) as u32;
        let texture = Texture::new_2d(lut.n as u32, rows, texels).map_err(|e| e.to_string())?;
        let sampler = Sampler {
            filter: Filter::Linear,
            wrap_s: Wrap::ClampToEdge,
            wrap_t: Wrap::ClampToEdge,
            wrap_r: Wrap::ClampToEdge,
        };
        s.textures.push(SceneTexture { name: "__lut".into(), texture: Arc::new(texture), sampler, packed_depth: None });
        let unit = s.textures.len() - 1;
        let o = &mut s.objects[i];
        o.params.resize(v.program.params.len(), None);
        o.params[lut.param] = Some(Source::Texture(unit));
    }
    Ok(s)
}

fn cost(p: &Program, prof: &Profile, sources: &rtsl_compiler::SourceMap) -> (StageCost, StageCost) {
    let (c, _) = measure(p, prof, sources);
    (c.vertex, c.fragment)
}

/// Marks the rows no other row beats on both fragment instructions and
/// error (99.9th percentile, then max, then bits).
fn mark_pareto(rows: &mut [Row]) {
    let key = |r: &Row| (r.fragment.instructions, r.error.p999, r.error.max, (r.error.bits * 1e6) as u64);
    let keys: Vec<_> = rows.iter().map(key).collect();
    for (i, r) in rows.iter_mut().enumerate() {
        let k = keys[i];
        r.pareto = !keys
            .iter()
            .enumerate()
            .any(|(j, o)| j != i && o.0 <= k.0 && o.1 <= k.1 && o.2 <= k.2 && o.3 <= k.3 && (o.0, o.1, o.2, o.3) != k);
    }
}

pub fn run(args: &TuneArgs) -> ExitCode {
    let color = std::io::stderr().is_terminal();
    let scene = match load(&args.input, args.shader.as_deref(), color, "tuned") {
        Ok(s) => s,
        Err(code) => return code,
    };
    let Some(prof) = rtsl_compiler::backend::cost::profile(&args.profile) else {
        return fail(2, format!("no profile `{}` (nv30, arb, modern)", args.profile));
    };
    let sourced = |o: &scene::Object| o.sources.clone();
    let index = match &args.object {
        Some(name) => match scene.objects.iter().position(|o| o.name == *name) {
            Some(i) => i,
            None => {
                let names: Vec<&str> = scene.objects.iter().map(|o| o.name.as_str()).collect();
                return fail(2, format!("no object `{name}`; objects: {}", names.join(", ")));
            }
        },
        None => {
            let fragment = |o: &scene::Object| sourced(o).map_or(0, |s| cost(&o.program, &prof, &s).1.instructions);
            (0..scene.objects.len()).max_by_key(|&i| fragment(&scene.objects[i])).unwrap_or(0)
        }
    };
    let Some(o) = scene.objects.get(index) else { return fail(1, "the scene has no object") };
    let Some(sources) = sourced(o) else { return fail(1, "the object has no sources") };
    let time = args.time.unwrap_or(scene.time);
    let ranges = analyse(&o.program, &|i, ty| scene::input_range(o, time, i, ty));
    let label = |n: &Node| {
        let (line, _) = sources.line_col(n.span);
        match &n.name {
            Some(name) => format!("`{name}` (line {line})"),
            None => format!("line {line}"),
        }
    };
    let f16 = matches!(prof.name.as_str(), "nv30" | "modern");
    let mut all = vec![Variant {
        kind: "original",
        description: "as written, f32".into(),
        program: (*o.program).clone(),
        lut: None,
        f16: false,
    }];
    all.extend(variants(&o.program, &ranges, &label, f16));
    let size = [args.size; 2];
    let reference = match cpu::render(&scene, time, size, Precision::F64) {
        Ok(i) => i,
        Err(e) => return fail(1, format!("the f64 reference: {e}")),
    };
    let mut original: Option<Image> = None;
    let mut rows: Vec<Row> = Vec::new();
    let mut measure_one = |v: &Variant, rows: &mut Vec<Row>| {
        let image = with_variant(&scene, index, v).and_then(|s| {
            let fragment = if v.f16 { Precision::F16 } else { Precision::F32 };
            cpu::render_fragments_in(&s, time, size, Precision::F32, fragment)
        });
        let image = match image {
            Ok(i) => i,
            Err(e) => {
                eprintln!("warning: skipped variant ({}): {e}", v.description);
                return;
            }
        };
        let Some(error) = error(&reference, &image) else { return };
        let from_original = original.as_ref().and_then(|o| compare(o, &image)).map_or(0, |d| d.max);
        original.get_or_insert(image);
        let (vertex, fragment) = cost(&v.program, &prof, &sources);
        let base = rows.first().map(|r| (r.vertex.instructions, r.fragment.instructions, r.error.max, r.error.p999));
        let same = (vertex.instructions, fragment.instructions, error.max, error.p999);
        // A rewrite that changes neither cost nor picture, or a table that
        // saves nothing, is left out.
        if v.kind != "original"
            && (base == Some(same) && from_original == 0
                || v.kind == "lut" && base.is_some_and(|b| fragment.instructions >= b.1))
        {
            return;
        }
        let f16_hazards = if v.f16 { f16_hazards(&v.program, &ranges).len() } else { 0 };
        let description = v.description.clone();
        rows.push(Row {
            kind: v.kind,
            description,
            from_original,
            vertex,
            fragment,
            error,
            f16_hazards,
            pareto: false,
        });
    };
    for v in &all {
        measure_one(v, &mut rows);
    }
    // The rewrites that cost nothing in accuracy, together.
    let free: Vec<String> = match rows.first() {
        Some(base) => rows
            .iter()
            .filter(|r| matches!(r.kind, "vertex-rate" | "rsqrt" | "no-renormalize"))
            .filter(|r| r.error.max <= base.error.max && r.error.p999 <= base.error.p999)
            .filter(|r| r.fragment.instructions < base.fragment.instructions)
            .map(|r| r.description.clone())
            .collect(),
        None => Vec::new(),
    };
    if free.len() > 1 {
        let mut p = (*o.program).clone();
        for d in &free {
            let r = analyse(&p, &|i, ty| scene::input_range(o, time, i, ty));
            if let Some(v) = variants(&p, &r, &label, false).into_iter().find(|v| v.description == *d) {
                p = v.program;
            }
        }
        let description = format!("together: {}", free.join("; "));
        measure_one(&Variant { kind: "combined", description, program: p, lut: None, f16: false }, &mut rows);
    }
    mark_pareto(&mut rows);
    if let Some(path) = &args.plot {
        if let Err(e) = std::fs::write(path, svg(&rows, &o.name, &prof.name)) {
            return fail(1, format!("{}: {e}", path.display()));
        }
    }
    match args.format {
        Format::Json => println!("{}", json(&rows, args, &o.name, &prof.name, time)),
        Format::Table => print!("{}", table(&rows, &o.name, &prof.name, size, time)),
    }
    ExitCode::SUCCESS
}

fn psnr(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.1}")
    } else {
        "inf".into()
    }
}

/// The cheapest variant under one 8-bit level everywhere, or why none.
fn verdict(rows: &[Row]) -> String {
    let Some(original) = rows.first() else { return String::new() };
    let best = rows
        .iter()
        .skip(1)
        .filter(|r| r.error.max <= 1 && r.fragment.instructions < original.fragment.instructions)
        .min_by_key(|r| (r.fragment.instructions, r.error.max, r.from_original, r.error.p999));
    match best {
        Some(r) => format!(
            "cheapest within one 8-bit level: {} ({} → {} fragment instructions, max error {} level)",
            r.description, original.fragment.instructions, r.fragment.instructions, r.error.max
        ),
        None => {
            let cheaper: Vec<&Row> =
                rows.iter().filter(|r| r.fragment.instructions < original.fragment.instructions).collect();
            match cheaper.iter().min_by_key(|r| r.error.max) {
                Some(r) => format!(
                    "no cheaper variant stays within one 8-bit level; the closest, {}, is off by up to {} levels",
                    r.description, r.error.max
                ),
                None => "no variant needs fewer fragment instructions on this profile".into(),
            }
        }
    }
}

fn table(rows: &[Row], object: &str, profile: &str, size: [u32; 2], time: f64) -> String {
    let mut out = format!(
        "tune `{object}` on {profile}, {}x{} pixels at t = {time} against the f64 reference (8-bit levels)\n",
        size[0], size[1]
    );
    out += &format!(
        "{:<1} {:<15} {:>6} {:>8} {:>5} {:>5} {:>6} {:>5} {:>5}  {}\n",
        "", "kind", "vertex", "fragment", "max", "p99.9", "PSNR", "bits", "Δorig", "variant"
    );
    for r in rows {
        let note = if r.f16_hazards > 0 { format!(" ({} f16 hazards)", r.f16_hazards) } else { String::new() };
        out += &format!(
            "{:<1} {:<15} {:>6} {:>8} {:>5} {:>5} {:>6} {:>5.3} {:>5}  {}{note}\n",
            if r.pareto { "*" } else { "" },
            r.kind,
            r.vertex.instructions,
            r.fragment.instructions,
            r.error.max,
            r.error.p999,
            psnr(r.error.psnr),
            r.error.bits,
            r.from_original,
            r.description
        );
    }
    out += "* on the Pareto front of fragment instructions against error; Δorig: max difference from the original's f32 picture\n";
    out += &verdict(rows);
    out.push('\n');
    out
}

fn json(rows: &[Row], args: &TuneArgs, object: &str, profile: &str, time: f64) -> String {
    let stage = |c: &StageCost| {
        serde_json::json!({ "instructions": c.instructions, "alu": c.alu, "tex": c.tex,
            "temporaries": c.temporaries, "interpolants": c.interpolants, "textures": c.textures })
    };
    let variants: Vec<serde_json::Value> = rows
        .iter()
        .map(|r| {
            serde_json::json!({
                "kind": r.kind, "description": r.description,
                "vertex": stage(&r.vertex), "fragment": stage(&r.fragment),
                "error": { "max": r.error.max, "p999": r.error.p999,
                    "psnr": if r.error.psnr.is_finite() { serde_json::json!(r.error.psnr) } else { serde_json::Value::Null },
                    "bits": r.error.bits },
                "from_original": r.from_original, "f16_hazards": r.f16_hazards, "pareto": r.pareto,
            })
        })
        .collect();
    let v = serde_json::json!({
        "schema": "rtsl.tune/1", "input": args.input.display().to_string(), "object": object,
        "profile": profile, "size": args.size, "time": time, "reference": "f64",
        "variants": variants, "verdict": verdict(rows),
    });
    serde_json::to_string_pretty(&v).unwrap_or_default()
}

/// Fragment instructions (x) against the 99.9th-percentile error (y, in
/// levels, on a log2(1 + e) scale): every variant a dot, the front a line.
fn svg(rows: &[Row], object: &str, profile: &str) -> String {
    let (w, h, m) = (640.0, 400.0, 56.0);
    let xs: Vec<f64> = rows.iter().map(|r| r.fragment.instructions as f64).collect();
    let ys: Vec<f64> = rows.iter().map(|r| (1.0 + r.error.p999 as f64).log2()).collect();
    let (x0, x1) = (xs.iter().copied().fold(f64::INFINITY, f64::min), xs.iter().copied().fold(0.0, f64::max));
    let y1 = ys.iter().copied().fold(1.0, f64::max);
    let px = |x: f64| m + (x - x0) / (x1 - x0).max(1.0) * (w - 2.0 * m);
    let py = |y: f64| h - m - y / y1 * (h - 2.0 * m);
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"11\">\n\
         <rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n\
         <text x=\"{m}\" y=\"20\" font-size=\"13\">rtsl tune: {object} on {profile}</text>\n\
         <line x1=\"{m}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"black\"/>\n\
         <line x1=\"{m}\" y1=\"{m}\" x2=\"{m}\" y2=\"{}\" stroke=\"black\"/>\n\
         <text x=\"{}\" y=\"{}\" text-anchor=\"middle\">fragment instructions</text>\n\
         <text x=\"14\" y=\"{}\" transform=\"rotate(-90 14 {})\" text-anchor=\"middle\">p99.9 error, log2(1 + levels)</text>\n",
        h - m,
        w - m,
        h - m,
        h - m,
        w / 2.0,
        h - 16.0,
        h / 2.0,
        h / 2.0
    );
    for (x, label) in [(x0, x0), (x1, x1)] {
        out += &format!("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{label}</text>\n", px(x), h - m + 14.0);
    }
    let mut front: Vec<(f64, f64)> =
        rows.iter().zip(xs.iter().zip(&ys)).filter(|(r, _)| r.pareto).map(|(_, (x, y))| (*x, *y)).collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    let points: Vec<String> = front.iter().map(|(x, y)| format!("{:.1},{:.1}", px(*x), py(*y))).collect();
    out += &format!("<polyline points=\"{}\" fill=\"none\" stroke=\"#c33\"/>\n", points.join(" "));
    for (r, (x, y)) in rows.iter().zip(xs.iter().zip(&ys)) {
        let fill = if r.kind == "original" {
            "black"
        } else if r.pareto {
            "#c33"
        } else {
            "#888"
        };
        let title = r.description.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
        out += &format!(
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"4\" fill=\"{fill}\"><title>{title}</title></circle>\n",
            px(*x),
            py(*y)
        );
    }
    out += "</svg>\n";
    out
}
