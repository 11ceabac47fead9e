//! Range analysis over the stage IR: an interval per float component of
//! every live node (with whether it may be NaN), from the ranges of the
//! inputs, and the operations whose operands' ranges reach a hazard —
//! a division by a value that may be zero, the square root or logarithm of
//! one that may be negative, a vector that may be zero normalized. The
//! intervals are sound (every value the program can compute lies inside)
//! and may be loose; a hazard is "may happen", not "does".

use crate::builtin::Builtin;
use crate::ops::{BinaryOp, UnaryOp};
use crate::program::{Handle, Input, Op, Program};
use crate::types::Type;

/// A closed interval of floats, its bounds possibly infinite; `nan`: the
/// value may be NaN as well.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Interval {
    pub lo: f64,
    pub hi: f64,
    pub nan: bool,
}

impl Interval {
    /// Any number (not NaN).
    pub const ANY: Interval = Interval { lo: f64::NEG_INFINITY, hi: f64::INFINITY, nan: false };
    pub const UNIT: Interval = Interval { lo: 0.0, hi: 1.0, nan: false };
    pub const SIGNED_UNIT: Interval = Interval { lo: -1.0, hi: 1.0, nan: false };

    pub fn new(lo: f64, hi: f64) -> Interval {
        Interval { lo, hi, nan: false }
    }

    pub fn point(x: f64) -> Interval {
        if x.is_nan() {
            Interval { nan: true, ..Interval::ANY }
        } else {
            Interval::new(x, x)
        }
    }

    pub fn contains(self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    fn join(self, o: Interval) -> Interval {
        Interval { lo: self.lo.min(o.lo), hi: self.hi.max(o.hi), nan: self.nan || o.nan }
    }

    fn meet(self, o: Interval) -> Interval {
        let (lo, hi) = (self.lo.max(o.lo), self.hi.min(o.hi));
        if lo > hi {
            // Only NaN could be left: keep the narrower bound's side.
            return Interval { lo: o.lo, hi: o.hi, nan: self.nan };
        }
        Interval { lo, hi, nan: self.nan }
    }

    /// From candidate bounds (NaN candidates are an unbounded side).
    fn hull(xs: &[f64], nan: bool) -> Interval {
        let lo = xs.iter().map(|&x| if x.is_nan() { f64::NEG_INFINITY } else { x }).fold(f64::INFINITY, f64::min);
        let hi = xs.iter().map(|&x| if x.is_nan() { f64::INFINITY } else { x }).fold(f64::NEG_INFINITY, f64::max);
        Interval { lo, hi, nan: nan || xs.iter().any(|x| x.is_nan()) }
    }

    fn add(self, o: Interval) -> Interval {
        Interval::hull(&[self.lo + o.lo, self.hi + o.hi], self.nan || o.nan)
    }

    fn neg(self) -> Interval {
        Interval { lo: -self.hi, hi: -self.lo, nan: self.nan }
    }

    fn sub(self, o: Interval) -> Interval {
        self.add(o.neg())
    }

    fn mul(self, o: Interval) -> Interval {
        // 0 × ∞ bounds a product of finite values by 0, not NaN.
        let m = |a: f64, b: f64| if a == 0.0 || b == 0.0 { 0.0 } else { a * b };
        let xs = [m(self.lo, o.lo), m(self.lo, o.hi), m(self.hi, o.lo), m(self.hi, o.hi)];
        Interval::hull(&xs, self.nan || o.nan)
    }

    fn div(self, o: Interval) -> Interval {
        if o.contains(0.0) {
            return Interval { nan: true, ..Interval::ANY };
        }
        let d = |a: f64, b: f64| if a.is_infinite() && b.is_infinite() { 0.0 } else { a / b };
        let xs = [d(self.lo, o.lo), d(self.lo, o.hi), d(self.hi, o.lo), d(self.hi, o.hi)];
        let mut r = Interval::hull(&xs, self.nan || o.nan);
        if (self.lo.is_infinite() || self.hi.is_infinite()) && (o.lo.is_infinite() || o.hi.is_infinite()) {
            r = Interval { nan: r.nan, ..Interval::ANY };
        }
        r
    }

    /// `f` monotonically increasing.
    fn map_up(self, f: impl Fn(f64) -> f64) -> Interval {
        Interval::hull(&[f(self.lo), f(self.hi)], self.nan)
    }
}

/// What may go wrong at an operation.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum HazardKind {
    /// `a / b` with `b` possibly zero.
    DivByZero,
    /// `sqrt(x)` with `x` possibly negative.
    SqrtNegative,
    /// `rsqrt(x)` with `x` possibly zero or negative.
    RsqrtNonPositive,
    /// `rcp(x)` with `x` possibly zero.
    RcpZero,
    /// `log2(x)` with `x` possibly zero or negative.
    LogNonPositive,
    /// `pow(b, e)` with `b` possibly negative.
    PowNegativeBase,
    /// `normalize(v)` with `v` possibly the zero vector.
    NormalizeZero,
}

