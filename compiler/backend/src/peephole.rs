//! Rewrites of a selected ARB/NV instruction list over virtual registers,
//! run after output forwarding and before register allocation. Each keeps
//! the value of every output component the same, instruction for
//! instruction (no reassociation, no changed rounding):
//!
//! - [`shrink_masks`]: components nobody reads are not written (a 2D
//!   lookup reads `.xy` of its coordinate, so the `z` of a packed `{u, v, 0}`
//!   dies), and an instruction that writes none is dropped;
//! - [`fold_moves`]: a value computed only to be moved (packed into a
//!   component of a vector, saturated, sent to an output) is computed in
//!   place: the producer takes the move's register, write mask and `_SAT`,
//!   its operand swizzles permuted to match;
//! - [`merge_lanes`]: two instructions of one opcode writing disjoint
//!   components of one register, over the same operands or constants,
//!   become one instruction (the constants pooled into one swizzled vector);
//! - [`propagate_copies`]: readers of a whole copy of a temporary read
//!   the original;
//! - [`compare_in_cmp`] (ARB fragment programs): a comparison with zero
//!   read only by a `CMP` is that `CMP`'s condition itself;
//! - [`pool_operands`] (NV, whose instructions read one unique constant):
//!   the constants an instruction reads become one pooled vector, instead
//!   of a `MOV` of the extra ones to a temporary.

use crate::arb::{Inst, Reg, Src};

/// How many instructions apart two lanes may be merged.
const MERGE_WINDOW: usize = 24;

/// Longer lists are emitted as selected. The rewrites rescan the list for
/// each candidate (quadratic: 2 s at 11 000 instructions), and inlining
/// allows far longer programs; a program this long is many times over
/// every profile's limit (NV30's 1 024), so only its reported count, an
/// upper bound then, is affected.
pub(super) const MAX_REWRITTEN: usize = 8192;

/// How an opcode reads its operands.
#[derive(Copy, Clone, PartialEq)]
enum Shape {
    /// Result component `c` reads component `c` of each operand (swizzled).
    Lanes,
    /// One value written to every component of the mask, reading a fixed
    /// set of operand lanes.
    Replicated(u8),
    /// Anything else: read every lane, never rewritten.
    Opaque,
}

fn shape(i: &Inst) -> Shape {
    if i.tex.is_some() {
        return Shape::Opaque;
    }
    match i.op {
        "MOV" | "ADD" | "SUB" | "MUL" | "MAD" | "MIN" | "MAX" | "SLT" | "SGE" | "CMP" | "LRP" | "ABS" | "FLR"
        | "FRC" => Shape::Lanes,
        "DP3" => Shape::Replicated(0b0111),
        "DP4" => Shape::Replicated(15),
        "RCP" | "RSQ" | "EX2" | "LG2" | "SIN" | "COS" | "POW" => Shape::Replicated(1),
        _ => Shape::Opaque,
    }
}

/// The lanes (before swizzling) of each operand that `i` reads.
fn lanes_read(i: &Inst) -> u8 {
    if let Some((_, target)) = i.tex {
        return match (i.op, target) {
            ("TXP", _) => 15,
            (_, "2D") => 0b0011,
            _ => 0b0111,
        };
    }
    match shape(i) {
        Shape::Lanes => i.mask,
        Shape::Replicated(l) => l,
        Shape::Opaque => 15,
    }
}

/// Register components read through operand `s` on `lanes`.
fn comps(s: &Src, lanes: u8) -> u8 {
    (0..4).filter(|c| lanes & (1 << c) != 0).fold(0, |m, c| m | 1 << s.swz[c])
}

/// Does `i` read any of components `mask` of register `r`?
fn reads(i: &Inst, r: &Reg, mask: u8) -> bool {
    let lanes = lanes_read(i);
    i.srcs.iter().any(|s| s.reg == *r && comps(s, lanes) & mask != 0)
}

/// Does `i` write any of components `mask` of register `r`?
fn writes(i: &Inst, r: &Reg, mask: u8) -> bool {
    i.dst == *r && i.mask & mask != 0
}

