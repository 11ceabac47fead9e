//! Per-stage costs against a hardware profile kept as data
//! (`profiles/*.toml`, with the specification each limit comes from).
//!
//! One truth: where a back end exists for the profile (`nv30`, `arb`) the
//! counts are those of the emitted programs, and so is the attribution of
//! instructions to source (each emitted instruction carries the span of the
//! IR node it computes), so the per-line and per-expression figures of a
//! stage sum to its instruction count. For `modern` (and when emission
//! fails) an estimate over the IR stands, attributed the same way: swizzles,
//! packing and source negation are free; texture lookups count as texture
//! instructions; on vec4 profiles a multiply feeding a single add fuses into
//! one MAD.

use std::collections::{BTreeMap, HashMap};

use rtsl_ir::builtin::CostClass;
use rtsl_ir::{BinaryOp, Builtin, FileId, Handle, Level, Op, Program, SourceLines, Span, Type, UnaryOp};
use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::plan::Plan;

#[derive(Clone, Debug, Deserialize, Serialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    pub instructions: Option<u32>,
    pub alu_instructions: Option<u32>,
    pub tex_instructions: Option<u32>,
    pub tex_indirections: Option<u32>,
    pub temporaries: Option<u32>,
    pub parameters: Option<u32>,
    /// Vertex attribute registers.
    pub attributes: Option<u32>,
    pub interpolants: Option<u32>,
    pub textures: Option<u32>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    pub name: String,
    pub description: String,
    /// `vec4` (one instruction per vector operation, registers of four
    /// components) or `scalar`.
    pub register: String,
    /// Whether a multiply feeding one add is one fused instruction (`MAD`
    /// on the vec4 profiles always; `fma` on a scalar machine, where the
    /// driver's compiler contracts them, as `spirv-opt` output shows).
    #[serde(default)]
    pub fused_multiply_add: bool,
    pub vertex: Limits,
    pub fragment: Limits,
    /// Instructions per operation: a built-in's name, an operator (`+`,
    /// `<`...; `mul` for `*`, `not` for `!`), `matrix_vector`, or `default`
    /// for the rest. Checked against the built-in table when loaded.
    pub cost: HashMap<String, u32>,
    /// Instructions per built-in, indexed by [`Builtin`]: `cost` resolved
    /// against the table once, when the profile is loaded.
    #[serde(skip)]
    builtin_costs: Vec<u32>,
}

const PROFILES: &[(&str, &str)] = &[
    ("nv30", include_str!("../profiles/nv30.toml")),
    ("arb", include_str!("../profiles/arb.toml")),
    ("modern", include_str!("../profiles/modern.toml")),
];

/// The profile names, default first.
pub fn profile_names() -> Vec<&'static str> {
    PROFILES.iter().map(|(n, _)| *n).collect()
}

pub fn profile(name: &str) -> Option<Profile> {
    let (_, text) = PROFILES.iter().find(|(n, _)| *n == name)?;
    let mut p: Profile = toml::from_str(text).ok()?;
    p.builtin_costs = Builtin::all().map(|b| p.op_cost(b.name())).collect();
    Some(p)
}

/// Keys a profile's `[cost]` table may have besides built-in names.
const OPERATION_KEYS: &[&str] =
    &["default", "matrix_vector", "mul", "not", "+", "-", "/", "<", "<=", ">", ">=", "==", "!=", "&&", "||"];

impl Profile {
    /// `[cost]` keys that name no built-in and no operation (a typo would
    /// otherwise silently fall back to the default).
    pub fn unknown_cost_keys(&self) -> Vec<&str> {
        let mut out: Vec<&str> = self
            .cost
            .keys()
            .map(String::as_str)
            .filter(|k| !OPERATION_KEYS.contains(k) && rtsl_ir::builtin::lookup(k).is_none())
            .collect();
        out.sort_unstable();
        out
    }
    fn op_cost(&self, name: &str) -> u32 {
        self.cost.get(name).or_else(|| self.cost.get("default")).copied().unwrap_or(1)
    }
    fn vec4(&self) -> bool {
        self.register == "vec4"
    }
    /// Whether the counts come from an emitted program rather than the
    /// estimate.
    pub fn has_back_end(&self) -> bool {
        matches!(self.name.as_str(), "nv30" | "arb")
    }
}

