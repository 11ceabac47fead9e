//! The one table of built-in functions: signatures, frequency behaviour and
//! a one-line doc each. Later phases (interpreter, cost) key on the name.

use std::sync::OnceLock;

use crate::types::Type;

/// How a built-in's result frequency follows from its arguments.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum FreqRule {
    /// The highest frequency of the arguments.
    Join,
    /// Always per fragment (texture lookups, screen position, derivatives).
    Fragment,
    /// `integrate`: argument must be perlight; result is not.
    Integrate,
}

/// Texture dimension of a lookup, for the texref consistency check.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum TexDim {
    D2,
    D3,
    Cube,
}

impl TexDim {
    pub fn name(self) -> &'static str {
        match self {
            TexDim::D2 => "2D",
            TexDim::D3 => "3D",
            TexDim::Cube => "cube",
        }
    }
}

#[derive(Debug)]
pub struct Builtin {
    pub name: &'static str,
    /// Signatures in the notation `(floatN, floatN|float) -> floatN`:
    /// `floatN` binds one size for the call, `floatN|float` also accepts a
    /// scalar (broadcast), `T` is any type, `matrixN` is matrix3 or matrix4.
    pub sigs: &'static [&'static str],
    pub freq: FreqRule,
    pub tex: Option<TexDim>,
    pub doc: &'static str,
}

macro_rules! b {
    ($name:literal, [$($sig:literal),*], $freq:ident, $tex:expr, $doc:literal) => {
        Builtin { name: $name, sigs: &[$($sig),*], freq: FreqRule::$freq, tex: $tex, doc: $doc }
    };
}

pub static BUILTINS: &[Builtin] = &[
    b!(
        "texture",
        ["(texref, float2) -> float4", "(texref, float3) -> float4", "(texref, float4) -> float4"],
        Fragment,
        Some(TexDim::D2),
        "2D texture lookup at (s, t); a float4 coordinate is divided by q. Always a fragment value."
    ),
    b!(
        "texture3d",
        ["(texref, float3) -> float4", "(texref, float4) -> float4"],
        Fragment,
        Some(TexDim::D3),
        "3D texture lookup at (s, t, r). Always a fragment value."
    ),
    b!(
        "texturecube",
        ["(texref, float3) -> float4"],
        Fragment,
        Some(TexDim::Cube),
        "Cube-map lookup in direction (x, y, z). Always a fragment value."
    ),
    b!(
        "xyz_screen",
        ["() -> float4"],
        Fragment,
        None,
        "Window position {x, y, depth, 1} of the fragment: pixels, origin lower-left, depth in [0, 1]."
    ),
    b!("ddx", ["(floatN) -> floatN"], Fragment, None, "Screen-space derivative along x."),
    b!("ddy", ["(floatN) -> floatN"], Fragment, None, "Screen-space derivative along y."),
    b!(
        "integrate",
        ["(T) -> T"],
        Integrate,
        None,
        "Sum of a perlight value over all bound lights; the result is not perlight."
    ),
    b!("normalize", ["(floatN) -> floatN"], Join, None, "The vector scaled to unit length."),
    b!("dot", ["(floatN, floatN) -> float"], Join, None, "Dot product."),
    b!("cross", ["(float3, float3) -> float3"], Join, None, "Cross product."),
    b!("length", ["(floatN) -> float"], Join, None, "Euclidean length."),
    b!("distance", ["(floatN, floatN) -> float"], Join, None, "Distance between two points."),
    b!("min", ["(floatN|float, floatN|float) -> floatN"], Join, None, "Component-wise minimum."),
    b!("max", ["(floatN|float, floatN|float) -> floatN"], Join, None, "Component-wise maximum."),
    b!(
        "clamp",
        ["(floatN, floatN|float, floatN|float) -> floatN"],
        Join,
        None,
        "clamp(x, lo, hi): x limited to [lo, hi], component-wise."
    ),
    b!("clamp01", ["(floatN) -> floatN"], Join, None, "x limited to [0, 1], component-wise."),
    b!(
        "lerp",
        ["(floatN|float, floatN|float, floatN|float) -> floatN"],
        Join,
        None,
        "lerp(a, b, t) = a + t * (b - a), component-wise."
    ),
    b!("abs", ["(floatN) -> floatN"], Join, None, "Absolute value, component-wise."),
    b!("floor", ["(floatN) -> floatN"], Join, None, "Largest whole number not above x, component-wise."),
    b!("frac", ["(floatN) -> floatN"], Join, None, "x - floor(x), component-wise."),
    b!("sqrt", ["(floatN) -> floatN"], Join, None, "Square root, component-wise."),
    b!("rsqrt", ["(floatN) -> floatN"], Join, None, "1 / sqrt(x), component-wise."),
    b!("rcp", ["(floatN) -> floatN"], Join, None, "1 / x, component-wise."),
    b!("pow", ["(floatN, floatN|float) -> floatN"], Join, None, "x raised to the power y, component-wise."),
    b!("exp2", ["(floatN) -> floatN"], Join, None, "2 raised to the power x, component-wise."),
    b!("log2", ["(floatN) -> floatN"], Join, None, "Base-2 logarithm, component-wise."),
    b!("sin", ["(floatN) -> floatN"], Join, None, "Sine (radians), component-wise."),
    b!("cos", ["(floatN) -> floatN"], Join, None, "Cosine (radians), component-wise."),
    b!(
        "select",
        ["(bool, T, T) -> T"],
        Join,
        None,
        "select(c, a, b): a where c is true, else b; both arms are evaluated."
    ),
    b!("rgb", ["(float4) -> float3", "(float3) -> float3"], Join, None, "The first three components."),
    b!("alpha", ["(float4) -> float"], Join, None, "The fourth component."),
    b!("invert", ["(matrixN) -> matrixN"], Join, None, "Matrix inverse; cheapest at primitive-group frequency."),
    b!("transpose", ["(matrixN) -> matrixN"], Join, None, "Matrix transpose."),
    b!("affine", ["(matrix4) -> matrix3"], Join, None, "The upper-left 3x3 of a matrix4."),
];

