//! `--format github`: workflow commands that GitHub Actions shows as
//! annotations on the pull request.

use rtsl_compiler::{Analysis, Severity};

/// Escapes a property value (file, title) per the workflow-command rules.
fn property(s: &str) -> String {
    s.replace('%', "%25").replace('\r', "%0D").replace('\n', "%0A").replace(':', "%3A").replace(',', "%2C")
}

/// Escapes the message part.
fn data(s: &str) -> String {
    s.replace('%', "%25").replace('\r', "%0D").replace('\n', "%0A")
}

pub fn render(analyses: &[Analysis]) -> String {
    let mut out = String::new();
    for a in analyses {
        for d in &a.diagnostics {
            let f = a.sources.get(d.primary.span.file);
            let (l1, c1) = f.line_col(d.primary.span.start);
            let (l2, c2) = f.line_col(d.primary.span.end);
            let kind = match d.severity {
                Severity::Error => "error",
                Severity::Warning => "warning",
            };
            let mut msg = d.message.clone();
            if !d.primary.message.is_empty() {
                msg.push_str(&format!(" ({})", d.primary.message));
            }
            let mut props = format!("file={},line={l1},col={c1}", property(&f.path.display().to_string()));
            if l2 == l1 {
                props.push_str(&format!(",endColumn={c2}"));
            } else {
                props.push_str(&format!(",endLine={l2}"));
            }
            props.push_str(&format!(",title={}", property(&format!("rtsl {}", d.code))));
            out.push_str(&format!("::{kind} {props}::{}\n", data(&msg)));
        }
    }
    out
}
