//! Scene objects: each shader compiled with the scene's lights bound, and a
//! source for every parameter its program reads.

use std::collections::{BTreeMap, BTreeSet};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use rtsl_compiler::backend::plan::Plan;
use rtsl_compiler::backend::{emit, Target};
use rtsl_compiler::binding::LightSpec;
use rtsl_compiler::ir::builtin::TexDim;
use rtsl_compiler::ir::numerics::{Matrix, Value};
use rtsl_compiler::ir::{Input, Level, Op, Program, Type};
use rtsl_compiler::lower::LightBinding;
use rtsl_compiler::Severity;
use toml::Spanned;

use super::buffers::{BufferedLoader, Buffers};
use super::schema::{self, ParamValue};
use super::{
    read_limited, relative, span, Blend, Object, Report, SceneDiagnostic, SceneTexture, Shape, Source, Stream,
    MAX_SEGMENTS, MAX_SLICES,
};
use crate::mesh::Mesh;

/// The surface-shader parameters a program reads.
pub(super) fn read_params(p: &Program) -> BTreeSet<usize> {
    let live = p.live();
    p.nodes
        .iter()
        .zip(&live)
        .filter_map(|(n, &l)| match &n.op {
            Op::Input(Input::Param { index, .. }) if l => Some(*index),
            _ => None,
        })
        .collect()
}

/// Whether a program reads anything of its bound lights.
pub(super) fn reads_lights(p: &Program) -> bool {
    let live = p.live();
    p.nodes
        .iter()
        .zip(&live)
        .any(|(n, &l)| l && matches!(n.op, Op::Input(Input::LightPosition(_) | Input::LightParam { .. })))
}

/// A compiled shader: the program, its WGSL and plan, its sources.
pub(super) type Compiled = (Program, String, Plan, Arc<rtsl_compiler::SourceMap>);

/// Analyses, binds and lowers one shader file; failures go to `report`.
pub(super) fn compile(
    shader: &Path,
    surface: Option<&str>,
    lights: &[LightSpec],
    light_files: &[PathBuf],
    report: &mut Report,
    at: Range<usize>,
    buffers: &Buffers,
) -> Option<Compiled> {
    let text = match buffers.text(shader).map(|t| Ok(t.to_string())).unwrap_or_else(|| {
        read_limited(shader).and_then(|b| String::from_utf8(b).map_err(|_| "not UTF-8 text".to_string()))
    }) {
        Ok(t) => t,
        Err(e) => {
            report.error("scene-file", at, format!("cannot read shader {}: {e}", shader.display()));
            return None;
        }
    };
    let options = rtsl_compiler::Options { include_dirs: Vec::new(), light_files: light_files.to_vec() };
    let roots = shader.parent().into_iter().chain(light_files.iter().filter_map(|f| f.parent())).map(|d| {
        if d.as_os_str().is_empty() {
            PathBuf::from(".")
        } else {
            d.to_path_buf()
        }
    });
    let loader = BufferedLoader { files: rtsl_compiler::ProjectLoader::new(roots, false), buffers };
    let mut a = rtsl_compiler::analyze(shader, text, &loader, &options);
    if a.errors() > 0 {
        report.error("scene-shader", at, format!("{} has {} error(s)", shader.display(), a.errors()));
        a.diagnostics.retain(|d| d.severity == Severity::Error);
        report.shaders.push(a);
        return None;
    }
    let f = match a.select_shader(surface) {
        Ok(f) => f,
        Err(e) => {
            report.error("scene-shader", at, format!("{}: {e}", shader.display()));
            return None;
        }
    };
    let bindings = if lights.is_empty() {
        vec![LightBinding::default_light()]
    } else {
        match rtsl_compiler::binding::resolve(&a, lights) {
            Ok(b) => b,
            Err(es) => {
                for e in es {
                    report.error("scene-light", at.clone(), format!("binding the lights to {}: {e}", shader.display()));
                }
                return None;
            }
        }
    };
    match a.lower_with(f, &bindings, None) {
        Ok(p) => {
            let (wgsl, _, plan) = emit(&p, &a.sources, Target::Wgsl);
            Some((p, wgsl, plan, Arc::new(std::mem::take(&mut a.sources))))
        }
        Err(diags) => {
            report.error("scene-shader", at, format!("{} does not compile with the scene's lights", shader.display()));
            a.diagnostics = diags;
            report.shaders.push(a);
            None
        }
    }
}

