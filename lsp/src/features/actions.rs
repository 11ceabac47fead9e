//! Code actions: the diagnostics' own fixes (did-you-mean, the missing
//! modifier, ...) as quick fixes, and on an unqualified declaration
//! "compute per vertex / per fragment" with the cost change it makes.

use std::collections::HashMap;

use lsp_types::{CodeAction, CodeActionKind, CodeActionOrCommand, TextEdit, Uri, WorkspaceEdit};
use rtsl_compiler::syntax::ast::{ExprKind, Level, StmtKind};
use rtsl_compiler::Span;

use super::Ctx;
use crate::snapshot::Snapshot;

// `WorkspaceEdit::changes` is lsp-types' own map keyed by `Uri`.
#[allow(clippy::mutable_key_type)]
fn action(
    uri: &Uri,
    title: String,
    kind: CodeActionKind,
    edits: Vec<TextEdit>,
    preferred: bool,
) -> CodeActionOrCommand {
    let mut changes = HashMap::new();
    changes.insert(uri.clone(), edits);
    CodeActionOrCommand::CodeAction(CodeAction {
        title,
        kind: Some(kind),
        edit: Some(WorkspaceEdit { changes: Some(changes), ..WorkspaceEdit::default() }),
        is_preferred: Some(preferred),
        ..CodeAction::default()
    })
}

/// Quick fixes of the diagnostics whose lines (those of the primary span)
/// or whose fixes' edits `start..end` touches: the cursor anywhere on the
/// reported line, or on the word a fix rewrites.
fn quick_fixes(cx: &Ctx, start: u32, end: u32, out: &mut Vec<CodeActionOrCommand>) {
    let a = cx.a;
    let conv = cx.conv();
    let file = a.sources.get(a.root);
    let touches = |s: u32, e: u32| !(e < start || s > end);
    // The hazards' guards too (found when the shaders were lowered).
    let costs = cx.s.costs();
    let hazards = costs.iter().flat_map(|c| &c.hazards);
    for d in a.diagnostics.iter().chain(hazards).filter(|d| d.primary.span.file == a.root) {
        let s = d.primary.span;
        let first = file.line_start(file.line_index(s.start)).unwrap_or(s.start as usize) as u32;
        let last_line = file.line_index(s.end) + 1;
        let after = file.line_start(last_line).map_or(file.text.len() as u32, |x| x as u32);
        let on_fix =
            d.fixes.iter().flat_map(|f| &f.edits).any(|e| e.span.file == a.root && touches(e.span.start, e.span.end));
        if !touches(first, after.saturating_sub(1).max(first)) && !on_fix {
            continue;
        }
        for (i, f) in d.fixes.iter().enumerate() {
            if f.edits.iter().any(|e| e.span.file != a.root) {
                continue;
            }
            let edits = f
                .edits
                .iter()
                .map(|e| TextEdit { range: conv.range(e.span), new_text: e.replacement.clone() })
                .collect();
            out.push(action(cx.uri, f.message.clone(), CodeActionKind::QUICKFIX, edits, i == 0));
        }
    }
}

fn signed(n: i64) -> String {
    match n {
        0 => "±0".to_string(),
        n if n > 0 => format!("+{n}"),
        n => format!("−{}", -n),
    }
}

/// "vertex +2, fragment −3 instructions, interpolants −1 (nv30)"; and
/// whether anything changed.
fn cost_change(before: &Snapshot, after: &Snapshot) -> Option<(String, bool)> {
    let (b, a) = (before.costs(), after.costs());
    let prof = before.profile.as_ref()?;
    let mut parts = Vec::new();
    let mut changed = false;
    for cb in &b {
        let Some(ca) = a.iter().find(|c| c.program.shader == cb.program.shader) else { continue };
        let d = |x: u32, y: u32| y as i64 - x as i64;
        let (v, f, i) = (
            d(cb.cost.vertex.instructions, ca.cost.vertex.instructions),
            d(cb.cost.fragment.instructions, ca.cost.fragment.instructions),
            d(cb.cost.fragment.interpolants, ca.cost.fragment.interpolants),
        );
        changed |= (v, f, i) != (0, 0, 0);
        let mut s = format!("vertex {}, fragment {} instructions", signed(v), signed(f));
        if i != 0 {
            s.push_str(&format!(", interpolants {}", signed(i)));
        }
        if b.len() > 1 {
            s = format!("`{}`: {s}", cb.program.shader);
        }
        parts.push(s);
    }
    (!parts.is_empty()).then(|| (format!("{} ({})", parts.join("; "), prof.name), changed))
}

