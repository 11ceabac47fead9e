//! Operators and built-in functions over [`Value`]s: the exact `f64`
//! reference semantics of every entry of [`BUILTINS`], with the
//! precision rule of [`super::precision`] applied to every result.
//!
//! The decisions for inputs that GPUs leave undefined are documented on
//! each scalar function below and collected in `docs/numerics.md`. In
//! short: outside a function's real domain the result is NaN (`sqrt`,
//! `rsqrt`, `log2` and `pow` of negatives), as IEEE 754 and current GPUs
//! through WGSL give; poles give signed infinities (`rcp(0) = +∞`,
//! `rsqrt(0) = +∞`, `log2(0) = -∞`); the two exceptions where a NaN would
//! poison valid shaders are `normalize` of a zero vector (the zero vector)
//! and `min`/`max`/`clamp` with one NaN operand (the other operand).
//!
//! [`BUILTINS`]: crate::builtin::BUILTINS

use crate::builtin::{Builtin, TexDim};
use crate::ops::{BinaryOp, UnaryOp};
use crate::types::Type;

use super::precision::Precision;
use super::texture::{self, TextureSource};
use super::value::{Matrix, Value, Vector};
use super::EvalError;

/// What a single fragment knows about itself.
///
/// `call` evaluates one fragment at a time, so it has no neighbours to
/// difference: `ddx` and `ddy` return zero (the derivative of a value that
/// is constant over the quad). An evaluator that runs 2×2 quads should
/// compute them itself as the coarse differences right − left and
/// top − bottom of the value, with `binary(Sub, …)`, and not call `call`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct FragmentInputs {
    /// `xyz_screen()`: `{x, y, depth, 1}`, window pixels, origin lower
    /// left, pixel centres at +0.5, depth in [0, 1].
    pub xyz_screen: [f64; 4],
}

impl Default for FragmentInputs {
    /// The centre of pixel (0, 0) at depth 0.
    fn default() -> FragmentInputs {
        FragmentInputs { xyz_screen: [0.5, 0.5, 0.0, 1.0] }
    }
}

// ---------------------------------------------------------------------------
// Scalar semantics (f64, before the result is rounded to the precision).
// ---------------------------------------------------------------------------

/// IEEE 754-2019 `minimumNumber`: a NaN operand is ignored (the other one is
/// returned; NaN only if both are NaN), and `min(-0, +0) = -0`. This is what
/// D3D10+, Metal and (in practice) Vulkan drivers do, and it makes
/// `clamp(NaN, lo, hi) = lo`.
pub fn min(a: f64, b: f64) -> f64 {
    if a.is_nan() {
        b
    } else if b.is_nan() || a < b {
        a
    } else if b < a {
        b
    } else if a.is_sign_negative() {
        a
    } else {
        b
    }
}

/// IEEE 754-2019 `maximumNumber`: a NaN operand is ignored, and
/// `max(-0, +0) = +0`.
pub fn max(a: f64, b: f64) -> f64 {
    if a.is_nan() {
        b
    } else if b.is_nan() || a > b {
        a
    } else if b > a {
        b
    } else if a.is_sign_positive() {
        a
    } else {
        b
    }
}

/// `min(max(x, lo), hi)`, the GLSL definition and the NV30 MAX-then-MIN
/// sequence. So `lo > hi` gives `hi` for every `x`, and a NaN `x` gives `lo`
/// (a NaN bound is ignored).
pub fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    min(max(x, lo), hi)
}

/// `clamp(x, 0, 1)`: NaN gives 0 (like D3D's saturate), -0 gives +0.
pub fn clamp01(x: f64) -> f64 {
    clamp(x, 0.0, 1.0)
}

/// IEEE square root: NaN for x < 0, `sqrt(-0) = -0`, `sqrt(+∞) = +∞`.
///
/// Why NaN and not 0 or `sqrt(|x|)`: NV30 assembly had no square root and
/// its RSQ took `|x|`, so `sqrt(-4)` came out as 2 there; but our back ends
/// emit WGSL, whose `sqrt` gives NaN on current hardware, and a negative
/// argument is a bug that a NaN makes visible. A shader that means
/// `sqrt(max(x, 0))` should say so.
pub fn sqrt(x: f64) -> f64 {
    x.sqrt()
}

/// `1 / sqrt(x)`: `rsqrt(+0) = +∞`, `rsqrt(-0) = -∞` (IEEE rSqrt),
/// `rsqrt(+∞) = +0`, NaN for x < 0 (same reasoning as [`sqrt`]; D3D9's
/// rsq returned FLT_MAX for 0 and NV30's used |x|, WGSL's `inverseSqrt`
/// does neither).
pub fn rsqrt(x: f64) -> f64 {
    1.0 / x.sqrt()
}

/// `1 / x`: `rcp(±0) = ±∞`, `rcp(±∞) = ±0`.
pub fn rcp(x: f64) -> f64 {
    1.0 / x
}

/// `x` to the power `y`, defined as `exp2(y · log2(x))` on its domain (the
/// NV30 POW and what WGSL `pow` compiles to), made total:
///
/// * `x < 0`: NaN for every `y`, even whole ones (`pow(-2, 2)` is NaN, not
///   4: the GPU formula cannot produce 4, and the reference must not promise
///   what no back end computes). Write `x * x`.
/// * any NaN operand: NaN (so `pow(1, NaN)` and `pow(NaN, 0)` are NaN,
///   unlike C).
/// * `x = ±0`: `+0` for `y > 0`, **1 for `y = 0`**, `+∞` for `y < 0`.
///   (`exp2(0 · log2 0) = exp2(NaN)` gives NaN on many GPUs; we choose C's
///   and IEEE's `pow(0, 0) = 1`, the limit that `pow(max(dot, 0), e)` with
///   a run-time `e = 0` wants.)
/// * otherwise (`x > 0`, including +∞): IEEE `pow`, e.g. `pow(+∞, 0) = 1`,
///   `pow(1, ±∞) = 1`.
pub fn pow(x: f64, y: f64) -> f64 {
    if x.is_nan() || y.is_nan() || x < 0.0 {
        f64::NAN
    } else if x == 0.0 {
        if y > 0.0 {
            0.0
        } else if y == 0.0 {
            1.0
        } else {
            f64::INFINITY
        }
    } else {
        x.powf(y)
    }
}

/// `2^x`: `exp2(-∞) = 0`, `exp2(+∞) = +∞`; overflow and underflow follow
/// the precision (`exp2(16)` is +∞ in f16, `exp2(-25)` is 0 there).
pub fn exp2(x: f64) -> f64 {
    x.exp2()
}

/// Base-2 logarithm: `log2(±0) = -∞`, NaN for x < 0, `log2(+∞) = +∞`.
pub fn log2(x: f64) -> f64 {
    x.log2()
}

/// `floor(-0.5) = -1`, `floor(-0) = -0`, infinities unchanged.
pub fn floor(x: f64) -> f64 {
    x.floor()
}

/// `x - floor(x)`, so always `>= 0` for finite x: `frac(-0.25) = 0.75`.
/// The subtraction is rounded like any other, so a tiny negative x gives
/// exactly 1 (`frac(-1e-20) = 1` in f64, `frac(-0.0001) = 1` in f16), as
/// the GPU's `x - floor(x)` does. `frac(±∞)` is NaN.
pub fn frac(x: f64) -> f64 {
    x - x.floor()
}

/// `|x|`; `abs(-0) = +0`.
pub fn abs(x: f64) -> f64 {
    x.abs()
}

/// `a + t * (b - a)`, evaluated in that order in `f64` (so `lerp(a, b, 1)`
/// is `b` only up to `f64` rounding: `lerp(1e20, 1, 1) = 0`); `t` outside
/// [0, 1] extrapolates.
pub fn lerp(a: f64, b: f64, t: f64) -> f64 {
    a + t * (b - a)
}

/// 2^e for -1022 <= e <= 1023.
fn pow2(e: i32) -> f64 {
    f64::from_bits(((e.clamp(-1022, 1023) + 1023) as u64) << 52)
}

/// Euclidean length `sqrt(Σ v_i²)`, with an exact power-of-two rescaling
/// so that it neither overflows nor underflows in `f64` (identical to the
/// plain formula whenever that one does not). NaN if a component is NaN,
/// else +∞ if one is infinite.
pub fn length(v: &[f64]) -> f64 {
    if v.iter().any(|x| x.is_nan()) {
        return f64::NAN;
    }
    let m = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if m == 0.0 || m.is_infinite() {
        return m;
    }
    let e = (((m.to_bits() >> 52) & 0x7ff) as i32 - 1023).clamp(-1000, 1000);
    let s = pow2(-e);
    let sum: f64 = v.iter().map(|x| (x * s) * (x * s)).sum();
    sum.sqrt() / s
}

/// `v / length(v)`. **The zero vector normalizes to itself** (every
/// component ±0, signs kept).
///
/// Why not NaN: NV30's NRM and the usual `v * rsqrt(dot(v, v))` compute
/// `0 * ∞ = NaN` there, and WGSL leaves the case undefined. But a zero
/// vector is a legitimate input in correct shaders (`normalize(L + E)` for
/// a light exactly opposite the eye, an interpolated normal that cancels),
/// and one NaN in one light's term poisons the whole `integrate` sum and
/// every blend it reaches; the zero vector instead contributes nothing
/// (`dot(0, L) = 0`). Back ends must emit a guarded normalize to agree.
///
/// Tiny and huge vectors normalize correctly (see [`length`]); a vector with
/// an infinite component gives NaN there and 0 elsewhere (∞/∞, x/∞); NaN
/// propagates.
pub fn normalize(v: &[f64]) -> Vector {
    // (An empty slice, which no Value holds, gives the scalar NaN.)
    let at = |i: usize| v.get(i).copied().unwrap_or(f64::NAN);
    if !v.is_empty() && v.iter().all(|&x| x == 0.0) {
        return Vector::from_fn(v.len(), at);
    }
    let l = length(v);
    Vector::from_fn(v.len(), |i| at(i) / l)
}