pub(super) fn numbers(v: &ParamValue) -> Option<Vec<f64>> {
    match v {
        ParamValue::Number(x) => Some(vec![*x]),
        ParamValue::Numbers(xs) => Some(xs.clone()),
        ParamValue::Name(_) => None,
    }
}

/// One object; with whether its program reads the lights.
pub(super) fn object(
    o: &Spanned<schema::ObjectFile>,
    dir: &Path,
    textures: &[SceneTexture],
    light_specs: &[(LightSpec, Range<usize>)],
    light_files: &[PathBuf],
    report: &mut Report,
    buffers: &Buffers,
) -> Option<(Object, bool)> {
    let of = o.get_ref();
    let shader_path = relative(dir, of.shader.get_ref());
    let segments = |default: [u32; 2], report: &mut Report| -> [u32; 2] {
        match &of.segments {
            Some(s)
                if s.get_ref().is_empty()
                    || s.get_ref().len() > 2
                    || s.get_ref().iter().any(|&x| x == 0 || x > MAX_SEGMENTS) =>
            {
                report.error("scene-value", span(s), format!("segments: one or two counts of 1 to {MAX_SEGMENTS}"));
                default
            }
            Some(s) => {
                let v = s.get_ref();
                [v[0], *v.get(1).unwrap_or(&v[0])]
            }
            None => default,
        }
    };
    let shape_at = span(&of.shape);
    let shape = match of.shape.get_ref().as_str() {
        "quad" => Some(Mesh::quad(segments([8, 8], report)[0])),
        "plane" => Some(Mesh::plane(segments([16, 16], report)[0])),
        "sphere" => Some(Mesh::sphere(segments([64, 32], report), of.zero_pole_normals.unwrap_or(false))),
        "torus" => Some(Mesh::torus(segments([64, 24], report), of.radii.unwrap_or([1.0, 0.35]))),
        "cube" => Some(Mesh::cube()),
        "slices" => None,
        "obj" => {
            let Some(f) = &of.file else {
                report.error("scene-schema", shape_at, "`shape = \"obj\"` needs `file = \"...\"`");
                return None;
            };
            let path = relative(dir, f.get_ref());
            let text = match read_limited(&path)
                .and_then(|b| String::from_utf8(b).map_err(|_| "not UTF-8 text".to_string()))
            {
                Ok(t) => t,
                Err(e) => {
                    report.error("scene-file", span(f), format!("cannot read {}: {e}", path.display()));
                    return None;
                }
            };
            match Mesh::obj(&text) {
                Ok(m) => Some(m),
                Err((line, e)) => {
                    report.error("scene-file", span(f), format!("{}:{line}: {e}", path.display()));
                    return None;
                }
            }
        }
        other => {
            report.diagnostics.push(
                SceneDiagnostic::error("scene-value", shape_at, format!("no shape `{other}`"))
                    .note("shapes: quad, plane, sphere, cube, torus, obj, slices"),
            );
            return None;
        }
    };
    let blend = match of.blend.as_ref().map(|b| (b.get_ref().as_str(), span(b))) {
        None | Some(("none", _)) => Blend::None,
        Some(("alpha", _)) => Blend::Alpha,
        Some(("premultiplied", _)) => Blend::Premultiplied,
        Some(("add", _)) => Blend::Add,
        Some((other, at)) => {
            report.error(
                "scene-value",
                at,
                format!("blend is `none`, `alpha`, `premultiplied` or `add`, not `{other}`"),
            );
            return None;
        }
    };
    let scale = match of.scale.as_ref().map(|s| (numbers(s.get_ref()), span(s))) {
        None => [1.0; 3],
        Some((Some(v), _)) if v.len() == 1 => [v[0]; 3],
        Some((Some(v), _)) if v.len() == 3 => [v[0], v[1], v[2]],
        Some((_, at)) => {
            report.error("scene-value", at, "scale is one number or three");
            return None;
        }
    };
    let specs: Vec<LightSpec> = light_specs.iter().map(|(s, _)| s.clone()).collect();
    // A light defined in the object's own file is already in its analysis.
    let canonical = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let own = canonical(&shader_path);
    let light_files: Vec<PathBuf> = light_files.iter().filter(|f| canonical(f) != own).cloned().collect();
    let (program, wgsl, plan, sources) = compile(
        &shader_path,
        of.surface.as_ref().map(|s| s.get_ref().as_str()),
        &specs,
        &light_files,
        report,
        span(&of.shader),
        buffers,
    )?;
    let reads = read_params(&program);
    let mut params: Vec<Option<Source>> = vec![None; program.params.len()];
    let names: Vec<&str> = program.params.iter().map(|(n, _, _)| n.as_str()).collect();
    for (key, value) in &of.params {
        let Some(index) = names.iter().position(|n| n == key) else {
            let best = rtsl_compiler::suggest::rank(
                key,
                names.iter().map(|n| rtsl_compiler::suggest::Candidate { name: n, fits: true }),
            );
            let hint = best.first().map_or(String::new(), |b| format!("; did you mean `{b}`?"));
            report.diagnostics.push(
                SceneDiagnostic::error(
                    "scene-parameter",
                    span(value),
                    format!("`{}` has no parameter `{key}`{hint}", program.shader),
                )
                .note(format!("parameters: {}", names.join(", "))),
            );
            continue;
        };
        if !reads.contains(&index) {
            report.diagnostics.push(SceneDiagnostic::warning(
                "scene-unused",
                span(value),
                format!("`{}` does not read `{key}` (with these lights), so this value is not used", program.shader),
            ));
            continue;
        }
        let (_, ty, level) = &program.params[index];
        params[index] = source(key, *ty, *level, value, textures, of.shape.get_ref() == "slices", report);
    }
    for &i in &reads {
        if params[i].is_none() && !of.params.contains_key(&program.params[i].0) {
            let (name, ty, level) = &program.params[i];
            report.diagnostics.push(
                SceneDiagnostic::error(
                    "scene-parameter",
                    span(&of.shader),
                    format!("`{}` reads `{name}` ({ty}), and the object gives it no value", program.shader),
                )
                .note(format!("add it under the object's `params`: {}", accepted(*ty, *level))),
            );
        }
    }
    let mut ranges = BTreeMap::new();
    for (key, r) in &of.ranges {
        let [lo, hi] = *r.get_ref();
        if !names.contains(&key.as_str()) {
            report.error("scene-parameter", span(r), format!("`{}` has no parameter `{key}` to range", program.shader));
        } else if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            report.error("scene-value", span(r), "a range is [low, high], finite, with low < high");
        } else {
            ranges.insert(key.clone(), [lo, hi]);
        }
    }
    // The light shaders' parameters the binding gave (checked by the binding).
    let light_params: Vec<Vec<Value>> =
        program.lights.iter().map(|l| l.params.iter().map(|(_, ty, v)| light_value(*ty, v)).collect()).collect();
    for (l, (spec, at)) in program.lights.iter().zip(light_specs) {
        let missing: Vec<&str> = l.params.iter().filter(|(_, _, v)| v.is_empty()).map(|(n, _, _)| n.as_str()).collect();
        if !missing.is_empty() {
            report.error(
                "scene-light",
                at.clone(),
                format!("light `{}` needs values for {}", spec.shader, missing.join(", ")),
            );
        }
    }
    let shape = match shape {
        Some(mut m) => {
            if of.flip_v == Some(true) {
                for uv in &mut m.uvs {
                    uv[1] = 1.0 - uv[1];
                }
            }
            Shape::Mesh(Arc::new(m))
        }
        None => {
            let count = match &of.slices {
                Some(s) if *s.get_ref() == 0 || *s.get_ref() > MAX_SLICES => {
                    report.error("scene-value", span(s), format!("slices must be 1 to {MAX_SLICES}"));
                    return None;
                }
                Some(s) => *s.get_ref(),
                None => 128,
            };
            let voxels = params
                .iter()
                .filter_map(|s| match s {
                    Some(Source::Texture(i)) if textures[*i].texture.dims == TexDim::D3 => {
                        Some(textures[*i].texture.width)
                    }
                    _ => None,
                })
                .next();
            if params.contains(&Some(Source::VoxelsPerSlice)) && voxels.is_none() {
                report.error(
                    "scene-parameter",
                    shape_at,
                    "`voxels_per_slice` needs a 3D texture among the object's parameters",
                );
            }
            Shape::Slices { count, voxels: voxels.unwrap_or(1) }
        }
    };
    let name = of.name.clone().unwrap_or_else(|| program.shader.clone());
    let depth_write = of.depth_write.unwrap_or(blend == Blend::None);
    let lights = reads_lights(&program);
    Some((
        Object {
            name,
            stages: Arc::new(rtsl_compiler::ir::eval::Stages::new(&program)),
            program: Arc::new(program),
            wgsl: Arc::new(wgsl),
            plan: Arc::new(plan),
            shape,
            translate: of.translate.unwrap_or([0.0; 3]),
            rotate: of.rotate.unwrap_or([0.0; 3]),
            scale,
            spin: of.spin.unwrap_or([0.0; 3]),
            params,
            ranges,
            light_params,
            blend,
            depth_write,
            sources: Some(sources),
        },
        lights,
    ))
}

