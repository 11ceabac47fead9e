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

/// `flame.rtsl:65`: where a generated line comes from, for comments.
pub(crate) fn source_place(sources: &dyn SourceLines, span: Span) -> String {
    let line = sources.line(span);
    let path = sources.path(span.file);
    let file = std::path::Path::new(&path).file_name().map_or_else(String::new, |f| f.to_string_lossy().into_owned());
    format!("{file}:{line}")
}
