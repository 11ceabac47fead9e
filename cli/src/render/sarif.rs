//! `--format sarif`: a SARIF 2.1.0 log with one run.

use rtsl_compiler::codes::Code;
use rtsl_compiler::{Analysis, Severity, SourceMap, Span};
use serde_json::{json, Value};

fn region(sources: &SourceMap, s: Span) -> Value {
    let f = sources.get(s.file);
    let (l1, c1) = f.line_col(s.start);
    let (l2, c2) = f.line_col(s.end);
    json!({ "startLine": l1, "startColumn": c1, "endLine": l2, "endColumn": c2 })
}

fn location(sources: &SourceMap, s: Span, message: Option<&str>) -> Value {
    let mut loc = json!({
        "physicalLocation": {
            "artifactLocation": { "uri": uri(&sources.get(s.file).path.display().to_string()) },
            "region": region(sources, s),
        }
    });
    if let Some(m) = message.filter(|m| !m.is_empty()) {
        loc["message"] = json!({ "text": m });
    }
    loc
}

/// Relative paths stay relative (resolved against the run's working
/// directory); separators are forward slashes.
fn uri(path: &str) -> String {
    path.replace('\\', "/").replace(' ', "%20")
}

pub fn render(analyses: &[Analysis]) -> String {
    let rules: Vec<Value> = Code::ALL
        .iter()
        .map(|c| {
            json!({
                "id": c.as_str(),
                "shortDescription": { "text": c.summary() },
                "fullDescription": { "text": c.doc() },
                "defaultConfiguration": { "level": level(c.severity()) },
            })
        })
        .collect();
    let mut results = Vec::new();
    for a in analyses {
        for d in &a.diagnostics {
            let mut text = d.message.clone();
            for n in &d.notes {
                text.push_str("\nnote: ");
                text.push_str(n);
            }
            let mut r = json!({
                "ruleId": d.code.as_str(),
                "ruleIndex": Code::ALL.iter().position(|c| *c == d.code).unwrap_or(0),
                "level": level(d.severity),
                "message": { "text": text },
                "locations": [location(&a.sources, d.primary.span, None)],
            });
            if !d.secondary.is_empty() {
                r["relatedLocations"] = Value::Array(
                    d.secondary.iter().enumerate().map(|(i, l)| {
                        let mut v = location(&a.sources, l.span, Some(&l.message));
                        v["id"] = json!(i);
                        v
                    }).collect(),
                );
            }
            if !d.fixes.is_empty() {
                r["fixes"] = Value::Array(d.fixes.iter().map(|f| json!({
                    "description": { "text": f.message },
                    "artifactChanges": f.edits.iter().map(|e| json!({
                        "artifactLocation": { "uri": uri(&a.sources.get(e.span.file).path.display().to_string()) },
                        "replacements": [{
                            "deletedRegion": region(&a.sources, e.span),
                            "insertedContent": { "text": e.replacement },
                        }],
                    })).collect::<Vec<_>>(),
                })).collect());
            }
            results.push(r);
        }
    }
    let log = json!({
        "$schema": "https://json.schemastore.org/sarif-2.1.0.json",
        "version": "2.1.0",
        "runs": [{
            "tool": { "driver": {
                "name": "rtsl",
                "version": env!("CARGO_PKG_VERSION"),
                "informationUri": "https://example.invalid/rtsl",
                "rules": rules,
            }},
            "columnKind": "unicodeCodePoints",
            "results": results,
        }],
    });
    format!("{}\n", serde_json::to_string_pretty(&log).unwrap_or_default())
}

fn level(s: Severity) -> &'static str {
    match s {
        Severity::Error => "error",
        Severity::Warning => "warning",
    }
}
