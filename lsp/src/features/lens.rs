//! A code lens on each surface shader: per-stage instructions and
//! registers of its programs on the configured profile, with the
//! configured lights bound.

use lsp_types::{CodeLens, Command};

use super::Ctx;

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
                command: Some(Command { title, command: String::new(), arguments: None }),
                data: None,
            }
        })
        .collect()
}
