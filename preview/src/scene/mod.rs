//! Scenes: what a picture is made of, resolved from a scene file (or from a
//! bare `.rtsl` file on the default scene) and checked before any GPU work.
//! Each object's shader is compiled with the scene's lights bound; each of
//! its parameters gets a source (a value, the time, a geometry stream, a
//! texture) and only parameters the compiled program reads need one.

pub mod schema;

use std::collections::BTreeSet;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use rtsl_compiler::backend::plan::Plan;
use rtsl_compiler::backend::{emit, Target};
use rtsl_compiler::binding::LightSpec;
use rtsl_compiler::ir::builtin::TexDim;
use rtsl_compiler::ir::numerics::{Filter, Matrix, Sampler, Texture, Value, Wrap};
use rtsl_compiler::ir::{Input, Level, Op, Program, Type};
use rtsl_compiler::lower::LightBinding;
use rtsl_compiler::{Analysis, Severity};
use toml::Spanned;

use crate::math::{Mat4, Vec3};
use crate::mesh::Mesh;
use crate::texgen;
use schema::{ParamValue, SceneFile};

/// A problem with a scene, at a byte range of the scene file.
#[derive(Clone, Debug)]
pub struct SceneDiagnostic {
    pub severity: Severity,
    /// Stable: `scene-syntax`, `scene-schema`, `scene-value`, `scene-file`,
    /// `scene-shader`, `scene-parameter`, `scene-texture`, `scene-light`,
    /// `scene-unused`.
    pub code: &'static str,
    pub message: String,
    pub span: Range<usize>,
    pub notes: Vec<String>,
}

impl SceneDiagnostic {
    fn error(code: &'static str, span: Range<usize>, message: impl Into<String>) -> SceneDiagnostic {
        SceneDiagnostic { severity: Severity::Error, code, message: message.into(), span, notes: Vec::new() }
    }
    fn warning(code: &'static str, span: Range<usize>, message: impl Into<String>) -> SceneDiagnostic {
        SceneDiagnostic { severity: Severity::Warning, code, message: message.into(), span, notes: Vec::new() }
    }
    fn note(mut self, n: impl Into<String>) -> SceneDiagnostic {
        self.notes.push(n.into());
        self
    }
}

/// Everything loading found: scene diagnostics (spans into `text`) and the
/// analyses of shaders that did not compile (with their own diagnostics).
#[derive(Debug, Default)]
pub struct Report {
    pub path: PathBuf,
    pub text: String,
    pub diagnostics: Vec<SceneDiagnostic>,
    pub shaders: Vec<Analysis>,
}

impl Report {
    pub fn errors(&self) -> usize {
        self.diagnostics.iter().filter(|d| d.severity == Severity::Error).count()
            + self.shaders.iter().map(|a| a.errors().max(1)).sum::<usize>()
    }
    fn error(&mut self, code: &'static str, span: Range<usize>, message: impl Into<String>) {
        self.diagnostics.push(SceneDiagnostic::error(code, span, message));
    }
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum Blend {
    None,
    /// `src·a + dst·(1 − a)`.
    Alpha,
    /// `src + dst·(1 − a)`: colours already multiplied by alpha.
    Premultiplied,
    /// `src + dst`.
    Add,
}

/// Per-vertex data of the geometry.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Stream {
    /// `{x, y, z, 1}`, object space.
    Position,
    Normal,
    Tangent,
    Binormal,
    /// `{u, v, 0, 1}`.
    Uv,
    /// `{1, 1, 1, 1}`.
    Color,
}

impl Stream {
    const NAMES: [(&'static str, Stream); 6] = [
        ("position", Stream::Position),
        ("normal", Stream::Normal),
        ("tangent", Stream::Tangent),
        ("binormal", Stream::Binormal),
        ("uv", Stream::Uv),
        ("color", Stream::Color),
    ];
}

/// Where a parameter's value comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    Value(Value),
    /// The frame's time in seconds.
    Time,
    Stream(Stream),
    /// A texture of the scene, by index.
    Texture(usize),
    /// `voxelsPerSlice` of a sliced volume: the slices' spacing in voxels.
    VoxelsPerSlice,
}

