//! Inlay hints: each unqualified declaration's inferred frequency, and a
//! marker where a value crosses stages: interpolated (vertex → fragment) or
//! uploaded (computed on the host, read by a GPU stage).

use std::collections::BTreeMap;

use lsp_types::{InlayHint, InlayHintKind, InlayHintLabel, InlayHintTooltip};
use rtsl_compiler::check::sema::Callee;
use rtsl_compiler::ir::Type;
use rtsl_compiler::syntax::ast::{ExprId, ExprKind, Level};
use rtsl_compiler::Freq;

use super::{freq_text, Ctx};

fn hint(cx: &Ctx, at: u32, label: String, tooltip: Option<String>, kind: InlayHintKind) -> InlayHint {
    InlayHint {
        position: cx.conv().position(at),
        label: InlayHintLabel::String(label),
        kind: Some(kind),
        text_edits: None,
        tooltip: tooltip.map(InlayHintTooltip::String),
        padding_left: Some(kind == InlayHintKind::PARAMETER),
        padding_right: Some(kind == InlayHintKind::TYPE),
        data: None,
    }
}

/// What crossing from `from` to `to` is called, if it is a crossing.
fn crossing(from: Freq, to: Freq) -> Option<(&'static str, &'static str)> {
    match (from.level, to.level) {
        (Level::Vertex, Level::Fragment) => {
            Some(("⇢ interpolated", "computed per vertex, interpolated across the triangle for the fragment program"))
        }
        (Level::PrimitiveGroup, Level::Vertex | Level::Fragment) => {
            Some(("⇡ uploaded", "computed once per draw on the host, uploaded to the GPU as a parameter"))
        }
        _ => None,
    }
}

pub fn inlay_hints(cx: &Ctx, start: usize, end: usize) -> Vec<InlayHint> {
    let a = cx.a;
    let inside = |at: u32| (start..=end).contains(&(at as usize));
    let mut out = Vec::new();
    // Unqualified declarations: the frequency of every instantiation, joined
    // (a written `vertex` or `fragment` says it already).
    // Texrefs are always per primitive group: a label would say nothing.
    let texref = |t: Option<Type>| t == Some(Type::Texref);
    let qualified: std::collections::HashSet<(u32, u32)> =
        a.ast
            .functions
            .iter()
            .flat_map(|f| f.params.iter().filter(|p| p.mods.freq.is_some() || texref(p.ty)).map(|p| p.name.span))
            .chain(
                a.sema.fns.iter().flat_map(|f| {
                    f.locals.iter().filter(|l| l.mods.freq.is_some() || texref(l.ty)).map(|l| l.name.span)
                }),
            )
            .map(|s| (s.start, s.end))
            .collect();
    let mut by_decl: BTreeMap<(u32, u32), Vec<String>> = BTreeMap::new();
    for en in
        a.freq.entries.iter().filter(|e| e.span.file == a.root && !qualified.contains(&(e.span.start, e.span.end)))
    {
        let text = en.freq.map_or("not called".to_string(), freq_text);
        let v = by_decl.entry((en.span.start, en.span.end)).or_default();
        if !v.contains(&text) {
            v.push(text);
        }
    }
    for ((_, end_at), freqs) in by_decl {
        if inside(end_at) {
            out.push(hint(cx, end_at, format!(": {}", freqs.join(" | ")), None, InlayHintKind::TYPE));
        }
    }
    // Operands computed at a lower frequency than what uses them (not
    // texrefs, which are handles; an argument uploaded to a function is
    // marked at its first call with that same argument text only).
    let mut marks: BTreeMap<u32, (&str, &str)> = BTreeMap::new();
    let mut uploaded_args: std::collections::HashSet<(rtsl_compiler::syntax::ast::FnId, usize, &str)> =
        std::collections::HashSet::new();
    let freq = |e: ExprId| cx.expr_freq(e);
    for (i, e) in a.ast.exprs.iter().enumerate() {
        if e.span.file != a.root {
            continue;
        }
        let parent = ExprId(i as u32);
        let Some(outer) = freq(parent) else { continue };
        let callee = match a.sema.callee(parent) {
            Some(Callee::User(f)) => Some(f),
            _ => None,
        };
        for (k, c) in a.ast.children(parent).into_iter().enumerate() {
            let node = a.ast.expr(c);
            if matches!(node.kind, ExprKind::Number(_) | ExprKind::Bool(_) | ExprKind::Paren(_))
                || a.sema.ty(c) == Type::Texref
            {
                continue;
            }
            if let Some(x) = freq(c).and_then(|inner| crossing(inner, outer)) {
                if let (Some(f), ("⇡ uploaded", _)) = (callee, x) {
                    if !uploaded_args.insert((f, k, a.sources.slice(node.span))) {
                        continue;
                    }
                }
                marks.insert(node.span.end, x);
            }
        }
    }
    // Initialisers stored in a higher-frequency variable.
    let decl_freq: BTreeMap<(u32, u32), Freq> =
        a.freq.entries.iter().filter_map(|en| Some(((en.span.start, en.span.end), en.freq?))).fold(
            BTreeMap::new(),
            |mut m, (k, f)| {
                let slot = m.entry(k).or_insert(f);
                *slot = slot.join(f);
                m
            },
        );
    for fs in &a.sema.fns {
        for l in fs.locals.iter().filter(|l| l.name.span.file == a.root) {
            let (Some(init), Some(&var)) = (l.init, decl_freq.get(&(l.name.span.start, l.name.span.end))) else {
                continue;
            };
            if let Some(x) = freq(init).and_then(|inner| crossing(inner, var)) {
                marks.insert(a.ast.expr(init).span.end, x);
            }
        }
    }
    for (at, (label, tip)) in marks {
        if inside(at) {
            out.push(hint(cx, at, label.to_string(), Some(tip.to_string()), InlayHintKind::PARAMETER));
        }
    }
    out.sort_by_key(|h| (h.position.line, h.position.character));
    out
}
