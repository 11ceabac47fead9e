//! Scenes: what a picture is made of, resolved from a scene file (or from a
//! bare `.rtsl` file on the default scene) and checked before any GPU work.
//! Each object's shader is compiled with the scene's lights bound; each of
//! its parameters gets a source (a value, the time, a geometry stream, a
//! texture) and only parameters the compiled program reads need one.

mod buffers;
mod hazards;
mod objects;
pub mod schema;
mod textures;

pub use buffers::Buffers;
pub use hazards::input_range;
use objects::{compile, object, read_params};
pub use textures::TextureCache;
use textures::{estimated_texels, texture, texture_key};

use std::collections::BTreeSet;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use rtsl_compiler::backend::plan::Plan;
use rtsl_compiler::binding::LightSpec;
use rtsl_compiler::ir::eval::Stages;
use rtsl_compiler::ir::numerics::{Filter, Matrix, Sampler, Texture, Value, Wrap};
use rtsl_compiler::ir::{Level, Program, Type};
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

    /// Every problem as one line, `file:line: [code] message` (the window's
    /// overlay, the preview pane).
    pub fn lines(&self) -> Vec<String> {
        let line = |at: usize| self.text.as_bytes().iter().take(at).filter(|&&b| b == b'\n').count() + 1;
        let mut out: Vec<String> = self
            .diagnostics
            .iter()
            .map(|d| format!("{}:{}: [{}] {}", self.path.display(), line(d.span.start), d.code, d.message))
            .collect();
        for a in &self.shaders {
            for d in &a.diagnostics {
                let (l, _) = a.sources.line_col(d.primary.span);
                let file = a.sources.get(d.primary.span.file).path.display().to_string();
                out.push(format!("{file}:{l}: [{}] {}", d.code.as_str(), d.message));
            }
        }
        out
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
    /// The program cut by stage (made once: every frame draws with it).
    pub stages: Arc<Stages>,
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
    /// Slider ranges the scene gives, by parameter name.
    pub ranges: std::collections::BTreeMap<String, [f64; 2]>,
    /// Each bound light's parameter values, by index.
    pub light_params: Vec<Vec<Value>>,
    pub blend: Blend,
    pub depth_write: bool,
    /// The shader's sources, for naming lines (the inspector).
    pub sources: Option<Arc<rtsl_compiler::SourceMap>>,
}

