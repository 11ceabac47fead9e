//! Run-time values of RTSL, stored as `f64` whatever the precision.

use crate::types::Type;

use super::precision::Precision;
use super::EvalError;

/// A float vector of 1 to 4 components (`float` is a 1-vector).
///
/// The length is always 1..=4 (the constructors check it); unused slots
/// are zero, so derived equality compares only meaningful components.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Vector {
    len: u8,
    c: [f64; 4],
}

impl Vector {
    /// `None` unless 1 to 4 components are given.
    pub fn new(comps: &[f64]) -> Option<Vector> {
        if comps.is_empty() || comps.len() > 4 {
            return None;
        }
        let mut c = [0.0; 4];
        c[..comps.len()].copy_from_slice(comps);
        Some(Vector { len: comps.len() as u8, c })
    }

    pub fn scalar(x: f64) -> Vector {
        Vector { len: 1, c: [x, 0.0, 0.0, 0.0] }
    }

    /// `len` copies of `x`; `None` unless `len` is 1..=4.
    pub fn splat(x: f64, len: usize) -> Option<Vector> {
        if len == 0 || len > 4 {
            return None;
        }
        Vector::new(&[x; 4][..len])
    }

    #[allow(clippy::len_without_is_empty)]
    pub fn len(&self) -> usize {
        self.len as usize
    }

    pub fn as_slice(&self) -> &[f64] {
        &self.c[..self.len as usize]
    }

    pub fn get(&self, i: usize) -> Option<f64> {
        self.as_slice().get(i).copied()
    }

    /// Component `i`, or component 0 of a 1-vector (scalar broadcast).
    pub(crate) fn bcast(&self, i: usize) -> f64 {
        if self.len == 1 {
            self.c[0]
        } else {
            self.c[i.min(3)]
        }
    }

    pub fn map(&self, f: impl Fn(f64) -> f64) -> Vector {
        let mut out = *self;
        for x in &mut out.c[..self.len as usize] {
            *x = f(*x);
        }
        out
    }

    /// A vector of `len` components `f(0)`, `f(1)`, …; `len` is clamped to 1..=4.
    pub(crate) fn from_fn(len: usize, f: impl Fn(usize) -> f64) -> Vector {
        let len = len.clamp(1, 4);
        let mut c = [0.0; 4];
        for (i, x) in c.iter_mut().enumerate().take(len) {
            *x = f(i);
        }
        Vector { len: len as u8, c }
    }

    pub fn rounded(&self, p: Precision) -> Vector {
        self.map(|x| p.round(x))
    }
}

/// A square matrix of 3 or 4 rows, stored by rows as the language writes it
/// (`{{row0}, {row1}, …}`): `m[i]` is row i and `m * v` multiplies by a
/// column vector, `(m * v)[i] = dot(m[i], v)`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Matrix {
    n: u8,
    rows: [[f64; 4]; 4],
}

impl Matrix {
    /// `None` unless there are 3 rows of 3 or 4 rows of 4 numbers.
    pub fn new(rows: &[&[f64]]) -> Option<Matrix> {
        let n = rows.len();
        if !(n == 3 || n == 4) || rows.iter().any(|r| r.len() != n) {
            return None;
        }
        let mut m = [[0.0; 4]; 4];
        for (dst, src) in m.iter_mut().zip(rows) {
            dst[..n].copy_from_slice(src);
        }
        Some(Matrix { n: n as u8, rows: m })
    }

    pub fn from_rows3(r: [[f64; 3]; 3]) -> Matrix {
        Matrix::from_fn(3, |i, j| r[i][j])
    }

    pub fn from_rows4(r: [[f64; 4]; 4]) -> Matrix {
        Matrix { n: 4, rows: r }
    }

    pub fn identity(n: usize) -> Option<Matrix> {
        (n == 3 || n == 4).then(|| Matrix::from_fn(n, |i, j| if i == j { 1.0 } else { 0.0 }))
    }

    /// `n` is 3 unless it is 4.
    pub(crate) fn from_fn(n: usize, f: impl Fn(usize, usize) -> f64) -> Matrix {
        let n = if n == 4 { 4 } else { 3 };
        let mut m = [[0.0; 4]; 4];
        for (i, row) in m.iter_mut().enumerate().take(n) {
            for (j, x) in row.iter_mut().enumerate().take(n) {
                *x = f(i, j);
            }
        }
        Matrix { n: n as u8, rows: m }
    }

