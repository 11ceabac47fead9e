//! Hover and inlay hints from one [`Analysis`].

use lsp_types::{Hover, HoverContents, InlayHint, InlayHintKind, InlayHintLabel, MarkupContent, MarkupKind};
use rtsl_compiler::check::sema::{Callee, Res};
use rtsl_compiler::predefined::PREDEFINED;
use rtsl_compiler::syntax::ast::{ExprId, ExprKind};
use rtsl_compiler::{Analysis, Freq};

use crate::convert;

fn freq_text(f: Freq) -> String {
    if f.perlight {
        format!("perlight {}", f.level.as_str())
    } else {
        f.level.as_str().to_string()
    }
}

/// The innermost expression of the root file containing `offset`.
fn expr_at(a: &Analysis, offset: usize) -> Option<ExprId> {
    let mut best: Option<(u32, ExprId)> = None;
    for (i, e) in a.ast.exprs.iter().enumerate() {
        let s = e.span;
        if s.file == a.root && (s.start as usize) <= offset && offset < s.end as usize {
            let len = s.end - s.start;
            if best.is_none_or(|(l, _)| len < l) {
                best = Some((len, ExprId(i as u32)));
            }
        }
    }
    best.map(|(_, e)| e)
}

/// Type, frequency (joined over every instantiation) and, for names and
/// calls, what they refer to.
pub fn hover(a: &Analysis, offset: usize) -> Option<Hover> {
    let e = expr_at(a, offset)?;
    let node = a.ast.expr(e);
    let ty = a.sema.ty(e);
    let freq = a.freq.expr.get(e.0 as usize).copied().flatten();
    let mut lines = vec![format!(
        "`{}` · {}",
        ty.name(),
        freq.map_or("not computed by any shader".to_string(), |f| format!("computed per **{}**", freq_text(f)))
    )];
    match &node.kind {
        ExprKind::Name(id) => match a.sema.res(e) {
            Some(Res::Predefined(p)) => lines.push(format!("predefined `{}`: {}", id.name, PREDEFINED[p as usize].doc)),
            Some(Res::Param(_)) => lines.push(format!("parameter `{}`", id.name)),
            Some(Res::Local(_)) => lines.push(format!("variable `{}`", id.name)),
            Some(Res::Constant(_)) => lines.push(format!("file-scope constant `{}`", id.name)),
            _ => {}
        },
        ExprKind::Call { callee, .. } => match a.sema.callee(e) {
            Some(Callee::Builtin(b)) => {
                lines.push(format!("built-in `{}`: {}", b.name, b.doc));
                lines.push(format!("signatures: {}", b.sigs.join("; ")));
            }
            Some(Callee::User(f)) => {
                lines.push(format!("function `{}`", rtsl_compiler::check::sema::signature_text(a.ast.function(f))));
                let _ = callee;
            }
            None => {}
        },
        _ => {}
    }
    let file = a.sources.get(a.root);
    Some(Hover {
        contents: HoverContents::Markup(MarkupContent { kind: MarkupKind::Markdown, value: lines.join("\n\n") }),
        range: Some(convert::range(file, node.span)),
    })
}

/// `: vertex` after each declaration of the root file: the frequency of
/// every instantiation (joined: `vertex | fragment` when call sites differ).
pub fn inlay_hints(a: &Analysis) -> Vec<InlayHint> {
    let file = a.sources.get(a.root);
    let mut by_decl: std::collections::BTreeMap<(u32, u32), Vec<String>> = std::collections::BTreeMap::new();
    for en in &a.freq.entries {
        if en.span.file != a.root {
            continue;
        }
        let text = en.freq.map_or("not called".to_string(), freq_text);
        let v = by_decl.entry((en.span.start, en.span.end)).or_default();
        if !v.contains(&text) {
            v.push(text);
        }
    }
    by_decl
        .into_iter()
        .map(|((_, end), freqs)| InlayHint {
            position: convert::position(file, end),
            label: InlayHintLabel::String(format!(": {}", freqs.join(" | "))),
            kind: Some(InlayHintKind::TYPE),
            text_edits: None,
            tooltip: None,
            padding_left: Some(false),
            padding_right: Some(true),
            data: None,
        })
        .collect()
}

