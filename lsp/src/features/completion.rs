//! Completion, filtered by where the cursor is and ranked: `#include`
//! paths inside the quotes; at top level and in parameter lists the
//! declaration keywords and types; at a statement's start also `return`
//! and the variables one may assign; inside an expression only values —
//! locals by proximity, then parameters, constants and functions, built-ins,
//! and the predefined variables the context sees (not those a local
//! shadows). Where the expected type is known (`float3 x = |`, `return |`)
//! values of that type come first in each group. Each item replaces the
//! word being typed (`textEdit`); calls are snippets with parameter
//! placeholders when the client takes snippets; built-in and predefined
//! documentation comes with `completionItem/resolve`.

use lsp_types::{
    CompletionItem, CompletionItemKind, CompletionTextEdit, Documentation, InsertTextFormat, MarkupContent, MarkupKind,
    Range, TextEdit,
};
use rtsl_compiler::ir::builtin::Pat;
use rtsl_compiler::ir::predefined::PREDEFINED;
use rtsl_compiler::ir::Type;

use super::Ctx;

fn item(label: &str, kind: CompletionItemKind, detail: Option<String>) -> CompletionItem {
    CompletionItem { label: label.to_string(), kind: Some(kind), detail, ..CompletionItem::default() }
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
                out.push(item(&label, kind, Some(base.display().to_string())));
            }
        }
    }
    out.sort_by(|a, b| a.label.cmp(&b.label));
    out
}

/// Where the cursor is, syntactically.
#[derive(Debug, PartialEq)]
enum Place {
    TopLevel,
    Params,
    Statement,
    /// Inside an expression, with the type it should have if known.
    Expression(Option<Type>),
    /// Right after a type: the user is naming something new.
    NewName,
}

const TYPES: &[&str] = &[
    "float", "float1", "float2", "float3", "float4", "bool", "matrix3", "matrix4", "texref", "clampf", "clampf3",
    "clampf4",
];
const MODIFIERS: &[&str] = &["constant", "primitive", "group", "vertex", "fragment", "perlight"];