    /// 3 or 4.
    pub fn size(&self) -> usize {
        self.n as usize
    }

    pub fn get(&self, row: usize, col: usize) -> Option<f64> {
        let n = self.size();
        (row < n && col < n).then(|| self.rows[row][col])
    }

    /// Entry (row, col); both must be below `size()` (callers iterate `0..n`).
    pub(crate) fn at(&self, row: usize, col: usize) -> f64 {
        self.rows[row.min(3)][col.min(3)]
    }

    pub fn row(&self, i: usize) -> Option<Vector> {
        (i < self.size()).then(|| Vector::from_fn(self.size(), |j| self.rows[i][j]))
    }

    pub fn map(&self, f: impl Fn(f64) -> f64) -> Matrix {
        Matrix::from_fn(self.size(), |i, j| f(self.rows[i][j]))
    }

    pub fn rounded(&self, p: Precision) -> Matrix {
        self.map(|x| p.round(x))
    }

    pub fn ty(&self) -> Type {
        if self.n == 4 {
            Type::Matrix4
        } else {
            Type::Matrix3
        }
    }
}

/// One RTSL value. `clampf` values are floats (see [`coerce`]); a `texref`
/// is the index of a texture unit.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Value {
    Float(Vector),
    Bool(bool),
    Matrix(Matrix),
    Texref(u32),
}

impl Value {
    pub fn scalar(x: f64) -> Value {
        Value::Float(Vector::scalar(x))
    }

    /// A float vector of 1 to 4 components, `None` otherwise.
    pub fn vector(comps: &[f64]) -> Option<Value> {
        Vector::new(comps).map(Value::Float)
    }

    /// The language type (`float`…`float4`, `bool`, `matrix3`, `matrix4`,
    /// `texref`); never `clampf`, which is a float after [`coerce`].
    pub fn ty(&self) -> Type {
        match self {
            Value::Float(v) => Type::Float(v.len),
            Value::Bool(_) => Type::Bool,
            Value::Matrix(m) => m.ty(),
            Value::Texref(_) => Type::Texref,
        }
    }

    pub fn as_vector(&self) -> Option<&Vector> {
        match self {
            Value::Float(v) => Some(v),
            _ => None,
        }
    }

    /// The number, for a 1-component float.
    pub fn as_scalar(&self) -> Option<f64> {
        match self {
            Value::Float(v) if v.len == 1 => Some(v.c[0]),
            _ => None,
        }
    }

    pub fn as_bool(&self) -> Option<bool> {
        match self {
            Value::Bool(b) => Some(*b),
            _ => None,
        }
    }

    pub fn as_matrix(&self) -> Option<&Matrix> {
        match self {
            Value::Matrix(m) => Some(m),
            _ => None,
        }
    }

    pub fn as_texref(&self) -> Option<u32> {
        match self {
            Value::Texref(t) => Some(*t),
            _ => None,
        }
    }

    /// Every float component rounded to `p`; bools and texrefs unchanged.
    pub fn rounded(&self, p: Precision) -> Value {
        match self {
            Value::Float(v) => Value::Float(v.rounded(p)),
            Value::Matrix(m) => Value::Matrix(m.rounded(p)),
            other => *other,
        }
    }

    /// Whether every float component is finite (bools and texrefs are).
    pub fn is_finite(&self) -> bool {
        match self {
            Value::Float(v) => v.as_slice().iter().all(|c| c.is_finite()),
            Value::Matrix(m) => {
                (0..m.size()).all(|i| m.row(i).is_some_and(|r| r.as_slice().iter().all(|c| c.is_finite())))
            }
            Value::Bool(_) | Value::Texref(_) => true,
        }
    }

    /// The zero of a float or matrix type (`clampf` gives float zeros).
    pub fn zero(ty: Type) -> Option<Value> {
        match ty.arith() {
            Type::Float(n) => Vector::splat(0.0, n as usize).map(Value::Float),
            Type::Matrix3 => Some(Value::Matrix(Matrix::from_fn(3, |_, _| 0.0))),
            Type::Matrix4 => Some(Value::Matrix(Matrix::from_fn(4, |_, _| 0.0))),
            _ => None,
        }
    }
}

