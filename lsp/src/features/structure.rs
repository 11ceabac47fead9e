//! Folding ranges (bodies, brace lists, comment blocks, include groups)
//! and selection ranges (expression → statement → body → function).

use lsp_types::{FoldingRange, FoldingRangeKind, SelectionRange};
use rtsl_compiler::syntax::ast::ExprKind;
use rtsl_compiler::Span;

use super::Ctx;

pub fn folding_ranges(cx: &Ctx) -> Vec<FoldingRange> {
    let a = cx.a;
    let file = a.sources.get(a.root);
    // A file over the size limit is not parsed (`limit-file-size`), nor scanned here.
    if file.text.len() > rtsl_compiler::syntax::MAX_FILE_SIZE {
        return Vec::new();
    }
    let line = |off: u32| file.line_index(off) as u32;
    let mut out = Vec::new();
    let mut push = |start: u32, end: u32, kind: Option<FoldingRangeKind>| {
        if end > start {
            out.push(FoldingRange {
                start_line: start,
                start_character: None,
                end_line: end,
                end_character: None,
                kind,
                collapsed_text: None,
            });
        }
    };
    for f in a.ast.functions.iter().filter(|f| f.span.file == a.root) {
        push(line(f.body_span.start), line(f.body_span.end), None);
    }
    for e in a.ast.exprs.iter().filter(|e| e.span.file == a.root) {
        if matches!(e.kind, ExprKind::Brace { .. } | ExprKind::Call { .. }) {
            push(line(e.span.start), line(e.span.end), None);
        }
    }
    // Runs of comment lines and of `#include` lines.
    let mut run: Option<(u32, u32, FoldingRangeKind)> = None;
    for (i, l) in file.text.lines().enumerate() {
        let t = l.trim_start();
        let kind = if t.starts_with("//") {
            Some(FoldingRangeKind::Comment)
        } else if t.starts_with("#include") {
            Some(FoldingRangeKind::Imports)
        } else {
            None
        };
        match (&mut run, kind) {
            (Some((_, end, k)), Some(kind)) if *k == kind => *end = i as u32,
            (_, kind) => {
                if let Some((s, e, k)) = run.take() {
                    push(s, e, Some(k));
                }
                run = kind.map(|k| (i as u32, i as u32, k));
            }
        }
    }
    if let Some((s, e, k)) = run {
        push(s, e, Some(k));
    }
    // Block comments over several lines.
    let mut rest = file.text.as_str();
    let mut base = 0usize;
    while let Some(s) = rest.find("/*") {
        let Some(len) = rest[s..].find("*/") else { break };
        push(line((base + s) as u32), line((base + s + len) as u32), Some(FoldingRangeKind::Comment));
        base += s + len + 2;
        rest = &file.text[base..];
    }
    out.sort_by_key(|r| (r.start_line, r.end_line));
    out.dedup_by_key(|r| (r.start_line, r.end_line));
    out
}

/// For each offset, the chain of enclosing syntax: innermost expression
/// outwards, then its statement, the function body and the function.
pub fn selection_ranges(cx: &Ctx, offsets: &[usize]) -> Vec<SelectionRange> {
    let a = cx.a;
    let conv = cx.conv();
    offsets
        .iter()
        .map(|&off| {
            let mut spans: Vec<Span> = Vec::new();
            let contains = |s: Span| s.file == a.root && (s.start as usize) <= off && off <= s.end as usize;
            spans.extend(a.ast.exprs.iter().map(|e| e.span).filter(|&s| contains(s)));
            for f in a.ast.functions.iter().filter(|f| contains(f.span)) {
                spans.extend(f.body.iter().map(|s| s.span).filter(|&s| contains(s)));
                spans.extend(f.params.iter().map(|p| p.span).filter(|&s| contains(s)));
                spans.push(f.body_span);
                spans.push(f.span);
            }
            spans.extend(a.ast.constants.iter().map(|c| c.span).filter(|&s| contains(s)));
            // Innermost first; keep each span that contains the one before
            // (a sibling that only touches the cursor is not a parent).
            spans.sort_by_key(|s| (s.end - s.start, s.start));
            spans.dedup_by_key(|s| (s.start, s.end));
            let mut chain: Vec<Span> = Vec::new();
            for s in spans {
                if chain.last().is_none_or(|c| s.start <= c.start && c.end <= s.end) {
                    chain.push(s);
                }
            }
            let mut range: Option<SelectionRange> = None;
            for s in chain.into_iter().rev() {
                let parent = range.take().map(Box::new);
                range = Some(SelectionRange { range: conv.range(s), parent });
            }
            range.unwrap_or_else(|| {
                let p = conv.position(off as u32);
                SelectionRange { range: lsp_types::Range { start: p, end: p }, parent: None }
            })
        })
        .collect()
}
