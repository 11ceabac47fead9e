//! One emitter, two dialects. Output is readable: source names kept, a
//! comment with the source line of each statement, stable order.

use std::fmt::Write;

use rtsl_ir::builtin::TexDim;
use rtsl_ir::{BinaryOp, Builtin, Handle, Level, Op, Program, SourceLines, Type, UnaryOp};

use crate::plan::{plan, Plan};

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Target {
    Wgsl,
    Glsl,
}

/// Emits the vertex and fragment programs. GLSL returns them as two
/// sources; WGSL puts both entry points in one module (second is empty).
pub fn emit(p: &Program, sources: &dyn SourceLines, target: Target) -> (String, String, Plan) {
    let plan = plan(p);
    let e = Emitter { p, plan: &plan, places: crate::Places::new(sources), t: target };
    let out = match target {
        Target::Wgsl => (e.wgsl(), String::new()),
        Target::Glsl => (e.glsl_stage(Level::Vertex), e.glsl_stage(Level::Fragment)),
    };
    (out.0, out.1, plan)
}

struct Emitter<'a> {
    p: &'a Program,
    plan: &'a Plan,
    places: crate::Places<'a>,
    t: Target,
}

/// A float literal with a decimal point or exponent, as both dialects want.
fn float(x: f64) -> String {
    // Neither dialect has infinite literals: the nearest finite f32.
    let x = if x.is_nan() { 0.0 } else { x.clamp(-(f32::MAX as f64), f32::MAX as f64) };
    let s = format!("{:?}", x as f32);
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        format!("{s}.0")
    }
}