impl From<f64> for Value {
    fn from(x: f64) -> Value {
        Value::scalar(x)
    }
}

impl From<bool> for Value {
    fn from(b: bool) -> Value {
        Value::Bool(b)
    }
}

impl<const N: usize> From<[f64; N]> for Value {
    /// Arrays of 1 to 4 numbers; other lengths keep the first four (an
    /// empty array gives the scalar 0).
    fn from(a: [f64; N]) -> Value {
        Value::Float(Vector::from_fn(N, |i| a.get(i).copied().unwrap_or(0.0)))
    }
}

impl From<Matrix> for Value {
    fn from(m: Matrix) -> Value {
        Value::Matrix(m)
    }
}

fn write_list(f: &mut std::fmt::Formatter<'_>, xs: &[f64]) -> std::fmt::Result {
    f.write_str("{")?;
    for (i, x) in xs.iter().enumerate() {
        if i > 0 {
            f.write_str(", ")?;
        }
        write!(f, "{x}")?;
    }
    f.write_str("}")
}

/// Brace notation, as the language writes constructors: `{1, 2, 3}`,
/// `{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}`, `true`, `texref(2)`; a scalar is
/// written bare.
impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Float(v) if v.len == 1 => write!(f, "{}", v.c[0]),
            Value::Float(v) => write_list(f, v.as_slice()),
            Value::Bool(b) => write!(f, "{b}"),
            Value::Texref(t) => write!(f, "texref({t})"),
            Value::Matrix(m) => {
                f.write_str("{")?;
                for i in 0..m.size() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write_list(f, &m.rows[i][..m.size()])?;
                }
                f.write_str("}")
            }
        }
    }
}

/// `base[index]`: a component of a float2…float4 (a `float`) or a row of a
/// matrix (a `float3` or `float4`). The index must be a `float` whose value
/// is a whole number in range, as the checker requires of constant indices;
/// anything else is an [`EvalError::Index`] (never a panic).
pub fn index(base: &Value, index: &Value, p: Precision) -> Result<Value, EvalError> {
    let bad = || EvalError::Index { base: base.ty(), index: index.as_scalar().unwrap_or(f64::NAN) };
    let i = index.as_scalar().ok_or_else(bad)?;
    let n = match base {
        Value::Float(v) if v.len() >= 2 => v.len(),
        Value::Matrix(m) => m.size(),
        _ => return Err(bad()),
    };
    if !(i.fract() == 0.0 && i >= 0.0 && i < n as f64) {
        return Err(bad());
    }
    let k = i as usize;
    match base {
        Value::Float(v) => v.get(k).map(|x| Value::scalar(p.round(x))).ok_or_else(bad),
        Value::Matrix(m) => m.row(k).map(|r| Value::Float(r.rounded(p))).ok_or_else(bad),
        _ => Err(bad()),
    }
}

/// A brace constructor `{e0, e1, …}`.
///
/// Without `rows` the elements are floats (scalars or vectors) and
/// **concatenate**: `{v3, 1}` is a float4; 1 to 4 components in all. With
/// `rows` (every element was itself a brace list) the elements are the rows
/// of a matrix: 3 float3 rows give a matrix3, 4 float4 rows a matrix4.
pub fn construct(elems: &[Value], rows: bool, p: Precision) -> Result<Value, EvalError> {
    let bad = || EvalError::Construct { elems: elems.iter().map(Value::ty).collect(), rows };
    if rows {
        let n = elems.len();
        if !(n == 3 || n == 4) {
            return Err(bad());
        }
        let mut m = [[0.0; 4]; 4];
        for (dst, e) in m.iter_mut().zip(elems) {
            match e {
                Value::Float(v) if v.len() == n => dst[..n].copy_from_slice(v.as_slice()),
                _ => return Err(bad()),
            }
        }
        let m = if n == 4 { Matrix::from_rows4(m) } else { Matrix::from_fn(3, |i, j| m[i][j]) };
        return Ok(Value::Matrix(m.rounded(p)));
    }
    let mut comps = Vec::with_capacity(4);
    for e in elems {
        match e {
            Value::Float(v) => comps.extend_from_slice(v.as_slice()),
            _ => return Err(bad()),
        }
        if comps.len() > 4 {
            return Err(bad());
        }
    }
    Vector::new(&comps).map(|v| Value::Float(v.rounded(p))).ok_or_else(bad)
}