#[derive(Clone, Debug, Default, Serialize, PartialEq, Eq)]
pub struct StageCost {
    pub instructions: u32,
    pub alu: u32,
    pub tex: u32,
    /// Peak live registers (vec4 registers, or 32-bit scalars on `modern`).
    pub temporaries: u32,
    pub interpolants: u32,
    pub textures: u32,
    /// Uniform storage read (vec4 slots, or 32-bit scalars on `modern`).
    pub parameters: u32,
}

#[derive(Clone, Debug, Serialize)]
pub struct LineCost {
    pub file: String,
    pub line: usize,
    pub vertex: u32,
    pub fragment: u32,
}

/// Instructions attributed to the source of one IR node.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct SpanCost {
    pub span: Span,
    pub vertex: u32,
    pub fragment: u32,
}

#[derive(Clone, Debug, Serialize)]
pub struct Cost {
    pub profile: String,
    /// Operations the host program runs once per draw.
    pub host_operations: u32,
    pub vertex: StageCost,
    pub fragment: StageCost,
    /// Instructions by source line, largest first; per stage they sum to
    /// the stage's instruction count.
    pub lines: Vec<LineCost>,
    /// Instructions by source span, the figures `lines` and [`Cost::within`]
    /// are made of.
    #[serde(skip)]
    pub spans: Vec<SpanCost>,
}

impl Cost {
    /// The instructions (vertex, fragment) computed for source within
    /// `span`: an expression's share (a subexpression shared by several is
    /// counted where it is first written).
    pub fn within(&self, span: Span) -> (u32, u32) {
        self.spans.iter().filter(|s| span.contains(s.span)).fold((0, 0), |(v, f), s| (v + s.vertex, f + s.fragment))
    }
}

fn components(ty: Type) -> u32 {
    match ty {
        Type::Matrix3 => 9,
        Type::Matrix4 => 16,
        t => t.float_size().unwrap_or(1) as u32,
    }
}

/// ALU and texture instructions of one node (0, 0 when it is free).
fn node_cost(p: &Program, prof: &Profile, h: Handle, fused: &[bool]) -> (u32, u32) {
    let n = p.node(h);
    match &n.op {
        Op::Const(_) | Op::Bool(_) | Op::Input(_) | Op::Promote(_) | Op::Index(..) | Op::Construct(_) | Op::Rows(_) => {
            (0, 0)
        }
        Op::Unary(UnaryOp::Neg, _) => (0, 0),
        Op::Unary(UnaryOp::Not, _) => (prof.op_cost("not"), 0),
        Op::Binary(BinaryOp::Mul, a, b) => {
            let (ta, tb) = (p.node(*a).ty, p.node(*b).ty);
            if ta.matrix_size().is_some() && tb.float_size().is_some() {
                let per = prof.op_cost("matrix_vector");
                // On vec4 machines one DP per row.
                let rows = if prof.vec4() { ta.matrix_size().unwrap_or(4) as u32 * per / 4 } else { per };
                return (rows.max(1), 0);
            }
            if fused[h.0 as usize] {
                return (0, 0);
            }
            (prof.op_cost("mul"), 0)
        }
        Op::Binary(op, ..) => (prof.op_cost(op.as_str()), 0),
        Op::Call(b, args) => match b.cost() {
            CostClass::Free | CostClass::Expanded => (0, 0),
            // A projective (float4) coordinate is divided by q: free in the
            // vec4 profiles' TXP, one division on a scalar machine.
            CostClass::Texture => {
                let projective =
                    *b != Builtin::TextureCube && args.get(1).map(|c| p.node(*c).ty) == Some(Type::Float(4));
                (u32::from(projective && !prof.vec4()), 1)
            }
            CostClass::Alu => (prof.builtin_costs.get(*b as usize).copied().unwrap_or(1), 0),
        },
    }
}

