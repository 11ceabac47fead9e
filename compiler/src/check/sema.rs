//! Names, overloads and types: one pass over every body, filling side
//! tables keyed by expression id. Frequencies are a later pass
//! ([`super::freq`]) that reads these tables.

// Keys are names, statement indices and ids: FxHash, not the DoS-safe default.
use rustc_hash::FxHashMap as HashMap;

use super::prints::{self, Shape};
use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::source::{SourceMap, Span};
use crate::suggest::{self, Candidate};
use crate::syntax::ast::*;
use rtsl_ir::builtin::{self as builtins, Builtin};
use rtsl_ir::predefined::{self, PREDEFINED};
use rtsl_ir::types::{binary_result, Type};

/// What a name expression refers to.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Res {
    Local(u32),
    Param(u32),
    Constant(u32),
    Predefined(u32),
    /// A name declared in a statement lost to a syntax error.
    Broken,
}

#[derive(Copy, Clone, Debug)]
pub enum Callee {
    User(FnId),
    Builtin(Builtin),
}

#[derive(Clone, Debug)]
pub struct LocalInfo {
    pub name: Ident,
    pub ty: Option<Type>,
    pub mods: Modifiers,
    pub has_init: bool,
    /// The initialiser (for folding `constant` locals).
    pub init: Option<ExprId>,
    pub read: bool,
}

#[derive(Clone, Debug, Default)]
pub struct FnSema {
    pub locals: Vec<LocalInfo>,
    /// Statement index → the local it declares.
    pub decl_local: HashMap<usize, u32>,
    /// Statement index → the variable an assignment writes.
    pub assign_target: HashMap<usize, Res>,
    pub params_read: Vec<bool>,
    /// Functions this body calls, with the call expression.
    pub calls: Vec<(FnId, ExprId)>,
}

#[derive(Debug, Default)]
pub struct Sema {
    pub expr_ty: Vec<Type>,
    pub names: Vec<Option<Res>>,
    pub calls: Vec<Option<Callee>>,
    pub fns: Vec<FnSema>,
    pub fns_by_name: HashMap<String, Vec<FnId>>,
    pub constants_by_name: HashMap<String, u32>,
    pub constant_ty: Vec<Type>,
}

impl Sema {
    pub fn ty(&self, e: ExprId) -> Type {
        self.expr_ty.get(e.0 as usize).copied().unwrap_or(Type::Error)
    }
    pub fn res(&self, e: ExprId) -> Option<Res> {
        self.names.get(e.0 as usize).copied().flatten()
    }
    /// Whether `from`'s body calls `to`, directly or not (or is it).
    pub fn reaches(&self, from: FnId, to: FnId) -> bool {
        let mut seen = vec![false; self.fns.len()];
        let mut stack = vec![from];
        while let Some(f) = stack.pop() {
            if f == to {
                return true;
            }
            if std::mem::replace(&mut seen[f.0 as usize], true) {
                continue;
            }
            stack.extend(self.fns[f.0 as usize].calls.iter().map(|&(g, _)| g));
        }
        false
    }

    pub fn callee(&self, e: ExprId) -> Option<Callee> {
        self.calls.get(e.0 as usize).copied().flatten()
    }
}

/// Why a folded index `v` selects no component of a `count`-component
/// `base` (`type-index-not-integral`, `type-index-range`), if it does not:
/// the one rule the checker and lowering (after inlining) both apply.
pub fn index_problem(v: f64, count: u8, base: Type, span: Span) -> Option<Diagnostic> {
    if v.fract() != 0.0 {
        return Some(
            Diagnostic::new(Code::TypeIndexNotIntegral, span, format!("component index `{v}` is not a whole number"))
                .label(format!("`{base}` components are numbered 0 to {}", count - 1)),
        );
    }
    if v < 0.0 || v >= count as f64 {
        return Some(
            Diagnostic::new(Code::TypeIndexRange, span, format!("component index {v} is out of range for `{base}`"))
                .label(format!("valid indices are 0 to {}", count - 1)),
        );
    }
    None
}

/// `name(float3, texref) -> float`
pub fn signature_text(f: &Function) -> String {
    let params: Vec<&str> = f.params.iter().map(|p| p.ty.map_or("?", |t| t.name())).collect();
    format!("{}({}) -> {}", f.name.name, params.join(", "), f.ret.map_or("?", |t| t.name()))
}

pub fn analyze(ast: &Ast, sources: &SourceMap, diags: &mut Vec<Diagnostic>) -> Sema {
    analyze_inner(ast, sources, diags, None)
}

/// As [`analyze`], taking from `memo` what an earlier analysis of the same
/// file found in each function whose shape and file-level key did not
/// change, and leaving it holding this analysis' functions. The tables and
/// the diagnostics are the same.
pub(crate) fn analyze_reusing(
    ast: &Ast,
    sources: &SourceMap,
    diags: &mut Vec<Diagnostic>,
    shapes: &[Shape],
    memo: &mut Memo,
) -> Sema {
    analyze_inner(ast, sources, diags, Some((shapes, memo)))
}

/// What checking each function found in the last analysis, keyed by its
/// shape and the file-level key ([`prints::file_key`]), positions relative
/// to the function and expressions to its lowest id. Only functions whose
/// diagnostics point inside them, checked while did-you-mean suggestions
/// were still given, are kept.
pub(crate) type Memo = prints::Memo<FnOut>;

pub(crate) struct FnOut {
    /// Type, name and callee of each expression, in the shape's order.
    values: Vec<(Type, Option<Res>, Option<Callee>)>,
    sema: FnSema,
    diags: Vec<Diagnostic>,
    /// Suggestions given (the file's allowance is shared).
    suggested: usize,
}