/// Quick fixes: the diagnostics' own fixes, for those overlapping `range`.
// `WorkspaceEdit::changes` is lsp-types' own map keyed by `Uri`.
#[allow(clippy::mutable_key_type)]
pub fn code_actions(
    a: &Analysis,
    uri: &lsp_types::Uri,
    range: lsp_types::Range,
) -> Vec<lsp_types::CodeActionOrCommand> {
    use lsp_types::{CodeAction, CodeActionKind, CodeActionOrCommand, TextEdit, WorkspaceEdit};
    let file = a.sources.get(a.root);
    let start = convert::offset(file, range.start) as u32;
    let end = convert::offset(file, range.end) as u32;
    let mut out = Vec::new();
    for d in a.diagnostics.iter().filter(|d| d.primary.span.file == a.root) {
        let s = d.primary.span;
        if s.end < start || s.start > end {
            continue;
        }
        for (i, f) in d.fixes.iter().enumerate() {
            if f.edits.iter().any(|e| e.span.file != a.root) {
                continue;
            }
            let edits: Vec<TextEdit> = f
                .edits
                .iter()
                .map(|e| TextEdit { range: convert::range(file, e.span), new_text: e.replacement.clone() })
                .collect();
            let mut changes = std::collections::HashMap::new();
            changes.insert(uri.clone(), edits);
            out.push(CodeActionOrCommand::CodeAction(CodeAction {
                title: f.message.clone(),
                kind: Some(CodeActionKind::QUICKFIX),
                diagnostics: None,
                edit: Some(WorkspaceEdit { changes: Some(changes), ..WorkspaceEdit::default() }),
                is_preferred: Some(i == 0),
                ..CodeAction::default()
            }));
        }
    }
    out
}

/// Where the name or call at `offset` is declared (same file or an include).
pub fn definition(a: &Analysis, offset: usize) -> Option<rtsl_compiler::Span> {
    let e = expr_at(a, offset)?;
    match &a.ast.expr(e).kind {
        ExprKind::Name(_) => {
            let f = a.ast.functions.iter().position(|f| {
                f.body_span.start as usize <= offset && offset < f.body_span.end as usize && f.body_span.file == a.root
            })?;
            match a.sema.res(e)? {
                Res::Local(l) => a.sema.fns[f].locals.get(l as usize).map(|l| l.name.span),
                Res::Param(p) => a.ast.functions[f].params.get(p as usize).map(|p| p.name.span),
                Res::Constant(c) => a.ast.constants.get(c as usize).map(|c| c.name.span),
                _ => None,
            }
        }
        ExprKind::Call { .. } => match a.sema.callee(e)? {
            Callee::User(f) => Some(a.ast.function(f).name.span),
            Callee::Builtin(_) => None,
        },
        _ => None,
    }
}

/// Semantic token types and modifiers, in legend order.
pub const TOKEN_TYPES: &[&str] = &["variable", "parameter", "function"];
pub const TOKEN_MODIFIERS: &[&str] =
    &["declaration", "defaultLibrary", "constant", "primitiveGroup", "vertex", "fragment", "perlight"];

fn freq_bits(f: Option<Freq>) -> u32 {
    let Some(f) = f else { return 0 };
    let level = match f.level {
        rtsl_compiler::syntax::ast::Level::Constant => 1 << 2,
        rtsl_compiler::syntax::ast::Level::PrimitiveGroup => 1 << 3,
        rtsl_compiler::syntax::ast::Level::Vertex => 1 << 4,
        rtsl_compiler::syntax::ast::Level::Fragment => 1 << 5,
    };
    level | if f.perlight { 1 << 6 } else { 0 }
}

/// Every name in the root file with its kind and the frequency it is
/// computed at (declarations: the join over their instantiations).
pub fn semantic_tokens(a: &Analysis) -> Vec<lsp_types::SemanticToken> {
    let file = a.sources.get(a.root);
    // (start, end, type, modifiers)
    let mut toks: Vec<(u32, u32, u32, u32)> = Vec::new();
    let mut decl_freq: std::collections::HashMap<(u32, u32), Freq> = std::collections::HashMap::new();
    for en in a.freq.entries.iter().filter(|e| e.span.file == a.root) {
        if let Some(f) = en.freq {
            let slot = decl_freq.entry((en.span.start, en.span.end)).or_insert(f);
            *slot = slot.join(f);
        }
    }
    for f in &a.ast.functions {
        if f.name.span.file == a.root {
            toks.push((f.name.span.start, f.name.span.end, 2, 1));
        }
        for p in &f.params {
            let bits = freq_bits(decl_freq.get(&(p.name.span.start, p.name.span.end)).copied());
            toks.push((p.name.span.start, p.name.span.end, 1, 1 | bits));
        }
    }
    for fs in &a.sema.fns {
        for l in &fs.locals {
            let bits = freq_bits(decl_freq.get(&(l.name.span.start, l.name.span.end)).copied());
            toks.push((l.name.span.start, l.name.span.end, 0, 1 | bits));
        }
    }
    for (i, e) in a.ast.exprs.iter().enumerate() {
        if e.span.file != a.root {
            continue;
        }
        let id = ExprId(i as u32);
        let bits = freq_bits(a.freq.expr.get(i).copied().flatten());
        match &e.kind {
            ExprKind::Name(n) => {
                let (ty, lib) = match a.sema.res(id) {
                    Some(Res::Param(_)) => (1, 0),
                    Some(Res::Predefined(_)) => (0, 2),
                    _ => (0, 0),
                };
                toks.push((n.span.start, n.span.end, ty, lib | bits));
            }
            ExprKind::Call { callee, .. } => {
                let lib = if matches!(a.sema.callee(id), Some(Callee::Builtin(_))) { 2 } else { 0 };
                toks.push((callee.span.start, callee.span.end, 2, lib | bits));
            }
            _ => {}
        }
    }
    toks.retain(|t| t.0 < t.1);
    toks.sort();
    toks.dedup_by_key(|t| t.0);
    let mut out = Vec::with_capacity(toks.len());
    let (mut line, mut col) = (0u32, 0u32);
    for (start, end, ty, mods) in toks {
        let p = convert::position(file, start);
        let q = convert::position(file, end);
        if q.line != p.line {
            continue;
        }
        let delta_line = p.line - line;
        let delta_start = if delta_line == 0 { p.character - col } else { p.character };
        out.push(lsp_types::SemanticToken {
            delta_line,
            delta_start,
            length: q.character - p.character,
            token_type: ty,
            token_modifiers_bitset: mods,
        });
        (line, col) = (p.line, p.character);
    }
    out
}