/// A slider's range for a float parameter of type `ty` now at `v` when the
/// scene gives none: [0, 1] for a `clampf`, else from zero to twice the
/// value (at least 1), on the value's side.
pub fn slider_range(ty: Type, v: f64) -> [f64; 2] {
    if matches!(ty, Type::Clampf(_)) {
        return [0.0, 1.0];
    }
    let m = (2.0 * v.abs()).max(1.0);
    if v < 0.0 {
        [-m, 0.0]
    } else {
        [0.0, m]
    }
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
    /// `Some(side)`: filled each frame with the packed depth of what was
    /// drawn before the first object that reads it, `side` × `side` texels
    /// (`texture` is then a 1 × 1 stand-in: nothing is made at load).
    pub packed_depth: Option<u32>,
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

impl Scene {
    /// The objects (by index) that `object` names (every one when `None`)
    /// and whose program has parameter `name`: where a value set by name
    /// (a tool, the preview pane) goes.
    pub fn objects_with_param(&self, object: Option<&str>, name: &str) -> Vec<usize> {
        self.objects
            .iter()
            .enumerate()
            .filter(|(_, o)| object.is_none_or(|n| n == o.name))
            .filter(|(_, o)| o.program.params.iter().any(|(n, _, _)| n == name))
            .map(|(i, _)| i)
            .collect()
    }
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

/// `name` in the scene's directory, with `a/../` folded away (so messages
/// and the inspector say `examples/flame.rtsl`, not
/// `examples/scenes/../flame.rtsl`); an absolute `name` stays as it is.
/// Lexical: through a symbolic link, `link/..` is the link's own directory.
fn relative(dir: &Path, name: &str) -> PathBuf {
    let mut out = PathBuf::new();
    for c in dir.join(name).components() {
        match c {
            std::path::Component::ParentDir
                if matches!(out.components().next_back(), Some(std::path::Component::Normal(_))) =>
            {
                out.pop();
            }
            std::path::Component::CurDir => {}
            c => out.push(c),
        }
    }
    out
}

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

/// Loads a scene file; warnings come back with the scene.
pub fn load(path: &Path) -> Result<(Scene, Report), Report> {
    load_cached(path, &mut TextureCache::default(), &Buffers::default())
}

/// [`load`], taking unchanged textures from `cache` and leaving this
/// scene's in it, and reading shaders from `buffers` where they are.
pub fn load_cached(path: &Path, cache: &mut TextureCache, buffers: &Buffers) -> Result<(Scene, Report), Report> {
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
    let scene = resolve(file, &dir, &mut report, cache, buffers);
    match scene {
        Some(s) if report.errors() == 0 => Ok((s, report)),
        _ => Err(report),
    }
}

/// Whether `input` is a scene file (`.toml`) rather than a shader.
pub fn is_scene(input: &Path) -> bool {
    input.extension().is_some_and(|e| e == "toml")
}

/// What `rtsl render`, `rtsl preview` and a preview pane draw: a scene file,
/// or a shader (`surface`, when it has several) on the default scene.
pub fn load_input(
    input: &Path,
    surface: Option<&str>,
    cache: &mut TextureCache,
    buffers: &Buffers,
) -> Result<(Scene, Report), Report> {
    if is_scene(input) {
        load_cached(input, cache, buffers)
    } else {
        default_for(input, surface, buffers)
    }
}

/// The default scene for a bare `.rtsl` file: a unit sphere seen from
/// +z, the default headlight, every parameter the program reads at its
/// default (floats 1, matrices the identity, a parameter named `time` the
/// time, vertex parameters the texture coordinate) and every texture a
/// checker of 8 × 8 grey and white squares. The shader is read from
/// `buffers` where it is there.
pub fn default_for(shader: &Path, surface: Option<&str>, buffers: &Buffers) -> Result<(Scene, Report), Report> {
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
    let Some((program, wgsl, plan, sources)) = compile(shader, surface, &[], &[], &mut report, 0..0, buffers) else {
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
                    packed_depth: None,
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
        stages: Arc::new(Stages::new(&program)),
        program: Arc::new(program),
        wgsl: Arc::new(wgsl),
        plan: Arc::new(plan),
        shape: Shape::Mesh(Arc::new(Mesh::sphere([64, 32], false))),
        translate: [0.0; 3],
        rotate: [0.0; 3],
        scale: [1.0; 3],
        spin: [0.0; 3],
        params,
        ranges: Default::default(),
        light_params: vec![Vec::new()],
        blend: Blend::None,
        depth_write: true,
        sources: Some(sources),
    });
    Ok((scene, report))
}

fn span<T>(s: &Spanned<T>) -> Range<usize> {
    s.span()
}

/// Resolves the file's tables; problems go to `report`.
fn resolve(
    file: SceneFile,
    dir: &Path,
    report: &mut Report,
    cache: &mut TextureCache,
    buffers: &Buffers,
) -> Option<Scene> {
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
    let over = |report: &mut Report, at: Range<usize>| {
        let message = format!("the scene's textures pass {} MiB of texels", MAX_TEXELS >> 16);
        report.error("scene-value", at, message);
    };
    let mut texels = 0usize;
    for t in file.textures.values() {
        texels = texels.saturating_add(estimated_texels(t.get_ref()));
        if texels > MAX_TEXELS {
            over(report, span(t));
            return None;
        }
    }
    let mut texels = 0usize;
    for (name, t) in &file.textures {
        if texels > MAX_TEXELS {
            over(report, span(t));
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
    if let (Some(s), Some(t)) = (&file.samples, textures.iter().find(|t| t.packed_depth.is_some())) {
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
            let path = relative(dir, f.get_ref());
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
        if let Some((obj, reads)) = object(o, dir, &textures, &light_specs, &light_files, report, buffers) {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_paths_fold_parent_steps() {
        assert_eq!(relative(Path::new("examples/scenes"), "../flame.rtsl"), Path::new("examples/flame.rtsl"));
        assert_eq!(relative(Path::new("a"), "./b/../../../c"), Path::new("../c"));
        assert_eq!(relative(Path::new("a"), "/abs/x"), Path::new("/abs/x"));
        assert_eq!(relative(Path::new(""), "x.png"), Path::new("x.png"));
    }
}
