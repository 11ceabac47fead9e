//! Differential testing: random well-typed RTSL programs (a surface shader,
//! helper functions, 0–3 bound light shaders, some of which sample textures,
//! every built-in, constructors, indices, `select`, textures filtered
//! nearest or linearly, matrices, perlight values and `integrate`),
//! each of which must check clean, lower to a valid IR, validate in every
//! peer tool (naga, glslangValidator, Mesa for ARB, the NV checker; an
//! assembly target may only refuse with `Unsupported`), and agree across
//! executions: the source-level reference evaluator
//! (`rtsl_compiler::reference`) and the IR interpreter give the same colour,
//! bit for bit in f64, at several input points.
//!
//! `RTSL_DIFF_PROGRAMS` (default 500) and `RTSL_DIFF_SEED` (default 1) set
//! the batch. The GPU oracle (`the_gpu_agrees_with_the_f32_reference`, over
//! `RTSL_GPU_PROGRAMS`, default 500, of the same generator) runs the WGSL of
//! each program through wgpu and its ARB programs through Mesa, textures
//! bound (see [`gpu_program`]). A failing program, for either oracle, is
//! shrunk (statements dropped while it still fails) and printed; keep it as
//! a regression file in `tests/fixtures/differential/`, which both run.

use std::collections::HashMap;
use std::fmt::Write;

use rtsl_compiler::backend::arb::{emit_arb, ArbCounts};
use rtsl_compiler::backend::nv::{check_nv, emit_nv};
use rtsl_compiler::backend::plan::plan;
use rtsl_compiler::backend::{emit, ErrorKind, Target};
use rtsl_compiler::ir::builtin::{FreqRule, TexDim, BUILTINS};
use rtsl_compiler::ir::eval::{color, Inputs};
use rtsl_compiler::ir::numerics::{construct, Filter, FragmentInputs, Precision, Sampler, Texture, Value};
use rtsl_compiler::ir::{Builtin, Predefined, Type};
use rtsl_compiler::lower::LightBinding;
use rtsl_compiler::syntax::ast::FnKind;
use rtsl_tests::on_the_pixel;
use rtsl_tests::peers::{gl, glsl_check_all, GL_FRAGMENT_PROGRAM_ARB, GL_VERTEX_PROGRAM_ARB, MESA_PACKAGES};
use rtsl_tests::signature_instances;

/// The shared seedable generator, with what drawing programs needs.
struct Rng(rtsl_preview::rng::Rng);

impl Rng {
    fn new(seed: u64) -> Rng {
        Rng(rtsl_preview::rng::Rng::new(seed))
    }
    fn below(&mut self, n: usize) -> usize {
        self.0.below(n)
    }
    fn chance(&mut self, percent: usize) -> bool {
        self.below(100) < percent
    }
    fn pick<'a, T>(&mut self, xs: &'a [T]) -> &'a T {
        &xs[self.below(xs.len())]
    }
    /// A value in [-2, 2] on a 1/8 grid (exact in every precision).
    fn unit(&mut self) -> f64 {
        (self.below(33) as f64 - 16.0) / 8.0
    }
}

/// What a generated expression needs: per fragment (a lookup, a
/// derivative, `xyz_screen`) or per light.
#[derive(Copy, Clone, Default)]
struct Flags {
    frag: bool,
    perlight: bool,
}

impl Flags {
    fn or(self, o: Flags) -> Flags {
        Flags { frag: self.frag || o.frag, perlight: self.perlight || o.perlight }
    }
}

struct Var {
    name: String,
    ty: Type,
    flags: Flags,
}

/// Where an expression is written: the names it may read.
struct Scope {
    vars: Vec<Var>,
    /// Inside `integrate(...)`: per-light values are allowed.
    perlight_ok: bool,
    /// A surface body with lights bound: `integrate` may appear.
    surface: bool,
    /// The 2D, 3D and cube texrefs in scope, if any.
    texture: Option<[&'static str; 3]>,
}

const LITERALS: &[&str] = &["0", "1", "2", "0.5", "-1.5", "3", "0.25", "-2", "1.25", "4"];

/// Built-in instances: (built-in, argument types, result type).
fn instances() -> Vec<(Builtin, Vec<Type>, Type)> {
    let mut out = Vec::new();
    for def in BUILTINS {
        if def.freq == FreqRule::Integrate {
            continue;
        }
        for sig in def.id.signatures() {
            for args in signature_instances(&sig.params) {
                if let Some(ret) = def.id.result(&args) {
                    out.push((def.id, args, ret));
                }
            }
        }
    }
    out
}

struct Gen<'a> {
    rng: Rng,
    calls: &'a [(Builtin, Vec<Type>, Type)],
    /// Helper functions: name, parameter types, result type.
    helpers: Vec<(String, Vec<Type>, Type)>,
}

