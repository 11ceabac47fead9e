//! Assembly back ends for NV30: `!!VP2.0` (NV_vertex_program2) and
//! `!!FP1.0` (NV_fragment_program), plus a checker written from those
//! specifications.
//!
//! The back end is a translation layer over the ARB back end's instruction
//! selection ([`super::arb::select`]): the ARB instruction list over virtual
//! registers is rewritten into the NV instruction set, legalised for the NV
//! operand rules, then output forwarding and linear-scan allocation are the
//! ARB ones. Only naming and formatting are NV's own.
//!
//! Rewrites (ARB → NV):
//! - fragment `SUB a, b` → `ADDR a, -b`; fragment `ABS a` → `MAXR a, -a`;
//! - fragment `CMP d, -c, a, b` (the ARB `select`) → `LRPR d, c, a, b`:
//!   exact for the 0/1 booleans RTSL's conditions produce;
//! - `XPD` (neither profile has it) → `MUL` + `MAD` with rotated swizzles;
//! - vertex `POW` (VP2 has none) → `LG2`, `MUL`, `EX2`;
//! - an instruction reading more than one distinct parameter/constant or
//!   more than one distinct attribute first `MOV`s the extra ones to
//!   temporaries (NV_vertex_program's one-unique-`c[]`/one-unique-`v[]`
//!   rule; applied to `f[]` and constants of fragment programs too —
//!   see "Uncertain" below).
//!
//! Names: vertex parameters are `c[k]` (the ARB `program.local[k]` slot
//! numbers), followed by the pooled constants at `c[locals + i]`, whose
//! values the host loads ([`NvPrograms::vertex_constants`]; VP2 has no
//! literal constants). Attributes are `v[location]`, interpolants
//! `o[TEXn]`/`f[TEXn]`, the position `o[HPOS]`, the colour `o[COLR]`,
//! `xyz_screen()` reads `f[WPOS]`. Fragment parameters are named,
//! `DECLARE L{k};` per local slot (set with `glProgramNamedParameter4fNV`),
//! pooled constants are `DEFINE K{i} = {…};`. Fragment ALU instructions use
//! fp32 (`R` suffix) and `R` temporaries; textures are `TEXn, 2D|3D|CUBE`.
//!
//! Counts: `instructions` excludes `END` (NV's limits and the NVIDIA
//! compiler's reported figures count executed instructions only);
//! `half_slots` counts each `R` temporary as two fp16 slots, each `H` as one.
//!
//! Uncertain (from memory of the specifications, not verified against a
//! driver): whether NV_fragment_program restricts an instruction to one
//! unique constant and one unique `f[]` register (assumed yes, as NV30
//! embeds constants in the instruction); whether VP2 has `POW` (assumed
//! no); whether `p[n]` local parameters are accepted by FP1.0 (the checker
//! accepts them, the emitter uses `DECLARE` names instead); precision
//! suffixes accepted per opcode (the checker allows `R`/`H`/`X` on every
//! ALU opcode except pack/unpack).

use std::collections::{BTreeSet, HashSet};
use std::fmt::Write;
use std::sync::OnceLock;

use rtsl_ir::{Level, Program, Span};

use crate::arb::{allocate, drop_self_moves, fmt_float, forward_outputs, repool, select, Inst, Reg, Src, XYZW};
use crate::error::Error;
use crate::peephole::{optimize, pool_operands};
use crate::plan::Plan;

/// Counts of one NV program; equal to what [`check_nv`] counts in its text.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct NvCounts {
    /// Instructions, `END` excluded.
    pub instructions: u32,
    /// `TEX`, `TXP`, `TXD` (fragment programs).
    pub tex_instructions: u32,
    /// Distinct temporaries (`R` and `H`).
    pub temporaries: u32,
    /// Temporary storage in fp16 slots: `R` counts 2, `H` counts 1.
    pub half_slots: u32,
}

#[derive(Clone, Debug)]
pub struct NvPrograms {
    pub vertex: String,
    pub fragment: String,
    pub vertex_counts: NvCounts,
    pub fragment_counts: NvCounts,
    /// `c[n]` registers of the vertex program that hold constants, and their values.
    pub vertex_constants: Vec<(u32, [f32; 4])>,
    /// Per line of each text, the source it computes.
    pub vertex_lines: Vec<Option<Span>>,
    pub fragment_lines: Vec<Option<Span>>,
}