pub(super) fn light_value(ty: Type, v: &[f64]) -> Value {
    Value::vector(v).unwrap_or_else(|| Value::zero(ty).unwrap_or(Value::scalar(0.0)))
}

pub(super) fn accepted(ty: Type, level: Level) -> String {
    match (ty, level) {
        (Type::Texref, _) => "the name of a texture of `[textures]`".into(),
        (_, Level::Vertex) => "a geometry stream: position, normal, tangent, binormal, uv or color".into(),
        (Type::Matrix4, _) => "16 numbers, row by row".into(),
        (Type::Matrix3, _) => "9 numbers, row by row".into(),
        (Type::Float(1) | Type::Clampf(1), _) => "a number, `time` or `voxels_per_slice`".into(),
        (t, _) => format!("{} numbers", t.float_size().unwrap_or(1)),
    }
}

pub(super) fn source(
    key: &str,
    ty: Type,
    level: Level,
    value: &Spanned<ParamValue>,
    textures: &[SceneTexture],
    slices: bool,
    report: &mut Report,
) -> Option<Source> {
    let at = span(value);
    let bad = |report: &mut Report| {
        report.error("scene-value", at.clone(), format!("`{key}` is a `{ty}`: give {}", accepted(ty, level)));
        None
    };
    match (ty, value.get_ref()) {
        (Type::Texref, ParamValue::Name(n)) => match textures.iter().position(|t| t.name == *n) {
            Some(i) => Some(Source::Texture(i)),
            None => {
                let names: Vec<&str> = textures.iter().map(|t| t.name.as_str()).collect();
                report.diagnostics.push(
                    SceneDiagnostic::error("scene-texture", at, format!("no texture `{n}`"))
                        .note(format!("textures: {}", if names.is_empty() { "none".into() } else { names.join(", ") })),
                );
                None
            }
        },
        (Type::Texref, _) => bad(report),
        (_, ParamValue::Name(n)) if level == Level::Vertex => match Stream::NAMES.iter().find(|(s, _)| s == n) {
            Some((_, s)) if ty.float_size().is_some() => Some(Source::Stream(*s)),
            _ => bad(report),
        },
        (Type::Float(1) | Type::Clampf(1), ParamValue::Name(n)) if n == "time" => Some(Source::Time),
        (Type::Float(1) | Type::Clampf(1), ParamValue::Name(n)) if n == "voxels_per_slice" && slices => {
            Some(Source::VoxelsPerSlice)
        }
        (_, ParamValue::Name(_)) => bad(report),
        (Type::Matrix4, v) => match numbers(v) {
            Some(xs) if xs.len() == 16 => {
                let r = |i: usize| [xs[4 * i], xs[4 * i + 1], xs[4 * i + 2], xs[4 * i + 3]];
                Some(Source::Value(Value::Matrix(Matrix::from_rows4([r(0), r(1), r(2), r(3)]))))
            }
            _ => bad(report),
        },
        (Type::Matrix3, v) => match numbers(v) {
            Some(xs) if xs.len() == 9 => {
                let r = |i: usize| [xs[3 * i], xs[3 * i + 1], xs[3 * i + 2]];
                Some(Source::Value(Value::Matrix(Matrix::from_rows3([r(0), r(1), r(2)]))))
            }
            _ => bad(report),
        },
        (Type::Float(n) | Type::Clampf(n), v) => match numbers(v) {
            Some(xs) if xs.len() == n as usize && xs.iter().all(|x| x.is_finite()) => {
                Value::vector(&xs).map(Source::Value)
            }
            _ => bad(report),
        },
        _ => bad(report),
    }
}
