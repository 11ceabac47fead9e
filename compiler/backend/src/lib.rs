//! Back ends: WGSL (for wgpu) and GLSL 4.50 (Vulkan), from one emitter over
//! the [`plan`] of a stage [`crate::ir::Program`]. Stages come from the IR
//! as the frequency table gave them; the emitters never recompute them.

pub mod arb;
mod artifact;
mod emit;
pub mod interface;
pub mod nv;
pub mod plan;

pub use artifact::{artifacts, Artifact};
pub use emit::{emit, Target};

/// `flame.rtsl:65`: where a generated line comes from, for comments.
pub(crate) fn source_place(sources: &crate::SourceMap, span: crate::Span) -> String {
    let (line, _) = sources.line_col(span);
    let file = sources.get(span.file).path.file_name().map_or_else(String::new, |f| f.to_string_lossy().into_owned());
    format!("{file}:{line}")
}