/// A hazard at `node`, with the range of the operand that reaches it.
#[derive(Clone, Debug, PartialEq)]
pub struct Hazard {
    pub node: Handle,
    pub kind: HazardKind,
    pub operand: Vec<Interval>,
}

/// Every live node's range (`None`: not a float value, or dead) and the
/// hazards, in node order.
#[derive(Clone, Debug, Default)]
pub struct Ranges {
    pub values: Vec<Option<Vec<Interval>>>,
    pub hazards: Vec<Hazard>,
}

/// Float components of a value of type `ty` (a matrix's row by row).
fn width(ty: Type) -> usize {
    match ty {
        Type::Float(n) | Type::Clampf(n) => n as usize,
        Type::Matrix3 => 9,
        Type::Matrix4 => 16,
        _ => 0,
    }
}

/// What the language says of an input, where it says something: texture
/// coordinates and positions are any numbers, normals unit vectors,
/// `clampf` values in [0, 1], the viewport at least one pixel.
pub fn language_input(input: &Input, ty: Type) -> Vec<Interval> {
    use crate::predefined::Predefined;
    let n = width(ty);
    let all = |i: Interval| vec![i; n];
    if matches!(ty, Type::Clampf(_)) {
        return all(Interval::UNIT);
    }
    match input {
        // Components of the geometry's unit vectors (a zero normal is a
        // hard case the scenes model; lengths are not tracked yet).
        Input::Predefined(Predefined::ApiNormal | Predefined::ApiTangent | Predefined::ApiBinormal) => {
            all(Interval::SIGNED_UNIT)
        }
        Input::Viewport => vec![
            Interval::new(1.0, f64::INFINITY),
            Interval::new(1.0, f64::INFINITY),
            Interval::point(0.0),
            Interval::point(0.0),
        ],
        _ => all(Interval::ANY),
    }
}

/// Component `i` of `v`, a scalar broadcast.
fn at(v: &[Interval], i: usize) -> Interval {
    if v.len() == 1 {
        v[0]
    } else {
        v.get(i).copied().unwrap_or(Interval { nan: true, ..Interval::ANY })
    }
}

fn zip(a: &[Interval], b: &[Interval], f: impl Fn(Interval, Interval) -> Interval) -> Vec<Interval> {
    (0..a.len().max(b.len())).map(|i| f(at(a, i), at(b, i))).collect()
}

fn sum(xs: impl Iterator<Item = Interval>) -> Interval {
    xs.fold(Interval::point(0.0), Interval::add)
}

fn dot(a: &[Interval], b: &[Interval]) -> Interval {
    sum((0..a.len().max(b.len())).map(|i| at(a, i).mul(at(b, i))))
}

/// `n` × `n` matrix (row-major) times matrix or vector.
fn matmul(m: &[Interval], x: &[Interval], n: usize) -> Vec<Interval> {
    let cols = x.len() / n;
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..cols.max(1) {
            out.push(sum((0..n).map(|k| m[i * n + k].mul(at(x, k * cols.max(1) + j)))));
        }
    }
    out
}

fn square(x: Interval) -> Interval {
    if x.contains(0.0) {
        Interval::hull(&[0.0, x.lo * x.lo, x.hi * x.hi], x.nan)
    } else {
        x.mul(x)
    }
}

