//! Limit and budget diagnostics: a shader's cost (from
//! [`rtsl_backend::cost::measure`], the one source of counts) against the
//! profile's limits and the project's budgets, reported on the shader's name.

use rtsl_backend::cost::{measure, Cost, LineCost, Profile, StageCost};
use rtsl_backend::ErrorKind;

use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::syntax::ast::FnKind;

/// What `rtsl check` finds by compiling each surface shader of the root
/// file under these lights and deformation (nothing while the file has
/// errors): the errors only lowering sees (frequencies under the bound
/// lights, component indices once calls are inlined), the numerical
/// hazards, then, with a profile, the limit and budget diagnostics.
pub fn review(
    a: &crate::Analysis,
    prof: Option<&Profile>,
    budgets: &[Budget],
    lights: &[crate::lower::LightBinding],
    deformation: Option<crate::syntax::ast::FnId>,
) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    if a.errors() > 0 {
        return out;
    }
    for s in a.root_surfaces() {
        let f = a.ast.function(s);
        let p = match a.lower_with(s, lights, deformation) {
            Ok(p) => p,
            Err(errors) => {
                out.extend(errors);
                continue;
            }
        };
        out.extend(crate::hazards::diagnostics(a, &p, &rtsl_ir::range::language_input));
        if let Some(prof) = prof {
            let (cost, _) = measure(&p, prof, &a.sources);
            out.extend(problems(&cost, prof, budgets, f));
        }
    }
    crate::diagnostic::sort_and_dedup(&mut out);
    out
}

/// `target-unsupported`: why the back end for `target` (an assembly profile)
/// could not emit `program`, at the expression it was compiling.
pub fn target_unsupported(
    a: &crate::Analysis,
    program: &rtsl_ir::Program,
    target: &str,
    e: &rtsl_backend::Error,
) -> Diagnostic {
    let shader = a.shaders(FnKind::SurfaceShader).into_iter().find(|&f| a.ast.function(f).name.name == program.shader);
    let at = e.span.or(shader.map(|f| a.ast.function(f).name.span)).unwrap_or_default();
    let context = e.context.as_deref().unwrap_or(&program.shader);
    let d = Diagnostic::new(Code::TargetUnsupported, at, format!("the `{target}` target cannot express {context}"))
        .label(e.message.clone());
    match e.kind {
        ErrorKind::Internal => d.note("this is a compiler bug: please report it with the shader"),
        ErrorKind::Unsupported | ErrorKind::OverLimit => {
            d.note("build for `wgsl` or `glsl`, or compute this value at another frequency")
        }
    }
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