/// `sf` moved: spans by `span`, expression ids by `id`.
fn move_fn_sema(
    sf: &FnSema,
    span: impl Fn(Span) -> Option<Span>,
    id: impl Fn(ExprId) -> Option<ExprId>,
) -> Option<FnSema> {
    let FnSema { locals, decl_local, assign_target, params_read, calls } = sf;
    let mut moved = Vec::with_capacity(locals.len());
    for l in locals {
        let LocalInfo { name, ty, mods, has_init, init, read } = l;
        let Modifiers { freq, perlight } = mods;
        moved.push(LocalInfo {
            name: Ident { name: name.name.clone(), span: span(name.span)? },
            ty: *ty,
            mods: Modifiers {
                freq: match freq {
                    Some((l, s)) => Some((*l, span(*s)?)),
                    None => None,
                },
                perlight: match perlight {
                    Some(s) => Some(span(*s)?),
                    None => None,
                },
            },
            has_init: *has_init,
            init: match init {
                Some(e) => Some(id(*e)?),
                None => None,
            },
            read: *read,
        });
    }
    Some(FnSema {
        locals: moved,
        decl_local: decl_local.clone(),
        assign_target: assign_target.clone(),
        params_read: params_read.clone(),
        calls: calls.iter().map(|&(g, e)| Some((g, id(e)?))).collect::<Option<_>>()?,
    })
}

fn analyze_inner(
    ast: &Ast,
    sources: &SourceMap,
    diags: &mut Vec<Diagnostic>,
    mut reuse: Option<(&[Shape], &mut Memo)>,
) -> Sema {
    let mut s = Checker {
        folding_fn: None,
        ast,
        sources,
        diags,
        suggestions_left: MAX_SUGGESTED,
        suggestions_noted: false,
        sema: Sema {
            expr_ty: vec![Type::Error; ast.exprs.len()],
            names: vec![None; ast.exprs.len()],
            calls: vec![None; ast.exprs.len()],
            fns: vec![FnSema::default(); ast.functions.len()],
            ..Sema::default()
        },
    };
    s.collect();
    for (i, c) in ast.constants.iter().enumerate() {
        let ty = match c.init {
            Some(init) => {
                let mut cx = FnCx::file_scope(i as u32);
                let t = s.expr(&mut cx, init);
                s.expect_type(c.ty, t, init, "constant initialiser");
                if let Some((span, b)) = s.fragment_call(init, 0) {
                    s.diags.push(
                        Diagnostic::new(
                            Code::FreqDemotion,
                            ast.expr(init).span,
                            format!("constant `{}` cannot hold a fragment value", c.name.name),
                        )
                        .label("computed per fragment")
                        .secondary(span, format!("`{b}` is only known per fragment")),
                    );
                }
                t
            }
            None => Type::Error,
        };
        s.sema.constant_ty[i] = c.ty.unwrap_or(ty);
    }
    let file = reuse.as_ref().map(|_| prints::file_key(ast, &s.sema));
    let mut old = reuse.as_mut().map(|(_, m)| m.start()).unwrap_or_default();
    for id in ast.fn_ids() {
        match (&mut reuse, file) {
            (Some((shapes, memo)), Some(file)) => {
                let shape = &shapes[id.0 as usize];
                let key = prints::combine(file, shape.hash);
                if let Some(out) = old.remove(&key).filter(|o| o.suggested <= s.suggestions_left) {
                    s.replay(id, shape, &out);
                    memo.keep(key, out, true);
                } else if let Some(out) = s.function_kept(id, shape) {
                    memo.keep(key, out, false);
                }
            }
            _ => s.function(id),
        }
    }
    s.recursion();
    s.sema
}

struct Checker<'a> {
    /// The function whose body is being checked (for folding its locals).
    folding_fn: Option<FnId>,
    ast: &'a Ast,
    sources: &'a SourceMap,
    diags: &'a mut Vec<Diagnostic>,
    sema: Sema,
    /// Undefined names still to get "did you mean" suggestions: ranking
    /// looks at every visible name, so a file of thousands of undefined
    /// names would take quadratic time.
    suggestions_left: usize,
    /// Whether the note that suggestions stopped was given.
    suggestions_noted: bool,
}

/// Undefined names per file that get suggestions; the rest are reported
/// without (and a note says so once).
pub const MAX_SUGGESTED: usize = 200;

/// Per-body state of the walk.
struct FnCx<'a> {
    /// Constants at or after this index are not yet declared.
    const_limit: u32,
    fn_id: Option<FnId>,
    ctx: Context,
    visible: HashMap<&'a str, Res>,
    /// Every local of the body, for "used before its declaration".
    declared_later: HashMap<&'a str, Span>,
    broken: Vec<String>,
    /// Locals with no value yet (declared without initialiser).
    unset: Vec<bool>,
    /// Names already reported as used before their declaration: that
    /// declaration's local is not reported as unused as well.
    used_early: Vec<String>,
}

impl FnCx<'_> {
    /// File scope while checking constant `index`: only earlier constants
    /// are visible, so constants cannot refer to each other in a cycle.
    fn file_scope(index: u32) -> Self {
        FnCx {
            const_limit: index,
            fn_id: None,
            ctx: Context::Plain,
            visible: HashMap::default(),
            declared_later: HashMap::default(),
            broken: Vec::new(),
            unset: Vec::new(),
            used_early: Vec::new(),
        }
    }
}

impl<'a> Checker<'a> {
    fn collect(&mut self) {
        let ast = self.ast;
        let mut shaders: HashMap<&str, Span> = HashMap::default();
        // Name and parameter types of each function kept: a hash, not a scan
        // of the overloads, so that many overloads are not quadratic.
        let mut signatures: HashMap<(&str, Vec<Option<Type>>), FnId> = HashMap::default();
        for id in ast.fn_ids() {
            let f = ast.function(id);
            if f.kind.is_shader() {
                if let Some(&first) = shaders.get(f.name.name.as_str()) {
                    self.diags.push(
                        Diagnostic::new(
                            Code::NameRedefined,
                            f.name.span,
                            format!("shader `{}` is defined twice", f.name.name),
                        )
                        .label("second definition")
                        .secondary(first, "first definition"),
                    );
                } else {
                    shaders.insert(&f.name.name, f.name.span);
                }
                continue;
            }
            // `float3` and `clampf3` arguments convert to each other: such
            // overloads could never be told apart.
            let signature = (f.name.name.as_str(), f.params.iter().map(|p| p.ty.map(Type::arith)).collect::<Vec<_>>());
            if let Some(&o) = signatures.get(&signature) {
                self.diags.push(
                    Diagnostic::new(
                        Code::NameDuplicateFunction,
                        f.name.span,
                        format!("`{}` is defined twice with the same parameter types", signature_text(f)),
                    )
                    .label("second definition")
                    .secondary(ast.function(o).name.span, "first definition"),
                );
            } else {
                signatures.insert(signature, id);
                self.sema.fns_by_name.entry(f.name.name.clone()).or_default().push(id);
            }
        }
        self.sema.constant_ty = vec![Type::Error; ast.constants.len()];
        for (i, c) in ast.constants.iter().enumerate() {
            if let Some(&first) = self.sema.constants_by_name.get(&c.name.name) {
                self.diags.push(
                    Diagnostic::new(
                        Code::NameRedefined,
                        c.name.span,
                        format!("constant `{}` is defined twice", c.name.name),
                    )
                    .label("second definition")
                    .secondary(ast.constants[first as usize].name.span, "first definition"),
                );
            } else {
                self.sema.constants_by_name.insert(c.name.name.clone(), i as u32);
            }
        }
    }

