//! Fingerprints of functions, with positions relative to the function's
//! start and expression ids relative to its lowest one: its syntax
//! ([`Shape`], what checking reads), and that with what its names resolved
//! to ([`Print`], what frequency inference reads). A function that did not
//! change hashes the same wherever an edit elsewhere moved it, so what was
//! found in it can be moved along instead of found again
//! ([`super::sema::Memo`], [`super::freq::Memo`]).

use std::collections::HashMap;
use std::hash::{Hash, Hasher};

use super::sema::{Callee, Res, Sema};
use crate::diagnostic::Diagnostic;
use crate::syntax::ast::*;
use rtsl_ir::{FileId, Span};

/// One function's fingerprint for frequency inference.
pub(crate) struct Print {
    hash: [u64; 2],
    /// The user functions it calls: (call expression − the shape's base,
    /// callee).
    calls: Vec<(u32, FnId)>,
}

/// What a fingerprint covers, as words: small writes are collected and
/// mixed at the end in one pass. 128 bits (two lanes of multiply-fold
/// mixing, as in wyhash, with different constants) make a collision
/// between two different functions negligible.
#[derive(Default)]
struct Both(Vec<u64>);

impl Hasher for Both {
    fn write(&mut self, bytes: &[u8]) {
        self.0.push(bytes.len() as u64);
        self.0.extend(bytes.chunks(8).map(|c| c.iter().fold(0u64, |w, &b| w << 8 | u64::from(b))));
    }
    fn write_u8(&mut self, n: u8) {
        self.0.push(n.into());
    }
    fn write_u32(&mut self, n: u32) {
        self.0.push(n.into());
    }
    fn write_u64(&mut self, n: u64) {
        self.0.push(n);
    }
    fn write_usize(&mut self, n: usize) {
        self.0.push(n as u64);
    }
    fn finish(&self) -> u64 {
        self.finish128()[0]
    }
}

/// The 128-bit product of `a` and `b`, its halves folded together.
fn fold(a: u64, b: u64) -> u64 {
    let r = u128::from(a) * u128::from(b);
    (r as u64) ^ ((r >> 64) as u64)
}

impl Both {
    fn new() -> Both {
        Both(Vec::with_capacity(256))
    }
    fn put(&mut self, v: impl Hash) {
        v.hash(self);
    }
    fn finish128(&self) -> [u64; 2] {
        const K: [u64; 4] =
            [0x2d35_8dcc_aa6c_78a5, 0x8bb8_4b93_962e_acc9, 0x4b33_a62e_d433_d4a3, 0x4d5a_2da5_1de1_aa47];
        let n = self.0.len() as u64;
        let (mut a, mut b) = (K[0] ^ n, K[1] ^ n);
        for &w in &self.0 {
            a = fold(a ^ w, K[2]);
            b = fold(b ^ w.rotate_left(29), K[3]);
        }
        [fold(a ^ K[1], K[2] ^ n), fold(b ^ K[0], K[3] ^ n)]
    }
}

struct Walk<'a> {
    h: Both,
    origin: Span,
    base: u32,
    ast: &'a Ast,
}

impl Walk<'_> {
    fn span(&mut self, s: Span) {
        let o = self.origin;
        if s.file != o.file {
            self.h.put(u64::MAX);
        }
        let (start, end) = (s.start.wrapping_sub(o.start), s.end.wrapping_sub(o.start));
        self.h.put(u64::from(start) << 32 | u64::from(end));
    }
    fn id(&mut self, e: ExprId) {
        self.h.put(e.0.wrapping_sub(self.base));
    }
    fn opt_id(&mut self, e: Option<ExprId>) {
        self.h.put(e.is_some());
        if let Some(e) = e {
            self.id(e);
        }
    }
    fn ident(&mut self, i: &Ident) {
        self.h.put(&i.name);
        self.span(i.span);
    }
    fn mods(&mut self, m: &Modifiers) {
        let Modifiers { freq, perlight } = m;
        self.h.put(freq.map(|(l, _)| l));
        if let Some((_, s)) = freq {
            self.span(*s);
        }
        self.h.put(perlight.is_some());
        if let Some(s) = perlight {
            self.span(*s);
        }
    }
    fn res(&mut self, r: Option<Res>) {
        let (tag, n) = match r {
            None => (0u8, 0),
            Some(Res::Local(n)) => (1, n),
            Some(Res::Param(n)) => (2, n),
            Some(Res::Constant(n)) => (3, n),
            Some(Res::Predefined(n)) => (4, n),
            Some(Res::Broken) => (5, 0),
        };
        self.h.put((tag, n));
    }
}