/// Analyses the live nodes of `p`, the inputs' ranges from `input`.
pub fn analyse(p: &Program, input: &dyn Fn(&Input, Type) -> Vec<Interval>) -> Ranges {
    let live = p.live();
    let mut values: Vec<Option<Vec<Interval>>> = vec![None; p.nodes.len()];
    let mut hazards = Vec::new();
    for (i, node) in p.nodes.iter().enumerate() {
        if !live[i] || width(node.ty) == 0 {
            continue;
        }
        let h = Handle(i as u32);
        let of = |x: &Handle| values[x.0 as usize].clone().unwrap_or_else(|| vec![Interval::ANY; width(p.node(*x).ty)]);
        let mut hazard = |kind: HazardKind, operand: &[Interval]| {
            hazards.push(Hazard { node: h, kind, operand: operand.to_vec() });
        };
        let n = width(node.ty);
        let r: Vec<Interval> = match &node.op {
            Op::Const(bits) => bits.iter().map(|b| Interval::point(b.get())).collect(),
            Op::Bool(_) => continue,
            Op::Input(inp) => input(inp, node.ty),
            Op::Unary(UnaryOp::Neg, a) => of(a).into_iter().map(Interval::neg).collect(),
            Op::Unary(UnaryOp::Not, _) => continue,
            Op::Binary(op, a, b) => {
                let (x, y) = (of(a), of(b));
                let (ta, tb) = (p.node(*a).ty, p.node(*b).ty);
                let matrix = |t: Type| matches!(t, Type::Matrix3 | Type::Matrix4);
                match op {
                    BinaryOp::Mul if matrix(ta) && (matrix(tb) || x.len() != 1 && y.len() != 1) => {
                        matmul(&x, &y, if ta == Type::Matrix3 { 3 } else { 4 })
                    }
                    BinaryOp::Add => zip(&x, &y, Interval::add),
                    BinaryOp::Sub => zip(&x, &y, Interval::sub),
                    BinaryOp::Mul => zip(&x, &y, Interval::mul),
                    BinaryOp::Div => {
                        if y.iter().any(|c| c.contains(0.0)) {
                            hazard(HazardKind::DivByZero, &y);
                        }
                        zip(&x, &y, Interval::div)
                    }
                    _ => continue,
                }
            }
            Op::Index(a, k) => {
                let v = of(a);
                let k = *k as usize;
                match p.node(*a).ty {
                    Type::Matrix3 => v[k * 3..k * 3 + 3].to_vec(),
                    Type::Matrix4 => v[k * 4..k * 4 + 4].to_vec(),
                    _ => vec![at(&v, k)],
                }
            }
            Op::Construct(parts) | Op::Rows(parts) => parts.iter().flat_map(of).collect(),
            // An interpolant lies between the vertices' values.
            Op::Promote(a) => of(a),
            Op::Call(b, args) => {
                let a: Vec<Vec<Interval>> = args.iter().map(of).collect();
                let first = a.first().cloned().unwrap_or_default();
                let each = |f: &dyn Fn(Interval) -> Interval| first.iter().map(|&c| f(c)).collect::<Vec<_>>();
                match b {
                    Builtin::Texture | Builtin::Texture3d | Builtin::TextureCube => vec![Interval::UNIT; 4],
                    Builtin::XyzScreen => {
                        vec![
                            Interval::new(0.0, f64::INFINITY),
                            Interval::new(0.0, f64::INFINITY),
                            Interval::UNIT,
                            Interval::point(1.0),
                        ]
                    }
                    Builtin::Abs => each(&|c| {
                        if c.lo >= 0.0 {
                            c
                        } else if c.hi <= 0.0 {
                            c.neg()
                        } else {
                            Interval { lo: 0.0, hi: (-c.lo).max(c.hi), nan: c.nan }
                        }
                    }),
                    Builtin::Floor => each(&|c| c.map_up(f64::floor)),
                    Builtin::Frac => {
                        each(&|c| Interval { nan: c.nan || c.lo.is_infinite() || c.hi.is_infinite(), ..Interval::UNIT })
                    }
                    Builtin::Sqrt => {
                        if first.iter().any(|c| c.lo < 0.0) {
                            hazard(HazardKind::SqrtNegative, &first);
                        }
                        each(&|c| Interval {
                            nan: c.nan || c.lo < 0.0,
                            ..c.meet(Interval::new(0.0, f64::INFINITY)).map_up(f64::sqrt)
                        })
                    }
                    Builtin::Rsqrt => {
                        if first.iter().any(|c| c.lo <= 0.0) {
                            hazard(HazardKind::RsqrtNonPositive, &first);
                        }
                        each(&|c| {
                            if c.lo > 0.0 {
                                Interval::hull(&[1.0 / c.hi.sqrt(), 1.0 / c.lo.sqrt()], c.nan)
                            } else {
                                Interval { nan: true, ..Interval::ANY }
                            }
                        })
                    }
                    Builtin::Rcp => {
                        if first.iter().any(|c| c.contains(0.0)) {
                            hazard(HazardKind::RcpZero, &first);
                        }
                        each(&|c| Interval::point(1.0).div(c))
                    }
                    Builtin::Log2 => {
                        if first.iter().any(|c| c.lo <= 0.0) {
                            hazard(HazardKind::LogNonPositive, &first);
                        }
                        each(&|c| {
                            if c.lo > 0.0 {
                                c.map_up(f64::log2)
                            } else {
                                Interval { nan: true, ..Interval::ANY }
                            }
                        })
                    }
                    Builtin::Exp2 => each(&|c| c.map_up(f64::exp2)),
                    Builtin::Pow => {
                        if first.iter().any(|c| c.lo < 0.0) {
                            hazard(HazardKind::PowNegativeBase, &first);
                        }
                        vec![Interval { nan: first.iter().any(|c| c.lo < 0.0 || c.nan), ..Interval::ANY }; n]
                    }
                    Builtin::Sin | Builtin::Cos => each(&|c| Interval {
                        nan: c.nan || c.lo.is_infinite() || c.hi.is_infinite(),
                        ..Interval::SIGNED_UNIT
                    }),
                    Builtin::Min | Builtin::Max => {
                        let up = *b == Builtin::Max;
                        zip(&a[0], &a[1], |x, y| Interval {
                            lo: if up { x.lo.max(y.lo) } else { x.lo.min(y.lo) },
                            hi: if up { x.hi.max(y.hi) } else { x.hi.min(y.hi) },
                            nan: x.nan && y.nan,
                        })
                    }
                    Builtin::Clamp => (0..n)
                        .map(|i| {
                            let (x, lo, hi) = (at(&a[0], i), at(&a[1], i), at(&a[2], i));
                            Interval { lo: x.lo.max(lo.lo).min(hi.hi), hi: x.hi.min(hi.hi).max(lo.lo), nan: x.nan }
                        })
                        .collect(),
                    Builtin::Clamp01 => each(&|c| Interval { nan: c.nan, ..c.meet(Interval::UNIT) }),
                    Builtin::Lerp => (0..n)
                        .map(|i| {
                            let (x, y, t) = (at(&a[0], i), at(&a[1], i), at(&a[2], i));
                            x.add(y.sub(x).mul(t))
                        })
                        .collect(),
                    Builtin::Dot => vec![dot(&a[0], &a[1])],
                    Builtin::Length => vec![sum(first.iter().map(|&c| square(c))).map_up(f64::sqrt)],
                    Builtin::Distance => {
                        vec![sum(zip(&a[0], &a[1], Interval::sub).into_iter().map(square)).map_up(f64::sqrt)]
                    }
                    Builtin::Normalize => {
                        if first.iter().all(|c| c.contains(0.0)) {
                            hazard(HazardKind::NormalizeZero, &first);
                        }
                        let nan = first.iter().all(|c| c.contains(0.0)) || first.iter().any(|c| c.nan);
                        vec![Interval { nan, ..Interval::SIGNED_UNIT }; n]
                    }
                    Builtin::Cross => {
                        let (x, y) = (&a[0], &a[1]);
                        let c = |i: usize, j: usize| at(x, i).mul(at(y, j)).sub(at(x, j).mul(at(y, i)));
                        vec![c(1, 2), c(2, 0), c(0, 1)]
                    }
                    Builtin::Select => a[1].iter().zip(&a[2]).map(|(x, y)| x.join(*y)).collect(),
                    Builtin::Rgb => first[..3.min(first.len())].to_vec(),
                    Builtin::Alpha => vec![at(&first, 3)],
                    Builtin::Transpose => {
                        let k = if n == 9 { 3 } else { 4 };
                        (0..n).map(|i| first[(i % k) * k + i / k]).collect()
                    }
                    _ => vec![Interval { nan: true, ..Interval::ANY }; n],
                }
            }
        };
        let mut r = r;
        r.resize(n, Interval { nan: true, ..Interval::ANY });
        if matches!(node.ty, Type::Clampf(_)) {
            r = r.into_iter().map(|c| Interval { nan: c.nan, ..c.meet(Interval::UNIT) }).collect();
        }
        values[i] = Some(r);
    }
    Ranges { values, hazards }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic_bounds_hold_their_values() {
        let a = Interval::new(-2.0, 3.0);
        let b = Interval::new(1.0, 4.0);
        assert_eq!(a.add(b), Interval::new(-1.0, 7.0));
        assert_eq!(a.sub(b), Interval::new(-6.0, 2.0));
        assert_eq!(a.mul(b), Interval::new(-8.0, 12.0));
        assert_eq!(a.div(b), Interval::new(-2.0, 3.0));
        assert!(b.div(a).nan && b.div(a).lo == f64::NEG_INFINITY, "dividing by a range holding 0");
        assert_eq!(square(a), Interval::new(0.0, 9.0));
        // Unbounded operands stay sound.
        assert_eq!(Interval::ANY.mul(Interval::point(0.0)), Interval::point(0.0));
        assert_eq!(Interval::new(1.0, f64::INFINITY).add(Interval::point(1.0)), Interval::new(2.0, f64::INFINITY));
    }
}
