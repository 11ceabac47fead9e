//! Document symbols (functions and shaders with their parameters and
//! locals, file constants) and workspace symbols (by name, over the open
//! documents and the workspace's `.rtsl` files).

use lsp_types::{DocumentSymbol, SymbolKind};
use rtsl_compiler::syntax::ast::Ast;
use rtsl_compiler::{FileId, Span};

use super::Ctx;

#[allow(deprecated)] // `DocumentSymbol::deprecated` must be named to build one.
fn symbol(cx: &Ctx, name: &str, detail: String, kind: SymbolKind, span: Span, name_span: Span) -> DocumentSymbol {
    let conv = cx.conv();
    DocumentSymbol {
        name: name.to_string(),
        detail: Some(detail),
        kind,
        tags: None,
        deprecated: None,
        range: conv.range(span),
        selection_range: conv.range(name_span),
        children: None,
    }
}

pub fn document_symbols(cx: &Ctx) -> Vec<DocumentSymbol> {
    let a = cx.a;
    let mut out = Vec::new();
    for c in a.ast.constants.iter().filter(|c| c.span.file == a.root) {
        let ty = c.ty.map_or("?", |t| t.name());
        out.push(symbol(cx, &c.name.name, format!("constant {ty}"), SymbolKind::CONSTANT, c.span, c.name.span));
    }
    for (fi, f) in a.ast.functions.iter().enumerate().filter(|(_, f)| f.span.file == a.root) {
        let kind = if f.kind.is_shader() { SymbolKind::CLASS } else { SymbolKind::FUNCTION };
        let detail = format!("{} {}", f.kind.describe(), rtsl_compiler::check::sema::signature_text(f));
        let mut s = symbol(cx, &f.name.name, detail, kind, f.span, f.name.span);
        let mut children = Vec::new();
        for p in &f.params {
            let ty = p.ty.map_or("?", |t| t.name());
            children.push(symbol(cx, &p.name.name, ty.to_string(), SymbolKind::VARIABLE, p.span, p.name.span));
        }
        for l in &a.sema.fns[fi].locals {
            let ty = l.ty.map_or("?", |t| t.name());
            children.push(symbol(cx, &l.name.name, ty.to_string(), SymbolKind::VARIABLE, l.name.span, l.name.span));
        }
        s.children = Some(children);
        out.push(s);
    }
    out
}

/// Whether `name` matches `query`: a case-insensitive subsequence, as
/// editors filter.
pub fn matches(query: &str, name: &str) -> bool {
    let q: Vec<char> = query.to_lowercase().chars().collect();
    let mut it = q.iter().peekable();
    for c in name.to_lowercase().chars() {
        if it.peek() == Some(&&c) {
            it.next();
        }
    }
    it.peek().is_none()
}

/// Top-level names of `file` in `ast`: (name, kind, span).
pub fn top_level(ast: &Ast, file: FileId) -> Vec<(String, SymbolKind, Span)> {
    let mut out = Vec::new();
    for f in ast.functions.iter().filter(|f| f.span.file == file) {
        let kind = if f.kind.is_shader() { SymbolKind::CLASS } else { SymbolKind::FUNCTION };
        out.push((f.name.name.clone(), kind, f.name.span));
    }
    for c in ast.constants.iter().filter(|c| c.span.file == file) {
        out.push((c.name.name.clone(), SymbolKind::CONSTANT, c.name.span));
    }
    out
}