/// The expressions of `f`'s body, each once, in a fixed order.
fn exprs_of(ast: &Ast, f: &Function) -> Vec<ExprId> {
    let mut out = Vec::new();
    let mut stack: Vec<ExprId> = Vec::new();
    for s in &f.body {
        match &s.kind {
            StmtKind::Decl(d) => stack.extend(d.init),
            StmtKind::Assign { value, .. } => stack.extend(*value),
            StmtKind::Expr(e) => stack.push(*e),
            StmtKind::Return(e) => stack.extend(*e),
        }
        while let Some(e) = stack.pop() {
            out.push(e);
            ast.each_child(e, |c| stack.push(c));
        }
    }
    out
}

/// What the last analysis of a file kept, by key, for the next one.
pub(crate) struct Memo<T> {
    held: HashMap<[u64; 2], T>,
    /// Entries the last analysis took from the one before.
    replayed: usize,
}

impl<T> Default for Memo<T> {
    fn default() -> Self {
        Memo { held: HashMap::new(), replayed: 0 }
    }
}

impl<T> std::fmt::Debug for Memo<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Memo({} held, {} replayed)", self.held.len(), self.replayed)
    }
}

impl<T> Memo<T> {
    pub fn len(&self) -> usize {
        self.held.len()
    }
    pub fn replayed(&self) -> usize {
        self.replayed
    }
    /// Starts an analysis: what the last one kept, taken out.
    pub fn start(&mut self) -> HashMap<[u64; 2], T> {
        self.replayed = 0;
        std::mem::take(&mut self.held)
    }
    /// Keeps `out` for the next analysis; `replayed`: taken from the last.
    pub fn keep(&mut self, key: [u64; 2], out: T, replayed: bool) {
        self.held.insert(key, out);
        self.replayed += usize::from(replayed);
    }
}

/// Two keys as one.
pub(crate) fn combine(a: [u64; 2], b: [u64; 2]) -> [u64; 2] {
    let mut h = Both::new();
    h.put((a, b));
    h.finish128()
}

/// `d` with every span moved by `to`, unless `to` cannot move one.
pub(crate) fn try_move(d: &Diagnostic, to: impl Fn(Span) -> Option<Span>) -> Option<Diagnostic> {
    let ok = std::cell::Cell::new(true);
    let moved = d.clone().moved(|s| {
        to(s).unwrap_or_else(|| {
            ok.set(false);
            s
        })
    });
    ok.get().then_some(moved)
}

impl Shape {
    /// `s` relative to the function, if inside it.
    pub fn relative(&self, s: Span) -> Option<Span> {
        let o = self.span;
        o.contains(s).then(|| Span { file: FileId(0), start: s.start - o.start, end: s.end - o.start })
    }
    pub fn absolute(&self, s: Span) -> Span {
        let o = self.span;
        Span { file: o.file, start: o.start + s.start, end: o.start + s.end }
    }
}

/// The syntax of one function as a fingerprint: what name resolution and
/// type checking read of it (given the same file-level names).
#[derive(Debug)]
pub(crate) struct Shape {
    pub hash: [u64; 2],
    pub span: Span,
    /// The lowest expression id of the body.
    pub base: u32,
    /// The body's expressions, each once, in a fixed order.
    pub exprs: Vec<ExprId>,
}

/// The shapes of every function of `ast`, by function id.
pub(crate) fn shapes(ast: &Ast) -> Vec<Shape> {
    ast.fn_ids().map(|f| shape(ast, f)).collect()
}