/// The NV30 limits the emitter and the checker enforce, from
/// `profiles/nv30.toml` (the one place they are written down).
struct NvLimits {
    vp_instructions: u32,
    vp_temps: u32,
    vp_params: u32,
    vp_attribs: u32,
    fp_instructions: u32,
    /// fp16 temporary slots: each fp32 `R` register takes two.
    fp_half_slots: u32,
    fp_tex_units: u32,
    tex_coords: u32,
}

fn lim() -> &'static NvLimits {
    static L: OnceLock<NvLimits> = OnceLock::new();
    L.get_or_init(|| {
        // A limit missing from the bundled profile (a test forbids it) is no limit.
        let p = crate::cost::profile("nv30");
        let (v, f) = p.map_or_else(Default::default, |p| (p.vertex, p.fragment));
        let get = |x: Option<u32>| x.unwrap_or(u32::MAX);
        NvLimits {
            vp_instructions: get(v.instructions),
            vp_temps: get(v.temporaries),
            vp_params: get(v.parameters),
            vp_attribs: get(v.attributes),
            fp_instructions: get(f.instructions),
            fp_half_slots: f.temporaries.map_or(u32::MAX, |t| t.saturating_mul(2)),
            fp_tex_units: get(f.textures),
            tex_coords: get(f.interpolants),
        }
    })
}

/// `s` with its swizzle permuted: component `i` reads `s`'s component `p[i]`.
fn sw(s: &Src, p: [usize; 4]) -> Src {
    Src { swz: p.map(|k| s.swz[k]), ..s.clone() }
}

/// An instruction added for `of` (same source).
fn inst(op: &'static str, dst: Reg, mask: u8, srcs: Vec<Src>, of: &Inst) -> Inst {
    Inst { op, sat: false, dst, mask, srcs, tex: None, span: of.span }
}

/// ARB opcodes to NV ones, over virtual registers.
fn lower(insts: Vec<Inst>, next: &mut u32, fp: bool) -> Vec<Inst> {
    let mut fresh = || {
        *next += 1;
        *next - 1
    };
    let mut out = Vec::with_capacity(insts.len());
    for mut i in insts {
        match i.op {
            "SUB" if fp => {
                i.op = "ADD";
                i.srcs[1] = i.srcs[1].negate();
                out.push(i);
            }
            "ABS" if fp => {
                i.op = "MAX";
                let a = i.srcs[0].clone();
                i.srcs = vec![a.negate(), a];
                out.push(i);
            }
            "CMP" => {
                i.op = "LRP";
                i.srcs[0] = i.srcs[0].negate();
                out.push(i);
            }
            "XPD" => {
                let (a, b, t) = (i.srcs[0].clone(), i.srcs[1].clone(), fresh());
                out.push(inst("MUL", Reg::Temp(t), 7, vec![sw(&a, [2, 0, 1, 3]), sw(&b, [1, 2, 0, 3])], &i));
                out.push(Inst {
                    op: "MAD",
                    srcs: vec![sw(&a, [1, 2, 0, 3]), sw(&b, [2, 0, 1, 3]), Src::temp(t).negate()],
                    ..i
                });
            }
            "POW" if !fp => {
                let t = fresh();
                out.push(inst("LG2", Reg::Temp(t), 1, vec![i.srcs[0].clone()], &i));
                out.push(inst("MUL", Reg::Temp(t), 1, vec![Src::temp(t).comp(0), i.srcs[1].clone()], &i));
                out.push(Inst { op: "EX2", srcs: vec![Src::temp(t).comp(0)], ..i });
            }
            _ => out.push(i),
        }
    }
    out
}

/// 0: parameter or constant, 1: attribute.
fn class(r: &Reg) -> Option<u8> {
    let Reg::Named(n) = r else { return None };
    if n.starts_with("program.local") || n.starts_with('c') {
        Some(0)
    } else if n.starts_with("vertex.") || n.starts_with("fragment.") {
        Some(1)
    } else {
        None
    }
}

/// At most one distinct parameter and one distinct attribute per instruction.
fn legalize(insts: Vec<Inst>, pool: &mut Vec<[u32; 4]>, next: &mut u32) -> Vec<Inst> {
    let mut out = Vec::with_capacity(insts.len());
    for mut i in insts {
        pool_operands(&mut i, pool);
        for c in [0u8, 1] {
            let mut seen: Vec<Reg> = Vec::new();
            for s in &i.srcs {
                if class(&s.reg) == Some(c) && !seen.contains(&s.reg) {
                    seen.push(s.reg.clone());
                }
            }
            for r in seen.into_iter().skip(1) {
                let t = *next;
                *next += 1;
                let src = Src { reg: r.clone(), swz: [0, 1, 2, 3], neg: false };
                out.push(inst("MOV", Reg::Temp(t), 15, vec![src], &i));
                for s in i.srcs.iter_mut().filter(|s| s.reg == r) {
                    s.reg = Reg::Temp(t);
                }
            }
        }
        out.push(i);
    }
    out
}

