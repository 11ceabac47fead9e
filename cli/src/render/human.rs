//! rustc-style snippets via codespan-reporting.

use codespan_reporting::diagnostic::{Diagnostic as CsDiagnostic, Label, Severity as CsSeverity};
use codespan_reporting::term::{self, termcolor::Buffer, Config};
use rtsl_compiler::freqmap::FrequencyMap;
use rtsl_compiler::{Analysis, Diagnostic, FileId, Severity};

use crate::files::Sources;

pub fn to_codespan(d: &Diagnostic) -> CsDiagnostic<FileId> {
    let severity = match d.severity {
        Severity::Error => CsSeverity::Error,
        Severity::Warning => CsSeverity::Warning,
    };
    let mut labels = vec![Label::primary(d.primary.span.file, d.primary.span.range()).with_message(&d.primary.message)];
    for l in &d.secondary {
        labels.push(Label::secondary(l.span.file, l.span.range()).with_message(&l.message));
    }
    let mut notes: Vec<String> = d.notes.iter().map(|n| format!("note: {n}")).collect();
    for f in &d.fixes {
        match f.edits.as_slice() {
            [e] if e.replacement.is_empty() => notes.push(format!("help: {}", f.message)),
            [e] if !f.message.contains(&e.replacement) => {
                notes.push(format!("help: {}: `{}`", f.message, e.replacement))
            }
            _ => notes.push(format!("help: {}", f.message)),
        }
    }
    CsDiagnostic::new(severity)
        .with_code(d.code.as_str())
        .with_message(&d.message)
        .with_labels(labels)
        .with_notes(notes)
}

pub fn render(analyses: &[Analysis], color: bool) -> String {
    let mut buf = if color { Buffer::ansi() } else { Buffer::no_color() };
    let config = Config::default();
    for a in analyses {
        let files = Sources(&a.sources);
        for d in &a.diagnostics {
            let _ = term::emit_to_write_style(&mut buf, &config, &files, &to_codespan(d));
        }
    }
    String::from_utf8_lossy(buf.as_slice()).into_owned()
}

/// `--emit frequencies --format human`: one line per declaration.
pub fn frequency_table(map: &FrequencyMap) -> String {
    let mut out = format!("{} `{}` under the {} binding\n", map.file, map.shader, map.binding.name);
    for d in &map.declarations {
        let freq = d.frequency.unwrap_or("(not called)");
        let pl = if d.perlight == Some(true) { " perlight" } else { "" };
        let path: Vec<String> = d.call_path.iter().map(|c| format!("{}:{}", c.line, c.column)).collect();
        let site = if path.is_empty() { String::new() } else { format!("  (via {})", path.join(" > ")) };
        out.push_str(&format!(
            "{:>5}:{:<3} {:<18} {:<8} {}{}  in {}{}\n",
            d.line,
            d.column,
            d.name,
            d.ty,
            freq,
            pl,
            d.function.as_deref().unwrap_or("file scope"),
            site
        ));
    }
    out
}
