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

    /// The smallest interval holding both.
    pub fn join(self, o: Interval) -> Interval {
        Interval { lo: self.lo.min(o.lo), hi: self.hi.max(o.hi), nan: self.nan || o.nan }
    }

    /// Both at once; `o`'s bounds where they do not overlap.
    pub fn meet(self, o: Interval) -> Interval {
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

    /// Bounds are values too: an infinite bound may be reached (a
    /// reciprocal of 0), so ∞ - ∞ and 0 × ∞ may be NaN.
    fn add(self, o: Interval) -> Interval {
        let opposite = self.hi == f64::INFINITY && o.lo == f64::NEG_INFINITY
            || self.lo == f64::NEG_INFINITY && o.hi == f64::INFINITY;
        Interval::hull(&[self.lo + o.lo, self.hi + o.hi], self.nan || o.nan || opposite)
    }

    fn infinite(self) -> bool {
        self.lo.is_infinite() || self.hi.is_infinite()
    }

    fn neg(self) -> Interval {
        Interval { lo: -self.hi, hi: -self.lo, nan: self.nan }
    }

    fn sub(self, o: Interval) -> Interval {
        self.add(o.neg())
    }

    fn mul(self, o: Interval) -> Interval {
        // A 0 × ∞ bound is 0 for the finite values (NaN is flagged apart).
        let m = |a: f64, b: f64| if a == 0.0 || b == 0.0 { 0.0 } else { a * b };
        let xs = [m(self.lo, o.lo), m(self.lo, o.hi), m(self.hi, o.lo), m(self.hi, o.hi)];
        let zero_inf = self.infinite() && o.contains(0.0) || o.infinite() && self.contains(0.0);
        Interval::hull(&xs, self.nan || o.nan || zero_inf)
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

    fn abs(self) -> Interval {
        if self.lo >= 0.0 {
            self
        } else if self.hi <= 0.0 {
            self.neg()
        } else {
            Interval { lo: 0.0, hi: (-self.lo).max(self.hi), nan: self.nan }
        }
    }

    /// IEEE `minNum` (the reference's `min`): a NaN operand gives the other.
    fn min(self, o: Interval) -> Interval {
        let mut hi = self.hi.min(o.hi);
        if self.nan {
            hi = hi.max(o.hi);
        }
        if o.nan {
            hi = hi.max(self.hi);
        }
        Interval { lo: self.lo.min(o.lo), hi, nan: self.nan && o.nan }
    }

    /// IEEE `maxNum`, as [`Interval::min`].
    fn max(self, o: Interval) -> Interval {
        self.neg().min(o.neg()).neg()
    }

    /// `f` monotonically increasing.
    fn map_up(self, f: impl Fn(f64) -> f64) -> Interval {
        Interval::hull(&[f(self.lo), f(self.hi)], self.nan)
    }
}

/// What may go wrong at an operation.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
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
    /// `invert(m)` with `m`'s determinant possibly zero.
    InvertSingular,
    /// `min`, `max`, `clamp` or `clamp01` of a value that may be NaN: what
    /// comes out depends on the hardware's NaN rules.
    NanOperand,
    /// `sin`, `cos`, `floor` or `frac` of a value that may be so large
    /// (≥ 2¹³, as a clock running for hours) that f32 keeps fewer than 10
    /// bits of its fraction.
    LargeArgument,
    /// A value outside what f16 holds (magnitude over 65504, or every
    /// non-zero value under 2⁻¹⁴), where f16 is asked for ([`f16_hazards`]).
    F16Range,
}

/// A hazard at `node`, with the range of the operand that reaches it.
#[derive(Clone, Debug, PartialEq)]
pub struct Hazard {
    pub node: Handle,
    pub kind: HazardKind,
    pub operand: Vec<Interval>,
}