#[derive(Clone, Debug)]
pub enum Shape {
    Mesh(Arc<Mesh>),
    /// View-aligned slices through the cube [-1, 1]³, back to front; the
    /// voxel count along a side is that of the volume texture read.
    Slices {
        count: u32,
        voxels: u32,
    },
}

#[derive(Clone, Debug)]
pub struct Object {
    pub name: String,
    pub program: Arc<Program>,
    pub wgsl: Arc<String>,
    pub plan: Arc<Plan>,
    pub shape: Shape,
    pub translate: Vec3,
    pub rotate: Vec3,
    pub scale: Vec3,
    pub spin: Vec3,
    /// By surface-shader parameter index; `None` for parameters the
    /// program does not read.
    pub params: Vec<Option<Source>>,
    /// Each bound light's parameter values, by index.
    pub light_params: Vec<Vec<Value>>,
    pub blend: Blend,
    pub depth_write: bool,
    /// The shader's sources, for naming lines (the inspector).
    pub sources: Option<Arc<rtsl_compiler::SourceMap>>,
}

impl Object {
    /// Sets parameter `name` to `value` for the next frames: what a slider
    /// does. The program is unchanged (its pipeline is reused); a primitive
    /// group value reaches the GPU through the host program and the uniforms.
    pub fn set_param(&mut self, name: &str, value: Value) -> Result<(), String> {
        let p = &self.program;
        let index = p.params.iter().position(|(n, _, _)| n == name).ok_or_else(|| {
            let names: Vec<&str> = p.params.iter().map(|(n, _, _)| n.as_str()).collect();
            format!("`{}` has no parameter `{name}` (parameters: {})", p.shader, names.join(", "))
        })?;
        let (_, ty, _) = &p.params[index];
        if self.params[index].is_none() {
            return Err(format!("`{}` does not read `{name}`", p.shader));
        }
        let fits = match (*ty, value.ty()) {
            (Type::Clampf(n), Type::Float(m)) => n == m,
            (Type::Texref, _) => false,
            (a, b) => a == b,
        };
        if !fits {
            return Err(format!("`{name}` is a `{ty}`, not a `{}`", value.ty()));
        }
        self.params[index] = Some(Source::Value(value));
        Ok(())
    }

    /// Object to world at time `t`.
    pub fn model(&self, t: f64) -> Mat4 {
        let r = [0, 1, 2].map(|i| self.rotate[i] + self.spin[i] * t);
        crate::math::object_transform(self.translate, r, self.scale)
    }
    /// The scene textures this object reads.
    pub fn textures(&self) -> impl Iterator<Item = usize> + '_ {
        self.params.iter().filter_map(|s| match s {
            Some(Source::Texture(i)) => Some(*i),
            _ => None,
        })
    }
}

#[derive(Clone, Debug)]
pub struct Camera {
    pub eye: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    pub fov: f64,
    pub near: f64,
    pub far: f64,
    pub orbit: f64,
}

impl Default for Camera {
    /// A unit object framed from +z: the camera of a scene without one.
    fn default() -> Camera {
        Camera {
            eye: [0.0, 0.0, 3.2],
            target: [0.0; 3],
            up: [0.0, 1.0, 0.0],
            fov: 40.0,
            near: 0.5,
            far: 20.0,
            orbit: 0.0,
        }
    }
}

impl Camera {
    /// World to eye at time `t`.
    pub fn view(&self, t: f64) -> Mat4 {
        let d = crate::math::sub(self.eye, self.target);
        let (s, c) = (self.orbit * t).to_radians().sin_cos();
        let eye = crate::math::add(self.target, [c * d[0] + s * d[2], d[1], -s * d[0] + c * d[2]]);
        crate::math::look_at(eye, self.target, self.up).unwrap_or(crate::math::IDENTITY)
    }
}

