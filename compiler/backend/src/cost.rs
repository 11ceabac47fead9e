//! Per-stage cost estimates over the stage IR, against a hardware profile
//! kept as data (`compiler/profiles/*.toml`, with the specification each
//! limit comes from). Counts are of the IR as the back ends emit it:
//! swizzles, packing and source negation are free; `texture` lookups count
//! as texture instructions; on vec4 profiles a multiply feeding a single add
//! fuses into one MAD.

use std::collections::{BTreeMap, HashMap};

use serde::{Deserialize, Serialize};

use crate::backend::plan::Plan;
use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::ir::{Handle, Op, Program};
use crate::source::{FileId, SourceMap};
use crate::syntax::ast::{BinaryOp, Level, UnaryOp};
use crate::types::Type;

#[derive(Clone, Debug, Deserialize, Serialize, Default)]
pub struct Limits {
    pub instructions: Option<u32>,
    pub alu_instructions: Option<u32>,
    pub tex_instructions: Option<u32>,
    pub tex_indirections: Option<u32>,
    pub temporaries: Option<u32>,
    pub parameters: Option<u32>,
    pub interpolants: Option<u32>,
    pub textures: Option<u32>,
}

#[derive(Clone, Debug, Deserialize)]
pub struct Profile {
    pub name: String,
    pub description: String,
    /// `vec4` (one instruction per vector operation, registers of four
    /// components) or `scalar`.
    pub register: String,
    pub vertex: Limits,
    pub fragment: Limits,
    pub cost: HashMap<String, u32>,
}

const PROFILES: &[(&str, &str)] = &[
    ("nv30", include_str!("../../profiles/nv30.toml")),
    ("arb", include_str!("../../profiles/arb.toml")),
    ("modern", include_str!("../../profiles/modern.toml")),
];

/// The profile names, default first.
pub fn profile_names() -> Vec<&'static str> {
    PROFILES.iter().map(|(n, _)| *n).collect()
}

pub fn profile(name: &str) -> Option<Profile> {
    let (_, text) = PROFILES.iter().find(|(n, _)| *n == name)?;
    toml::from_str(text).ok()
}

impl Profile {
    fn op_cost(&self, name: &str) -> u32 {
        self.cost.get(name).or_else(|| self.cost.get("default")).copied().unwrap_or(1)
    }
    fn vec4(&self) -> bool {
        self.register == "vec4"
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

#[derive(Clone, Debug, Serialize)]
pub struct Cost {
    pub profile: String,
    /// Operations the host program runs once per draw.
    pub host_operations: u32,
    pub vertex: StageCost,
    pub fragment: StageCost,
    /// Instructions by source line, largest first.
    pub lines: Vec<LineCost>,
}

fn components(ty: Type) -> u32 {
    match ty {
        Type::Matrix3 => 9,
        Type::Matrix4 => 16,
        t => t.float_size().unwrap_or(1) as u32,
    }
}

/// Instructions for one node, or None when it is free.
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
        Op::Call(f, args) => match *f {
            // A projective (float4) coordinate is divided by q: free in the
            // vec4 profiles' TXP, one division on a scalar machine.
            "texture" | "texture3d" if !prof.vec4() && args.get(1).map(|c| p.node(*c).ty) == Some(Type::Float(4)) => {
                (1, 1)
            }
            "texture" | "texture3d" | "texturecube" => (0, 1),
            "rgb" | "alpha" | "xyz_screen" => (0, 0),
            name => (prof.op_cost(name), 0),
        },
    }
}

