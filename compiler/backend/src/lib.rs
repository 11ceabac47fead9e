//! The back ends of the RTSL compiler, over the stage IR of `rtsl-ir`.
//!
//! * [`plan`]: what a program needs (attributes, uniforms with std140
//!   offsets, textures, interpolants) and each stage's live nodes.
//! * [`emit`](emit()): WGSL (for wgpu) and GLSL 4.50 from one emitter;
//!   [`arb`]: `!!ARBvp1.0`/`!!ARBfp1.0`; [`nv`]: `!!VP2.0`/`!!FP1.0` over
//!   ARB's instruction selection, and a checker of NV programs.
//! * [`interface`]: the `rtsl.interface/1` JSON; [`artifacts`]: each
//!   target's files, assembly annotated with its source lines.
//! * [`cost`]: per-stage counts against the hardware profiles
//!   (`profiles/*.toml`): the emitted programs' counts where a back end
//!   exists, an estimate over the IR otherwise, attributed to source spans.
//!
//! Stages come from the IR; nothing here recomputes them. Every back end
//! matches [`rtsl_ir::Builtin`] exhaustively, and reports what it cannot
//! emit as an [`Error`].

pub mod arb;
mod artifact;
pub mod cost;
mod emit;
mod error;
pub mod interface;
pub mod nv;
mod peephole;
pub mod plan;

pub use artifact::{artifacts, Artifact};
pub use emit::{emit, Target};
pub use error::{Error, ErrorKind};

use rtsl_ir::{SourceLines, Span};

/// `flame.rtsl:65`: where a generated line comes from, for comments; the
/// file name of the last file asked for kept (one per generated line).
pub(crate) struct Places<'a> {
    sources: &'a dyn SourceLines,
    last: std::cell::RefCell<Option<(rtsl_ir::FileId, String)>>,
}

impl<'a> Places<'a> {
    pub(crate) fn new(sources: &'a dyn SourceLines) -> Places<'a> {
        Places { sources, last: std::cell::RefCell::new(None) }
    }

    pub(crate) fn of(&self, span: Span) -> String {
        let line = self.sources.line(span);
        let mut last = self.last.borrow_mut();
        if last.as_ref().is_none_or(|(f, _)| *f != span.file) {
            let path = self.sources.path(span.file);
            let file =
                std::path::Path::new(&path).file_name().map_or_else(String::new, |f| f.to_string_lossy().into_owned());
            *last = Some((span.file, file));
        }
        let file = last.as_ref().map_or("", |(_, f)| f.as_str());
        format!("{file}:{line}")
    }
}