#[derive(Clone, Debug)]
pub struct SceneTexture {
    pub name: String,
    pub texture: Arc<Texture>,
    pub sampler: Sampler,
    /// Filled each frame with the packed depth of what was drawn before the
    /// first object that reads it.
    pub packed_depth: bool,
}

#[derive(Clone, Debug)]
pub struct SceneLight {
    pub shader: String,
    /// World space (w = 0: a direction); `None`: the headlight at the eye.
    pub position: Option<[f64; 4]>,
}

#[derive(Clone, Debug)]
pub struct Scene {
    pub size: [u32; 2],
    pub time: f64,
    pub background: [f64; 4],
    pub ambient: [f64; 4],
    pub samples: u32,
    pub camera: Camera,
    pub textures: Vec<SceneTexture>,
    pub lights: Vec<SceneLight>,
    pub objects: Vec<Object>,
}

/// The largest picture side and volume texture a scene may ask for.
pub const MAX_SIZE: u32 = 8192;
const MAX_TEXTURE: u32 = 4096;
const MAX_VOLUME: u32 = 256;
const MAX_SEGMENTS: u32 = 1024;
const MAX_SLICES: u32 = 2048;
/// All of a scene's textures together (16 bytes a texel: 1 GiB).
const MAX_TEXELS: usize = 64 << 20;
/// Scene files and OBJ files larger than this are refused.
const MAX_FILE: u64 = 64 << 20;

fn read_limited(path: &Path) -> Result<Vec<u8>, String> {
    let meta = std::fs::metadata(path).map_err(|e| e.to_string())?;
    if !meta.is_file() {
        return Err("not a regular file".into());
    }
    if meta.len() > MAX_FILE {
        return Err(format!("{} MiB; the limit is {} MiB", meta.len() >> 20, MAX_FILE >> 20));
    }
    std::fs::read(path).map_err(|e| e.to_string())
}

/// Textures kept between loads of a scene (the live preview reloads it on
/// every edit): a texture whose definition and file are unchanged comes back
/// as the same `Arc`, so it is neither made nor uploaded again.
#[derive(Default)]
pub struct TextureCache {
    kept: std::collections::HashMap<String, SceneTexture>,
}

/// What a texture is made from: its table's values (not their positions in
/// the file) and, for a file, its size and modification time.
fn texture_key(name: &str, tf: &schema::TextureFile, dir: &Path) -> String {
    let file = tf.file.as_ref().map(|f| {
        let path = dir.join(f.get_ref());
        let meta = std::fs::metadata(&path).ok().map(|m| (m.len(), m.modified().ok()));
        format!("{} {meta:?}", path.display())
    });
    let v = |s: &Option<Spanned<String>>| s.as_ref().map(|s| s.get_ref().clone());
    format!(
        "{name}|{:?}|{file:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}",
        v(&tf.generate),
        tf.layers,
        tf.size.as_ref().map(|s| *s.get_ref()),
        tf.seed,
        v(&tf.filter),
        v(&tf.wrap),
        tf.checks,
        tf.colors,
        tf.kd,
        tf.ks,
        tf.exponent,
        tf.iso
    )
}

/// Loads a scene file; warnings come back with the scene.
pub fn load(path: &Path) -> Result<(Scene, Report), Report> {
    load_cached(path, &mut TextureCache::default())
}

/// [`load`], taking unchanged textures from `cache` and leaving this
/// scene's in it.
pub fn load_cached(path: &Path, cache: &mut TextureCache) -> Result<(Scene, Report), Report> {
    let mut report = Report { path: path.to_path_buf(), ..Report::default() };
    match read_limited(path).and_then(|b| String::from_utf8(b).map_err(|_| "not UTF-8 text".to_string())) {
        Ok(text) => report.text = text,
        Err(e) => {
            report.error("scene-file", 0..0, format!("cannot read {}: {e}", path.display()));
            return Err(report);
        }
    }
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let file: SceneFile = match toml::from_str(&report.text) {
        Ok(f) => f,
        Err(e) => {
            let span = e.span().unwrap_or(0..0);
            let code = if e.message().contains("unknown field") || e.message().contains("missing field") {
                "scene-schema"
            } else {
                "scene-syntax"
            };
            report.error(code, span, e.message().trim().to_string());
            return Err(report);
        }
    };
    let scene = resolve(file, &dir, &mut report, cache);
    match scene {
        Some(s) if report.errors() == 0 => Ok((s, report)),
        _ => Err(report),
    }
}

