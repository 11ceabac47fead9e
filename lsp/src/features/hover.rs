//! Hover: type, frequency and why (the provenance chain), the stage the
//! value is computed in, the line's cost on the configured profile, and
//! documentation for names and calls.

use lsp_types::{Hover, HoverContents, MarkupContent, MarkupKind};
use rtsl_compiler::check::sema::{signature_text, Callee, Res};
use rtsl_compiler::ir::predefined::PREDEFINED;
use rtsl_compiler::syntax::ast::{ExprId, ExprKind, FnId, Level};
use rtsl_compiler::{Freq, Span};

use super::{freq_text, Ctx};

fn stage(f: Freq) -> String {
    let s = match f.level {
        Level::Constant => "a constant: folded, or computed once on the host",
        Level::PrimitiveGroup => "the host program, once per draw",
        Level::Vertex => "the vertex program",
        Level::Fragment => "the fragment program",
    };
    if f.perlight {
        format!("{s}, once for each bound light")
    } else {
        s.to_string()
    }
}

fn place(cx: &Ctx, span: Span) -> String {
    let (line, _) = cx.a.sources.line_col(span);
    if span.file == cx.a.root {
        format!("line {line}")
    } else {
        let p = &cx.a.sources.get(span.file).path;
        format!("{}:{line}", p.file_name().map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into()))
    }
}

/// What the hovered expression and its line cost in each shader's programs
/// on the configured profile: the expression's share of the estimate, the
/// line's instructions out of the program's.
fn cost_text(cx: &Ctx, offset: usize, expr: Option<Span>, callee: Option<FnId>) -> Option<String> {
    let file = cx.a.sources.get(cx.a.root);
    let line = file.line_index(offset as u32) + 1;
    let path = file.path.display().to_string();
    let prof = cx.s.profile.as_ref()?;
    // Only the shaders whose programs can hold this line are lowered.
    let f = cx.function_at(offset)?;
    let shaders = cx.s.surfaces().into_iter().filter(|&s| cx.a.sema.reaches(s, f));
    let mut parts = Vec::new();
    let approx = if prof.has_back_end() { "" } else { "≈ " };
    for c in shaders.filter_map(|s| cx.s.cost(s)) {
        let mut bits = Vec::new();
        if let Some(span) = expr {
            let (v, fr) = c.cost.within(span);
            bits.push(format!("this expression {approx}vertex {v}, fragment {fr}"));
        }
        // A call's instructions are its inlined body's, written elsewhere:
        // shown for the body, over every call of it in this shader.
        if let Some(f) = callee {
            let (v, fr) = c.cost.within(cx.a.ast.function(f).span);
            let calls = cx.a.sema.fns.iter().flat_map(|fs| &fs.calls).filter(|(g, _)| *g == f).count();
            let name = &cx.a.ast.function(f).name.name;
            bits.push(format!(
                "`{name}`'s inlined body {approx}vertex {v}, fragment {fr} ({calls} call{} in the file)",
                if calls == 1 { "" } else { "s" }
            ));
        }
        if let Some(l) = c.cost.lines.iter().find(|l| l.line == line && l.file == path) {
            bits.push(format!(
                "line {line}: vertex {} of {}, fragment {} of {} instructions",
                l.vertex, c.cost.vertex.instructions, l.fragment, c.cost.fragment.instructions
            ));
        }
        if !bits.is_empty() {
            parts.push(format!("`{}`: {}", c.program.shader, bits.join("; ")));
        }
    }
    (!parts.is_empty()).then(|| format!("**Cost** ({}): {}", prof.name, parts.join("; ")))
}

/// The "why" lines of an expression's frequency.
fn why(cx: &Ctx, e: ExprId) -> Option<String> {
    let chain = rtsl_compiler::check::freq::provenance(&cx.a.ast, &cx.a.sema, e);
    let lines: Vec<String> =
        chain.iter().take(6).map(|(span, text)| format!("- {}: {text}", place(cx, *span))).collect();
    (!lines.is_empty()).then(|| format!("**Why:**\n{}", lines.join("\n")))
}

fn markdown(cx: &Ctx, lines: Vec<String>, span: Span) -> Hover {
    Hover {
        contents: HoverContents::Markup(MarkupContent { kind: MarkupKind::Markdown, value: lines.join("\n\n") }),
        range: Some(cx.conv().range(span)),
    }
}

/// A signature or declaration as the hover's first block.
fn code(text: &str) -> String {
    format!("```rtsl\n{text}\n```")
}

/// The frequency recorded for a declaration (all instantiations joined).
fn decl_freq(cx: &Ctx, decl: Span) -> Option<Freq> {
    cx.a.freq.entries.iter().filter(|en| en.span == decl).filter_map(|en| en.freq).reduce(|x, y| x.join(y))
}

/// "variable `x`: `float` · computed per …" for a value assigned (`stored`) or declared.
fn per_freq(what: String, freq: Option<Freq>, stored: bool) -> String {
    let verb = if stored { "stored" } else { "computed" };
    match freq {
        Some(f) => format!("{what} · {verb} per **{}**, in {}", freq_text(f), stage(f)),
        None => what,
    }
}

