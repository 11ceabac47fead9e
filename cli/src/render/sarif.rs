//! `--format sarif`: a SARIF 2.1.0 log with one run.

use rtsl_compiler::codes::Code;
use rtsl_compiler::{Analysis, Severity, SourceMap, Span};
use serde_json::{json, Value};
use std::io::Write;
use std::path::Path;

fn region(sources: &SourceMap, s: Span) -> Value {
    let f = sources.get(s.file);
    let (l1, c1) = f.line_col(s.start);
    let (l2, c2) = f.line_col(s.end);
    json!({ "startLine": l1, "startColumn": c1, "endLine": l2, "endColumn": c2 })
}

fn location(sources: &SourceMap, s: Span, message: Option<&str>) -> Value {
    let mut loc = json!({
        "physicalLocation": {
            "artifactLocation": { "uri": uri(&sources.get(s.file).path) },
            "region": region(sources, s),
        }
    });
    if let Some(m) = message.filter(|m| !m.is_empty()) {
        loc["message"] = json!({ "text": m });
    }
    loc
}

/// A file path as a URI reference: relative paths stay relative (resolved
/// against the run's working directory), absolute ones become `file:` URIs.
/// Separators are forward slashes, and every byte outside the unreserved
/// set and `/` is percent-encoded, so `#`, `?`, `%`, `:`, spaces and
/// non-ASCII names survive.
fn uri(path: &Path) -> String {
    let text = path.to_string_lossy().replace('\\', "/");
    let encode = |s: &str| {
        let mut out = String::with_capacity(s.len());
        for b in s.bytes() {
            match b {
                b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'.' | b'_' | b'~' | b'/' => out.push(b as char),
                _ => out.push_str(&format!("%{b:02X}")),
            }
        }
        out
    };
    if !path.is_absolute() {
        return encode(&text);
    }
    let b = text.as_bytes();
    if b.len() >= 2 && b[0].is_ascii_alphabetic() && b[1] == b':' {
        // `C:/dir/file` (Windows): the drive letter keeps its colon.
        format!("file:///{}:{}", &text[..1], encode(&text[2..]))
    } else if let Some(unc) = text.strip_prefix("//") {
        format!("file://{}", encode(unc))
    } else {
        format!("file://{}", encode(&text))
    }
}

/// One SARIF result for a diagnostic.
fn result(a: &Analysis, d: &rtsl_compiler::Diagnostic) -> Value {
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
            d.secondary
                .iter()
                .enumerate()
                .map(|(i, l)| {
                    let mut v = location(&a.sources, l.span, Some(&l.message));
                    v["id"] = json!(i);
                    v
                })
                .collect(),
        );
    }
    if !d.fixes.is_empty() {
        r["fixes"] = Value::Array(
            d.fixes
                .iter()
                .map(|f| {
                    json!({
                        "description": { "text": f.message },
                        "artifactChanges": f.edits.iter().map(|e| json!({
                            "artifactLocation": { "uri": uri(&a.sources.get(e.span.file).path) },
                            "replacements": [{
                                "deletedRegion": region(&a.sources, e.span),
                                "insertedContent": { "text": e.replacement },
                            }],
                        })).collect::<Vec<_>>(),
                    })
                })
                .collect(),
        );
    }
    r
}

/// Writes the log to `out`, one result at a time: memory stays that of
/// one result however many there are.
pub fn write(analyses: &[Analysis], out: &mut dyn Write) -> std::io::Result<()> {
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
            "results": [],
        }],
    });
    // The envelope, with the results written in place of its empty list.
    let envelope = serde_json::to_string_pretty(&log).unwrap_or_default();
    let (head, tail) = envelope.split_once("\"results\": []").unwrap_or((&envelope, ""));
    let indent = " ".repeat(head.len() - head.trim_end_matches(' ').len() + 2);
    write!(out, "{head}\"results\": [")?;
    let mut first = true;
    for a in analyses {
        for d in &a.diagnostics {
            let text = serde_json::to_string_pretty(&result(a, d)).unwrap_or_default();
            write!(out, "{}\n{indent}", if first { "" } else { "," })?;
            first = false;
            for (i, line) in text.lines().enumerate() {
                if i > 0 {
                    write!(out, "\n{indent}")?;
                }
                out.write_all(line.as_bytes())?;
            }
        }
    }
    if !first {
        write!(out, "\n{}", &indent[2..])?;
    }
    writeln!(out, "]{tail}")
}

fn level(s: Severity) -> &'static str {
    match s {
        Severity::Error => "error",
        Severity::Warning => "warning",
    }
}

#[cfg(test)]
mod tests {
    use super::uri;
    use std::path::Path;

    #[test]
    fn relative_paths_are_percent_encoded() {
        assert_eq!(uri(Path::new("examples/flame.rtsl")), "examples/flame.rtsl");
        assert_eq!(uri(Path::new("my dir/a#b?c%d.rtsl")), "my%20dir/a%23b%3Fc%25d.rtsl");
        assert_eq!(uri(Path::new("a:b,c.rtsl")), "a%3Ab%2Cc.rtsl");
        assert_eq!(uri(Path::new("ü.rtsl")), "%C3%BC.rtsl");
    }

    #[cfg(unix)]
    #[test]
    fn absolute_paths_become_file_uris() {
        assert_eq!(uri(Path::new("/tmp/x y.rtsl")), "file:///tmp/x%20y.rtsl");
    }
}