/// Backward liveness per component: masks cut to what is read later;
/// instructions whose results nobody reads removed.
pub(super) fn shrink_masks(insts: &mut Vec<Inst>) {
    let mut live: std::collections::HashMap<u32, u8> = std::collections::HashMap::new();
    let mut keep = vec![true; insts.len()];
    for (k, i) in insts.iter_mut().enumerate().rev() {
        if let Reg::Temp(v) = i.dst {
            let want = live.get(&v).copied().unwrap_or(0);
            // A texture lookup writes its four components whatever its mask.
            let mask = if i.tex.is_some() {
                if want & i.mask != 0 {
                    i.mask
                } else {
                    0
                }
            } else {
                i.mask & want
            };
            if mask == 0 {
                keep[k] = false;
                continue;
            }
            i.mask = mask;
            live.insert(v, want & !mask);
        }
        let lanes = lanes_read(i);
        for s in &i.srcs {
            if let Reg::Temp(v) = s.reg {
                *live.entry(v).or_insert(0) |= comps(s, lanes);
            }
        }
    }
    let mut k = 0;
    insts.retain(|_| {
        k += 1;
        keep[k - 1]
    });
}

/// `MOV d.M, v.swz` (`_SAT` in fragment programs) where `v` is written by
/// one instruction and read only here: that instruction writes `d.M`.
pub(super) fn fold_moves(insts: &mut Vec<Inst>, fp: bool) {
    let mut q = 0;
    while q < insts.len() {
        if let Some(p) = foldable(insts, q, fp) {
            let mov = insts.remove(q);
            let src = &mov.srcs[0];
            let prod = &mut insts[p];
            if shape(prod) == Shape::Lanes {
                // Result lane c of the move reads the producer's lane src.swz[c].
                for s in prod.srcs.iter_mut() {
                    let old = s.swz;
                    for c in 0..4 {
                        if mov.mask & (1 << c) != 0 {
                            s.swz[c] = old[src.swz[c] as usize];
                        }
                    }
                    s.swz = tidy(s.swz, mov.mask);
                }
            }
            prod.dst = mov.dst;
            prod.mask = mov.mask;
            prod.sat |= mov.sat;
            q = p;
            continue;
        }
        q += 1;
    }
}

/// The producer the move at `q` folds into, if it may.
fn foldable(insts: &[Inst], q: usize, fp: bool) -> Option<usize> {
    let mov = &insts[q];
    let [src] = mov.srcs.as_slice() else { return None };
    if mov.op != "MOV" || src.neg || (mov.sat && !fp) || src.reg == mov.dst {
        return None;
    }
    let Reg::Temp(v) = src.reg else { return None };
    let v = Reg::Temp(v);
    let defs: Vec<usize> = (0..insts.len()).filter(|&k| insts[k].dst == v).collect();
    let [p] = defs.as_slice() else { return None };
    let p = *p;
    if p > q || insts.iter().filter(|i| i.srcs.iter().any(|s| s.reg == v)).count() != 1 {
        return None;
    }
    let prod = &insts[p];
    if prod.srcs.iter().any(|s| s.reg == v) {
        return None;
    }
    let lanes: Vec<usize> = (0..4).filter(|c| mov.mask & (1 << c) != 0).collect();
    match shape(prod) {
        Shape::Lanes => {
            // Each producer component used once, all of them used.
            let used: Vec<u8> = lanes.iter().map(|&c| src.swz[c]).collect();
            let m = used.iter().fold(0u8, |m, c| m | 1 << c);
            if m != prod.mask || used.len() != prod.mask.count_ones() as usize {
                return None;
            }
        }
        Shape::Replicated(_) => {
            if comps(src, mov.mask) & !prod.mask != 0 {
                return None;
            }
        }
        Shape::Opaque => return None,
    }
    // Moving the write of d.M up to p must not be seen in between.
    let between = &insts[p + 1..q];
    if between.iter().any(|i| reads(i, &mov.dst, mov.mask) || writes(i, &mov.dst, mov.mask)) {
        return None;
    }
    Some(p)
}