/// A value stored where type `to` is declared (declaration, assignment,
/// parameter passing). `clampf` targets clamp each component to [0, 1] with
/// the semantics of `clamp01` (NaN becomes 0); the result is then a float
/// value. Anything not assignable is an [`EvalError::Coerce`].
pub fn coerce(v: &Value, to: Type, p: Precision) -> Result<Value, EvalError> {
    if v.ty().arith() != to.arith() {
        return Err(EvalError::Coerce { from: v.ty(), to });
    }
    let v = v.rounded(p);
    Ok(match (to, v) {
        (Type::Clampf(_), Value::Float(x)) => Value::Float(x.map(super::functions::clamp01)),
        (_, v) => v,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use Precision::*;

    #[test]
    fn vector_invariants() {
        assert!(Vector::new(&[]).is_none());
        assert!(Vector::new(&[0.0; 5]).is_none());
        assert!(Vector::splat(1.0, 0).is_none());
        assert!(Vector::splat(1.0, 9).is_none());
        assert_eq!(Vector::splat(2.0, 3).unwrap().as_slice(), &[2.0, 2.0, 2.0]);
        let v = Vector::new(&[1.0, 2.0]).unwrap();
        assert_eq!(v.get(1), Some(2.0));
        assert_eq!(v.get(2), None);
        assert_eq!(Value::from([1.0, 2.0, 3.0]).ty(), Type::Float(3));
        assert_eq!(Value::from(1.0).ty(), Type::Float(1));
        assert_eq!(Value::from([0.0; 0]).ty(), Type::Float(1));
    }

    #[test]
    fn matrix_invariants() {
        assert!(Matrix::new(&[&[1.0, 2.0], &[3.0, 4.0]]).is_none());
        assert!(Matrix::new(&[&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0], &[1.0, 2.0]]).is_none());
        let m = Matrix::new(&[&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0], &[7.0, 8.0, 9.0]]).unwrap();
        assert_eq!(m.ty(), Type::Matrix3);
        assert_eq!(m.get(1, 2), Some(6.0));
        assert_eq!(m.get(3, 0), None);
        assert_eq!(m.row(2).unwrap().as_slice(), &[7.0, 8.0, 9.0]);
        assert!(m.row(3).is_none());
        assert_eq!(Matrix::identity(4).unwrap().get(3, 3), Some(1.0));
        assert!(Matrix::identity(2).is_none());
    }

    #[test]
    fn display_uses_braces() {
        assert_eq!(Value::from([1.0, 0.5]).to_string(), "{1, 0.5}");
        assert_eq!(Value::from(2.5).to_string(), "2.5");
        assert_eq!(Value::Bool(true).to_string(), "true");
        assert_eq!(Value::Texref(3).to_string(), "texref(3)");
        let m = Matrix::identity(3).unwrap();
        assert_eq!(Value::Matrix(m).to_string(), "{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}");
    }

    #[test]
    fn indexing() {
        let v = Value::from([1.0, 2.0, 3.0, 4.0]);
        assert_eq!(index(&v, &Value::from(3.0), F64).unwrap(), Value::from(4.0));
        assert_eq!(index(&v, &Value::from(-0.0), F64).unwrap(), Value::from(1.0));
        for bad in [4.0, -1.0, 1.5, f64::NAN, f64::INFINITY] {
            assert!(matches!(index(&v, &Value::from(bad), F64), Err(EvalError::Index { .. })), "{bad}");
        }
        assert!(index(&v, &Value::from([1.0, 2.0]), F64).is_err());
        assert!(index(&v, &Value::Bool(true), F64).is_err());
        assert!(index(&Value::from(1.0), &Value::from(0.0), F64).is_err());
        assert!(index(&Value::Bool(true), &Value::from(0.0), F64).is_err());
        assert!(index(&Value::Texref(0), &Value::from(0.0), F64).is_err());
        let m = Matrix::new(&[&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0], &[7.0, 8.0, 9.0]]).unwrap();
        assert_eq!(index(&Value::Matrix(m), &Value::from(1.0), F64).unwrap(), Value::from([4.0, 5.0, 6.0]));
        assert!(index(&Value::Matrix(m), &Value::from(3.0), F64).is_err());
        // The component is rounded like every operation result.
        let w = Value::from([0.1, 0.2]);
        assert_eq!(index(&w, &Value::from(0.0), F16).unwrap(), Value::from(0.0999755859375));
    }

    #[test]
    fn construction_concatenates() {
        let v3 = Value::from([1.0, 2.0, 3.0]);
        assert_eq!(construct(&[v3, Value::from(1.0)], false, F64).unwrap(), Value::from([1.0, 2.0, 3.0, 1.0]));
        let two = Value::from([5.0, 6.0]);
        assert_eq!(construct(&[two, two], false, F64).unwrap(), Value::from([5.0, 6.0, 5.0, 6.0]));
        assert_eq!(construct(&[Value::from(7.0)], false, F64).unwrap(), Value::from(7.0));
        assert!(construct(&[], false, F64).is_err());
        assert!(construct(&[v3, two], false, F64).is_err());
        assert!(construct(&[Value::Bool(true)], false, F64).is_err());
        assert!(construct(&[Value::Matrix(Matrix::identity(3).unwrap())], false, F64).is_err());
        assert!(construct(&[Value::Texref(1)], false, F64).is_err());
        assert_eq!(construct(&[Value::from(1.0 / 3.0)], false, F16).unwrap(), Value::from(0.333251953125));
    }

    #[test]
    fn construction_of_matrices_by_rows() {
        let r = |a: f64| Value::from([a, a + 1.0, a + 2.0]);
        let m = construct(&[r(0.0), r(3.0), r(6.0)], true, F64).unwrap();
        let m = m.as_matrix().unwrap();
        assert_eq!(m.ty(), Type::Matrix3);
        assert_eq!(m.get(1, 0), Some(3.0));
        assert_eq!(m.get(0, 2), Some(2.0));
        let r4 = |a: f64| Value::from([a, 0.0, 0.0, 1.0]);
        let m4 = construct(&[r4(1.0), r4(2.0), r4(3.0), r4(4.0)], true, F64).unwrap();
        assert_eq!(m4.ty(), Type::Matrix4);
        assert_eq!(m4.as_matrix().unwrap().get(3, 0), Some(4.0));
        assert!(construct(&[r(0.0), r(0.0)], true, F64).is_err());
        assert!(construct(&[r(0.0), r(0.0), r4(0.0)], true, F64).is_err());
        assert!(construct(&[r4(0.0), r4(0.0), r4(0.0)], true, F64).is_err());
        assert!(construct(&[r(0.0), r(0.0), Value::Bool(false)], true, F64).is_err());
    }

    #[test]
    fn coercion_to_clampf() {
        let v = Value::from([-0.5, 0.25, 2.0]);
        assert_eq!(coerce(&v, Type::Clampf(3), F64).unwrap(), Value::from([0.0, 0.25, 1.0]));
        assert_eq!(coerce(&Value::from(f64::NAN), Type::Clampf(1), F64).unwrap(), Value::from(0.0));
        assert_eq!(coerce(&v, Type::Float(3), F64).unwrap(), v);
        assert!(coerce(&v, Type::Float(4), F64).is_err());
        assert!(coerce(&v, Type::Clampf(4), F64).is_err());
        assert!(coerce(&Value::Bool(true), Type::Float(1), F64).is_err());
        assert_eq!(coerce(&Value::Texref(2), Type::Texref, F64).unwrap(), Value::Texref(2));
        assert_eq!(coerce(&Value::from(0.1), Type::Float(1), F32).unwrap(), Value::from(0.1f32 as f64));
    }

    #[test]
    fn zeros() {
        assert_eq!(Value::zero(Type::Float(3)), Some(Value::from([0.0; 3])));
        assert_eq!(Value::zero(Type::Clampf(1)), Some(Value::from(0.0)));
        assert_eq!(Value::zero(Type::Matrix4).unwrap().ty(), Type::Matrix4);
        assert_eq!(Value::zero(Type::Bool), None);
        assert_eq!(Value::zero(Type::Texref), None);
        assert_eq!(Value::zero(Type::Error), None);
    }
}