fn index_of(n: &str, prefix: &str) -> Option<u32> {
    n.strip_prefix(prefix)?.strip_suffix(']')?.parse().ok()
}

/// The NV name of an ARB register.
fn nv_reg(r: &Reg, fp: bool, locals: u32) -> Result<String, Error> {
    let n = match r {
        Reg::Temp(t) => return Ok(format!("R{t}")),
        Reg::Named(n) => n.as_str(),
    };
    let bad = || Error::internal(format!("no NV name for `{n}`"));
    let texn = |k: u32, file: char| {
        if k < lim().tex_coords {
            Ok(format!("{file}[TEX{k}]"))
        } else {
            Err(Error::over_limit(format!("interpolant {k}: NV30 has {} texture coordinate sets", lim().tex_coords)))
        }
    };
    match n {
        "result.position" => Ok("o[HPOS]".into()),
        "result.color" => Ok("o[COLR]".into()),
        "fragment.position" => Ok("f[WPOS]".into()),
        _ if n.starts_with("program.local[") => {
            let k = index_of(n, "program.local[").ok_or_else(bad)?;
            Ok(if fp { format!("L{k}") } else { format!("c[{k}]") })
        }
        _ if n.starts_with("vertex.attrib[") => {
            let k = index_of(n, "vertex.attrib[").ok_or_else(bad)?;
            if k < lim().vp_attribs {
                Ok(format!("v[{k}]"))
            } else {
                Err(Error::over_limit(format!("attribute {k}: VP2 has {} attribute registers", lim().vp_attribs)))
            }
        }
        _ if n.starts_with("result.texcoord[") => texn(index_of(n, "result.texcoord[").ok_or_else(bad)?, 'o'),
        _ if n.starts_with("fragment.texcoord[") => texn(index_of(n, "fragment.texcoord[").ok_or_else(bad)?, 'f'),
        _ => {
            let i: u32 = n.strip_prefix('c').and_then(|d| d.parse().ok()).ok_or_else(bad)?;
            if fp {
                Ok(format!("K{i}"))
            } else if locals + i < lim().vp_params {
                Ok(format!("c[{}]", locals + i))
            } else {
                Err(Error::over_limit(format!(
                    "constant c[{}]: VP2 has {} parameter registers",
                    locals + i,
                    lim().vp_params
                )))
            }
        }
    }
}

fn fmt_src(s: &Src, fp: bool, locals: u32) -> Result<String, Error> {
    let mut o = String::new();
    if s.neg {
        o.push('-');
    }
    o.push_str(&nv_reg(&s.reg, fp, locals)?);
    o.push_str(&crate::arb::fmt_swizzle(s));
    Ok(o)
}

fn is_tex_op(op: &str) -> bool {
    matches!(op, "TEX" | "TXP" | "TXD")
}

fn line(i: &Inst, fp: bool, locals: u32) -> Result<String, Error> {
    let mut l = i.op.to_string();
    if fp && !is_tex_op(i.op) {
        l.push('R');
    }
    if i.sat {
        if !fp {
            return Err(Error::internal("saturation in a vertex program"));
        }
        l.push_str("_SAT");
    }
    write!(l, " {}", nv_reg(&i.dst, fp, locals)?).ok();
    if i.mask != 15 {
        l.push('.');
        l.extend((0..4).filter(|c| i.mask & (1 << c) != 0).map(|c| XYZW[c]));
    }
    for s in &i.srcs {
        write!(l, ", {}", fmt_src(s, fp, locals)?).ok();
    }
    if let Some((unit, target)) = i.tex {
        if unit >= lim().fp_tex_units as usize {
            return Err(Error::over_limit(format!(
                "texture unit {unit}: NV_fragment_program has {}",
                lim().fp_tex_units
            )));
        }
        write!(l, ", TEX{unit}, {target}").ok();
    }
    l.push(';');
    Ok(l)
}

fn local_count(plan: &Plan) -> u32 {
    plan.uniforms
        .iter()
        .map(|u| match u.ty {
            "matrix3" => 3,
            "matrix4" => 4,
            _ => 1,
        })
        .sum()
}