/// A swizzle with the lanes outside `mask` filled so that it prints short:
/// one letter when the used lanes agree, the identity when they are in place.
fn tidy(swz: [u8; 4], mask: u8) -> [u8; 4] {
    let used: Vec<usize> = (0..4).filter(|c| mask & (1 << c) != 0).collect();
    let Some(&first) = used.first() else { return swz };
    if used.iter().all(|&c| swz[c] == swz[first]) {
        return [swz[first]; 4];
    }
    if used.iter().all(|&c| swz[c] == c as u8) {
        return [0, 1, 2, 3];
    }
    let mut out = swz;
    let mut last = swz[first];
    for c in 0..4 {
        if mask & (1 << c) != 0 {
            last = swz[c];
        } else {
            out[c] = last;
        }
    }
    out
}

/// The pool index of a constant operand register (`c{i}`).
pub(super) fn pooled(r: &Reg) -> Option<usize> {
    let Reg::Named(n) = r else { return None };
    n.strip_prefix('c')?.parse().ok()
}

/// A vector of the pool holding every wanted value (`None`: any), read
/// through the returned swizzle; added when none does. Same position first,
/// as Mesa reuses its constant parameters.
pub(super) fn find_or_add(pool: &mut Vec<[u32; 4]>, want: [Option<u32>; 4]) -> (usize, [u8; 4]) {
    if let Some(found) = find(pool, want) {
        return found;
    }
    if let [Some(a), Some(b), Some(c), Some(d)] = want {
        // A whole vector is pooled as written.
        pool.push([a, b, c, d]);
        return (pool.len() - 1, [0, 1, 2, 3]);
    }
    // Distinct values first, the rest repeating the last (a splat stays one).
    let mut v: Vec<u32> = Vec::new();
    for b in want.iter().flatten() {
        if !v.contains(b) {
            v.push(*b);
        }
    }
    let last = v.last().copied().unwrap_or(0);
    let mut c = [last; 4];
    c[..v.len()].copy_from_slice(&v);
    pool.push(c);
    find(pool, want).unwrap_or((pool.len() - 1, [0, 1, 2, 3]))
}

fn find(pool: &[[u32; 4]], want: [Option<u32>; 4]) -> Option<(usize, [u8; 4])> {
    for (i, c) in pool.iter().enumerate() {
        let mut swz = [0u8; 4];
        let found = (0..4).all(|j| match want[j] {
            None => true,
            Some(b) => {
                let k = if c[j] == b { Some(j) } else { c.iter().position(|x| *x == b) };
                k.map(|k| swz[j] = k as u8).is_some()
            }
        });
        if found {
            let mask = (0..4).filter(|&j| want[j].is_some()).fold(0u8, |m, j| m | 1 << j);
            return Some((i, tidy(swz, mask)));
        }
    }
    None
}

fn value(pool: &[[u32; 4]], s: &Src, lane: usize) -> Option<u32> {
    let b = pool.get(pooled(&s.reg)?)?[s.swz[lane] as usize];
    Some(if s.neg { b ^ 0x8000_0000 } else { b })
}

/// Operand `a` on lanes `ma` and `b` on lanes `mb` as one operand.
fn merge_operand(pool: &mut Vec<[u32; 4]>, a: &Src, ma: u8, b: &Src, mb: u8) -> Option<Src> {
    let swz: [u8; 4] = std::array::from_fn(|c| if mb & (1 << c) != 0 { b.swz[c] } else { a.swz[c] });
    if a.reg == b.reg && a.neg == b.neg {
        return Some(Src { swz: tidy(swz, ma | mb), ..a.clone() });
    }
    let mut want = [None; 4];
    for (c, w) in want.iter_mut().enumerate() {
        if ma & (1 << c) != 0 {
            *w = Some(value(pool, a, c)?);
        } else if mb & (1 << c) != 0 {
            *w = Some(value(pool, b, c)?);
        }
    }
    let (k, swz) = find_or_add(pool, want);
    Some(Src { swz, ..Src::named(format!("c{k}")) })
}

