//! `--format json`: schema `rtsl.diagnostics/1` (docs/json.md).

use rtsl_compiler::{Analysis, Diagnostic, SourceMap, Span};
use serde_json::{json, Value};

pub const SCHEMA: &str = "rtsl.diagnostics/1";

pub fn span(sources: &SourceMap, s: Span) -> Value {
    let f = sources.get(s.file);
    let (l1, c1) = f.line_col(s.start);
    let (l2, c2) = f.line_col(s.end);
    json!({
        "file": f.path.display().to_string(),
        "start": { "line": l1, "column": c1 },
        "end": { "line": l2, "column": c2 },
        "byte_start": s.start,
        "byte_end": s.end,
    })
}

pub fn diagnostic(sources: &SourceMap, d: &Diagnostic) -> Value {
    json!({
        "code": d.code.as_str(),
        "severity": d.severity.as_str(),
        "message": d.message,
        "span": span(sources, d.primary.span),
        "label": d.primary.message,
        "labels": d.secondary.iter().map(|l| json!({ "span": span(sources, l.span), "message": l.message })).collect::<Vec<_>>(),
        "notes": d.notes,
        "fixes": d.fixes.iter().map(|f| json!({
            "message": f.message,
            "edits": f.edits.iter().map(|e| json!({ "span": span(sources, e.span), "replacement": e.replacement })).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
    })
}

pub fn render(analyses: &[Analysis]) -> String {
    let diags: Vec<Value> =
        analyses.iter().flat_map(|a| a.diagnostics.iter().map(|d| diagnostic(&a.sources, d))).collect();
    let errors: usize = analyses.iter().map(|a| a.errors()).sum();
    let total: usize = analyses.iter().map(|a| a.diagnostics.len()).sum();
    let v = json!({
        "schema": SCHEMA,
        "files": analyses.iter().map(|a| a.sources.get(a.root).path.display().to_string()).collect::<Vec<_>>(),
        "summary": { "files": analyses.len(), "errors": errors, "warnings": total - errors },
        "diagnostics": diags,
    });
    format!("{}\n", serde_json::to_string_pretty(&v).unwrap_or_default())
}