/// Which multiplies fuse into the add they feed (one MAD on vec4 profiles,
/// one FMA where the profile says the machine contracts them).
fn fusion(p: &Program, prof: &Profile) -> Vec<bool> {
    let live = p.live();
    // Uses per node within its own stage, for MAD fusion.
    let mut uses = vec![0u32; p.nodes.len()];
    for (i, &is_live) in live.iter().enumerate() {
        if is_live {
            for o in p.operands(Handle(i as u32)) {
                uses[o.0 as usize] += 1;
            }
        }
    }
    let mut fused = vec![false; p.nodes.len()];
    if prof.vec4() || prof.fused_multiply_add {
        for (i, n) in p.nodes.iter().enumerate() {
            if let (true, Op::Binary(BinaryOp::Add | BinaryOp::Sub, a, b)) = (live[i], &n.op) {
                for m in [a, b] {
                    let mn = p.node(*m);
                    let plain_mul =
                        matches!(mn.op, Op::Binary(BinaryOp::Mul, x, _) if p.node(x).ty.matrix_size().is_none());
                    if plain_mul && uses[m.0 as usize] == 1 && mn.stage == n.stage {
                        fused[m.0 as usize] = true;
                        break;
                    }
                }
            }
        }
    }
    fused
}

/// Adds `count` instructions of `stage` at `span`.
fn attribute(spans: &mut Vec<SpanCost>, span: Span, stage: Level, count: u32) {
    if count == 0 {
        return;
    }
    let (vertex, fragment) = if stage == Level::Vertex { (count, 0) } else { (0, count) };
    match spans.last_mut() {
        Some(s) if s.span == span => {
            s.vertex += vertex;
            s.fragment += fragment;
        }
        _ => spans.push(SpanCost { span, vertex, fragment }),
    }
}

/// The per-line view of the span attribution, largest first.
fn lines_of(spans: &[SpanCost], sources: &dyn SourceLines) -> Vec<LineCost> {
    let mut lines: BTreeMap<(FileId, usize), (u32, u32)> = BTreeMap::new();
    for s in spans {
        let e = lines.entry((s.span.file, sources.line(s.span))).or_default();
        e.0 += s.vertex;
        e.1 += s.fragment;
    }
    let mut lines: Vec<LineCost> = lines
        .into_iter()
        .map(|((file, line), (v, f))| LineCost { file: sources.path(file), line, vertex: v, fragment: f })
        .collect();
    lines.sort_by_key(|l| std::cmp::Reverse(l.vertex + l.fragment));
    lines
}

/// The estimate over the IR (what `modern` reports, and the fallback when a
/// back end cannot emit the program).
pub fn estimate(p: &Program, plan: &Plan, prof: &Profile, sources: &dyn SourceLines) -> Cost {
    let fused = fusion(p, prof);
    let mut spans = Vec::new();
    let mut stage = |nodes: &[Handle], level: Level| -> StageCost {
        let mut c = StageCost::default();
        for &h in nodes {
            let (alu, tex) = node_cost(p, prof, h, &fused);
            c.alu += alu;
            c.tex += tex;
            attribute(&mut spans, p.node(h).span, level, alu + tex);
        }
        c.instructions = c.alu + c.tex;
        c.temporaries = peak_live(p, nodes, prof);
        c
    };
    let mut vertex = stage(&plan.vertex, Level::Vertex);
    let mut fragment = stage(&plan.fragment, Level::Fragment);
    let width = |ty: &str| if prof.vec4() { 1 } else { Type::from_keyword(ty).map_or(4, components) };
    let slots: u32 = plan.interpolants.iter().map(|i| width(i.ty)).sum();
    vertex.interpolants = slots;
    fragment.interpolants = slots;
    fragment.textures = plan.textures.len() as u32;
    let params: u32 = if prof.vec4() { plan.uniform_size / 16 } else { plan.uniform_size / 4 };
    vertex.parameters = params;
    fragment.parameters = params;
    let host_operations = plan.host.iter().map(|&h| node_cost(p, prof, h, &fused).0).sum();
    let lines = lines_of(&spans, sources);
    Cost { profile: prof.name.clone(), host_operations, vertex, fragment, lines, spans }
}

/// The attribution of emitted programs: one instruction per line that has
/// a source span (`lines` as the back ends return them).
fn emitted_spans(vertex: &[Option<Span>], fragment: &[Option<Span>]) -> Vec<SpanCost> {
    let mut spans = Vec::new();
    for (lines, stage) in [(vertex, Level::Vertex), (fragment, Level::Fragment)] {
        for span in lines.iter().flatten() {
            attribute(&mut spans, *span, stage, 1);
        }
    }
    spans
}

