//! Lowering a checked surface shader and its bound lights to the stage IR:
//! calls are inlined, per-light values become one node per light,
//! `integrate` their sum, and every stored value is promoted to the
//! frequency the frequency table gives its variable (no recomputation).

// Keys are ops, spans and ids: FxHash, not the DoS-safe default.
use rustc_hash::FxHashMap as HashMap;

use rtsl_ir::builtin::FreqRule;
use rtsl_ir::numerics::{self, Precision, Value};
use rtsl_ir::predefined::PREDEFINED;
use rtsl_ir::{Bits, Builtin, Handle, Input, Light, Node, Op, Predefined, Program, Type};

use crate::check::freq::{DeclKind, Freq, FreqTable};
use crate::check::sema::{Callee, Res};
use crate::source::Span;
use crate::syntax::ast::*;
use crate::Analysis;

/// A literal's value: beyond the 32-bit range it is the largest float of
/// its sign (`literal-overflow` says so), on every target and in the
/// reference alike.
pub fn literal(x: f64) -> f64 {
    if (x as f32).is_finite() {
        x
    } else {
        (f32::MAX as f64).copysign(x)
    }
}

/// A light instance to build with: `None` is the built-in `default_light`.
#[derive(Clone, Debug)]
pub struct LightBinding {
    pub shader: Option<FnId>,
    pub position: [f64; 4],
    /// Initial values of the light shader's parameters, by name.
    pub values: Vec<(String, Vec<f64>)>,
}

impl LightBinding {
    /// The headlight of the default binding.
    pub fn default_light() -> LightBinding {
        LightBinding { shader: None, position: [0.0, 0.0, 0.0, 1.0], values: Vec::new() }
    }
}

/// A value during lowering: one node, or one per bound light.
#[derive(Clone, Debug)]
enum V {
    One(Handle),
    Lights(Vec<Handle>),
}

/// Which optimisations run while the IR is built. Both are on for real
/// builds; tests turn them off to check that they change no result.
#[derive(Copy, Clone, Debug)]
pub struct Passes {
    /// Fold float arithmetic whose operands are all constants.
    pub fold: bool,
    /// Share structurally equal nodes (common-subexpression elimination).
    pub cse: bool,
}

impl Default for Passes {
    fn default() -> Passes {
        Passes { fold: true, cse: true }
    }
}

pub fn build(
    a: &Analysis,
    shader: FnId,
    lights: &[LightBinding],
    deformation: Option<FnId>,
    table: &FreqTable,
) -> Result<Program, Vec<crate::Diagnostic>> {
    build_with(a, shader, lights, deformation, table, Passes::default())
}