/// Emits the `!!VP2.0` and `!!FP1.0` programs of `p`.
pub fn emit_nv(p: &Program, plan: &Plan) -> Result<NvPrograms, Error> {
    let locals = local_count(plan);
    let mut progs = NvPrograms {
        vertex: String::new(),
        fragment: String::new(),
        vertex_counts: NvCounts::default(),
        fragment_counts: NvCounts::default(),
        vertex_constants: Vec::new(),
        vertex_lines: Vec::new(),
        fragment_lines: Vec::new(),
    };
    for s in select(p, plan, "NV30")? {
        let fp = s.stage == Level::Fragment;
        let ctx = |e: Error| e.in_stage(&p.shader, s.stage, "NV30");
        let mut next = s.next_virtual;
        let mut insts = lower(s.insts, &mut next, fp);
        let mut pool = s.pool;
        forward_outputs(&mut insts);
        optimize(&mut insts, &mut pool, fp);
        let mut insts = legalize(insts, &mut pool, &mut next);
        let temps = allocate(&mut insts);
        drop_self_moves(&mut insts);
        let pool = repool(&mut insts, &pool);
        let counts = NvCounts {
            instructions: insts.len() as u32,
            tex_instructions: insts.iter().filter(|i| is_tex_op(i.op)).count() as u32,
            temporaries: temps,
            half_slots: 2 * temps,
        };
        let l = lim();
        let (max_inst, max_temps) =
            if fp { (l.fp_instructions, l.fp_half_slots / 2) } else { (l.vp_instructions, l.vp_temps) };
        if counts.instructions > max_inst {
            let e = format!("{} instructions, over the limit of {max_inst}", counts.instructions);
            return Err(ctx(Error::over_limit(e)));
        }
        if temps > max_temps {
            return Err(ctx(Error::over_limit(format!("{temps} temporaries, over the limit of {max_temps}"))));
        }
        let mut o = format!(
            "{}\n# Generated by rtsl from surface shader `{}`: {} program.\n",
            if fp { "!!FP1.0" } else { "!!VP2.0" },
            p.shader,
            s.stage.as_str()
        );
        let values = |c: &[u32; 4]| c.map(f32::from_bits);
        let list = |v: [f32; 4]| v.map(|x| fmt_float(x as f64)).join(", ");
        if fp {
            for k in 0..locals {
                writeln!(o, "DECLARE L{k};").ok();
            }
            for (i, c) in pool.iter().enumerate() {
                writeln!(o, "DEFINE K{i} = {{{}}};", list(values(c))).ok();
            }
        } else {
            for (i, c) in pool.iter().enumerate() {
                let r = locals + i as u32;
                writeln!(o, "# c[{r}] = {{{}}}", list(values(c))).ok();
                progs.vertex_constants.push((r, values(c)));
            }
        }
        let mut lines = vec![None; o.lines().count()];
        for i in &insts {
            writeln!(o, "{}", line(i, fp, locals).map_err(ctx)?).ok();
            lines.push(i.span);
        }
        o.push_str("END\n");
        lines.push(None);
        if fp {
            progs.fragment = o;
            progs.fragment_counts = counts;
            progs.fragment_lines = lines;
        } else {
            progs.vertex = o;
            progs.vertex_counts = counts;
            progs.vertex_lines = lines;
        }
    }
    Ok(progs)
}

// ---------------------------------------------------------------------------
// Checker
// ---------------------------------------------------------------------------

/// What [`check_nv`] found in a program text.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct NvCheck {
    pub fragment: bool,
    pub counts: NvCounts,
}

#[derive(Copy, Clone, PartialEq)]
enum Arg {
    /// A vector operand.
    V,
    /// A scalar operand (needs a one-component swizzle).
    S,
}

use Arg::{S, V};

/// NV_vertex_program2 opcodes (branching `ARA BRA CAL RET` not handled here).
const VP2_OPS: &[(&str, &[Arg])] = &[
    ("ABS", &[V]),
    ("ADD", &[V, V]),
    ("ARL", &[S]),
    ("COS", &[S]),
    ("DP3", &[V, V]),
    ("DP4", &[V, V]),
    ("DPH", &[V, V]),
    ("DST", &[V, V]),
    ("EX2", &[S]),
    ("EXP", &[S]),
    ("FLR", &[V]),
    ("FRC", &[V]),
    ("LG2", &[S]),
    ("LIT", &[V]),
    ("LOG", &[S]),
    ("MAD", &[V, V, V]),
    ("MAX", &[V, V]),
    ("MIN", &[V, V]),
    ("MOV", &[V]),
    ("MUL", &[V, V]),
    ("RCC", &[S]),
    ("RCP", &[S]),
    ("RSQ", &[S]),
    ("SEQ", &[V, V]),
    ("SFL", &[V, V]),
    ("SGE", &[V, V]),
    ("SGT", &[V, V]),
    ("SIN", &[S]),
    ("SLE", &[V, V]),
    ("SLT", &[V, V]),
    ("SNE", &[V, V]),
    ("SSG", &[V]),
    ("STR", &[V, V]),
    ("SUB", &[V, V]),
];