    /// Checks function `id`, returning what it found relative to it
    /// unless that cannot be kept (see [`Memo`]).
    fn function_kept(&mut self, id: FnId, shape: &Shape) -> Option<FnOut> {
        let (first, left, noted) = (self.diags.len(), self.suggestions_left, self.suggestions_noted);
        self.function(id);
        if self.suggestions_noted != noted {
            return None;
        }
        let base = shape.base;
        let values = shape.exprs.iter().map(|&e| (self.sema.ty(e), self.sema.res(e), self.sema.callee(e))).collect();
        let rel = |s: Span| shape.relative(s);
        let sema = move_fn_sema(&self.sema.fns[id.0 as usize], rel, |e| e.0.checked_sub(base).map(ExprId))?;
        let diags = self.diags[first..].iter().map(|d| prints::try_move(d, rel)).collect::<Option<_>>()?;
        Some(FnOut { values, sema, diags, suggested: left - self.suggestions_left })
    }

    /// Writes what an earlier analysis found in function `id` (now at
    /// `shape`) into this one.
    fn replay(&mut self, id: FnId, shape: &Shape, out: &FnOut) {
        for (&e, &(ty, res, callee)) in shape.exprs.iter().zip(&out.values) {
            let i = e.0 as usize;
            (self.sema.expr_ty[i], self.sema.names[i], self.sema.calls[i]) = (ty, res, callee);
        }
        let abs = |s: Span| Some(shape.absolute(s));
        let base = shape.base;
        if let Some(sf) = move_fn_sema(&out.sema, abs, |e| Some(ExprId(e.0 + base))) {
            self.sema.fns[id.0 as usize] = sf;
        }
        self.diags.extend(out.diags.iter().map(|d| d.clone().moved(|s| shape.absolute(s))));
        self.suggestions_left -= out.suggested;
    }

    fn function(&mut self, id: FnId) {
        self.folding_fn = Some(id);
        let ast = self.ast;
        let f = ast.function(id);
        let ctx = f.kind.context();
        let mut cx = FnCx {
            const_limit: u32::MAX,
            fn_id: Some(id),
            ctx,
            visible: HashMap::default(),
            declared_later: HashMap::default(),
            broken: f.broken_decls.clone(),
            unset: Vec::new(),
            used_early: Vec::new(),
        };
        self.sema.fns[id.0 as usize].params_read = vec![false; f.params.len()];
        if let Some(rt) = f.ret.filter(|&t| f.kind.is_shader() && t != Type::Float(4)) {
            self.diags.push(
                Diagnostic::new(
                    Code::TypeMismatch,
                    f.ret_span,
                    format!("a {} returns `float4`, not `{rt}`", f.kind.describe()),
                )
                .label("must be `float4`")
                .fix("return `float4`", f.ret_span, "float4"),
            );
        }
        for (i, p) in f.params.iter().enumerate() {
            if let Some(span) = p.mods.perlight {
                if f.kind.is_shader() {
                    self.diags.push(
                        Diagnostic::new(
                            Code::ModifierPerlightContext,
                            span,
                            format!("`perlight` on a parameter of a {}", f.kind.describe()),
                        )
                        .label("shader parameters come from the application, once for all lights")
                        .fix("remove `perlight`", span, ""),
                    );
                } else if ctx != Context::Surface {
                    self.perlight_context(span, f);
                }
            }
            if let Some(Res::Param(first)) = cx.visible.get(p.name.name.as_str()) {
                // Reported here; not also as an unused parameter.
                self.sema.fns[id.0 as usize].params_read[i] = true;
                self.diags.push(
                    Diagnostic::new(
                        Code::NameRedefined,
                        p.name.span,
                        format!("parameter `{}` is declared twice", p.name.name),
                    )
                    .label("second declaration")
                    .secondary(f.params[*first as usize].name.span, "first declaration"),
                );
                continue;
            }
            cx.visible.insert(p.name.name.as_str(), Res::Param(i as u32));
        }
        for s in &f.body {
            if let StmtKind::Decl(d) = &s.kind {
                cx.declared_later.entry(d.name.name.as_str()).or_insert(d.name.span);
            }
        }
        let mut returned: Option<Span> = None;
        let mut unreachable_reported = false;
        // Where unreachable code starts: its declarations are not also unused.
        let mut dead_from = u32::MAX;
        for (si, stmt) in f.body.iter().enumerate() {
            let broken = f.broken_stmts.contains(&si);
            if let (Some(ret), false) = (returned, unreachable_reported) {
                unreachable_reported = true;
                dead_from = stmt.span.start;
                let last = f.body.last().map_or(stmt.span, |l| l.span);
                self.diags.push(
                    Diagnostic::new(Code::StmtUnreachable, stmt.span.to(last), "unreachable code after `return`")
                        .label("never executed")
                        .secondary(ret, "the function returns here"),
                );
            }
            match &stmt.kind {
                StmtKind::Decl(d) => {
                    if let Some(span) = d.mods.perlight {
                        if ctx != Context::Surface {
                            self.perlight_context(span, f);
                        }
                    }
                    if let (Some((Level::Constant, _)), None, false) = (d.mods.freq, d.init, broken) {
                        self.diags.push(crate::syntax::missing_initializer(&d.name));
                    }
                    let t = d.init.map(|e| self.expr(&mut cx, e));
                    if let (Some(t), Some(e), false) = (t, d.init, broken) {
                        self.expect_type(d.ty, t, e, "initialiser");
                    }
                    let prev = cx.visible.get(d.name.name.as_str()).copied();
                    let sema_fn = &mut self.sema.fns[id.0 as usize];
                    let lid = sema_fn.locals.len() as u32;
                    sema_fn.locals.push(LocalInfo {
                        name: d.name.clone(),
                        ty: d.ty,
                        mods: d.mods.clone(),
                        has_init: d.init.is_some(),
                        init: d.init,
                        read: cx.used_early.contains(&d.name.name),
                    });
                    sema_fn.decl_local.insert(si, lid);
                    cx.unset.push(d.init.is_none());
                    // The redefinition is the error; the shadowed first
                    // declaration is not also reported as unused.
                    match prev.filter(|_| !broken) {
                        Some(Res::Local(o)) => {
                            let first = &mut self.sema.fns[id.0 as usize].locals[o as usize];
                            first.read = true;
                            let first = first.name.span;
                            self.redefined(&d.name, first, "variable");
                        }
                        Some(Res::Param(o)) => {
                            self.sema.fns[id.0 as usize].params_read[o as usize] = true;
                            self.redefined(&d.name, f.params[o as usize].name.span, "parameter");
                        }
                        _ => {}
                    }
                    cx.visible.insert(d.name.name.as_str(), Res::Local(lid));
                }
                StmtKind::Assign { target, value } => {
                    let vt = value.map(|v| self.expr(&mut cx, v));
                    let res = self.lookup_target(&mut cx, target);
                    if let Some(res) = res {
                        self.sema.fns[id.0 as usize].assign_target.insert(si, res);
                        let target_ty = self.res_type(id, res);
                        if let (Some(vt), Some(v), false) = (vt, *value, broken) {
                            self.expect_type(target_ty, vt, v, "assigned value");
                        }
                        if let Res::Local(l) = res {
                            if let Some(u) = cx.unset.get_mut(l as usize) {
                                *u = false;
                            }
                        }
                    }
                }
                StmtKind::Expr(e) => {
                    let t = self.expr(&mut cx, *e);
                    if !t.is_error() && !broken {
                        self.diags.push(
                            Diagnostic::new(Code::StmtNoEffect, stmt.span, "expression statement has no effect")
                                .label("value computed and dropped")
                                .note(
                                    "RTSL has no side effects; assign the value to a variable or remove the statement",
                                ),
                        );
                    }
                }
                StmtKind::Return(value) => {
                    match value {
                        Some(v) => {
                            let t = self.expr(&mut cx, *v);
                            if !broken {
                                self.expect_type(f.ret, t, *v, "return value");
                            }
                        }
                        None => {
                            if let (Some(rt), false) = (f.ret, broken) {
                                self.diags.push(
                                    Diagnostic::new(
                                        Code::TypeMismatch,
                                        stmt.span,
                                        format!("`return` without a value in a {} returning `{rt}`", f.kind.describe()),
                                    )
                                    .label(format!("expected a `{rt}` value")),
                                );
                            }
                        }
                    }
                    returned.get_or_insert(stmt.span);
                }
            }
        }
        if returned.is_none() && !f.has_syntax_errors {
            let end = Span { file: f.body_span.file, start: f.body_span.end.saturating_sub(1), end: f.body_span.end };
            self.diags.push(
                Diagnostic::new(
                    Code::StmtMissingReturn,
                    end,
                    format!("{} `{}` has no `return` statement", f.kind.describe(), f.name.name),
                )
                .label("expected `return ...;` before the end of the body")
                .secondary(f.ret_span, format!("declared to return `{}`", f.ret.map_or("a value", |t| t.name()))),
            );
        }
        if !f.has_syntax_errors {
            self.unused(id, dead_from);
        }
    }

