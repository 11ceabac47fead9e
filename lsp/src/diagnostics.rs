//! Compiler diagnostics as LSP diagnostics: the root file's, related
//! information for secondary labels, notes in the message, plus binding
//! and configuration problems and the profile's limits.

use lsp_types::{Diagnostic, DiagnosticRelatedInformation, DiagnosticSeverity, DiagnosticTag, NumberOrString, Range};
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
    // Editors fade what is unused or unreachable.
    use rtsl_compiler::Code as C;
    let unnecessary = matches!(d.code, C::UnusedVariable | C::UnusedParameter | C::StmtUnreachable);
    Diagnostic {
        range,
        tags: unnecessary.then(|| vec![DiagnosticTag::UNNECESSARY]),
        severity: Some(match d.severity {
            Severity::Error => DiagnosticSeverity::ERROR,
            Severity::Warning => DiagnosticSeverity::WARNING,
        }),
        code: Some(NumberOrString::String(d.code.as_str().to_string())),
        code_description: cx.code_url.and_then(|u| {
            Some(lsp_types::CodeDescription { href: u.replace("{code}", d.code.as_str()).parse().ok()? })
        }),
        source: Some("rtsl".to_string()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        ..Diagnostic::default()
    }
}

/// Everything but the profile's limits: the analysis, binding and
/// configuration problems (cheap: no lowering).
pub fn analysis(cx: &Ctx) -> Vec<Diagnostic> {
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
    out
}

/// Where a compiled-program problem sits, to carry it over edits until it
/// is recomputed: the function holding it (a shader's name for a limit,
/// the function of the expression for a hazard), the offset from that
/// name, and the text it covers.
#[derive(Clone, Debug, PartialEq)]
pub struct Anchor {
    function: String,
    offset: u32,
    text: String,
}

/// Limit and budget problems of the configured profile and the numerical
/// hazards (lowers and costs every surface shader), each with its
/// [`Anchor`]; `None` when `interrupted` stopped it.
pub fn limits(cx: &Ctx, interrupted: &mut dyn FnMut() -> bool) -> Option<Vec<(Anchor, Diagnostic)>> {
    let conv = cx.conv();
    let found = cx.s.limits(interrupted)?;
    Some(
        found
            .iter()
            .filter_map(|d| {
                let at = d.primary.span;
                let f = cx.a.ast.functions.iter().find(|f| f.span.file == at.file && f.span.contains(at))?;
                let anchor = Anchor {
                    function: f.name.name.clone(),
                    offset: at.start.checked_sub(f.name.span.start)?,
                    text: cx.a.sources.slice(at).to_string(),
                };
                Some((anchor, convert(cx, d, conv.range(at), "")))
            })
            .collect(),
    )
}

/// Earlier limit and hazard problems moved with their function (dropped
/// while the file has errors, the function is gone or the text under the
/// problem changed).
pub fn reanchor(cx: &Ctx, old: &[(Anchor, Diagnostic)]) -> Vec<Diagnostic> {
    if cx.a.errors() > 0 {
        return Vec::new();
    }
    let conv = cx.conv();
    old.iter()
        .filter_map(|(anchor, d)| {
            let f = cx.a.ast.functions.iter().find(|f| f.span.file == cx.a.root && f.name.name == anchor.function)?;
            let start = f.name.span.start + anchor.offset;
            let span = rtsl_compiler::Span { start, end: start + anchor.text.len() as u32, ..f.name.span };
            (span.end <= f.span.end && cx.a.sources.slice(span) == anchor.text)
                .then(|| Diagnostic { range: conv.range(span), ..d.clone() })
        })
        .collect()
}