impl Gen<'_> {
    fn literal(&mut self, ty: Type) -> String {
        match ty {
            Type::Float(1) => self.rng.pick(LITERALS).to_string(),
            Type::Float(n) => {
                format!("{{{}}}", (0..n).map(|_| *self.rng.pick(LITERALS)).collect::<Vec<_>>().join(", "))
            }
            Type::Bool => if self.rng.chance(50) { "true" } else { "false" }.into(),
            Type::Matrix3 | Type::Matrix4 => {
                let k = ty.matrix_size().unwrap_or(3);
                let rows: Vec<String> = (0..k)
                    .map(|_| format!("{{{}}}", (0..k).map(|_| *self.rng.pick(LITERALS)).collect::<Vec<_>>().join(", ")))
                    .collect();
                format!("{{{}}}", rows.join(", "))
            }
            other => panic!("no literal of {other}"),
        }
    }

    fn var(&mut self, ty: Type, s: &Scope) -> Option<(String, Flags)> {
        let fits: Vec<&Var> = s.vars.iter().filter(|v| v.ty == ty && (s.perlight_ok || !v.flags.perlight)).collect();
        if fits.is_empty() {
            return None;
        }
        let v = fits[self.rng.below(fits.len())];
        Some((v.name.clone(), v.flags))
    }

    /// An expression of type `ty`, at most `depth` levels deep.
    fn expr(&mut self, ty: Type, depth: usize, s: &mut Scope) -> (String, Flags) {
        // Leaves: mostly the shader's inputs, so that most of the program
        // runs on the GPU rather than folding away; matrices stay shallow.
        let matrix = ty.matrix_size().is_some();
        if depth == 0 || self.rng.chance(if matrix { 60 } else { 25 }) {
            if !self.rng.chance(15) {
                if let Some(v) = self.var(ty, s) {
                    return v;
                }
            }
            if !matrix || self.rng.chance(50) {
                return (self.literal(ty), Flags::default());
            }
        }
        let d = depth.saturating_sub(1);
        for _ in 0..8 {
            let choice = self.rng.below(10);
            let out = match (choice, ty) {
                (0, Type::Float(_) | Type::Matrix3 | Type::Matrix4) => {
                    let op = *self.rng.pick(&["+", "-", "*", "/"]);
                    let scalar = ty.float_size().is_some() && self.rng.chance(30);
                    let (a, fa) = self.expr(ty, d, s);
                    let (b, fb) = self.expr(if scalar { Type::Float(1) } else { ty }, d, s);
                    if op == "/" && ty.matrix_size().is_some() {
                        continue;
                    }
                    Some((format!("({a} {op} {b})"), fa.or(fb)))
                }
                (1, Type::Float(n)) if n > 1 || self.rng.chance(50) => {
                    // A matrix times a vector.
                    if n == 3 || n == 4 {
                        let m = if n == 3 { Type::Matrix3 } else { Type::Matrix4 };
                        let (a, fa) = self.expr(m, d, s);
                        let (b, fb) = self.expr(ty, d, s);
                        Some((format!("({a} * {b})"), fa.or(fb)))
                    } else {
                        let (a, f) = self.expr(ty, d, s);
                        Some((format!("-{a}"), f))
                    }
                }
                (2..=4, _) => self.call(ty, d, s),
                (5, Type::Float(1)) => {
                    let n = 2 + self.rng.below(3) as u8;
                    let (v, f) = self.expr(Type::Float(n), d, s);
                    Some((format!("{v}[{}]", self.rng.below(n as usize)), f))
                }
                (5, Type::Float(n)) if n >= 3 && self.rng.chance(30) => {
                    let m = if n == 3 { Type::Matrix3 } else { Type::Matrix4 };
                    let (v, f) = self.expr(m, d, s);
                    Some((format!("{v}[{}]", self.rng.below(n as usize)), f))
                }
                (6, Type::Float(n)) if n >= 2 => {
                    let split = 1 + self.rng.below(n as usize - 1) as u8;
                    let (a, fa) = self.expr(Type::Float(split), d, s);
                    let (b, fb) = self.expr(Type::Float(n - split), d, s);
                    // `{{1, 2}, {3, 4}}` would read as matrix rows: parenthesise.
                    let part = |x: String| if x.starts_with('{') { format!("({x})") } else { x };
                    Some((format!("{{{}, {}}}", part(a), part(b)), fa.or(fb)))
                }
                (6, Type::Matrix3 | Type::Matrix4) => {
                    let k = ty.matrix_size().unwrap_or(3);
                    let mut f = Flags::default();
                    let rows: Vec<String> = (0..k)
                        .map(|_| {
                            let (r, fr) = self.expr(Type::Float(k), d, s);
                            f = f.or(fr);
                            // `{(row)}`: a brace of one vector, whatever the row's syntax.
                            format!("{{({r})}}")
                        })
                        .collect();
                    // A row is a brace list of a float vector: `{{v}}` reads as one.
                    Some((format!("{{{}}}", rows.join(", ")), f))
                }
                (7, _) if ty != Type::Texref => {
                    let (c, fc) = self.expr(Type::Bool, d, s);
                    let (a, fa) = self.expr(ty, d, s);
                    let (b, fb) = self.expr(ty, d, s);
                    Some((format!("select({c}, {a}, {b})"), fc.or(fa).or(fb)))
                }
                (8, Type::Float(_) | Type::Matrix3 | Type::Matrix4) if s.surface && !s.perlight_ok => {
                    s.perlight_ok = true;
                    let (a, f) = self.expr(ty, d, s);
                    s.perlight_ok = false;
                    // `integrate` needs a per-light value, which the flags
                    // cannot promise (a helper may drop an argument): weight by one.
                    let a = format!("({a} * Sdist)");
                    Some((format!("integrate({a})"), Flags { frag: f.frag, perlight: false }))
                }
                (8, Type::Bool) => {
                    let op = *self.rng.pick(&["<", "<=", ">", ">=", "==", "!="]);
                    let (a, fa) = self.expr(Type::Float(1), d, s);
                    let (b, fb) = self.expr(Type::Float(1), d, s);
                    Some((format!("({a} {op} {b})"), fa.or(fb)))
                }
                (9, Type::Bool) => {
                    let op = *self.rng.pick(&["&&", "||"]);
                    let (a, fa) = self.expr(Type::Bool, d, s);
                    let (b, fb) = self.expr(Type::Bool, d, s);
                    Some((
                        if self.rng.chance(20) { format!("!({a} {op} {b})") } else { format!("({a} {op} {b})") },
                        fa.or(fb),
                    ))
                }
                (9, _) => self.helper_call(ty, d, s),
                _ => None,
            };
            if let Some(o) = out {
                return o;
            }
        }
        (self.literal(ty), Flags::default())
    }

    fn call(&mut self, ty: Type, d: usize, s: &mut Scope) -> Option<(String, Flags)> {
        let fits: Vec<&(Builtin, Vec<Type>, Type)> = self
            .calls
            .iter()
            .filter(|(b, args, ret)| {
                *ret == ty
                    && (s.texture.is_some() || !args.contains(&Type::Texref))
                    && (s.surface || b.freq() != FreqRule::Fragment)
            })
            .collect();
        if fits.is_empty() {
            return None;
        }
        let (b, args, _) = fits[self.rng.below(fits.len())].clone();
        let mut flags = Flags { frag: b.freq() == FreqRule::Fragment, perlight: false };
        let mut parts = Vec::new();
        for t in args {
            if t == Type::Texref {
                let [d2, d3, cube] = s.texture.unwrap_or_default();
                parts.push(
                    match b.tex() {
                        Some(TexDim::D3) => d3,
                        Some(TexDim::Cube) => cube,
                        _ => d2,
                    }
                    .to_string(),
                );
                continue;
            }
            let (a, f) = self.expr(t, d, s);
            flags = flags.or(f);
            parts.push(a);
        }
        Some((format!("{}({})", b.name(), parts.join(", ")), flags))
    }

    fn helper_call(&mut self, ty: Type, d: usize, s: &mut Scope) -> Option<(String, Flags)> {
        let fits: Vec<(String, Vec<Type>)> =
            self.helpers.iter().filter(|(_, _, r)| *r == ty).map(|(n, p, _)| (n.clone(), p.clone())).collect();
        if fits.is_empty() {
            return None;
        }
        let (name, params) = fits[self.rng.below(fits.len())].clone();
        let mut flags = Flags::default();
        let args: Vec<String> = params
            .iter()
            .map(|&t| {
                let (a, f) = self.expr(t, d, s);
                flags = flags.or(f);
                a
            })
            .collect();
        Some((format!("{name}({})", args.join(", ")), flags))
    }

    fn ty(&mut self) -> Type {
        *self.rng.pick(&[
            Type::Float(1),
            Type::Float(1),
            Type::Float(2),
            Type::Float(3),
            Type::Float(3),
            Type::Float(4),
            Type::Float(4),
            Type::Bool,
        ])
    }

    /// A whole file: helpers, light shaders, one surface shader `s`.
    fn program(&mut self, lights: usize) -> String {
        let mut src = String::new();
        for h in 0..self.rng.below(3) {
            let params: Vec<Type> = (0..1 + self.rng.below(2)).map(|_| self.ty()).collect();
            let ret = *self.rng.pick(&[Type::Float(1), Type::Float(3), Type::Float(4)]);
            let mut scope = Scope { vars: Vec::new(), perlight_ok: false, surface: false, texture: None };
            let decl: Vec<String> = params
                .iter()
                .enumerate()
                .map(|(i, t)| {
                    scope.vars.push(Var { name: format!("a{i}"), ty: *t, flags: Flags::default() });
                    format!("{} a{i}", t.name())
                })
                .collect();
            let (body, _) = self.expr(ret, 3, &mut scope);
            writeln!(src, "{} h{h}({}) {{\n    return {body};\n}}", ret.name(), decl.join(", ")).ok();
            self.helpers.push((format!("h{h}"), params, ret));
        }
        // A light shader that samples makes `Cl` per fragment.
        let mut cl_frag = false;
        for l in 0..lights {
            let textured = self.rng.chance(30);
            cl_frag |= textured;
            let mut scope = Scope {
                vars: vec![
                    Var { name: "lc".into(), ty: Type::Float(4), flags: Flags::default() },
                    Var { name: "lk".into(), ty: Type::Float(1), flags: Flags::default() },
                    Var { name: "L".into(), ty: Type::Float(3), flags: Flags::default() },
                    Var { name: "Sdist".into(), ty: Type::Float(1), flags: Flags::default() },
                    Var { name: "N".into(), ty: Type::Float(3), flags: Flags::default() },
                ],
                perlight_ok: false,
                surface: false,
                texture: textured.then_some(["ltex", "lvol", "lenv"]),
            };
            let (body, _) = self.expr(Type::Float(4), 3, &mut scope);
            let texrefs = if textured { ", texref ltex, texref lvol, texref lenv" } else { "" };
            writeln!(src, "light shader float4 lamp{l}(float4 lc, float lk{texrefs}) {{\n    return {body};\n}}").ok();
        }
        // A deformation shader (its result stands for `__position`), w = 1.
        if self.rng.chance(20) {
            let mut scope = Scope {
                vars: vec![
                    Var { name: "dk".into(), ty: Type::Float(1), flags: Flags::default() },
                    Var { name: "duv".into(), ty: Type::Float(4), flags: Flags::default() },
                    Var { name: "__position".into(), ty: Type::Float(4), flags: Flags::default() },
                    Var { name: "__normal".into(), ty: Type::Float(3), flags: Flags::default() },
                ],
                perlight_ok: false,
                surface: false,
                texture: None,
            };
            let (body, _) = self.expr(Type::Float(3), 3, &mut scope);
            writeln!(
                src,
                "deformation shader float4 bend(primitive group float dk, float4 duv) {{\n    return {{({body}), 1}};\n}}"
            )
            .ok();
        }
        let texture = self.rng.chance(40);
        let mut scope = Scope {
            vars: vec![
                Var { name: "uv".into(), ty: Type::Float(4), flags: Flags::default() },
                Var { name: "col".into(), ty: Type::Float(3), flags: Flags::default() },
                Var { name: "k".into(), ty: Type::Float(1), flags: Flags::default() },
                Var { name: "N".into(), ty: Type::Float(3), flags: Flags::default() },
                Var { name: "E".into(), ty: Type::Float(3), flags: Flags::default() },
                Var { name: "P".into(), ty: Type::Float(4), flags: Flags::default() },
                Var { name: "Ca".into(), ty: Type::Float(4), flags: Flags::default() },
                Var { name: "__modelview3".into(), ty: Type::Matrix3, flags: Flags::default() },
                Var { name: "__modelview".into(), ty: Type::Matrix4, flags: Flags::default() },
                Var { name: "L".into(), ty: Type::Float(3), flags: Flags { perlight: true, frag: false } },
                Var { name: "H".into(), ty: Type::Float(3), flags: Flags { perlight: true, frag: false } },
                Var { name: "Sdist".into(), ty: Type::Float(1), flags: Flags { perlight: true, frag: false } },
                Var { name: "Cl".into(), ty: Type::Float(4), flags: Flags { perlight: true, frag: cl_frag } },
            ],
            perlight_ok: false,
            surface: true,
            texture: texture.then_some(["tex", "vol", "env"]),
        };
        let mut body = String::new();
        for i in 0..1 + self.rng.below(5) {
            let ty = self.ty();
            let perlight = self.rng.chance(25);
            scope.perlight_ok = perlight;
            let (e, f) = self.expr(ty, 3, &mut scope);
            scope.perlight_ok = false;
            let f = Flags { perlight: f.perlight && perlight, ..f };
            let modifier = if f.perlight {
                "perlight "
            } else if self.rng.chance(25) {
                "fragment "
            } else if !f.frag && self.rng.chance(25) {
                "vertex "
            } else {
                ""
            };
            writeln!(body, "    {modifier}{} v{i} = {e};", ty.name()).ok();
            let f = Flags { frag: f.frag || modifier == "fragment ", ..f };
            scope.vars.push(Var { name: format!("v{i}"), ty, flags: f });
        }
        let (ret, _) = self.expr(Type::Float(4), 4, &mut scope);
        let texrefs = if texture { ", texref tex, texref vol, texref env" } else { "" };
        writeln!(
            src,
            "surface shader float4 s(float4 uv, float3 col, primitive group float k{texrefs}) {{\n{body}    return {ret};\n}}"
        )
        .ok();
        src
    }
}

