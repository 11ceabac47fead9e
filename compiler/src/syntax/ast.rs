//! The AST: plain data in arenas, indexed by ids. Semantics live in side
//! tables elsewhere. Missing pieces (from syntax errors) are `None` or
//! [`ExprKind::Error`], never a panic.

pub use rtsl_ir::ops::{BinaryOp, Level, UnaryOp};
pub use rtsl_ir::predefined::Context;
use rtsl_ir::types::Type;
use rtsl_ir::Span;

#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ExprId(pub u32);
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FnId(pub u32);

#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

/// Modifiers after validation: at most one frequency, perlight or not.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Modifiers {
    pub freq: Option<(Level, Span)>,
    pub perlight: Option<Span>,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum FnKind {
    SurfaceShader,
    LightShader,
    DeformationShader,
    /// A plain function: built-ins only, no predefined variables.
    Plain,
    /// A `surface` function.
    Surface,
    /// A `light` function.
    Light,
}

impl FnKind {
    pub fn is_shader(self) -> bool {
        matches!(self, FnKind::SurfaceShader | FnKind::LightShader | FnKind::DeformationShader)
    }
    pub fn context(self) -> Context {
        match self {
            FnKind::SurfaceShader | FnKind::Surface => Context::Surface,
            FnKind::LightShader | FnKind::Light => Context::Light,
            FnKind::DeformationShader => Context::Deformation,
            FnKind::Plain => Context::Plain,
        }
    }
    pub fn describe(self) -> &'static str {
        match self {
            FnKind::SurfaceShader => "surface shader",
            FnKind::LightShader => "light shader",
            FnKind::DeformationShader => "deformation shader",
            FnKind::Plain => "function",
            FnKind::Surface => "surface function",
            FnKind::Light => "light function",
        }
    }
}

