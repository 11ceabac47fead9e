//! The one table of built-in functions: for each, its [`Builtin`] variant,
//! source name, signatures, frequency rule, texture dimension, cost class
//! and a one-line doc. The front end resolves names here; everything below
//! it (IR, interpreter, back ends, cost) works with the enum.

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

/// How the cost model counts a call (per-profile figures for `Alu` come from
/// the profile files, keyed by the built-in's name).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum CostClass {
    /// Swizzles and input reads: no instruction.
    Free,
    /// One texture instruction.
    Texture,
    /// ALU instructions: the profile's figure for the built-in, else its default.
    Alu,
    /// Expanded by lowering (`integrate`); never in a program.
    Expanded,
}

/// One row of the table.
#[derive(Debug)]
pub struct BuiltinDef {
    pub id: Builtin,
    pub name: &'static str,
    /// Signatures in the notation `(floatN, floatN|float) -> floatN`:
    /// `floatN` binds one size for the call, `floatN|float` also accepts a
    /// scalar (broadcast), `T` is any type but `texref` (a texture cannot be
    /// chosen at run time), `N` any float or matrix type (no `bool`, no
    /// `texref`: they cannot be summed), `matrixN` is matrix3 or matrix4.
    pub sigs: &'static [&'static str],
    pub freq: FreqRule,
    pub tex: Option<TexDim>,
    pub cost: CostClass,
    pub doc: &'static str,
}

/// Defines [`Builtin`] (one variant per row) and [`BUILTINS`] (the rows, in
/// variant order) from one list, so neither can miss an entry.
macro_rules! builtins {
    ($($variant:ident = $name:literal, [$($sig:literal),*], $freq:ident, $tex:ident $(($dim:ident))?, $cost:ident,
        $doc:literal;)*) => {
        /// A built-in function. Matched exhaustively by every consumer
        /// (interpreter, emitters, ARB, NV, cost): a new row is a compile
        /// error in each until it is handled.
        #[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Builtin {
            $($variant),*
        }

        /// The table, index-aligned with [`Builtin`]'s variants.
        pub static BUILTINS: &[BuiltinDef] = &[$(BuiltinDef {
            id: Builtin::$variant,
            name: $name,
            sigs: &[$($sig),*],
            freq: FreqRule::$freq,
            tex: $tex $((TexDim::$dim))?,
            cost: CostClass::$cost,
            doc: $doc,
        }),*];
    };
}