impl Emitter<'_> {
    fn ty(&self, ty: Type) -> String {
        let n = ty.float_size();
        match (self.t, ty) {
            (_, _) if n == Some(1) => if self.t == Target::Wgsl { "f32" } else { "float" }.to_string(),
            (Target::Wgsl, _) if n.is_some() => format!("vec{}<f32>", n.unwrap_or(4)),
            (Target::Glsl, _) if n.is_some() => format!("vec{}", n.unwrap_or(4)),
            (Target::Wgsl, Type::Matrix3) => "mat3x3<f32>".into(),
            (Target::Wgsl, Type::Matrix4) => "mat4x4<f32>".into(),
            (Target::Glsl, Type::Matrix3) => "mat3".into(),
            (Target::Glsl, Type::Matrix4) => "mat4".into(),
            _ => "bool".into(),
        }
    }

    fn splat(&self, arg: String, from: Type, to: Type) -> String {
        if from.float_size() == Some(1) && to.float_size().unwrap_or(1) > 1 {
            format!("{}({arg})", self.ty(to))
        } else {
            arg
        }
    }

    /// How node `h` is referred to from `stage`.
    fn r(&self, h: Handle, stage: Level) -> String {
        let n = self.p.node(h);
        let name = &self.plan.names[h.0 as usize];
        match &n.op {
            Op::Const(v) => self.literal(n.ty, &v.iter().map(|b| b.get()).collect::<Vec<_>>()),
            Op::Bool(b) => b.to_string(),
            Op::Promote(inner) => self.r(*inner, stage),
            Op::Input(_) if n.ty == Type::Texref => name.clone(),
            // Uniforms: host values, and inputs declared `fragment` (set per
            // draw, read per fragment).
            _ if n.stage <= Level::PrimitiveGroup || (matches!(n.op, Op::Input(_)) && n.stage == Level::Fragment) => {
                self.unstore(format!("u.{name}"), n.ty)
            }
            Op::Input(_) if stage == Level::Vertex => match self.t {
                Target::Wgsl => self.unstore(self.columns(&format!("vin.{name}"), n.ty), n.ty),
                Target::Glsl => self.unstore(format!("a_{name}"), n.ty),
            },
            _ if n.stage == Level::Vertex && stage == Level::Fragment => match self.t {
                Target::Wgsl => self.unstore(self.columns(&format!("fin.v_{name}"), n.ty), n.ty),
                Target::Glsl => self.unstore(format!("v_{name}"), n.ty),
            },
            _ => name.clone(),
        }
    }

    /// A WGSL matrix passed between stages (or from the vertex buffer) as
    /// one vector per column, `{field}_c0`...: put back together.
    fn columns(&self, field: &str, ty: Type) -> String {
        match ty.matrix_size() {
            Some(k) => {
                let cols: Vec<String> = (0..k).map(|i| format!("{field}_c{i}")).collect();
                format!("{}({})", self.ty(ty), cols.join(", "))
            }
            None => field.to_string(),
        }
    }

    /// The WGSL struct fields of a stage input or output (a matrix: one
    /// per column, at consecutive locations).
    fn io_fields(&self, o: &mut String, location: u32, name: &str, ty_name: &str) {
        let ty = Type::from_keyword(ty_name).unwrap_or(Type::Float(4));
        match ty.matrix_size() {
            Some(k) => {
                for i in 0..k as u32 {
                    writeln!(o, "    @location({}) {name}_c{i}: {},", location + i, self.ty(Type::Float(k))).ok();
                }
            }
            None => {
                writeln!(o, "    @location({location}) {}{name}: {},", self.flat(ty_name), self.storage_ty(ty)).ok();
            }
        }
    }

    /// Booleans cannot be uniforms, attributes or interpolants: they are
    /// stored as 0.0 / 1.0 and compared when read.
    fn storage_ty(&self, ty: Type) -> String {
        self.ty(if ty == Type::Bool { Type::Float(1) } else { ty })
    }

    fn unstore(&self, stored: String, ty: Type) -> String {
        if ty == Type::Bool {
            format!("({stored} != 0.0)")
        } else {
            stored
        }
    }

    fn store(&self, value: String, ty: Type) -> String {
        match (ty, self.t) {
            (Type::Bool, Target::Wgsl) => format!("select(0.0, 1.0, {value})"),
            (Type::Bool, Target::Glsl) => format!("float({value})"),
            _ => value,
        }
    }

    /// Flat interpolation for stored booleans.
    fn flat(&self, ty: &str) -> &'static str {
        match (ty, self.t) {
            ("bool", Target::Wgsl) => "@interpolate(flat) ",
            ("bool", Target::Glsl) => "flat ",
            _ => "",
        }
    }

    fn literal(&self, ty: Type, v: &[f64]) -> String {
        let parts: Vec<String> = v.iter().map(|&x| float(x)).collect();
        match ty {
            Type::Matrix3 | Type::Matrix4 => {
                let k = if ty == Type::Matrix3 { 3 } else { 4 };
                let rows: Vec<String> =
                    parts.chunks(k).map(|r| format!("{}({})", self.ty(Type::Float(k as u8)), r.join(", "))).collect();
                format!("transpose({}({}))", self.ty(ty), rows.join(", "))
            }
            _ if parts.len() == 1 => parts[0].clone(),
            _ => format!("{}({})", self.ty(ty), parts.join(", ")),
        }
    }

    /// The constant operand of `h` that WGSL must see as a run-time value:
    /// a node made only of constants is one folding refused (its value is
    /// infinite or NaN, or a fragment-only call), and WGSL evaluates such
    /// expressions when the shader is created, where a non-finite result
    /// is an error. The first constant goes through `rtsl_keep_*`.
    fn kept(&self, h: Handle) -> Option<Handle> {
        if self.t != Target::Wgsl {
            return None;
        }
        // A texture is a handle, not a value: a lookup at a constant
        // coordinate (`.xy / .w` of a constant) is folded by WGSL too.
        let ops: Vec<Handle> = self.p.operands(h).into_iter().filter(|o| self.p.node(*o).ty != Type::Texref).collect();
        let constant = |o: &Handle| matches!(self.p.node(*o).op, Op::Const(_) | Op::Bool(_));
        if matches!(self.p.node(h).op, Op::Const(_) | Op::Bool(_) | Op::Input(_) | Op::Promote(_))
            || ops.is_empty()
            || !ops.iter().all(constant)
        {
            return None;
        }
        ops.first().copied()
    }

    /// Whether node `h` is a constant whose every component satisfies `ok`.
    fn known(&self, h: Handle, ok: impl Fn(f64) -> bool) -> bool {
        match &self.p.node(h).op {
            Op::Const(v) => v.iter().all(|b| ok(b.get())),
            _ => false,
        }
    }

    /// Whether constants `lo` and `hi` satisfy lo <= hi component-wise
    /// (a scalar bound against each component of the other).
    fn ordered(&self, lo: Handle, hi: Handle) -> bool {
        let get = |h: Handle| match &self.p.node(h).op {
            Op::Const(v) => v.iter().map(|b| b.get()).collect::<Vec<f64>>(),
            _ => Vec::new(),
        };
        let (l, h) = (get(lo), get(hi));
        let n = l.len().max(h.len());
        let at = |v: &[f64], i: usize| if v.len() == 1 { v[0] } else { v[i] };
        !l.is_empty() && !h.is_empty() && (0..n).all(|i| at(&l, i) <= at(&h, i))
    }

    /// `x == 0` component-wise (GLSL's `==` compares whole vectors).
    fn is_zero(&self, x: &str, ty: Type) -> String {
        let zero = self.splat("0.0".into(), Type::Float(1), ty);
        match self.t {
            Target::Glsl if ty.float_size().unwrap_or(1) > 1 => format!("equal({x}, {zero})"),
            _ => format!("({x} == {zero})"),
        }
    }

    /// `cond ? yes : no` in the dialect (component-wise for vectors).
    fn choose(&self, cond: &str, yes: &str, no: &str, ty: Type) -> String {
        match self.t {
            Target::Wgsl => format!("select({no}, {yes}, {cond})"),
            Target::Glsl if ty.float_size().unwrap_or(1) > 1 => format!("mix({no}, {yes}, {cond})"),
            Target::Glsl => format!("({cond} ? {yes} : {no})"),
        }
    }

    fn keep_name(&self, ty: Type) -> String {
        let t = self.ty(ty);
        format!("rtsl_keep_{}", t.split('<').next().unwrap_or("f32"))
    }

    /// `rtsl_keep_*` identities for the types [`Emitter::kept`] passes.
    fn keep_helpers(&self) -> String {
        let mut tys: Vec<Type> = Vec::new();
        for &h in self.plan.vertex.iter().chain(&self.plan.fragment) {
            if let Some(o) = self.kept(h) {
                let t = self.p.node(o).ty;
                if !tys.contains(&t) {
                    tys.push(t);
                }
            }
        }
        tys.iter()
            .map(|&t| format!("fn {}(x: {1}) -> {1} {{\n    return x;\n}}\n\n", self.keep_name(t), self.ty(t)))
            .collect()
    }

    fn expr(&self, h: Handle, stage: Level) -> String {
        let n = self.p.node(h);
        let kept = self.kept(h);
        let r = |x: &Handle| match kept {
            Some(k) if k == *x => format!("{}({})", self.keep_name(self.p.node(k).ty), self.r(*x, stage)),
            _ => self.r(*x, stage),
        };
        let ty_of = |x: &Handle| self.p.node(*x).ty;
        match &n.op {
            Op::Unary(UnaryOp::Neg, a) => format!("-({})", r(a)),
            Op::Unary(UnaryOp::Not, a) => format!("!({})", r(a)),
            Op::Binary(BinaryOp::Div, a, b) if ty_of(a).matrix_size().is_some() => {
                format!("({} * (1.0 / {}))", r(a), r(b))
            }
            Op::Binary(op, a, b) => format!("({} {} {})", r(a), op.as_str(), r(b)),
            Op::Index(a, i) if ty_of(a).matrix_size().is_some() => format!("transpose({})[{i}]", r(a)),
            Op::Index(a, i) => format!("{}[{i}]", r(a)),
            Op::Construct(v) if v.len() == 1 && ty_of(&v[0]) == n.ty => r(&v[0]),
            Op::Construct(v) => format!("{}({})", self.ty(n.ty), v.iter().map(r).collect::<Vec<_>>().join(", ")),
            Op::Rows(v) => format!("transpose({}({}))", self.ty(n.ty), v.iter().map(r).collect::<Vec<_>>().join(", ")),
            Op::Call(f, args) => self.call(*f, args, n.ty, stage, kept),
            Op::Promote(a) => r(a),
            Op::Const(_) | Op::Bool(_) | Op::Input(_) => self.r(h, stage),
        }
    }

    fn call(&self, f: Builtin, args: &[Handle], ty: Type, stage: Level, kept: Option<Handle>) -> String {
        let a: Vec<String> = args
            .iter()
            .map(|x| match kept {
                Some(k) if k == *x => format!("{}({})", self.keep_name(self.p.node(k).ty), self.r(*x, stage)),
                _ => self.r(*x, stage),
            })
            .collect();
        let at = |i: usize| self.p.node(args[i]).ty;
        let s = |i: usize| self.splat(a[i].clone(), at(i), ty);
        let wgsl = self.t == Target::Wgsl;
        use Builtin as B;
        match f {
            B::Frac => format!("fract({})", a[0]),
            B::Dot if at(0).float_size() == Some(1) => format!("({} * {})", a[0], a[1]),
            B::Normalize if ty.float_size().unwrap_or(1) > 1 => {
                format!("rtsl_normalize{}({})", ty.float_size().unwrap_or(3), a[0])
            }
            B::Normalize => format!("sign({})", a[0]),
            // The reference's `rsqrt(±0) = ±∞` (both targets leave x <= 0 undefined).
            B::Rsqrt if self.known(args[0], |x| x > 0.0) => {
                format!("{}({})", if wgsl { "inverseSqrt" } else { "inversesqrt" }, a[0])
            }
            B::Rsqrt => {
                let r = format!("{}({})", if wgsl { "inverseSqrt" } else { "inversesqrt" }, a[0]);
                let one = self.splat("1.0".into(), Type::Float(1), ty);
                self.choose(&self.is_zero(&a[0], ty), &format!("({one} / {})", a[0]), &r, ty)
            }
            B::Rcp => format!("(1.0 / {})", a[0]),
            B::Clamp01 => format!(
                "clamp({}, {}, {})",
                a[0],
                self.splat("0.0".into(), Type::Float(1), ty),
                self.splat("1.0".into(), Type::Float(1), ty)
            ),
            B::Lerp => format!("mix({}, {}, {})", s(0), s(1), s(2)),
            B::Min | B::Max => format!("{f}({}, {})", s(0), s(1)),
            // `pow(±0, 0) = 1` in the reference; GPUs often give NaN (exp2(0 · -∞)).
            B::Pow if self.known(args[1], |y| y != 0.0) => format!("pow({}, {})", s(0), s(1)),
            B::Pow => {
                let one = self.splat("1.0".into(), Type::Float(1), ty);
                // x = y = 0 exactly when |x| + |y| = 0 (NaN is not zero).
                let both = self.is_zero(&format!("(abs({}) + abs({}))", s(0), s(1)), ty);
                self.choose(&both, &one, &format!("pow({}, {})", s(0), s(1)), ty)
            }
            // `min(max(x, lo), hi)`, the reference's definition, also when
            // lo > hi (both targets leave that undefined for `clamp`).
            B::Clamp
                if self.known(args[1], |_| true) && self.known(args[2], |_| true) && self.ordered(args[1], args[2]) =>
            {
                format!("clamp({}, {}, {})", s(0), s(1), s(2))
            }
            B::Clamp => format!("min(max({}, {}), {})", s(0), s(1), s(2)),
            // WGSL's select takes scalars and vectors: a matrix column by column.
            B::Select if wgsl && ty.matrix_size().is_some() => {
                let k = ty.matrix_size().unwrap_or(4);
                let cols: Vec<String> =
                    (0..k).map(|i| format!("select({}[{i}], {}[{i}], {})", a[2], a[1], a[0])).collect();
                format!("{}({})", self.ty(ty), cols.join(", "))
            }
            B::Select if wgsl => format!("select({}, {}, {})", a[2], a[1], a[0]),
            B::Select => format!("({} ? {} : {})", a[0], a[1], a[2]),
            B::Rgb if at(0) == Type::Float(3) => a[0].clone(),
            B::Rgb => format!("{}.xyz", a[0]),
            B::Alpha => format!("{}.w", a[0]),
            B::Affine => format!("{}({}[0].xyz, {}[1].xyz, {}[2].xyz)", self.ty(Type::Matrix3), a[0], a[0], a[0]),
            B::Invert if wgsl => format!("rtsl_inverse{}({})", if ty == Type::Matrix3 { 3 } else { 4 }, a[0]),
            B::Invert => format!("inverse({})", a[0]),
            B::Ddx => format!("{}({})", if wgsl { "dpdx" } else { "dFdx" }, a[0]),
            // Both targets' window y grows downwards; RTSL's (`xyz_screen`) upwards.
            B::Ddy => format!("(-{}({}))", if wgsl { "dpdy" } else { "dFdy" }, a[0]),
            B::XyzScreen => {
                let (c, vp) =
                    if wgsl { ("fin.frag_coord", "u.rtsl_viewport") } else { ("gl_FragCoord", "u.rtsl_viewport") };
                let v4 = self.ty(Type::Float(4));
                format!("{v4}({c}.x, {vp}.y - {c}.y, {c}.z, 1.0)")
            }
            B::Texture | B::Texture3d | B::TextureCube => {
                let c = &a[1];
                let coord = match (f.tex(), at(1).float_size()) {
                    (Some(TexDim::D2), Some(2)) | (Some(TexDim::D3), Some(3)) | (Some(TexDim::Cube), _) => c.clone(),
                    (Some(TexDim::D2), Some(3)) => format!("{c}.xy"),
                    (Some(TexDim::D2), _) => format!("({c}.xy / {c}.w)"),
                    (Some(TexDim::D3) | None, _) => format!("({c}.xyz / {c}.w)"),
                };
                if wgsl {
                    format!("textureSample({0}_tex, {0}_smp, {coord})", a[0])
                } else {
                    format!("texture({}, {coord})", a[0])
                }
            }
            // The same name and meaning in both dialects.
            B::Dot
            | B::Cross
            | B::Length
            | B::Distance
            | B::Abs
            | B::Floor
            | B::Sqrt
            | B::Exp2
            | B::Log2
            | B::Sin
            | B::Cos
            | B::Transpose => format!("{f}({})", a.join(", ")),
            // Lowering expands it over the lights; the validator rejects it,
            // and so would naga or glslang if it ever got this far.
            B::Integrate => format!("rtsl_unexpanded_integrate({})", a.join(", ")),
        }
    }

    fn source_comment(&self, h: Handle) -> String {
        format!("// {}", self.places.of(self.p.node(h).span))
    }

    fn body(&self, out: &mut String, nodes: &[Handle], stage: Level) {
        for &h in nodes {
            let n = self.p.node(h);
            if matches!(n.op, Op::Promote(_) | Op::Input(_)) {
                continue;
            }
            let name = &self.plan.names[h.0 as usize];
            let e = self.expr(h, stage);
            let c = self.source_comment(h);
            match self.t {
                Target::Wgsl => writeln!(out, "    let {name} = {e}; {c}").ok(),
                Target::Glsl => writeln!(out, "    {} {name} = {e}; {c}", self.ty(n.ty)).ok(),
            };
        }
    }

    /// Does a GPU stage call built-in `f` with a result of type `ty`?
    fn uses(&self, f: Builtin, ty: Type) -> bool {
        self.plan.vertex.iter().chain(&self.plan.fragment).any(|&h| {
            let n = self.p.node(h);
            matches!(n.op, Op::Call(g, _) if g == f) && n.ty == ty
        })
    }

    fn uses_inverse(&self, k: u8) -> bool {
        self.uses(Builtin::Invert, if k == 3 { Type::Matrix3 } else { Type::Matrix4 })
    }

    /// `normalize` of a zero vector is the zero vector in the reference
    /// numerics (docs/numerics.md); GPUs leave it undefined, so the back
    /// ends guard it.
    fn normalize_helpers(&self) -> String {
        let mut o = String::new();
        for n in 2..=4u8 {
            let ty = Type::Float(n);
            if !self.uses(Builtin::Normalize, ty) {
                continue;
            }
            let t = self.ty(ty);
            match self.t {
                Target::Wgsl => writeln!(
                    o,
                    "fn rtsl_normalize{n}(v: {t}) -> {t} {{\n    let d = dot(v, v);\n    return select(v * inverseSqrt(d), v, d == 0.0);\n}}\n"
                ),
                Target::Glsl => writeln!(
                    o,
                    "{t} rtsl_normalize{n}({t} v) {{\n    float d = dot(v, v);\n    return d == 0.0 ? v : v * inversesqrt(d);\n}}\n"
                ),
            }
            .ok();
        }
        o
    }

    fn wgsl(&self) -> String {
        let p = self.plan;
        let mut o = format!("// Generated by rtsl from surface shader `{}`.\n\n", self.p.shader);
        o.push_str("struct Uniforms {\n");
        for u in &p.uniforms {
            let ty = Type::from_keyword(u.ty).unwrap_or(Type::Float(4));
            writeln!(o, "    {}: {}, // offset {}", u.name, self.storage_ty(ty), u.offset).ok();
        }
        if p.uniforms.is_empty() {
            o.push_str("    rtsl_unused: vec4<f32>,\n");
        }
        o.push_str("}\n\n@group(0) @binding(0) var<uniform> u: Uniforms;\n");
        for t in &p.textures {
            let kind = match t.dimension {
                "3D" => "texture_3d<f32>",
                "cube" => "texture_cube<f32>",
                _ => "texture_2d<f32>",
            };
            writeln!(o, "@group(0) @binding({}) var {}_tex: {kind};", t.binding, t.name).ok();
            writeln!(o, "@group(0) @binding({}) var {}_smp: sampler;", t.binding + 1, t.name).ok();
        }
        o.push_str("\nstruct VertexInput {\n");
        for a in &p.attributes {
            self.io_fields(&mut o, a.location, &a.name, a.ty);
        }
        if p.attributes.is_empty() {
            o.push_str("    @builtin(vertex_index) rtsl_index: u32,\n");
        }
        o.push_str("}\n\nstruct VertexOutput {\n    @builtin(position) frag_coord: vec4<f32>,\n");
        for v in &p.interpolants {
            self.io_fields(&mut o, v.location, &v.name, v.ty);
        }
        o.push_str("}\n\n");
        o.push_str(&self.normalize_helpers());
        o.push_str(&self.keep_helpers());
        if self.uses_inverse(3) {
            o.push_str(WGSL_INVERSE3);
        }
        if self.uses_inverse(4) {
            o.push_str(WGSL_INVERSE4);
        }
        o.push_str("@vertex\nfn vs_main(vin: VertexInput) -> VertexOutput {\n    var out: VertexOutput;\n");
        self.body(&mut o, &p.vertex, Level::Vertex);
        for v in &p.interpolants {
            let ty = self.p.node(v.node).ty;
            let value = self.store(self.r(v.node, Level::Vertex), ty);
            match ty.matrix_size() {
                Some(k) => (0..k).for_each(|i| {
                    writeln!(o, "    out.{}_c{i} = {value}[{i}];", v.name).ok();
                }),
                None => {
                    writeln!(o, "    out.{} = {value};", v.name).ok();
                }
            }
        }
        writeln!(o, "    out.frag_coord = {};\n    return out;\n}}\n", self.r(self.p.position, Level::Vertex)).ok();
        o.push_str("@fragment\nfn fs_main(fin: VertexOutput) -> @location(0) vec4<f32> {\n");
        self.body(&mut o, &p.fragment, Level::Fragment);
        writeln!(o, "    return {};\n}}", self.r(self.p.color, Level::Fragment)).ok();
        o
    }

    fn glsl_stage(&self, stage: Level) -> String {
        let p = self.plan;
        let mut o = format!(
            "#version 450\n// Generated by rtsl from surface shader `{}`: {} program.\n\n",
            self.p.shader,
            if stage == Level::Vertex { "vertex" } else { "fragment" }
        );
        o.push_str("layout(std140, set = 0, binding = 0) uniform Uniforms {\n");
        for u in &p.uniforms {
            let ty = Type::from_keyword(u.ty).unwrap_or(Type::Float(4));
            writeln!(o, "    {} {}; // offset {}", self.storage_ty(ty), u.name, u.offset).ok();
        }
        if p.uniforms.is_empty() {
            o.push_str("    vec4 rtsl_unused;\n");
        }
        o.push_str("} u;\n");
        if stage == Level::Fragment {
            for t in &p.textures {
                let kind = match t.dimension {
                    "3D" => "sampler3D",
                    "cube" => "samplerCube",
                    _ => "sampler2D",
                };
                writeln!(o, "layout(set = 0, binding = {}) uniform {kind} {};", t.binding, t.name).ok();
            }
        }
        o.push('\n');
        let dir = if stage == Level::Vertex { "out" } else { "in" };
        if stage == Level::Vertex {
            for a in &p.attributes {
                let ty = Type::from_keyword(a.ty).unwrap_or(Type::Float(4));
                writeln!(o, "layout(location = {}) in {} a_{};", a.location, self.storage_ty(ty), a.name).ok();
            }
        }
        for v in &p.interpolants {
            let ty = Type::from_keyword(v.ty).unwrap_or(Type::Float(4));
            writeln!(
                o,
                "layout(location = {}) {}{dir} {} {};",
                v.location,
                self.flat(v.ty),
                self.storage_ty(ty),
                v.name
            )
            .ok();
        }
        if stage == Level::Fragment {
            o.push_str("layout(location = 0) out vec4 rtsl_color;\n");
        }
        o.push('\n');
        o.push_str(&self.normalize_helpers());
        o.push_str("void main() {\n");
        if stage == Level::Vertex {
            self.body(&mut o, &p.vertex, Level::Vertex);
            for v in &p.interpolants {
                let ty = self.p.node(v.node).ty;
                writeln!(o, "    {} = {};", v.name, self.store(self.r(v.node, Level::Vertex), ty)).ok();
            }
            writeln!(o, "    gl_Position = {};", self.r(self.p.position, Level::Vertex)).ok();
        } else {
            self.body(&mut o, &p.fragment, Level::Fragment);
            writeln!(o, "    rtsl_color = {};", self.r(self.p.color, Level::Fragment)).ok();
        }
        o.push_str("}\n");
        o
    }
}