/// Every live node's range (`None`: not a float value, or dead), the
/// length of each vector where it is known better than its components say
/// (unit vectors; a length flagged `nan` may also be that of a degenerate
/// vector, zero or NaN, which `normalize` of a zero vector gives), and the
/// hazards, in node order.
#[derive(Clone, Debug, Default)]
pub struct Ranges {
    pub values: Vec<Option<Vec<Interval>>>,
    pub lengths: Vec<Option<Interval>>,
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

/// The geometry's unit vectors, as the language defines its inputs.
fn unit_input(input: &Input) -> bool {
    use crate::predefined::Predefined as D;
    matches!(
        input,
        Input::Predefined(D::ApiNormal | D::ApiObjnormal | D::ApiTangent | D::ApiBinormal | D::ApiObjbinormal)
    )
}

/// What the language says of an input, where it says something: texture
/// coordinates and positions are any numbers, normals unit vectors,
/// `clampf` values in [0, 1], the viewport at least one pixel.
pub fn language_input(input: &Input, ty: Type) -> Vec<Interval> {
    let n = width(ty);
    let all = |i: Interval| vec![i; n];
    if matches!(ty, Type::Clampf(_)) {
        return all(Interval::UNIT);
    }
    match input {
        // Unit vectors: components in [-1, 1] (their length is tracked).
        i if unit_input(i) => all(Interval::SIGNED_UNIT),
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

/// The determinant of an `n` × `n` interval matrix (row-major), by
/// expansion along the first row.
fn determinant(m: &[Interval], n: usize) -> Interval {
    if n == 1 {
        return m[0];
    }
    sum((0..n).map(|j| {
        let minor: Vec<Interval> =
            (1..n).flat_map(|i| (0..n).filter(move |&k| k != j).map(move |k| m[i * n + k])).collect();
        let t = m[j].mul(determinant(&minor, n - 1));
        if j % 2 == 0 {
            t
        } else {
            t.neg()
        }
    }))
}

fn square(x: Interval) -> Interval {
    if x.contains(0.0) {
        Interval::hull(&[0.0, x.lo * x.lo, x.hi * x.hi], x.nan)
    } else {
        x.mul(x)
    }
}

/// The length of a vector from its components' ranges.
fn norm(v: &[Interval]) -> Interval {
    sum(v.iter().map(|&c| square(c))).map_up(f64::sqrt)
}

/// Nothing is known of the value: both bounds are infinite. A hazard is
/// reported only where the analysis has a bound from the program (its
/// constants, the language's input ranges, a scene's): an operand it knows
/// nothing of — a position, a matrix product — is not one.
fn unknown(c: Interval) -> bool {
    c.lo == f64::NEG_INFINITY && c.hi == f64::INFINITY
}

/// A bounded component range holding zero.
fn known_zero(c: &Interval) -> bool {
    c.contains(0.0) && !unknown(*c)
}

/// Below this magnitude f32 keeps at least 10 bits of a value's fraction.
pub const LARGE_ARGUMENT: f64 = 8192.0;

/// Analyses the live nodes of `p`, the inputs' ranges from `input`.
pub fn analyse(p: &Program, input: &dyn Fn(&Input, Type) -> Vec<Interval>) -> Ranges {
    let live = p.live();
    let mut context = vec![false; p.nodes.len()];
    for h in &p.context {
        if let Some(c) = context.get_mut(h.0 as usize) {
            *c = true;
        }
    }
    let mut values: Vec<Option<Vec<Interval>>> = vec![None; p.nodes.len()];
    let mut lengths: Vec<Option<Interval>> = vec![None; p.nodes.len()];
    // Whether a node's possible NaN comes from a reported hazard (else from
    // operands nothing is known of, which `NanOperand` leaves alone).
    let mut evident = vec![false; p.nodes.len()];
    let mut hazards = Vec::new();
    for (i, node) in p.nodes.iter().enumerate() {
        if !live[i] || width(node.ty) == 0 {
            continue;
        }
        let h = Handle(i as u32);
        let of = |x: &Handle| values[x.0 as usize].clone().unwrap_or_else(|| vec![Interval::ANY; width(p.node(*x).ty)]);
        let len = |x: &Handle| lengths[x.0 as usize];
        let operands = p.operands(h);
        let nan_from_hazard: Vec<bool> = operands.iter().map(|x| evident[x.0 as usize]).collect();
        let mut found: Vec<(HazardKind, Vec<Interval>)> = Vec::new();
        let mut hazard = |kind: HazardKind, operand: &[Interval]| found.push((kind, operand.to_vec()));
        let n = width(node.ty);
        let mut length = None;
        let r: Vec<Interval> = match &node.op {
            Op::Const(bits) => bits.iter().map(|b| Interval::point(b.get())).collect(),
            Op::Bool(_) => continue,
            Op::Input(inp) => {
                if unit_input(inp) {
                    length = Some(Interval::point(1.0));
                }
                input(inp, node.ty)
            }
            Op::Unary(UnaryOp::Neg, a) => {
                length = len(a);
                of(a).into_iter().map(Interval::neg).collect()
            }
            Op::Unary(UnaryOp::Not, _) => continue,
            Op::Binary(op, a, b) => {
                let (x, y) = (of(a), of(b));
                let (ta, tb) = (p.node(*a).ty, p.node(*b).ty);
                let matrix = |t: Type| matches!(t, Type::Matrix3 | Type::Matrix4);
                match op {
                    BinaryOp::Mul if matrix(ta) && (matrix(tb) || x.len() != 1 && y.len() != 1) => {
                        matmul(&x, &y, if ta == Type::Matrix3 { 3 } else { 4 })
                    }
                    BinaryOp::Add | BinaryOp::Sub => {
                        // |a ± b| lies between ||a| - |b|| and |a| + |b|.
                        if let (Some(la), Some(lb)) = (len(a), len(b)) {
                            let lo = (la.lo - lb.hi).max(lb.lo - la.hi).max(0.0);
                            length = Some(Interval { lo, hi: la.hi + lb.hi, nan: la.nan || lb.nan });
                        }
                        zip(&x, &y, if *op == BinaryOp::Add { Interval::add } else { Interval::sub })
                    }
                    BinaryOp::Mul => {
                        let scaled = |s: &[Interval], l: Option<Interval>| {
                            l.filter(|_| s.len() == 1).map(|l| {
                                let m = s[0].abs();
                                l.mul(m)
                            })
                        };
                        length = scaled(&x, len(b)).or(scaled(&y, len(a)));
                        zip(&x, &y, Interval::mul)
                    }
                    BinaryOp::Div => {
                        if y.iter().any(known_zero) {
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
            // An interpolant lies between the vertices' values; an
            // interpolated unit vector is taken as one (opposite normals
            // across a triangle are a degenerate mesh, a hard case).
            Op::Promote(a) => {
                length = len(a);
                of(a)
            }
            Op::Call(b, args) => {
                let a: Vec<Vec<Interval>> = args.iter().map(of).collect();
                let first = a.first().cloned().unwrap_or_default();
                let each = |f: &dyn Fn(Interval) -> Interval| first.iter().map(|&c| f(c)).collect::<Vec<_>>();
                let large = first.iter().any(|c| !unknown(*c) && c.lo.abs().max(c.hi.abs()) >= LARGE_ARGUMENT);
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
                    Builtin::Abs => each(&Interval::abs),
                    Builtin::Floor => {
                        if large {
                            hazard(HazardKind::LargeArgument, &first);
                        }
                        each(&|c| c.map_up(f64::floor))
                    }
                    Builtin::Frac => {
                        if large {
                            hazard(HazardKind::LargeArgument, &first);
                        }
                        each(&|c| Interval { nan: c.nan || c.lo.is_infinite() || c.hi.is_infinite(), ..Interval::UNIT })
                    }
                    Builtin::Sqrt => {
                        if first.iter().any(|c| c.lo < 0.0 && !unknown(*c)) {
                            hazard(HazardKind::SqrtNegative, &first);
                        }
                        each(&|c| Interval {
                            nan: c.nan || c.lo < 0.0,
                            ..c.meet(Interval::new(0.0, f64::INFINITY)).map_up(f64::sqrt)
                        })
                    }
                    Builtin::Rsqrt => {
                        if first.iter().any(|c| c.lo <= 0.0 && !unknown(*c)) {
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
                        if first.iter().any(known_zero) {
                            hazard(HazardKind::RcpZero, &first);
                        }
                        each(&|c| Interval::point(1.0).div(c))
                    }
                    Builtin::Log2 => {
                        if first.iter().any(|c| c.lo <= 0.0 && !unknown(*c)) {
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
                        if first.iter().any(|c| c.lo < 0.0 && !unknown(*c)) {
                            hazard(HazardKind::PowNegativeBase, &first);
                        }
                        // exp2(e · log2(b)): NaN for b < 0, and for 0 · ∞ (b = 0 or ∞ with e = 0).
                        let nan = (0..n).any(|i| {
                            let (b, e) = (at(&first, i), at(a.get(1).map_or(&first, |v| v), i));
                            b.lo < 0.0 || b.nan || e.nan || (b.contains(0.0) || b.infinite()) && e.contains(0.0)
                        });
                        vec![Interval { nan, ..Interval::ANY }; n]
                    }
                    Builtin::Sin | Builtin::Cos => {
                        if large {
                            hazard(HazardKind::LargeArgument, &first);
                        }
                        each(&|c| Interval {
                            nan: c.nan || c.lo.is_infinite() || c.hi.is_infinite(),
                            ..Interval::SIGNED_UNIT
                        })
                    }
                    Builtin::Min | Builtin::Max => {
                        nan_operand(&mut hazard, &a[..2], &nan_from_hazard);
                        zip(&a[0], &a[1], if *b == Builtin::Max { Interval::max } else { Interval::min })
                    }
                    Builtin::Clamp => {
                        nan_operand(&mut hazard, &a, &nan_from_hazard);
                        (0..n).map(|i| at(&a[0], i).max(at(&a[1], i)).min(at(&a[2], i))).collect()
                    }
                    Builtin::Clamp01 => {
                        nan_operand(&mut hazard, &a, &nan_from_hazard);
                        each(&|c| c.max(Interval::point(0.0)).min(Interval::point(1.0)))
                    }
                    Builtin::Lerp => (0..n)
                        .map(|i| {
                            let (x, y, t) = (at(&a[0], i), at(&a[1], i), at(&a[2], i));
                            x.add(y.sub(x).mul(t))
                        })
                        .collect(),
                    Builtin::Dot => vec![dot(&a[0], &a[1])],
                    Builtin::Length => {
                        let l = norm(&first);
                        vec![args.first().and_then(len).map_or(l, |k| l.meet(k))]
                    }
                    Builtin::Distance => vec![norm(&zip(&a[0], &a[1], Interval::sub))],
                    Builtin::Normalize => {
                        let l = norm(&first);
                        let l = args.first().and_then(len).map_or(l, |k| l.meet(k));
                        let zero = l.contains(0.0);
                        if zero && !first.iter().all(|c| unknown(*c)) {
                            hazard(HazardKind::NormalizeZero, &first);
                        }
                        let nan = zero || first.iter().any(|c| c.nan);
                        length = Some(Interval { nan, ..Interval::point(1.0) });
                        vec![Interval { nan, ..Interval::SIGNED_UNIT }; n]
                    }
                    Builtin::Invert => {
                        let k = if n == 9 { 3 } else { 4 };
                        let det = determinant(&first, k);
                        if known_zero(&det) {
                            hazard(HazardKind::InvertSingular, &[det]);
                        }
                        vec![Interval { nan: det.contains(0.0) || det.nan, ..Interval::ANY }; n]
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
        let nan = r.iter().any(|c| c.nan);
        // A guard that met an evident NaN was reported once; what it lets
        // through is not reported again downstream.
        let guard = found.iter().any(|(k, _)| *k == HazardKind::NanOperand);
        evident[i] = nan && !guard && (nan_from_hazard.iter().any(|&e| e) || !found.is_empty() && !context[i]);
        if !context[i] {
            hazards.extend(found.into_iter().map(|(kind, operand)| Hazard { node: h, kind, operand }));
        }
        let mut r = r;
        r.resize(n, Interval { nan: true, ..Interval::ANY });
        if matches!(node.ty, Type::Clampf(_)) {
            r = r.into_iter().map(|c| Interval { nan: c.nan, ..c.meet(Interval::UNIT) }).collect();
        }
        // A tracked length never says more than the components do.
        lengths[i] = length.filter(|_| (2..=4).contains(&n)).map(|l| l.meet(norm(&r)));
        values[i] = Some(r);
    }
    Ranges { values, lengths, hazards }
}

/// `NanOperand` when an operand of a `min`/`max`/`clamp` may be NaN
/// because of a reported hazard upstream (`evident`, per operand).
fn nan_operand(hazard: &mut impl FnMut(HazardKind, &[Interval]), args: &[Vec<Interval>], evident: &[bool]) {
    if let Some((v, _)) = args.iter().zip(evident).find(|(v, &e)| e && v.iter().any(|c| c.nan)) {
        hazard(HazardKind::NanOperand, v);
    }
}

/// Smallest positive normal f16, and the largest finite one.
const F16_MIN_NORMAL: f64 = 6.103515625e-5;
const F16_MAX: f64 = 65504.0;

/// Where the live fragment values of `p` may leave f16's range: a bound
/// over 65504 in magnitude, or a value whose non-zero magnitudes all lie
/// under the smallest normal (flushed or subnormal).
pub fn f16_hazards(p: &Program, r: &Ranges) -> Vec<Hazard> {
    let mut out = Vec::new();
    for (i, v) in r.values.iter().enumerate() {
        let Some(v) = v else { continue };
        // Values computed in the fragment stage (a gathered or indexed one
        // is reported where it was computed).
        let moved = matches!(p.nodes[i].op, Op::Construct(_) | Op::Rows(_) | Op::Index(..) | Op::Promote(_));
        if p.nodes[i].stage != crate::ops::Level::Fragment
            || moved
            || matches!(p.nodes[i].op, Op::Input(_) | Op::Const(_))
        {
            continue;
        }
        let over = |c: &Interval| !unknown(*c) && c.lo.abs().max(c.hi.abs()) > F16_MAX;
        let tiny = |c: &Interval| {
            let m = c.lo.abs().max(c.hi.abs());
            m > 0.0 && m < F16_MIN_NORMAL
        };
        if v.iter().any(|c| over(c) || tiny(c)) {
            out.push(Hazard { node: Handle(i as u32), kind: HazardKind::F16Range, operand: v.clone() });
        }
    }
    out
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
        // (Zero times a value that may be infinite may be NaN.)
        assert_eq!(Interval::ANY.mul(Interval::point(0.0)), Interval { nan: true, ..Interval::point(0.0) });
        assert_eq!(Interval::new(-3.0, 2.0).mul(Interval::point(0.0)), Interval::point(0.0));
        assert_eq!(Interval::new(1.0, f64::INFINITY).add(Interval::point(1.0)), Interval::new(2.0, f64::INFINITY));
    }
}