fn shape(ast: &Ast, id: FnId) -> Shape {
    let f = ast.function(id);
    let exprs = exprs_of(ast, f);
    let base = exprs.iter().map(|e| e.0).min().unwrap_or(0);
    let mut w = Walk { h: Both::new(), origin: f.span, base, ast };
    w.h.put((f.kind, f.ret, f.span.end.wrapping_sub(f.span.start), f.has_syntax_errors));
    w.span(f.ret_span);
    w.span(f.body_span);
    w.ident(&f.name);
    w.h.put(f.params.len());
    for p in &f.params {
        w.mods(&p.mods);
        w.h.put(p.ty);
        w.ident(&p.name);
        w.span(p.span);
    }
    w.h.put((&f.broken_decls, &f.broken_stmts));
    w.h.put(f.body.len());
    for s in &f.body {
        w.span(s.span);
        match &s.kind {
            StmtKind::Decl(d) => {
                w.h.put(0u8);
                w.mods(&d.mods);
                w.h.put(d.ty);
                w.ident(&d.name);
                w.opt_id(d.init);
                w.span(d.span);
            }
            StmtKind::Assign { target, value } => {
                w.h.put(1u8);
                w.ident(target);
                w.opt_id(*value);
            }
            StmtKind::Expr(e) => {
                w.h.put(2u8);
                w.id(*e);
            }
            StmtKind::Return(e) => {
                w.h.put(3u8);
                w.opt_id(*e);
            }
        }
    }
    w.h.put(exprs.len());
    for &e in &exprs {
        w.id(e);
        w.expr(e);
    }
    Shape { hash: w.h.finish128(), span: f.span, base, exprs }
}

impl Walk<'_> {
    /// One expression node: its kind, payload, operands and span.
    fn expr(&mut self, e: ExprId) {
        let node = self.ast.expr(e);
        self.span(node.span);
        match &node.kind {
            ExprKind::Number(v) => self.h.put((0u8, v.to_bits())),
            ExprKind::Bool(b) => self.h.put((1u8, *b)),
            ExprKind::Name(i) => {
                self.h.put(2u8);
                self.ident(i);
            }
            ExprKind::Call { callee, args } => {
                self.h.put((3u8, args.len()));
                self.ident(callee);
                args.iter().for_each(|&a| self.id(a));
            }
            ExprKind::Index { base, index } => {
                self.h.put(4u8);
                self.id(*base);
                self.id(*index);
            }
            ExprKind::Unary { op, operand } => {
                self.h.put((5u8, op));
                self.id(*operand);
            }
            ExprKind::Binary { op, lhs, rhs } => {
                self.h.put((6u8, op));
                self.id(*lhs);
                self.id(*rhs);
            }
            ExprKind::Brace { elems, rows } => {
                self.h.put((7u8, elems.len(), rows));
                elems.iter().for_each(|&a| self.id(a));
            }
            ExprKind::Paren(x) => {
                self.h.put(8u8);
                self.id(*x);
            }
            ExprKind::Error => self.h.put(9u8),
        }
    }
}

/// What every function checks against: the file's functions' and
/// constants' declarations (constants with their initialisers, which
/// indices fold through), positions left out. Two analyses with the same
/// file-level key check an unchanged function the same way.
pub(crate) fn file_key(ast: &Ast, sema: &Sema) -> [u64; 2] {
    let mut w = Walk { h: Both::new(), origin: Span::default(), base: 0, ast };
    w.h.put(ast.functions.len());
    for f in &ast.functions {
        w.h.put((f.kind, f.ret, &f.name.name, f.params.len()));
        for p in &f.params {
            w.h.put((p.ty, &p.name.name, p.mods.freq.map(|(l, _)| l), p.mods.perlight.is_some()));
        }
    }
    w.h.put(ast.constants.len());
    for c in &ast.constants {
        w.h.put((&c.name.name, c.ty, c.mods.freq.map(|(l, _)| l), c.mods.perlight.is_some(), c.init.is_some()));
        let mut stack: Vec<ExprId> = c.init.into_iter().collect();
        while let Some(e) = stack.pop() {
            // Ids relative to the constant's own expression, positions to
            // nothing: only the tree and what its names resolve to count.
            w.base = c.init.map_or(0, |i| i.0);
            w.origin = ast.expr(e).span;
            w.id(e);
            w.expr(e);
            w.res(sema.res(e));
            ast.each_child(e, |c| stack.push(c));
        }
    }
    w.h.finish128()
}

