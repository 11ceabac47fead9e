//! The one diagnostic type, shared by the CLI, the language server and tests.

use crate::codes::Code;
use crate::source::Span;

#[derive(Copy, Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Severity {
    Error,
    Warning,
}

impl Severity {
    pub fn as_str(self) -> &'static str {
        match self {
            Severity::Error => "error",
            Severity::Warning => "warning",
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    pub span: Span,
    pub message: String,
}

/// A text replacement; a [`Fix`] is a set of them applied together.
#[derive(Clone, Debug, PartialEq)]
pub struct Edit {
    pub span: Span,
    pub replacement: String,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Fix {
    pub message: String,
    pub edits: Vec<Edit>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostic {
    pub code: Code,
    pub severity: Severity,
    pub message: String,
    pub primary: Label,
    pub secondary: Vec<Label>,
    pub notes: Vec<String>,
    pub fixes: Vec<Fix>,
}

/// `text` with control and bidirectional-override characters written as
/// `\u{…}` escapes (line breaks and tabs kept): a name or path quoted from
/// the input cannot hide text or reorder a terminal line or a CI log.
pub fn escape_controls(text: String) -> String {
    let hostile = |c: char| {
        (c.is_control() && c != '\n' && c != '\t')
            || matches!(c, '\u{200e}' | '\u{200f}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
    };
    if !text.chars().any(hostile) {
        return text;
    }
    text.chars().map(|c| if hostile(c) { format!("\\u{{{:x}}}", c as u32) } else { c.to_string() }).collect()
}

impl Diagnostic {
    /// A diagnostic with the code's default severity.
    pub fn new(code: Code, span: Span, message: impl Into<String>) -> Diagnostic {
        Diagnostic {
            code,
            severity: code.severity(),
            message: escape_controls(message.into()),
            primary: Label { span, message: String::new() },
            secondary: Vec::new(),
            notes: Vec::new(),
            fixes: Vec::new(),
        }
    }
    pub fn label(mut self, message: impl Into<String>) -> Self {
        self.primary.message = escape_controls(message.into());
        self
    }
    pub fn secondary(mut self, span: Span, message: impl Into<String>) -> Self {
        self.secondary.push(Label { span, message: escape_controls(message.into()) });
        self
    }
    pub fn note(mut self, note: impl Into<String>) -> Self {
        self.notes.push(escape_controls(note.into()));
        self
    }
    pub fn fix(mut self, message: impl Into<String>, span: Span, replacement: impl Into<String>) -> Self {
        self.fixes.push(Fix { message: message.into(), edits: vec![Edit { span, replacement: replacement.into() }] });
        self
    }
    pub fn span(&self) -> Span {
        self.primary.span
    }
    /// The same diagnostic about text that moved (`to` maps its spans).
    pub(crate) fn moved(mut self, to: impl Fn(Span) -> Span) -> Diagnostic {
        let Diagnostic { code: _, severity: _, message: _, primary, secondary, notes: _, fixes } = &mut self;
        let by = |s: &mut Span| *s = to(*s);
        by(&mut primary.span);
        secondary.iter_mut().for_each(|l| by(&mut l.span));
        fixes.iter_mut().flat_map(|f| f.edits.iter_mut()).for_each(|e| by(&mut e.span));
        self
    }
}

/// Sorts by position and drops exact repeats (a function inlined at several
/// call sites reports a body error once).
pub fn sort_and_dedup(diags: &mut Vec<Diagnostic>) {
    diags.sort_by(|a, b| {
        (a.primary.span.file, a.primary.span.start, a.code.as_str(), &a.message).cmp(&(
            b.primary.span.file,
            b.primary.span.start,
            b.code.as_str(),
            &b.message,
        ))
    });
    diags.dedup_by(|a, b| a.code == b.code && a.primary.span == b.primary.span && a.message == b.message);
}

#[cfg(test)]
mod tests {
    use super::escape_controls;

    #[test]
    fn control_and_bidi_characters_are_escaped() {
        assert_eq!(escape_controls("a\u{0}b\u{202e}c\n\td".into()), "a\\u{0}b\\u{202e}c\n\td");
        assert_eq!(escape_controls("plain `name`".into()), "plain `name`");
        assert_eq!(escape_controls("\u{1b}[31m".into()), "\\u{1b}[31m");
    }
}
