//! A code lens on each surface shader: per-stage instructions and
//! registers of its programs on the configured profile, with the
//! configured lights bound.

use lsp_types::{CodeLens, Command};

use super::Ctx;

/// The lens's command: `workspace/executeCommand` with the document's URI
/// and the shader's name shows where that shader's instructions go
/// (`window/showMessage`) and returns its cost report (as `rtsl/cost`).
pub const SHOW_COST: &str = "rtsl.showCost";

/// "`flame` (nv30): vertex 6 instructions · fragment 104 (11 tex); the
/// costliest lines: 98 (fragment 28), …" for the shader named `shader`.
pub fn cost_summary(cx: &Ctx, shader: &str) -> Option<String> {
    let prof = cx.s.profile.as_ref()?;
    let c = cx.s.costs().into_iter().find(|c| c.program.shader == shader)?;
    let path = cx.a.sources.get(cx.a.root).path.display().to_string();
    let mut lines: Vec<_> = c.cost.lines.iter().filter(|l| l.file == path && l.vertex + l.fragment > 0).collect();
    lines.sort_by_key(|l| (std::cmp::Reverse(l.vertex + l.fragment), l.line));
    let top: Vec<String> = lines
        .iter()
        .take(5)
        .map(|l| match (l.vertex, l.fragment) {
            (0, f) => format!("{} (fragment {f})", l.line),
            (v, 0) => format!("{} (vertex {v})", l.line),
            (v, f) => format!("{} (vertex {v}, fragment {f})", l.line),
        })
        .collect();
    let (v, f) = (&c.cost.vertex, &c.cost.fragment);
    Some(format!(
        "`{shader}` ({}): vertex {} instructions · fragment {} ({} tex) · {} interpolants; the costliest lines: {}",
        prof.name,
        v.instructions,
        f.instructions,
        f.tex,
        f.interpolants,
        if top.is_empty() { "none".to_string() } else { top.join(", ") }
    ))
}

fn lights_text(cx: &Ctx) -> String {
    let names: Vec<String> =
        cx.s.lights
            .iter()
            .map(|l| l.shader.map_or("default_light".to_string(), |f| cx.a.ast.function(f).name.name.clone()))
            .collect();
    match names.as_slice() {
        [one] => one.clone(),
        many => format!("{} lights ({})", many.len(), many.join(", ")),
    }
}

pub fn code_lenses(cx: &Ctx) -> Vec<CodeLens> {
    let Some(prof) = &cx.s.profile else { return Vec::new() };
    let conv = cx.conv();
    cx.s.costs()
        .iter()
        .map(|c| {
            let (v, f) = (&c.cost.vertex, &c.cost.fragment);
            let title = format!(
                "{} · {}: vertex {} instr, {} temps · fragment {} instr ({} tex), {} temps · {} interpolants",
                prof.name,
                lights_text(cx),
                v.instructions,
                v.temporaries,
                f.instructions,
                f.tex,
                f.temporaries,
                f.interpolants
            );
            CodeLens {
                range: conv.range(cx.a.ast.function(c.shader).name.span),
                command: Some(Command {
                    title,
                    command: SHOW_COST.to_string(),
                    arguments: Some(vec![serde_json::json!(cx.uri), serde_json::json!(c.program.shader)]),
                }),
                data: None,
            }
        })
        .collect()
}