/// Which multiplies fuse into the add they feed (one MAD on vec4 profiles).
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
    if prof.vec4() {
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

/// The instructions (vertex, fragment) of the nodes computed for source
/// within `span`: an expression's share of the estimate (a subexpression
/// shared by several is counted where it is first written).
pub fn within(p: &Program, plan: &Plan, prof: &Profile, span: crate::Span) -> (u32, u32) {
    let fused = fusion(p, prof);
    let inside = |h: &&Handle| {
        let s = p.node(**h).span;
        s.file == span.file && span.start <= s.start && s.end <= span.end
    };
    let sum = |nodes: &[Handle]| -> u32 {
        nodes
            .iter()
            .filter(inside)
            .map(|&h| {
                let (alu, tex) = node_cost(p, prof, h, &fused);
                alu + tex
            })
            .sum()
    };
    (sum(&plan.vertex), sum(&plan.fragment))
}

pub fn estimate(p: &Program, plan: &Plan, prof: &Profile, sources: &SourceMap) -> Cost {
    let fused = fusion(p, prof);
    let mut lines: BTreeMap<(FileId, usize), (u32, u32)> = BTreeMap::new();
    let mut stage = |nodes: &[Handle], level: Level| -> StageCost {
        let mut c = StageCost::default();
        for &h in nodes {
            let (alu, tex) = node_cost(p, prof, h, &fused);
            c.alu += alu;
            c.tex += tex;
            if alu + tex > 0 {
                let span = p.node(h).span;
                let (line, _) = sources.line_col(span);
                let e = lines.entry((span.file, line)).or_default();
                if level == Level::Vertex {
                    e.0 += alu + tex;
                } else {
                    e.1 += alu + tex;
                }
            }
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
    let mut lines: Vec<LineCost> = lines
        .into_iter()
        .map(|((file, line), (v, f))| LineCost {
            file: sources.get(file).path.display().to_string(),
            line,
            vertex: v,
            fragment: f,
        })
        .collect();
    lines.sort_by_key(|l| std::cmp::Reverse(l.vertex + l.fragment));
    Cost { profile: prof.name.clone(), host_operations, vertex, fragment, lines }
}

/// For the `arb` profile, the counts of the programs the ARB back end
/// actually emits replace the estimate (instructions without `END`, ALU,
/// texture, temporaries, parameters). Returns why not when the program
/// cannot be emitted (the estimate then stands).
pub fn use_emitted_arb(cost: &mut Cost, p: &Program, plan: &Plan) -> Result<(), String> {
    let arb = crate::backend::arb::emit_arb(p, plan)?;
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
    Ok(())
}

/// For the `nv30` profile, the counts of the `!!VP2.0` / `!!FP1.0`
/// programs the NV back end emits replace the estimate.
pub fn use_emitted_nv(cost: &mut Cost, p: &Program, plan: &Plan) -> Result<(), String> {
    let nv = crate::backend::nv::emit_nv(p, plan)?;
    for (stage, c) in [(&mut cost.vertex, &nv.vertex_counts), (&mut cost.fragment, &nv.fragment_counts)] {
        stage.instructions = c.instructions;
        stage.tex = c.tex_instructions;
        stage.alu = c.instructions - c.tex_instructions.min(c.instructions);
        stage.temporaries = c.temporaries;
    }
    Ok(())
}

/// The emitted programs' counts where the profile has a back end (`nv30`,
/// `arb`); the estimate stands for `modern` or when emission fails (the
/// reason is returned).
pub fn use_emitted(cost: &mut Cost, p: &Program, plan: &Plan) -> Result<(), String> {
    match cost.profile.as_str() {
        "arb" => use_emitted_arb(cost, p, plan),
        "nv30" => use_emitted_nv(cost, p, plan),
        _ => Ok(()),
    }
}

/// The cost of a lowered program on `prof`: the emitted programs' counts
/// where the profile has a back end, else the estimate (with the reason).
pub fn measure(p: &Program, prof: &Profile, sources: &SourceMap) -> (Cost, Option<String>) {
    let plan = crate::backend::plan::plan(p);
    let mut cost = estimate(p, &plan, prof, sources);
    let note = use_emitted(&mut cost, p, &plan).err();
    (cost, note)
}

/// Limit and budget diagnostics for every surface shader of the root file
/// (none while the file has errors), under these lights and deformation.
pub fn review(
    a: &crate::Analysis,
    prof: &Profile,
    budgets: &[Budget],
    lights: &[crate::ir::build::LightBinding],
    deformation: Option<crate::syntax::ast::FnId>,
) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    if a.errors() > 0 {
        return out;
    }
    for s in a.root_surfaces() {
        let f = a.ast.function(s);
        let Ok(p) = a.lower_with(s, lights, deformation) else { continue };
        let (cost, _) = measure(&p, prof, &a.sources);
        out.extend(problems(&cost, prof, budgets, f));
    }
    out
}

/// The limit and budget diagnostics of one shader's cost.
pub fn problems(
    cost: &Cost,
    prof: &Profile,
    budgets: &[Budget],
    shader: &crate::syntax::ast::Function,
) -> Vec<Diagnostic> {
    let mut out = limits(cost, prof, shader.name.span);
    out.extend(check_budgets(cost, budgets, &shader.name.name, shader.name.span));
    out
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

/// Diagnostics for counts over the profile's limits, naming the stage, the
/// count, the limit and the largest contributors by line.
pub fn limits(cost: &Cost, prof: &Profile, shader_span: crate::Span) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    let top = |vertex: bool| -> String {
        let mut ls: Vec<&LineCost> =
            cost.lines.iter().filter(|l| if vertex { l.vertex > 0 } else { l.fragment > 0 }).collect();
        ls.sort_by_key(|l| std::cmp::Reverse(if vertex { l.vertex } else { l.fragment }));
        ls.iter()
            .take(3)
            .map(|l| format!("line {} ({})", l.line, if vertex { l.vertex } else { l.fragment }))
            .collect::<Vec<_>>()
            .join(", ")
    };
    for (name, c, l, vertex) in
        [("vertex", &cost.vertex, &prof.vertex, true), ("fragment", &cost.fragment, &prof.fragment, false)]
    {
        let checks = [
            ("instructions", c.instructions, l.instructions),
            ("ALU instructions", c.alu, l.alu_instructions),
            ("texture instructions", c.tex, l.tex_instructions),
            ("temporaries", c.temporaries, l.temporaries),
            ("interpolants", c.interpolants, l.interpolants),
            ("parameters", c.parameters, l.parameters),
            ("textures", c.textures, l.textures),
        ];
        for (what, count, limit) in checks {
            if let Some(limit) = limit.filter(|&m| count > m) {
                out.push(
                    Diagnostic::new(
                        Code::LimitProfile,
                        shader_span,
                        format!("the {name} program needs {count} {what}; `{}` allows {limit}", prof.name),
                    )
                    .label(format!("{name} program over the {} limit", prof.name))
                    .note(format!("largest contributors: {}", top(vertex))),
                );
            }
        }
    }
    out
}

/// One budget: a stage, a counter and its maximum, e.g.
/// `fragment.instructions=120`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Budget {
    pub stage: String,
    pub field: String,
    pub max: u32,
}

const FIELDS: &[&str] = &["instructions", "alu", "tex", "temporaries", "interpolants", "textures", "parameters"];

fn field(c: &StageCost, name: &str) -> Option<u32> {
    Some(match name {
        "instructions" => c.instructions,
        "alu" => c.alu,
        "tex" => c.tex,
        "temporaries" => c.temporaries,
        "interpolants" => c.interpolants,
        "textures" => c.textures,
        "parameters" => c.parameters,
        _ => return None,
    })
}

/// Parses `stage.field=max`.
pub fn parse_budget(s: &str) -> Result<Budget, String> {
    let (key, max) = s.split_once('=').ok_or_else(|| format!("expected `stage.field=max`, found `{s}`"))?;
    let (stage, f) = key.trim().split_once('.').ok_or_else(|| format!("expected `stage.field`, found `{key}`"))?;
    if !matches!(stage, "vertex" | "fragment") {
        return Err(format!("unknown stage `{stage}`: vertex or fragment"));
    }
    if !FIELDS.contains(&f) {
        return Err(format!("unknown counter `{f}`: {}", FIELDS.join(", ")));
    }
    let max = max.trim().parse::<u32>().map_err(|_| format!("`{}` is not a count", max.trim()))?;
    Ok(Budget { stage: stage.to_string(), field: f.to_string(), max })
}

/// `budget-exceeded` errors for every budget the cost is over.
pub fn check_budgets(cost: &Cost, budgets: &[Budget], shader: &str, span: crate::Span) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for b in budgets {
        let stage = if b.stage == "vertex" { &cost.vertex } else { &cost.fragment };
        let Some(count) = field(stage, &b.field) else { continue };
        if count > b.max {
            let vertex = b.stage == "vertex";
            let mut top: Vec<&LineCost> =
                cost.lines.iter().filter(|l| if vertex { l.vertex > 0 } else { l.fragment > 0 }).collect();
            top.sort_by_key(|l| std::cmp::Reverse(if vertex { l.vertex } else { l.fragment }));
            let list: Vec<String> = top
                .iter()
                .take(3)
                .map(|l| format!("line {} ({})", l.line, if vertex { l.vertex } else { l.fragment }))
                .collect();
            out.push(
                Diagnostic::new(
                    Code::BudgetExceeded,
                    span,
                    format!(
                        "`{shader}`: {} {} is {count}, over the budget of {} ({})",
                        b.stage, b.field, b.max, cost.profile
                    ),
                )
                .label("over budget")
                .note(format!("largest contributors: {}", list.join(", "))),
            );
        }
    }
    out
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
    fn budgets_parse() {
        assert_eq!(
            parse_budget("fragment.instructions=120"),
            Ok(Budget { stage: "fragment".into(), field: "instructions".into(), max: 120 })
        );
        assert!(parse_budget("pixel.instructions=1").is_err());
        assert!(parse_budget("fragment.cycles=1").is_err());
        assert!(parse_budget("fragment.instructions=-1").is_err());
        assert!(parse_budget("fragment.instructions").is_err());
    }
}