/// `Σ a_i b_i`, summed left to right in `f64`.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `{a1 b2 - a2 b1, a2 b0 - a0 b2, a0 b1 - a1 b0}`.
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn det2(a: f64, b: f64, c: f64, d: f64) -> f64 {
    a * d - b * c
}

/// Determinant of the `k × k` submatrix of `m` on rows `rows` and columns
/// `cols`, by cofactor expansion along its first row.
fn det_sub(m: &Matrix, rows: &[usize], cols: &[usize]) -> f64 {
    match rows.len() {
        0 => 1.0,
        1 => m.at(rows[0], cols[0]),
        2 => det2(m.at(rows[0], cols[0]), m.at(rows[0], cols[1]), m.at(rows[1], cols[0]), m.at(rows[1], cols[1])),
        _ => {
            let mut sum = 0.0;
            for (k, &c) in cols.iter().enumerate() {
                let rest: Vec<usize> = cols.iter().copied().filter(|&x| x != c).collect();
                let sign = if k & 1 == 0 { 1.0 } else { -1.0 };
                sum += sign * m.at(rows[0], c) * det_sub(m, &rows[1..], &rest);
            }
            sum
        }
    }
}

fn cofactor(m: &Matrix, i: usize, j: usize) -> f64 {
    let n = m.size();
    let rows: Vec<usize> = (0..n).filter(|&r| r != i).collect();
    let cols: Vec<usize> = (0..n).filter(|&c| c != j).collect();
    let sign = if (i + j) & 1 == 0 { 1.0 } else { -1.0 };
    sign * det_sub(m, &rows, &cols)
}

/// Determinant by cofactor expansion along the first row.
pub fn determinant(m: &Matrix) -> f64 {
    (0..m.size()).map(|j| m.at(0, j) * cofactor(m, 0, j)).sum()
}

/// `adj(M) / det(M)`, evaluated in `f64` (cofactors, then division by the
/// determinant expanded along the first row: the formula a GPU back end
/// emits). **A singular matrix (determinant 0, ±∞ or NaN) gives a matrix
/// of NaNs.**
///
/// Why NaN and not zeros: there is no inverse, and a zero matrix would be a
/// plausible-looking wrong answer (normals collapse to 0 and shade black
/// without a trace), while NaN uniforms are detectable once per draw on the
/// host, where `invert` belongs (primitive-group frequency). It is also
/// what `adj / 0` gives on a GPU, up to the signs of the infinities.
pub fn invert(m: &Matrix) -> Matrix {
    let det = determinant(m);
    if det == 0.0 || !det.is_finite() {
        return m.map(|_| f64::NAN);
    }
    Matrix::from_fn(m.size(), |i, j| cofactor(m, j, i) / det)
}

pub fn transpose(m: &Matrix) -> Matrix {
    Matrix::from_fn(m.size(), |i, j| m.at(j, i))
}

/// The upper-left 3×3 of a matrix (of a matrix3: itself).
pub fn affine(m: &Matrix) -> Matrix {
    Matrix::from_fn(3, |i, j| m.at(i, j))
}

// ---------------------------------------------------------------------------
// Operators.
// ---------------------------------------------------------------------------

fn arith(op: BinaryOp, a: &Value, b: &Value, p: Precision) -> Option<Value> {
    use BinaryOp::*;
    let f = |x: f64, y: f64| {
        p.round(match op {
            Add => x + y,
            Sub => x - y,
            Mul => x * y,
            _ => x / y,
        })
    };
    Some(match (a, b) {
        (Value::Float(x), Value::Float(y)) => {
            let n = match (x.len(), y.len()) {
                (l, r) if l == r || r == 1 => l,
                (1, r) => r,
                _ => return None,
            };
            Value::Float(Vector::from_fn(n, |i| f(x.bcast(i), y.bcast(i))))
        }
        (Value::Matrix(m), Value::Float(v)) if op == Mul && v.len() == m.size() => {
            let n = m.size();
            Value::Float(Vector::from_fn(n, |i| p.round((0..n).map(|k| m.at(i, k) * v.bcast(k)).sum())))
        }
        (Value::Matrix(m1), Value::Matrix(m2)) if m1.size() == m2.size() => {
            let n = m1.size();
            match op {
                Mul => {
                    Value::Matrix(Matrix::from_fn(n, |i, j| p.round((0..n).map(|k| m1.at(i, k) * m2.at(k, j)).sum())))
                }
                Add | Sub => Value::Matrix(Matrix::from_fn(n, |i, j| f(m1.at(i, j), m2.at(i, j)))),
                _ => return None,
            }
        }
        (Value::Matrix(m), Value::Float(s)) if s.len() == 1 && matches!(op, Mul | Div) => {
            let s = s.bcast(0);
            Value::Matrix(m.map(|x| f(x, s)))
        }
        (Value::Float(s), Value::Matrix(m)) if s.len() == 1 && op == Mul => {
            let s = s.bcast(0);
            Value::Matrix(m.map(|x| f(s, x)))
        }
        _ => return None,
    })
}

/// `a op b`, with the typing rules of [`crate::types::binary_result`]:
///
/// * `+ - * /` on floats are component-wise with scalar broadcast (a float
///   with a floatN gives a floatN; unequal sizes > 1 are an error), each
///   component rounded once. IEEE division: `x/0 = ±∞`, `0/0 = NaN`.
/// * `m * v` is matrix × column vector, `(m * v)[i] = dot(m[i], v)`;
///   `m * m` the matrix product; each result entry is one dot product,
///   rounded once. `m + m`, `m - m`, `m * s`, `s * m`, `m / s` are
///   entry-wise.
/// * `< <= > >=` on scalars (IEEE: false when either is NaN); `== !=` on
///   scalars or bools (`-0 == +0`, `NaN != NaN`); `&& ||` on bools (both
///   operands are already evaluated: there is no short circuit in a
///   language without side effects).
///
/// Operands are rounded to `p` first, so comparisons see the values that
/// the precision can hold. Anything else is [`EvalError::Operator`].
pub fn binary(op: BinaryOp, a: &Value, b: &Value, p: Precision) -> Result<Value, EvalError> {
    use BinaryOp::*;
    let (a, b) = (a.rounded(p), b.rounded(p));
    let bad = || EvalError::Operator { op: op.as_str(), operands: vec![a.ty(), b.ty()] };
    match op {
        Add | Sub | Mul | Div => arith(op, &a, &b, p).ok_or_else(bad),
        Lt | Le | Gt | Ge => {
            let (x, y) = (a.as_scalar().ok_or_else(bad)?, b.as_scalar().ok_or_else(bad)?);
            Ok(Value::Bool(match op {
                Lt => x < y,
                Le => x <= y,
                Gt => x > y,
                _ => x >= y,
            }))
        }
        Eq | Ne => {
            let eq = match (&a, &b) {
                (Value::Bool(x), Value::Bool(y)) => x == y,
                _ => a.as_scalar().ok_or_else(bad)? == b.as_scalar().ok_or_else(bad)?,
            };
            Ok(Value::Bool(if op == Eq { eq } else { !eq }))
        }
        And | Or => match (&a, &b) {
            (Value::Bool(x), Value::Bool(y)) => Ok(Value::Bool(if op == And { *x && *y } else { *x || *y })),
            _ => Err(bad()),
        },
    }
}

/// `-a` on floats and matrices (exact: `-0` for `0`), `!a` on bools.
pub fn unary(op: UnaryOp, a: &Value, p: Precision) -> Result<Value, EvalError> {
    let a = a.rounded(p);
    match (op, &a) {
        (UnaryOp::Neg, Value::Float(v)) => Ok(Value::Float(v.map(|x| -x))),
        (UnaryOp::Neg, Value::Matrix(m)) => Ok(Value::Matrix(m.map(|x| -x))),
        (UnaryOp::Not, Value::Bool(b)) => Ok(Value::Bool(!b)),
        _ => Err(EvalError::Operator { op: if op == UnaryOp::Neg { "-" } else { "!" }, operands: vec![a.ty()] }),
    }
}

// ---------------------------------------------------------------------------
// Built-in functions.
// ---------------------------------------------------------------------------

/// `integrate(e)`: the sum over the bound lights of the per-light values
/// `per_light` (in binding order), of type `ty` (a float or matrix type).
/// It is the `+` operator folded left to right, **each addition rounded**
/// (the compiled program is that chain of additions, not one operation).
/// With no lights the result is the zero of `ty`. A value of another type,
/// or a `ty` that cannot be added, is [`EvalError::Signature`].
pub fn integrate(per_light: &[Value], ty: Type, p: Precision) -> Result<Value, EvalError> {
    let bad = || EvalError::Signature { builtin: Builtin::Integrate, args: per_light.iter().map(Value::ty).collect() };
    let zero = Value::zero(ty).ok_or_else(bad)?;
    let Some((first, rest)) = per_light.split_first() else { return Ok(zero) };
    if per_light.iter().any(|v| v.ty() != ty.arith()) {
        return Err(bad());
    }
    let mut acc = first.rounded(p);
    for v in rest {
        acc = binary(BinaryOp::Add, &acc, v, p)?;
    }
    Ok(acc)
}

fn vec_arg(v: &Value) -> &[f64] {
    v.as_vector().map(Vector::as_slice).unwrap_or(&[])
}

fn vec_of(v: &Value) -> Vector {
    v.as_vector().copied().unwrap_or(Vector::scalar(f64::NAN))
}

fn map1(args: &[Value], f: fn(f64) -> f64) -> Value {
    Value::Float(vec_of(&args[0]).map(f))
}

/// Component-wise over 2 or 3 float arguments with scalar broadcast.
fn zip(n: usize, args: &[Value], f: impl Fn(&[f64]) -> f64) -> Value {
    let vs: Vec<Vector> = args.iter().map(vec_of).collect();
    Value::Float(Vector::from_fn(n, |i| {
        let mut xs = [0.0; 3];
        for (x, v) in xs.iter_mut().zip(&vs) {
            *x = v.bcast(i);
        }
        f(&xs[..vs.len().min(3)])
    }))
}

