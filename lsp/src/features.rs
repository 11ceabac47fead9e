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