    /// `unused-*` warnings; locals declared at or after `dead_from` are in
    /// code already reported unreachable.
    fn unused(&mut self, id: FnId, dead_from: u32) {
        let f = self.ast.function(id);
        let sf = &self.sema.fns[id.0 as usize];
        let mut out = Vec::new();
        for l in &sf.locals {
            // A keyword used as a name is already a syntax error.
            let keyword = crate::syntax::KEYWORDS.contains(&l.name.name.as_str());
            if !l.read && !l.name.name.starts_with('_') && l.name.span.start < dead_from && !keyword {
                out.push(
                    Diagnostic::new(Code::UnusedVariable, l.name.span, format!("unused variable `{}`", l.name.name))
                        .label("never read")
                        .fix(
                            "prefix with `_` to mark it as intentionally unused",
                            l.name.span,
                            format!("_{}", l.name.name),
                        ),
                );
            }
        }
        for (p, &read) in f.params.iter().zip(&sf.params_read) {
            if !read && !p.name.name.starts_with('_') {
                out.push(
                    Diagnostic::new(Code::UnusedParameter, p.name.span, format!("unused parameter `{}`", p.name.name))
                        .label("never read")
                        .fix(
                            "prefix with `_` to mark it as intentionally unused",
                            p.name.span,
                            format!("_{}", p.name.name),
                        ),
                );
            }
        }
        self.diags.extend(out);
    }

    /// `surface` functions are callable from surface context only, `light`
    /// functions from light context only; plain functions from anywhere.
    fn call_context(&mut self, cx: &FnCx<'a>, callee_fn: &Function, callee: &Ident) {
        let needs = match callee_fn.kind {
            FnKind::Surface => Context::Surface,
            FnKind::Light => Context::Light,
            _ => return,
        };
        if cx.ctx == needs {
            return;
        }
        let here = cx.fn_id.map_or("file scope", |f| self.ast.function(f).kind.describe());
        self.diags.push(
            Diagnostic::new(
                Code::NameCallContext,
                callee.span,
                format!("a {} cannot be called from a {here}", callee_fn.kind.describe()),
            )
            .label(format!(
                "`{}` uses the {} context",
                callee.name,
                callee_fn.kind.describe().trim_end_matches(" function")
            ))
            .secondary(callee_fn.name.span, format!("declared as a {} here", callee_fn.kind.describe())),
        );
    }

    fn perlight_context(&mut self, span: Span, f: &Function) {
        self.diags.push(
            Diagnostic::new(Code::ModifierPerlightContext, span, format!("`perlight` in a {}", f.kind.describe()))
                .label("only surface shaders and surface functions are instanced per light")
                .fix("remove `perlight`", span, ""),
        );
    }

    fn redefined(&mut self, name: &Ident, first: Span, what: &str) {
        self.diags.push(
            Diagnostic::new(
                Code::NameRedefined,
                name.span,
                format!("`{}` is already declared as a {what} of this function", name.name),
            )
            .label("second declaration")
            .secondary(first, "first declaration"),
        );
    }