fn is_ident(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// Where the identifier that ends `s` starts (a byte offset into `s`).
fn word_start(s: &str) -> usize {
    s.char_indices().rev().find(|(_, c)| !is_ident(*c)).map_or(0, |(i, c)| i + c.len_utf8())
}

fn place(cx: &Ctx, word_start: usize) -> Place {
    let a = cx.a;
    let text = &a.sources.get(a.root).text;
    let before = text[..word_start].trim_end();
    let last = before.chars().next_back();
    let prev_word = &before[self::word_start(before)..];
    if TYPES.contains(&prev_word) || prev_word == "shader" {
        return Place::NewName;
    }
    let Some(f) = cx.function_at(word_start) else {
        let operator = last.is_some_and(|c| "=([,+-*/<>!&|?:".contains(c));
        return if operator { Place::Expression(None) } else { Place::TopLevel };
    };
    let func = a.ast.function(f);
    let body = text[func.name.span.end as usize..].find('{').map(|i| i + func.name.span.end as usize);
    if body.is_none_or(|b| word_start <= b) {
        let open = text.get(func.name.span.end as usize..word_start).is_some_and(|s| s.contains('('));
        return if open { Place::Params } else { Place::TopLevel };
    }
    if last.is_none_or(|c| "{};".contains(c)) {
        return Place::Statement;
    }
    // The statement so far, for the type it expects.
    let stmt_start = before.rfind(['{', '}', ';']).map_or(0, |i| i + 1);
    let stmt: Vec<&str> = before[stmt_start..].split_whitespace().collect();
    let expected = match stmt.as_slice() {
        ["return"] => func.ret,
        [.., ty, _, "="] => Type::from_keyword(ty),
        _ => argument_type(cx, &before[stmt_start..]),
    };
    Place::Expression(expected)
}

/// The type of the argument being written at the end of `stmt`, when it
/// is directly inside a call whose parameter there has one type: a user
/// function's parameter, or a built-in's where every signature agrees.
fn argument_type(cx: &Ctx, stmt: &str) -> Option<Type> {
    // The innermost unclosed `(`, and the commas before the cursor in it.
    let (mut depth, mut commas) = (0i32, 0usize);
    let mut open = None;
    for (i, c) in stmt.char_indices().rev() {
        match c {
            ')' | ']' | '}' => depth += 1,
            '(' | '[' | '{' if depth > 0 => depth -= 1,
            '(' => {
                open = Some(i);
                break;
            }
            '[' | '{' => return None,
            ',' if depth == 0 => commas += 1,
            _ => {}
        }
    }
    let head = stmt[..open?].trim_end();
    let name: &str = &head[word_start(head)..];
    let a = cx.a;
    let users: Vec<_> = a.ast.functions.iter().filter(|f| f.name.name == name && !f.kind.is_shader()).collect();
    if !users.is_empty() {
        let tys: Vec<Option<Type>> = users.iter().map(|f| f.params.get(commas).and_then(|p| p.ty)).collect();
        return tys.iter().all(|t| *t == tys[0]).then_some(tys[0]).flatten();
    }
    let b = rtsl_compiler::ir::builtin::BUILTINS.iter().find(|b| b.name == name)?;
    let tys: Vec<Option<Type>> =
        b.id.signatures()
            .iter()
            .map(|s| match s.params.get(commas) {
                Some(Pat::Exact(t)) => Some(*t),
                _ => None,
            })
            .collect();
    tys.iter().all(|t| *t == tys[0]).then_some(tys[0]).flatten()
}

/// The rank key: group, then whether the type is the expected one.
fn sort_text(group: u8, ty: Option<Type>, expected: Option<Type>, within: usize, label: &str) -> String {
    let miss = u8::from(expected.is_none() || ty != expected);
    format!("{group}{miss}{within:06}{label}")
}

/// The completion list at `offset`. With `defaults` (the client takes LSP
/// 3.17 `itemDefaults.editRange`) the word's range is given once for the
/// list, each item's text in `textEditText` where it is not its label: a
/// `textEdit` per item made the list half again as large and its latency
/// double (`lsp_latency` bench, typing flame).
pub fn completion(cx: &Ctx, offset: usize, snippets: bool, defaults: bool) -> serde_json::Value {
    let (items, range) = items(cx, offset, snippets, defaults);
    if !defaults {
        return serde_json::to_value(items).unwrap_or_default();
    }
    let mut items = serde_json::to_value(items).unwrap_or_default();
    for it in items.as_array_mut().into_iter().flatten() {
        if let Some(o) = it.as_object_mut() {
            if let Some(text) = o.remove("insertText") {
                o.insert("textEditText".to_string(), text);
            }
        }
    }
    serde_json::json!({"isIncomplete": false, "itemDefaults": {"editRange": range}, "items": items})
}

fn items(cx: &Ctx, offset: usize, snippets: bool, defaults: bool) -> (Vec<CompletionItem>, Range) {
    let a = cx.a;
    let file = a.sources.get(a.root);
    let text = &file.text;
    let line_start = file.line_start(file.line_index(offset as u32)).unwrap_or(0);
    let line = text.get(line_start..offset).unwrap_or("");
    if let Some(rest) = line.trim_start().strip_prefix("#include") {
        let rest = rest.trim_start();
        let none = Range::default();
        return match rest.strip_prefix('"').or_else(|| rest.strip_prefix('<')) {
            Some(partial) => (include_paths(cx, partial), none),
            None => (Vec::new(), none),
        };
    }
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let word_start = word_start(&text[..offset]);
    let conv = cx.conv();
    let range = Range { start: conv.position(word_start as u32), end: conv.position(offset as u32) };
    let place = place(cx, word_start);
    let mut out: Vec<CompletionItem> = Vec::new();
    let mut push = |mut it: CompletionItem, sort: String, insert: Option<String>| {
        let snippet = insert.is_some();
        it.sort_text = Some(sort);
        if defaults {
            it.insert_text = insert;
        } else {
            let new_text = insert.unwrap_or_else(|| it.label.clone());
            it.text_edit = Some(CompletionTextEdit::Edit(TextEdit { range, new_text }));
        }
        if snippet {
            it.insert_text_format = Some(InsertTextFormat::SNIPPET);
        }
        out.push(it);
    };
    let words = |push: &mut dyn FnMut(CompletionItem, String, Option<String>), list: &[&str]| {
        for (i, k) in list.iter().enumerate() {
            push(item(k, CompletionItemKind::KEYWORD, None), sort_text(5, None, None, i, k), None);
        }
    };
    match place {
        Place::NewName => return (Vec::new(), range),
        Place::TopLevel => {
            words(&mut push, &["surface", "light", "deformation", "shader", "constant"]);
            words(&mut push, TYPES);
            return (out, range);
        }
        Place::Params => {
            words(&mut push, TYPES);
            words(&mut push, &["constant", "primitive", "group", "vertex", "fragment"]);
            return (out, range);
        }
        _ => {}
    }
    let expected = match place {
        Place::Expression(t) => t,
        _ => None,
    };
    let f = cx.function_at(offset);
    let mut shadowing: Vec<&str> = Vec::new();
    if let Some(f) = f {
        let func = a.ast.function(f);
        // Locals declared before the cursor, nearest first.
        // (Not one whose own initialiser holds the cursor.)
        let in_init = |l: &&rtsl_compiler::check::sema::LocalInfo| {
            l.init.is_some_and(|e| {
                let s = a.ast.expr(e).span;
                (s.start as usize) <= word_start && word_start <= s.end as usize
            })
        };
        let mut locals: Vec<_> = a.sema.fns[f.0 as usize]
            .locals
            .iter()
            .filter(|l| (l.name.span.end as usize) <= word_start && !in_init(l))
            .collect();
        locals.sort_by_key(|l| word_start - l.name.span.end as usize);
        for (i, l) in locals.iter().enumerate() {
            if shadowing.contains(&l.name.name.as_str()) {
                continue;
            }
            shadowing.push(&l.name.name);
            let detail = l.ty.map(|t| t.name().to_string());
            let it = item(&l.name.name, CompletionItemKind::VARIABLE, detail);
            push(it, sort_text(0, l.ty, expected, i, &l.name.name), None);
        }
        for (i, p) in func.params.iter().enumerate() {
            if shadowing.contains(&p.name.name.as_str()) {
                continue;
            }
            shadowing.push(&p.name.name);
            let detail = p.ty.map(|t| format!("parameter: {}", t.name()));
            push(
                item(&p.name.name, CompletionItemKind::VARIABLE, detail),
                sort_text(1, p.ty, expected, i, &p.name.name),
                None,
            );
        }
        if place == Place::Statement {
            words(&mut push, &["return"]);
            words(&mut push, TYPES);
            words(&mut push, MODIFIERS);
            return (out, range);
        }
        for (i, p) in PREDEFINED.iter().enumerate().filter(|(_, p)| p.visible_in(func.kind.context())) {
            if shadowing.contains(&p.name) {
                continue;
            }
            let freq = if p.is_light_color() {
                // The bound lights' results, joined (the headlight is constant).
                let level =
                    cx.s.lights
                        .iter()
                        .map(|l| l.shader.and_then(|f| a.freq.results.get(&f)).map_or(p.level, |r| r.level))
                        .max()
                        .unwrap_or(p.level);
                format!("perlight {}", level.as_str())
            } else if p.perlight && func.kind.context() == rtsl_compiler::ir::predefined::Context::Surface {
                format!("perlight {}", p.level.as_str())
            } else {
                p.level.as_str().to_string()
            };
            let mut it = item(p.name, CompletionItemKind::CONSTANT, Some(format!("{} · {freq}", p.ty.name())));
            it.data = Some(serde_json::json!({"predefined": p.name}));
            push(it, sort_text(4, Some(p.ty), expected, i, p.name), None);
        }
    }
    for (i, c) in a.ast.constants.iter().enumerate() {
        let detail = c.ty.map(|t| format!("constant {}", t.name()));
        push(
            item(&c.name.name, CompletionItemKind::CONSTANT, detail),
            sort_text(2, c.ty, expected, i, &c.name.name),
            None,
        );
    }
    for (i, func) in a.ast.functions.iter().enumerate().filter(|(_, f)| !f.kind.is_shader()) {
        let sig = rtsl_compiler::check::sema::signature_text(func);
        let call = snippets.then(|| {
            let args: Vec<String> =
                func.params.iter().enumerate().map(|(k, p)| format!("${{{}:{}}}", k + 1, p.name.name)).collect();
            format!("{}({})", func.name.name, args.join(", "))
        });
        let it = item(&func.name.name, CompletionItemKind::FUNCTION, Some(sig));
        push(it, sort_text(2, func.ret, expected, i, &func.name.name), call);
    }
    for (i, b) in rtsl_compiler::ir::builtin::BUILTINS.iter().enumerate() {
        // Placeholders from the first signature's parameter types.
        let call = snippets.then(|| {
            let params = b.id.signatures().first().map(|s| s.params.as_slice()).unwrap_or_default();
            let args: Vec<String> =
                params.iter().enumerate().map(|(k, p)| format!("${{{}:{}}}", k + 1, p.text())).collect();
            format!("{}({})", b.name, args.join(", "))
        });
        let mut it = item(b.name, CompletionItemKind::FUNCTION, Some(b.sigs.join("; ")));
        it.data = Some(serde_json::json!({"builtin": b.name}));
        push(it, sort_text(3, None, expected, i, b.name), call);
    }
    for (i, k) in ["true", "false"].iter().enumerate() {
        push(
            item(k, CompletionItemKind::KEYWORD, Some("bool".into())),
            sort_text(5, Some(Type::Bool), expected, i, k),
            None,
        );
    }
    (out, range)
}

/// `completionItem/resolve`: the documentation of a built-in or predefined
/// variable, left out of the list to keep it small.
pub fn resolve(mut it: CompletionItem) -> CompletionItem {
    let doc = |v: String| Documentation::MarkupContent(MarkupContent { kind: MarkupKind::Markdown, value: v });
    let data = it.data.clone().unwrap_or_default();
    if let Some(name) = data.get("builtin").and_then(|v| v.as_str()) {
        if let Some(b) = rtsl_compiler::ir::builtin::BUILTINS.iter().find(|b| b.name == name) {
            let sigs: Vec<String> = b.sigs.iter().map(|s| format!("{} {s}", b.name)).collect();
            it.documentation = Some(doc(format!("```rtsl\n{}\n```\n\n{}", sigs.join("\n"), b.doc)));
        }
    }
    if let Some(name) = data.get("predefined").and_then(|v| v.as_str()) {
        if let Some(p) = PREDEFINED.iter().find(|p| p.name == name) {
            it.documentation = Some(doc(format!("```rtsl\n{} {}\n```\n\n{}", p.ty.name(), p.name, p.doc)));
        }
    }
    it
}