/// Hover on a declared name: its type, the frequency of each instantiation
/// (joined) and, for a variable, why (its initialiser's reasons).
fn declaration(cx: &Ctx, offset: usize) -> Option<Hover> {
    use crate::features::navigation::{symbol_at, Symbol};
    let a = cx.a;
    let (sym, span) = symbol_at(a, offset)?;
    let freq = decl_freq(cx, span);
    let mut lines = Vec::new();
    match sym {
        // At the declaration or an assignment target (not an expression).
        Symbol::Local(f, l) => {
            let info = a.sema.fns.get(f.0 as usize)?.locals.get(l as usize)?;
            let at_decl = info.name.span == span;
            let freq = if at_decl { freq } else { decl_freq(cx, info.name.span) };
            lines.push(code(&format!("{} {}", info.ty.map_or("?", |t| t.name()), info.name.name)));
            lines.push(per_freq(format!("variable `{}`", info.name.name), freq, !at_decl));
            if let Some(init) =
                info.init.filter(|_| at_decl && freq.is_some_and(|f| f.level > Level::Constant || f.perlight))
            {
                lines.extend(why(cx, init));
            }
        }
        Symbol::Param(f, p) => {
            let func = a.ast.function(f);
            let param = func.params.get(p as usize)?;
            if param.name.span != span {
                return None;
            }
            lines.push(code(&format!("{} {}", param.ty.map_or("?", |t| t.name()), param.name.name)));
            lines.push(per_freq(format!("parameter `{}` of `{}`", param.name.name, func.name.name), freq, false));
            if param.mods.freq.is_none() && func.kind.is_shader() {
                let ty = param.ty.map_or("?", |t| t.name());
                lines.push(format!("unqualified: the default for a `{ty}` parameter of a {}", func.kind.describe()));
            }
        }
        Symbol::Constant(name, _) => {
            let c = a.ast.constants.iter().find(|c| c.name.span == span)?;
            lines.push(code(&format!("constant {} {name}", c.ty.map_or("?", |t| t.name()))));
            lines.push(format!("file-scope constant `{name}`"));
        }
        Symbol::Function(_) => {
            let f = a.ast.functions.iter().find(|f| f.name.span == span)?;
            let calls = a
                .sema
                .fns
                .iter()
                .flat_map(|fs| &fs.calls)
                .filter(|(g, _)| a.ast.function(*g).name.span == span)
                .count();
            lines.push(code(&rtsl_compiler::check::sema::signature_text(f)));
            lines.push(f.kind.describe().to_string());
            if !f.kind.is_shader() {
                lines.push(format!("called at {calls} site(s); inlined, its frequencies follow each call's arguments"));
            }
        }
        Symbol::Builtin(_) | Symbol::Predefined(_) => return None,
    }
    Some(markdown(cx, lines, span))
}

pub fn hover(cx: &Ctx, offset: usize) -> Option<Hover> {
    let a = cx.a;
    let Some(e) = cx.expr_at(offset) else { return declaration(cx, offset) };
    let node = a.ast.expr(e);
    let ty = a.sema.ty(e);
    let freq = cx.expr_freq(e);
    // The declaration or signature first, as for a declaration's hover.
    let mut lines: Vec<String> = match (&node.kind, a.sema.callee(e)) {
        (ExprKind::Name(id), _) => vec![code(&format!("{} {}", ty.name(), id.name))],
        (ExprKind::Call { .. }, Some(Callee::User(f))) => vec![code(&signature_text(a.ast.function(f)))],
        (ExprKind::Call { .. }, Some(Callee::Builtin(b))) => {
            vec![code(&b.def().sigs.iter().map(|s| format!("{} {s}", b.name())).collect::<Vec<_>>().join("\n"))]
        }
        _ => Vec::new(),
    };
    lines.push(match freq {
        Some(f) => format!("`{}` · computed per **{}**, in {}", ty.name(), freq_text(f), stage(f)),
        None => format!("`{}` · not computed by any shader", ty.name()),
    });
    if freq.is_some_and(|f| f.level > Level::Constant || f.perlight) {
        lines.extend(why(cx, e));
    }
    match &node.kind {
        ExprKind::Name(id) => match a.sema.res(e) {
            Some(Res::Predefined(p)) => lines.push(format!("predefined `{}`: {}", id.name, PREDEFINED[p as usize].doc)),
            Some(Res::Param(_)) => lines.push(format!("parameter `{}`", id.name)),
            Some(Res::Local(_)) => lines.push(format!("variable `{}`", id.name)),
            Some(Res::Constant(_)) => lines.push(format!("file-scope constant `{}`", id.name)),
            _ => {}
        },
        ExprKind::Call { .. } => match a.sema.callee(e) {
            Some(Callee::Builtin(b)) => lines.push(format!("built-in `{}`: {}", b.name(), b.doc())),
            Some(Callee::User(f)) => {
                lines.push(format!("{} `{}`", a.ast.function(f).kind.describe(), a.ast.function(f).name.name))
            }
            None => {}
        },
        _ => {}
    }
    // A name or literal computes nothing itself: its line is what costs.
    let computes = !matches!(node.kind, ExprKind::Name(_) | ExprKind::Number(_) | ExprKind::Bool(_));
    let callee = match a.sema.callee(e) {
        Some(Callee::User(f)) if matches!(node.kind, ExprKind::Call { .. }) => Some(f),
        _ => None,
    };
    lines.extend(cost_text(cx, offset, computes.then_some(node.span), callee));
    Some(markdown(cx, lines, node.span))
}