fn lookup_unit<'a>(
    textures: &'a dyn TextureSource,
    unit: &Value,
    want: TexDim,
) -> Result<(&'a texture::Texture, &'a texture::Sampler), EvalError> {
    let unit = unit.as_texref().unwrap_or(u32::MAX);
    let (tex, sampler) = textures.unit(unit).ok_or(EvalError::MissingTexture(unit))?;
    if tex.dims != want {
        return Err(EvalError::TextureDim { unit: Some(unit), want, have: tex.dims });
    }
    Ok((tex, sampler))
}

/// Calls built-in `b` on `args`.
///
/// The arguments must match one of the built-in's signatures exactly as the
/// checker matches them (`floatN` sizes, scalar broadcast, `T`); otherwise
/// the result is [`EvalError::Signature`]; nothing panics. Arguments are rounded to
/// `p`, the result is computed in `f64` by the functions of this module and
/// each component rounded to `p` once. Per built-in (see also
/// `docs/numerics.md`):
///
/// * `texture`, `texture3d`, `texturecube`: the texref names a unit of
///   `textures` ([`EvalError::MissingTexture`] if none, and
///   [`EvalError::TextureDim`] if its dimension is not the lookup's);
///   `texture` takes (s, t), ignores r of a float3 and divides a float4 by
///   q; `texture3d` divides a float4 by q; sampling per [`texture`].
/// * `xyz_screen`: `frag.xyz_screen`. `ddx`, `ddy`: zero (see
///   [`FragmentInputs`]).
/// * `integrate`: **`args` holds one value per bound light** (the perlight
///   instances of the one argument), summed by [`integrate()`]; with no
///   lights the type is unknown, so that is [`EvalError::NoLights`]: call
///   [`integrate()`] with the type instead.
/// * the rest: the function of this module of the same name, component-wise
///   where the table says so; `select(c, a, b)` is `a` if c else `b`;
///   `rgb` the first three components, `alpha` the fourth.
pub fn call(
    b: Builtin,
    args: &[Value],
    p: Precision,
    textures: &dyn TextureSource,
    frag: &FragmentInputs,
) -> Result<Value, EvalError> {
    if b == Builtin::Integrate {
        let first = args.first().ok_or(EvalError::NoLights)?;
        return integrate(args, first.ty(), p);
    }
    let tys: Vec<Type> = args.iter().map(Value::ty).collect();
    let bad = || EvalError::Signature { builtin: b, args: tys.clone() };
    let ret = b.result(&tys).ok_or_else(bad)?;
    let a: Vec<Value> = args.iter().map(|v| v.rounded(p)).collect();
    let n = ret.float_size().unwrap_or(1) as usize;
    use Builtin as B;
    let v = match b {
        B::Texture => {
            let (tex, sampler) = lookup_unit(textures, &a[0], TexDim::D2)?;
            let c = vec_arg(&a[1]);
            let (s, t) = match *c {
                [s, t, r, q] => {
                    let (s, t, _) = texture::projective(s, t, r, q);
                    (s, t)
                }
                [s, t, ..] => (s, t),
                _ => return Err(bad()),
            };
            Value::from(texture::sample2d(tex, sampler, s, t)?)
        }
        B::Texture3d => {
            let (tex, sampler) = lookup_unit(textures, &a[0], TexDim::D3)?;
            let (s, t, r) = match *vec_arg(&a[1]) {
                [s, t, r, q] => texture::projective(s, t, r, q),
                [s, t, r] => (s, t, r),
                _ => return Err(bad()),
            };
            Value::from(texture::sample3d(tex, sampler, s, t, r)?)
        }
        B::TextureCube => {
            let (tex, sampler) = lookup_unit(textures, &a[0], TexDim::Cube)?;
            let [x, y, z] = *vec_arg(&a[1]) else { return Err(bad()) };
            Value::from(texture::sample_cube(tex, sampler, x, y, z)?)
        }
        B::XyzScreen => Value::from(frag.xyz_screen),
        B::Ddx | B::Ddy => Value::Float(vec_of(&a[0]).map(|_| 0.0)),
        // Handled above (one value per light).
        B::Integrate => return Err(EvalError::NoLights),
        B::Normalize => Value::Float(normalize(vec_arg(&a[0]))),
        B::Dot => Value::scalar(dot(vec_arg(&a[0]), vec_arg(&a[1]))),
        B::Cross => {
            let (Some(x), Some(y)) = (vec3(&a[0]), vec3(&a[1])) else { return Err(bad()) };
            Value::from(cross(x, y))
        }
        B::Length => Value::scalar(length(vec_arg(&a[0]))),
        B::Distance => {
            let d: Vec<f64> = vec_arg(&a[0]).iter().zip(vec_arg(&a[1])).map(|(x, y)| x - y).collect();
            Value::scalar(length(&d))
        }
        B::Min => zip(n, &a, |x| min(x[0], x[1])),
        B::Max => zip(n, &a, |x| max(x[0], x[1])),
        B::Clamp => zip(n, &a, |x| clamp(x[0], x[1], x[2])),
        B::Clamp01 => map1(&a, clamp01),
        B::Lerp => zip(n, &a, |x| lerp(x[0], x[1], x[2])),
        B::Abs => map1(&a, abs),
        B::Floor => map1(&a, floor),
        B::Frac => map1(&a, frac),
        B::Sqrt => map1(&a, sqrt),
        B::Rsqrt => map1(&a, rsqrt),
        B::Rcp => map1(&a, rcp),
        B::Pow => zip(n, &a, |x| pow(x[0], x[1])),
        B::Exp2 => map1(&a, exp2),
        B::Log2 => map1(&a, log2),
        B::Sin => map1(&a, f64::sin),
        B::Cos => map1(&a, f64::cos),
        B::Select => match a[0] {
            Value::Bool(true) => a[1],
            Value::Bool(false) => a[2],
            _ => return Err(bad()),
        },
        B::Rgb => {
            let c = vec_arg(&a[0]);
            Value::vector(c.get(..3).ok_or_else(bad)?).ok_or_else(bad)?
        }
        B::Alpha => Value::scalar(vec_arg(&a[0]).get(3).copied().ok_or_else(bad)?),
        B::Invert => Value::Matrix(invert(a[0].as_matrix().ok_or_else(bad)?)),
        B::Transpose => Value::Matrix(transpose(a[0].as_matrix().ok_or_else(bad)?)),
        B::Affine => Value::Matrix(affine(a[0].as_matrix().ok_or_else(bad)?)),
    };
    Ok(v.rounded(p))
}

fn vec3(v: &Value) -> Option<[f64; 3]> {
    match *vec_arg(v) {
        [x, y, z] => Some([x, y, z]),
        _ => None,
    }
}

#[cfg(test)]
#[allow(clippy::excessive_precision)] // exact decimal expansions of f32/f16 values
mod tests {
    use super::super::texture::{Filter, NoTextures, Sampler, Texture, Wrap};
    use super::*;
    use crate::builtin::{lookup, match_signature, Pat, BUILTINS};
    use crate::types::binary_result;
    use Precision::*;

    /// [`super::call`] by the built-in's source name.
    fn call(
        name: &str,
        args: &[Value],
        p: Precision,
        textures: &dyn TextureSource,
        frag: &FragmentInputs,
    ) -> Result<Value, EvalError> {
        super::call(lookup(name).unwrap_or_else(|| panic!("no built-in `{name}`")), args, p, textures, frag)
    }

    const F16_THIRD: f64 = 0.333251953125;
    const F32_THIRD: f64 = 0.3333333432674407958984375;

    fn same(a: f64, b: f64) -> bool {
        (a.is_nan() && b.is_nan()) || (a == b && a.is_sign_negative() == b.is_sign_negative())
    }

    fn v(xs: &[f64]) -> Value {
        Value::vector(xs).unwrap()
    }

    fn c(name: &str, args: &[Value], p: Precision) -> Value {
        call(name, args, p, &NoTextures, &FragmentInputs::default()).unwrap_or_else(|e| panic!("{name}: {e}"))
    }

    fn comps(x: &Value) -> Vec<f64> {
        match x {
            Value::Float(v) => v.as_slice().to_vec(),
            Value::Matrix(m) => (0..m.size()).flat_map(|i| m.row(i).unwrap().as_slice().to_vec()).collect(),
            other => panic!("not numeric: {other}"),
        }
    }

    /// Asserts `name(args)` in precision `p` is exactly `want` (NaN = NaN,
    /// signed zeros distinguished).
    #[track_caller]
    fn check(name: &str, args: &[Value], p: Precision, want: &[f64]) {
        let got = comps(&c(name, args, p));
        assert!(
            got.len() == want.len() && got.iter().zip(want).all(|(a, b)| same(*a, *b)),
            "{name}({}) in {p}: got {got:?}, want {want:?}",
            args.iter().map(|a| a.to_string()).collect::<Vec<_>>().join(", ")
        );
    }

    /// Like [`check`] but `-0 == +0` (for results whose zeros come from
    /// cancellation, where the sign of zero is not part of the semantics).
    #[track_caller]
    fn check_num(name: &str, args: &[Value], p: Precision, want: &[f64]) {
        let got = comps(&c(name, args, p));
        assert!(
            got.len() == want.len() && got.iter().zip(want).all(|(a, b)| a == b || (a.is_nan() && b.is_nan())),
            "{name} in {p}: got {got:?}, want {want:?}"
        );
    }

    /// Scalar built-in on one argument.
    #[track_caller]
    fn check1(name: &str, x: f64, p: Precision, want: f64) {
        check(name, &[Value::scalar(x)], p, &[want]);
    }

    /// The same expectation in every precision.
    #[track_caller]
    fn check1_all(name: &str, x: f64, want: f64) {
        for p in Precision::ALL {
            check1(name, x, p, want);
        }
    }

    fn r16(x: f64) -> f64 {
        F16.round(x)
    }

    fn r32(x: f64) -> f64 {
        F32.round(x)
    }

    // --- coverage ------------------------------------------------------------