/// The default scene for a bare `.rtsl` file: a unit sphere seen from
/// +z, the default headlight, every parameter the program reads at its
/// default (floats 1, matrices the identity, a parameter named `time` the
/// time, vertex parameters the texture coordinate) and every texture a
/// checker of 8 × 8 grey and white squares.
pub fn default_for(shader: &Path, surface: Option<&str>) -> Result<(Scene, Report), Report> {
    let mut report = Report { path: shader.to_path_buf(), ..Report::default() };
    let camera = Camera::default();
    let mut scene = Scene {
        size: [512, 512],
        time: 0.0,
        background: [0.0, 0.0, 0.0, 1.0],
        ambient: [0.2, 0.2, 0.2, 1.0],
        samples: 1,
        camera,
        textures: Vec::new(),
        lights: Vec::new(),
        objects: Vec::new(),
    };
    let Some((program, wgsl, plan, sources)) = compile(shader, surface, &[], &[], &mut report, 0..0) else {
        return Err(report);
    };
    let reads = read_params(&program);
    let mut params = Vec::new();
    for (i, (name, ty, level)) in program.params.iter().enumerate() {
        if !reads.contains(&i) {
            params.push(None);
            continue;
        }
        let source = match (ty, level) {
            (Type::Texref, _) => {
                let grey = [0.5, 0.5, 0.5, 1.0];
                let texture = Arc::new(texgen::checker(64, 8, grey, [1.0; 4]));
                scene.textures.push(SceneTexture {
                    name: name.clone(),
                    texture,
                    sampler: Sampler::new(Filter::Linear, Wrap::Repeat),
                    packed_depth: false,
                });
                Source::Texture(scene.textures.len() - 1)
            }
            (_, Level::Vertex) => Source::Stream(Stream::Uv),
            (Type::Float(1), _) if name == "time" => Source::Time,
            (Type::Matrix4, _) => Source::Value(Value::Matrix(Matrix::from_rows4(crate::math::IDENTITY))),
            (Type::Matrix3, _) => {
                Source::Value(Value::Matrix(Matrix::from_rows3(crate::math::upper3(&crate::math::IDENTITY))))
            }
            (Type::Bool, _) => Source::Value(Value::Bool(true)),
            (t, _) => Source::Value(
                Value::vector(&vec![1.0; t.float_size().unwrap_or(1) as usize]).unwrap_or(Value::scalar(1.0)),
            ),
        };
        params.push(Some(source));
    }
    scene.objects.push(Object {
        name: program.shader.clone(),
        program: Arc::new(program),
        wgsl: Arc::new(wgsl),
        plan: Arc::new(plan),
        shape: Shape::Mesh(Arc::new(Mesh::sphere([64, 32], false))),
        translate: [0.0; 3],
        rotate: [0.0; 3],
        scale: [1.0; 3],
        spin: [0.0; 3],
        params,
        light_params: vec![Vec::new()],
        blend: Blend::None,
        depth_write: true,
        sources: Some(sources),
    });
    Ok((scene, report))
}