builtins! {
    Texture = "texture", ["(texref, float2) -> float4", "(texref, float3) -> float4", "(texref, float4) -> float4"], Fragment, Some(D2), Texture,
        "2D texture lookup at (s, t); a float4 coordinate is divided by q. Always a fragment value.";
    Texture3d = "texture3d", ["(texref, float3) -> float4", "(texref, float4) -> float4"], Fragment, Some(D3), Texture,
        "3D texture lookup at (s, t, r). Always a fragment value.";
    TextureCube = "texturecube", ["(texref, float3) -> float4"], Fragment, Some(Cube), Texture,
        "Cube-map lookup in direction (x, y, z). Always a fragment value.";
    XyzScreen = "xyz_screen", ["() -> float4"], Fragment, None, Free,
        "Window position {x, y, depth, 1} of the fragment: pixels, origin lower-left, depth in [0, 1].";
    Ddx = "ddx", ["(floatN) -> floatN"], Fragment, None, Alu,
        "Screen-space derivative along x, rightwards.";
    Ddy = "ddy", ["(floatN) -> floatN"], Fragment, None, Alu,
        "Screen-space derivative along y, upwards (the lower-left origin of `xyz_screen`).";
    Integrate = "integrate", ["(N) -> N"], Integrate, None, Expanded,
        "Sum of a perlight value over all bound lights; the result is not perlight.";
    Normalize = "normalize", ["(floatN) -> floatN"], Join, None, Alu,
        "The vector scaled to unit length.";
    Dot = "dot", ["(floatN, floatN) -> float"], Join, None, Alu,
        "Dot product.";
    Cross = "cross", ["(float3, float3) -> float3"], Join, None, Alu,
        "Cross product.";
    Length = "length", ["(floatN) -> float"], Join, None, Alu,
        "Euclidean length.";
    Distance = "distance", ["(floatN, floatN) -> float"], Join, None, Alu,
        "Distance between two points.";
    Min = "min", ["(floatN|float, floatN|float) -> floatN"], Join, None, Alu,
        "Component-wise minimum.";
    Max = "max", ["(floatN|float, floatN|float) -> floatN"], Join, None, Alu,
        "Component-wise maximum.";
    Clamp = "clamp", ["(floatN, floatN|float, floatN|float) -> floatN"], Join, None, Alu,
        "clamp(x, lo, hi): x limited to [lo, hi], component-wise.";
    Clamp01 = "clamp01", ["(floatN) -> floatN"], Join, None, Alu,
        "x limited to [0, 1], component-wise.";
    Lerp = "lerp", ["(floatN|float, floatN|float, floatN|float) -> floatN"], Join, None, Alu,
        "lerp(a, b, t) = a + t * (b - a), component-wise.";
    Abs = "abs", ["(floatN) -> floatN"], Join, None, Alu,
        "Absolute value, component-wise.";
    Floor = "floor", ["(floatN) -> floatN"], Join, None, Alu,
        "Largest whole number not above x, component-wise.";
    Frac = "frac", ["(floatN) -> floatN"], Join, None, Alu,
        "x - floor(x), component-wise.";
    Sqrt = "sqrt", ["(floatN) -> floatN"], Join, None, Alu,
        "Square root, component-wise.";
    Rsqrt = "rsqrt", ["(floatN) -> floatN"], Join, None, Alu,
        "1 / sqrt(x), component-wise.";
    Rcp = "rcp", ["(floatN) -> floatN"], Join, None, Alu,
        "1 / x, component-wise.";
    Pow = "pow", ["(floatN, floatN|float) -> floatN"], Join, None, Alu,
        "x raised to the power y, component-wise.";
    Exp2 = "exp2", ["(floatN) -> floatN"], Join, None, Alu,
        "2 raised to the power x, component-wise.";
    Log2 = "log2", ["(floatN) -> floatN"], Join, None, Alu,
        "Base-2 logarithm, component-wise.";
    Sin = "sin", ["(floatN) -> floatN"], Join, None, Alu,
        "Sine (radians), component-wise.";
    Cos = "cos", ["(floatN) -> floatN"], Join, None, Alu,
        "Cosine (radians), component-wise.";
    Select = "select", ["(bool, T, T) -> T"], Join, None, Alu,
        "select(c, a, b): a where c is true, else b; both arms are evaluated.";
    Rgb = "rgb", ["(float4) -> float3", "(float3) -> float3"], Join, None, Free,
        "The first three components.";
    Alpha = "alpha", ["(float4) -> float"], Join, None, Free,
        "The fourth component.";
    Invert = "invert", ["(matrixN) -> matrixN"], Join, None, Alu,
        "Matrix inverse; cheapest at primitive-group frequency.";
    Transpose = "transpose", ["(matrixN) -> matrixN"], Join, None, Alu,
        "Matrix transpose.";
    Affine = "affine", ["(matrix4) -> matrix3"], Join, None, Alu,
        "The upper-left 3x3 of a matrix4.";
}

impl Builtin {
    pub fn def(self) -> &'static BuiltinDef {
        &BUILTINS[self as usize]
    }
    pub fn name(self) -> &'static str {
        self.def().name
    }
    pub fn freq(self) -> FreqRule {
        self.def().freq
    }
    pub fn tex(self) -> Option<TexDim> {
        self.def().tex
    }
    pub fn cost(self) -> CostClass {
        self.def().cost
    }
    pub fn doc(self) -> &'static str {
        self.def().doc
    }
    /// Every built-in, in table order.
    pub fn all() -> impl Iterator<Item = Builtin> {
        BUILTINS.iter().map(|b| b.id)
    }
    /// Parsed signatures, in table order.
    pub fn signatures(self) -> &'static [Signature] {
        static ALL: OnceLock<Vec<Vec<Signature>>> = OnceLock::new();
        let all = ALL.get_or_init(|| BUILTINS.iter().map(|b| b.sigs.iter().map(|s| parse_sig(s)).collect()).collect());
        &all[self as usize]
    }
    /// The result type of a call with arguments of these types, if a
    /// signature accepts them.
    pub fn result(self, args: &[Type]) -> Option<Type> {
        self.signatures().iter().find_map(|s| match_signature(s, args))
    }
}