/// Lowers `shader` with `lights` and an optional deformation shader, whose
/// result replaces `__position` everywhere downstream (P, Pobj, the clip
/// position). The errors are those only lowering can see, with every call
/// inlined and every constant folded: component indices that are not a
/// known whole number in range.
pub fn build_with(
    a: &Analysis,
    shader: FnId,
    lights: &[LightBinding],
    deformation: Option<FnId>,
    table: &FreqTable,
    passes: Passes,
) -> Result<Program, Vec<crate::Diagnostic>> {
    let mut levels = HashMap::default();
    for e in &table.entries {
        if let (Some(f), Some(s)) = (e.freq, e.shader) {
            if s == shader || Some(s) == deformation || lights.iter().any(|l| l.shader == Some(s)) {
                levels.insert((e.span, e.call_path.clone(), e.kind), f);
            }
        }
    }
    let mut b = Builder {
        a,
        passes,
        levels,
        nodes: Vec::new(),
        intern: HashMap::default(),
        predefined: HashMap::default(),
        constants: HashMap::default(),
        path: Vec::new(),
        light: None,
        n_lights: lights.len().max(1),
        cl: Vec::new(),
        deformed: None,
        context: Vec::new(),
        errors: Vec::new(),
    };
    let mut deformation_info = None;
    if let Some(d) = deformation {
        let f = a.ast.function(d);
        let (args, params) = b.shader_inputs(f, |index, name| Input::DeformParam { index, name });
        let r = b.function(d, args);
        let r = b.one(r);
        b.deformed = Some(r);
        // What the deformation shader read (`__position` itself) must not
        // stand for the deformed values downstream.
        b.predefined.clear();
        deformation_info = Some((f.name.name.clone(), params));
    }
    let lights: Vec<LightBinding> =
        if lights.is_empty() { vec![LightBinding::default_light()] } else { lights.to_vec() };
    // Each light's colour, evaluated in light context.
    let mut program_lights = Vec::new();
    for (i, l) in lights.iter().enumerate() {
        let span = a.ast.function(shader).name.span;
        let (name, params, cl) = match l.shader {
            None => {
                let one = b.constant(vec![1.0; 4], span);
                ("default_light".to_string(), Vec::new(), one)
            }
            Some(ls) => {
                let f = a.ast.function(ls);
                b.light = Some(i);
                let mut args = Vec::new();
                let mut params = Vec::new();
                for (pi, p) in f.params.iter().enumerate() {
                    let ty = p.ty.unwrap_or(Type::Error);
                    let init =
                        l.values.iter().find(|(n, _)| *n == p.name.name).map(|(_, v)| v.clone()).unwrap_or_default();
                    params.push((p.name.name.clone(), ty, init));
                    let input = Input::LightParam { light: i, index: pi, name: p.name.name.clone() };
                    args.push(V::One(b.input(input, ty, Level::PrimitiveGroup, p.name.span)));
                }
                let r = b.function(ls, args);
                b.light = None;
                (f.name.name.clone(), params, b.one(r))
            }
        };
        b.cl.push(cl);
        program_lights.push(Light { shader: name, position: l.position, params });
    }
    let f = a.ast.function(shader);
    let (args, params) = b.shader_inputs(f, |index, name| Input::Param { index, name });
    let color = b.function(shader, args);
    let color = b.one(color);
    let span = f.name.span;
    let mvp = b.predefined_input(Predefined::ApiMvp, span);
    let pos = b.predefined_input(Predefined::ApiPosition, span);
    let position = b.mk(Op::Binary(BinaryOp::Mul, mvp, pos), Type::Float(4), span);
    let program = Program {
        shader: f.name.name.clone(),
        nodes: b.nodes,
        color,
        position,
        lights: program_lights,
        params,
        deformation: deformation_info,
        context: b.context,
    };
    if !b.errors.is_empty() {
        crate::diagnostic::sort_and_dedup(&mut b.errors);
        return Err(b.errors);
    }
    debug_assert_eq!(rtsl_ir::validate::validate(&program), Ok(()), "lowering broke an IR invariant");
    Ok(program)
}

/// `dead-parameter` warnings: parameters of `shader` that are read but
/// reach no output of its lowered program `p`.
pub fn dead_parameters(a: &Analysis, shader: FnId, p: &Program) -> Vec<crate::Diagnostic> {
    let live = p.live();
    let f = a.ast.function(shader);
    let read = &a.sema.fns[shader.0 as usize].params_read;
    let mut out = Vec::new();
    for (i, param) in f.params.iter().enumerate() {
        let reaches = p
            .nodes
            .iter()
            .enumerate()
            .any(|(k, n)| live[k] && matches!(&n.op, Op::Input(Input::Param { index, .. }) if *index == i));
        if read.get(i).copied().unwrap_or(false) && !reaches && !param.name.name.starts_with('_') {
            out.push(
                crate::Diagnostic::new(
                    crate::Code::DeadParameter,
                    param.name.span,
                    format!("parameter `{}` reaches no output", param.name.name),
                )
                .label("read only by values that are never used")
                .note("the compiled program has no input for it"),
            );
        }
    }
    out
}

struct Builder<'a> {
    a: &'a Analysis,
    passes: Passes,
    levels: HashMap<(Span, Vec<Span>, DeclKind), Freq>,
    nodes: Vec<Node>,
    intern: HashMap<(Op, Level), Handle>,
    predefined: HashMap<(Predefined, Option<usize>), V>,
    constants: HashMap<u32, Handle>,
    path: Vec<Span>,
    /// The light whose shader is being lowered.
    light: Option<usize>,
    n_lights: usize,
    cl: Vec<Handle>,
    /// The deformation shader's result, which stands for `__position`.
    deformed: Option<Handle>,
    /// Nodes made by the lighting context's formulas ([`Program::context`]).
    context: Vec<Handle>,
    errors: Vec<crate::Diagnostic>,
}