    fn textures() -> Vec<(Texture, Sampler)> {
        let px = |v: f32| [v, v * 0.5, 0.25, 1.0];
        let t2 = Texture::new_2d(2, 2, (0..4).map(|i| px(i as f32)).collect()).unwrap();
        let t3 = Texture::new_3d(2, 2, 2, (0..8).map(|i| px(i as f32)).collect()).unwrap();
        let tc = Texture::new_cube(1, (0..6).map(|i| px(i as f32 / 10.0)).collect()).unwrap();
        let s = Sampler::new(Filter::Linear, Wrap::Repeat);
        vec![(t2, s), (t3, s), (tc, s)]
    }

    fn unit_for(dim: Option<TexDim>) -> u32 {
        match dim {
            Some(TexDim::D3) => 1,
            Some(TexDim::Cube) => 2,
            _ => 0,
        }
    }

    fn sample_of(t: Type, tex: Option<TexDim>) -> Value {
        match t {
            Type::Float(n) | Type::Clampf(n) => Value::Float(Vector::from_fn(n as usize, |i| 0.25 + i as f64 * 0.5)),
            Type::Bool => Value::Bool(true),
            Type::Matrix3 => {
                Value::Matrix(Matrix::from_fn(3, |i, j| (i * 3 + j) as f64 + if i == j { 5.0 } else { 0.0 }))
            }
            Type::Matrix4 => {
                Value::Matrix(Matrix::from_fn(4, |i, j| (i * 4 + j) as f64 + if i == j { 7.0 } else { 0.0 }))
            }
            Type::Texref | Type::Error => Value::Texref(unit_for(tex)),
        }
    }

    /// Every built-in of the table is implemented for every one of its
    /// signatures, and returns the type the checker assigns.
    #[test]
    fn every_builtin_is_handled() {
        let tex = textures();
        for b in BUILTINS {
            for sig in b.id.signatures() {
                for size in [1u8, 2, 3, 4] {
                    let args: Vec<Value> = sig
                        .params
                        .iter()
                        .map(|p| match *p {
                            Pat::Exact(t) => sample_of(t, b.tex),
                            Pat::FloatN | Pat::FloatNOrScalar | Pat::Any | Pat::Numeric => {
                                sample_of(Type::Float(size), b.tex)
                            }
                            Pat::MatrixN => sample_of(if size == 4 { Type::Matrix4 } else { Type::Matrix3 }, b.tex),
                        })
                        .collect();
                    let tys: Vec<Type> = args.iter().map(Value::ty).collect();
                    let Some(want) = match_signature(sig, &tys) else { continue };
                    for p in Precision::ALL {
                        let got = call(b.name, &args, p, &tex, &FragmentInputs::default());
                        let got = got.unwrap_or_else(|e| panic!("{} {} unhandled: {e}", b.name, sig.text));
                        assert_eq!(got.ty(), want.arith(), "{} {}", b.name, sig.text);
                    }
                }
            }
        }
    }

    /// Every built-in has a row in docs/numerics.md.
    #[test]
    fn numerics_doc_covers_every_builtin() {
        let doc = include_str!("../../../../docs/numerics.md");
        for b in BUILTINS {
            assert!(doc.contains(&format!("| `{}", b.name)), "docs/numerics.md has no row for `{}`", b.name);
        }
    }

    /// Any arguments: an error or a value of the checker's type, never a panic.
    #[test]
    fn arbitrary_arguments_never_panic() {
        let tex = textures();
        let nan3 = v(&[f64::NAN, f64::INFINITY, -0.0]);
        let pool = [
            Value::scalar(-2.0),
            Value::scalar(f64::NAN),
            v(&[0.0, 0.0]),
            nan3,
            v(&[1.0, -1.0, 0.5, 0.0]),
            Value::Bool(false),
            Value::Matrix(Matrix::from_fn(3, |_, _| 0.0)),
            Value::Matrix(Matrix::identity(4).unwrap()),
            Value::Texref(0),
            Value::Texref(2),
            Value::Texref(99),
        ];
        let mut argsets: Vec<Vec<Value>> = vec![vec![]];
        for a in &pool {
            argsets.push(vec![*a]);
            for b in &pool {
                argsets.push(vec![*a, *b]);
                for c in &pool {
                    argsets.push(vec![*a, *b, *c]);
                }
            }
        }
        argsets.push(vec![Value::scalar(1.0); 4]);
        for b in BUILTINS {
            for args in &argsets {
                for p in Precision::ALL {
                    if let Ok(r) = call(b.name, args, p, &tex, &FragmentInputs::default()) {
                        if b.name == "integrate" {
                            assert_eq!(r.ty(), args[0].ty());
                            continue;
                        }
                        let tys: Vec<Type> = args.iter().map(Value::ty).collect();
                        let want = b.id.signatures().iter().find_map(|s| match_signature(s, &tys));
                        assert_eq!(Some(r.ty()), want.map(Type::arith), "{} {args:?}", b.name);
                    }
                }
            }
        }
    }

    #[test]
    fn unknown_and_mismatched_calls_are_errors() {
        let tex = textures();
        let f = FragmentInputs::default();
        assert!(matches!(
            call("dot", &[v(&[1.0, 2.0, 3.0]), v(&[1.0, 2.0])], F64, &tex, &f),
            Err(EvalError::Signature { .. })
        ));
        assert!(matches!(call("sqrt", &[], F64, &tex, &f), Err(EvalError::Signature { .. })));
        assert!(matches!(call("sqrt", &[Value::Bool(true)], F64, &tex, &f), Err(EvalError::Signature { .. })));
        assert!(call("clamp", &[Value::scalar(1.0), v(&[0.0; 3]), v(&[1.0; 3])], F64, &tex, &f).is_err());
        assert!(call("select", &[Value::scalar(1.0), Value::scalar(1.0), Value::scalar(2.0)], F64, &tex, &f).is_err());
        assert!(call("select", &[Value::Bool(true), Value::scalar(1.0), v(&[2.0, 3.0])], F64, &tex, &f).is_err());
        assert!(matches!(call("integrate", &[], F64, &tex, &f), Err(EvalError::NoLights)));
        let e = call("dot", &[v(&[1.0, 2.0, 3.0]), v(&[1.0, 2.0])], F64, &tex, &f).unwrap_err();
        assert_eq!(e.to_string(), "no signature of `dot` takes (float3, float2)");
    }

    // --- operators -------------------------------------------------------------

    fn bin(op: BinaryOp, a: &Value, b: &Value, p: Precision) -> Value {
        binary(op, a, b, p).unwrap()
    }

    #[test]
    fn arithmetic_broadcasts_scalars() {
        use BinaryOp::*;
        let a = v(&[1.0, 2.0, 3.0]);
        assert_eq!(bin(Add, &a, &Value::scalar(1.0), F64), v(&[2.0, 3.0, 4.0]));
        assert_eq!(bin(Mul, &Value::scalar(2.0), &a, F64), v(&[2.0, 4.0, 6.0]));
        assert_eq!(bin(Sub, &Value::scalar(1.0), &a, F64), v(&[0.0, -1.0, -2.0]));
        assert_eq!(bin(Div, &a, &v(&[2.0, 4.0, 8.0]), F64), v(&[0.5, 0.5, 0.375]));
        assert_eq!(bin(Div, &Value::scalar(1.0), &Value::scalar(4.0), F64), Value::scalar(0.25));
        assert!(binary(Add, &a, &v(&[1.0, 2.0]), F64).is_err());
        assert!(binary(Add, &a, &Value::Bool(true), F64).is_err());
        assert!(binary(Add, &Value::Texref(0), &Value::Texref(0), F64).is_err());
    }

    #[test]
    fn arithmetic_rounds_each_result() {
        use BinaryOp::*;
        let (one, three) = (Value::scalar(1.0), Value::scalar(3.0));
        assert_eq!(bin(Div, &one, &three, F64), Value::scalar(1.0 / 3.0));
        assert_eq!(bin(Div, &one, &three, F32), Value::scalar(F32_THIRD));
        assert_eq!(bin(Div, &one, &three, F16), Value::scalar(F16_THIRD));
        // Inputs are rounded when they enter: 0.1 + 0.2 in f32 and f16.
        let (a, b) = (Value::scalar(0.1), Value::scalar(0.2));
        assert_eq!(bin(Add, &a, &b, F32), Value::scalar(0.300000011920928955078125));
        assert_eq!(bin(Add, &a, &b, F16), Value::scalar(0.2998046875)); // 1228.5 quanta ties to even
        assert_eq!(bin(Add, &a, &b, F64), Value::scalar(0.1 + 0.2));
        // f16 overflow and the largest value.
        assert_eq!(bin(Add, &Value::scalar(65504.0), &Value::scalar(15.0), F16), Value::scalar(65504.0));
        assert_eq!(bin(Add, &Value::scalar(65504.0), &Value::scalar(16.0), F16), Value::scalar(f64::INFINITY));
        assert_eq!(bin(Mul, &Value::scalar(60000.0), &Value::scalar(2.0), F32), Value::scalar(120000.0));
        assert_eq!(bin(Mul, &Value::scalar(60000.0), &Value::scalar(-2.0), F16), Value::scalar(f64::NEG_INFINITY));
        // Underflow to a subnormal and to zero.
        let tiny = Value::scalar(1e-4);
        assert!(same(comps(&bin(Mul, &tiny, &tiny, F16))[0], 0.0)); // 0.17 subnormal quanta
        let neg = Value::scalar(-1e-4);
        assert!(same(comps(&bin(Mul, &tiny, &neg, F16))[0], -0.0));
        let small = Value::scalar(1e-3);
        assert_eq!(comps(&bin(Mul, &small, &small, F16))[0], r16(r16(1e-3) * r16(1e-3)));
        assert_eq!(r16(r16(1e-3) * r16(1e-3)), 17.0 / 16777216.0); // a subnormal
                                                                   // IEEE division by zero.
        assert_eq!(bin(Div, &one, &Value::scalar(0.0), F16), Value::scalar(f64::INFINITY));
        assert_eq!(bin(Div, &one, &Value::scalar(-0.0), F32), Value::scalar(f64::NEG_INFINITY));
        assert!(comps(&bin(Div, &Value::scalar(0.0), &Value::scalar(0.0), F64))[0].is_nan());
    }

