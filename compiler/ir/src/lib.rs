//! The middle of the RTSL compiler: the stage IR of a bound shader and
//! everything that gives it meaning without a front end.
//!
//! * [`types`], [`ops`]: value types, frequencies (stages) and operators.
//! * [`builtin`], [`predefined`]: the one table of built-in functions and of
//!   predefined variables, each generating its enum.
//! * [`numerics`]: the reference semantics of every value operation (f64,
//!   f32, f16), texture sampling.
//! * [`program`]: the IR itself; [`validate`] checks its invariants;
//!   [`eval`] runs it on the CPU; [`text`] prints it.
//!
//! This crate depends on nothing: no parser, no serialisation and no
//! diagnostic type (lowering and the back ends report their own errors).

pub mod builtin;
pub mod eval;
pub mod numerics;
pub mod ops;
pub mod predefined;
pub mod program;
pub mod range;
pub mod span;
pub mod text;
pub mod types;
pub mod validate;

pub use builtin::Builtin;
pub use ops::{BinaryOp, Level, UnaryOp};
pub use predefined::Predefined;
pub use program::{Bits, Handle, Input, Light, Node, Op, ParamInfo, Program};
pub use span::{FileId, SourceLines, Span};
pub use types::Type;