    fn res_type(&self, id: FnId, res: Res) -> Option<Type> {
        match res {
            Res::Local(l) => self.sema.fns[id.0 as usize].locals[l as usize].ty,
            Res::Param(p) => self.ast.function(id).params[p as usize].ty,
            Res::Constant(c) => Some(self.sema.constant_ty[c as usize]),
            Res::Predefined(p) => Some(PREDEFINED[p as usize].ty),
            Res::Broken => None,
        }
    }

    fn lookup_target(&mut self, cx: &mut FnCx<'a>, target: &Ident) -> Option<Res> {
        let res = self.resolve_name(cx, target, None)?;
        match res {
            Res::Constant(_) | Res::Predefined(_) => {
                let what = if matches!(res, Res::Constant(_)) { "file-scope constant" } else { "predefined variable" };
                self.diags.push(
                    Diagnostic::new(
                        Code::NameAssignReadonly,
                        target.span,
                        format!("cannot assign to {what} `{}`", target.name),
                    )
                    .label("read-only")
                    .note(format!(
                        "declare a local copy first, e.g. `fragment float3 n = {}; n = normalize(n);`",
                        target.name
                    )),
                );
                None
            }
            r => Some(r),
        }
    }

    /// Resolves a name use; reports undefined names. `use_ty` is the type the
    /// use would like, for ranking suggestions.
    fn resolve_name(&mut self, cx: &mut FnCx<'a>, name: &Ident, want: Option<Type>) -> Option<Res> {
        if let Some(&r) = cx.visible.get(name.name.as_str()) {
            return Some(r);
        }
        if let Some(&c) = self.sema.constants_by_name.get(&name.name).filter(|&&c| c < cx.const_limit) {
            return Some(Res::Constant(c));
        }
        let pre = predefined::lookup(&name.name);
        if let Some((i, p)) = pre {
            if p.visible_in(cx.ctx) {
                return Some(Res::Predefined(i as u32));
            }
        }
        if cx.broken.contains(&name.name) {
            return Some(Res::Broken);
        }
        if let Some(&decl) = cx.declared_later.get(name.name.as_str()) {
            cx.used_early.push(name.name.clone());
            self.diags.push(
                Diagnostic::new(
                    Code::NameUsedBeforeDeclaration,
                    name.span,
                    format!("`{}` is used before its declaration", name.name),
                )
                .label("used here")
                .secondary(decl, "declared later here"),
            );
            return Some(Res::Broken);
        }
        if let Some((_, p)) = pre {
            let what = cx.fn_id.map_or("file scope", |f| self.ast.function(f).kind.describe());
            let mut d = Diagnostic::new(
                Code::NameNotInContext,
                name.span,
                format!("predefined variable `{}` is not available in a {what}", name.name),
            )
            .label(format!("only in {}", p.contexts_text()));
            if let Some(f) = cx.fn_id.map(|f| self.ast.function(f)) {
                if f.kind == FnKind::Plain && p.surface {
                    let at = Span { file: f.span.file, start: f.span.start, end: f.span.start };
                    d = d.fix("make this a `surface` function", at, "surface ");
                }
            }
            self.diags.push(d);
            return Some(Res::Broken);
        }
        // Undefined: rank everything visible here (of a length that can be
        // close), for the first undefined names of the file.
        let fits = |t: Option<Type>| match (want, t) {
            (Some(w), Some(t)) => t.assignable_to(w),
            _ => true,
        };
        let mut cands: Vec<Candidate> = Vec::new();
        let fn_id = cx.fn_id;
        let near = suggest::length_window(&name.name);
        let ranking = self.suggestions_left > 0;
        self.suggestions_left = self.suggestions_left.saturating_sub(1);
        if ranking {
            for (n, &r) in cx.visible.iter().filter(|(n, _)| near.contains(&n.chars().count())) {
                let t = fn_id.and_then(|f| self.res_type(f, r));
                cands.push(Candidate { name: n, fits: fits(t) });
            }
            for (n, &c) in self.sema.constants_by_name.iter().filter(|(n, _)| near.contains(&n.chars().count())) {
                cands.push(Candidate { name: n, fits: fits(Some(self.sema.constant_ty[c as usize])) });
            }
            for p in PREDEFINED.iter().filter(|p| p.visible_in(cx.ctx)) {
                cands.push(Candidate { name: p.name, fits: fits(Some(p.ty)) });
            }
        }
        let best = suggest::rank(&name.name, cands);
        let best: Vec<String> = best.into_iter().map(str::to_string).collect();
        // The variable the user most likely meant (`ledgedensity` for
        // `edgedensity`) is not also reported as unused.
        if let (Some(f), Some(&r)) = (fn_id, best.first().and_then(|b| cx.visible.get(b.as_str()))) {
            match r {
                Res::Local(l) => self.sema.fns[f.0 as usize].locals[l as usize].read = true,
                Res::Param(p) => self.sema.fns[f.0 as usize].params_read[p as usize] = true,
                _ => {}
            }
        }
        let mut d =
            Diagnostic::new(Code::NameUndefined, name.span, format!("cannot find `{}` in this scope", name.name));
        if let Some(b) = best.first() {
            d = d.label(format!("did you mean `{b}`?"));
            for b in &best {
                d = d.fix(format!("replace with `{b}`"), name.span, b.clone());
            }
            if best.len() > 1 {
                let others: Vec<String> = best[1..].iter().map(|b| format!("`{b}`")).collect();
                d = d.note(format!("other close names: {}", others.join(", ")));
            }
        } else {
            d = d.label("not declared");
        }
        if !ranking && !self.suggestions_noted {
            d = d.note(format!("no suggestions past the first {MAX_SUGGESTED} undefined names of a file"));
            self.suggestions_noted = true;
        }
        self.diags.push(d);
        Some(Res::Broken)
    }