/// Everything the evaluators read at one point.
struct Point {
    inputs: Inputs,
    frag: FragmentInputs,
}

fn matrix(rng: &mut Rng, k: usize) -> Value {
    let rows: Vec<Value> =
        (0..k).map(|_| Value::vector(&(0..k).map(|_| rng.unit()).collect::<Vec<_>>()).unwrap()).collect();
    construct(&rows, true, Precision::F64).unwrap()
}

fn point(rng: &mut Rng, lights: &[LightValues]) -> Point {
    let mut v = |n: usize| Value::vector(&(0..n).map(|_| rng.unit()).collect::<Vec<_>>()).unwrap();
    let params = vec![v(4), v(3), v(1), Value::Texref(0), Value::Texref(1), Value::Texref(2)];
    let deformation_params = vec![v(1), v(4)];
    let mut predefined = HashMap::new();
    // The geometry's direction vectors are unit vectors (as the language,
    // and range analysis, take them).
    for p in [Predefined::ApiNormal, Predefined::ApiBinormal, Predefined::ApiTangent] {
        let d = v(3).as_vector().map(|x| x.as_slice().to_vec()).unwrap_or_default();
        let l = d.iter().map(|x| x * x).sum::<f64>().sqrt();
        let d: Vec<f64> = if l == 0.0 { vec![0.0, 0.0, 1.0] } else { d.iter().map(|x| x / l).collect() };
        predefined.insert(p, Value::vector(&d).unwrap());
    }
    for (p, n) in [
        (Predefined::ApiPosition, 4),
        (Predefined::ApiColor, 4),
        (Predefined::ApiAmbient, 4),
        (Predefined::ApiTexcoord0, 4),
    ] {
        predefined.insert(p, v(n));
    }
    for (p, k) in [
        (Predefined::ApiModelview, 4),
        (Predefined::ApiProjection, 4),
        (Predefined::ApiMvp, 4),
        (Predefined::ApiModelview3, 3),
        (Predefined::ApiInvmodelview3, 3),
    ] {
        predefined.insert(p, matrix(rng, k));
    }
    // The default headlight reads a position too.
    let light_positions = (0..lights.len().max(1)).map(|_| [rng.unit(), rng.unit(), rng.unit(), 1.0]).collect();
    // A textured light's `ltex`, `lvol`, `lenv` read the surface's units.
    let light_params = lights
        .iter()
        .map(|(_, c, k)| {
            vec![Value::vector(c).unwrap(), Value::scalar(*k), Value::Texref(0), Value::Texref(1), Value::Texref(2)]
        })
        .collect();
    let frag = FragmentInputs { xyz_screen: [rng.unit() + 3.0, rng.unit() + 3.0, 0.5, 1.0] };
    Point {
        inputs: Inputs { params, predefined, light_positions, light_params, deformation_params, ..Inputs::default() },
        frag,
    }
}

