//! Names: what the word at the cursor refers to, and every occurrence of it
//! (go to definition, references, document highlight, rename).

use std::path::PathBuf;

use rtsl_compiler::check::sema::{Callee, Res};
use rtsl_compiler::syntax::ast::{ExprKind, FnId, StmtKind};
use rtsl_compiler::{Analysis, Span};

use super::Ctx;

#[derive(Clone, Debug, PartialEq)]
pub enum Symbol {
    Local(FnId, u32),
    Param(FnId, u32),
    /// File-scope constant, by name and declaring file (stable across analyses).
    Constant(String, PathBuf),
    /// A user function and all its overloads, by name.
    Function(String),
    Builtin(&'static str),
    Predefined(String),
}

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Role {
    Declaration,
    Read,
    Write,
}

fn within(span: Span, offset: usize) -> bool {
    (span.start as usize) <= offset && offset <= span.end as usize
}

/// The symbol named at `offset` in the root file, and the name's span.
pub fn symbol_at(a: &Analysis, offset: usize) -> Option<(Symbol, Span)> {
    let root = a.root;
    for (fi, f) in a.ast.functions.iter().enumerate() {
        let id = FnId(fi as u32);
        if f.span.file != root || !within(f.span, offset) {
            continue;
        }
        if within(f.name.span, offset) {
            return Some((Symbol::Function(f.name.name.clone()), f.name.span));
        }
        for (pi, p) in f.params.iter().enumerate() {
            if within(p.name.span, offset) {
                return Some((Symbol::Param(id, pi as u32), p.name.span));
            }
        }
        let fs = &a.sema.fns[fi];
        for (li, l) in fs.locals.iter().enumerate() {
            if within(l.name.span, offset) {
                return Some((Symbol::Local(id, li as u32), l.name.span));
            }
        }
        for (si, s) in f.body.iter().enumerate() {
            if let StmtKind::Assign { target, .. } = &s.kind {
                if within(target.span, offset) {
                    let sym = match fs.assign_target.get(&si)? {
                        Res::Local(l) => Symbol::Local(id, *l),
                        Res::Param(p) => Symbol::Param(id, *p),
                        _ => return None,
                    };
                    return Some((sym, target.span));
                }
            }
        }
        for (i, e) in a.ast.exprs.iter().enumerate() {
            if e.span.file != root || !within(e.span, offset) {
                continue;
            }
            let eid = rtsl_compiler::syntax::ast::ExprId(i as u32);
            match &e.kind {
                ExprKind::Name(n) if within(n.span, offset) => {
                    let sym = match a.sema.res(eid)? {
                        Res::Local(l) => Symbol::Local(id, l),
                        Res::Param(p) => Symbol::Param(id, p),
                        Res::Constant(c) => constant(a, c as usize)?,
                        Res::Predefined(_) => Symbol::Predefined(n.name.clone()),
                        Res::Broken => return None,
                    };
                    return Some((sym, n.span));
                }
                ExprKind::Call { callee, .. } if within(callee.span, offset) => {
                    let sym = match a.sema.callee(eid)? {
                        Callee::User(g) => Symbol::Function(a.ast.function(g).name.name.clone()),
                        Callee::Builtin(b) => Symbol::Builtin(b.name()),
                    };
                    return Some((sym, callee.span));
                }
                _ => {}
            }
        }
        return None;
    }
    for (ci, c) in a.ast.constants.iter().enumerate() {
        if c.name.span.file == root && within(c.name.span, offset) {
            return Some((constant(a, ci)?, c.name.span));
        }
    }
    None
}

fn constant(a: &Analysis, c: usize) -> Option<Symbol> {
    let d = a.ast.constants.get(c)?;
    Some(Symbol::Constant(d.name.name.clone(), a.sources.get(d.name.span.file).path.clone()))
}

/// Every occurrence of `sym` in the analysis (all its files).
pub fn occurrences(a: &Analysis, sym: &Symbol) -> Vec<(Span, Role)> {
    let mut out = Vec::new();
    match sym {
        Symbol::Local(f, l) => {
            let fs = &a.sema.fns[f.0 as usize];
            if let Some(info) = fs.locals.get(*l as usize) {
                out.push((info.name.span, Role::Declaration));
            }
            scan_function(a, *f, &mut out, |r| r == Res::Local(*l));
        }
        Symbol::Param(f, p) => {
            if let Some(info) = a.ast.function(*f).params.get(*p as usize) {
                out.push((info.name.span, Role::Declaration));
            }
            scan_function(a, *f, &mut out, |r| r == Res::Param(*p));
        }
        Symbol::Constant(name, path) => {
            let Some(ci) = a
                .ast
                .constants
                .iter()
                .position(|c| c.name.name == *name && a.sources.get(c.name.span.file).path == *path)
            else {
                return out;
            };
            out.push((a.ast.constants[ci].name.span, Role::Declaration));
            for f in a.ast.fn_ids() {
                scan_function(a, f, &mut out, |r| r == Res::Constant(ci as u32));
            }
        }
        Symbol::Function(name) => {
            for f in a.ast.functions.iter().filter(|f| f.name.name == *name) {
                out.push((f.name.span, Role::Declaration));
            }
            for (i, e) in a.ast.exprs.iter().enumerate() {
                if let ExprKind::Call { callee, .. } = &e.kind {
                    let eid = rtsl_compiler::syntax::ast::ExprId(i as u32);
                    if matches!(a.sema.callee(eid), Some(Callee::User(g)) if a.ast.function(g).name.name == *name) {
                        out.push((callee.span, Role::Read));
                    }
                }
            }
        }
        Symbol::Builtin(name) => {
            for (i, e) in a.ast.exprs.iter().enumerate() {
                if let ExprKind::Call { callee, .. } = &e.kind {
                    let eid = rtsl_compiler::syntax::ast::ExprId(i as u32);
                    if matches!(a.sema.callee(eid), Some(Callee::Builtin(b)) if b.name() == *name) {
                        out.push((callee.span, Role::Read));
                    }
                }
            }
        }
        Symbol::Predefined(name) => {
            for (i, e) in a.ast.exprs.iter().enumerate() {
                let eid = rtsl_compiler::syntax::ast::ExprId(i as u32);
                if matches!(&e.kind, ExprKind::Name(n) if n.name == *name)
                    && matches!(a.sema.res(eid), Some(Res::Predefined(_)))
                {
                    out.push((e.span, Role::Read));
                }
            }
        }
    }
    out.sort_by_key(|(s, _)| (s.file.0, s.start));
    out.dedup_by_key(|(s, _)| (s.file.0, s.start));
    out
}

/// Reads and writes inside function `f` of names resolving as `pred` says.
fn scan_function(a: &Analysis, f: FnId, out: &mut Vec<(Span, Role)>, pred: impl Fn(Res) -> bool) {
    let func = a.ast.function(f);
    let fs = &a.sema.fns[f.0 as usize];
    for (si, s) in func.body.iter().enumerate() {
        if let StmtKind::Assign { target, .. } = &s.kind {
            if fs.assign_target.get(&si).is_some_and(|&r| pred(r)) {
                out.push((target.span, Role::Write));
            }
        }
    }
    let body = func.body_span;
    for (i, e) in a.ast.exprs.iter().enumerate() {
        if e.span.file != body.file || e.span.start < body.start || e.span.end > body.end {
            continue;
        }
        if let ExprKind::Name(n) = &e.kind {
            if a.sema.res(rtsl_compiler::syntax::ast::ExprId(i as u32)).is_some_and(&pred) {
                out.push((n.span, Role::Read));
            }
        }
    }
}

/// Where the name at `offset` is declared (this file or an include).
/// On the line at `offset`, an `#include "…"`: the span of its path
/// (between the quotes) and the start of the file it loaded.
fn include_on_line(cx: &Ctx, offset: usize) -> Option<(Span, Span)> {
    let a = cx.a;
    let file = a.sources.get(a.root);
    let range = file.line_range(file.line_index(offset as u32))?;
    let line = file.text.get(range.clone())?;
    let open = line.find('"')?;
    if !line[..open].trim().starts_with("#include") {
        return None;
    }
    let rel = line[open + 1..].split('"').next()?;
    let dir = file.path.parent().unwrap_or(std::path::Path::new(""));
    let candidates = std::iter::once(dir.to_path_buf()).chain(cx.s.config.options.include_dirs.iter().cloned());
    let wanted: Vec<std::path::PathBuf> = candidates.map(|d| rtsl_compiler::include::normalize(&d.join(rel))).collect();
    let (id, _) = a.sources.files().find(|(id, f)| *id != a.root && wanted.contains(&f.path))?;
    let start = range.start + open + 1;
    Some((Span::new(a.root, start, start + rel.len()), Span::new(id, 0, 0)))
}

fn included_file(cx: &Ctx, offset: usize) -> Option<Span> {
    include_on_line(cx, offset).map(|(_, target)| target)
}

/// Each `#include` path of the root file that resolved, and its file.
pub fn include_links(cx: &Ctx) -> Vec<(Span, Span)> {
    let file = cx.a.sources.get(cx.a.root);
    (0..file.line_count())
        .filter_map(|l| file.line_start(l))
        .filter(|&s| file.text[s..].trim_start().starts_with("#include"))
        .filter_map(|s| include_on_line(cx, s))
        .collect()
}

pub fn definition(cx: &Ctx, offset: usize) -> Vec<Span> {
    if let Some(s) = included_file(cx, offset) {
        return vec![s];
    }
    let Some((sym, _)) = symbol_at(cx.a, offset) else { return Vec::new() };
    occurrences(cx.a, &sym).into_iter().filter(|(_, r)| *r == Role::Declaration).map(|(s, _)| s).collect()
}

/// Why `sym` cannot be renamed, if it cannot.
pub fn rename_refusal(sym: &Symbol) -> Option<String> {
    match sym {
        Symbol::Builtin(n) => Some(format!("`{n}` is a built-in function and cannot be renamed")),
        Symbol::Predefined(n) => Some(format!("`{n}` is a predefined variable and cannot be renamed")),
        _ => None,
    }
}

/// Why `name` is not a valid new name, if it is not.
pub fn invalid_name(name: &str) -> Option<String> {
    let mut chars = name.chars();
    let ident = chars.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !ident {
        return Some(format!("`{name}` is not an identifier"));
    }
    if rtsl_compiler::syntax::KEYWORDS.contains(&name) {
        return Some(format!("`{name}` is a keyword"));
    }
    if rtsl_compiler::ir::builtin::BUILTINS.iter().any(|b| b.name == name)
        || rtsl_compiler::ir::predefined::PREDEFINED.iter().any(|p| p.name == name)
    {
        return Some(format!("`{name}` is the name of a built-in"));
    }
    None
}

/// Why renaming `sym` to `name` would change what the program means.
pub fn conflict(a: &Analysis, sym: &Symbol, name: &str) -> Option<String> {
    let clash = match sym {
        Symbol::Local(f, _) | Symbol::Param(f, _) => {
            a.ast.function(*f).params.iter().any(|p| p.name.name == name)
                || a.sema.fns[f.0 as usize].locals.iter().any(|l| l.name.name == name)
                || a.ast.constants.iter().any(|c| c.name.name == name)
        }
        // A local or parameter of that name would hide the constant where it is read.
        Symbol::Constant(..) => {
            a.ast.constants.iter().any(|c| c.name.name == name)
                || a.ast.functions.iter().any(|f| f.params.iter().any(|p| p.name.name == name))
                || a.sema.fns.iter().any(|f| f.locals.iter().any(|l| l.name.name == name))
        }
        Symbol::Function(_) => a.ast.functions.iter().any(|f| f.name.name == name),
        Symbol::Builtin(_) | Symbol::Predefined(_) => false,
    };
    clash.then(|| format!("`{name}` is already declared in this scope"))
}