/// Pairs of lane instructions of one opcode writing disjoint components of
/// one register become one.
pub(super) fn merge_lanes(insts: &mut Vec<Inst>, pool: &mut Vec<[u32; 4]>) {
    let mut i = 0;
    while i < insts.len() {
        let mut merged = false;
        for j in i + 1..insts.len().min(i + 1 + MERGE_WINDOW) {
            if let Some((at, inst)) = merge_pair(insts, pool, i, j) {
                insts[at] = inst;
                insts.remove(if at == i { j } else { i });
                merged = true;
                break;
            }
        }
        if !merged {
            i += 1;
        }
    }
}

fn merge_pair(insts: &[Inst], pool: &mut Vec<[u32; 4]>, i: usize, j: usize) -> Option<(usize, Inst)> {
    let (a, b) = (&insts[i], &insts[j]);
    if a.op != b.op
        || shape(a) != Shape::Lanes
        || a.sat != b.sat
        || a.dst != b.dst
        || a.mask & b.mask != 0
        || a.srcs.len() != b.srcs.len()
        || reads(b, &a.dst, a.mask)
    {
        return None;
    }
    let between = &insts[i + 1..j];
    let clobbers = |x: &Inst, by: &Inst| {
        by.srcs.iter().any(|s| writes(x, &s.reg, comps(s, lanes_read(by))))
            || reads(x, &by.dst, by.mask)
            || writes(x, &by.dst, by.mask)
    };
    // Hoist b up to a, or sink a down to b.
    let at = if !between.iter().any(|x| clobbers(x, b)) {
        i
    } else if !between.iter().any(|x| clobbers(x, a)) {
        j
    } else {
        return None;
    };
    let mut srcs = Vec::with_capacity(a.srcs.len());
    for (x, y) in a.srcs.iter().zip(&b.srcs) {
        srcs.push(merge_operand(pool, x, a.mask, y, b.mask)?);
    }
    Some((at, Inst { srcs, mask: a.mask | b.mask, ..a.clone() }))
}

/// The pooled constants `i` reads as one vector, where they fit in four
/// components. Returns whether `i` now reads at most one constant.
pub(super) fn pool_operands(i: &mut Inst, pool: &mut Vec<[u32; 4]>) -> bool {
    let lanes = lanes_read(i);
    let consts: Vec<usize> = (0..i.srcs.len()).filter(|&k| pooled(&i.srcs[k].reg).is_some()).collect();
    let mut regs: Vec<&Reg> = Vec::new();
    for &k in &consts {
        if !regs.contains(&&i.srcs[k].reg) {
            regs.push(&i.srcs[k].reg);
        }
    }
    if regs.len() <= 1 {
        return true;
    }
    // The values read, and where each operand lane finds its value.
    let mut values: Vec<u32> = Vec::new();
    for &k in &consts {
        let s = &i.srcs[k];
        for c in (0..4).filter(|c| lanes & (1 << c) != 0) {
            let Some(b) = pool.get(pooled(&s.reg).unwrap_or(usize::MAX)).map(|v| v[s.swz[c] as usize]) else {
                return false;
            };
            if !values.contains(&b) {
                values.push(b);
            }
        }
    }
    if values.len() > 4 {
        return false;
    }
    let mut want = [None; 4];
    for (w, b) in want.iter_mut().zip(&values) {
        *w = Some(*b);
    }
    let (at, swz) = find_or_add(pool, want);
    let v = pool[at];
    for &k in &consts {
        let s = &mut i.srcs[k];
        let old = pool_value_swz(pool, s, lanes);
        let mut new = s.swz;
        for (c, b) in old {
            let pos = (0..4).find(|&j| want[j] == Some(b)).map_or(0, |j| swz[j]);
            debug_assert_eq!(v[pos as usize], b);
            new[c] = pos;
        }
        s.reg = Reg::Named(format!("c{at}"));
        s.swz = tidy(new, lanes);
    }
    true
}

/// (lane, value) of each lane of constant operand `s` in `lanes`.
fn pool_value_swz(pool: &[[u32; 4]], s: &Src, lanes: u8) -> Vec<(usize, u32)> {
    let Some(v) = pooled(&s.reg).and_then(|k| pool.get(k)) else { return Vec::new() };
    (0..4).filter(|c| lanes & (1 << c) != 0).map(|c| (c, v[s.swz[c] as usize])).collect()
}

