//! Semantic tokens: names with their kind and the frequency they are
//! computed at as modifiers; whole file, a range, or a delta against the
//! previous result.

use std::collections::HashMap;

use lsp_types::{SemanticToken, SemanticTokensEdit};
use rtsl_compiler::check::sema::{Callee, Res};
use rtsl_compiler::syntax::ast::{ExprId, ExprKind, Level};
use rtsl_compiler::Freq;

use super::Ctx;

/// Semantic token types and modifiers, in legend order.
pub const TOKEN_TYPES: &[&str] = &["variable", "parameter", "function"];
pub const TOKEN_MODIFIERS: &[&str] =
    &["declaration", "defaultLibrary", "constant", "primitiveGroup", "vertex", "fragment", "perlight"];

fn freq_bits(f: Option<Freq>) -> u32 {
    let Some(f) = f else { return 0 };
    let level = match f.level {
        Level::Constant => 1 << 2,
        Level::PrimitiveGroup => 1 << 3,
        Level::Vertex => 1 << 4,
        Level::Fragment => 1 << 5,
    };
    level | if f.perlight { 1 << 6 } else { 0 }
}

/// Every name of the root file between byte offsets `start` and `end`.
pub fn semantic_tokens(cx: &Ctx, start: usize, end: usize) -> Vec<SemanticToken> {
    let a = cx.a;
    // (start, end, type, modifiers)
    let mut toks: Vec<(u32, u32, u32, u32)> = Vec::new();
    let mut decl_freq: HashMap<(u32, u32), Freq> = HashMap::new();
    for en in a.freq.entries.iter().filter(|e| e.span.file == a.root) {
        if let Some(f) = en.freq {
            let slot = decl_freq.entry((en.span.start, en.span.end)).or_insert(f);
            *slot = slot.join(f);
        }
    }
    let decl_bits = |s: rtsl_compiler::Span| freq_bits(decl_freq.get(&(s.start, s.end)).copied());
    for f in a.ast.functions.iter().filter(|f| f.span.file == a.root) {
        toks.push((f.name.span.start, f.name.span.end, 2, 1));
        for p in &f.params {
            toks.push((p.name.span.start, p.name.span.end, 1, 1 | decl_bits(p.name.span)));
        }
    }
    for c in a.ast.constants.iter().filter(|c| c.name.span.file == a.root) {
        toks.push((c.name.span.start, c.name.span.end, 0, 1 | 1 << 2));
    }
    for (fi, fs) in a.sema.fns.iter().enumerate() {
        let func = &a.ast.functions[fi];
        if func.span.file != a.root {
            continue;
        }
        for l in &fs.locals {
            toks.push((l.name.span.start, l.name.span.end, 0, 1 | decl_bits(l.name.span)));
        }
        // Assignment targets: the frequency of the variable.
        for (si, res) in &fs.assign_target {
            let Some(rtsl_compiler::syntax::ast::StmtKind::Assign { target, .. }) = func.body.get(*si).map(|s| &s.kind)
            else {
                continue;
            };
            let (ty, bits) = match res {
                Res::Local(l) => (0, fs.locals.get(*l as usize).map_or(0, |l| decl_bits(l.name.span))),
                Res::Param(p) => (1, func.params.get(*p as usize).map_or(0, |p| decl_bits(p.name.span))),
                _ => (0, 0),
            };
            toks.push((target.span.start, target.span.end, ty, bits));
        }
    }
    for (i, e) in a.ast.exprs.iter().enumerate() {
        if e.span.file != a.root {
            continue;
        }
        let id = ExprId(i as u32);
        let bits = freq_bits(cx.expr_freq(id));
        match &e.kind {
            ExprKind::Name(n) => {
                let (ty, lib) = match a.sema.res(id) {
                    Some(Res::Param(_)) => (1, 0),
                    Some(Res::Predefined(_)) => (0, 2),
                    _ => (0, 0),
                };
                toks.push((n.span.start, n.span.end, ty, lib | bits));
            }
            ExprKind::Call { callee, .. } => {
                let lib = if matches!(a.sema.callee(id), Some(Callee::Builtin(_))) { 2 } else { 0 };
                toks.push((callee.span.start, callee.span.end, 2, lib | bits));
            }
            _ => {}
        }
    }
    toks.retain(|t| t.0 < t.1 && (t.0 as usize) < end && (t.1 as usize) > start);
    toks.sort();
    toks.dedup_by_key(|t| t.0);
    let conv = cx.conv();
    let mut out = Vec::with_capacity(toks.len());
    let (mut line, mut col) = (0u32, 0u32);
    for (s, e, ty, mods) in toks {
        let p = conv.position(s);
        let q = conv.position(e);
        if q.line != p.line {
            continue;
        }
        let delta_line = p.line - line;
        let delta_start = if delta_line == 0 { p.character - col } else { p.character };
        out.push(SemanticToken {
            delta_line,
            delta_start,
            length: q.character - p.character,
            token_type: ty,
            token_modifiers_bitset: mods,
        });
        (line, col) = (p.line, p.character);
    }
    out
}

/// One edit turning `old` into `new`: the tokens between their common
/// prefix and suffix (offsets count integers, five per token).
pub fn delta(old: &[SemanticToken], new: &[SemanticToken]) -> Vec<SemanticTokensEdit> {
    let prefix = old.iter().zip(new).take_while(|(a, b)| a == b).count();
    let rest = old.len().min(new.len()) - prefix;
    let suffix = old.iter().rev().zip(new.iter().rev()).take(rest).take_while(|(a, b)| a == b).count();
    if prefix == old.len() && prefix == new.len() {
        return Vec::new();
    }
    vec![SemanticTokensEdit {
        start: (prefix * 5) as u32,
        delete_count: ((old.len() - prefix - suffix) * 5) as u32,
        data: Some(new[prefix..new.len() - suffix].to_vec()),
    }]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(n: u32) -> SemanticToken {
        SemanticToken { delta_line: n, delta_start: 0, length: 1, token_type: 0, token_modifiers_bitset: 0 }
    }

    /// Applies edits as a client does, on the integer array.
    fn apply(old: &[SemanticToken], edits: &[SemanticTokensEdit]) -> Vec<SemanticToken> {
        let mut v = old.to_vec();
        for e in edits {
            let s = e.start as usize / 5;
            v.splice(s..s + e.delete_count as usize / 5, e.data.clone().unwrap_or_default());
        }
        v
    }

    #[test]
    fn deltas_reproduce_the_new_tokens() {
        let cases: Vec<(Vec<u32>, Vec<u32>)> = vec![
            (vec![1, 2, 3], vec![1, 2, 3]),
            (vec![1, 2, 3], vec![1, 9, 3]),
            (vec![1, 2, 3], vec![1, 3]),
            (vec![1, 1, 1], vec![1, 1]),
            (vec![], vec![4, 5]),
            (vec![4, 5], vec![]),
            (vec![1, 2], vec![0, 1, 2, 3]),
        ];
        for (o, n) in cases {
            let (o, n): (Vec<_>, Vec<_>) = (o.into_iter().map(t).collect(), n.into_iter().map(t).collect());
            let d = delta(&o, &n);
            assert_eq!(apply(&o, &d), n);
            assert_eq!(d.is_empty(), o == n);
        }
    }
}