/// The two levers over where a declaration's value is computed (titled
/// with the cost change, offered only when the file still checks after):
/// - "per vertex" on a `fragment` declaration whose initialiser is per
///   vertex: declare it `vertex`, so that the interpolation happens later and
///   what uses it can run per vertex too;
/// - "per fragment" on an unqualified per-vertex declaration: interpolate its
///   per-vertex inputs first (`fragment float4 uv_frag = uv;`, the chapter's
///   idiom) so that its own operations run per fragment.
fn frequency_actions(
    cx: &Ctx,
    offset: usize,
    reanalyze: &dyn Fn(String) -> Snapshot,
    error: &dyn Fn(&str) -> Option<String>,
    out: &mut Vec<CodeActionOrCommand>,
) {
    let a = cx.a;
    let Some(f) = cx.function_at(offset) else { return };
    let func = a.ast.function(f);
    let inside = |s: Span| (s.start as usize) <= offset && offset <= s.end as usize;
    let Some((stmt, decl)) = func.body.iter().find_map(|s| match &s.kind {
        StmtKind::Decl(d) if inside(s.span) => Some((s, d)),
        _ => None,
    }) else {
        return;
    };
    let Some(init) = decl.init else { return };
    let Some(init_freq) = cx.expr_freq(init) else { return };
    if init_freq.perlight || init_freq.level != Level::Vertex {
        return;
    }
    let text = &a.sources.get(a.root).text;
    let conv = cx.conv();
    let mut offer = |edits: Vec<(usize, usize, String)>, what: String| {
        let mut edited = text.clone();
        for (s, e, t) in edits.iter().rev() {
            edited.replace_range(*s..*e, t);
        }
        let after = reanalyze(edited.clone());
        if after.a.errors() > 0 {
            return;
        }
        // A rewrite that changes no program is no refactoring.
        let mut change = match cost_change(cx.s, &after) {
            Some((_, false)) => return,
            Some((c, true)) => format!(": {c}"),
            None => String::new(),
        };
        if let Some(e) = error(&edited) {
            change.push_str(&format!("; {e}"));
        }
        let edits = edits
            .into_iter()
            .map(|(s, e, t)| TextEdit {
                range: lsp_types::Range { start: conv.position(s as u32), end: conv.position(e as u32) },
                new_text: t,
            })
            .collect();
        out.push(action(cx.uri, format!("{what}{change}"), CodeActionKind::REFACTOR_REWRITE, edits, false));
    };
    let name = &decl.name.name;
    match decl.mods.freq {
        Some((Level::Fragment, m)) => {
            offer(
                vec![(m.start as usize, m.end as usize, "vertex".to_string())],
                format!("Compute `{name}` per vertex"),
            );
        }
        None => {
            // The per-vertex names the initialiser reads, each interpolated once.
            let mut inputs: Vec<(String, &'static str, Vec<Span>)> = Vec::new();
            let mut stack = vec![init];
            while let Some(e) = stack.pop() {
                stack.extend(a.ast.children(e));
                let (ExprKind::Name(id), Some(fq)) = (&a.ast.expr(e).kind, cx.expr_freq(e)) else { continue };
                if fq.level != Level::Vertex || fq.perlight {
                    continue;
                }
                match inputs.iter_mut().find(|(n, _, _)| n == &id.name) {
                    Some(x) => x.2.push(id.span),
                    None => inputs.push((id.name.clone(), a.sema.ty(e).name(), vec![id.span])),
                }
            }
            if inputs.is_empty() {
                return;
            }
            let line = a.sources.get(a.root).line_index(stmt.span.start);
            let line_start = a.sources.get(a.root).line_start(line).unwrap_or(0);
            // The statement's line's indentation (it may not start the line).
            let line_text = &text[line_start..stmt.span.start as usize];
            let indent = &line_text[..line_text.len() - line_text.trim_start().len()];
            let taken = |n: &str| {
                func.params.iter().any(|p| p.name.name == n)
                    || a.sema.fns[f.0 as usize].locals.iter().any(|l| l.name.name == n)
            };
            let mut edits = Vec::new();
            let mut lines = String::new();
            let mut names = Vec::new();
            for (n, ty, spans) in &inputs {
                let mut fresh = format!("{n}_frag");
                let mut k = 2;
                while taken(&fresh) {
                    fresh = format!("{n}_frag{k}");
                    k += 1;
                }
                lines.push_str(&format!("fragment {ty} {fresh} = {n};\n{indent}"));
                edits.extend(spans.iter().map(|s| (s.start as usize, s.end as usize, fresh.clone())));
                names.push(format!("`{n}`"));
            }
            edits.push((stmt.span.start as usize, stmt.span.start as usize, lines));
            edits.sort_by_key(|e| (e.0, std::cmp::Reverse(e.1)));
            offer(edits, format!("Compute `{name}` per fragment (interpolate {})", names.join(", ")));
        }
        _ => {}
    }
}

pub fn code_actions(
    cx: &Ctx,
    range: lsp_types::Range,
    reanalyze: &dyn Fn(String) -> Snapshot,
    error: &dyn Fn(&str) -> Option<String>,
) -> Vec<CodeActionOrCommand> {
    let (start, end) = (cx.offset(range.start), cx.offset(range.end));
    let mut out = Vec::new();
    quick_fixes(cx, start as u32, end as u32, &mut out);
    if cx.a.errors() == 0 {
        frequency_actions(cx, start, reanalyze, error, &mut out);
    }
    out
}
