//! `hazard-*` warnings: the hazards range analysis finds in a compiled
//! shader ([`rtsl_ir::range`]), placed on the source expression, with the
//! range that fails and, where a guard keeps the meaning, a fix.

use rtsl_ir::range::{analyse, Hazard, HazardKind, Interval};
use rtsl_ir::{Input, Program, Type};

use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::syntax::ast::{Ast, ExprKind};
use crate::{Analysis, SourceMap};

/// The ranges of a program's inputs.
pub type InputRanges<'a> = &'a dyn Fn(&Input, Type) -> Vec<Interval>;

/// The hazard warnings of `p`, a shader of `a` lowered, its inputs ranged
/// by `input` (the language's: [`rtsl_ir::range::language_input`]).
pub fn diagnostics(a: &Analysis, p: &Program, input: InputRanges) -> Vec<Diagnostic> {
    let found = analyse(p, input).hazards;
    warnings(a, p, &found)
}

/// One warning per hazard kind and source expression (an inlined function
/// reports once, its ranges joined over the call sites), with fixes.
pub fn warnings(a: &Analysis, p: &Program, found: &[Hazard]) -> Vec<Diagnostic> {
    warnings_in(Some(&a.ast), &a.sources, p, found)
}

/// [`warnings`] where only the sources are kept (a scene's objects): fixes
/// need the syntax tree, `ast`.
pub fn warnings_in(ast: Option<&Ast>, sources: &SourceMap, p: &Program, found: &[Hazard]) -> Vec<Diagnostic> {
    let mut merged: Vec<(HazardKind, crate::Span, Interval)> = Vec::new();
    for h in found {
        let span = p.node(h.node).span;
        let range = hull(&h.operand);
        match merged.iter_mut().find(|(k, s, _)| *k == h.kind && *s == span) {
            Some(m) => m.2 = m.2.join(range),
            None => merged.push((h.kind, span, range)),
        }
    }
    let mut out: Vec<Diagnostic> =
        merged.into_iter().map(|(kind, span, range)| warning(ast, sources, kind, span, range)).collect();
    crate::diagnostic::sort_and_dedup(&mut out);
    out
}

fn hull(v: &[Interval]) -> Interval {
    v.iter().copied().reduce(Interval::join).unwrap_or(Interval::ANY)
}

/// `[0, 1]`, `[0, +inf)`, with "or NaN" when it may be.
pub fn show(i: Interval) -> String {
    let b = |x: f64| {
        if x == f64::INFINITY {
            "+inf".to_string()
        } else if x == f64::NEG_INFINITY {
            "-inf".to_string()
        } else {
            format!("{}", (x * 1e6).round() / 1e6)
        }
    };
    let open = if i.lo.is_infinite() { '(' } else { '[' };
    let close = if i.hi.is_infinite() { ')' } else { ']' };
    let nan = if i.nan { " or NaN" } else { "" };
    format!("{open}{}, {}{close}{nan}", b(i.lo), b(i.hi))
}

/// The code of each hazard kind.
pub fn code(kind: HazardKind) -> Code {
    match kind {
        HazardKind::DivByZero => Code::HazardDivZero,
        HazardKind::SqrtNegative => Code::HazardSqrtNegative,
        HazardKind::RsqrtNonPositive => Code::HazardRsqrtDomain,
        HazardKind::RcpZero => Code::HazardRcpZero,
        HazardKind::LogNonPositive => Code::HazardLogDomain,
        HazardKind::PowNegativeBase => Code::HazardPowNegative,
        HazardKind::NormalizeZero => Code::HazardNormalizeZero,
        HazardKind::InvertSingular => Code::HazardInvertSingular,
        HazardKind::NanOperand => Code::HazardNanOperand,
        HazardKind::LargeArgument => Code::HazardLargeArgument,
        HazardKind::F16Range => Code::HazardF16Range,
    }
}

fn warning(ast: Option<&Ast>, sources: &SourceMap, kind: HazardKind, span: crate::Span, range: Interval) -> Diagnostic {
    let r = show(range);
    let (message, label) = match kind {
        HazardKind::DivByZero => ("division by a value that may be zero", format!("the divisor lies in {r}")),
        HazardKind::SqrtNegative => {
            ("square root of a value that may be negative", format!("the argument lies in {r}"))
        }
        HazardKind::RsqrtNonPositive => {
            ("`rsqrt` of a value that may be zero or negative", format!("the argument lies in {r}"))
        }
        HazardKind::RcpZero => ("`rcp` of a value that may be zero", format!("the argument lies in {r}")),
        HazardKind::LogNonPositive => {
            ("`log2` of a value that may be zero or negative", format!("the argument lies in {r}"))
        }
        HazardKind::PowNegativeBase => ("`pow` with a base that may be negative", format!("the base lies in {r}")),
        HazardKind::NormalizeZero => {
            ("`normalize` of a vector that may be zero", format!("every component may be 0 (components in {r})"))
        }
        HazardKind::InvertSingular => {
            ("`invert` of a matrix that may be singular", format!("the determinant lies in {r}"))
        }
        HazardKind::NanOperand => (
            "this guard may meet a NaN, and GPUs differ on what it returns",
            format!("the operand lies in {r}, NaN from a hazard upstream"),
        ),
        HazardKind::LargeArgument => {
            ("the argument may be too large for f32 to keep its fraction", format!("the argument lies in {r}"))
        }
        HazardKind::F16Range => ("a value outside f16's range", format!("the value lies in {r}")),
    };
    let d = Diagnostic::new(code(kind), span, message).label(label);
    match ast.and_then(|ast| guard(ast, sources, kind, span, range)) {
        Some((what, operand, replacement)) => d.fix(what, operand, replacement),
        None => d,
    }
}

/// The fix that keeps the meaning where the value is valid: a bound on the
/// operand of the expression at `span` (found in the syntax tree).
fn guard(
    ast: &Ast,
    sources: &SourceMap,
    kind: HazardKind,
    span: crate::Span,
    range: Interval,
) -> Option<(String, crate::Span, String)> {
    let e = ast.exprs.iter().find(|e| e.span == span)?;
    let operand = match (&e.kind, kind) {
        (ExprKind::Binary { op: rtsl_ir::BinaryOp::Div, rhs, .. }, HazardKind::DivByZero) => *rhs,
        (ExprKind::Call { args, .. }, _) => *args.first()?,
        _ => return None,
    };
    let at = ast.expr(operand).span;
    let text = sources.slice(at);
    let non_negative = range.lo >= 0.0;
    let (bound, what) = match kind {
        HazardKind::DivByZero | HazardKind::RcpZero if non_negative => ("1e-6", "keep the divisor at least 1e-6"),
        HazardKind::RsqrtNonPositive if non_negative => ("1e-12", "keep the argument at least 1e-12"),
        HazardKind::LogNonPositive if non_negative => ("1e-30", "keep the argument at least 1e-30"),
        HazardKind::SqrtNegative => ("0", "clamp the argument at 0"),
        HazardKind::PowNegativeBase => ("0", "clamp the base at 0"),
        _ => return None,
    };
    Some((what.to_string(), at, format!("max({text}, {bound})")))
}
