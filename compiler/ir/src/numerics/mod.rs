//! Value-level semantics of RTSL for the CPU reference interpreter and the
//! host program: values, the three arithmetics, operators, every built-in
//! function and texture sampling. Independent of the IR: an evaluator
//! walks its own representation and calls into this module for each
//! operation.
//!
//! * [`value`]: [`Value`] (float vectors of 1–4 components, bool, matrix3
//!   and matrix4 stored by rows, texref), indexing, brace construction and
//!   `clampf` coercion.
//! * [`precision`]: [`Precision`] (`F64` reference, `F32`, `F16`) and the
//!   rounding rule: inputs rounded when they enter, each operation's result
//!   rounded once per component.
//! * [`functions`]: [`binary`] and [`unary`] operators and [`call`] for every
//!   [`crate::Builtin`], with the exact `f64` semantics
//!   of each, including the inputs GPUs leave undefined.
//! * [`texture`]: 2D, 3D and cube sampling matching wgpu/Vulkan.
//!
//! Nothing here panics on any input: type, arity, index and texture
//! mismatches are [`EvalError`]s. `docs/numerics.md` tabulates the
//! semantics and the reasons for each choice.

pub mod functions;
pub mod precision;
pub mod texture;
pub mod value;

pub use functions::{binary, call, integrate, unary, FragmentInputs};
pub use precision::{round, Precision};
pub use texture::{Filter, NoTextures, Sampler, Texture, TextureSource, Wrap};
pub use value::{coerce, construct, index, Matrix, Value, Vector};

use crate::builtin::{Builtin, TexDim};
use crate::types::Type;

/// Why an operation could not be evaluated. With a well-typed program only
/// the texture errors (a unit not bound, or bound to a texture of another
/// dimension) and [`EvalError::NoLights`] can occur.
#[derive(Clone, Debug, PartialEq)]
pub enum EvalError {
    /// A program input (or node) without a value.
    Unbound(String),
    /// No signature of the built-in accepts arguments of these types.
    Signature { builtin: Builtin, args: Vec<Type> },
    /// The operator does not apply to these operand types.
    Operator { op: &'static str, operands: Vec<Type> },
    /// A component index that is not a whole number in range (or a base
    /// that has no components).
    Index { base: Type, index: f64 },
    /// A brace constructor with elements that do not make a vector of 1–4
    /// components (or, with `rows`, 3 float3 or 4 float4 rows).
    Construct { elems: Vec<Type>, rows: bool },
    /// A value stored where a type it is not assignable to is declared.
    Coerce { from: Type, to: Type },
    /// No texture is bound to this unit.
    MissingTexture(u32),
    /// The texture has another dimension than the lookup.
    TextureDim { unit: Option<u32>, want: TexDim, have: TexDim },
    /// A texture whose fields are inconsistent.
    InvalidTexture(String),
    /// `call("integrate", &[])`: with no lights the result type is unknown;
    /// use [`integrate`] with the type.
    NoLights,
}

fn type_list(ts: &[Type]) -> String {
    ts.iter().map(|t| t.name()).collect::<Vec<_>>().join(", ")
}

impl std::fmt::Display for EvalError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EvalError::Unbound(what) => write!(f, "no value for {what}"),
            EvalError::Signature { builtin, args } => {
                write!(f, "no signature of `{builtin}` takes ({})", type_list(args))
            }
            EvalError::Operator { op, operands } => {
                write!(f, "cannot apply `{op}` to ({})", type_list(operands))
            }
            EvalError::Index { base, index } => write!(f, "cannot index `{base}` with {index}"),
            EvalError::Construct { elems, rows } => {
                let what = if *rows { "matrix" } else { "vector" };
                write!(f, "cannot construct a {what} from ({})", type_list(elems))
            }
            EvalError::Coerce { from, to } => write!(f, "a `{from}` cannot be stored as `{to}`"),
            EvalError::MissingTexture(u) => write!(f, "no texture is bound to unit {u}"),
            EvalError::TextureDim { unit, want, have } => {
                let unit = unit.map(|u| format!("texture unit {u}")).unwrap_or_else(|| "the texture".to_string());
                write!(f, "{unit} holds a {} texture, but this lookup needs a {} one", have.name(), want.name())
            }
            EvalError::InvalidTexture(why) => write!(f, "invalid texture: {why}"),
            EvalError::NoLights => f.write_str("integrate over no lights needs the result type"),
        }
    }
}

impl std::error::Error for EvalError {}