/// The three texture units the generated surface shaders read (2D, 3D,
/// cube), all with `filter`.
fn textures(filter: Filter) -> Vec<(Texture, Sampler)> {
    let texels =
        |n: usize| (0..n).map(|i| [(i % 5) as f32 / 4.0, (i % 3) as f32 / 2.0, (i % 7) as f32 / 6.0, 1.0]).collect();
    let s = Sampler { filter, ..Sampler::default() };
    vec![
        (Texture::new_2d(4, 4, texels(16)).unwrap(), s),
        (Texture::new_3d(2, 2, 2, texels(8)).unwrap(), s),
        (Texture::new_cube(2, texels(24)).unwrap(), s),
    ]
}

fn same(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Float(x), Value::Float(y)) => {
            x.as_slice().len() == y.as_slice().len()
                && x.as_slice()
                    .iter()
                    .zip(y.as_slice())
                    .all(|(p, q)| p.to_bits() == q.to_bits() || (p.is_nan() && q.is_nan()))
        }
        _ => a == b,
    }
}

/// A bound light: its shader's name and its `lc`, `lk` values.
type LightValues = (String, Vec<f64>, f64);

/// Every light shader of the file bound, with random values for its
/// `lc` and `lk` parameters: (name, lc, lk) per light, and the bindings.
fn bind_lights(a: &rtsl_compiler::Analysis, rng: &mut Rng) -> (Vec<LightValues>, Vec<LightBinding>) {
    let shaders = a.shaders(FnKind::LightShader);
    let lights: Vec<LightValues> = shaders
        .iter()
        .map(|&f| (a.ast.function(f).name.name.clone(), (0..4).map(|_| rng.unit()).collect(), rng.unit()))
        .collect();
    let bindings = shaders
        .iter()
        .zip(&lights)
        .map(|(&f, (_, c, k))| LightBinding {
            shader: Some(f),
            position: [0.0, 0.0, 0.0, 1.0],
            values: vec![("lc".into(), c.clone()), ("lk".into(), vec![*k])],
        })
        .collect();
    (lights, bindings)
}

/// What one program did wrong, if anything; GLSL is collected for a batch.
fn run_program(
    src: &str,
    seed: u64,
    glsl: &mut Vec<(String, &'static str, String)>,
    gl: &rtsl_tests::peers::Gl,
) -> Option<String> {
    let a = rtsl_compiler::analyze_str(src);
    if a.errors() > 0 {
        return Some(format!("does not check: {:?}", rtsl_tests::summarize(&a)));
    }
    let mut rng = Rng::new(seed ^ 0xABCD);
    let (lights, bindings) = bind_lights(&a, &mut rng);
    let shader = a.select_shader(Some("s")).ok()?;
    let deformation = a.shaders(FnKind::DeformationShader).first().copied();
    let p = match a.lower_with(shader, &bindings, deformation) {
        Ok(p) => p,
        Err(d) => return Some(format!("does not lower: {d:?}")),
    };
    if let Err(e) = rtsl_compiler::ir::validate::validate(&p) {
        return Some(format!("invalid IR: {e}"));
    }
    let tex = textures(if seed.is_multiple_of(2) { Filter::Linear } else { Filter::Nearest });
    for _ in 0..3 {
        let pt = point(&mut rng, &lights);
        let inputs = pt.inputs;
        let ir = color(&p, &inputs, Precision::F64, &tex, &pt.frag);
        let reference = rtsl_compiler::reference::surface_color(
            &a,
            shader,
            &bindings,
            deformation,
            &inputs,
            Precision::F64,
            &tex,
            &pt.frag,
        );
        match (ir, reference) {
            (Ok(x), Ok(y)) if same(&x, &y) => {}
            (x, y) => return Some(format!("IR interpreter {x:?} != source evaluator {y:?}")),
        }
        if let Some(why) = outside_ranges(&p, &inputs, &tex, &pt.frag) {
            return Some(why);
        }
    }
    let (wgsl, _, _) = emit(&p, &a.sources, Target::Wgsl);
    if let Err(e) = naga::front::wgsl::parse_str(&wgsl).map_err(|e| e.emit_to_string(&wgsl)).and_then(|m| {
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
            .validate(&m)
            .map(|_| ())
            .map_err(|e| e.emit_to_string(&wgsl))
    }) {
        return Some(format!("naga rejects the WGSL: {e}\n{wgsl}"));
    }
    let (v, f, _) = emit(&p, &a.sources, Target::Glsl);
    glsl.push((format!("diff{seed}"), "vert", v));
    glsl.push((format!("diff{seed}"), "frag", f));
    let plan = plan(&p);
    match emit_arb(&p, &plan) {
        Err(e) if matches!(e.kind, ErrorKind::Unsupported | ErrorKind::OverLimit) => {}
        Err(e) => return Some(format!("ARB: {:?}: {e}", e.kind)),
        Ok(arb) => {
            for (target, text, ours) in [
                (GL_VERTEX_PROGRAM_ARB, &arb.vertex, arb.vertex_counts),
                (GL_FRAGMENT_PROGRAM_ARB, &arb.fragment, arb.fragment_counts),
            ] {
                match gl.load(target, text) {
                    Err(e) => return Some(format!("Mesa rejects the ARB program: {e}\n{text}")),
                    Ok(mesa) => {
                        let ours = ArbCounts {
                            tex_indirections: if mesa.tex_indirections == 0 { 0 } else { ours.tex_indirections },
                            ..ours
                        };
                        if mesa != ours {
                            return Some(format!("ARB counts: ours {ours:?}, Mesa {mesa:?}\n{text}"));
                        }
                    }
                }
            }
        }
    }
    match emit_nv(&p, &plan) {
        Err(e) if matches!(e.kind, ErrorKind::Unsupported | ErrorKind::OverLimit) => {}
        Err(e) => return Some(format!("NV: {:?}: {e}", e.kind)),
        Ok(nv) => {
            for (text, ours) in [(&nv.vertex, nv.vertex_counts), (&nv.fragment, nv.fragment_counts)] {
                match check_nv(text) {
                    Err(e) => return Some(format!("the NV checker rejects: {e}\n{text}")),
                    Ok(c) if c.counts != ours => {
                        return Some(format!("NV counts: ours {ours:?}, checker {:?}", c.counts))
                    }
                    Ok(_) => {}
                }
            }
        }
    }
    None
}

/// Range analysis is sound: every value the interpreter computes (f64) lies
/// in its node's interval (NaN only where the interval allows it), and
/// every tracked vector length holds the vector's length (or, flagged NaN,
/// the vector may be degenerate: zero or NaN).
fn outside_ranges(
    p: &rtsl_compiler::ir::Program,
    inputs: &Inputs,
    tex: &dyn rtsl_compiler::ir::numerics::TextureSource,
    frag: &FragmentInputs,
) -> Option<String> {
    use rtsl_compiler::ir::range::{analyse, language_input, Interval};
    let vals = rtsl_compiler::ir::eval::evaluate(p, inputs, Precision::F64, tex, frag).ok()?;
    let r = analyse(p, &language_input);
    let holds = |i: Interval, x: f64| {
        let slack = 1e-9 * (1.0 + x.abs());
        if x.is_nan() {
            i.nan
        } else {
            i.lo - slack <= x && x <= i.hi + slack
        }
    };
    for (k, (v, range)) in vals.iter().zip(&r.values).enumerate() {
        let (Some(v), Some(range)) = (v, range) else { continue };
        let comps: Vec<f64> = match v {
            Value::Float(x) => x.as_slice().to_vec(),
            Value::Matrix(m) => (0..m.size())
                .flat_map(|i| (0..m.size()).map(move |j| (i, j)))
                .filter_map(|(i, j)| m.get(i, j))
                .collect(),
            _ => continue,
        };
        if let Some((c, (x, i))) = comps.iter().zip(range).enumerate().find(|(_, (x, i))| !holds(**i, **x)) {
            return Some(format!(
                "range analysis: node %{k} component {c} is {x}, outside {i:?}\n{}",
                rtsl_compiler::ir::text::print(p)
            ));
        }
        if let Some(l) = r.lengths[k] {
            let n = comps.iter().map(|x| x * x).sum::<f64>().sqrt();
            // A length flagged NaN may also be that of a degenerate vector.
            if !holds(l, n) && !(l.nan && (n == 0.0 || n.is_nan())) {
                return Some(format!("range analysis: node %{k} has length {n}, outside {l:?}"));
            }
        }
    }
    None
}

/// Drops statement lines while the program still checks and still fails.
fn shrink(src: &str, fails: impl Fn(&str) -> bool) -> String {
    let mut lines: Vec<String> = src.lines().map(str::to_string).collect();
    loop {
        let mut changed = false;
        let mut i = 0;
        while i < lines.len() {
            let l = lines[i].trim_start();
            if l.starts_with("return") || l.ends_with('{') || l == "}" {
                i += 1;
                continue;
            }
            let mut cand = lines.clone();
            cand.remove(i);
            let text = cand.join("\n") + "\n";
            let checks = rtsl_compiler::analyze_str(&text).errors() == 0;
            if checks && fails(&text) {
                lines = cand;
                changed = true;
            } else {
                i += 1;
            }
        }
        if !changed {
            return lines.join("\n") + "\n";
        }
    }
}

/// The kept regressions (seed, text, name): `tests/fixtures/differential/`;
/// a first line `// seed: N` gives the seed of its inputs (default 0).
fn kept() -> Vec<(u64, String, String)> {
    let dir = rtsl_tests::root().join("tests/fixtures/differential");
    let mut paths: Vec<_> =
        std::fs::read_dir(&dir).map(|d| d.flatten().map(|e| e.path()).collect()).unwrap_or_default();
    paths.sort();
    paths
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "rtsl"))
        .map(|p| {
            let text = std::fs::read_to_string(p).unwrap();
            let seed = text.lines().next().and_then(|l| l.strip_prefix("// seed: ")).and_then(|s| s.parse().ok());
            (seed.unwrap_or(0), text, p.display().to_string())
        })
        .collect()
}