/// NV_fragment_program opcodes (`KIL` is handled separately).
const FP1_OPS: &[(&str, &[Arg])] = &[
    ("ADD", &[V, V]),
    ("COS", &[S]),
    ("DDX", &[V]),
    ("DDY", &[V]),
    ("DP3", &[V, V]),
    ("DP4", &[V, V]),
    ("DST", &[V, V]),
    ("EX2", &[S]),
    ("FLR", &[V]),
    ("FRC", &[V]),
    ("LG2", &[S]),
    ("LIT", &[V]),
    ("LRP", &[V, V, V]),
    ("MAD", &[V, V, V]),
    ("MAX", &[V, V]),
    ("MIN", &[V, V]),
    ("MOV", &[V]),
    ("MUL", &[V, V]),
    ("PK2H", &[V]),
    ("PK2US", &[V]),
    ("PK4B", &[V]),
    ("PK4UB", &[V]),
    ("POW", &[S, S]),
    ("RCP", &[S]),
    ("RFL", &[V, V]),
    ("RSQ", &[S]),
    ("SEQ", &[V, V]),
    ("SFL", &[V, V]),
    ("SGE", &[V, V]),
    ("SGT", &[V, V]),
    ("SIN", &[S]),
    ("SLE", &[V, V]),
    ("SLT", &[V, V]),
    ("SNE", &[V, V]),
    ("STR", &[V, V]),
    ("TEX", &[V]),
    ("TXD", &[V, V, V]),
    ("TXP", &[V]),
    ("UP2H", &[S]),
    ("UP2US", &[S]),
    ("UP4B", &[S]),
    ("UP4UB", &[S]),
    ("X2D", &[V, V, V]),
];

const CONDS: &[&str] = &["EQ", "GE", "GT", "LE", "LT", "NE", "TR", "FL"];

/// Splits on commas outside braces.
fn operands(s: &str) -> Vec<&str> {
    let mut v = Vec::new();
    let (mut depth, mut start) = (0i32, 0usize);
    for (i, ch) in s.char_indices() {
        match ch {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                v.push(s[start..i].trim());
                start = i + 1;
            }
            _ => {}
        }
    }
    if !s.trim().is_empty() {
        v.push(s[start..].trim());
    }
    v
}

fn numbered(s: &str, prefix: &str, max: u32) -> Option<u32> {
    let d = s.strip_prefix(prefix)?;
    if d.is_empty() || !d.bytes().all(|b| b.is_ascii_digit()) || (d.len() > 1 && d.starts_with('0')) {
        return None;
    }
    d.parse().ok().filter(|&n| n < max)
}

fn is_swizzle(s: &str) -> bool {
    (s.len() == 1 || s.len() == 4) && s.chars().all(|c| "xyzw".contains(c))
}

fn is_mask(s: &str) -> bool {
    let idx: Vec<Option<usize>> = s.chars().map(|c| "xyzw".find(c)).collect();
    !s.is_empty() && idx.iter().all(Option::is_some) && idx.windows(2).all(|w| w[0] < w[1])
}

/// A condition `GT` or `GT.xyzw`.
fn condition(s: &str) -> Result<(), String> {
    let (c, swz) = s.split_once('.').unwrap_or((s, "xyzw"));
    if !CONDS.contains(&c) || !is_swizzle(swz) {
        return Err(format!("bad condition `{s}`"));
    }
    Ok(())
}

/// `reg` and its swizzle/mask suffix (after the `]` of an array register).
fn split_suffix(s: &str) -> (&str, Option<&str>) {
    let from = s.find(']').unwrap_or(0);
    match s[from..].find('.') {
        Some(k) => (&s[..from + k], Some(&s[from + k + 1..])),
        None => (s, None),
    }
}

struct Checker {
    fp: bool,
    names: HashSet<String>,
    r: BTreeSet<u32>,
    h: BTreeSet<u32>,
    writes_out: bool,
}

/// Kind of a source register, for the one-unique-register rules.
#[derive(PartialEq)]
enum SrcKind {
    Temp,
    Param(String),
    Attrib(String),
}