/// The surface-shader parameters a program reads.
fn read_params(p: &Program) -> BTreeSet<usize> {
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
fn reads_lights(p: &Program) -> bool {
    let live = p.live();
    p.nodes
        .iter()
        .zip(&live)
        .any(|(n, &l)| l && matches!(n.op, Op::Input(Input::LightPosition(_) | Input::LightParam { .. })))
}

/// A compiled shader: the program, its WGSL and plan, its sources.
type Compiled = (Program, String, Plan, Arc<rtsl_compiler::SourceMap>);

/// Analyses, binds and lowers one shader file; failures go to `report`.
fn compile(
    shader: &Path,
    surface: Option<&str>,
    lights: &[LightSpec],
    light_files: &[PathBuf],
    report: &mut Report,
    at: Range<usize>,
) -> Option<Compiled> {
    let text = match read_limited(shader).and_then(|b| String::from_utf8(b).map_err(|_| "not UTF-8 text".to_string())) {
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
    let loader = rtsl_compiler::ProjectLoader::new(roots, false);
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

fn span<T>(s: &Spanned<T>) -> Range<usize> {
    s.span()
}

/// Resolves the file's tables; problems go to `report`.
fn resolve(file: SceneFile, dir: &Path, report: &mut Report, cache: &mut TextureCache) -> Option<Scene> {
    if file.schema.get_ref() != schema::SCHEMA {
        report.diagnostics.push(
            SceneDiagnostic::error(
                "scene-schema",
                span(&file.schema),
                format!("unknown schema `{}`", file.schema.get_ref()),
            )
            .note(format!("this version reads `{}`", schema::SCHEMA)),
        );
        return None;
    }
    let size = match &file.size {
        Some(s) if s.get_ref().iter().any(|&x| x == 0 || x > MAX_SIZE) => {
            report.error("scene-value", span(s), format!("each side must be 1 to {MAX_SIZE} pixels"));
            [512, 512]
        }
        Some(s) => *s.get_ref(),
        None => [512, 512],
    };
    let samples = match &file.samples {
        Some(s) if ![1, 4].contains(s.get_ref()) => {
            report.error("scene-value", span(s), "samples must be 1 or 4");
            1
        }
        Some(s) => *s.get_ref(),
        None => 1,
    };
    let camera = match &file.camera {
        Some(c) => {
            let positive = |v: &Option<Spanned<f64>>, default: f64, what: &str, report: &mut Report| match v {
                Some(x) if !(x.get_ref().is_finite() && *x.get_ref() > 0.0) => {
                    report.error("scene-value", span(x), format!("the camera's {what} must be positive"));
                    default
                }
                Some(x) => *x.get_ref(),
                None => default,
            };
            let fov = positive(&c.fov, 40.0, "field of view", report);
            if let Some(f) = c.fov.as_ref().filter(|f| *f.get_ref() >= 179.0) {
                report.error("scene-value", span(f), "the field of view must be under 179 degrees");
            }
            let near = positive(&c.near, 0.1, "near distance", report);
            let far = positive(&c.far, 100.0, "far distance", report);
            if far <= near {
                let at = c.far.as_ref().map(span).unwrap_or(0..0);
                report.error("scene-value", at, format!("the far distance ({far}) must exceed the near one ({near})"));
            }
            let cam = Camera {
                eye: c.eye,
                target: c.target.unwrap_or([0.0; 3]),
                up: c.up.unwrap_or([0.0, 1.0, 0.0]),
                fov,
                near,
                far,
                orbit: c.orbit.unwrap_or(0.0),
            };
            if crate::math::look_at(cam.eye, cam.target, cam.up).is_none() {
                report.error(
                    "scene-value",
                    0..0,
                    "the camera's eye, target and up do not make a view (eye = target, or up along the view)",
                );
            }
            cam
        }
        None => Camera::default(),
    };
    let mut textures = Vec::new();
    let mut texture_spans = Vec::new();
    let mut keys = BTreeSet::new();
    // Generated textures' sizes are known before any is made: refuse a
    // scene whose textures would not fit before allocating them.
    let mut texels = 0usize;
    for t in file.textures.values() {
        texels = texels.saturating_add(estimated_texels(t.get_ref()));
        if texels > MAX_TEXELS {
            report.error(
                "scene-value",
                span(t),
                format!("the scene's textures pass {} MiB of texels", MAX_TEXELS >> 16),
            );
            return None;
        }
    }
    let mut texels = 0usize;
    for (name, t) in &file.textures {
        if texels > MAX_TEXELS {
            report.error(
                "scene-value",
                span(t),
                format!("the scene's textures pass {} MiB of texels", MAX_TEXELS >> 16),
            );
            return None;
        }
        let key = texture_key(name, t.get_ref(), dir);
        let tex = match cache.kept.get(&key) {
            Some(tex) => Some(tex.clone()),
            None => texture(name, t, dir, report),
        };
        if let Some(tex) = tex {
            texels += tex.texture.texels.len();
            cache.kept.insert(key.clone(), tex.clone());
            keys.insert(key);
            textures.push(tex);
            texture_spans.push(span(t));
        }
    }
    cache.kept.retain(|k, _| keys.contains(k));
    if let (Some(s), Some(t)) = (&file.samples, textures.iter().find(|t| t.packed_depth)) {
        if *s.get_ref() > 1 {
            report.error(
                "scene-value",
                span(s),
                format!("texture `{}` is a packed depth, which needs `samples = 1`", t.name),
            );
        }
    }
    // Lights: resolved per object (each object's program binds them all).
    let mut lights = Vec::new();
    let mut light_specs = Vec::new();
    let mut light_files = Vec::new();
    for l in &file.lights {
        let lf = l.get_ref();
        let mut values = Vec::new();
        for (k, v) in &lf.params {
            match v.get_ref() {
                ParamValue::Number(x) => values.push((k.clone(), vec![*x])),
                ParamValue::Numbers(xs) => values.push((k.clone(), xs.clone())),
                ParamValue::Name(n) => {
                    report.error("scene-value", span(v), format!("light parameter `{k}` takes numbers, not `{n}`"))
                }
            }
        }
        if let Some(f) = &lf.file {
            let path = dir.join(f.get_ref());
            if !path.is_file() {
                report.error("scene-file", span(f), format!("no light file {}", path.display()));
            } else if !light_files.contains(&path) {
                light_files.push(path);
            }
        }
        light_specs.push((LightSpec::new(lf.shader.get_ref().clone(), lf.position, values), span(&lf.shader)));
        lights.push(SceneLight { shader: lf.shader.get_ref().clone(), position: lf.position });
    }
    if file.objects.is_empty() {
        report.error("scene-schema", 0..0, "the scene has no `[[object]]`");
    }
    let mut objects = Vec::new();
    let mut used_textures = BTreeSet::new();
    let mut lights_read = false;
    for o in &file.objects {
        let before = report.errors();
        if let Some((obj, reads)) = object(o, dir, &textures, &light_specs, &light_files, report) {
            used_textures.extend(obj.textures());
            lights_read |= reads;
            objects.push(obj);
        } else if report.errors() == before {
            report.error("scene-schema", span(o), "this object cannot be drawn");
        }
    }
    for (i, t) in textures.iter().enumerate() {
        if !used_textures.contains(&i) && report.errors() == 0 {
            report.diagnostics.push(SceneDiagnostic::warning(
                "scene-unused",
                texture_spans[i].clone(),
                format!("no object reads texture `{}`", t.name),
            ));
        }
    }
    if !lights_read && report.errors() == 0 {
        for l in &file.lights {
            report.diagnostics.push(
                SceneDiagnostic::warning(
                    "scene-unused",
                    span(l),
                    format!("no object's shader reads light `{}`", l.get_ref().shader.get_ref()),
                )
                .note("a light is bound to every object; these shaders do not use `L`, `Cl` or other per-light values"),
            );
        }
    }
    if report.errors() > 0 {
        return None;
    }
    Some(Scene {
        size,
        time: file.time.unwrap_or(0.0),
        background: file.background.unwrap_or([0.0, 0.0, 0.0, 1.0]),
        ambient: file.ambient.unwrap_or([0.2, 0.2, 0.2, 1.0]),
        samples,
        camera,
        textures,
        lights,
        objects,
    })
}

/// The texels a generated texture will have (0 for a file: known once read).
fn estimated_texels(tf: &schema::TextureFile) -> usize {
    let generate = tf.generate.as_ref().map(|g| g.get_ref().as_str());
    let default = match generate {
        Some("star") => 256,
        Some("anisotropic") => 128,
        Some("packed_depth") => 1024,
        Some(_) => 64,
        None => return 0,
    };
    let n = tf.size.as_ref().map_or(default, |s| *s.get_ref()) as usize;
    match generate {
        Some("marschner_lobb" | "marschner_lobb_gradient") => n.saturating_mul(n).saturating_mul(n),
        _ => n.saturating_mul(n),
    }
}

fn texture(name: &str, t: &Spanned<schema::TextureFile>, dir: &Path, report: &mut Report) -> Option<SceneTexture> {
    let tf = t.get_ref();
    let at = span(t);
    let size = |default: u32, max: u32, report: &mut Report| match &tf.size {
        Some(s) if *s.get_ref() == 0 || *s.get_ref() > max => {
            report.error("scene-value", span(s), format!("texture size must be 1 to {max}"));
            None
        }
        Some(s) => Some(*s.get_ref()),
        None => Some(default),
    };
    let seed = tf.seed.unwrap_or(1);
    let (texture, packed_depth, default_filter) = match (&tf.generate, &tf.file) {
        (Some(_), Some(f)) => {
            report.error("scene-schema", span(f), "a texture is either generated or read from a file, not both");
            return None;
        }
        (None, None) => {
            report.error("scene-schema", at, format!("texture `{name}` needs `generate` or `file`"));
            return None;
        }
        (None, Some(f)) => {
            let path = dir.join(f.get_ref());
            let bytes = match read_limited(&path) {
                Ok(b) => b,
                Err(e) => {
                    report.error("scene-file", span(f), format!("cannot read {}: {e}", path.display()));
                    return None;
                }
            };
            match texgen::png(&bytes, tf.layers.unwrap_or(1)) {
                Ok(t) => (t, false, Filter::Linear),
                Err(e) => {
                    report.error("scene-file", span(f), format!("{}: {e}", path.display()));
                    return None;
                }
            }
        }
        (Some(g), None) => {
            let colors = tf.colors.map(|c| c.map(|c| c.map(|x| x as f32)));
            let t = match g.get_ref().as_str() {
                "noise" => (texgen::noise(size(64, MAX_TEXTURE, report)?, seed), Filter::Linear),
                "permutation" => (texgen::permutation(size(64, MAX_TEXTURE, report)?, seed), Filter::Nearest),
                "star" => (texgen::star(size(256, MAX_TEXTURE, report)?), Filter::Linear),
                "checker" => {
                    let [a, b] = colors.unwrap_or([[0.5, 0.5, 0.5, 1.0], [1.0; 4]]);
                    (texgen::checker(size(64, MAX_TEXTURE, report)?, tf.checks.unwrap_or(8), a, b), Filter::Nearest)
                }
                "anisotropic" => {
                    let (kd, ks, n) = (tf.kd.unwrap_or(0.6), tf.ks.unwrap_or(0.5), tf.exponent.unwrap_or(32.0));
                    (texgen::anisotropic(size(128, MAX_TEXTURE, report)?, kd, ks, n), Filter::Linear)
                }
                "marschner_lobb" => (texgen::marschner_lobb_density(size(64, MAX_VOLUME, report)?), Filter::Linear),
                "marschner_lobb_gradient" => {
                    (texgen::marschner_lobb_gradient(size(64, MAX_VOLUME, report)?), Filter::Linear)
                }
                "transfer" => (texgen::transfer(size(64, MAX_TEXTURE, report)?, tf.iso.unwrap_or(0.5)), Filter::Linear),
                "packed_depth" => {
                    let n = size(1024, MAX_TEXTURE, report)?;
                    if !sampler_keys_absent(tf, name, report) {
                        return None;
                    }
                    // The far plane until a frame packs what it drew.
                    let far = texgen::pack_depth(1.0);
                    let tex = Texture::new_2d(n, n, vec![far; (n * n) as usize]).ok()?;
                    return Some(SceneTexture {
                        name: name.to_string(),
                        texture: Arc::new(tex),
                        sampler: Sampler::new(Filter::Nearest, Wrap::ClampToEdge),
                        packed_depth: true,
                    });
                }
                other => {
                    report.diagnostics.push(
                        SceneDiagnostic::error("scene-value", span(g), format!("no texture generator `{other}`")).note(
                            "generators: noise, permutation, star, checker, anisotropic, marschner_lobb, \
                             marschner_lobb_gradient, transfer, packed_depth",
                        ),
                    );
                    return None;
                }
            };
            (t.0, false, t.1)
        }
    };
    let filter = match tf.filter.as_ref().map(|f| (f.get_ref().as_str(), span(f))) {
        None => default_filter,
        Some(("linear", _)) => Filter::Linear,
        Some(("nearest", _)) => Filter::Nearest,
        Some((other, at)) => {
            report.error("scene-value", at, format!("filter is `linear` or `nearest`, not `{other}`"));
            return None;
        }
    };
    let wrap = match tf.wrap.as_ref().map(|f| (f.get_ref().as_str(), span(f))) {
        None | Some(("repeat", _)) => Wrap::Repeat,
        Some(("clamp", _)) => Wrap::ClampToEdge,
        Some(("mirror", _)) => Wrap::MirroredRepeat,
        Some((other, at)) => {
            report.error("scene-value", at, format!("wrap is `repeat`, `clamp` or `mirror`, not `{other}`"));
            return None;
        }
    };
    Some(SceneTexture {
        name: name.to_string(),
        texture: Arc::new(texture),
        sampler: Sampler::new(filter, wrap),
        packed_depth,
    })
}

/// A packed depth is read texel for pixel: point-sampled and clamped.
fn sampler_keys_absent(tf: &schema::TextureFile, name: &str, report: &mut Report) -> bool {
    for s in [&tf.filter, &tf.wrap].into_iter().flatten() {
        report.error("scene-schema", span(s), format!("`{name}` is a packed depth: it is point-sampled and clamped"));
    }
    tf.filter.is_none() && tf.wrap.is_none()
}

fn numbers(v: &ParamValue) -> Option<Vec<f64>> {
    match v {
        ParamValue::Number(x) => Some(vec![*x]),
        ParamValue::Numbers(xs) => Some(xs.clone()),
        ParamValue::Name(_) => None,
    }
}

/// One object; with whether its program reads the lights.
fn object(
    o: &Spanned<schema::ObjectFile>,
    dir: &Path,
    textures: &[SceneTexture],
    light_specs: &[(LightSpec, Range<usize>)],
    light_files: &[PathBuf],
    report: &mut Report,
) -> Option<(Object, bool)> {
    let of = o.get_ref();
    let shader_path = dir.join(of.shader.get_ref());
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
            let path = dir.join(f.get_ref());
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
            program: Arc::new(program),
            wgsl: Arc::new(wgsl),
            plan: Arc::new(plan),
            shape,
            translate: of.translate.unwrap_or([0.0; 3]),
            rotate: of.rotate.unwrap_or([0.0; 3]),
            scale,
            spin: of.spin.unwrap_or([0.0; 3]),
            params,
            light_params,
            blend,
            depth_write,
            sources: Some(sources),
        },
        lights,
    ))
}

fn light_value(ty: Type, v: &[f64]) -> Value {
    Value::vector(v).unwrap_or_else(|| Value::zero(ty).unwrap_or(Value::scalar(0.0)))
}

fn accepted(ty: Type, level: Level) -> String {
    match (ty, level) {
        (Type::Texref, _) => "the name of a texture of `[textures]`".into(),
        (_, Level::Vertex) => "a geometry stream: position, normal, tangent, binormal, uv or color".into(),
        (Type::Matrix4, _) => "16 numbers, row by row".into(),
        (Type::Matrix3, _) => "9 numbers, row by row".into(),
        (Type::Float(1) | Type::Clampf(1), _) => "a number, `time` or `voxels_per_slice`".into(),
        (t, _) => format!("{} numbers", t.float_size().unwrap_or(1)),
    }
}

fn source(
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
