//! The invariants of a [`Program`], checked: lowering runs this in debug
//! builds and the tests run it on every program they build, so a pass that
//! breaks one is caught where it happens rather than as wrong output.
//!
//! 1. **Order**: every operand is an earlier node (the arena is a
//!    topological order; evaluators and back ends walk it once).
//! 2. **Stages**: a node runs no earlier than its operands; `Promote` raises
//!    the stage; fragment-only built-ins (texture lookups, `xyz_screen`,
//!    derivatives) run per fragment; the position is no later than the
//!    vertex stage.
//! 3. **Types**: each node's type follows from its operands by the
//!    language's rules (operators, built-in signatures, indexing,
//!    construction), and constants have as many components as their type.
//! 4. **Inputs**: predefined inputs are those the geometry API supplies;
//!    `integrate` never appears (lowering expands it over the lights).

use crate::builtin::{Builtin, FreqRule};
use crate::ops::{Level, UnaryOp};
use crate::program::{Handle, Input, Op, Program};
use crate::types::{binary_result, Type};

/// A broken invariant: the node and what is wrong with it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Invalid {
    pub node: Handle,
    pub what: String,
}

impl std::fmt::Display for Invalid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "%{}: {}", self.node.0, self.what)
    }
}

impl std::error::Error for Invalid {}

fn components(ty: Type) -> Option<usize> {
    match ty {
        Type::Matrix3 => Some(9),
        Type::Matrix4 => Some(16),
        Type::Bool => Some(1),
        t => t.float_size().map(usize::from),
    }
}