    fn expect_type(&mut self, want: Option<Type>, got: Type, at: ExprId, what: &str) {
        let Some(want) = want else { return };
        if got.assignable_to(want) {
            return;
        }
        let span = self.ast.expr(at).span;
        let mut d =
            Diagnostic::new(Code::TypeMismatch, span, format!("mismatched types: expected `{want}`, found `{got}`"))
                .label(format!("this {what} is `{got}`"));
        match (want.float_size(), got.float_size()) {
            (Some(3), Some(4)) => {
                d = d.fix(
                    "take the first three components with `rgb(...)`",
                    span,
                    format!("rgb({})", self.src_hint(at)),
                );
            }
            (Some(w), Some(1)) if w > 1 => {
                let x = self.src_hint(at);
                let rep = vec![x; w as usize].join(", ");
                d = d.fix(format!("broadcast to a `{want}`"), span, format!("{{{rep}}}"));
            }
            (Some(4), Some(3)) => {
                d = d.fix("append a fourth component", span, format!("{{{}, 1}}", self.src_hint(at)));
            }
            _ => {}
        }
        self.diags.push(d);
    }

    /// The source text of an expression, for fixes that wrap it.
    fn src_hint(&self, at: ExprId) -> String {
        self.sources.slice(self.ast.expr(at).span).to_string()
    }

    fn set_ty(&mut self, e: ExprId, t: Type) -> Type {
        self.sema.expr_ty[e.0 as usize] = t;
        t
    }

    fn expr(&mut self, cx: &mut FnCx<'a>, e: ExprId) -> Type {
        let ast = self.ast;
        let node = ast.expr(e);
        let t = match &node.kind {
            ExprKind::Number(x) => {
                if !(*x as f32).is_finite() {
                    let max = f32::MAX;
                    self.diags.push(
                        Diagnostic::new(
                            Code::LiteralOverflow,
                            node.span,
                            format!(
                                "`{}` is beyond the range of a 32-bit float",
                                crate::suggest::excerpt(self.sources.slice(node.span))
                            ),
                        )
                        .label(format!("compiled as {}{max:e}, the largest float", if *x < 0.0 { "-" } else { "" }))
                        .note("GPUs compute in 32-bit floats; write the largest value you mean"),
                    );
                }
                Type::Float(1)
            }
            ExprKind::Bool(_) => Type::Bool,
            ExprKind::Error => Type::Error,
            ExprKind::Paren(inner) => self.expr(cx, *inner),
            ExprKind::Name(id) => match self.resolve_name(cx, id, None) {
                Some(res) => {
                    self.sema.names[e.0 as usize] = Some(res);
                    self.mark_read(cx, res, id);
                    match cx.fn_id {
                        Some(f) => self.res_type(f, res).unwrap_or(Type::Error),
                        None => match res {
                            Res::Constant(c) => self.sema.constant_ty[c as usize],
                            _ => Type::Error,
                        },
                    }
                }
                None => Type::Error,
            },
            ExprKind::Unary { op, operand } => {
                let t = self.expr(cx, *operand);
                let ok = match op {
                    UnaryOp::Neg => t.is_error() || t.float_size().is_some() || t.matrix_size().is_some(),
                    UnaryOp::Not => t.is_error() || t == Type::Bool,
                };
                if ok {
                    t.arith()
                } else {
                    let sym = if *op == UnaryOp::Neg { "-" } else { "!" };
                    self.diags.push(
                        Diagnostic::new(Code::TypeOperator, node.span, format!("cannot apply unary `{sym}` to `{t}`"))
                            .label(format!("operand is `{t}`")),
                    );
                    Type::Error
                }
            }
            ExprKind::Binary { op, lhs, rhs } => {
                let l = self.expr(cx, *lhs);
                let r = self.expr(cx, *rhs);
                match binary_result(*op, l, r) {
                    Some(t) => t,
                    None => {
                        let mut d = Diagnostic::new(
                            Code::TypeOperator,
                            node.span,
                            format!("cannot apply `{}` to `{l}` and `{r}`", op.as_str()),
                        )
                        .label(format!("`{l}` {} `{r}`", op.as_str()))
                        .secondary(ast.expr(*lhs).span, format!("`{l}`"))
                        .secondary(ast.expr(*rhs).span, format!("`{r}`"));
                        if l.matrix_size() == Some(4) && r.float_size() == Some(3) {
                            d = d.note(
                                "a matrix4 transforms a float4: write `{v, 1}` for a point or `{v, 0}` for a direction",
                            );
                        } else if l.float_size().is_some() && r.float_size().is_some() {
                            d = d.note("component-wise operators need equal sizes or a scalar operand");
                        } else if matches!(
                            op,
                            BinaryOp::Lt | BinaryOp::Le | BinaryOp::Gt | BinaryOp::Ge | BinaryOp::Eq | BinaryOp::Ne
                        ) {
                            d = d.note("comparisons take scalars; compare components with `v[i]`");
                        }
                        self.diags.push(d);
                        Type::Error
                    }
                }
            }
            ExprKind::Index { base, index } => {
                let bt = self.expr(cx, *base);
                let it = self.expr(cx, *index);
                if !it.is_error() && it.arith() != Type::Float(1) {
                    self.diags.push(
                        Diagnostic::new(
                            Code::TypeMismatch,
                            ast.expr(*index).span,
                            format!("component index must be a `float`, found `{it}`"),
                        )
                        .label("not a number"),
                    );
                }
                let (count, result) = match bt.arith() {
                    Type::Error => (None, Type::Error),
                    Type::Float(n) if n >= 2 => (Some(n), Type::Float(1)),
                    Type::Matrix3 => (Some(3), Type::Float(3)),
                    Type::Matrix4 => (Some(4), Type::Float(4)),
                    other => {
                        self.diags.push(
                            Diagnostic::new(
                                Code::TypeIndexBase,
                                ast.expr(*base).span,
                                format!("`{other}` has no components to index"),
                            )
                            .label(format!("this is `{other}`")),
                        );
                        (None, Type::Error)
                    }
                };
                if let (Some(n), Some(v)) = (count, self.const_value(*index, 0)) {
                    if let Some(d) = index_problem(v, n, bt, ast.expr(*index).span) {
                        self.diags.push(d);
                    }
                }
                result
            }
            ExprKind::Brace { elems, rows } => {
                let ts: Vec<Type> = elems.iter().map(|&x| self.expr(cx, x)).collect();
                self.brace(node.span, elems, &ts, *rows)
            }
            ExprKind::Call { callee, args } => {
                let ts: Vec<Type> = args.iter().map(|&x| self.expr(cx, x)).collect();
                self.call(cx, e, callee, &ts)
            }
        };
        self.set_ty(e, t)
    }

