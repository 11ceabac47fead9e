//! Frequency inference: computed once per (shader, light binding) by
//! inlining calls, with provenance for every raise. Produces the side table
//! every consumer reads ([`FreqTable`]) and the `freq-*` diagnostics.

use std::collections::BTreeMap;

// Keys are ids and frequencies: FxHash, not the DoS-safe default.
use rustc_hash::FxHashMap as HashMap;
use std::rc::Rc;

use super::prints::{self, try_move, Frame, Prints, Shape};
use super::sema::{Callee, Res, Sema};
use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::source::Span;
use crate::syntax::ast::*;
use rtsl_ir::builtin::{FreqRule, TexDim};
use rtsl_ir::predefined::PREDEFINED;
use rtsl_ir::types::Type;

/// Inlined expression evaluations allowed per shader (`limit-inline-size`).
pub const MAX_INLINE: usize = 200_000;

/// How deeply inlining may nest, in expression levels, a call counting as
/// [`CALL_DEPTH_COST`] of them (`limit-inline-size`). Inference recurses
/// through nested expressions and calls, so this bounds its stack: some
/// 1 MiB in a debug build, half a 2 MiB thread's stack. It allows a chain of
/// about 80 nested calls, or a few calls inside maximally nested expressions.
pub const MAX_INLINE_DEPTH: usize = 512;
/// The stack an inlined call takes, in expression levels.
pub const CALL_DEPTH_COST: usize = 4;

/// Expression evaluations allowed in the fixpoint passes of the whole
/// program, per expression node of the program plus a base
/// (`limit-inline-size`). A body usually settles in two or three passes, but
/// values flowing backwards (`x1 = x2; x2 = x3; ... xn = P;`) take a pass
/// per variable, quadratic in the body's length.
pub const FIXPOINT_WORK_PER_EXPR: usize = 8;
pub const FIXPOINT_WORK_BASE: usize = 16 * MAX_INLINE;

/// A frequency: level plus per-light-ness.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Default)]
pub struct Freq {
    pub level: Level,
    pub perlight: bool,
}

impl Freq {
    pub fn join(self, o: Freq) -> Freq {
        Freq { level: self.level.max(o.level), perlight: self.perlight || o.perlight }
    }
}

/// Why a value has its frequency: a span, a reason, and what that came
/// from. Reasons are formatted only when a diagnostic needs them.
#[derive(Debug)]
pub struct Origin<'a> {
    pub span: Span,
    pub why: Why<'a>,
    pub via: Option<Rc<Origin<'a>>>,
}

impl Drop for Origin<'_> {
    /// Unlinks the `via` chain iteratively: a long chain of variables
    /// (`a1 = a0 * 2; a2 = a1 * 2; ...`) gives an equally long chain, and
    /// the default recursive drop would overflow the stack.
    fn drop(&mut self) {
        let mut next = self.via.take();
        while let Some(rc) = next {
            next = match Rc::try_unwrap(rc) {
                Ok(mut o) => o.via.take(),
                Err(_) => None,
            };
        }
    }
}