impl std::fmt::Display for Builtin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

pub fn lookup(name: &str) -> Option<Builtin> {
    BUILTINS.iter().find(|b| b.name == name).map(|b| b.id)
}

/// One parameter or result of a parsed signature.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Pat {
    Exact(Type),
    FloatN,
    FloatNOrScalar,
    /// `T`: any type but `texref`.
    Any,
    /// `N`: a float or matrix type.
    Numeric,
    MatrixN,
}

#[derive(Clone, Debug)]
pub struct Signature {
    pub params: Vec<Pat>,
    pub ret: Pat,
    pub text: &'static str,
}

impl Pat {
    /// The pattern as the signature table writes it.
    pub fn text(&self) -> &'static str {
        match self {
            Pat::Exact(t) => t.name(),
            Pat::FloatN => "floatN",
            Pat::FloatNOrScalar => "floatN|float",
            Pat::Any => "T",
            Pat::Numeric => "N",
            Pat::MatrixN => "matrixN",
        }
    }
}

fn parse_pat(s: &str) -> Pat {
    match s.trim() {
        "floatN" => Pat::FloatN,
        "floatN|float" => Pat::FloatNOrScalar,
        "T" => Pat::Any,
        "N" => Pat::Numeric,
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
            Pat::Any | Pat::Numeric => {
                if a == Type::Texref || (*p == Pat::Numeric && a == Type::Bool) {
                    return None;
                }
                match t {
                    Some(k) if !a.assignable_to(k) => return None,
                    Some(_) => {}
                    None => t = Some(a.arith()),
                }
            }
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
        Pat::Any | Pat::Numeric => t.unwrap_or(Type::Error),
        Pat::MatrixN => m.unwrap_or(Type::Error),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_signature_parses() {
        for (i, b) in BUILTINS.iter().enumerate() {
            assert_eq!(b.id as usize, i, "{} is out of variant order", b.name);
            assert_eq!(b.id.signatures().len(), b.sigs.len(), "{}", b.name);
            assert_eq!(lookup(b.name), Some(b.id));
            // A pattern's text reads back as the pattern.
            for s in b.id.signatures() {
                for p in s.params.iter().chain([&s.ret]) {
                    assert_eq!(parse_pat(p.text()), *p, "{}: {}", b.name, s.text);
                }
            }
        }
    }

    #[test]
    fn scalar_broadcast_and_size_binding() {
        let clamp = &Builtin::Clamp.signatures()[0];
        assert_eq!(match_signature(clamp, &[Type::Float(3), Type::Float(1), Type::Float(1)]), Some(Type::Float(3)));
        assert_eq!(match_signature(clamp, &[Type::Float(3), Type::Float(4), Type::Float(1)]), None);
        let dot = &Builtin::Dot.signatures()[0];
        assert_eq!(match_signature(dot, &[Type::Float(3), Type::Float(3)]), Some(Type::Float(1)));
        assert_eq!(match_signature(dot, &[Type::Float(3), Type::Float(1)]), None);
        let select = &Builtin::Select.signatures()[0];
        assert_eq!(match_signature(select, &[Type::Bool, Type::Float(3), Type::Float(3)]), Some(Type::Float(3)));
        assert_eq!(match_signature(select, &[Type::Float(1), Type::Float(3), Type::Float(3)]), None);
        let inv = &Builtin::Invert.signatures()[0];
        assert_eq!(match_signature(inv, &[Type::Matrix3]), Some(Type::Matrix3));
        assert_eq!(match_signature(inv, &[Type::Float(3)]), None);
    }
}