    fn mark_read(&mut self, cx: &mut FnCx<'a>, res: Res, id: &Ident) {
        let Some(f) = cx.fn_id else { return };
        let sf = &mut self.sema.fns[f.0 as usize];
        match res {
            Res::Local(l) => {
                sf.locals[l as usize].read = true;
                if cx.unset.get(l as usize).copied().unwrap_or(false) {
                    cx.unset[l as usize] = false; // report once
                    let decl = sf.locals[l as usize].name.span;
                    self.diags.push(
                        Diagnostic::new(
                            Code::NameUninitialized,
                            id.span,
                            format!("`{}` is read before it is given a value", id.name),
                        )
                        .label("read here")
                        .secondary(decl, "declared without a value here"),
                    );
                }
            }
            Res::Param(p) => sf.params_read[p as usize] = true,
            _ => {}
        }
    }

    fn brace(&mut self, span: Span, elems: &[ExprId], ts: &[Type], rows: bool) -> Type {
        if ts.iter().any(|t| t.is_error()) {
            return Type::Error;
        }
        if rows {
            let n = elems.len();
            let ok = (n == 3 || n == 4) && ts.iter().all(|t| t.float_size() == Some(n as u8));
            if ok {
                return if n == 3 { Type::Matrix3 } else { Type::Matrix4 };
            }
            let got: Vec<&str> = ts.iter().map(|t| t.name()).collect();
            self.diags.push(
                Diagnostic::new(
                    Code::TypeConstructor,
                    span,
                    format!(
                        "matrix constructor needs 3 rows of float3 or 4 rows of float4, found {{{}}}",
                        got.join(", ")
                    ),
                )
                .label("not a matrix"),
            );
            return Type::Error;
        }
        let mut total = 0u32;
        for (&e, t) in elems.iter().zip(ts) {
            match t.float_size() {
                Some(n) => total += n as u32,
                None => {
                    self.diags.push(
                        Diagnostic::new(
                            Code::TypeConstructor,
                            self.ast.expr(e).span,
                            format!("a `{t}` cannot be a component of a vector"),
                        )
                        .label("only float scalars and vectors concatenate"),
                    );
                    return Type::Error;
                }
            }
        }
        if total == 0 || total > 4 {
            self.diags.push(
                Diagnostic::new(
                    Code::TypeConstructor,
                    span,
                    format!("constructor has {total} components; vectors have 1 to 4"),
                )
                .label(format!("{total} components")),
            );
            return Type::Error;
        }
        Type::Float(total as u8)
    }

    fn call(&mut self, cx: &mut FnCx<'a>, e: ExprId, callee: &Ident, ts: &[Type]) -> Type {
        let ast = self.ast;
        let users: Vec<FnId> = self.sema.fns_by_name.get(&callee.name).cloned().unwrap_or_default();
        for &u in &users {
            let f = ast.function(u);
            if f.params.len() == ts.len()
                && f.params.iter().zip(ts).all(|(p, &t)| p.ty.is_none_or(|pt| t.assignable_to(pt)))
            {
                self.sema.calls[e.0 as usize] = Some(Callee::User(u));
                self.call_context(cx, f, callee);
                if let Some(cur) = cx.fn_id {
                    self.sema.fns[cur.0 as usize].calls.push((u, e));
                }
                return f.ret.unwrap_or(Type::Error);
            }
        }
        let builtin = builtins::lookup(&callee.name);
        if let Some(b) = builtin {
            for sig in b.signatures() {
                if let Some(t) = builtins::match_signature(sig, ts) {
                    self.sema.calls[e.0 as usize] = Some(Callee::Builtin(b));
                    if b.freq() == builtins::FreqRule::Integrate && cx.ctx != Context::Surface {
                        let what = cx.fn_id.map_or("file scope", |f| ast.function(f).kind.describe());
                        self.diags.push(
                            Diagnostic::new(
                                Code::FreqIntegrateContext,
                                callee.span,
                                format!("`integrate` in a {what}"),
                            )
                            .label("lights are only visible in surface shaders and surface functions"),
                        );
                    }
                    // An erroneous argument leaves the sizes unknown: an
                    // error result, so that no second report follows.
                    return if ts.iter().any(|t| t.is_error()) { Type::Error } else { t };
                }
            }
        }
        if ts.iter().any(|t| t.is_error()) {
            return Type::Error;
        }
        // A name may have thousands of overloads: the note lists the first
        // few, and only those are formatted.
        const LISTED: usize = 16;
        let mut cands: Vec<(usize, String)> = users
            .iter()
            .enumerate()
            .map(|(i, &u)| {
                let f = ast.function(u);
                (f.params.len(), if i < LISTED { signature_text(f) } else { String::new() })
            })
            .collect();
        if let Some(b) = builtin {
            for s in b.signatures() {
                cands.push((s.params.len(), format!("{}{} (built-in)", b.name(), s.text)));
            }
        }
        let span = ast.expr(e).span;
        if cands.is_empty() {
            let mut names: Vec<&str> = Vec::new();
            if self.suggestions_left > 0 {
                self.suggestions_left -= 1;
                let near = suggest::length_window(&callee.name);
                names.extend(
                    self.sema.fns_by_name.keys().map(String::as_str).filter(|n| near.contains(&n.chars().count())),
                );
                names.extend(builtins::BUILTINS.iter().map(|b| b.name));
            }
            let best = suggest::rank(&callee.name, names.into_iter().map(|n| Candidate { name: n, fits: true }));
            let mut d = Diagnostic::new(
                Code::NameUndefinedFunction,
                callee.span,
                format!("cannot find function `{}`", callee.name),
            );
            d = match best.first() {
                Some(b) => d.label(format!("did you mean `{b}`?")).fix(format!("replace with `{b}`"), callee.span, *b),
                None => d.label("not a function or built-in"),
            };
            if matches!(callee.name.as_str(), "if" | "while" | "for" | "switch") {
                d = d.note("RTSL has no control flow: write conditionals as `select(condition, a, b)`");
            }
            if ast.functions.iter().any(|f| f.kind.is_shader() && f.name.name == callee.name) {
                d = d.note(format!("`{}` is a shader; shaders are bound, not called", callee.name));
            }
            self.diags.push(d);
            return Type::Error;
        }
        let got: Vec<&str> = ts.iter().map(|t| t.name()).collect();
        let mut list: Vec<String> = cands.iter().take(LISTED).map(|(_, s)| format!("  {s}")).collect();
        if cands.len() > LISTED {
            list.push(format!("  ... and {} more", cands.len() - LISTED));
        }
        let d = if cands.iter().all(|(n, _)| *n != ts.len()) {
            let arities: Vec<String> = cands
                .iter()
                .map(|(n, _)| n.to_string())
                .collect::<std::collections::BTreeSet<_>>()
                .into_iter()
                .collect();
            Diagnostic::new(
                Code::TypeArity,
                span,
                format!(
                    "`{}` takes {} argument(s), but {} {} given",
                    callee.name,
                    arities.join(" or "),
                    ts.len(),
                    if ts.len() == 1 { "was" } else { "were" }
                ),
            )
            .label(format!("{} argument(s)", ts.len()))
        } else {
            Diagnostic::new(
                Code::TypeNoOverload,
                span,
                format!("no overload of `{}` accepts ({})", callee.name, got.join(", ")),
            )
            .label(format!("called with ({})", got.join(", ")))
        };
        let mut d = d.note(format!("candidates:\n{}", list.join("\n")));
        if users.is_empty() && ts.contains(&Type::Texref) && callee.name == "select" {
            d = d.note("a texture cannot be chosen at run time: select between the lookups, `select(c, texture(a, uv), texture(b, uv))`");
        }
        if users.is_empty() && ts == [Type::Bool] && callee.name == "integrate" {
            d = d.note("booleans cannot be summed over the lights: integrate a number, e.g. `select(b, 1, 0)`");
        }
        self.diags.push(d);
        Type::Error
    }