impl Checker {
    fn temp(&mut self, s: &str) -> Option<SrcKind> {
        let max_r = if self.fp { lim().fp_half_slots / 2 } else { lim().vp_temps };
        if let Some(n) = numbered(s, "R", max_r) {
            self.r.insert(n);
            return Some(SrcKind::Temp);
        }
        if self.fp {
            if let Some(n) = numbered(s, "H", 64) {
                self.h.insert(n);
                return Some(SrcKind::Temp);
            }
        }
        None
    }

    fn dst(&mut self, d: &str, op: &str) -> Result<(), String> {
        let d = d.trim();
        let (d, cond) = match d.find('(') {
            Some(k) => {
                let c = d[k + 1..].strip_suffix(')').ok_or_else(|| format!("bad condition in `{d}`"))?;
                (d[..k].trim(), Some(c.trim()))
            }
            None => (d, None),
        };
        if let Some(c) = cond {
            condition(c)?;
        }
        let (reg, mask) = split_suffix(d);
        if let Some(m) = mask {
            if !is_mask(m) {
                return Err(format!("bad write mask `.{m}`"));
            }
        }
        if op == "ARL" {
            return if reg == "A0" && mask == Some("x") { Ok(()) } else { Err(format!("ARL writes A0.x, not `{d}`")) };
        }
        if self.temp(reg).is_some() {
            return Ok(());
        }
        let outputs: &[&str] = if self.fp {
            &["COLR", "COLH", "DEPR"]
        } else {
            &["HPOS", "COL0", "COL1", "BFC0", "BFC1", "FOGC", "PSIZ", "CLP0", "CLP1", "CLP2", "CLP3", "CLP4", "CLP5"]
        };
        if let Some(o) = reg.strip_prefix("o[").and_then(|r| r.strip_suffix(']')) {
            if outputs.contains(&o) || (!self.fp && numbered(o, "TEX", lim().tex_coords).is_some()) {
                self.writes_out |= if self.fp { o != "DEPR" } else { o == "HPOS" };
                return Ok(());
            }
        }
        if self.fp && (reg == "RC" || reg == "HC") {
            return Ok(());
        }
        Err(format!("bad destination register `{reg}`"))
    }

    fn constant_list(s: &str) -> Result<(), String> {
        let inner =
            s.strip_prefix('{').and_then(|x| x.strip_suffix('}')).ok_or_else(|| format!("bad constant `{s}`"))?;
        let v: Vec<&str> = inner.split(',').map(str::trim).collect();
        if v.is_empty() || v.len() > 4 || v.iter().any(|x| x.parse::<f32>().is_err()) {
            return Err(format!("bad constant `{s}`"));
        }
        Ok(())
    }

    fn src(&mut self, s: &str, arg: Arg) -> Result<SrcKind, String> {
        let s0 = s;
        let s = s.trim();
        let s = s.strip_prefix('-').unwrap_or(s).trim_start();
        let s = match s.strip_prefix('|') {
            Some(x) => x.strip_suffix('|').ok_or_else(|| format!("bad absolute value `{s0}`"))?,
            None => s,
        };
        if self.fp && s.starts_with('{') {
            let end = s.find('}').ok_or_else(|| format!("bad constant `{s0}`"))?;
            Self::constant_list(&s[..=end])?;
            let rest = &s[end + 1..];
            if !rest.is_empty() && !rest.strip_prefix('.').is_some_and(is_swizzle) {
                return Err(format!("bad swizzle in `{s0}`"));
            }
            return Ok(SrcKind::Param(s[..=end].to_string()));
        }
        if self.fp && s.parse::<f32>().is_ok() {
            return Ok(SrcKind::Param(s.to_string()));
        }
        let (reg, swz) = split_suffix(s);
        match swz {
            Some(w) if !is_swizzle(w) => return Err(format!("bad swizzle `.{w}` in `{s0}`")),
            None if arg == S => return Err(format!("scalar operand `{s0}` needs a one-component swizzle")),
            Some(w) if arg == S && w.len() != 1 => {
                return Err(format!("scalar operand `{s0}` needs a one-component swizzle"))
            }
            _ => {}
        }
        if let Some(k) = self.temp(reg) {
            return Ok(k);
        }
        let inside = |p: &str| reg.strip_prefix(p).and_then(|r| r.strip_suffix(']'));
        if self.fp {
            if let Some(a) = inside("f[") {
                let ok =
                    ["WPOS", "COL0", "COL1", "FOGC"].contains(&a) || numbered(a, "TEX", lim().tex_coords).is_some();
                return if ok { Ok(SrcKind::Attrib(reg.into())) } else { Err(format!("bad attribute `{reg}`")) };
            }
            if let Some(a) = inside("p[") {
                // Local parameters p[n] (uncertain: see the module documentation).
                return match numbered(a, "", 64) {
                    Some(_) => Ok(SrcKind::Param(reg.into())),
                    None => Err(format!("bad parameter `{reg}`")),
                };
            }
            if self.names.contains(reg) {
                return Ok(SrcKind::Param(reg.into()));
            }
        } else {
            if let Some(a) = inside("v[") {
                let names = ["OPOS", "WGHT", "NRML", "COL0", "COL1", "FOGC"];
                let ok = names.contains(&a)
                    || numbered(a, "TEX", lim().tex_coords).is_some()
                    || numbered(a, "", lim().vp_attribs).is_some();
                return if ok { Ok(SrcKind::Attrib(reg.into())) } else { Err(format!("bad attribute `{reg}`")) };
            }
            if let Some(a) = inside("c[") {
                let ok = match a.strip_prefix("A0.x") {
                    Some(off) => {
                        let off: String = off.chars().filter(|c| !c.is_whitespace()).collect();
                        let off = off.strip_prefix('+').unwrap_or(&off);
                        off.is_empty() || off.parse::<i32>().is_ok_and(|o| (-64..64).contains(&o))
                    }
                    None => numbered(a, "", lim().vp_params).is_some(),
                };
                return if ok { Ok(SrcKind::Param(reg.into())) } else { Err(format!("bad parameter `{reg}`")) };
            }
        }
        Err(format!("bad source register `{reg}`"))
    }