#[derive(Clone, Debug)]
pub struct Param {
    pub mods: Modifiers,
    pub ty: Option<Type>,
    pub name: Ident,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct Decl {
    pub mods: Modifiers,
    pub ty: Option<Type>,
    pub name: Ident,
    pub init: Option<ExprId>,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub enum StmtKind {
    Decl(Decl),
    Assign { target: Ident, value: Option<ExprId> },
    Expr(ExprId),
    Return(Option<ExprId>),
}

#[derive(Clone, Debug)]
pub struct Stmt {
    pub kind: StmtKind,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct Function {
    pub kind: FnKind,
    pub ret: Option<Type>,
    pub ret_span: Span,
    pub name: Ident,
    pub params: Vec<Param>,
    pub body: Vec<Stmt>,
    /// Names of declarations swallowed by syntax errors: known to exist,
    /// of unknown type, so that their uses do not cascade.
    pub broken_decls: Vec<String>,
    /// Indices in `body` of statements damaged by a syntax error: those that
    /// contain one, and expression statements right after one (the tail of a
    /// broken statement: `float = 3;` leaves `3;`). Their values may be
    /// incomplete, so they get no type, redefinition or no-effect diagnostics.
    pub broken_stmts: Vec<usize>,
    pub has_syntax_errors: bool,
    pub span: Span,
    pub body_span: Span,
}

#[derive(Clone, Debug)]
pub enum ExprKind {
    Number(f64),
    Bool(bool),
    Name(Ident),
    Call {
        callee: Ident,
        args: Vec<ExprId>,
    },
    Index {
        base: ExprId,
        index: ExprId,
    },
    Unary {
        op: UnaryOp,
        operand: ExprId,
    },
    Binary {
        op: BinaryOp,
        lhs: ExprId,
        rhs: ExprId,
    },
    /// `{...}`; `rows` when every element is itself a brace list.
    Brace {
        elems: Vec<ExprId>,
        rows: bool,
    },
    Paren(ExprId),
    /// Erroneous or missing; already diagnosed.
    Error,
}

impl ExprKind {
    /// Calls `f` with each direct operand, in source order.
    pub fn each_child(&self, mut f: impl FnMut(ExprId)) {
        match self {
            ExprKind::Number(_) | ExprKind::Bool(_) | ExprKind::Name(_) | ExprKind::Error => {}
            ExprKind::Call { args, .. } => args.iter().for_each(|&a| f(a)),
            ExprKind::Index { base, index } => {
                f(*base);
                f(*index);
            }
            ExprKind::Unary { operand, .. } | ExprKind::Paren(operand) => f(*operand),
            ExprKind::Binary { lhs, rhs, .. } => {
                f(*lhs);
                f(*rhs);
            }
            ExprKind::Brace { elems, .. } => elems.iter().for_each(|&a| f(a)),
        }
    }
}

#[derive(Clone, Debug)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

/// A top-level item other than a function.
#[derive(Clone, Debug)]
pub struct Include {
    pub path: String,
    pub span: Span,
}

/// All files of a compilation, lowered into one arena.
#[derive(Clone, Debug, Default)]
pub struct Ast {
    pub functions: Vec<Function>,
    pub constants: Vec<Decl>,
    pub exprs: Vec<Expr>,
}

impl Ast {
    pub fn expr(&self, id: ExprId) -> &Expr {
        &self.exprs[id.0 as usize]
    }
    pub fn function(&self, id: FnId) -> &Function {
        &self.functions[id.0 as usize]
    }
    pub fn add_expr(&mut self, kind: ExprKind, span: Span) -> ExprId {
        self.exprs.push(Expr { kind, span });
        ExprId(self.exprs.len() as u32 - 1)
    }
    /// The direct operands of an expression, in source order.
    pub fn children(&self, id: ExprId) -> Vec<ExprId> {
        let mut out = Vec::new();
        self.each_child(id, |c| out.push(c));
        out
    }
    /// Calls `f` with each direct operand of an expression, in source
    /// order, without allocating (walks over whole bodies use it).
    pub fn each_child(&self, id: ExprId, f: impl FnMut(ExprId)) {
        self.expr(id).kind.each_child(f)
    }
    pub fn fn_ids(&self) -> impl Iterator<Item = FnId> {
        (0..self.functions.len() as u32).map(FnId)
    }
}

/// Where positions of a separately parsed piece land in the file: `delta`
/// bytes later (wrapping: a piece parsed after a prefix of its own moves
/// back), and `extra` more from `from` on (a body emptied for parsing).
#[derive(Copy, Clone, Debug)]
pub(crate) struct Shift {
    pub delta: u32,
    pub from: u32,
    pub extra: u32,
}

impl Shift {
    pub fn by(delta: u32) -> Shift {
        Shift { delta, from: u32::MAX, extra: 0 }
    }
    pub fn pos(self, p: u32) -> u32 {
        p.wrapping_add(self.delta).wrapping_add(if p >= self.from { self.extra } else { 0 })
    }
    pub fn span(self, s: Span) -> Span {
        Span { file: s.file, start: self.pos(s.start), end: self.pos(s.end) }
    }
}

/// Moves a separately parsed piece into an arena: positions by a
/// [`Shift`], expression ids after the arena's own. Every field is named,
/// so a new one is a compile error here until it is moved too.
struct Move {
    shift: Shift,
    exprs: u32,
}

impl Move {
    fn span(&self, s: Span) -> Span {
        self.shift.span(s)
    }
    fn id(&self, e: ExprId) -> ExprId {
        ExprId(e.0 + self.exprs)
    }
    fn ident(&self, i: &mut Ident) {
        i.span = self.span(i.span);
    }
    fn mods(&self, m: &mut Modifiers) {
        let Modifiers { freq, perlight } = m;
        if let Some((_, s)) = freq {
            *s = self.span(*s);
        }
        if let Some(s) = perlight {
            *s = self.span(*s);
        }
    }
    fn decl(&self, d: &mut Decl) {
        let Decl { mods, ty: _, name, init, span } = d;
        self.mods(mods);
        self.ident(name);
        *init = init.map(|e| self.id(e));
        *span = self.span(*span);
    }
    fn stmt(&self, s: &mut Stmt) {
        let Stmt { kind, span } = s;
        match kind {
            StmtKind::Decl(d) => self.decl(d),
            StmtKind::Assign { target, value } => {
                self.ident(target);
                *value = value.map(|e| self.id(e));
            }
            StmtKind::Expr(e) => *e = self.id(*e),
            StmtKind::Return(e) => *e = e.map(|e| self.id(e)),
        }
        *span = self.span(*span);
    }
    fn function(&self, f: &mut Function) {
        let Function {
            kind: _,
            ret: _,
            ret_span,
            name,
            params,
            body,
            broken_decls: _,
            broken_stmts: _,
            has_syntax_errors: _,
            span,
            body_span,
        } = f;
        *ret_span = self.span(*ret_span);
        self.ident(name);
        for Param { mods, ty: _, name, span } in params {
            self.mods(mods);
            self.ident(name);
            *span = self.span(*span);
        }
        body.iter_mut().for_each(|s| self.stmt(s));
        *span = self.span(*span);
        *body_span = self.span(*body_span);
    }
    fn expr(&self, e: &mut Expr) {
        let Expr { kind, span } = e;
        match kind {
            ExprKind::Number(_) | ExprKind::Bool(_) | ExprKind::Error => {}
            ExprKind::Name(i) => self.ident(i),
            ExprKind::Call { callee, args } => {
                self.ident(callee);
                args.iter_mut().for_each(|a| *a = self.id(*a));
            }
            ExprKind::Index { base, index } => (*base, *index) = (self.id(*base), self.id(*index)),
            ExprKind::Unary { op: _, operand } | ExprKind::Paren(operand) => *operand = self.id(*operand),
            ExprKind::Binary { op: _, lhs, rhs } => (*lhs, *rhs) = (self.id(*lhs), self.id(*rhs)),
            ExprKind::Brace { elems, rows: _ } => elems.iter_mut().for_each(|a| *a = self.id(*a)),
        }
        *span = self.span(*span);
    }
}

impl Ast {
    /// Appends `piece` (parsed on its own) with its positions shifted;
    /// returns the id its first function gets.
    pub(crate) fn append(&mut self, piece: Ast, shift: Shift) -> u32 {
        let m = Move { shift, exprs: self.exprs.len() as u32 };
        let first = self.functions.len() as u32;
        let Ast { functions, constants, exprs } = piece;
        self.functions.extend(functions.into_iter().map(|mut f| {
            m.function(&mut f);
            f
        }));
        self.constants.extend(constants.into_iter().map(|mut d| {
            m.decl(&mut d);
            d
        }));
        self.exprs.extend(exprs.into_iter().map(|mut e| {
            m.expr(&mut e);
            e
        }));
        first
    }

    /// Appends the statements of `group`'s one function (statements parsed
    /// in a function of their own) to the body of function `f`.
    pub(crate) fn splice_body(&mut self, f: usize, group: Ast, shift: Shift) {
        let m = Move { shift, exprs: self.exprs.len() as u32 };
        let Ast { functions, constants: _, exprs } = group;
        self.exprs.extend(exprs.into_iter().map(|mut e| {
            m.expr(&mut e);
            e
        }));
        let (Some(target), Some(from)) = (self.functions.get_mut(f), functions.into_iter().next()) else { return };
        let base = target.body.len();
        target.body.extend(from.body.into_iter().map(|mut s| {
            m.stmt(&mut s);
            s
        }));
        target.broken_decls.extend(from.broken_decls);
        target.broken_stmts.extend(from.broken_stmts.into_iter().map(|i| i + base));
        target.has_syntax_errors |= from.has_syntax_errors;
    }
}