    /// The first built-in call under `e` whose result is per fragment.
    fn fragment_call(&self, e: ExprId, depth: usize) -> Option<(Span, &'static str)> {
        if depth > crate::syntax::MAX_NESTING + 2 {
            return None;
        }
        let node = self.ast.expr(e);
        if let (ExprKind::Call { .. }, Some(Callee::Builtin(b))) = (&node.kind, self.sema.callee(e)) {
            if b.freq() == builtins::FreqRule::Fragment {
                return Some((node.span, b.name()));
            }
        }
        let kids = self.ast.children(e);
        kids.into_iter().find_map(|k| self.fragment_call(k, depth + 1))
    }

    /// Value of a constant expression, if it can be folded here.
    pub fn const_value(&self, e: ExprId, depth: usize) -> Option<f64> {
        if depth > 32 {
            return None;
        }
        match &self.ast.expr(e).kind {
            ExprKind::Number(v) => Some(crate::lower::literal(*v)),
            ExprKind::Paren(x) => self.const_value(*x, depth + 1),
            ExprKind::Unary { op: UnaryOp::Neg, operand } => self.const_value(*operand, depth + 1).map(|v| -v),
            ExprKind::Binary { op, lhs, rhs } => {
                let (a, b) = (self.const_value(*lhs, depth + 1)?, self.const_value(*rhs, depth + 1)?);
                match op {
                    BinaryOp::Add => Some(a + b),
                    BinaryOp::Sub => Some(a - b),
                    BinaryOp::Mul => Some(a * b),
                    BinaryOp::Div => Some(a / b),
                    _ => None,
                }
            }
            ExprKind::Name(_) => match self.sema.res(e) {
                Some(Res::Constant(c)) => self.const_value(self.ast.constants[c as usize].init?, depth + 1),
                // A local declared `constant`, by its initialiser.
                Some(Res::Local(l)) => {
                    let f = self.folding_fn?;
                    let local = self.sema.fns[f.0 as usize].locals.get(l as usize)?;
                    match local.mods.freq {
                        Some((Level::Constant, _)) => self.const_value(local.init?, depth + 1),
                        _ => None,
                    }
                }
                _ => None,
            },
            // Pure built-ins of constant scalars (`floor(2.5)`), with the
            // reference semantics.
            ExprKind::Call { args, .. } => {
                let Some(Callee::Builtin(b)) = self.sema.callee(e) else { return None };
                if b.freq() != builtins::FreqRule::Join {
                    return None;
                }
                let vals: Vec<rtsl_ir::numerics::value::Value> = args
                    .iter()
                    .map(|&x| self.const_value(x, depth + 1).map(rtsl_ir::numerics::value::Value::scalar))
                    .collect::<Option<_>>()?;
                let v = rtsl_ir::numerics::call(
                    b,
                    &vals,
                    rtsl_ir::numerics::Precision::F64,
                    &rtsl_ir::numerics::texture::NoTextures,
                    &rtsl_ir::numerics::FragmentInputs::default(),
                )
                .ok()?;
                v.as_scalar().filter(|x| x.is_finite())
            }
            _ => None,
        }
    }

    /// Reports each call cycle once, at the call that closes it.
    fn recursion(&mut self) {
        let n = self.ast.functions.len();
        // 0 = unvisited, 1 = on stack, 2 = done
        let mut state = vec![0u8; n];
        for root in 0..n {
            if state[root] != 0 {
                continue;
            }
            let mut stack: Vec<(usize, usize)> = vec![(root, 0)];
            state[root] = 1;
            while let Some(&mut (f, ref mut i)) = stack.last_mut() {
                let calls = &self.sema.fns[f].calls;
                if *i < calls.len() {
                    let (g, site) = calls[*i];
                    *i += 1;
                    let g = g.0 as usize;
                    if state[g] == 0 {
                        state[g] = 1;
                        stack.push((g, 0));
                    } else if state[g] == 1 {
                        let start = stack.iter().position(|&(x, _)| x == g).unwrap_or(0);
                        let mut chain: Vec<&str> =
                            stack[start..].iter().map(|&(x, _)| self.ast.functions[x].name.name.as_str()).collect();
                        chain.push(&self.ast.functions[g].name.name);
                        let msg = format!("`{}` calls itself", self.ast.functions[g].name.name);
                        let note = format!("call cycle: {}", chain.join(" -> "));
                        let d = Diagnostic::new(Code::NameRecursion, self.ast.expr(site).span, msg)
                            .label("recursive call")
                            .note(note)
                            .note("functions are inlined, so recursion cannot be compiled");
                        self.diags.push(d);
                    }
                } else {
                    state[f] = 2;
                    stack.pop();
                }
            }
        }
    }
}