    /// `DEFINE name = {…}` / `DECLARE name [= {…}]` (fragment programs).
    fn declaration(&mut self, kw: &str, rest: &str) -> Result<(), String> {
        let (name, value) = match rest.split_once('=') {
            Some((n, v)) => (n.trim(), Some(v.trim())),
            None => (rest.trim(), None),
        };
        let ident = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
            && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
        if !ident || self.temp(name).is_some() || self.names.contains(name) {
            return Err(format!("bad or repeated name `{name}` in {kw}"));
        }
        match value {
            Some(v) => Self::constant_list(v)?,
            None if kw == "DEFINE" => return Err(format!("DEFINE {name} needs a value")),
            None => {}
        }
        self.names.insert(name.to_string());
        Ok(())
    }

    /// Base opcode and its operand kinds, from an opcode with suffixes.
    fn opcode(&self, word: &str) -> Result<(&'static str, &'static [Arg]), String> {
        let unknown = || format!("unknown {} opcode `{word}`", if self.fp { "NV_fragment_program" } else { "VP2" });
        if !self.fp {
            let w = word.strip_suffix('C').filter(|w| VP2_OPS.iter().any(|o| o.0 == *w)).unwrap_or(word);
            return VP2_OPS.iter().find(|o| o.0 == w).copied().ok_or_else(unknown);
        }
        let (w, sat) = match word.strip_suffix("_SAT") {
            Some(w) => (w, true),
            None => (word, false),
        };
        for &(base, args) in FP1_OPS {
            let Some(rest) = w.strip_prefix(base) else { continue };
            let prec = rest.strip_suffix('C').unwrap_or(rest);
            let no_prec = is_tex_op(base) || base.starts_with("PK") || base.starts_with("UP");
            let prec_ok = prec.is_empty() || (!no_prec && matches!(prec, "R" | "H" | "X"));
            let sat_ok = !sat || !base.starts_with("PK");
            if prec_ok && sat_ok {
                return Ok((base, args));
            }
        }
        Err(unknown())
    }

    fn instruction(&mut self, word: &str, rest: &str) -> Result<bool, String> {
        if self.fp && word == "KIL" {
            condition(rest.trim())?;
            return Ok(false);
        }
        let (op, args) = self.opcode(word)?;
        let ops = operands(rest);
        let tex = is_tex_op(op);
        let want = 1 + args.len() + if tex { 2 } else { 0 };
        if ops.len() != want {
            return Err(format!("`{word}` takes {want} operands, not {}", ops.len()));
        }
        self.dst(ops[0], op)?;
        let mut kinds = Vec::new();
        for (s, &a) in ops[1..=args.len()].iter().zip(args) {
            kinds.push(self.src(s, a)?);
        }
        for (what, pick) in [("parameter/constant", 0), ("attribute", 1)] {
            let mut distinct: Vec<&String> = Vec::new();
            for k in &kinds {
                let n = match (k, pick) {
                    (SrcKind::Param(n), 0) | (SrcKind::Attrib(n), 1) => n,
                    _ => continue,
                };
                if !distinct.contains(&n) {
                    distinct.push(n);
                }
            }
            if distinct.len() > 1 {
                return Err(format!("`{word}` reads {} distinct {what} registers (at most one)", distinct.len()));
            }
        }
        if tex {
            if numbered(ops[want - 2], "TEX", lim().fp_tex_units).is_none() {
                return Err(format!("bad texture image unit `{}`", ops[want - 2]));
            }
            if !["1D", "2D", "3D", "CUBE", "RECT"].contains(&ops[want - 1]) {
                return Err(format!("bad texture target `{}`", ops[want - 1]));
            }
        }
        Ok(tex)
    }
}