/// The kept regressions, then `count` generated programs from seed `first`.
fn batch(first: u64, count: u64) -> Vec<(u64, String, String)> {
    let calls = instances();
    let mut programs = kept();
    for seed in first..first + count {
        let mut g = Gen { rng: Rng::new(seed), calls: &calls, helpers: Vec::new() };
        let lights = g.rng.below(4);
        programs.push((seed, g.program(lights), format!("seed {seed}")));
    }
    programs
}

#[test]
fn random_programs_agree_across_every_oracle() {
    let gl = gl().unwrap_or_else(|e| panic!("{MESA_PACKAGES} ({e})"));
    let count: u64 = std::env::var("RTSL_DIFF_PROGRAMS").ok().and_then(|s| s.parse().ok()).unwrap_or(500);
    let first: u64 = std::env::var("RTSL_DIFF_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(1);
    let mut failures = Vec::new();
    let mut glsl = Vec::new();
    let programs = batch(first, count);
    let total = programs.len();
    for (seed, src, name) in &programs {
        if let Some(why) = run_program(src, *seed, &mut glsl, &gl) {
            let small = shrink(src, |text| run_program(text, *seed, &mut Vec::new(), &gl).is_some());
            failures.push(format!("{name}: {why}\n--- program (shrunk)\n{small}--- program\n{src}"));
        }
    }
    for e in glsl_check_all(&glsl) {
        failures.push(format!("glslang rejects a program's GLSL: {e}"));
    }
    let kept = total - count as usize;
    println!("{total} programs ({kept} kept, {count} generated from seed {first}), {} failed", failures.len());
    assert!(failures.is_empty(), "{} of {total} programs failed:\n\n{}", failures.len(), failures.join("\n\n"));
}

/// Vertex attributes by location.
type Attribs = Vec<(u32, [f32; 4])>;

/// `program.local` slots (a uniform each, in the plan's order; matrices a
/// row per slot) and vertex attributes for the ARB programs of `p`.
fn arb_inputs(
    p: &rtsl_compiler::ir::Program,
    inputs: &Inputs,
    frag: &FragmentInputs,
    tex: &[(Texture, Sampler)],
) -> (Vec<[f32; 4]>, Attribs) {
    let values = rtsl_compiler::ir::eval::evaluate(p, inputs, Precision::F32, &tex.to_vec(), frag).unwrap_or_default();
    let vec4 = |xs: &[f64]| {
        let mut v = [0f32; 4];
        for (d, x) in v.iter_mut().zip(xs) {
            *d = *x as f32;
        }
        v
    };
    let rows = |v: &Value| -> Vec<[f32; 4]> {
        match v {
            Value::Float(x) => vec![vec4(x.as_slice())],
            Value::Bool(b) => vec![[f32::from(u8::from(*b)); 4]],
            Value::Matrix(m) => (0..m.size()).map(|i| m.row(i).map_or([0.0; 4], |r| vec4(r.as_slice()))).collect(),
            Value::Texref(_) => vec![[0.0; 4]],
        }
    };
    let plan = plan(p);
    let mut locals = Vec::new();
    for u in &plan.uniforms {
        match u.node.and_then(|h| values.get(h.0 as usize).copied().flatten()) {
            Some(v) => locals.extend(rows(&v)),
            None => locals.push([1.0, 1.0, 0.0, 0.0]),
        }
    }
    let attribs = plan
        .attributes
        .iter()
        .filter_map(|a| values.get(a.node.0 as usize).copied().flatten().map(|v| (a.location, rows(&v)[0])))
        .collect();
    (locals, attribs)
}

/// Whether a value computed on the GPU lies so close to a discontinuity of
/// the operation reading it that correct f32 implementations may land on
/// either side (ARB's `x / x` is `x * RCP(x)`, 0.99999994, and its `floor`
/// 0; a nearest lookup at a texel edge; a projective lookup with q near 0):
/// such points are left to the CPU oracles. "Close" is 1e-4 relative.
fn near_a_discontinuity(p: &rtsl_compiler::ir::Program, vals: &[Option<Value>], tex: &[(Texture, Sampler)]) -> bool {
    use rtsl_compiler::ir::program::Op;
    use rtsl_compiler::ir::{BinaryOp as O, Level};
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-4 * a.abs().max(b.abs()).max(1.0);
    let near_integer = |x: f64| close(x, x.round());
    let comps = |h: rtsl_compiler::ir::Handle| -> Vec<f64> {
        match vals.get(h.0 as usize).copied().flatten() {
            Some(Value::Float(x)) => x.as_slice().to_vec(),
            _ => Vec::new(),
        }
    };
    p.nodes.iter().any(|n| {
        if n.stage < Level::Vertex {
            return false;
        }
        match &n.op {
            Op::Binary(O::Lt | O::Le | O::Gt | O::Ge | O::Eq | O::Ne, a, b) => {
                comps(*a).iter().zip(comps(*b)).any(|(x, y)| close(*x, y))
            }
            Op::Call(Builtin::Floor | Builtin::Frac, args) => comps(args[0]).into_iter().any(near_integer),
            // pow(0, 0): 1 here, 0 on Mesa's ARB (docs/numerics.md).
            Op::Call(Builtin::Pow, args) => {
                comps(args[0]).iter().zip(comps(args[1])).any(|(x, y)| close(*x, 0.0) && close(y, 0.0))
            }
            // The scalar `normalize` is the sign.
            Op::Call(Builtin::Normalize, args) => {
                comps(args[0]).len() == 1 && comps(args[0]).iter().any(|x| close(*x, 0.0))
            }
            Op::Call(b @ (Builtin::Texture | Builtin::Texture3d | Builtin::TextureCube), args) => {
                let Some(Some(Value::Texref(unit))) = vals.get(args[0].0 as usize) else { return true };
                let Some((t, s)) = tex.get(*unit as usize) else { return true };
                let c = comps(args[1]);
                let nearest = s.filter == Filter::Nearest;
                if *b == Builtin::TextureCube {
                    let mut m: Vec<f64> = c.iter().take(3).map(|x| x.abs()).collect();
                    m.sort_by(f64::total_cmp);
                    // The face changes where two magnitudes tie.
                    return m.len() < 3
                        || close(m[2], m[1])
                        || close(m[2], 0.0)
                        || (nearest && m[..2].iter().any(|x| near_integer((x / m[2] + 1.0) / 2.0 * t.width as f64)));
                }
                let n = if *b == Builtin::Texture3d { 3 } else { 2 };
                let q = if c.len() == 4 { c[3] } else { 1.0 };
                if close(q, 0.0) || c.len() < n {
                    return true;
                }
                let sizes = [t.width, t.height, t.depth];
                c[..n].iter().zip(sizes).any(|(x, size)| {
                    let u = x / q * size as f64;
                    !u.is_finite() || (nearest && near_integer(u))
                })
            }
            _ => false,
        }
    })
}

/// What the GPU oracle did with one program.
enum Gpu {
    /// Not comparable: it does not lower, or an intermediate value is not
    /// finite at the point, or it reads `xyz_screen` under a derivative.
    Skipped,
    /// Agreed with the f32 reference on wgpu, and on Mesa's ARB when `arb`.
    Agreed { arb: bool },
}

/// Runs one program for one pixel through wgpu on the system's Vulkan
/// driver (lavapipe in CI) and its ARB programs through Mesa; an error says
/// which result differs from the f32 reference (the IR interpreter in f32)
/// by more than 1e-3 relative to the value's size plus the f32 reference's
/// own distance from f64 (an ill-conditioned value differs between correct
/// f32 implementations).
///
/// One point is drawn, so every interpolant has its vertex's value in the
/// whole quad and a derivative is 0, as in the single-fragment reference;
/// only `xyz_screen` varies there, so a program reading it under `ddx` or
/// `ddy` is skipped (`gpu_derivatives_follow_the_lower_left_convention`
/// checks those values).
fn gpu_program(
    src: &str,
    seed: u64,
    gpu: &rtsl_preview::headless::Headless,
    gl: &rtsl_tests::peers::Gl,
) -> Result<Gpu, String> {
    let derivative = src.contains("ddx(") || src.contains("ddy(");
    if derivative && src.contains("xyz_screen") {
        return Ok(Gpu::Skipped);
    }
    let a = rtsl_compiler::analyze_str(src);
    let Ok(shader) = a.select_shader(Some("s")) else { return Ok(Gpu::Skipped) };
    let mut rng = Rng::new(seed ^ 0xABCD);
    let (lights, bindings) = bind_lights(&a, &mut rng);
    let deformation = a.shaders(FnKind::DeformationShader).first().copied();
    let Ok(p) = a.lower_with(shader, &bindings, deformation) else { return Ok(Gpu::Skipped) };
    let inputs = on_the_pixel(point(&mut rng, &lights).inputs);
    let frag = FragmentInputs { xyz_screen: rtsl_preview::headless::POINT_XYZ_SCREEN };
    let linear = gpu.gpu.linear && seed.is_multiple_of(2);
    let tex = textures(if linear { Filter::Linear } else { Filter::Nearest });
    let reference = |prec| match color(&p, &inputs, prec, &tex, &frag) {
        Ok(Value::Float(v)) => Some(v.as_slice().to_vec()),
        _ => None,
    };
    let (Some(r32), Some(r64)) = (reference(Precision::F32), reference(Precision::F64)) else {
        return Ok(Gpu::Skipped);
    };
    // Where an intermediate value is infinite or NaN the targets may differ
    // by specification (Vulkan leaves x / 0 undefined; ARB's RSQ takes |x|):
    // those points are compared by the CPU oracles only.
    let Ok(all) = rtsl_compiler::ir::eval::evaluate(&p, &inputs, Precision::F32, &tex, &frag) else {
        return Ok(Gpu::Skipped);
    };
    if !all.iter().flatten().all(Value::is_finite) || near_a_discontinuity(&p, &all, &tex) {
        return Ok(Gpu::Skipped);
    }
    let mut results = vec![("wgpu", gpu.shade_point(&p, &a.sources, &inputs, &tex)?)];
    // The ARB programs, run by Mesa (GL's window depth differs from
    // Vulkan's, so `xyz_screen` is left out).
    let mut arb_ran = false;
    if !src.contains("xyz_screen") {
        let pl = plan(&p);
        if let Ok(arb) = emit_arb(&p, &pl) {
            let (locals, attribs) = arb_inputs(&p, &inputs, &frag, &tex);
            let units: Vec<(&Texture, &Sampler)> = pl
                .textures
                .iter()
                .filter_map(|t| match &p.node(t.node).op {
                    rtsl_compiler::ir::program::Op::Input(i) => inputs.value(i).ok()?.as_texref(),
                    _ => None,
                })
                .filter_map(|u| tex.get(u as usize).map(|(t, s)| (t, s)))
                .collect();
            let px =
                gl.run_point(&arb.vertex, &arb.fragment, &locals, &attribs, &units).map_err(|e| format!("ARB: {e}"))?;
            arb_ran = true;
            results.push(("ARB", px));
        }
    }
    for (who, got) in results {
        for i in 0..4 {
            let (g, x, y) = (got[i] as f64, r32[i], r64[i]);
            // Only finite, representable values are compared.
            if !x.is_finite() || !y.is_finite() || x.abs() > 1e30 {
                continue;
            }
            let tol = 1e-3 * y.abs().max(1.0) + 4.0 * (x - y).abs();
            if (g - x).abs() > tol {
                return Err(format!("component {i}: {who} {g}, f32 reference {x} (f64 {y})"));
            }
        }
    }
    Ok(Gpu::Agreed { arb: arb_ran })
}

/// The GPU as an oracle: the kept regressions and `RTSL_GPU_PROGRAMS`
/// generated programs (half of those with textures filtered linearly), each
/// through [`gpu_program`]. A failure is shrunk like the CPU oracles' ones.
#[test]
fn the_gpu_agrees_with_the_f32_reference() {
    let gpu = rtsl_preview::headless::Headless::new().unwrap_or_else(|e| panic!("{e}"));
    let gl = gl().unwrap_or_else(|e| panic!("{MESA_PACKAGES} ({e})"));
    let count: u64 = std::env::var("RTSL_GPU_PROGRAMS").ok().and_then(|s| s.parse().ok()).unwrap_or(500);
    let (mut ran, mut arb_ran, mut failures) = (0, 0, Vec::new());
    for (seed, src, name) in batch(1, count) {
        match gpu_program(&src, seed, &gpu, &gl) {
            Ok(Gpu::Skipped) => {}
            Ok(Gpu::Agreed { arb }) => {
                ran += 1;
                arb_ran += usize::from(arb);
            }
            Err(why) => {
                let small = shrink(&src, |text| gpu_program(text, seed, &gpu, &gl).is_err());
                failures.push(format!("{name}: {why}\n--- program (shrunk)\n{small}--- program\n{src}"));
            }
        }
    }
    println!(
        "{ran} programs run on {} and {arb_ran} as ARB programs on Mesa agree with the f32 reference ({} failed)",
        gpu.gpu.adapter,
        failures.len()
    );
    assert!(ran > count as usize / 4, "too few programs ran on the GPU ({ran})");
    assert!(arb_ran > count as usize / 8, "too few ARB programs ran on Mesa ({arb_ran})");
    assert!(failures.is_empty(), "{} programs failed:\n\n{}", failures.len(), failures.join("\n\n"));
}

/// The one program `src` (surface shader `s`, no lights) compiled, with
/// parameter values `params`, run on wgpu and, where the ARB back end can
/// express it, on Mesa: (target, pixel) per target, and the f32 reference.
fn run_small(
    src: &str,
    params: Vec<Value>,
    gpu: &rtsl_preview::headless::Headless,
    gl: &rtsl_tests::peers::Gl,
) -> (Vec<(&'static str, [f32; 4])>, Vec<f64>) {
    let a = rtsl_compiler::analyze_str(src);
    assert_eq!(a.errors(), 0, "{src}: {:?}", rtsl_tests::summarize(&a));
    let p = a.lower(a.select_shader(Some("s")).unwrap(), &[]).unwrap();
    let inputs = on_the_pixel(Inputs { params, ..Inputs::default() });
    let frag = FragmentInputs { xyz_screen: rtsl_preview::headless::POINT_XYZ_SCREEN };
    let reference = match color(&p, &inputs, Precision::F32, &rtsl_compiler::ir::numerics::NoTextures, &frag) {
        Ok(Value::Float(v)) => v.as_slice().to_vec(),
        other => panic!("{src}: {other:?}"),
    };
    let mut out =
        vec![("wgpu", gpu.shade_point(&p, &a.sources, &inputs, &[]).unwrap_or_else(|e| panic!("{src}: {e}")))];
    if let Ok(arb) = emit_arb(&p, &plan(&p)) {
        let (locals, attribs) = arb_inputs(&p, &inputs, &frag, &[]);
        out.push(("ARB", gl.run_point(&arb.vertex, &arb.fragment, &locals, &attribs, &[]).unwrap()));
    }
    (out, reference)
}

/// `ddx` and `ddy` on the GPU: from one pixel to the next `xyz_screen`
/// grows by 1 to the right and, in RTSL's lower-left convention, by 1
/// upwards (the WGSL back end negates `dpdy`).
#[test]
fn gpu_derivatives_follow_the_lower_left_convention() {
    let gpu = rtsl_preview::headless::Headless::new().unwrap_or_else(|e| panic!("{e}"));
    let gl = gl().unwrap_or_else(|e| panic!("{MESA_PACKAGES} ({e})"));
    let src = "surface shader float4 s() {\n    float4 p = xyz_screen();\n    \
               return {ddx(p[0]), ddy(p[1]), ddx(p[1]), ddy(p[0])};\n}\n";
    let (got, _) = run_small(src, Vec::new(), &gpu, &gl);
    assert_eq!(got.len(), 1, "ARB has no derivatives");
    assert_eq!(got[0].1, [1.0, 1.0, 0.0, 0.0], "{src}");
}

/// The edge cases docs/numerics.md promises on every target, run with
/// run-time operands (so nothing folds): guarded ones (`clamp` with lo > hi,
/// `pow(0, 0)`, `rsqrt(±0)`, `normalize(0)`) and the ones left unguarded
/// because drivers already give the reference value (a NaN operand of `min`
/// and `max`, `log2(±0)`, a negative `pow` base). Each must equal the f32
/// reference bit for bit (NaN matching NaN), and the reference the
/// documented value; the documented exceptions of ARB are listed.
#[test]
fn gpu_edge_values_are_the_documented_ones() {
    let gpu = rtsl_preview::headless::Headless::new().unwrap_or_else(|e| panic!("{e}"));
    let gl = gl().unwrap_or_else(|e| panic!("{MESA_PACKAGES} ({e})"));
    let nan = f64::NAN;
    let inf = f64::INFINITY;
    // (expression of a and b, a, b, documented value, ARB's documented exception)
    type Case = (&'static str, [f64; 4], [f64; 4], f64, Option<f64>);
    let cases: &[Case] = &[
        ("min(a[0], b[0])", [nan, 0.0, 0.0, 0.0], [2.0, 0.0, 0.0, 0.0], 2.0, None),
        ("min(b[0], a[0])", [nan, 0.0, 0.0, 0.0], [2.0, 0.0, 0.0, 0.0], 2.0, None),
        ("max(a[0], b[0])", [nan, 0.0, 0.0, 0.0], [-2.0, 0.0, 0.0, 0.0], -2.0, None),
        ("max(b[0], a[0])", [nan, 0.0, 0.0, 0.0], [-2.0, 0.0, 0.0, 0.0], -2.0, None),
        ("clamp(a[0], b[0], b[1])", [0.5, 0.0, 0.0, 0.0], [3.0, 1.0, 0.0, 0.0], 1.0, None),
        ("clamp(a[0], b[0], b[1])", [nan, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], 0.0, None),
        ("log2(a[0])", [0.0; 4], [0.0; 4], -inf, None),
        ("log2(a[0])", [-0.0, 0.0, 0.0, 0.0], [0.0; 4], -inf, None),
        ("pow(a[0], b[0])", [-2.0, 0.0, 0.0, 0.0], [2.0, 0.0, 0.0, 0.0], nan, None),
        ("pow(a[0], b[0])", [0.0; 4], [0.0; 4], 1.0, Some(0.0)),
        ("pow(a[0], b[0])", [0.0; 4], [2.0, 0.0, 0.0, 0.0], 0.0, None),
        ("rsqrt(a[0])", [0.0; 4], [0.0; 4], inf, None),
        ("rsqrt(a[0])", [-0.0, 0.0, 0.0, 0.0], [0.0; 4], -inf, Some(inf)),
        ("rsqrt(a[0])", [-4.0, 0.0, 0.0, 0.0], [0.0; 4], nan, Some(0.5)),
        ("sqrt(a[0])", [-4.0, 0.0, 0.0, 0.0], [0.0; 4], nan, Some(2.0)),
        ("normalize({a[0], a[1], a[2]})[0]", [0.0; 4], [0.0; 4], 0.0, None),
        ("normalize({a[0], a[1], a[2]})[0]", [3.0, 4.0, 0.0, 0.0], [0.0; 4], 0.6, None),
    ];
    let same = |x: f64, y: f64| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan());
    let mut wrong = Vec::new();
    for (expr, a, b, documented, arb_exception) in cases {
        let src = format!("surface shader float4 s(float4 a, float4 b) {{\n    return {{{expr}, 0, 0, 1}};\n}}\n");
        let params = vec![Value::vector(a).unwrap(), Value::vector(b).unwrap()];
        let (got, reference) = run_small(&src, params, &gpu, &gl);
        if !same(reference[0], *documented as f32 as f64) {
            wrong.push(format!("{expr} at a = {a:?}, b = {b:?}: reference {}, documented {documented}", reference[0]));
        }
        for (who, px) in got {
            let expected = match (who, arb_exception) {
                ("ARB", Some(e)) => *e as f32 as f64,
                _ => reference[0],
            };
            if !same(px[0] as f64, expected) {
                wrong.push(format!("{expr} at a = {a:?}, b = {b:?}: {who} gives {}, expected {expected}", px[0]));
            }
        }
    }
    assert!(wrong.is_empty(), "{} edge values differ on {}:\n{}", wrong.len(), gpu.gpu.adapter, wrong.join("\n"));
}

/// The assembly back ends' rewrites (compiler/backend/src/peephole.rs) on
/// inputs that tell a wrong rewrite from a right one, run as ARB programs
/// on Mesa against the f32 reference: comparisons with zero folded into
/// `CMP` (NaN, −0), packed components computed in place and swizzled,
/// lanes merged over pooled constants, `_SAT` folded into the producer,
/// copies propagated; in both stages (unqualified parameters are per
/// vertex, `fragment` locals per fragment).
#[test]
fn assembly_rewrites_keep_every_value() {
    let gpu = rtsl_preview::headless::Headless::new().unwrap_or_else(|e| panic!("{e}"));
    let gl = gl().unwrap_or_else(|e| panic!("{MESA_PACKAGES} ({e})"));
    let nan = f64::NAN;
    let bodies = [
        // CMP conditions, exact choices: NaN and −0 take the `else` side.
        "return {select(x[0] < 0, -x[0], x[0]), select(0 < x[1], x[2], x[3]), select(x[2] < 0.0, 1.0, 2.0), 1};",
        // Packing into lanes of one vector, read permuted.
        "float3 t = {x[0] * 2.0, x[1] + y[0], 0};\n    t = t * {0.5, 0.25, 0};\n    return {t[1], t[0], t[2], 1};",
        // Two products of one operand with different constants, then a sum.
        "float3 r = {x[0]*2.0*0.866, x[0]*2.0*0.5, 0.0} + {x[1]*2.0*(-0.5), x[1]*2.0*0.866, 0.0};\n    return {r, 1};",
        // Saturation of a product and of a selected vector.
        "float3 s = select(x[0] > y[0], {x[1], y[1], x[2]}, {y[2], x[3], y[3]});\n    return {clamp(s, 0, 1), clamp(x[0] * y[0], 0, 1)};",
        // A whole copy read after its source is used again.
        "float3 p = {x[0] + 1, x[1] + 2, x[2] + 3};\n    float3 c = {p[0], p[1], p[2]};\n    return {c * p[2], p[0]};",
    ];
    let inputs: [([f64; 4], [f64; 4]); 4] = [
        ([-0.0, 0.5, -3.0, 7.0], [0.25, 2.0, -1.5, 0.75]),
        ([nan, -2.0, 0.0, 1.0], [1.5, -0.5, 3.0, 0.125]),
        ([-3.0, 0.0, nan, -0.25], [-4.0, 0.5, 0.5, 2.0]),
        ([0.75, 1e-3, -0.0, 5.0], [0.5, -7.0, 1e3, -1e-3]),
    ];
    let close = |x: f64, y: f64| {
        x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()) || (x - y).abs() <= 1e-6 * x.abs().max(y.abs())
    };
    let mut wrong = Vec::new();
    let mut arb_ran = 0;
    for body in bodies {
        for decl in ["float4 x = a; float4 y = b;", "fragment float4 x = a; fragment float4 y = b;"] {
            let src = format!("surface shader float4 s(float4 a, float4 b) {{\n    {decl}\n    {body}\n}}\n");
            for (a, b) in inputs {
                let params = vec![Value::vector(&a).unwrap(), Value::vector(&b).unwrap()];
                let (got, reference) = run_small(&src, params, &gpu, &gl);
                for (who, px) in got.into_iter().filter(|(who, _)| *who == "ARB") {
                    arb_ran += 1;
                    for (k, (&g, &r)) in px.iter().zip(&reference).enumerate() {
                        if !close(g as f64, r) {
                            wrong.push(format!("{src}at a = {a:?}, b = {b:?}: {who} [{k}] = {g}, reference {r}"));
                        }
                    }
                }
            }
        }
    }
    assert_eq!(arb_ran, bodies.len() * 2 * inputs.len(), "every case runs as an ARB program");
    assert!(wrong.is_empty(), "{} values differ:\n{}", wrong.len(), wrong.join("\n"));
}