const WGSL_INVERSE3: &str = "fn rtsl_inverse3(m: mat3x3<f32>) -> mat3x3<f32> {
    let a = m[0];
    let b = m[1];
    let c = m[2];
    let r0 = cross(b, c);
    let r1 = cross(c, a);
    let r2 = cross(a, b);
    let det = dot(a, r0);
    return transpose(mat3x3<f32>(r0, r1, r2)) * (1.0 / det);
}

";

const WGSL_INVERSE4: &str = "fn rtsl_inverse4(m: mat4x4<f32>) -> mat4x4<f32> {
    let a = m[0]; let b = m[1]; let c = m[2]; let d = m[3];
    let s0 = a.x * b.y - b.x * a.y; let s1 = a.x * b.z - b.x * a.z; let s2 = a.x * b.w - b.x * a.w;
    let s3 = a.y * b.z - b.y * a.z; let s4 = a.y * b.w - b.y * a.w; let s5 = a.z * b.w - b.z * a.w;
    let c5 = c.z * d.w - d.z * c.w; let c4 = c.y * d.w - d.y * c.w; let c3 = c.y * d.z - d.y * c.z;
    let c2 = c.x * d.w - d.x * c.w; let c1 = c.x * d.z - d.x * c.z; let c0 = c.x * d.y - d.x * c.y;
    let inv = 1.0 / (s0 * c5 - s1 * c4 + s2 * c3 + s3 * c2 - s4 * c1 + s5 * c0);
    return mat4x4<f32>(
        vec4<f32>(b.y * c5 - b.z * c4 + b.w * c3, -a.y * c5 + a.z * c4 - a.w * c3, d.y * s5 - d.z * s4 + d.w * s3, -c.y * s5 + c.z * s4 - c.w * s3),
        vec4<f32>(-b.x * c5 + b.z * c2 - b.w * c1, a.x * c5 - a.z * c2 + a.w * c1, -d.x * s5 + d.z * s2 - d.w * s1, c.x * s5 - c.z * s2 + c.w * s1),
        vec4<f32>(b.x * c4 - b.y * c2 + b.w * c0, -a.x * c4 + a.y * c2 - a.w * c0, d.x * s4 - d.y * s2 + d.w * s0, -c.x * s4 + c.y * s2 - c.w * s0),
        vec4<f32>(-b.x * c3 + b.y * c1 - b.z * c0, a.x * c3 - a.y * c1 + a.z * c0, -d.x * s3 + d.y * s1 - d.z * s0, c.x * s3 - c.y * s1 + c.z * s0)) * inv;
}

";