/// Checks a `!!VP2.0` or `!!FP1.0` program text against the rules of
/// NV_vertex_program2 / NV_fragment_program (as listed in the module
/// documentation) and counts its instructions and temporaries.
pub fn check_nv(text: &str) -> Result<NvCheck, String> {
    let body: Vec<&str> = text.lines().map(|l| l.split('#').next().unwrap_or("")).collect();
    let body = body.join("\n");
    let body = body.trim_start();
    let (fp, rest) = if let Some(r) = body.strip_prefix("!!VP2.0") {
        (false, r)
    } else if let Some(r) = body.strip_prefix("!!FP1.0") {
        (true, r)
    } else {
        return Err("missing header `!!VP2.0` or `!!FP1.0`".into());
    };
    let mut c = Checker { fp, names: HashSet::new(), r: BTreeSet::new(), h: BTreeSet::new(), writes_out: false };
    let mut stmts: Vec<&str> = rest.split(';').map(str::trim).collect();
    let last = stmts.pop().unwrap_or("");
    if last != "END" {
        return Err(if last.is_empty() {
            "missing END".into()
        } else {
            format!("`{last}` after the last `;`: missing END")
        });
    }
    let (mut insts, mut tex) = (0u32, 0u32);
    for (n, st) in stmts.iter().enumerate() {
        let at = |e: String| format!("statement {}: `{st}`: {e}", n + 1);
        let (word, rest) = st.split_once(char::is_whitespace).unwrap_or((st, ""));
        match word {
            "" => return Err(at("empty statement".into())),
            "END" => return Err(at("END is not the last statement".into())),
            "DEFINE" | "DECLARE" if fp => c.declaration(word, rest).map_err(at)?,
            _ => {
                tex += c.instruction(word, rest).map_err(at)? as u32;
                insts += 1;
            }
        }
    }
    let max = if fp { lim().fp_instructions } else { lim().vp_instructions };
    if insts > max {
        return Err(format!("{insts} instructions, over the limit of {max}"));
    }
    let half_slots = 2 * c.r.len() as u32 + c.h.len() as u32;
    if fp && half_slots > lim().fp_half_slots {
        return Err(format!("{half_slots} fp16 temporary slots, over the limit of {}", lim().fp_half_slots));
    }
    if !c.writes_out {
        return Err(if fp { "no write to o[COLR] or o[COLH]" } else { "no write to o[HPOS]" }.into());
    }
    let temporaries = (c.r.len() + c.h.len()) as u32;
    Ok(NvCheck {
        fragment: fp,
        counts: NvCounts { instructions: insts, tex_instructions: tex, temporaries, half_slots },
    })
}

#[cfg(test)]
mod tests {
    /// Every limit the emitter and the checker enforce is written in
    /// `profiles/nv30.toml` (a missing one would silently be no limit).
    #[test]
    fn nv30_profile_has_every_limit_the_nv_back_end_enforces() {
        let p = crate::cost::profile("nv30").expect("nv30.toml parses");
        let (v, f) = (&p.vertex, &p.fragment);
        for (what, limit) in [
            ("vertex.instructions", v.instructions),
            ("vertex.temporaries", v.temporaries),
            ("vertex.parameters", v.parameters),
            ("vertex.attributes", v.attributes),
            ("fragment.instructions", f.instructions),
            ("fragment.temporaries", f.temporaries),
            ("fragment.textures", f.textures),
            ("fragment.interpolants", f.interpolants),
        ] {
            assert!(limit.is_some(), "nv30.toml has no {what}");
        }
        let l = super::lim();
        assert_eq!(
            (l.vp_instructions, l.fp_instructions, l.fp_half_slots),
            (256, 1024, 64),
            "the specifications' figures"
        );
    }
}