/// Completion at `offset`: the locals and parameters declared before it in
/// the enclosing function, the predefined variables its context sees, user
/// functions, built-ins (with signatures and docs), file constants and
/// keywords.
pub fn completion(a: &Analysis, offset: usize) -> Vec<lsp_types::CompletionItem> {
    use lsp_types::{CompletionItem, CompletionItemKind, Documentation};
    let item = |label: &str, kind: CompletionItemKind, detail: Option<String>, doc: Option<&str>| CompletionItem {
        label: label.to_string(),
        kind: Some(kind),
        detail,
        documentation: doc.map(|d| Documentation::String(d.to_string())),
        ..CompletionItem::default()
    };
    let mut out = Vec::new();
    let enclosing = a.ast.fn_ids().find(|&f| {
        let b = a.ast.function(f).body_span;
        b.file == a.root && (b.start as usize) <= offset && offset <= b.end as usize
    });
    if let Some(f) = enclosing {
        let func = a.ast.function(f);
        for p in &func.params {
            out.push(item(
                &p.name.name,
                CompletionItemKind::VARIABLE,
                p.ty.map(|t| format!("parameter: {}", t.name())),
                None,
            ));
        }
        for l in &a.sema.fns[f.0 as usize].locals {
            if (l.name.span.end as usize) <= offset {
                out.push(item(&l.name.name, CompletionItemKind::VARIABLE, l.ty.map(|t| t.name().to_string()), None));
            }
        }
        for p in PREDEFINED.iter().filter(|p| p.visible_in(func.kind.context())) {
            out.push(item(p.name, CompletionItemKind::CONSTANT, Some(p.ty.name().to_string()), Some(p.doc)));
        }
    }
    for c in &a.ast.constants {
        out.push(item(
            &c.name.name,
            CompletionItemKind::CONSTANT,
            c.ty.map(|t| format!("constant {}", t.name())),
            None,
        ));
    }
    for f in a.ast.functions.iter().filter(|f| !f.kind.is_shader()) {
        out.push(item(
            &f.name.name,
            CompletionItemKind::FUNCTION,
            Some(rtsl_compiler::check::sema::signature_text(f)),
            None,
        ));
    }
    for b in rtsl_compiler::builtins::BUILTINS {
        out.push(item(b.name, CompletionItemKind::FUNCTION, Some(b.sigs.join("; ")), Some(b.doc)));
    }
    for k in rtsl_compiler::syntax::KEYWORDS {
        out.push(item(k, CompletionItemKind::KEYWORD, None, None));
    }
    out
}

/// A code lens on each surface shader of the file: per-stage instructions
/// and temporaries of the compiled program on the default profile (nv30)
/// with the default light.
pub fn code_lenses(a: &Analysis) -> Vec<lsp_types::CodeLens> {
    use rtsl_compiler::syntax::ast::FnKind;
    let file = a.sources.get(a.root);
    let Some(prof) = rtsl_compiler::cost::profile("nv30") else { return Vec::new() };
    let mut out = Vec::new();
    if a.errors() > 0 {
        return out;
    }
    for s in a.shaders(FnKind::SurfaceShader) {
        let f = a.ast.function(s);
        if f.name.span.file != a.root {
            continue;
        }
        let light = [rtsl_compiler::ir::build::LightBinding::default_light()];
        let Ok(p) = a.lower(s, &light) else { continue };
        let plan = rtsl_compiler::backend::plan::plan(&p);
        let mut c = rtsl_compiler::cost::estimate(&p, &plan, &prof, &a.sources);
        let _ = rtsl_compiler::cost::use_emitted(&mut c, &p, &plan);
        let title = format!(
            "{}: vertex {} instr, {} temps · fragment {} instr ({} tex), {} temps · {} interpolants",
            prof.name,
            c.vertex.instructions,
            c.vertex.temporaries,
            c.fragment.instructions,
            c.fragment.tex,
            c.fragment.temporaries,
            c.fragment.interpolants
        );
        out.push(lsp_types::CodeLens {
            range: convert::range(file, f.name.span),
            command: Some(lsp_types::Command { title, command: String::new(), arguments: None }),
            data: None,
        });
    }
    out
}
