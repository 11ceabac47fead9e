//! Compiler diagnostics as LSP diagnostics: the root file's, related
//! information for secondary labels, notes in the message, plus binding
//! and configuration problems and the profile's limits.

use lsp_types::{Diagnostic, DiagnosticRelatedInformation, DiagnosticSeverity, NumberOrString, Range};
use rtsl_compiler::Severity;

use crate::features::Ctx;

fn convert(cx: &Ctx, d: &rtsl_compiler::Diagnostic, range: Range, prefix: &str) -> Diagnostic {
    let related: Vec<DiagnosticRelatedInformation> = d
        .secondary
        .iter()
        .filter(|l| l.span.file == cx.a.root || !cx.a.sources.get(l.span.file).path.to_string_lossy().starts_with('<'))
        .filter_map(|l| {
            Some(DiagnosticRelatedInformation { location: cx.location(l.span)?, message: l.message.clone() })
        })
        .collect();
    let mut message = format!("{prefix}{}", d.message);
    // The primary label often says what to do ("did you mean `surf`?").
    if !d.primary.message.is_empty() && !d.message.contains(&d.primary.message) {
        message.push_str(&format!(" ({})", d.primary.message));
    }
    for n in &d.notes {
        message.push_str("\nnote: ");
        message.push_str(n);
    }
    Diagnostic {
        range,
        severity: Some(match d.severity {
            Severity::Error => DiagnosticSeverity::ERROR,
            Severity::Warning => DiagnosticSeverity::WARNING,
        }),
        code: Some(NumberOrString::String(d.code.as_str().to_string())),
        source: Some("rtsl".to_string()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        ..Diagnostic::default()
    }
}

pub fn diagnostics(cx: &Ctx) -> Vec<Diagnostic> {
    let conv = cx.conv();
    let top = Range::default();
    let mut out: Vec<Diagnostic> =
        cx.a.diagnostics
            .iter()
            .filter(|d| d.primary.span.file == cx.a.root)
            .map(|d| convert(cx, d, conv.range(d.primary.span), ""))
            .collect();
    // Problems with the configured lights sit on the file's first line.
    out.extend(cx.s.setup.iter().map(|d| convert(cx, d, top, "configured binding: ")));
    if let Some(p) = &cx.s.config.problem {
        out.push(Diagnostic {
            range: top,
            severity: Some(DiagnosticSeverity::WARNING),
            source: Some("rtsl".to_string()),
            message: format!("configuration: {p}"),
            ..Diagnostic::default()
        });
    }
    out.extend(cx.s.limits().iter().map(|d| convert(cx, d, conv.range(d.primary.span), "")));
    out
}
