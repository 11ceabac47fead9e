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
