//! Value types and the typing rules of operators and constructors.

use crate::ops::BinaryOp;

#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum Type {
    /// `float` (n = 1) to `float4`.
    Float(u8),
    /// `clampf`, `clampf3`, `clampf4`: floats clamped to [0, 1].
    Clampf(u8),
    Bool,
    Matrix3,
    Matrix4,
    Texref,
    /// The type of an erroneous expression; accepted everywhere so that one
    /// mistake is reported once.
    Error,
}

impl Type {
    pub fn from_keyword(s: &str) -> Option<Type> {
        Some(match s {
            "float" | "float1" => Type::Float(1),
            "float2" => Type::Float(2),
            "float3" => Type::Float(3),
            "float4" => Type::Float(4),
            "clampf" => Type::Clampf(1),
            "clampf3" => Type::Clampf(3),
            "clampf4" => Type::Clampf(4),
            "bool" => Type::Bool,
            "matrix3" => Type::Matrix3,
            "matrix4" => Type::Matrix4,
            "texref" => Type::Texref,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            Type::Float(1) => "float",
            Type::Float(2) => "float2",
            Type::Float(3) => "float3",
            Type::Float(4) => "float4",
            Type::Float(_) => "float?",
            Type::Clampf(1) => "clampf",
            Type::Clampf(3) => "clampf3",
            Type::Clampf(4) => "clampf4",
            Type::Clampf(_) => "clampf?",
            Type::Bool => "bool",
            Type::Matrix3 => "matrix3",
            Type::Matrix4 => "matrix4",
            Type::Texref => "texref",
            Type::Error => "{error}",
        }
    }

    /// Components of a float-like value (clampf counts as float).
    pub fn float_size(self) -> Option<u8> {
        match self {
            Type::Float(n) | Type::Clampf(n) => Some(n),
            _ => None,
        }
    }

    pub fn is_error(self) -> bool {
        self == Type::Error
    }

    /// The arithmetic type: clampf computes as float.
    pub fn arith(self) -> Type {
        match self {
            Type::Clampf(n) => Type::Float(n),
            t => t,
        }
    }

    /// Can a value of type `self` be stored where `target` is declared?
    pub fn assignable_to(self, target: Type) -> bool {
        self.is_error() || target.is_error() || self.arith() == target.arith()
    }

    /// Matrix row count, if a matrix.
    pub fn matrix_size(self) -> Option<u8> {
        match self {
            Type::Matrix3 => Some(3),
            Type::Matrix4 => Some(4),
            _ => None,
        }
    }
}

impl std::fmt::Display for Type {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The result type of `lhs op rhs`, or `None` when the operator does not
/// accept these operands. Error operands give `Error`.
pub fn binary_result(op: BinaryOp, lhs: Type, rhs: Type) -> Option<Type> {
    use BinaryOp::*;
    if lhs.is_error() || rhs.is_error() {
        return Some(match op {
            Lt | Le | Gt | Ge | Eq | Ne | And | Or => Type::Bool,
            _ => Type::Error,
        });
    }
    let (l, r) = (lhs.arith(), rhs.arith());
    match op {
        Add | Sub | Mul | Div => {
            if let (Some(a), Some(b)) = (l.float_size(), r.float_size()) {
                return match (a, b) {
                    _ if a == b => Some(l),
                    (1, _) => Some(r),
                    (_, 1) => Some(l),
                    _ => None,
                };
            }
            match (l, r) {
                (m, Type::Float(n)) if op == Mul && m.matrix_size() == Some(n) => Some(Type::Float(n)),
                (m1, m2) if m1 == m2 && m1.matrix_size().is_some() && matches!(op, Mul | Add | Sub) => Some(m1),
                (m, Type::Float(1)) if m.matrix_size().is_some() && matches!(op, Mul | Div) => Some(m),
                (Type::Float(1), m) if m.matrix_size().is_some() && op == Mul => Some(m),
                _ => None,
            }
        }
        Lt | Le | Gt | Ge => (l == Type::Float(1) && r == Type::Float(1)).then_some(Type::Bool),
        Eq | Ne => ((l == Type::Float(1) || l == Type::Bool) && l == r).then_some(Type::Bool),
        And | Or => (l == Type::Bool && r == Type::Bool).then_some(Type::Bool),
    }
}