/// `MOV d.M, v.swz` of a temporary `v`, where `d` has no other writer and
/// `v` is not written again while `d` is read: readers of `d` read `v`.
pub(super) fn propagate_copies(insts: &mut Vec<Inst>) {
    let mut q = 0;
    while q < insts.len() {
        if propagate(insts, q) {
            insts.remove(q);
        } else {
            q += 1;
        }
    }
}

fn propagate(insts: &mut [Inst], q: usize) -> bool {
    let mov = &insts[q];
    let [src] = mov.srcs.as_slice() else { return false };
    let (Reg::Temp(_), Reg::Temp(_)) = (&mov.dst, &src.reg) else { return false };
    if mov.op != "MOV" || mov.sat || src.neg || src.reg == mov.dst {
        return false;
    }
    let (d, v) = (mov.dst.clone(), src.reg.clone());
    if insts.iter().enumerate().any(|(k, i)| k != q && i.dst == d) {
        return false;
    }
    let read = comps(src, mov.mask);
    let last = insts.iter().rposition(|i| i.srcs.iter().any(|s| s.reg == d)).unwrap_or(q);
    if insts[q + 1..=last.max(q)].iter().any(|i| writes(i, &v, read)) {
        return false;
    }
    let swz = src.swz;
    for i in insts[q + 1..].iter_mut() {
        for s in i.srcs.iter_mut().filter(|s| s.reg == d) {
            s.reg = v.clone();
            s.swz = s.swz.map(|k| swz[k as usize]);
        }
    }
    true
}

/// ARB fragment programs: `SLT t, x, 0` read only by `CMP d, -t, a, b`
/// (`select(x < 0, a, b)`) is `CMP d, x, a, b`, and `SLT t, 0, x` is
/// `CMP d, -x, a, b`: the same choice for every `x`, NaN included.
pub(super) fn compare_in_cmp(insts: &mut Vec<Inst>, pool: &[[u32; 4]]) {
    if insts.len() > MAX_REWRITTEN {
        return;
    }
    let zero = |s: &Src, lanes: u8| {
        (0..4).filter(|c| lanes & (1 << c) != 0).all(|c| value(pool, s, c).is_some_and(|b| b & 0x7fff_ffff == 0))
    };
    let mut q = 0;
    while q < insts.len() {
        let cmp = &insts[q];
        let found = match (cmp.op, cmp.srcs.first()) {
            ("CMP", Some(Src { reg: t @ Reg::Temp(_), neg: true, .. })) => {
                let t = t.clone();
                let defs: Vec<usize> = (0..insts.len()).filter(|&k| insts[k].dst == t).collect();
                let readers = insts.iter().filter(|i| i.srcs.iter().any(|s| s.reg == t)).count();
                let one_read = cmp.srcs.iter().filter(|s| s.reg == t).count() == 1;
                match defs.as_slice() {
                    [p] if *p < q && readers == 1 && one_read && insts[*p].op == "SLT" && !insts[*p].sat => {
                        let slt = &insts[*p];
                        let (a, b) = (&slt.srcs[0], &slt.srcs[1]);
                        let x = if zero(b, slt.mask) {
                            Some(a.clone())
                        } else if zero(a, slt.mask) {
                            Some(b.negate())
                        } else {
                            None
                        };
                        let clobbered =
                            |x: &Src| insts[*p + 1..q].iter().any(|i| writes(i, &x.reg, comps(x, slt.mask)));
                        x.filter(|x| !clobbered(x)).map(|x| (*p, x))
                    }
                    _ => None,
                }
            }
            _ => None,
        };
        if let Some((p, x)) = found {
            let t = insts[q].srcs[0].swz;
            insts[q].srcs[0] = Src { swz: t.map(|k| x.swz[k as usize]), ..x };
            insts.remove(p);
            q -= 1;
        }
        q += 1;
    }
}

