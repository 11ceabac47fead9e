//! Hover: type, frequency and why (the provenance chain), the stage the
//! value is computed in, the line's cost on the configured profile, and
//! documentation for names and calls.

use lsp_types::{Hover, HoverContents, MarkupContent, MarkupKind};
use rtsl_compiler::check::sema::{signature_text, Callee, Res};
use rtsl_compiler::predefined::PREDEFINED;
use rtsl_compiler::syntax::ast::{ExprKind, Level};
use rtsl_compiler::{Freq, Span};

use super::{freq_text, Ctx};

fn stage(f: Freq) -> String {
    let s = match f.level {
        Level::Constant => "a constant: folded, or computed once on the host",
        Level::PrimitiveGroup => "the host program, once per draw",
        Level::Vertex => "the vertex program",
        Level::Fragment => "the fragment program",
    };
    if f.perlight {
        format!("{s}, once for each bound light")
    } else {
        s.to_string()
    }
}

fn place(cx: &Ctx, span: Span) -> String {
    let (line, _) = cx.a.sources.line_col(span);
    if span.file == cx.a.root {
        format!("line {line}")
    } else {
        let p = &cx.a.sources.get(span.file).path;
        format!("{}:{line}", p.file_name().map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into()))
    }
}

/// The instructions the line at `offset` contributes to each shader's
/// programs on the configured profile.
fn line_cost(cx: &Ctx, offset: usize) -> Option<String> {
    let file = cx.a.sources.get(cx.a.root);
    let line = file.line_index(offset as u32) + 1;
    let path = file.path.display().to_string();
    let prof = cx.s.profile.as_ref()?;
    // Only the shaders whose programs can hold this line are lowered.
    let f = cx.function_at(offset)?;
    let shaders = cx.s.surfaces().into_iter().filter(|&s| cx.a.sema.reaches(s, f));
    let mut parts = Vec::new();
    for c in shaders.filter_map(|s| cx.s.cost(s)) {
        let Some(l) = c.cost.lines.iter().find(|l| l.line == line && l.file == path) else { continue };
        parts.push(format!(
            "`{}`: vertex {} of {}, fragment {} of {} instructions",
            c.program.shader, l.vertex, c.cost.vertex.instructions, l.fragment, c.cost.fragment.instructions
        ));
    }
    (!parts.is_empty()).then(|| format!("**Cost of this line** ({}): {}", prof.name, parts.join("; ")))
}

pub fn hover(cx: &Ctx, offset: usize) -> Option<Hover> {
    let a = cx.a;
    let e = cx.expr_at(offset)?;
    let node = a.ast.expr(e);
    let ty = a.sema.ty(e);
    let freq = cx.expr_freq(e);
    let mut lines = vec![match freq {
        Some(f) => format!("`{}` · computed per **{}**, in {}", ty.name(), freq_text(f), stage(f)),
        None => format!("`{}` · not computed by any shader", ty.name()),
    }];
    if freq.is_some_and(|f| f.level > Level::Constant || f.perlight) {
        let chain = rtsl_compiler::check::freq::provenance(&a.ast, &a.sema, e);
        if !chain.is_empty() {
            let why: Vec<String> =
                chain.iter().take(6).map(|(span, text)| format!("- {}: {text}", place(cx, *span))).collect();
            lines.push(format!("**Why:**\n{}", why.join("\n")));
        }
    }
    match &node.kind {
        ExprKind::Name(id) => match a.sema.res(e) {
            Some(Res::Predefined(p)) => lines.push(format!("predefined `{}`: {}", id.name, PREDEFINED[p as usize].doc)),
            Some(Res::Param(_)) => lines.push(format!("parameter `{}`", id.name)),
            Some(Res::Local(_)) => lines.push(format!("variable `{}`", id.name)),
            Some(Res::Constant(_)) => lines.push(format!("file-scope constant `{}`", id.name)),
            _ => {}
        },
        ExprKind::Call { .. } => match a.sema.callee(e) {
            Some(Callee::Builtin(b)) => {
                lines.push(format!("built-in `{}`: {}", b.name, b.doc));
                lines.push(format!(
                    "signatures: {}",
                    b.sigs.iter().map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", ")
                ));
            }
            Some(Callee::User(f)) => lines.push(format!("function `{}`", signature_text(a.ast.function(f)))),
            None => {}
        },
        _ => {}
    }
    lines.extend(line_cost(cx, offset));
    Some(Hover {
        contents: HoverContents::Markup(MarkupContent { kind: MarkupKind::Markdown, value: lines.join("\n\n") }),
        range: Some(cx.conv().range(node.span)),
    })
}