/// For the `arb` profile, the counts of the programs the ARB back end
/// actually emits replace the estimate (instructions without `END`, ALU,
/// texture, temporaries, parameters), and so does the attribution.
fn use_emitted_arb(cost: &mut Cost, p: &Program, plan: &Plan, sources: &dyn SourceLines) -> Result<(), Error> {
    let arb = crate::arb::emit_arb(p, plan)?;
    for (stage, c, vertex) in
        [(&mut cost.vertex, &arb.vertex_counts, true), (&mut cost.fragment, &arb.fragment_counts, false)]
    {
        let body = c.instructions.saturating_sub(1);
        stage.instructions = body;
        stage.tex = c.tex_instructions;
        stage.alu = if vertex { body } else { c.alu_instructions };
        stage.temporaries = c.temporaries;
        stage.parameters = c.parameters;
    }
    cost.spans = emitted_spans(&arb.vertex_lines, &arb.fragment_lines);
    cost.lines = lines_of(&cost.spans, sources);
    Ok(())
}

/// For the `nv30` profile, the counts of the `!!VP2.0` / `!!FP1.0`
/// programs the NV back end emits replace the estimate, and so does the
/// attribution.
fn use_emitted_nv(cost: &mut Cost, p: &Program, plan: &Plan, sources: &dyn SourceLines) -> Result<(), Error> {
    let nv = crate::nv::emit_nv(p, plan)?;
    for (stage, c) in [(&mut cost.vertex, &nv.vertex_counts), (&mut cost.fragment, &nv.fragment_counts)] {
        stage.instructions = c.instructions;
        stage.tex = c.tex_instructions;
        stage.alu = c.instructions - c.tex_instructions.min(c.instructions);
        stage.temporaries = c.temporaries;
    }
    cost.spans = emitted_spans(&nv.vertex_lines, &nv.fragment_lines);
    cost.lines = lines_of(&cost.spans, sources);
    Ok(())
}

/// The cost of a lowered program on `prof`: the emitted programs' counts
/// where the profile has a back end, else the estimate. The error says why
/// a back end could not emit the program (the estimate then stands).
pub fn measure(p: &Program, prof: &Profile, sources: &dyn SourceLines) -> (Cost, Option<Error>) {
    let plan = crate::plan::plan(p);
    let mut cost = estimate(p, &plan, prof, sources);
    let emitted = match prof.name.as_str() {
        "arb" => use_emitted_arb(&mut cost, p, &plan, sources),
        "nv30" => use_emitted_nv(&mut cost, p, &plan, sources),
        _ => Ok(()),
    };
    (cost, emitted.err())
}

/// Peak number of values live at once in a stage's straight-line code.
/// Inputs, constants and promoted values live in attribute, parameter and
/// interpolant registers, not temporaries.
fn peak_live(p: &Program, nodes: &[Handle], prof: &Profile) -> u32 {
    let pos: HashMap<Handle, usize> = nodes.iter().enumerate().map(|(i, &h)| (h, i)).collect();
    let mut last_use: Vec<usize> = (0..nodes.len()).collect();
    for (i, &h) in nodes.iter().enumerate() {
        for o in p.operands(h) {
            if let Some(&j) = pos.get(&o) {
                last_use[j] = last_use[j].max(i);
            }
        }
    }
    let mut ends: Vec<Vec<usize>> = vec![Vec::new(); nodes.len()];
    for (j, &e) in last_use.iter().enumerate() {
        ends[e].push(j);
    }
    let size = |h: Handle| match p.node(h).op {
        Op::Const(_) | Op::Bool(_) | Op::Input(_) | Op::Promote(_) => 0,
        _ if prof.vec4() => 1,
        _ => components(p.node(h).ty),
    };
    let (mut live, mut peak) = (0u32, 0u32);
    for (i, &h) in nodes.iter().enumerate() {
        live += size(h);
        peak = peak.max(live);
        for &j in &ends[i] {
            live -= size(nodes[j]);
        }
    }
    peak
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_profile_parses_and_has_limits() {
        for name in profile_names() {
            let p = profile(name).unwrap_or_else(|| panic!("{name}.toml does not parse"));
            assert_eq!(p.name, name);
            assert!(p.fragment.instructions.is_some() && p.vertex.instructions.is_some(), "{name}");
        }
        assert_eq!(profile_names()[0], "nv30", "the default profile comes first");
    }

    #[test]
    fn cost_tables_name_only_built_ins_and_operations() {
        for name in profile_names() {
            let p = profile(name).unwrap_or_else(|| panic!("{name}.toml does not parse"));
            assert_eq!(p.unknown_cost_keys(), Vec::<&str>::new(), "{name}.toml");
        }
    }
}