impl Builder<'_> {
    /// One input per parameter of a surface or deformation shader, at the
    /// frequency the table gives it.
    #[allow(clippy::type_complexity)]
    fn shader_inputs(
        &mut self,
        f: &Function,
        input: fn(usize, String) -> Input,
    ) -> (Vec<V>, Vec<(String, Type, Level)>) {
        let mut args = Vec::new();
        let mut params = Vec::new();
        for (i, p) in f.params.iter().enumerate() {
            let ty = p.ty.unwrap_or(Type::Error);
            let level = self.level(p.name.span, DeclKind::Parameter).map_or(Level::Vertex, |f| f.level);
            params.push((p.name.name.clone(), ty, level));
            args.push(V::One(self.input(input(i, p.name.name.clone()), ty, level, p.name.span)));
        }
        (args, params)
    }

    fn level(&self, span: Span, kind: DeclKind) -> Option<Freq> {
        self.levels.get(&(span, self.path.clone(), kind)).copied()
    }

    fn stage_of(&self, op: &Op) -> Level {
        let max = |hs: &[Handle]| hs.iter().map(|h| self.nodes[h.0 as usize].stage).max().unwrap_or(Level::Constant);
        match op {
            Op::Const(_) | Op::Bool(_) => Level::Constant,
            Op::Input(_) | Op::Promote(_) => unreachable_stage(),
            Op::Unary(_, a) | Op::Index(a, _) => max(&[*a]),
            Op::Binary(_, a, b) => max(&[*a, *b]),
            Op::Construct(v) | Op::Rows(v) => max(v),
            Op::Call(b, v) => match b.freq() {
                FreqRule::Fragment => Level::Fragment,
                FreqRule::Join | FreqRule::Integrate => max(v),
            },
        }
    }

    /// Adds (or finds) a node; folds constant operations.
    fn mk(&mut self, op: Op, ty: Type, span: Span) -> Handle {
        let stage = self.stage_of(&op);
        if let Some(folded) = self.passes.fold.then(|| self.fold(&op)).flatten() {
            return self.value(folded, span);
        }
        self.push(op, ty, stage, span)
    }

    fn push(&mut self, op: Op, ty: Type, stage: Level, span: Span) -> Handle {
        // Inputs are always shared: one node per input keeps the interface
        // a set, whatever the passes.
        let share = self.passes.cse || matches!(op, Op::Input(_));
        if let Some(&h) = share.then(|| self.intern.get(&(op.clone(), stage))).flatten() {
            return h;
        }
        let h = Handle(self.nodes.len() as u32);
        self.nodes.push(Node { op: op.clone(), ty, stage, span, name: None });
        self.intern.insert((op, stage), h);
        h
    }

    fn constant(&mut self, v: Vec<f64>, span: Span) -> Handle {
        let ty = match v.len() {
            9 => Type::Matrix3,
            16 => Type::Matrix4,
            n => Type::Float(n as u8),
        };
        self.push(Op::Const(v.into_iter().map(|x| Bits(x.to_bits())).collect()), ty, Level::Constant, span)
    }

    /// The value of a constant node.
    fn const_of(&self, h: Handle) -> Option<Value> {
        match &self.nodes[h.0 as usize].op {
            Op::Const(bits) => {
                let c: Vec<f64> = bits.iter().map(|b| b.get()).collect();
                match c.len() {
                    9 | 16 => {
                        let k = if c.len() == 9 { 3 } else { 4 };
                        let rows: Option<Vec<Value>> = c.chunks(k).map(Value::vector).collect();
                        numerics::construct(&rows?, true, Precision::F64).ok()
                    }
                    _ => Value::vector(&c),
                }
            }
            Op::Bool(b) => Some(Value::Bool(*b)),
            _ => None,
        }
    }

    /// `op` evaluated with the reference numerics (f64) when `known` gives
    /// every operand's value: what constant folding and index resolution
    /// share. Texture lookups and the other fragment-only built-ins, and
    /// results that are not finite, are left to run time.
    fn evaluate(&self, op: &Op, known: &mut dyn FnMut(&Self, Handle) -> Option<Value>) -> Option<Value> {
        let p = Precision::F64;
        let mut all = |hs: &[Handle]| hs.iter().map(|&h| known(self, h)).collect::<Option<Vec<Value>>>();
        let v = match op {
            Op::Unary(op, a) => numerics::unary(*op, &all(&[*a])?[0], p).ok()?,
            Op::Binary(op, a, b) => {
                let v = all(&[*a, *b])?;
                numerics::binary(*op, &v[0], &v[1], p).ok()?
            }
            Op::Index(a, i) => numerics::index(&all(&[*a])?[0], &Value::scalar(*i as f64), p).ok()?,
            Op::Construct(hs) => numerics::construct(&all(hs)?, false, p).ok()?,
            Op::Rows(hs) => numerics::construct(&all(hs)?, true, p).ok()?,
            Op::Call(b, hs) if b.freq() == FreqRule::Join => {
                numerics::call(*b, &all(hs)?, p, &numerics::NoTextures, &numerics::FragmentInputs::default()).ok()?
            }
            _ => return None,
        };
        (v.is_finite() && !matches!(v, Value::Texref(_))).then_some(v)
    }

    /// Constant folding: the value of `op` when all its operands are constants.
    fn fold(&self, op: &Op) -> Option<Value> {
        self.evaluate(op, &mut |b, h| b.const_of(h))
    }

    /// The value of node `h` if it depends on constants only, folded or
    /// not (component indices are resolved whatever the passes).
    fn known(&self, h: Handle, depth: usize) -> Option<Value> {
        if let Some(v) = self.const_of(h) {
            return Some(v);
        }
        if depth > 64 {
            return None;
        }
        let op = self.nodes[h.0 as usize].op.clone();
        self.evaluate(&op, &mut |b, o| b.known(o, depth + 1))
    }

    /// A node holding a folded value.
    fn value(&mut self, v: Value, span: Span) -> Handle {
        match v {
            Value::Bool(b) => self.push(Op::Bool(b), Type::Bool, Level::Constant, span),
            Value::Matrix(m) => {
                let c: Vec<f64> =
                    (0..m.size()).flat_map(|i| m.row(i).map(|r| r.as_slice().to_vec()).unwrap_or_default()).collect();
                self.constant(c, span)
            }
            Value::Float(x) => self.constant(x.as_slice().to_vec(), span),
            // Not a value `evaluate` returns.
            Value::Texref(_) => self.constant(vec![0.0], span),
        }
    }

    /// The component a constant index selects, or the diagnostic: the index
    /// must be known when the shader is compiled, whole and in range.
    fn component(&mut self, index: Handle, count: u8, base_ty: Type, span: Span) -> u8 {
        let known = self.known(index, 0).and_then(|v| v.as_scalar());
        let problem = match known {
            Some(x) => match crate::check::sema::index_problem(x, count, base_ty, span) {
                None => return x as u8,
                Some(d) => d,
            },
            None => crate::Diagnostic::new(
                crate::Code::TypeIndexUnknown,
                span,
                "component index is not known when the shader is compiled",
            )
            .label("not a constant of the program text")
            .note("indices must fold to a number: literals, `constant` variables and calls on them; a `constant` shader parameter is set per draw"),
        };
        let problem = match self.path.last() {
            Some(&call) => {
                let (line, _) = self.a.sources.line_col(call);
                problem.note(format!("with the arguments of the call on line {line}"))
            }
            None => problem,
        };
        self.errors.push(problem);
        0
    }

    fn input(&mut self, input: Input, ty: Type, stage: Level, span: Span) -> Handle {
        self.push(Op::Input(input), ty, stage, span)
    }

    fn predefined_input(&mut self, pre: Predefined, span: Span) -> Handle {
        if let (Some(h), Predefined::ApiPosition) = (self.deformed, pre) {
            return h;
        }
        let pre = match pre {
            Predefined::ApiObjnormal => Predefined::ApiNormal,
            Predefined::ApiObjbinormal => Predefined::ApiBinormal,
            p => p,
        };
        let def = pre.def();
        self.input(Input::Predefined(pre), def.ty, def.level, span)
    }

    fn promote(&mut self, h: Handle, to: Level) -> Handle {
        let n = &self.nodes[h.0 as usize];
        if n.stage >= to || n.stage == Level::Constant {
            return h;
        }
        let (ty, span) = (n.ty, n.span);
        self.push(Op::Promote(h), ty, to, span)
    }

    fn one(&mut self, v: V) -> Handle {
        match v {
            V::One(h) => h,
            // A per-light value where one is needed: already diagnosed
            // (`freq-perlight-escape`); take the first light's.
            V::Lights(hs) => hs[0],
        }
    }

    fn name(&mut self, h: Handle, name: &str) {
        let n = &mut self.nodes[h.0 as usize];
        if n.name.is_none() && !matches!(n.op, Op::Const(_) | Op::Input(_)) {
            n.name = Some(name.to_string());
        }
        // A promoted value is emitted as the value it promotes: name that.
        if let Op::Promote(inner) = n.op {
            self.name(inner, name);
        }
    }

    fn map(&mut self, vs: &[V], f: &mut dyn FnMut(&mut Self, &[Handle]) -> Handle) -> V {
        let lights = vs.iter().find_map(|v| match v {
            V::Lights(hs) => Some(hs.len()),
            V::One(_) => None,
        });
        match lights {
            None => {
                let hs: Vec<Handle> = vs.iter().map(|v| if let V::One(h) = v { *h } else { Handle(0) }).collect();
                V::One(f(self, &hs))
            }
            Some(n) => V::Lights(
                (0..n)
                    .map(|i| {
                        let hs: Vec<Handle> = vs
                            .iter()
                            .map(|v| match v {
                                V::One(h) => *h,
                                V::Lights(ls) => ls[i.min(ls.len() - 1)],
                            })
                            .collect();
                        f(self, &hs)
                    })
                    .collect(),
            ),
        }
    }

    /// Inlines `f` with these argument values.
    fn function(&mut self, f: FnId, args: Vec<V>) -> V {
        let a = self.a;
        let func = a.ast.function(f);
        let sf = &a.sema.fns[f.0 as usize];
        let mut params: Vec<V> = Vec::with_capacity(args.len());
        for (p, v) in func.params.iter().zip(args) {
            let v = self.store(v, p.name.span, DeclKind::Parameter, &p.name.name, p.ty);
            params.push(v);
        }
        let mut locals: Vec<Option<V>> = vec![None; sf.locals.len()];
        for (si, stmt) in func.body.iter().enumerate() {
            match &stmt.kind {
                StmtKind::Decl(d) => {
                    let (Some(init), Some(&l)) = (d.init, sf.decl_local.get(&si)) else { continue };
                    let v = self.expr(init, &params, &locals);
                    locals[l as usize] = Some(self.store(v, d.name.span, DeclKind::Variable, &d.name.name, d.ty));
                }
                StmtKind::Assign { target, value: Some(value) } => {
                    let v = self.expr(*value, &params, &locals);
                    match sf.assign_target.get(&si) {
                        Some(Res::Local(l)) => {
                            let (span, ty) = (sf.locals[*l as usize].name.span, sf.locals[*l as usize].ty);
                            locals[*l as usize] = Some(self.store(v, span, DeclKind::Variable, &target.name, ty));
                        }
                        Some(Res::Param(p)) => {
                            let (span, ty) = (func.params[*p as usize].name.span, func.params[*p as usize].ty);
                            params[*p as usize] = self.store(v, span, DeclKind::Parameter, &target.name, ty);
                        }
                        _ => {}
                    }
                }
                StmtKind::Return(Some(e)) => return self.expr(*e, &params, &locals),
                _ => {}
            }
        }
        V::One(self.constant(vec![0.0; 4], func.span))
    }

    /// Stores a value in a variable: promoted to the variable's frequency.
    /// Storing into a `clampf` variable clamps to [0, 1].
    fn store(&mut self, v: V, decl: Span, kind: DeclKind, name: &str, ty: Option<Type>) -> V {
        let level = self.level(decl, kind).map(|f| f.level);
        let clamp = matches!(ty, Some(Type::Clampf(_)));
        let fix = |b: &mut Self, h: Handle| {
            let h = match level {
                Some(l) => b.promote(h, l),
                None => h,
            };
            let h = if clamp {
                let t = b.nodes[h.0 as usize].ty;
                b.mk(Op::Call(Builtin::Clamp01, vec![h]), t, decl)
            } else {
                h
            };
            b.name(h, name);
            h
        };
        match v {
            V::One(h) => V::One(fix(self, h)),
            V::Lights(hs) => V::Lights(hs.into_iter().map(|h| fix(self, h)).collect()),
        }
    }

    fn expr(&mut self, e: ExprId, params: &[V], locals: &[Option<V>]) -> V {
        let a = self.a;
        let node = a.ast.expr(e);
        let ty = a.sema.ty(e);
        let span = node.span;
        match &node.kind {
            ExprKind::Number(x) => V::One(self.constant(vec![literal(*x)], span)),
            ExprKind::Bool(b) => V::One(self.push(Op::Bool(*b), Type::Bool, Level::Constant, span)),
            ExprKind::Error => V::One(self.constant(vec![0.0], span)),
            ExprKind::Paren(x) => self.expr(*x, params, locals),
            ExprKind::Name(id) => match a.sema.res(e) {
                Some(Res::Local(l)) => {
                    locals[l as usize].clone().unwrap_or_else(|| V::One(self.constant(vec![0.0], span)))
                }
                Some(Res::Param(p)) => params[p as usize].clone(),
                Some(Res::Constant(c)) => V::One(self.file_constant(c)),
                Some(Res::Predefined(p)) => self.predefined_value(PREDEFINED[p as usize].id, span),
                _ => {
                    let _ = id;
                    V::One(self.constant(vec![0.0], span))
                }
            },
            ExprKind::Unary { op, operand } => {
                let v = self.expr(*operand, params, locals);
                let op = *op;
                self.map(&[v], &mut |b, h| b.mk(Op::Unary(op, h[0]), ty, span))
            }
            ExprKind::Binary { op, lhs, rhs } => {
                let l = self.expr(*lhs, params, locals);
                let r = self.expr(*rhs, params, locals);
                let op = *op;
                self.map(&[l, r], &mut |b, h| b.mk(Op::Binary(op, h[0], h[1]), ty, span))
            }
            ExprKind::Index { base, index } => {
                let v = self.expr(*base, params, locals);
                let i = self.expr(*index, params, locals);
                let i = self.one(i);
                let base_ty = a.sema.ty(*base);
                let count = base_ty.float_size().or(base_ty.matrix_size()).unwrap_or(1);
                let k = self.component(i, count, base_ty, a.ast.expr(*index).span);
                self.map(&[v], &mut |b, h| b.mk(Op::Index(h[0], k), ty, span))
            }
            ExprKind::Brace { elems, rows } => {
                let vs: Vec<V> = elems.iter().map(|&x| self.expr(x, params, locals)).collect();
                let rows = *rows;
                self.map(&vs, &mut |b, h| {
                    b.mk(if rows { Op::Rows(h.to_vec()) } else { Op::Construct(h.to_vec()) }, ty, span)
                })
            }
            ExprKind::Call { args, .. } => {
                let vs: Vec<V> = args.iter().map(|&x| self.expr(x, params, locals)).collect();
                match a.sema.callee(e) {
                    Some(Callee::User(g)) => {
                        self.path.push(span);
                        let r = self.function(g, vs);
                        self.path.pop();
                        r
                    }
                    Some(Callee::Builtin(Builtin::Integrate)) => match vs.into_iter().next() {
                        Some(V::Lights(hs)) => {
                            let mut acc = hs[0];
                            for &h in &hs[1..] {
                                acc = self.mk(Op::Binary(BinaryOp::Add, acc, h), ty, span);
                            }
                            V::One(acc)
                        }
                        Some(V::One(h)) => {
                            // Not perlight (diagnosed): one term per light.
                            let mut acc = h;
                            for _ in 1..self.n_lights {
                                acc = self.mk(Op::Binary(BinaryOp::Add, acc, h), ty, span);
                            }
                            V::One(acc)
                        }
                        None => V::One(self.constant(vec![0.0], span)),
                    },
                    Some(Callee::Builtin(bi)) => self.map(&vs, &mut |b, h| b.mk(Op::Call(bi, h.to_vec()), ty, span)),
                    None => V::One(self.constant(vec![0.0], span)),
                }
            }
        }
    }

    fn file_constant(&mut self, c: u32) -> Handle {
        if let Some(&h) = self.constants.get(&c) {
            return h;
        }
        let a = self.a;
        let d = &a.ast.constants[c as usize];
        let h = match d.init {
            Some(init) => {
                let saved = std::mem::take(&mut self.path);
                let v = self.expr(init, &[], &[]);
                self.path = saved;
                self.one(v)
            }
            None => self.constant(vec![0.0], d.span),
        };
        self.name(h, &d.name.name);
        self.constants.insert(c, h);
        h
    }

    /// The lighting context: predefined names computed from the API inputs
    /// and the bound lights (LANGUAGE.md, "The lighting context").
    fn predefined_value(&mut self, pre: Predefined, span: Span) -> V {
        use Predefined as D;
        let per_light = pre.def().perlight;
        let key = (pre, if per_light { self.light } else { None });
        if let Some(v) = self.predefined.get(&key) {
            return v.clone();
        }
        let f3 = Type::Float(3);
        let start = self.nodes.len();
        let v = match pre {
            D::P => {
                let mv = self.predefined_input(D::ApiModelview, span);
                let pos = self.predefined_input(D::ApiPosition, span);
                V::One(self.mk(Op::Binary(BinaryOp::Mul, mv, pos), Type::Float(4), span))
            }
            D::Pobj => V::One(self.predefined_input(D::ApiPosition, span)),
            D::Ca => V::One(self.predefined_input(D::ApiAmbient, span)),
            D::E => {
                let pe = self.eye_position(span);
                let neg = self.mk(Op::Unary(UnaryOp::Neg, pe), f3, span);
                V::One(self.mk(Op::Call(Builtin::Normalize, vec![neg]), f3, span))
            }
            D::N | D::B | D::T => {
                let (m, src) = match pre {
                    D::N => (D::ApiInvmodelview3, D::ApiNormal),
                    D::B => (D::ApiModelview3, D::ApiBinormal),
                    _ => (D::ApiModelview3, D::ApiTangent),
                };
                let m = self.predefined_input(m, span);
                let v = self.predefined_input(src, span);
                let t = self.mk(Op::Binary(BinaryOp::Mul, m, v), f3, span);
                V::One(self.mk(Op::Call(Builtin::Normalize, vec![t]), f3, span))
            }
            D::L | D::H | D::Sdist | D::Cl => match self.light {
                Some(i) => V::One(self.light_value(pre, i, span)),
                None => {
                    let hs = (0..self.n_lights).map(|i| self.light_value(pre, i, span)).collect();
                    V::Lights(hs)
                }
            },
            api => V::One(self.predefined_input(api, span)),
        };
        self.context.extend((start..self.nodes.len()).map(|i| Handle(i as u32)));
        self.predefined.insert(key, v.clone());
        v
    }

    fn eye_position(&mut self, span: Span) -> Handle {
        let p = match self.predefined_value(Predefined::P, span) {
            V::One(h) => h,
            V::Lights(hs) => hs[0],
        };
        let xyz: Vec<Handle> = (0..3).map(|i| self.mk(Op::Index(p, i), Type::Float(1), span)).collect();
        let v3 = self.mk(Op::Construct(xyz), Type::Float(3), span);
        let w = self.mk(Op::Index(p, 3), Type::Float(1), span);
        self.mk(Op::Binary(BinaryOp::Div, v3, w), Type::Float(3), span)
    }

    fn light_value(&mut self, pre: Predefined, i: usize, span: Span) -> Handle {
        let f3 = Type::Float(3);
        if pre == Predefined::Cl {
            return self.cl.get(i).copied().unwrap_or_else(|| self.constant(vec![1.0; 4], span));
        }
        let lp = self.input(Input::LightPosition(i), Type::Float(4), Level::PrimitiveGroup, span);
        let pe = self.eye_position(span);
        let xyz: Vec<Handle> = (0..3).map(|k| self.mk(Op::Index(lp, k), Type::Float(1), span)).collect();
        let l3 = self.mk(Op::Construct(xyz), f3, span);
        let w = self.mk(Op::Index(lp, 3), Type::Float(1), span);
        let pw = self.mk(Op::Binary(BinaryOp::Mul, pe, w), f3, span);
        let lvec = self.mk(Op::Binary(BinaryOp::Sub, l3, pw), f3, span);
        match pre {
            Predefined::Sdist => self.mk(Op::Call(Builtin::Length, vec![lvec]), Type::Float(1), span),
            Predefined::L => self.mk(Op::Call(Builtin::Normalize, vec![lvec]), f3, span),
            _ => {
                let l = self.mk(Op::Call(Builtin::Normalize, vec![lvec]), f3, span);
                let e = match self.predefined_value(Predefined::E, span) {
                    V::One(h) => h,
                    V::Lights(hs) => hs[0],
                };
                let sum = self.mk(Op::Binary(BinaryOp::Add, l, e), f3, span);
                self.mk(Op::Call(Builtin::Normalize, vec![sum]), f3, span)
            }
        }
    }
}

/// Inputs and promotions carry their stage explicitly.
fn unreachable_stage() -> Level {
    Level::Fragment
}