/// All of the above, to a fixed point.
pub(super) fn optimize(insts: &mut Vec<Inst>, pool: &mut Vec<[u32; 4]>, fp: bool) {
    if insts.len() > MAX_REWRITTEN {
        return;
    }
    loop {
        let before = insts.len();
        shrink_masks(insts);
        fold_moves(insts, fp);
        propagate_copies(insts);
        merge_lanes(insts, pool);
        if insts.len() == before {
            break;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(v: u32, swz: [u8; 4]) -> Src {
        Src { swz, ..Src::temp(v) }
    }
    fn c(k: usize, swz: [u8; 4]) -> Src {
        Src { swz, ..Src::named(format!("c{k}")) }
    }
    fn i(op: &'static str, dst: u32, mask: u8, srcs: Vec<Src>) -> Inst {
        Inst { op, sat: false, dst: Reg::Temp(dst), mask, srcs, tex: None, span: None }
    }
    fn out(mask: u8, src: Src) -> Inst {
        Inst { dst: Reg::Named("result.color".into()), ..i("MOV", 0, mask, vec![src]) }
    }
    fn bits(x: f32) -> u32 {
        x.to_bits()
    }
    const X: [u8; 4] = [0; 4];
    const XYZW: [u8; 4] = [0, 1, 2, 3];

    #[test]
    fn unread_components_are_not_written() {
        // {a, b, 0} read by a 2D lookup: z is dead, and so is its MOV.
        let mut v = vec![
            i("MOV", 1, 0b001, vec![t(0, X)]),
            i("MOV", 1, 0b010, vec![t(0, [1; 4])]),
            i("MOV", 1, 0b100, vec![c(0, X)]),
            Inst { tex: Some((0, "2D")), ..i("TEX", 2, 15, vec![t(1, XYZW)]) },
            out(15, t(2, XYZW)),
        ];
        shrink_masks(&mut v);
        assert_eq!(v.len(), 4);
        assert!(v.iter().all(|x| x.op != "MOV" || x.mask != 0b100 || x.dst != Reg::Temp(1)));
        // A 3D lookup reads r: nothing goes.
        let mut w = vec![
            i("MOV", 1, 0b111, vec![t(0, XYZW)]),
            Inst { tex: Some((0, "3D")), ..i("TEX", 2, 15, vec![t(1, XYZW)]) },
            out(15, t(2, XYZW)),
        ];
        shrink_masks(&mut w);
        assert_eq!(w[0].mask, 0b111);
    }

    #[test]
    fn a_moved_value_is_computed_in_place() {
        // MUL t5.x = t0.y * c0.x; MOV t1.z, t5.x  →  MUL t1.z, t0.y, c0.x
        let mut v = vec![
            i("MUL", 5, 0b001, vec![t(0, [1; 4]), c(0, X)]),
            i("MOV", 1, 0b100, vec![t(5, X)]),
            out(15, t(1, XYZW)),
        ];
        fold_moves(&mut v, true);
        assert_eq!(v.len(), 2);
        assert_eq!((v[0].dst.clone(), v[0].mask), (Reg::Temp(1), 0b100));
        assert_eq!(v[0].srcs[0].swz[2], 1, "lane z reads t0.y");
        // A permuting move: ADD t5.xy = t0.xy + t1.xy; MOV t2.xy, t5.yx.
        let mut p = vec![
            i("ADD", 5, 0b011, vec![t(0, XYZW), t(1, XYZW)]),
            i("MOV", 2, 0b011, vec![t(5, [1, 0, 0, 0])]),
            out(15, t(2, XYZW)),
        ];
        fold_moves(&mut p, true);
        assert_eq!(p.len(), 2);
        assert_eq!(&p[0].srcs[0].swz[..2], &[1, 0]);
        assert_eq!(&p[0].srcs[1].swz[..2], &[1, 0]);
        // _SAT moves into the producer in fragment programs only.
        let sat = || vec![i("MUL", 5, 1, vec![t(0, X), t(0, X)]), Inst { sat: true, ..i("MOV", 1, 1, vec![t(5, X)]) }];
        let mut f = sat();
        fold_moves(&mut f, true);
        assert!(f.len() == 1 && f[0].sat && f[0].op == "MUL");
        let mut vp = sat();
        fold_moves(&mut vp, false);
        assert_eq!(vp.len(), 2);
    }

    #[test]
    fn a_fold_that_would_be_seen_early_is_refused() {
        // t1.x is read between the producer and the move: writing it early
        // would change what that read sees.
        let keep = |v: Vec<Inst>| {
            let mut w = v.clone();
            fold_moves(&mut w, true);
            assert_eq!(w.len(), v.len());
        };
        keep(vec![
            i("MOV", 1, 1, vec![c(0, X)]),
            i("MUL", 5, 1, vec![t(0, X), t(0, X)]),
            i("ADD", 6, 1, vec![t(1, X), t(1, X)]),
            i("MOV", 1, 1, vec![t(5, X)]),
        ]);
        // The value is read twice.
        keep(vec![
            i("MUL", 5, 1, vec![t(0, X), t(0, X)]),
            i("MOV", 1, 1, vec![t(5, X)]),
            i("MOV", 2, 1, vec![t(5, X)]),
        ]);
        // A texture result stays where TEX put it.
        keep(vec![Inst { tex: Some((0, "2D")), ..i("TEX", 5, 15, vec![t(0, XYZW)]) }, i("MOV", 1, 1, vec![t(5, X)])]);
    }

    #[test]
    fn lanes_of_one_register_merge_with_pooled_constants() {
        let mut pool = vec![[bits(0.866); 4], [bits(0.5); 4]];
        let mut v = vec![
            i("MUL", 1, 0b01, vec![t(0, X), c(0, X)]),
            i("MUL", 1, 0b10, vec![t(0, X), c(1, X)]),
            out(15, t(1, XYZW)),
        ];
        merge_lanes(&mut v, &mut pool);
        assert_eq!(v.len(), 2);
        assert_eq!(v[0].mask, 0b11);
        let k = pooled(&v[0].srcs[1].reg).unwrap();
        let lane = |l: usize| f32::from_bits(pool[k][v[0].srcs[1].swz[l] as usize]);
        assert_eq!((lane(0), lane(1)), (0.866, 0.5));
        // A negated constant keeps its sign in the pooled vector.
        let mut pool = vec![[bits(2.0); 4]];
        let mut n = vec![
            i("MUL", 1, 0b01, vec![t(0, X), c(0, X)]),
            i("MUL", 1, 0b10, vec![t(0, X), Src { neg: true, ..c(0, X) }]),
        ];
        merge_lanes(&mut n, &mut pool);
        assert_eq!(n.len(), 1);
        let s = &n[0].srcs[1];
        let k = pooled(&s.reg).unwrap();
        assert_eq!(f32::from_bits(pool[k][s.swz[1] as usize]), -2.0);
        assert!(!s.neg);
    }

    #[test]
    fn dependent_lanes_do_not_merge() {
        let mut pool = vec![[bits(1.0); 4]];
        // The second reads the first's result.
        let mut v = vec![i("ADD", 1, 0b01, vec![t(0, X), c(0, X)]), i("ADD", 1, 0b10, vec![t(1, X), c(0, X)])];
        merge_lanes(&mut v, &mut pool);
        assert_eq!(v.len(), 2);
        // An operand of the second is written in between, and the first's
        // result is read in between: neither may move.
        let mut w = vec![
            i("ADD", 1, 0b01, vec![t(0, X), c(0, X)]),
            i("MOV", 7, 0b01, vec![t(1, X)]),
            i("MOV", 0, 0b10, vec![c(0, X)]),
            i("ADD", 1, 0b10, vec![t(0, [1; 4]), c(0, X)]),
        ];
        merge_lanes(&mut w, &mut pool);
        assert_eq!(w.len(), 4);
        // Different operands that are not both constants.
        let mut x = vec![i("MUL", 1, 0b01, vec![t(0, X), t(2, X)]), i("MUL", 1, 0b10, vec![t(0, X), t(3, X)])];
        merge_lanes(&mut x, &mut pool);
        assert_eq!(x.len(), 2);
    }

    #[test]
    fn constants_of_one_instruction_share_a_vector() {
        let mut pool = vec![[bits(0.7); 4], [bits(0.5); 4]];
        let mut m = i("MAD", 1, 1, vec![c(0, X), t(0, X), c(1, X)]);
        assert!(pool_operands(&mut m, &mut pool));
        assert_eq!(m.srcs[0].reg, m.srcs[2].reg);
        let k = pooled(&m.srcs[0].reg).unwrap();
        assert_eq!(f32::from_bits(pool[k][m.srcs[0].swz[0] as usize]), 0.7);
        assert_eq!(f32::from_bits(pool[k][m.srcs[2].swz[0] as usize]), 0.5);
        // Five distinct values do not fit.
        let mut pool = vec![[bits(1.0), bits(2.0), bits(3.0), bits(4.0)], [bits(5.0); 4]];
        let mut w = i("MAD", 1, 15, vec![c(0, XYZW), t(0, XYZW), c(1, X)]);
        assert!(!pool_operands(&mut w, &mut pool));
    }

    #[test]
    fn readers_of_a_copy_read_the_original() {
        let mut v = vec![
            i("MUL", 0, 15, vec![t(9, XYZW), t(9, XYZW)]),
            i("MOV", 1, 0b111, vec![t(0, [2, 1, 0, 0])]),
            i("RCP", 0, 1, vec![t(0, [3; 4])]),
            i("MUL", 2, 0b111, vec![t(1, XYZW), t(0, X)]),
        ];
        // t0.x is written again while t1 is read: the copy stays.
        let mut kept = v.clone();
        propagate_copies(&mut kept);
        assert_eq!(kept.len(), 4);
        v[2].dst = Reg::Temp(3);
        v[3].srcs[1] = t(3, X);
        propagate_copies(&mut v);
        assert_eq!(v.len(), 3);
        assert_eq!(v[2].srcs[0].reg, Reg::Temp(0));
        assert_eq!(&v[2].srcs[0].swz[..3], &[2, 1, 0]);
    }

    #[test]
    fn a_comparison_with_zero_becomes_the_cmp_condition() {
        let pool = vec![[0; 4], [bits(0.5); 4]];
        let select = |cond: Inst| {
            vec![
                cond,
                i("CMP", 2, 1, vec![Src { neg: true, ..t(1, X) }, Src { neg: true, ..t(0, [1; 4]) }, t(0, [1; 4])]),
            ]
        };
        let mut lt = select(i("SLT", 1, 1, vec![t(0, [1; 4]), c(0, X)]));
        compare_in_cmp(&mut lt, &pool);
        assert_eq!(lt.len(), 1);
        assert_eq!((lt[0].srcs[0].reg.clone(), lt[0].srcs[0].swz[0], lt[0].srcs[0].neg), (Reg::Temp(0), 1, false));
        // 0 < x: the condition is -x.
        let mut gt = select(i("SLT", 1, 1, vec![c(0, X), t(0, [1; 4])]));
        compare_in_cmp(&mut gt, &pool);
        assert!(gt.len() == 1 && gt[0].srcs[0].neg);
        // Against 0.5 the comparison stays.
        let mut half = select(i("SLT", 1, 1, vec![t(0, [1; 4]), c(1, X)]));
        compare_in_cmp(&mut half, &pool);
        assert_eq!(half.len(), 2);
    }

    #[test]
    fn a_list_past_the_bound_is_left_as_selected() {
        // One fold is possible in each list; past the bound it is not made.
        let list = |pad: usize| {
            let mut v: Vec<Inst> = (0..pad).map(|k| i("MOV", 1000 + k as u32, 1, vec![c(0, X)])).collect();
            v.push(i("MUL", 5, 1, vec![t(0, X), t(0, X)]));
            v.push(i("MOV", 1, 1, vec![t(5, X)]));
            v.push(out(1, t(1, X)));
            v.extend((0..pad).map(|k| out(2, t(1000 + k as u32, X))));
            v
        };
        let mut pool = vec![[0; 4]];
        let mut small = list(10);
        optimize(&mut small, &mut pool, true);
        assert!(!small.iter().any(|x| x.op == "MOV" && x.dst == Reg::Temp(1)), "folded");
        let mut big = list(MAX_REWRITTEN / 2);
        let n = big.len();
        optimize(&mut big, &mut pool, true);
        assert_eq!(big.len(), n, "left as selected");
    }
}
