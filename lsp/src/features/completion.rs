//! Completion: `#include` paths inside the quotes; elsewhere the locals
//! declared before the cursor, parameters, the predefined variables the
//! context sees, user functions, built-ins (with signatures and docs),
//! file constants and keywords.

use lsp_types::{CompletionItem, CompletionItemKind, Documentation};
use rtsl_compiler::ir::predefined::PREDEFINED;

use super::Ctx;

fn item(label: &str, kind: CompletionItemKind, detail: Option<String>, doc: Option<&str>) -> CompletionItem {
    CompletionItem {
        label: label.to_string(),
        kind: Some(kind),
        detail,
        documentation: doc.map(|d| Documentation::String(d.to_string())),
        ..CompletionItem::default()
    }
}

/// Files a partial `#include "…` path can complete to: beside the document
/// and in the include directories; directories end in `/`.
fn include_paths(cx: &Ctx, partial: &str) -> Vec<CompletionItem> {
    let (dir_part, _) = partial.rsplit_once('/').unwrap_or(("", partial));
    let root = &cx.a.sources.get(cx.a.root).path;
    let mut bases: Vec<std::path::PathBuf> = root.parent().map(|p| p.to_path_buf()).into_iter().collect();
    bases.extend(cx.s.config.options.include_dirs.iter().cloned());
    let mut out: Vec<CompletionItem> = Vec::new();
    for base in bases {
        // Only directories the server may read (no `../..` or `/etc` walks).
        let dir = rtsl_compiler::include::normalize(&base.join(dir_part));
        if !(cx.readable)(&dir) {
            continue;
        }
        let Ok(entries) = std::fs::read_dir(dir) else { continue };
        for e in entries.flatten().take(500) {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with('.') {
                continue;
            }
            let is_dir = e.file_type().is_ok_and(|t| t.is_dir());
            let path = e.path();
            if !is_dir && (path.extension().is_none_or(|x| x != "rtsl" && x != "h") || path == *root) {
                continue;
            }
            let label = if is_dir { format!("{name}/") } else { name };
            if out.iter().all(|i| i.label != label) {
                let kind = if is_dir { CompletionItemKind::FOLDER } else { CompletionItemKind::FILE };
                out.push(item(&label, kind, Some(base.display().to_string()), None));
            }
        }
    }
    out.sort_by(|a, b| a.label.cmp(&b.label));
    out
}

pub fn completion(cx: &Ctx, offset: usize) -> Vec<CompletionItem> {
    let a = cx.a;
    let file = a.sources.get(a.root);
    let line_start = file.line_start(file.line_index(offset as u32)).unwrap_or(0);
    let before = file.text.get(line_start..offset).unwrap_or("");
    if let Some(rest) = before.trim_start().strip_prefix("#include") {
        let rest = rest.trim_start();
        return match rest.strip_prefix('"').or_else(|| rest.strip_prefix('<')) {
            Some(partial) => include_paths(cx, partial),
            None => Vec::new(),
        };
    }
    let mut out = Vec::new();
    if let Some(f) = cx.function_at(offset) {
        let func = a.ast.function(f);
        for p in &func.params {
            let detail = p.ty.map(|t| format!("parameter: {}", t.name()));
            out.push(item(&p.name.name, CompletionItemKind::VARIABLE, detail, None));
        }
        for l in &a.sema.fns[f.0 as usize].locals {
            if (l.name.span.end as usize) <= offset {
                out.push(item(&l.name.name, CompletionItemKind::VARIABLE, l.ty.map(|t| t.name().to_string()), None));
            }
        }
        for p in PREDEFINED.iter().filter(|p| p.visible_in(func.kind.context())) {
            out.push(item(p.name, CompletionItemKind::CONSTANT, Some(p.ty.name().to_string()), Some(p.doc)));
        }
    }
    for c in &a.ast.constants {
        let detail = c.ty.map(|t| format!("constant {}", t.name()));
        out.push(item(&c.name.name, CompletionItemKind::CONSTANT, detail, None));
    }
    for f in a.ast.functions.iter().filter(|f| !f.kind.is_shader()) {
        let sig = rtsl_compiler::check::sema::signature_text(f);
        out.push(item(&f.name.name, CompletionItemKind::FUNCTION, Some(sig), None));
    }
    for b in rtsl_compiler::ir::builtin::BUILTINS {
        out.push(item(b.name, CompletionItemKind::FUNCTION, Some(b.sigs.join("; ")), Some(b.doc)));
    }
    for k in rtsl_compiler::syntax::KEYWORDS {
        out.push(item(k, CompletionItemKind::KEYWORD, None, None));
    }
    out
}