/// Checks every node of `p` (dead ones too: they must be well formed for
/// any later pass that revives them).
pub fn validate(p: &Program) -> Result<(), Invalid> {
    let n = p.nodes.len() as u32;
    for root in [p.color, p.position] {
        if root.0 >= n {
            return Err(Invalid { node: root, what: "output is not a node".into() });
        }
    }
    for (i, node) in p.nodes.iter().enumerate() {
        let h = Handle(i as u32);
        let bad = |what: String| Err(Invalid { node: h, what });
        let ops = p.operands(h);
        if let Some(o) = ops.iter().find(|o| o.0 >= h.0) {
            return bad(format!("operand %{} is not an earlier node", o.0));
        }
        let ty = |o: Handle| p.node(o).ty;
        if let Some(o) = ops.iter().find(|&&o| p.node(o).stage > node.stage) {
            return bad(format!(
                "runs at {} but operand %{} runs later, at {}",
                node.stage.as_str(),
                o.0,
                p.node(*o).stage.as_str()
            ));
        }
        let expect = match &node.op {
            Op::Const(v) => {
                if components(node.ty) != Some(v.len()) {
                    return bad(format!("a {} constant with {} components", node.ty, v.len()));
                }
                None
            }
            Op::Bool(_) => Some(Type::Bool),
            Op::Input(Input::Predefined(pre)) => {
                if !pre.is_api_input() {
                    return bad(format!("`{}` is derived, not a program input", pre.name()));
                }
                Some(pre.def().ty)
            }
            Op::Input(_) => None,
            Op::Unary(UnaryOp::Neg, a) => Some(ty(*a).arith()),
            Op::Unary(UnaryOp::Not, _) => Some(Type::Bool),
            Op::Binary(op, a, b) => match binary_result(*op, ty(*a), ty(*b)) {
                Some(t) => Some(t),
                None => return bad(format!("`{}` does not apply to {} and {}", op.as_str(), ty(*a), ty(*b))),
            },
            Op::Index(a, k) => {
                let base = ty(*a);
                match (base.float_size(), base.matrix_size()) {
                    (Some(size), _) if *k < size => Some(Type::Float(1)),
                    (_, Some(size)) if *k < size => Some(Type::Float(size)),
                    _ => return bad(format!("index {k} out of range of {base}")),
                }
            }
            Op::Construct(v) => {
                let total: Option<usize> = v.iter().map(|&o| ty(o).float_size().map(usize::from)).sum();
                match total {
                    Some(k @ 1..=4) => Some(Type::Float(k as u8)),
                    _ => return bad(format!("a vector of {} elements", v.len())),
                }
            }
            Op::Rows(v) => match v.len() {
                3 if v.iter().all(|&o| ty(o).float_size() == Some(3)) => Some(Type::Matrix3),
                4 if v.iter().all(|&o| ty(o).float_size() == Some(4)) => Some(Type::Matrix4),
                _ => return bad(format!("a matrix of {} rows", v.len())),
            },
            Op::Call(Builtin::Integrate, _) => return bad("`integrate` left unexpanded".into()),
            Op::Call(b, args) => {
                if b.freq() == FreqRule::Fragment && node.stage != Level::Fragment {
                    return bad(format!("`{b}` runs at {}, not per fragment", node.stage.as_str()));
                }
                let tys: Vec<Type> = args.iter().map(|&o| ty(o)).collect();
                match b.result(&tys) {
                    Some(t) => Some(t),
                    None => {
                        let list: Vec<&str> = tys.iter().map(|t| t.name()).collect();
                        return bad(format!("no signature of `{b}` takes ({})", list.join(", ")));
                    }
                }
            }
            Op::Promote(a) => {
                if p.node(*a).stage >= node.stage {
                    return bad(format!("promotes %{} to its own stage {}", a.0, node.stage.as_str()));
                }
                Some(ty(*a).arith())
            }
        };
        if let Some(t) = expect {
            if t.arith() != node.ty.arith() {
                return bad(format!("has type {} but computes a {t}", node.ty));
            }
        }
    }
    if p.node(p.position).stage > Level::Vertex {
        return Err(Invalid { node: p.position, what: "the position is computed after the vertex stage".into() });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ops::BinaryOp;
    use crate::program::{Bits, Node};
    use crate::span::Span;

    fn node(op: Op, ty: Type, stage: Level) -> Node {
        Node { op, ty, stage, span: Span::default(), name: None }
    }

    fn program(nodes: Vec<Node>) -> Program {
        let last = Handle(nodes.len() as u32 - 1);
        Program {
            shader: "s".into(),
            nodes,
            color: last,
            position: Handle(0),
            lights: Vec::new(),
            params: Vec::new(),
            deformation: None,
            context: Vec::new(),
        }
    }

    fn pos() -> Node {
        node(Op::Input(Input::Predefined(crate::Predefined::ApiPosition)), Type::Float(4), Level::Vertex)
    }

    #[test]
    fn a_well_formed_program_passes() {
        let p = program(vec![
            pos(),
            node(Op::Promote(Handle(0)), Type::Float(4), Level::Fragment),
            node(Op::Call(Builtin::Normalize, vec![Handle(1)]), Type::Float(4), Level::Fragment),
        ]);
        assert_eq!(validate(&p), Ok(()));
    }

    #[test]
    fn each_broken_invariant_is_named() {
        let cases: Vec<(Vec<Node>, &str)> = vec![
            (vec![pos(), node(Op::Promote(Handle(1)), Type::Float(4), Level::Fragment)], "not an earlier node"),
            (vec![pos(), node(Op::Unary(UnaryOp::Neg, Handle(0)), Type::Float(4), Level::Constant)], "runs later"),
            (
                vec![pos(), node(Op::Call(Builtin::Ddx, vec![Handle(0)]), Type::Float(4), Level::Vertex)],
                "not per fragment",
            ),
            (vec![pos(), node(Op::Call(Builtin::Dot, vec![Handle(0)]), Type::Float(1), Level::Vertex)], "signature"),
            (vec![pos(), node(Op::Index(Handle(0), 4), Type::Float(1), Level::Vertex)], "out of range"),
            (vec![pos(), node(Op::Const(vec![Bits(0), Bits(0)]), Type::Float(3), Level::Constant)], "2 components"),
            (
                vec![pos(), node(Op::Binary(BinaryOp::Add, Handle(0), Handle(0)), Type::Float(3), Level::Vertex)],
                "computes a float4",
            ),
            (
                vec![pos(), node(Op::Input(Input::Predefined(crate::Predefined::N)), Type::Float(3), Level::Vertex)],
                "derived",
            ),
            (
                vec![pos(), node(Op::Call(Builtin::Integrate, vec![Handle(0)]), Type::Float(4), Level::Vertex)],
                "unexpanded",
            ),
            (vec![pos(), node(Op::Promote(Handle(0)), Type::Float(4), Level::Vertex)], "its own stage"),
        ];
        for (nodes, want) in cases {
            let e = validate(&program(nodes)).expect_err(want);
            assert!(e.to_string().contains(want), "{e} should say {want:?}");
        }
    }
}
