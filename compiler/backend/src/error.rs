//! Why a back end could not emit a program: the program needs what the
//! target cannot express or hold (the user's to change: another profile, a
//! value moved to another stage), or an invariant of the IR or the plan was
//! broken (a compiler bug).

use rtsl_ir::{Level, Span};

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// An operation, value or register the target lacks.
    Unsupported,
    /// More instructions, temporaries or registers than the target holds.
    OverLimit,
    /// A broken invariant of the compiler.
    Internal,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Error {
    pub kind: ErrorKind,
    pub message: String,
    /// The shader and stage (and target, where it is not the default) the
    /// error arose in, once known: `flame (fragment program, ARB)`.
    pub context: Option<String>,
    /// The source of the IR node being compiled, once known.
    pub span: Option<Span>,
}

impl Error {
    pub fn unsupported(message: impl Into<String>) -> Error {
        Error { kind: ErrorKind::Unsupported, message: message.into(), context: None, span: None }
    }
    pub fn over_limit(message: impl Into<String>) -> Error {
        Error { kind: ErrorKind::OverLimit, message: message.into(), context: None, span: None }
    }
    pub fn internal(message: impl Into<String>) -> Error {
        Error { kind: ErrorKind::Internal, message: message.into(), context: None, span: None }
    }
    /// The error as raised in `shader`'s `stage` program for `target`.
    pub fn in_stage(mut self, shader: &str, stage: Level, target: &str) -> Error {
        if self.context.is_none() {
            self.context = Some(format!("{shader} ({} program, {target})", stage.as_str()));
        }
        self
    }
    /// The error as raised computing the node at `span` (kept if known).
    pub fn at(mut self, span: Span) -> Error {
        self.span = self.span.or(Some(span));
        self
    }
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if let Some(c) = &self.context {
            write!(f, "{c}: ")?;
        }
        if self.kind == ErrorKind::Internal {
            f.write_str("internal: ")?;
        }
        f.write_str(&self.message)
    }
}

impl std::error::Error for Error {}
