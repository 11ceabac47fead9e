//! The stage IR: one arena of nodes for a bound shader, each tagged with
//! the frequency (stage) it runs at. Built by the compiler's lowering from
//! the AST and the frequency table; read by the back ends, the cost model
//! and the interpreter. [`crate::validate`] states and checks its invariants.
//!
//! Nodes are hash-consed while building (common-subexpression elimination
//! for free), constants are folded as they are made, and the back ends only
//! walk what the outputs reach (dead-code elimination).

use crate::builtin::Builtin;
use crate::ops::{BinaryOp, Level, UnaryOp};
use crate::predefined::Predefined;
use crate::span::Span;
use crate::types::Type;

#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Handle(pub u32);

/// A value the program reads from outside.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Input {
    /// A surface-shader parameter: a uniform (primitive group), a vertex
    /// attribute (vertex) or a texture (texref).
    Param { index: usize, name: String },
    /// A predefined variable of the geometry API (`__position`,
    /// `__modelview`...; [`Predefined::is_api_input`]).
    Predefined(Predefined),
    /// Eye-space position of bound light `light` (a uniform).
    LightPosition(usize),
    /// A parameter of bound light `light` (a uniform with an initial value).
    LightParam { light: usize, index: usize, name: String },
    /// Viewport size in pixels `{width, height, 0, 0}`, for `xyz_screen`.
    Viewport,
    /// A parameter of the bound deformation shader.
    DeformParam { index: usize, name: String },
}

/// A float constant's bits (so nodes can be hashed).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub struct Bits(pub u64);

impl Bits {
    pub fn get(self) -> f64 {
        f64::from_bits(self.0)
    }
}

#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Op {
    /// Float scalar, vector, or matrix (rows, row-major).
    Const(Vec<Bits>),
    Bool(bool),
    Input(Input),
    Unary(UnaryOp, Handle),
    Binary(BinaryOp, Handle, Handle),
    /// Component `i` of a vector, or row `i` of a matrix.
    Index(Handle, u8),
    /// Float components concatenated into a vector.
    Construct(Vec<Handle>),
    /// A matrix from its rows.
    Rows(Vec<Handle>),
    /// A built-in function (never `integrate`: lights are expanded).
    Call(Builtin, Vec<Handle>),
    /// The same value at a higher frequency: from vertex to fragment it is
    /// an interpolant, from host to the GPU a uniform.
    Promote(Handle),
}

#[derive(Clone, Debug)]
pub struct Node {
    pub op: Op,
    pub ty: Type,
    pub stage: Level,
    pub span: Span,
    /// The source name of the variable this value was first stored in.
    pub name: Option<String>,
}

/// A shader parameter as the program sees it: name, type, stage.
pub type ParamInfo = (String, Type, Level);

/// One bound light of the program.
#[derive(Clone, Debug)]
pub struct Light {
    /// The light shader's name (`default_light` for the built-in headlight).
    pub shader: String,
    pub position: [f64; 4],
    /// Parameter name, type and initial value.
    pub params: Vec<(String, Type, Vec<f64>)>,
}

#[derive(Clone, Debug)]
pub struct Program {
    pub shader: String,
    pub nodes: Vec<Node>,
    /// The fragment colour.
    pub color: Handle,
    /// The clip-space position (vertex stage).
    pub position: Handle,
    pub lights: Vec<Light>,
    /// Surface-shader parameters: name, type and stage (as the table says).
    pub params: Vec<ParamInfo>,
    /// The bound deformation shader's name and parameters, if any.
    pub deformation: Option<(String, Vec<ParamInfo>)>,
    /// Nodes the lighting context's formulas made (`E`, `L`, `H`, `N`...):
    /// their degenerate cases (a light at the point, opposite the eye)
    /// belong to the language's definitions, not to the shader, so range
    /// analysis reports no hazard at them.
    pub context: Vec<Handle>,
}

impl Program {
    pub fn node(&self, h: Handle) -> &Node {
        &self.nodes[h.0 as usize]
    }

    pub fn operands(&self, h: Handle) -> Vec<Handle> {
        match &self.node(h).op {
            Op::Const(_) | Op::Bool(_) | Op::Input(_) => Vec::new(),
            Op::Unary(_, a) | Op::Index(a, _) | Op::Promote(a) => vec![*a],
            Op::Binary(_, a, b) => vec![*a, *b],
            Op::Construct(v) | Op::Rows(v) | Op::Call(_, v) => v.clone(),
        }
    }

    /// Nodes the outputs depend on, in arena (topological) order.
    pub fn live(&self) -> Vec<bool> {
        let mut live = vec![false; self.nodes.len()];
        let mut stack = vec![self.color, self.position];
        while let Some(h) = stack.pop() {
            if std::mem::replace(&mut live[h.0 as usize], true) {
                continue;
            }
            stack.extend(self.operands(h));
        }
        live
    }
}