    fn m3(r: [[f64; 3]; 3]) -> Value {
        Value::Matrix(Matrix::from_rows3(r))
    }

    #[test]
    fn matrix_operators() {
        use BinaryOp::*;
        let m = m3([[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 10.0]]);
        let x = v(&[1.0, 0.0, -1.0]);
        // Matrix × column vector: row i · v.
        assert_eq!(bin(Mul, &m, &x, F64), v(&[-2.0, -2.0, -3.0]));
        let e = m3([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]]);
        // (e * m) permutes rows, (m * e) permutes columns.
        assert_eq!(bin(Mul, &e, &m, F64), m3([[4.0, 5.0, 6.0], [7.0, 8.0, 10.0], [1.0, 2.0, 3.0]]));
        assert_eq!(bin(Mul, &m, &e, F64), m3([[3.0, 1.0, 2.0], [6.0, 4.0, 5.0], [10.0, 7.0, 8.0]]));
        assert_eq!(bin(Add, &m, &e, F64), m3([[1.0, 3.0, 3.0], [4.0, 5.0, 7.0], [8.0, 8.0, 10.0]]));
        assert_eq!(bin(Sub, &m, &m, F64), m3([[0.0; 3]; 3]));
        assert_eq!(bin(Mul, &m, &Value::scalar(2.0), F64), bin(Mul, &Value::scalar(2.0), &m, F64));
        assert_eq!(bin(Div, &m, &Value::scalar(2.0), F64), bin(Mul, &m, &Value::scalar(0.5), F64));
        assert!(binary(Mul, &x, &m, F64).is_err()); // no v * m
        assert!(binary(Div, &m, &m, F64).is_err());
        assert!(binary(Div, &Value::scalar(1.0), &m, F64).is_err());
        assert!(binary(Add, &m, &Value::scalar(1.0), F64).is_err());
        assert!(binary(Mul, &m, &v(&[1.0, 2.0, 3.0, 4.0]), F64).is_err());
        let i4 = Value::Matrix(Matrix::identity(4).unwrap());
        assert!(binary(Mul, &m, &i4, F64).is_err());
        assert_eq!(bin(Mul, &i4, &v(&[1.0, 2.0, 3.0, 4.0]), F64), v(&[1.0, 2.0, 3.0, 4.0]));
        // One rounding per entry: (1/3)*3 + (1/3)*3 + (1/3)*3 in f16.
        let t = Value::Matrix(Matrix::from_fn(3, |_, _| 1.0 / 3.0));
        let got = comps(&bin(Mul, &t, &v(&[3.0, 3.0, 3.0]), F16));
        assert_eq!(got, vec![r16(9.0 * F16_THIRD); 3]);
        assert_eq!(got[0], 3.0); // 2.99927 rounds up; rounding each product would not matter here
    }

    #[test]
    fn comparisons_and_logic() {
        use BinaryOp::*;
        let (one, two, nan) = (Value::scalar(1.0), Value::scalar(2.0), Value::scalar(f64::NAN));
        let t = Value::Bool(true);
        let f = Value::Bool(false);
        for (op, want) in [(Lt, true), (Le, true), (Gt, false), (Ge, false), (Eq, false), (Ne, true)] {
            assert_eq!(bin(op, &one, &two, F64), Value::Bool(want), "{op:?}");
        }
        for (op, want) in [(Lt, false), (Le, false), (Gt, false), (Ge, false), (Eq, false), (Ne, true)] {
            assert_eq!(bin(op, &nan, &nan, F64), Value::Bool(want), "NaN {op:?}");
            assert_eq!(bin(op, &one, &nan, F64), Value::Bool(want), "1 vs NaN {op:?}");
        }
        assert_eq!(bin(Eq, &Value::scalar(-0.0), &Value::scalar(0.0), F64), t);
        assert_eq!(bin(Eq, &t, &t, F64), t);
        assert_eq!(bin(Ne, &t, &f, F64), t);
        assert_eq!(bin(And, &t, &f, F64), f);
        assert_eq!(bin(Or, &t, &f, F64), t);
        assert!(binary(Lt, &v(&[1.0, 2.0]), &v(&[1.0, 2.0]), F64).is_err());
        assert!(binary(Eq, &v(&[1.0, 2.0]), &v(&[1.0, 2.0]), F64).is_err());
        assert!(binary(Eq, &t, &one, F64).is_err());
        assert!(binary(Lt, &t, &f, F64).is_err());
        assert!(binary(And, &one, &t, F64).is_err());
        // Operands are rounded before comparing: equal in f16, not in f64.
        let (a, b) = (Value::scalar(0.1), Value::scalar(0.100003));
        assert_eq!(bin(Eq, &a, &b, F16), t);
        assert_eq!(bin(Eq, &a, &b, F32), f);
        assert_eq!(bin(Lt, &a, &b, F64), t);
    }

    #[test]
    fn unary_operators() {
        assert_eq!(unary(UnaryOp::Neg, &v(&[1.0, -2.0]), F64).unwrap(), v(&[-1.0, 2.0]));
        assert!(same(comps(&unary(UnaryOp::Neg, &Value::scalar(0.0), F64).unwrap())[0], -0.0));
        assert_eq!(unary(UnaryOp::Neg, &Value::scalar(0.1), F16).unwrap(), Value::scalar(-0.0999755859375));
        let m = m3([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        assert_eq!(comps(&unary(UnaryOp::Neg, &m, F64).unwrap())[0], -1.0);
        assert_eq!(unary(UnaryOp::Not, &Value::Bool(true), F64).unwrap(), Value::Bool(false));
        assert!(unary(UnaryOp::Not, &Value::scalar(1.0), F64).is_err());
        assert!(unary(UnaryOp::Neg, &Value::Bool(true), F64).is_err());
        assert!(unary(UnaryOp::Neg, &Value::Texref(0), F64).is_err());
    }

    /// `binary` accepts exactly the operand types that the checker accepts,
    /// and returns the checker's result type.
    #[test]
    fn operators_agree_with_the_type_rules() {
        use BinaryOp::*;
        let samples: Vec<Value> = [
            Type::Float(1),
            Type::Float(2),
            Type::Float(3),
            Type::Float(4),
            Type::Bool,
            Type::Matrix3,
            Type::Matrix4,
            Type::Texref,
        ]
        .into_iter()
        .map(|t| sample_of(t, None))
        .collect();
        for op in [Add, Sub, Mul, Div, Lt, Le, Gt, Ge, Eq, Ne, And, Or] {
            for a in &samples {
                for b in &samples {
                    let want = binary_result(op, a.ty(), b.ty());
                    let got = binary(op, a, b, F32).ok().map(|r| r.ty());
                    assert_eq!(got, want, "{} {} {}", a.ty(), op.as_str(), b.ty());
                }
            }
        }
    }

    // --- built-ins, one by one -------------------------------------------------

    #[test]
    fn sqrt_semantics() {
        check1_all("sqrt", 4.0, 2.0);
        check1("sqrt", 2.0, F64, std::f64::consts::SQRT_2);
        check1("sqrt", 2.0, F32, 1.41421353816986083984375);
        check1("sqrt", 2.0, F16, 1.4140625);
        check1_all("sqrt", -1.0, f64::NAN);
        check1_all("sqrt", -0.0, -0.0);
        check1_all("sqrt", f64::INFINITY, f64::INFINITY);
        check1_all("sqrt", f64::NEG_INFINITY, f64::NAN);
        check1_all("sqrt", f64::NAN, f64::NAN);
        // The smallest f16 subnormal, 2^-24, has the exact root 2^-12.
        check1("sqrt", 1.0 / 16777216.0, F16, 1.0 / 4096.0);
        check("sqrt", &[v(&[1.0, 4.0, 9.0, -4.0])], F32, &[1.0, 2.0, 3.0, f64::NAN]);
    }

    #[test]
    fn rsqrt_semantics() {
        check1_all("rsqrt", 4.0, 0.5);
        check1_all("rsqrt", 0.0, f64::INFINITY);
        check1_all("rsqrt", -0.0, f64::NEG_INFINITY);
        check1_all("rsqrt", -4.0, f64::NAN);
        check1_all("rsqrt", f64::INFINITY, 0.0);
        check1("rsqrt", 2.0, F64, 1.0 / std::f64::consts::SQRT_2);
        check1("rsqrt", 2.0, F32, 0.707106769084930419921875);
        check1("rsqrt", 2.0, F16, 0.70703125);
        // 2^-24 in f16: rsqrt = 4096, representable.
        check1("rsqrt", 1.0 / 16777216.0, F16, 4096.0);
    }

    #[test]
    fn rcp_semantics() {
        check1_all("rcp", 4.0, 0.25);
        check1("rcp", 3.0, F64, 1.0 / 3.0);
        check1("rcp", 3.0, F32, F32_THIRD);
        check1("rcp", 3.0, F16, F16_THIRD);
        check1_all("rcp", 0.0, f64::INFINITY);
        check1_all("rcp", -0.0, f64::NEG_INFINITY);
        check1_all("rcp", f64::INFINITY, 0.0);
        check1_all("rcp", f64::NEG_INFINITY, -0.0);
        check1_all("rcp", f64::NAN, f64::NAN);
        // 1e-5 is a subnormal in f16 whose reciprocal overflows there.
        check1("rcp", 1e-5, F16, f64::INFINITY);
        check1("rcp", 1e-5, F32, r32(1.0 / r32(1e-5)));
        assert!(r32(1.0 / r32(1e-5)).is_finite());
    }

    #[test]
    fn pow_semantics() {
        let pw =
            |x: f64, y: f64, p: Precision, want: f64| check("pow", &[Value::scalar(x), Value::scalar(y)], p, &[want]);
        for p in Precision::ALL {
            pw(2.0, 10.0, p, 1024.0);
            pw(4.0, 0.5, p, 2.0);
            pw(0.0, 0.0, p, 1.0);
            pw(-0.0, 0.0, p, 1.0);
            pw(0.0, 3.0, p, 0.0);
            pw(-0.0, 3.0, p, 0.0);
            pw(0.0, -1.0, p, f64::INFINITY);
            pw(-0.0, -1.0, p, f64::INFINITY);
            pw(-2.0, 2.0, p, f64::NAN);
            pw(-8.0, 1.0 / 3.0, p, f64::NAN);
            pw(-2.0, 0.0, p, f64::NAN);
            pw(f64::NAN, 0.0, p, f64::NAN);
            pw(1.0, f64::NAN, p, f64::NAN);
            pw(f64::INFINITY, 0.0, p, 1.0);
            pw(f64::INFINITY, -1.0, p, 0.0);
            pw(1.0, f64::INFINITY, p, 1.0);
            pw(0.5, f64::INFINITY, p, 0.0);
        }
        pw(2.0, 0.5, F64, std::f64::consts::SQRT_2);
        pw(2.0, 0.5, F32, 1.41421353816986083984375);
        pw(2.0, 0.5, F16, 1.4140625);
        pw(2.0, 16.0, F32, 65536.0);
        pw(2.0, 16.0, F16, f64::INFINITY);
        // Broadcast of the exponent.
        check("pow", &[v(&[1.0, 2.0, 3.0]), Value::scalar(2.0)], F64, &[1.0, 4.0, 9.0]);
        check("pow", &[v(&[4.0, 9.0]), v(&[0.5, 0.5])], F16, &[2.0, 3.0]);
        // The exponent is rounded too: 0.1 in f16 is 0.0999755859375.
        pw(10.0, 0.1, F16, r16(10f64.powf(0.0999755859375)));
    }

    #[test]
    fn exp2_semantics() {
        check1_all("exp2", 3.0, 8.0);
        check1_all("exp2", -1.0, 0.5);
        check1_all("exp2", 0.0, 1.0);
        check1_all("exp2", f64::NEG_INFINITY, 0.0);
        check1_all("exp2", f64::INFINITY, f64::INFINITY);
        check1_all("exp2", f64::NAN, f64::NAN);
        check1("exp2", 0.5, F16, 1.4140625);
        check1("exp2", 0.5, F32, 1.41421353816986083984375);
        check1("exp2", 15.0, F16, 32768.0);
        check1("exp2", 16.0, F16, f64::INFINITY);
        check1("exp2", 16.0, F32, 65536.0);
        check1("exp2", 128.0, F32, f64::INFINITY);
        check1("exp2", 128.0, F64, 2f64.powi(128));
        check1("exp2", -24.0, F16, 1.0 / 16777216.0); // smallest subnormal
        check1("exp2", -25.0, F16, 0.0); // half of it ties to zero
        check1("exp2", -25.0, F32, 2f64.powi(-25));
    }

    #[test]
    fn log2_semantics() {
        check1_all("log2", 8.0, 3.0);
        check1_all("log2", 1.0, 0.0);
        check1_all("log2", 0.5, -1.0);
        check1_all("log2", 0.0, f64::NEG_INFINITY);
        check1_all("log2", -0.0, f64::NEG_INFINITY);
        check1_all("log2", -1.0, f64::NAN);
        check1_all("log2", f64::INFINITY, f64::INFINITY);
        check1_all("log2", f64::NAN, f64::NAN);
        check1("log2", 3.0, F64, 3f64.log2());
        check1("log2", 3.0, F32, 1.58496248722076416015625);
        check1("log2", 3.0, F16, 1.5849609375);
        check1("log2", 1.0 / 16777216.0, F16, -24.0);
    }

    #[test]
    fn sin_cos_semantics() {
        check1_all("sin", 0.0, 0.0);
        check1_all("sin", -0.0, -0.0);
        check1_all("cos", 0.0, 1.0);
        check1_all("sin", f64::INFINITY, f64::NAN);
        check1_all("cos", f64::NAN, f64::NAN);
        check1("sin", 1.0, F64, 1f64.sin());
        check1("sin", 1.0, F32, 0.84147095680236816406250);
        check1("sin", 1.0, F16, 0.84130859375);
        // The argument is rounded first: pi is 3.140625 in f16.
        check1("sin", std::f64::consts::PI, F16, r16(3.140625f64.sin()));
        assert_eq!(r16(3.140625f64.sin()), 0.0009675025939941406);
        check1("cos", std::f64::consts::PI, F16, -1.0);
        check1("cos", std::f64::consts::PI, F64, -1.0);
        check("cos", &[v(&[0.0, std::f64::consts::PI])], F32, &[1.0, -1.0]);
    }

    #[test]
    fn floor_frac_abs_semantics() {
        check1_all("floor", 2.75, 2.0);
        check1_all("floor", -0.5, -1.0);
        check1_all("floor", -2.0, -2.0);
        check1_all("floor", -0.0, -0.0);
        check1_all("floor", f64::INFINITY, f64::INFINITY);
        check1_all("floor", f64::NAN, f64::NAN);
        check1("floor", 1000.3, F16, 1000.0); // 1000.3 enters as 1000.5
        check1("floor", 2049.0, F16, 2048.0); // enters as 2048
        check1("floor", 2049.0, F32, 2049.0);

        check1_all("frac", 2.75, 0.75);
        check1_all("frac", -0.25, 0.75);
        check1_all("frac", -2.0, 0.0);
        check1_all("frac", -0.0, 0.0);
        check1_all("frac", f64::INFINITY, f64::NAN);
        check1_all("frac", f64::NAN, f64::NAN);
        check1("frac", -1e-20, F64, 1.0); // 1 - 1e-20 rounds to 1
        check1("frac", -1e-4, F16, 1.0);
        check1("frac", -1e-4, F32, r32(1.0 + r32(-1e-4)));
        assert!(r32(1.0 + r32(-1e-4)) < 1.0);
        check1("frac", 0.1, F32, r32(0.1));
        check1("frac", 1e20, F64, 0.0);
        check1("frac", 1000.3, F16, 0.5);

        check1_all("abs", -3.0, 3.0);
        check1_all("abs", -0.0, 0.0);
        check1_all("abs", f64::NEG_INFINITY, f64::INFINITY);
        check1_all("abs", f64::NAN, f64::NAN);
        check1("abs", -0.1, F16, 0.0999755859375);
        check("abs", &[v(&[-1.0, 2.0, -0.0])], F64, &[1.0, 2.0, 0.0]);
    }

    #[test]
    fn min_max_semantics() {
        let s = Value::scalar;
        for p in Precision::ALL {
            check("min", &[s(1.0), s(2.0)], p, &[1.0]);
            check("max", &[s(1.0), s(2.0)], p, &[2.0]);
            check("min", &[s(f64::NAN), s(1.0)], p, &[1.0]);
            check("min", &[s(1.0), s(f64::NAN)], p, &[1.0]);
            check("max", &[s(f64::NAN), s(-1.0)], p, &[-1.0]);
            check("max", &[s(-1.0), s(f64::NAN)], p, &[-1.0]);
            check("min", &[s(f64::NAN), s(f64::NAN)], p, &[f64::NAN]);
            check("min", &[s(-0.0), s(0.0)], p, &[-0.0]);
            check("min", &[s(0.0), s(-0.0)], p, &[-0.0]);
            check("max", &[s(-0.0), s(0.0)], p, &[0.0]);
            check("max", &[s(0.0), s(-0.0)], p, &[0.0]);
            check("min", &[s(f64::NEG_INFINITY), s(0.0)], p, &[f64::NEG_INFINITY]);
            check("min", &[v(&[1.0, 5.0, 3.0]), s(2.0)], p, &[1.0, 2.0, 2.0]);
            check("max", &[s(2.0), v(&[1.0, 5.0, 3.0])], p, &[2.0, 5.0, 3.0]);
            check("max", &[v(&[1.0, 5.0]), v(&[4.0, 0.0])], p, &[4.0, 5.0]);
        }
        check("min", &[s(0.1), s(0.2)], F16, &[0.0999755859375]);
        check("max", &[s(0.1), s(0.2)], F32, &[r32(0.2)]);
    }

    #[test]
    fn clamp_semantics() {
        let s = Value::scalar;
        for p in Precision::ALL {
            check("clamp", &[s(5.0), s(0.0), s(1.0)], p, &[1.0]);
            check("clamp", &[s(-1.0), s(0.0), s(1.0)], p, &[0.0]);
            check("clamp", &[s(0.5), s(0.0), s(1.0)], p, &[0.5]);
            // lo > hi: hi, whatever x.
            check("clamp", &[s(0.5), s(1.0), s(0.0)], p, &[0.0]);
            check("clamp", &[s(-7.0), s(1.0), s(0.0)], p, &[0.0]);
            // NaN x gives lo; NaN bounds are ignored.
            check("clamp", &[s(f64::NAN), s(0.25), s(1.0)], p, &[0.25]);
            check("clamp", &[s(2.0), s(f64::NAN), s(1.0)], p, &[1.0]);
            check("clamp", &[s(2.0), s(0.0), s(f64::NAN)], p, &[2.0]);
            check("clamp", &[v(&[-1.0, 0.5, 2.0]), s(0.0), s(1.0)], p, &[0.0, 0.5, 1.0]);
            check("clamp", &[v(&[-1.0, 0.5, 2.0]), v(&[0.0, 0.75, 0.0]), s(1.0)], p, &[0.0, 0.75, 1.0]);
            check("clamp01", &[v(&[-1.0, 0.5, 2.0, f64::NAN])], p, &[0.0, 0.5, 1.0, 0.0]);
            check("clamp01", &[s(-0.0)], p, &[0.0]);
            check("clamp01", &[s(f64::INFINITY)], p, &[1.0]);
        }
        check("clamp01", &[s(0.1)], F16, &[0.0999755859375]);
        check("clamp", &[s(1.0 / 3.0), s(0.0), s(1.0)], F32, &[F32_THIRD]);
    }

    #[test]
    fn lerp_semantics() {
        let s = Value::scalar;
        for p in Precision::ALL {
            check("lerp", &[s(0.0), s(10.0), s(0.25)], p, &[2.5]);
            check("lerp", &[s(0.0), s(10.0), s(2.0)], p, &[20.0]);
            check("lerp", &[s(2.0), s(4.0), s(-1.0)], p, &[0.0]);
            check("lerp", &[v(&[0.0, 1.0]), v(&[1.0, 3.0]), s(0.5)], p, &[0.5, 2.0]);
            check("lerp", &[s(0.0), v(&[2.0, 4.0]), v(&[0.5, 0.25])], p, &[1.0, 1.0]);
            check("lerp", &[s(1.0), s(2.0), s(f64::NAN)], p, &[f64::NAN]);
        }
        check("lerp", &[s(0.0), s(1.0), s(1.0 / 3.0)], F16, &[F16_THIRD]);
        check("lerp", &[s(0.0), s(1.0), s(1.0 / 3.0)], F32, &[F32_THIRD]);
        // Evaluated as written: b - a loses b when |a| is huge.
        check("lerp", &[s(1e20), s(1.0), s(1.0)], F64, &[0.0]);
        check("lerp", &[s(0.0), s(60000.0), s(2.0)], F16, &[f64::INFINITY]);
        check("lerp", &[s(0.0), s(60000.0), s(2.0)], F32, &[120000.0]);
    }

    #[test]
    fn dot_length_distance_semantics() {
        let s = Value::scalar;
        for p in Precision::ALL {
            check("dot", &[v(&[1.0, 2.0, 3.0]), v(&[4.0, 5.0, 6.0])], p, &[32.0]);
            check("dot", &[s(3.0), s(-2.0)], p, &[-6.0]);
            check("dot", &[v(&[1.0, f64::NAN]), v(&[1.0, 0.0])], p, &[f64::NAN]);
            check("dot", &[v(&[f64::INFINITY, 1.0]), v(&[0.0, 1.0])], p, &[f64::NAN]);
            check("length", &[v(&[3.0, 4.0])], p, &[5.0]);
            check("length", &[v(&[0.0, -0.0, 0.0])], p, &[0.0]);
            check("length", &[s(-2.0)], p, &[2.0]);
            check("length", &[v(&[f64::INFINITY, 1.0])], p, &[f64::INFINITY]);
            check("length", &[v(&[f64::NAN, f64::INFINITY])], p, &[f64::NAN]);
            check("distance", &[v(&[1.0, 1.0]), v(&[4.0, 5.0])], p, &[5.0]);
            check("distance", &[v(&[1.0, 2.0, 3.0, 4.0]), v(&[1.0, 2.0, 3.0, 4.0])], p, &[0.0]);
        }
        // One rounding per built-in: the squares of 300 and 400 overflow
        // f16 (90000, 160000) but length does not.
        check("length", &[v(&[300.0, 400.0])], F16, &[500.0]);
        check("distance", &[v(&[300.0, 0.0]), v(&[0.0, -400.0])], F16, &[500.0]);
        check("dot", &[v(&[300.0, 400.0]), v(&[300.0, 400.0])], F16, &[f64::INFINITY]);
        check("dot", &[v(&[300.0, 400.0]), v(&[300.0, 400.0])], F32, &[250000.0]);
        check("length", &[v(&[1.0, 1.0])], F16, &[1.4140625]);
        check("length", &[v(&[1.0, 1.0])], F32, &[1.41421353816986083984375]);
        check("dot", &[v(&[0.1, 0.1]), v(&[1.0, 1.0])], F16, &[r16(2.0 * 0.0999755859375)]);
        // No spurious overflow or underflow in f64.
        check("length", &[v(&[3.0 * 2f64.powi(600), 4.0 * 2f64.powi(600)])], F64, &[5.0 * 2f64.powi(600)]);
        check("length", &[v(&[3.0 * 2f64.powi(-600), 4.0 * 2f64.powi(-600)])], F64, &[5.0 * 2f64.powi(-600)]);
        check("length", &[v(&[f64::MAX, f64::MAX])], F64, &[f64::INFINITY]);
        check("length", &[v(&[5e-324, 0.0])], F64, &[5e-324]);
    }

    #[test]
    fn normalize_semantics() {
        for p in Precision::ALL {
            check("normalize", &[v(&[0.0, 0.0, 0.0])], p, &[0.0, 0.0, 0.0]);
            check("normalize", &[v(&[-0.0, 0.0])], p, &[-0.0, 0.0]);
            check("normalize", &[v(&[0.0, 0.0, 5.0])], p, &[0.0, 0.0, 1.0]);
            check("normalize", &[Value::scalar(-2.0)], p, &[-1.0]);
            check("normalize", &[v(&[f64::INFINITY, 1.0])], p, &[f64::NAN, 0.0]);
            check("normalize", &[v(&[f64::NAN, 1.0])], p, &[f64::NAN, f64::NAN]);
            check("normalize", &[v(&[1.0, 1.0, 1.0, 1.0])], p, &[0.5; 4]);
        }
        check("normalize", &[v(&[3.0, 4.0])], F64, &[0.6, 0.8]);
        check("normalize", &[v(&[3.0, 4.0])], F32, &[r32(0.6), r32(0.8)]);
        check("normalize", &[v(&[3.0, 4.0])], F16, &[0.60009765625, 0.7998046875]);
        // f16: neither the squares (overflow) nor tiny inputs (underflow) matter.
        check("normalize", &[v(&[300.0, 400.0])], F16, &[0.60009765625, 0.7998046875]);
        check("normalize", &[v(&[1e-4, 0.0])], F16, &[1.0, 0.0]);
        // Scaling by a power of two changes nothing, even where the squares
        // underflow (2^-1000 squared is 0 in f64).
        let unit = comps(&c("normalize", &[v(&[1.0, 1.0])], F64));
        check("normalize", &[v(&[2f64.powi(-1000), 2f64.powi(-1000)])], F64, &unit);
        check("normalize", &[v(&[1e300, 0.0, 0.0])], F64, &[1.0, 0.0, 0.0]);
    }

    #[test]
    fn cross_semantics() {
        for p in Precision::ALL {
            check("cross", &[v(&[1.0, 0.0, 0.0]), v(&[0.0, 1.0, 0.0])], p, &[0.0, 0.0, 1.0]);
            check("cross", &[v(&[0.0, 1.0, 0.0]), v(&[1.0, 0.0, 0.0])], p, &[0.0, 0.0, -1.0]);
            check("cross", &[v(&[1.0, 2.0, 3.0]), v(&[1.0, 2.0, 3.0])], p, &[0.0, 0.0, 0.0]);
            check("cross", &[v(&[1.0, 2.0, 3.0]), v(&[4.0, 5.0, 6.0])], p, &[-3.0, 6.0, -3.0]);
        }
        check("cross", &[v(&[0.1, 0.0, 0.0]), v(&[0.0, 3.0, 0.0])], F16, &[0.0, 0.0, r16(0.0999755859375 * 3.0)]);
        check("cross", &[v(&[300.0, 0.0, 0.0]), v(&[0.0, 300.0, 0.0])], F16, &[0.0, 0.0, f64::INFINITY]);
    }

    #[test]
    fn select_semantics() {
        let (t, f) = (Value::Bool(true), Value::Bool(false));
        let (a, b) = (v(&[1.0, 2.0]), v(&[3.0, 4.0]));
        for p in Precision::ALL {
            assert_eq!(c("select", &[t, a, b], p), a);
            assert_eq!(c("select", &[f, a, b], p), b);
            assert_eq!(c("select", &[f, t, f], p), f);
            // A texture cannot be chosen at run time.
            let texrefs = [t, Value::Texref(3), Value::Texref(4)];
            assert!(call("select", &texrefs, p, &NoTextures, &FragmentInputs::default()).is_err());
            let m = Value::Matrix(Matrix::identity(4).unwrap());
            let z = Value::zero(Type::Matrix4).unwrap();
            assert_eq!(c("select", &[f, m, z], p), z);
        }
        // The chosen arm is rounded like any result.
        assert_eq!(c("select", &[t, Value::scalar(0.1), Value::scalar(0.0)], F16), Value::scalar(0.0999755859375));
        // Both arms are evaluated by the caller; a NaN in the other arm is harmless.
        assert_eq!(c("select", &[t, Value::scalar(1.0), Value::scalar(f64::NAN)], F64), Value::scalar(1.0));
    }

    #[test]
    fn rgb_alpha_semantics() {
        for p in Precision::ALL {
            check("rgb", &[v(&[1.0, 2.0, 3.0, 4.0])], p, &[1.0, 2.0, 3.0]);
            check("rgb", &[v(&[1.0, 2.0, 3.0])], p, &[1.0, 2.0, 3.0]);
            check("alpha", &[v(&[1.0, 2.0, 3.0, 4.0])], p, &[4.0]);
        }
        check("rgb", &[v(&[0.1, 0.0, 0.0, 1.0])], F16, &[0.0999755859375, 0.0, 0.0]);
        check("alpha", &[v(&[0.0, 0.0, 0.0, 0.1])], F32, &[r32(0.1)]);
        let tex = textures();
        let f = FragmentInputs::default();
        assert!(call("rgb", &[v(&[1.0, 2.0])], F64, &tex, &f).is_err());
        assert!(call("alpha", &[v(&[1.0, 2.0, 3.0])], F64, &tex, &f).is_err());
    }

    fn mat(n: usize, e: &[f64]) -> Value {
        Value::Matrix(Matrix::from_fn(n, |i, j| e[i * n + j]))
    }

    #[test]
    fn invert_semantics() {
        for p in Precision::ALL {
            let i3 = Value::Matrix(Matrix::identity(3).unwrap());
            assert_eq!(c("invert", &[i3], p), i3);
            // Scale and translate: exact inverse in every precision.
            let m = mat(4, &[2.0, 0.0, 0.0, 1.0, 0.0, 4.0, 0.0, 2.0, 0.0, 0.0, 0.5, 3.0, 0.0, 0.0, 0.0, 1.0]);
            let want = [0.5, 0.0, 0.0, -0.5, 0.0, 0.25, 0.0, -0.5, 0.0, 0.0, 2.0, -6.0, 0.0, 0.0, 0.0, 1.0];
            check_num("invert", &[m], p, &want);
            // A rotation about z by 90 degrees: the inverse is the transpose.
            let r = mat(3, &[0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
            check_num("invert", &[r], p, &[0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
            // Singular: all NaN.
            let s = mat(3, &[1.0, 2.0, 3.0, 2.0, 4.0, 6.0, 0.0, 0.0, 1.0]);
            check_num("invert", &[s], p, &[f64::NAN; 9]);
            check_num("invert", &[Value::zero(Type::Matrix4).unwrap()], p, &[f64::NAN; 16]);
            let inf = mat(3, &[f64::INFINITY, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
            check_num("invert", &[inf], p, &[f64::NAN; 9]);
        }
        // One rounding per entry: inverse of diag(3).
        let d = mat(3, &[3.0, 0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 3.0]);
        check_num("invert", &[d], F16, &[F16_THIRD, 0.0, 0.0, 0.0, F16_THIRD, 0.0, 0.0, 0.0, F16_THIRD]);
        check_num("invert", &[d], F32, &[F32_THIRD, 0.0, 0.0, 0.0, F32_THIRD, 0.0, 0.0, 0.0, F32_THIRD]);
        // A general 4×4: M × invert(M) is the identity to f64 rounding.
        let e = [4.0, 7.0, 2.0, 3.0, 0.0, 5.0, 1.0, 9.0, 8.0, 1.0, 6.0, 2.0, 3.0, 3.0, 5.0, 1.0];
        let m = mat(4, &e);
        let inv = c("invert", &[m], F64);
        let prod = comps(&binary(BinaryOp::Mul, &m, &inv, F64).unwrap());
        for (k, x) in prod.iter().enumerate() {
            let want = if k % 5 == 0 { 1.0 } else { 0.0 };
            assert!((x - want).abs() < 1e-12, "entry {k}: {x}");
        }
        assert_eq!(determinant(m.as_matrix().unwrap()), determinant(&transpose(m.as_matrix().unwrap())));
    }

    #[test]
    fn transpose_and_affine_semantics() {
        let m4: Vec<f64> = (0..16).map(|x| x as f64).collect();
        let t4: Vec<f64> = (0..16).map(|k| ((k % 4) * 4 + k / 4) as f64).collect();
        let a3 = [0.0, 1.0, 2.0, 4.0, 5.0, 6.0, 8.0, 9.0, 10.0];
        for p in Precision::ALL {
            check("transpose", &[mat(4, &m4)], p, &t4);
            check("transpose", &[mat(3, &a3)], p, &[0.0, 4.0, 8.0, 1.0, 5.0, 9.0, 2.0, 6.0, 10.0]);
            check("affine", &[mat(4, &m4)], p, &a3);
        }
        let tenth = mat(3, &[0.1; 9]);
        check("transpose", &[tenth], F16, &[0.0999755859375; 9]);
        let tex = textures();
        let f = FragmentInputs::default();
        assert!(call("affine", &[mat(3, &a3)], F64, &tex, &f).is_err());
        assert!(call("transpose", &[v(&[1.0, 2.0, 3.0])], F64, &tex, &f).is_err());
    }

    #[test]
    fn integrate_semantics() {
        let s = Value::scalar;
        // One value per light, summed in binding order.
        check("integrate", &[v(&[1.0, 2.0]), v(&[3.0, 4.0]), v(&[5.0, 6.0])], F64, &[9.0, 12.0]);
        check("integrate", &[s(0.5)], F64, &[0.5]);
        // Each addition is rounded: 0.1 + 0.2 ties to even in f16, then + 0.3.
        let three = [s(0.1), s(0.2), s(0.3)];
        let step = r16(r16(r16(0.1) + r16(0.2)) + r16(0.3));
        assert_eq!(step, 0.599609375);
        check("integrate", &three, F16, &[step]);
        check("integrate", &three, F32, &[r32(r32(r32(0.1) + r32(0.2)) + r32(0.3))]);
        check("integrate", &three, F64, &[0.1 + 0.2 + 0.3]);
        check("integrate", &[s(60000.0), s(60000.0), s(-60000.0)], F16, &[f64::INFINITY]);
        // Matrices add too; no lights gives the zero of the type.
        let i3 = Value::Matrix(Matrix::identity(3).unwrap());
        check("integrate", &[i3, i3], F64, &[2.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 2.0]);
        assert_eq!(integrate(&[], Type::Float(4), F64).unwrap(), v(&[0.0; 4]));
        assert_eq!(integrate(&[], Type::Clampf(3), F64).unwrap(), v(&[0.0; 3]));
        assert!(integrate(&[], Type::Bool, F64).is_err());
        assert!(integrate(&[s(1.0), v(&[1.0, 2.0])], Type::Float(1), F64).is_err());
        assert!(integrate(&[Value::Bool(true)], Type::Bool, F64).is_err());
        assert!(integrate(&[s(1.0)], Type::Float(2), F64).is_err());
    }

    #[test]
    fn fragment_builtins() {
        let tex = textures();
        let frag = FragmentInputs { xyz_screen: [1023.7, 0.5, 0.1, 1.0] };
        for p in Precision::ALL {
            let got = call("xyz_screen", &[], p, &tex, &frag).unwrap();
            assert_eq!(got, Value::Float(Vector::new(&frag.xyz_screen).unwrap().rounded(p)));
            check("ddx", &[v(&[1.0, 2.0, 3.0])], p, &[0.0; 3]);
            check("ddy", &[Value::scalar(f64::NAN)], p, &[0.0]);
        }
        let got = call("xyz_screen", &[], F16, &tex, &frag).unwrap();
        assert_eq!(comps(&got), vec![1023.5, 0.5, 0.0999755859375, 1.0]);
        assert!(call("xyz_screen", &[Value::scalar(1.0)], F64, &tex, &frag).is_err());
    }

    #[test]
    fn texture_builtins() {
        let tex = textures();
        let f = FragmentInputs::default();
        let t = |name: &str, unit: u32, coord: &[f64], p: Precision| {
            call(name, &[Value::Texref(unit), v(coord)], p, &tex, &f).map(|r| comps(&r))
        };
        // Unit 0: 2×2, texel i = (i, i/2, 0.25, 1), linear + repeat.
        assert_eq!(t("texture", 0, &[0.25, 0.75], F64).unwrap(), vec![2.0, 1.0, 0.25, 1.0]);
        assert_eq!(t("texture", 0, &[0.5, 0.5], F64).unwrap(), vec![1.5, 0.75, 0.25, 1.0]);
        // r of a float3 is ignored; a float4 is divided by q.
        assert_eq!(t("texture", 0, &[0.25, 0.75, 123.0], F64).unwrap(), vec![2.0, 1.0, 0.25, 1.0]);
        assert_eq!(t("texture", 0, &[0.5, 1.5, 7.0, 2.0], F64).unwrap(), vec![2.0, 1.0, 0.25, 1.0]);
        // Unit 1: 2×2×2, texel i = i.
        assert_eq!(t("texture3d", 1, &[0.75, 0.75, 0.75], F64).unwrap()[0], 7.0);
        assert_eq!(t("texture3d", 1, &[0.5, 0.5, 0.5], F64).unwrap()[0], 3.5);
        assert_eq!(t("texture3d", 1, &[1.5, 1.5, 1.5, 2.0], F64).unwrap()[0], 7.0);
        // Unit 2: 1×1 faces, face f = f / 10.
        assert_eq!(t("texturecube", 2, &[0.0, -3.0, 0.0], F32).unwrap()[0], r32(0.3));
        assert_eq!(t("texturecube", 2, &[0.0, 0.0, -1.0], F64).unwrap()[0], 0.5f32 as f64);
        // The result is rounded: face 1 holds 0.1f32.
        assert_eq!(t("texturecube", 2, &[-1.0, 0.0, 0.0], F16).unwrap()[0], 0.0999755859375);
        assert_eq!(t("texturecube", 2, &[-1.0, 0.0, 0.0], F64).unwrap()[0], 0.1f32 as f64);
        // Coordinates are rounded: 0.3 in f16 is 0.2998046875, u = 0.5996 → 91% texel 0.
        let got = t("texture", 0, &[0.3, 0.25], F16).unwrap()[0];
        assert_eq!(got, r16(r16(0.3) * 2.0 - 0.5));
        // Errors, not panics.
        assert!(matches!(t("texture", 7, &[0.0, 0.0], F64), Err(EvalError::MissingTexture(7))));
        assert!(matches!(t("texture", 1, &[0.0, 0.0], F64), Err(EvalError::TextureDim { unit: Some(1), .. })));
        assert!(matches!(t("texture3d", 0, &[0.0, 0.0, 0.0], F64), Err(EvalError::TextureDim { .. })));
        assert!(matches!(t("texturecube", 0, &[0.0, 0.0, 1.0], F64), Err(EvalError::TextureDim { .. })));
        assert!(matches!(t("texture3d", 1, &[0.0, 0.0], F64), Err(EvalError::Signature { .. })));
        assert!(matches!(
            call("texture", &[Value::Texref(0), v(&[0.0, 0.0])], F64, &NoTextures, &f),
            Err(EvalError::MissingTexture(0))
        ));
        let e = t("texture", 1, &[0.0, 0.0], F64).unwrap_err();
        assert_eq!(e.to_string(), "texture unit 1 holds a 3D texture, but this lookup needs a 2D one");
    }

    #[test]
    fn scalar_helpers_directly() {
        assert!(same(min(-0.0, 0.0), -0.0));
        assert!(same(max(-0.0, 0.0), 0.0));
        assert!(same(clamp01(f64::NAN), 0.0));
        assert!(pow(-1.0, 2.0).is_nan());
        assert_eq!(pow(0.0, 0.0), 1.0);
        assert_eq!(length(&[]), 0.0);
        assert_eq!(normalize(&[0.0, 0.0]).as_slice(), &[0.0, 0.0]);
        assert!(normalize(&[]).as_slice()[0].is_nan());
        assert!(normalize(&[1.0; 7]).len() == 4);
        assert_eq!(cross([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]);
        let m = Matrix::from_rows3([[2.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 4.0]]);
        assert_eq!(determinant(&m), 24.0);
        assert_eq!(affine(&m), m);
    }
}