/// The fingerprint of function `id` for frequency inference: its shape,
/// and what names resolved to in it.
fn print(ast: &Ast, sema: &Sema, id: FnId, shape: &Shape) -> Print {
    let f = ast.function(id);
    let base = shape.base;
    let mut w = Walk { h: Both::new(), origin: f.span, base, ast };
    w.h.put(shape.hash);
    let sf = &sema.fns[id.0 as usize];
    for si in 0..f.body.len() {
        w.h.put(sf.decl_local.get(&si));
        w.res(sf.assign_target.get(&si).copied());
    }
    w.h.put(sf.locals.len());
    for l in &sf.locals {
        w.ident(&l.name);
        w.h.put((l.ty, l.has_init, l.read));
        w.mods(&l.mods);
        w.opt_id(l.init);
    }
    let mut calls = Vec::new();
    for &e in &shape.exprs {
        w.res(sema.res(e));
        match sema.callee(e) {
            None => w.h.put(0u8),
            Some(Callee::Builtin(b)) => w.h.put((1u8, b)),
            Some(Callee::User(g)) => {
                // Which function is called is part of the caller's key
                // (`Frame`): the callee's own print covers its content.
                w.h.put(2u8);
                calls.push((e.0 - base, g));
            }
        }
    }
    Print { hash: w.h.finish128(), calls }
}

/// The functions one analysis root reaches, numbered in a fixed order from
/// the root (0), with a key covering all of them and the calls between
/// them: equal keys, equal inference.
pub(crate) struct Frame {
    pub key: [u64; 2],
    pub reached: Vec<FnId>,
    index: HashMap<FnId, u32>,
    /// Each reached function's span and lowest expression id.
    at: Vec<(Span, u32)>,
    /// (file, start, end, number) of each reached function, sorted.
    by_place: Vec<(FileId, u32, u32, u32)>,
}

/// Fingerprints of one analysis, made on first use from the functions'
/// shapes.
pub(crate) struct Prints<'a> {
    ast: &'a Ast,
    sema: &'a Sema,
    shapes: &'a [Shape],
    made: Vec<Option<Print>>,
}

impl<'a> Prints<'a> {
    pub fn new(ast: &'a Ast, sema: &'a Sema, shapes: &'a [Shape]) -> Self {
        Prints { ast, sema, shapes, made: (0..ast.functions.len()).map(|_| None).collect() }
    }

    fn get(&mut self, f: FnId) -> &Print {
        let (ast, sema, shape) = (self.ast, self.sema, &self.shapes[f.0 as usize]);
        self.made[f.0 as usize].get_or_insert_with(|| print(ast, sema, f, shape))
    }

    /// The frame of a root analysis of `root` (`tag` tells kinds of root
    /// apart).
    pub fn frame(&mut self, tag: u8, root: FnId) -> Frame {
        let mut h = Both::new();
        h.put(tag);
        let mut reached = vec![root];
        let mut index = HashMap::from([(root, 0u32)]);
        let mut i = 0;
        while let Some(&f) = reached.get(i) {
            let p = self.get(f);
            h.put(p.hash);
            for &(at, g) in &p.calls {
                let n = *index.entry(g).or_insert_with(|| {
                    reached.push(g);
                    reached.len() as u32 - 1
                });
                h.put((at, n));
            }
            i += 1;
        }
        let at: Vec<(Span, u32)> =
            reached.iter().map(|&f| (self.shapes[f.0 as usize].span, self.shapes[f.0 as usize].base)).collect();
        let mut by_place: Vec<(FileId, u32, u32, u32)> =
            at.iter().enumerate().map(|(n, (s, _))| (s.file, s.start, s.end, n as u32)).collect();
        by_place.sort_unstable();
        Frame { key: h.finish128(), reached, index, at, by_place }
    }
}

impl Frame {
    /// The number of reached function `f`.
    pub fn number(&self, f: FnId) -> Option<u32> {
        self.index.get(&f).copied()
    }

    /// `s` relative to the reached function holding it: `file` is the
    /// function's number, positions count from its start.
    pub fn relative(&self, s: Span) -> Option<Span> {
        let i = self.by_place.partition_point(|&(file, start, _, _)| (file, start) <= (s.file, s.start));
        let &(file, start, end, n) = self.by_place.get(i.checked_sub(1)?)?;
        (file == s.file && s.end <= end).then(|| Span { file: FileId(n), start: s.start - start, end: s.end - start })
    }

    /// A relative span back in this analysis.
    pub fn absolute(&self, s: Span) -> Span {
        let p = self.at[s.file.0 as usize].0;
        Span { file: p.file, start: p.start + s.start, end: p.start + s.end }
    }

    /// Expression `off` of reached function `n`, relative to its base.
    pub fn expr(&self, n: u32, off: u32) -> ExprId {
        ExprId(self.at[n as usize].1 + off)
    }

    /// `e` of reached function `n`, relative to its base.
    pub fn offset(&self, n: u32, e: ExprId) -> Option<u32> {
        e.0.checked_sub(self.at[n as usize].1)
    }
}