#[derive(Debug, Clone, Copy)]
pub enum Why<'a> {
    Declared(&'a str, Level),
    DeclaredPerlight(&'a str),
    ShaderParam {
        name: &'a str,
        level: Level,
        default_for: Option<(&'static str, &'static str)>,
    },
    Assigned(&'a str, Level),
    AssignedPerlight(&'a str),
    Lookup(&'static str),
    FragmentOnly(&'static str),
    /// `Cl`: the default headlight's constant colour, or (`Some`) the
    /// level of the bound light shaders' results.
    LightColor(Option<Level>),
    Predefined(&'static str, Level),
    PredefinedPerlight(&'static str),
    Use {
        what: &'static str,
        name: &'a str,
        level: Level,
    },
    UsePerlight {
        what: &'static str,
        name: &'a str,
    },
    Returns(&'a str, Level),
    ReturnsPerlight(&'a str),
}

impl Why<'_> {
    pub fn text(&self) -> String {
        match *self {
            Why::Declared(n, l) => format!("`{n}` is declared `{}`", l.as_str()),
            Why::DeclaredPerlight(n) => format!("`{n}` is declared `perlight`"),
            Why::ShaderParam { name, level, default_for: None } => {
                format!("parameter `{name}` is declared `{}`", level.as_str())
            }
            Why::ShaderParam { name, level, default_for: Some((ty, kind)) } => {
                format!(
                    "parameter `{name}` is {} (the default for an unqualified `{ty}` {kind} parameter)",
                    level.as_str()
                )
            }
            Why::Assigned(n, l) => format!("`{n}` is assigned a {} value", l.as_str()),
            Why::AssignedPerlight(n) => format!("`{n}` is assigned a per-light value"),
            Why::Lookup(b) => format!("`{b}` lookups are always per fragment"),
            Why::FragmentOnly(b) => format!("`{b}` is only known per fragment"),
            Why::LightColor(None) => {
                "`Cl` is the colour of each bound light (here the default headlight, a constant)".to_string()
            }
            Why::LightColor(Some(l)) => {
                format!("`Cl` is the colour of each bound light: its light shader's result, here {}", l.as_str())
            }
            Why::Predefined(n, l) => format!("`{n}` is a {} value", l.as_str()),
            Why::PredefinedPerlight(n) => format!("`{n}` differs for each light"),
            Why::Use { what, name, level } => format!("{what} `{name}` is {}", level.as_str()),
            Why::UsePerlight { what, name } => format!("{what} `{name}` is per-light"),
            Why::Returns(n, l) => format!("`{n}` returns a {} value here", l.as_str()),
            Why::ReturnsPerlight(n) => format!("`{n}` returns a per-light value here"),
        }
    }
}

type OriginRef<'a> = Option<Rc<Origin<'a>>>;

#[derive(Clone, Debug, Default)]
struct Val<'a> {
    f: Freq,
    origin: OriginRef<'a>,
    pl_origin: OriginRef<'a>,
    /// The shader parameter a texref value comes from.
    tex: Option<Span>,
}

impl<'a> Val<'a> {
    fn constant() -> Val<'a> {
        Val::default()
    }
    /// The higher frequency, with the origin of the higher side (the first
    /// on a tie) and the first per-light origin and texref.
    fn join(self, o: Val<'a>) -> Val<'a> {
        let origin = if o.f.level > self.f.level { o.origin } else { self.origin.or(o.origin) };
        Val { f: self.f.join(o.f), origin, pl_origin: self.pl_origin.or(o.pl_origin), tex: self.tex.or(o.tex) }
    }
}

fn origin<'a>(span: Span, why: Why<'a>, via: OriginRef<'a>) -> OriginRef<'a> {
    Some(Rc::new(Origin { span, why, via }))
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DeclKind {
    Variable,
    Parameter,
}

/// One declaration in one instantiation.
#[derive(Clone, Debug)]
pub struct FreqEntry {
    pub name: String,
    pub kind: DeclKind,
    pub span: Span,
    pub ty: Option<Type>,
    /// `None` for declarations of functions no shader calls.
    pub freq: Option<Freq>,
    pub function: FnId,
    /// The shader this instantiation belongs to (`None`: not called).
    pub shader: Option<FnId>,
    /// Call sites from the shader down to this instantiation.
    pub call_path: Vec<Span>,
}

/// The one frequency side table.
#[derive(Debug, Default)]
pub struct FreqTable {
    pub entries: Vec<FreqEntry>,
    /// Per expression: the join over every instantiation.
    pub expr: Vec<Option<Freq>>,
    /// What each shader's result is (for light shaders: `Cl`).
    pub results: BTreeMap<FnId, Freq>,
    /// With [`provenance`]: the expression asked about, and why it has its
    /// highest frequency (outermost reason first).
    probe: Option<ExprId>,
    pub chain: Vec<(Span, String)>,
    chain_freq: Option<Freq>,
}

/// The lights a surface shader is analysed with.
#[derive(Clone, Debug)]
pub enum Binding {
    /// One built-in `default_light` returning `{1, 1, 1, 1}`: `Cl` is constant.
    Default,
    /// These light shaders (analysed earlier in the same table): `Cl` has
    /// the highest frequency of their results.
    Lights(Vec<FnId>),
}

struct Inst<'a> {
    f: FnId,
    ctx: Context,
    params: Vec<Val<'a>>,
    locals: Vec<Val<'a>>,
    /// Recording pass: report diagnostics and record entries.
    record: bool,
    /// Analysed without a caller: skip checks that need real arguments.
    speculative: bool,
    path: Vec<Span>,
    /// Locals and parameters read in the current pass (locals first).
    read: Vec<bool>,
    /// A store raised a variable this pass had already read: that read
    /// saw a lower frequency, and the pass must run again.
    stale: bool,
    /// A recording pass that is also the first fixpoint pass (its work
    /// counts against the fixpoint budget).
    trial: bool,
}

type RecKey = (FnId, Vec<Freq>, Vec<Option<Span>>);

struct Recorded<'a> {
    ret: Val<'a>,
    /// Where its entries are in the table, and the length of the call
    /// path they start with (the instantiation's own), to be replaced.
    entries: std::ops::Range<usize>,
    depth: usize,
    size: usize,
}

struct Eval<'a> {
    ast: &'a Ast,
    sema: &'a Sema,
    diags: &'a mut Vec<Diagnostic>,
    table: &'a mut FreqTable,
    shader: Option<FnId>,
    cl: Val<'a>,
    /// Whether light shaders are bound (`Cl` is their result) or the default headlight.
    lights_bound: bool,
    memo: HashMap<(FnId, Vec<Freq>), Val<'a>>,
    /// Recorded instantiations by arguments: a repeat at another call site
    /// copies the entries (paths re-rooted) instead of re-inlining.
    rec_memo: HashMap<RecKey, Recorded<'a>>,
    /// Keys added to `rec_memo`, in order: a trial pass that is undone
    /// takes its callees' recordings out again, so that they are recorded
    /// (diagnostics and all) when the pass runs for good.
    rec_log: Vec<RecKey>,
    /// Expression nodes inlined so far in recorded passes.
    inlined: usize,
    stack: Vec<FnId>,
    /// Current inlining depth (see [`MAX_INLINE_DEPTH`]).
    depth: usize,
    /// Expression evaluations in fixpoint passes so far, by this and
    /// earlier analyses, and the budget (see [`FIXPOINT_WORK_PER_EXPR`]).
    fix_work: usize,
    fix_budget: usize,
    /// The fixpoint budget was spent and reported.
    fix_reported: bool,
    /// The depth limit was reported (by this or, for uncalled functions,
    /// an earlier analysis: a long chain of them reports it once).
    depth_reported: bool,
    limit_hit: bool,
    tex_dims: HashMap<Span, (TexDim, Span)>,
    called: Vec<bool>,
    /// What this root wrote, for [`Memo`].
    capture: Option<&'a mut Capture>,
}

pub fn infer(ast: &Ast, sema: &Sema, diags: &mut Vec<Diagnostic>) -> FreqTable {
    infer_probing(ast, sema, diags, None, None)
}

/// As [`infer`], taking from `memo` what an earlier analysis of the same
/// file inferred for each root (a shader, or a function no shader calls)
/// whose reached functions did not change, and leaving it holding this
/// analysis' roots. The table and the diagnostics are the same.
pub(crate) fn infer_reusing(
    ast: &Ast,
    sema: &Sema,
    diags: &mut Vec<Diagnostic>,
    shapes: &[Shape],
    memo: &mut Memo,
) -> FreqTable {
    infer_probing(ast, sema, diags, None, Some((memo, shapes)))
}

/// Why `e` has its frequency: the chain of reasons (span, text) behind its
/// highest frequency over every instantiation, outermost first. Runs the
/// inference again, keeping the provenance of this one expression.
pub fn provenance(ast: &Ast, sema: &Sema, e: ExprId) -> Vec<(Span, String)> {
    let mut diags = Vec::new();
    infer_probing(ast, sema, &mut diags, Some(e), None).chain
}

/// What inference found for each root of the last analysis, relative to
/// the functions the root reached ([`prints::Frame`]): spans are numbered
/// by reached function and count from its start, expressions from its
/// lowest id. Only roots that stopped at no limit are kept.
pub(crate) type Memo = prints::Memo<Output>;

pub(crate) struct Output {
    /// A shader's result (`None` for a function no shader calls).
    result: Option<Freq>,
    entries: Vec<FreqEntry>,
    /// (reached function, expression − its base, frequency).
    exprs: Vec<(u32, u32, Freq)>,
    diags: Vec<Diagnostic>,
    /// Reached functions instantiated (called).
    called: Vec<u32>,
    /// Fixpoint work spent (the budget is shared by all roots).
    work: usize,
}

/// What a root's inference wrote, recorded as it runs.
#[derive(Default)]
struct Capture {
    exprs: Vec<(FnId, ExprId, Freq)>,
    called: Vec<FnId>,
}

/// The state shared by the roots of one analysis.
struct Shared<'a, 'm> {
    ast: &'a Ast,
    sema: &'a Sema,
    called: Vec<bool>,
    depth_reported: bool,
    /// Fixpoint work so far, the budget, whether its end was reported.
    fix: (usize, usize, bool),
    /// Reusing: this analysis' fingerprints, what the last one kept, and
    /// where this one's results are kept.
    prints: Option<Prints<'a>>,
    old: std::collections::HashMap<[u64; 2], Output>,
    memo: Option<&'m mut Memo>,
}

fn infer_probing(
    ast: &Ast,
    sema: &Sema,
    diags: &mut Vec<Diagnostic>,
    probe: Option<ExprId>,
    reuse: Option<(&mut Memo, &[Shape])>,
) -> FreqTable {
    let mut table = FreqTable { expr: vec![None; ast.exprs.len()], probe, ..FreqTable::default() };
    // Light shaders first: a bound light's result is `Cl`.
    let mut order: Vec<FnId> = ast.fn_ids().filter(|&f| ast.function(f).kind.is_shader()).collect();
    order.sort_by_key(|&f| ast.function(f).kind != FnKind::LightShader);
    // A probe needs only the shaders that reach its function (each is
    // analysed with the default binding, independently of the others).
    let probed = probe.and_then(|e| {
        let at = ast.expr(e).span;
        ast.fn_ids().find(|&f| {
            let s = ast.function(f).span;
            s.file == at.file && s.start <= at.start && at.end <= s.end
        })
    });
    if let Some(target) = probed {
        order.retain(|&s| sema.reaches(s, target));
    }
    let (mut memo, prints) = match reuse {
        Some((m, shapes)) => (Some(m), Some(Prints::new(ast, sema, shapes))),
        None => (None, None),
    };
    let mut shared = Shared {
        ast,
        sema,
        prints,
        called: vec![false; ast.functions.len()],
        // Each shader reports the depth limit; uncalled functions (those
        // past where a shader's analysis stopped, too) report it once in all.
        depth_reported: false,
        // The fixpoint budget is shared by all analyses.
        fix: (0, FIXPOINT_WORK_BASE.saturating_add(FIXPOINT_WORK_PER_EXPR.saturating_mul(ast.exprs.len())), false),
        old: memo.as_deref_mut().map(Memo::start).unwrap_or_default(),
        memo,
    };
    for f in order {
        run_root(diags, &mut table, &mut shared, f, true);
    }
    if probe.is_some() && table.chain_freq.is_some() {
        return table;
    }
    for f in ast.fn_ids() {
        if probed.is_some_and(|p| p != f) {
            continue;
        }
        if !shared.called[f.0 as usize] && !ast.function(f).kind.is_shader() {
            run_root(diags, &mut table, &mut shared, f, false);
        }
    }
    table
}

/// Infers one root: a shader (`shader`) with the default binding, or a
/// function no shader calls. With prints, an earlier analysis' result is
/// taken when the root's frame is unchanged and the fixpoint budget left
/// covers its work (then inference would find the same); a fresh result
/// is kept for the next analysis unless inference stopped at a limit.
fn run_root(diags: &mut Vec<Diagnostic>, table: &mut FreqTable, shared: &mut Shared, f: FnId, shader: bool) {
    let Some(prints) = shared.prints.as_mut() else {
        eval_root(diags, table, shared, f, shader, None);
        return;
    };
    let frame = prints.frame(u8::from(shader), f);
    if let Some(out) = shared.old.remove(&frame.key) {
        if shared.fix.0.saturating_add(out.work) <= shared.fix.1 {
            replay(&out, &frame, diags, table, shared, f);
            if let Some(memo) = shared.memo.as_deref_mut() {
                memo.keep(frame.key, out, true);
            }
            return;
        }
    }
    let (entries, first_diag, work) = (table.entries.len(), diags.len(), shared.fix.0);
    let mut capture = Capture::default();
    let stopped = eval_root(diags, table, shared, f, shader, Some(&mut capture));
    if stopped {
        return;
    }
    let out = (|| {
        let rel = |s: Span| frame.relative(s);
        let mut entries_out = Vec::with_capacity(table.entries.len() - entries);
        for e in &table.entries[entries..] {
            entries_out.push(FreqEntry {
                span: rel(e.span)?,
                function: FnId(frame.number(e.function)?),
                shader: e.shader.map(|_| FnId(0)),
                call_path: e.call_path.iter().map(|&s| rel(s)).collect::<Option<_>>()?,
                ..e.clone()
            });
        }
        let mut exprs = Vec::with_capacity(capture.exprs.len());
        for &(g, e, v) in &capture.exprs {
            let n = frame.number(g)?;
            exprs.push((n, frame.offset(n, e)?, v));
        }
        let diags_out = diags[first_diag..].iter().map(|d| try_move(d, rel)).collect::<Option<_>>()?;
        let called = capture.called.iter().map(|&g| frame.number(g)).collect::<Option<_>>()?;
        let result = shader.then(|| table.results.get(&f).copied()).flatten();
        Some(Output { result, entries: entries_out, exprs, diags: diags_out, called, work: shared.fix.0 - work })
    })();
    if let (Some(out), Some(memo)) = (out, shared.memo.as_deref_mut()) {
        memo.keep(frame.key, out, false);
    }
}

/// Writes an earlier result into this analysis, moved to where the
/// frame's functions are now.
fn replay(
    out: &Output,
    frame: &Frame,
    diags: &mut Vec<Diagnostic>,
    table: &mut FreqTable,
    shared: &mut Shared,
    f: FnId,
) {
    let abs = |s: Span| frame.absolute(s);
    for e in &out.entries {
        table.entries.push(FreqEntry {
            span: abs(e.span),
            function: frame.reached[e.function.0 as usize],
            shader: e.shader.map(|_| f),
            call_path: e.call_path.iter().map(|&s| abs(s)).collect(),
            ..e.clone()
        });
    }
    diags.extend(out.diags.iter().map(|d| d.clone().moved(abs)));
    for &(n, off, v) in &out.exprs {
        let slot = &mut table.expr[frame.expr(n, off).0 as usize];
        *slot = Some(slot.map_or(v, |s| s.join(v)));
    }
    for &n in &out.called {
        shared.called[frame.reached[n as usize].0 as usize] = true;
    }
    if let Some(r) = out.result {
        table.results.insert(f, r);
    }
    shared.fix.0 += out.work;
}

/// Runs inference for one root; whether it stopped at a limit.
fn eval_root(
    diags: &mut Vec<Diagnostic>,
    table: &mut FreqTable,
    shared: &mut Shared,
    f: FnId,
    shader: bool,
    capture: Option<&mut Capture>,
) -> bool {
    let called = std::mem::take(&mut shared.called);
    let mut ev = Eval::new(shared.ast, shared.sema, diags, table, shader.then_some(f), called);
    ev.capture = capture;
    (ev.fix_work, ev.fix_budget, ev.fix_reported) = shared.fix;
    if shader {
        ev.root(f, Binding::Default);
        shared.depth_reported |= ev.depth_reported;
    } else {
        ev.depth_reported = shared.depth_reported;
        ev.uncalled(f);
        shared.depth_reported = ev.depth_reported;
    }
    shared.called = std::mem::take(&mut ev.called);
    shared.fix = (ev.fix_work, ev.fix_budget, ev.fix_reported);
    ev.limit_hit
}

/// Frequencies of one surface shader under `binding` (for building it),
/// after its bound light shaders.
pub fn infer_bound(
    ast: &Ast,
    sema: &Sema,
    shader: FnId,
    lights: &[FnId],
    deformation: Option<FnId>,
    diags: &mut Vec<Diagnostic>,
) -> FreqTable {
    let mut table = FreqTable { expr: vec![None; ast.exprs.len()], ..FreqTable::default() };
    let mut called = vec![false; ast.functions.len()];
    let fix = (0, FIXPOINT_WORK_BASE.saturating_add(FIXPOINT_WORK_PER_EXPR.saturating_mul(ast.exprs.len())), false);
    let mut roots: Vec<(FnId, Binding)> = lights.iter().map(|&l| (l, Binding::Default)).collect();
    roots.dedup_by_key(|r| r.0);
    roots.extend(deformation.map(|d| (d, Binding::Default)));
    roots.push((shader, if lights.is_empty() { Binding::Default } else { Binding::Lights(lights.to_vec()) }));
    for (f, binding) in roots {
        let mut ev = Eval::new(ast, sema, diags, &mut table, Some(f), std::mem::take(&mut called));
        (ev.fix_work, ev.fix_budget, ev.fix_reported) = fix;
        ev.root(f, binding);
        called = ev.called;
    }
    table
}

impl<'a> Eval<'a> {
    fn new(
        ast: &'a Ast,
        sema: &'a Sema,
        diags: &'a mut Vec<Diagnostic>,
        table: &'a mut FreqTable,
        shader: Option<FnId>,
        called: Vec<bool>,
    ) -> Self {
        Eval {
            ast,
            sema,
            diags,
            table,
            shader,
            cl: Val::default(),
            lights_bound: false,
            memo: HashMap::default(),
            rec_memo: HashMap::default(),
            rec_log: Vec::new(),
            inlined: 0,
            stack: Vec::new(),
            depth: 0,
            fix_work: 0,
            fix_budget: usize::MAX,
            fix_reported: false,
            depth_reported: false,
            limit_hit: false,
            tex_dims: HashMap::default(),
            called,
            capture: None,
        }
    }

    fn root(&mut self, f: FnId, binding: Binding) {
        let func = self.ast.function(f);
        let cl_level = match &binding {
            Binding::Default => Level::Constant,
            Binding::Lights(ls) => {
                ls.iter().filter_map(|l| self.table.results.get(l)).map(|f| f.level).max().unwrap_or(Level::Constant)
            }
        };
        self.lights_bound = matches!(binding, Binding::Lights(_));
        self.cl = Val { f: Freq { level: cl_level, perlight: true }, origin: None, pl_origin: None, tex: None };
        let params: Vec<Val> = func.params.iter().map(|p| self.shader_param(func.kind, p)).collect();
        let ret = self.instantiate(f, params, true, false, Vec::new());
        self.table.results.insert(f, ret.f);
        // Past a limit values are unknown (reported as fragment): no checks.
        if self.limit_hit {
            return;
        }
        let Some(ret_expr) = last_return(func) else { return };
        let span = self.ast.expr(ret_expr).span;
        match func.kind {
            FnKind::SurfaceShader if ret.f.perlight => {
                let mut d =
                    Diagnostic::new(Code::FreqPerlightEscape, span, "a per-light value reaches the shader's result")
                        .label("this value has one instance per light");
                d = add_chain(d, &ret.pl_origin);
                d = d.note("sum the lights first: `integrate(...)`");
                self.diags.push(d);
            }
            FnKind::DeformationShader if ret.f.level > Level::Vertex => {
                let mut d = Diagnostic::new(
                    Code::FreqStageOutput,
                    span,
                    format!(
                        "a deformation shader's position must be computed per vertex, but this is {}",
                        ret.f.level.as_str()
                    ),
                )
                .label(format!("{} value", ret.f.level.as_str()));
                d = add_chain(d, &ret.origin);
                self.diags.push(d);
            }
            _ => {}
        }
    }

    fn uncalled(&mut self, f: FnId) {
        let func = self.ast.function(f);
        let params: Vec<Val> = func
            .params
            .iter()
            .map(|p| Val {
                // `perlight` outside surface context is already an error:
                // ignored here, so that it does not cascade.
                f: Freq {
                    level: p.mods.freq.map_or(Level::Constant, |m| m.0),
                    perlight: p.mods.perlight.is_some() && func.kind.context() == Context::Surface,
                },
                ..Val::default()
            })
            .collect();
        self.instantiate(f, params, true, true, Vec::new());
    }

    fn shader_param(&self, kind: FnKind, p: &'a Param) -> Val<'a> {
        let perlight = false;
        let (level, why) = match p.mods.freq {
            Some((l, _)) => (l, Why::ShaderParam { name: &p.name.name, level: l, default_for: None }),
            None => {
                let l = match (kind, p.ty) {
                    (FnKind::LightShader, _) => Level::PrimitiveGroup,
                    (_, Some(Type::Matrix3 | Type::Matrix4 | Type::Texref)) => Level::PrimitiveGroup,
                    _ => Level::Vertex,
                };
                let t = p.ty.map_or("?", |t| t.name());
                (l, Why::ShaderParam { name: &p.name.name, level: l, default_for: Some((t, kind.describe())) })
            }
        };
        Val {
            f: Freq { level, perlight },
            origin: origin(p.name.span, why, None),
            pl_origin: None,
            tex: (p.ty == Some(Type::Texref)).then_some(p.name.span),
        }
    }

    /// Inlines `f` with the given parameter values; returns the result.
    fn instantiate(
        &mut self,
        f: FnId,
        params: Vec<Val<'a>>,
        record: bool,
        speculative: bool,
        path: Vec<Span>,
    ) -> Val<'a> {
        if self.stack.contains(&f) {
            // Recursion: diagnosed by name resolution.
            return Val { f: Freq { level: Level::Fragment, perlight: false }, ..Val::default() };
        }
        let freqs = || params.iter().map(|p| p.f).collect::<Vec<_>>();
        let (key, rec_key): (_, Option<RecKey>) = if record {
            (None, Some((f, freqs(), params.iter().map(|p| p.tex).collect())))
        } else {
            (Some((f, freqs())), None)
        };
        if let Some(key) = &key {
            if let Some(v) = self.memo.get(key) {
                return v.clone();
            }
        }
        if let Some(rec_key) = &rec_key {
            self.called[f.0 as usize] = true;
            if let Some(c) = &mut self.capture {
                c.called.push(f);
            }
            if let Some(r) = self.rec_memo.get(rec_key) {
                let (ret, size, depth) = (r.ret.clone(), r.size, r.depth);
                // Entries stay in the table until an undone trial pass takes
                // them out, and it takes this recording out with them.
                for i in r.entries.clone() {
                    let e = &self.table.entries[i];
                    let mut p = path.clone();
                    p.extend_from_slice(e.call_path.get(depth..).unwrap_or_default());
                    let e = FreqEntry { call_path: p, ..e.clone() };
                    self.table.entries.push(e);
                }
                self.count_inlined(size, path.first().copied());
                return ret;
            }
        }
        let func = self.ast.function(f);
        let sf = &self.sema.fns[f.0 as usize];
        let mut locals = Vec::with_capacity(sf.locals.len());
        for l in &sf.locals {
            let perlight = l.mods.perlight.is_some() && func.kind.context() == Context::Surface;
            let v = match l.mods.freq {
                Some((lvl, span)) => Val {
                    f: Freq { level: lvl, perlight },
                    origin: origin(span, Why::Declared(&l.name.name, lvl), None),
                    pl_origin: l.mods.perlight.and_then(|s| origin(s, Why::DeclaredPerlight(&l.name.name), None)),
                    tex: None,
                },
                None => Val {
                    f: Freq { level: Level::Constant, perlight },
                    pl_origin: l.mods.perlight.and_then(|s| origin(s, Why::DeclaredPerlight(&l.name.name), None)),
                    ..Val::default()
                },
            };
            locals.push(v);
        }
        let mut inst = Inst {
            f,
            ctx: func.kind.context(),
            params,
            locals,
            record: false,
            speculative,
            path,
            read: vec![false; sf.locals.len() + func.params.len()],
            stale: false,
            trial: false,
        };
        self.stack.push(f);
        self.depth += CALL_DEPTH_COST;
        // Least fixpoint: unqualified locals only rise, and the lattice is
        // 4 levels x perlight, so this ends within 8 passes per variable.
        let bound = 2 + 8 * (inst.locals.len() + inst.params.len());
        let mut ret = Val::default();
        let (start, inlined) = (self.table.entries.len(), self.inlined);
        // A pass in which no read saw a value that a later store raised is
        // the fixpoint: running it again would compute the same values. So
        // the first pass of a recorded instantiation records (the usual
        // case, straight-line code that reads each value after its last
        // raise, then needs no second pass); where it turns out stale, what
        // it recorded is undone and the passes run as for any other.
        let mut settled = false;
        if record {
            let (diags, exprs, log) =
                (self.diags.len(), self.capture.as_ref().map_or(0, |c| c.exprs.len()), self.rec_log.len());
            inst.record = true;
            inst.trial = true;
            ret = self.body(&mut inst);
            inst.trial = false;
            settled = !inst.stale || self.limit_hit;
            if !settled {
                self.diags.truncate(diags);
                self.table.entries.truncate(start);
                if let Some(c) = &mut self.capture {
                    c.exprs.truncate(exprs);
                }
                self.inlined = inlined;
                for k in self.rec_log.drain(log..) {
                    self.rec_memo.remove(&k);
                }
                inst.record = false;
            }
        }
        for _ in 0..bound {
            if settled {
                break;
            }
            inst.read.iter_mut().for_each(|r| *r = false);
            inst.stale = false;
            ret = self.body(&mut inst);
            if !inst.stale || self.limit_hit {
                break;
            }
        }
        if record {
            if !settled {
                inst.record = true;
                ret = self.body(&mut inst);
            }
            self.record_entries(&inst);
            if let Some(rec_key) = rec_key {
                let recorded = Recorded {
                    ret: ret.clone(),
                    entries: start..self.table.entries.len(),
                    depth: inst.path.len(),
                    size: self.inlined - inlined,
                };
                self.rec_log.push(rec_key.clone());
                self.rec_memo.insert(rec_key, recorded);
            }
        }
        self.stack.pop();
        self.depth -= CALL_DEPTH_COST;
        if let Some(key) = key {
            self.memo.insert(key, ret.clone());
        }
        ret
    }

    /// Counts inlined expression nodes; past the limit, analysis stops.
    fn count_inlined(&mut self, n: usize, at: Option<Span>) {
        self.inlined += n;
        if self.inlined <= MAX_INLINE || self.limit_hit {
            return;
        }
        self.limit_hit = true;
        let Some(span) = at else { return };
        self.diags.push(
            Diagnostic::new(
                Code::LimitInlineSize,
                span,
                format!("inlining this shader's calls produces more than {MAX_INLINE} expression nodes"),
            )
            .label("analysis stopped inside this call")
            .note("frequencies past this point are not inferred; reduce the depth or fan-out of nested calls"),
        );
    }

    /// Inlining nests too deeply: analysis stops (see [`MAX_INLINE_DEPTH`]).
    fn too_deep(&mut self, span: Span) {
        self.limit_hit = true;
        if std::mem::replace(&mut self.depth_reported, true) {
            return;
        }
        self.diags.push(
            Diagnostic::new(
                Code::LimitInlineSize,
                span,
                format!("calls and expressions nest more than {MAX_INLINE_DEPTH} levels deep when inlined"),
            )
            .label("analysis stopped inside this call")
            .note(format!("each call counts as {CALL_DEPTH_COST} levels; frequencies past this point are not inferred"))
            .note("reduce the depth of nested calls or of the expressions around them"),
        );
    }

    /// The fixpoint passes took too long: analysis stops, for good (see
    /// [`FIXPOINT_WORK_PER_EXPR`]).
    fn fixpoint_spent(&mut self, span: Span) {
        self.limit_hit = true;
        if std::mem::replace(&mut self.fix_reported, true) {
            return;
        }
        self.diags.push(
            Diagnostic::new(
                Code::LimitInlineSize,
                span,
                format!("frequency inference needs more than {} evaluations to settle", self.fix_budget),
            )
            .label("analysis stopped here")
            .note("values flowing backwards through many assignments (`a = b; b = c; ...`) take one pass each")
            .note("frequencies past this point are not inferred"),
        );
    }

    fn record_entries(&mut self, inst: &Inst) {
        let func = self.ast.function(inst.f);
        let sf = &self.sema.fns[inst.f.0 as usize];
        let known = !inst.speculative;
        for (p, v) in func.params.iter().zip(&inst.params) {
            self.table.entries.push(FreqEntry {
                name: p.name.name.clone(),
                kind: DeclKind::Parameter,
                span: p.name.span,
                ty: p.ty,
                freq: known.then_some(v.f),
                function: inst.f,
                shader: self.shader,
                call_path: inst.path.clone(),
            });
        }
        for (l, v) in sf.locals.iter().zip(&inst.locals) {
            self.table.entries.push(FreqEntry {
                name: l.name.name.clone(),
                kind: DeclKind::Variable,
                span: l.name.span,
                ty: l.ty,
                freq: known.then_some(v.f),
                function: inst.f,
                shader: self.shader,
                call_path: inst.path.clone(),
            });
        }
    }

    fn body(&mut self, inst: &mut Inst<'a>) -> Val<'a> {
        let func = self.ast.function(inst.f);
        let sf = &self.sema.fns[inst.f.0 as usize];
        let mut ret: Option<Val> = None;
        for (si, stmt) in func.body.iter().enumerate() {
            match &stmt.kind {
                StmtKind::Decl(d) => {
                    let Some(init) = d.init else { continue };
                    let v = self.expr(inst, init);
                    if let Some(&l) = sf.decl_local.get(&si) {
                        self.store(inst, Res::Local(l), v, init);
                    }
                }
                StmtKind::Assign { value: Some(value), .. } => {
                    let v = self.expr(inst, *value);
                    if let Some(&res) = sf.assign_target.get(&si) {
                        self.store(inst, res, v, *value);
                    }
                }
                StmtKind::Assign { value: None, .. } => {}
                StmtKind::Expr(e) => {
                    self.expr(inst, *e);
                }
                StmtKind::Return(Some(e)) => {
                    let v = self.expr(inst, *e);
                    if ret.is_none() {
                        ret = Some(v);
                    }
                }
                StmtKind::Return(None) => {}
            }
        }
        ret.unwrap_or_default()
    }

    /// Writes `v` to a variable: raises an unqualified one, checks a
    /// declared one.
    fn store(&mut self, inst: &mut Inst<'a>, res: Res, v: Val<'a>, at: ExprId) {
        let nlocals = inst.locals.len();
        let (slot, fixed, name, mods, read) = match res {
            Res::Local(l) => {
                let info = &self.sema.fns[inst.f.0 as usize].locals[l as usize];
                let read = inst.read[l as usize];
                (&mut inst.locals[l as usize], info.mods.freq.is_some(), &info.name.name, &info.mods, read)
            }
            Res::Param(p) => {
                let func = self.ast.function(inst.f);
                let param = &func.params[p as usize];
                let read = inst.read[nlocals + p as usize];
                // A shader's parameters are inputs: their frequency (declared
                // or default) is fixed, so an assignment cannot raise it.
                let fixed = func.kind.is_shader() || param.mods.freq.is_some();
                (&mut inst.params[p as usize], fixed, &param.name.name, &param.mods, read)
            }
            _ => return,
        };
        if !fixed {
            let (raised, tex) = (slot.f.join(v.f), slot.tex.or(v.tex));
            inst.stale |= read && raised != slot.f;
            let why = Why::Assigned(name, raised.level);
            let o = if v.f.level > slot.f.level {
                origin(self.ast.expr(at).span, why, v.origin.clone())
            } else {
                slot.origin.clone()
            };
            let pl = slot.pl_origin.clone().or_else(|| {
                v.f.perlight
                    .then(|| origin(self.ast.expr(at).span, Why::AssignedPerlight(name), v.pl_origin.clone()))
                    .flatten()
            });
            *slot = Val { f: raised, origin: o, pl_origin: pl, tex };
            return;
        }
        if !inst.record || self.limit_hit {
            return;
        }
        let declared = slot.f;
        let span = self.ast.expr(at).span;
        if v.f.level > declared.level {
            let decl_span = match res {
                Res::Param(p) => self.ast.function(inst.f).params[p as usize].name.span,
                _ => span,
            };
            let (lvl, mspan) = mods.freq.unwrap_or((declared.level, decl_span));
            let mut d = Diagnostic::new(
                Code::FreqDemotion,
                span,
                format!("`{}` variable `{name}` cannot hold a {} value", lvl.as_str(), v.f.level.as_str()),
            )
            .label(format!("computed per {}", level_unit(v.f.level)))
            .secondary(mspan, format!("`{name}` is declared `{}` here", lvl.as_str()));
            d = add_chain(d, &v.origin);
            let (fix_span, fix_text) = match mods.freq {
                Some(_) => (mspan, v.f.level.as_str().to_string()),
                None => {
                    // Unqualified shader parameter: insert a modifier before its type.
                    let p = match res {
                        Res::Param(p) => self.ast.function(inst.f).params[p as usize].span,
                        _ => span,
                    };
                    (Span { end: p.start, ..p }, format!("{} ", v.f.level.as_str()))
                }
            };
            d = d.note("values may be promoted to a higher frequency, never demoted").fix(
                format!("declare `{name}` as `{}`", v.f.level.as_str()),
                fix_span,
                fix_text,
            );
            self.diags.push(d);
        }
        if v.f.perlight && !declared.perlight {
            let mut d = Diagnostic::new(
                Code::FreqPerlightToNonperlight,
                span,
                format!("variable `{name}` is not `perlight` but is given a per-light value"),
            )
            .label("one value per light");
            d = add_chain(d, &v.pl_origin);
            if let Some((_, mspan)) = mods.freq {
                d = d.fix("declare it `perlight`", Span { end: mspan.start, ..mspan }, "perlight ");
            }
            d = d.note("sum over the lights with `integrate(...)`, or declare the variable `perlight`");
            self.diags.push(d);
        }
    }

    fn expr(&mut self, inst: &mut Inst<'a>, e: ExprId) -> Val<'a> {
        if inst.record {
            self.count_inlined(1, inst.path.first().copied().or(Some(self.ast.expr(e).span)));
        }
        if self.limit_hit {
            return Val { f: Freq { level: Level::Fragment, perlight: false }, ..Val::default() };
        }
        if !inst.record || inst.trial {
            self.fix_work += 1;
            if self.fix_work > self.fix_budget {
                self.fixpoint_spent(inst.path.first().copied().unwrap_or(self.ast.expr(e).span));
                return Val { f: Freq { level: Level::Fragment, perlight: false }, ..Val::default() };
            }
        }
        if self.depth >= MAX_INLINE_DEPTH {
            self.too_deep(inst.path.first().copied().unwrap_or(self.ast.expr(e).span));
            return Val { f: Freq { level: Level::Fragment, perlight: false }, ..Val::default() };
        }
        self.depth += 1;
        let ast = self.ast;
        let node = ast.expr(e);
        let v = match &node.kind {
            ExprKind::Number(_) | ExprKind::Bool(_) | ExprKind::Error => Val::constant(),
            ExprKind::Paren(x) => self.expr(inst, *x),
            ExprKind::Unary { operand, .. } => self.expr(inst, *operand),
            ExprKind::Binary { lhs, rhs, .. } => {
                let a = self.expr(inst, *lhs);
                let b = self.expr(inst, *rhs);
                a.join(b)
            }
            ExprKind::Brace { elems, .. } => {
                let mut acc = Val::constant();
                for &x in elems {
                    let v = self.expr(inst, x);
                    acc = acc.join(v);
                }
                acc
            }
            ExprKind::Index { base, index } => {
                let b = self.expr(inst, *base);
                let i = self.expr(inst, *index);
                if inst.record && i.f.level > Level::Constant {
                    let mut d = Diagnostic::new(
                        Code::FreqIndexNotConstant,
                        ast.expr(*index).span,
                        format!("component index must be a constant, but this is {}", i.f.level.as_str()),
                    )
                    .label(format!("{} value", i.f.level.as_str()));
                    d = add_chain(d, &i.origin);
                    self.diags.push(d);
                }
                Val { tex: None, ..b.join(i) }
            }
            ExprKind::Name(id) => self.name(inst, e, id),
            ExprKind::Call { callee, args } => self.call(inst, e, callee, args),
        };
        self.depth -= 1;
        if inst.record {
            let slot = &mut self.table.expr[e.0 as usize];
            *slot = Some(slot.map_or(v.f, |s| s.join(v.f)));
            if let Some(c) = &mut self.capture {
                c.exprs.push((inst.f, e, v.f));
            }
            if self.table.probe == Some(e) && self.table.chain_freq.is_none_or(|f| f.join(v.f) != f) {
                self.table.chain_freq = Some(v.f);
                self.table.chain = chain_of(&v);
            }
        }
        v
    }

    fn name(&mut self, inst: &mut Inst<'a>, e: ExprId, id: &'a Ident) -> Val<'a> {
        let Some(res) = self.sema.res(e) else { return Val::constant() };
        let nlocals = inst.locals.len();
        let (inner, what) = match res {
            Res::Local(l) => {
                inst.read[l as usize] = true;
                (&inst.locals[l as usize], "variable")
            }
            Res::Param(p) => {
                inst.read[nlocals + p as usize] = true;
                (&inst.params[p as usize], "parameter")
            }
            Res::Constant(_) | Res::Broken => return Val::constant(),
            Res::Predefined(p) => {
                let pd = &PREDEFINED[p as usize];
                if pd.is_light_color() {
                    let why = Why::LightColor(self.lights_bound.then_some(self.cl.f.level));
                    let o = origin(id.span, why, None);
                    return Val { f: self.cl.f, origin: o.clone(), pl_origin: o, tex: None };
                }
                let perlight = pd.perlight && inst.ctx == Context::Surface;
                let o = origin(id.span, Why::Predefined(pd.name, pd.level), None);
                let pl = perlight.then(|| origin(id.span, Why::PredefinedPerlight(pd.name), None)).flatten();
                return Val { f: Freq { level: pd.level, perlight }, origin: o, pl_origin: pl, tex: None };
            }
        };
        let lvl = inner.f.level;
        let o = if lvl > Level::Constant {
            origin(id.span, Why::Use { what, name: &id.name, level: lvl }, inner.origin.clone())
        } else {
            None
        };
        let pl = if inner.f.perlight {
            origin(id.span, Why::UsePerlight { what, name: &id.name }, inner.pl_origin.clone())
        } else {
            None
        };
        Val { f: inner.f, origin: o, pl_origin: pl, tex: inner.tex }
    }

    fn call(&mut self, inst: &mut Inst<'a>, e: ExprId, callee: &'a Ident, args: &'a [ExprId]) -> Val<'a> {
        let span = self.ast.expr(e).span;
        let target = self.sema.callee(e);
        if let Some(Callee::User(g)) = target {
            let vals: Vec<Val> = args.iter().map(|&a| self.expr(inst, a)).collect();
            return self.call_user(inst, g, span, callee, args, vals);
        }
        // A built-in: its arguments joined as they come, no vector of them.
        let mut first: Option<Val> = None;
        let mut joined = Val::constant();
        for &a in args {
            let v = self.expr(inst, a);
            if first.is_none() {
                first = Some(v.clone());
            }
            joined = joined.join(v);
        }
        match target {
            // An unresolved call (already an error): a neutral value, so that
            // its arguments do not cascade into frequency errors.
            None | Some(Callee::User(_)) => Val::constant(),
            Some(Callee::Builtin(b)) => match b.freq() {
                FreqRule::Join => joined,
                FreqRule::Fragment => {
                    if let (Some(dim), Some(t)) = (b.tex(), &first) {
                        if let (Some(root), true) = (t.tex, inst.record) {
                            self.texture_dim(root, dim, span);
                        }
                    }
                    let why = match b.tex() {
                        Some(_) => Why::Lookup(b.name()),
                        None => Why::FragmentOnly(b.name()),
                    };
                    Val {
                        f: Freq { level: Level::Fragment, perlight: joined.f.perlight },
                        origin: origin(span, why, None),
                        pl_origin: joined.pl_origin,
                        tex: None,
                    }
                }
                FreqRule::Integrate => {
                    let v = first.unwrap_or_default();
                    if inst.record
                        && !inst.speculative
                        && !self.limit_hit
                        && !v.f.perlight
                        && inst.ctx == Context::Surface
                    {
                        self.diags.push(
                            Diagnostic::new(
                                Code::FreqIntegrateNotPerlight,
                                args.first().map_or(span, |&a| self.ast.expr(a).span),
                                "`integrate` needs a per-light value",
                            )
                            .label("this does not vary per light")
                            .note("use `L`, `H`, `Sdist`, `Cl` or a perlight variable inside `integrate(...)`"),
                        );
                    }
                    Val { f: Freq { level: v.f.level, perlight: false }, origin: v.origin, pl_origin: None, tex: None }
                }
            },
        }
    }

    /// A call of user function `g` with the argument values `vals`.
    fn call_user(
        &mut self,
        inst: &mut Inst<'a>,
        g: FnId,
        span: Span,
        callee: &'a Ident,
        args: &'a [ExprId],
        vals: Vec<Val<'a>>,
    ) -> Val<'a> {
        let func = self.ast.function(g);
        let mut params = Vec::with_capacity(vals.len());
        let surface = func.kind.context() == Context::Surface;
        for (i, (p, v)) in func.params.iter().zip(vals).enumerate() {
            params.push(self.bind_param(inst, p, surface, v, args.get(i).copied()));
        }
        let mut path = Vec::new();
        if inst.record {
            path = inst.path.clone();
            path.push(span);
        }
        let r = self.instantiate(g, params, inst.record, inst.speculative, path);
        let o = if r.f.level > Level::Constant {
            origin(span, Why::Returns(&callee.name, r.f.level), r.origin.clone())
        } else {
            None
        };
        let pl = r.f.perlight.then(|| origin(span, Why::ReturnsPerlight(&callee.name), r.pl_origin.clone())).flatten();
        Val { f: r.f, origin: o, pl_origin: pl, tex: r.tex }
    }

    /// The value a parameter takes for an argument, checking constraints.
    /// `surface`: the callee is a surface function, where `perlight`
    /// parameters exist (elsewhere the checker reports the modifier).
    fn bind_param(&mut self, inst: &Inst<'a>, p: &'a Param, surface: bool, v: Val<'a>, arg: Option<ExprId>) -> Val<'a> {
        let perlight = p.mods.perlight.is_some() && surface;
        let Some((lvl, mspan)) = p.mods.freq else {
            let mut v = v;
            if perlight && !v.f.perlight {
                v.f.perlight = true;
            }
            return v;
        };
        if inst.record && !self.limit_hit {
            if let Some(a) = arg {
                let aspan = self.ast.expr(a).span;
                if v.f.level > lvl {
                    let mut d = Diagnostic::new(
                        Code::FreqParamConstraint,
                        aspan,
                        format!(
                            "parameter `{}` is declared `{}`, but this argument is {}",
                            p.name.name,
                            lvl.as_str(),
                            v.f.level.as_str()
                        ),
                    )
                    .label(format!("computed per {}", level_unit(v.f.level)))
                    .secondary(mspan, format!("`{}` is declared `{}` here", p.name.name, lvl.as_str()));
                    d = add_chain(d, &v.origin);
                    self.diags.push(d);
                }
                if v.f.perlight && !perlight {
                    let mut d = Diagnostic::new(
                        Code::FreqPerlightToNonperlight,
                        aspan,
                        format!("parameter `{}` is not `perlight` but this argument is per-light", p.name.name),
                    )
                    .label("one value per light")
                    .fix(
                        "declare the parameter `perlight`",
                        Span { end: mspan.start, ..mspan },
                        "perlight ",
                    );
                    d = add_chain(d, &v.pl_origin);
                    self.diags.push(d);
                }
            }
        }
        // A per-light argument stays per-light even where the parameter is
        // wrongly declared without `perlight` (reported above): what follows
        // is then checked as it will be once the parameter is fixed, and
        // `integrate(f(Cl))` is not also reported as not per-light.
        let perlight = perlight || v.f.perlight;
        Val {
            f: Freq { level: lvl, perlight },
            origin: origin(mspan, Why::ShaderParam { name: &p.name.name, level: lvl, default_for: None }, None),
            pl_origin: if perlight { v.pl_origin } else { None },
            tex: v.tex,
        }
    }

    fn texture_dim(&mut self, root: Span, dim: TexDim, at: Span) {
        match self.tex_dims.get(&root) {
            Some(&(d, first)) if d != dim => {
                self.diags.push(
                    Diagnostic::new(
                        Code::TypeTexrefDimension,
                        at,
                        format!("texture used as {} here but as {} before", dim.name(), d.name()),
                    )
                    .label(format!("{} lookup", dim.name()))
                    .secondary(first, format!("{} lookup", d.name()))
                    .secondary(root, "the texref"),
                );
            }
            Some(_) => {}
            None => {
                self.tex_dims.insert(root, (dim, at));
            }
        }
    }
}

fn level_unit(l: Level) -> &'static str {
    match l {
        Level::Constant => "compilation",
        Level::PrimitiveGroup => "draw (primitive group)",
        Level::Vertex => "vertex",
        Level::Fragment => "fragment",
    }
}

/// Secondary labels for the provenance chain (at most three, no repeats).
fn add_chain(mut d: Diagnostic, o: &OriginRef) -> Diagnostic {
    let mut cur = o.clone();
    let mut n = 0;
    while let Some(x) = cur {
        if n == 3 {
            break;
        }
        if x.span != d.primary.span && !d.secondary.iter().any(|l| l.span == x.span) {
            d = d.secondary(x.span, x.why.text());
            n += 1;
        }
        cur = x.via.clone();
    }
    d
}

/// The reasons behind a value: its level's chain, then its per-light one.
fn chain_of(v: &Val) -> Vec<(Span, String)> {
    let mut out: Vec<(Span, String)> = Vec::new();
    for start in [&v.origin, &v.pl_origin] {
        let mut cur = start.clone();
        while let Some(x) = cur {
            // Bounded: a chain of variables can be as long as the program.
            if out.len() == 32 {
                return out;
            }
            let text = x.why.text();
            if !out.iter().any(|(s, t)| *s == x.span && *t == text) {
                out.push((x.span, text));
            }
            cur = x.via.clone();
        }
    }
    out
}

fn last_return(f: &Function) -> Option<ExprId> {
    f.body.iter().find_map(|s| match s.kind {
        StmtKind::Return(Some(e)) => Some(e),
        _ => None,
    })
}