impl Builtin {
    /// The built-in's exact reference semantics: f64 (or each operation
    /// rounded to f32 or f16), with the edge cases GPUs leave undefined
    /// decided and documented in docs/numerics.md (one row per built-in,
    /// enforced by a test). The CPU interpreter and constant folding use it.
    pub fn evaluate(
        &self,
        args: &[crate::interp::value::Value],
        precision: crate::interp::Precision,
        textures: &dyn crate::interp::texture::TextureSource,
        frag: &crate::interp::eval::FragmentInputs,
    ) -> Result<crate::interp::value::Value, crate::interp::EvalError> {
        crate::interp::eval::call(self.name, args, precision, textures, frag)
    }
}

pub fn lookup(name: &str) -> Option<&'static Builtin> {
    BUILTINS.iter().find(|b| b.name == name)
}

/// One parameter or result of a parsed signature.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Pat {
    Exact(Type),
    FloatN,
    FloatNOrScalar,
    Any,
    MatrixN,
}

#[derive(Clone, Debug)]
pub struct Signature {
    pub params: Vec<Pat>,
    pub ret: Pat,
    pub text: &'static str,
}

fn parse_pat(s: &str) -> Pat {
    match s.trim() {
        "floatN" => Pat::FloatN,
        "floatN|float" => Pat::FloatNOrScalar,
        "T" => Pat::Any,
        "matrixN" => Pat::MatrixN,
        t => Pat::Exact(Type::from_keyword(t).expect("built-in table uses known type names")),
    }
}

fn parse_sig(text: &'static str) -> Signature {
    let (params, ret) = text.split_once("->").expect("built-in signature has ->");
    let params = params.trim().trim_start_matches('(').trim_end_matches(')');
    let params = if params.trim().is_empty() { Vec::new() } else { params.split(',').map(parse_pat).collect() };
    Signature { params, ret: parse_pat(ret), text }
}

/// Parsed signatures of every built-in, index-aligned with [`BUILTINS`].
pub fn signatures(b: &Builtin) -> &'static [Signature] {
    static ALL: OnceLock<Vec<Vec<Signature>>> = OnceLock::new();
    let all = ALL.get_or_init(|| BUILTINS.iter().map(|b| b.sigs.iter().map(|s| parse_sig(s)).collect()).collect());
    let idx = BUILTINS.iter().position(|x| std::ptr::eq(x, b)).unwrap_or(0);
    &all[idx]
}

/// The result type when `args` match `sig`.
pub fn match_signature(sig: &Signature, args: &[Type]) -> Option<Type> {
    if sig.params.len() != args.len() {
        return None;
    }
    let mut n: Option<u8> = None;
    let mut t: Option<Type> = None;
    let mut m: Option<Type> = None;
    for (p, &a) in sig.params.iter().zip(args) {
        if a.is_error() {
            continue;
        }
        match *p {
            Pat::Exact(ty) => {
                if !a.assignable_to(ty) {
                    return None;
                }
            }
            Pat::FloatN | Pat::FloatNOrScalar => {
                let size = a.float_size()?;
                if *p == Pat::FloatNOrScalar && size == 1 {
                    continue;
                }
                match n {
                    Some(k) if k != size => return None,
                    _ => n = Some(size),
                }
            }
            Pat::Any => match t {
                Some(k) if !a.assignable_to(k) => return None,
                Some(_) => {}
                None => t = Some(a.arith()),
            },
            Pat::MatrixN => {
                a.matrix_size()?;
                match m {
                    Some(k) if k != a => return None,
                    _ => m = Some(a),
                }
            }
        }
    }
    Some(match sig.ret {
        Pat::Exact(ty) => ty,
        Pat::FloatN | Pat::FloatNOrScalar => Type::Float(n.unwrap_or(1)),
        Pat::Any => t.unwrap_or(Type::Error),
        Pat::MatrixN => m.unwrap_or(Type::Error),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_signature_parses() {
        for b in BUILTINS {
            assert_eq!(signatures(b).len(), b.sigs.len(), "{}", b.name);
        }
    }

    #[test]
    fn scalar_broadcast_and_size_binding() {
        let clamp = &signatures(lookup("clamp").unwrap())[0];
        assert_eq!(match_signature(clamp, &[Type::Float(3), Type::Float(1), Type::Float(1)]), Some(Type::Float(3)));
        assert_eq!(match_signature(clamp, &[Type::Float(3), Type::Float(4), Type::Float(1)]), None);
        let dot = &signatures(lookup("dot").unwrap())[0];
        assert_eq!(match_signature(dot, &[Type::Float(3), Type::Float(3)]), Some(Type::Float(1)));
        assert_eq!(match_signature(dot, &[Type::Float(3), Type::Float(1)]), None);
        let select = &signatures(lookup("select").unwrap())[0];
        assert_eq!(match_signature(select, &[Type::Bool, Type::Float(3), Type::Float(3)]), Some(Type::Float(3)));
        assert_eq!(match_signature(select, &[Type::Float(1), Type::Float(3), Type::Float(3)]), None);
        let inv = &signatures(lookup("invert").unwrap())[0];
        assert_eq!(match_signature(inv, &[Type::Matrix3]), Some(Type::Matrix3));
        assert_eq!(match_signature(inv, &[Type::Float(3)]), None);
    }
}
