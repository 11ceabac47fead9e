//! Syntax diagnostics from ERROR and MISSING nodes, phrased as what was
//! expected where ("expected `;` after declaration"), never as node kinds.

use tree_sitter::{Language, Node};

use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::source::{FileId, Span};

/// Past this many, further syntax errors in one file are not reported: they
/// are almost always one mistake seen many times.
const MAX_SYNTAX_ERRORS: usize = 50;

pub fn collect(file: FileId, text: &str, language: &Language, root: Node, diags: &mut Vec<Diagnostic>) {
    if !root.has_error() {
        return;
    }
    let mut count = 0;
    let mut cursor = root.walk();
    // Iterative pre-order walk: trees can be very deep.
    'walk: loop {
        let node = cursor.node();
        let mut descend = node.has_error() && !node.is_error();
        if node.is_missing() {
            diags.push(missing(file, text, node));
            count += 1;
        } else if node.is_error() {
            diags.push(unexpected(file, text, language, node));
            count += 1;
            descend = false;
        }
        if count >= MAX_SYNTAX_ERRORS {
            break;
        }
        if descend && cursor.goto_first_child() {
            continue;
        }
        loop {
            if cursor.goto_next_sibling() {
                continue 'walk;
            }
            if !cursor.goto_parent() {
                break 'walk;
            }
        }
    }
}

/// What the parent construct is called, for "after ..." / "in ...".
fn construct(kind: &str) -> Option<&'static str> {
    Some(match kind {
        "declaration" => "declaration",
        "assignment_statement" => "assignment",
        "expression_statement" => "expression",
        "return_statement" => "return statement",
        "parameter_list" => "parameter list",
        "parameter" => "parameter",
        "argument_list" => "argument list",
        "call_expression" => "call",
        "constructor_expression" => "constructor",
        "index_expression" => "index",
        "parenthesized_expression" => "parenthesized expression",
        "block" => "block",
        "shader_definition" => "shader definition",
        "function_definition" => "function definition",
        "include_directive" => "#include",
        "binary_expression" | "unary_expression" => "operator",
        _ => return None,
    })
}

fn describe_missing(kind: &str) -> String {
    match kind {
        "identifier" => "a name".into(),
        "type" => "a type".into(),
        "number_literal" => "a number".into(),
        "string_literal" => "a quoted file name".into(),
        "block" => "a `{ ... }` body".into(),
        k if k.chars().next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_') && !k.contains('_') => {
            format!("`{k}`")
        }
        k if k.starts_with('_') || k.ends_with("_expression") => "an expression".into(),
        k => format!("`{k}`"),
    }
}

/// Is a missing identifier here really a missing expression?
fn wants_expression(node: Node) -> bool {
    let Some(parent) = node.parent() else { return false };
    match parent.kind() {
        "binary_expression" | "unary_expression" | "argument_list" | "parenthesized_expression"
        | "constructor_expression" | "index_expression" | "return_statement" | "expression_statement" => true,
        "declaration" | "assignment_statement" => node.prev_sibling().is_some_and(|p| p.kind() == "="),
        _ => false,
    }
}

fn missing(file: FileId, text: &str, node: Node) -> Diagnostic {
    let expression = node.kind() == "identifier" && wants_expression(node);
    if expression {
        let at = prev_token_end(node).unwrap_or(node.start_byte());
        let after = node.prev_sibling().map(|p| p.kind()).filter(|k| !k.chars().any(|c| c.is_ascii_alphabetic()));
        let message = match after {
            Some(op) => format!("expected an expression after `{op}`"),
            None => format!("expected an expression in {}", node.parent().and_then(|p| construct(p.kind())).unwrap_or("statement")),
        };
        return Diagnostic::new(Code::SyntaxMissing, Span::new(file, at, at), message).label("expression expected here");
    }
    let what = describe_missing(node.kind());
    // Report right after the previous token, where the user would type it.
    let at = prev_token_end(node).unwrap_or(node.start_byte());
    let mut message = format!("expected {what}");
    if let Some(c) = node.parent().and_then(|p| construct(p.kind())) {
        let prep = if matches!(node.kind(), ";" | ")" | "]" | "}") { "after" } else { "in" };
        let prep = if prep == "after" && matches!(node.kind(), ")" | "]" | "}") { "to close the" } else { prep };
        message = format!("{message} {prep} {c}");
    }
    let d = Diagnostic::new(Code::SyntaxMissing, Span::new(file, at, at), message).label(format!("{what} here"));
    if node.kind().chars().all(|c| c.is_ascii_punctuation()) {
        let _ = text;
        d.fix(format!("insert `{}`", node.kind()), Span::new(file, at, at), node.kind())
    } else {
        d
    }
}

fn prev_token_end(node: Node) -> Option<usize> {
    let mut n = node;
    loop {
        if let Some(p) = n.prev_sibling() {
            return Some(p.end_byte());
        }
        n = n.parent()?;
    }
}

fn first_leaf(node: Node) -> Node {
    let mut n = node;
    while let Some(c) = n.child(0) {
        n = c;
    }
    n
}

fn unexpected(file: FileId, text: &str, language: &Language, node: Node) -> Diagnostic {
    let leaf = first_leaf(node);
    let whole = text.get(node.byte_range()).unwrap_or("");
    let (span, shown) = if whole.len() <= 24 && !whole.contains('\n') {
        (Span::new(file, node.start_byte(), node.end_byte()), whole.to_string())
    } else {
        let t = text.get(leaf.byte_range()).unwrap_or("");
        let shown: String = t.chars().take(24).collect();
        (Span::new(file, leaf.start_byte(), leaf.end_byte().max(leaf.start_byte() + 1).min(text.len())), shown)
    };
    let shown = if shown.is_empty() { "end of file".to_string() } else { format!("`{shown}`") };
    let mut message = format!("unexpected {shown}");
    if let Some(c) = node.parent().and_then(|p| construct(p.kind())) {
        message = format!("{message} in {c}");
    }
    let expected = expected_tokens(language, node);
    let mut d = Diagnostic::new(Code::SyntaxError, span, message.clone());
    if !expected.is_empty() {
        let list = expected.join(", ");
        d.message = format!("{message}; expected {list}");
        d = d.label(format!("expected {list}"));
    } else {
        d = d.label("not valid here");
    }
    d
}

/// Up to six tokens the parser would have accepted where the error starts.
fn expected_tokens(language: &Language, node: Node) -> Vec<String> {
    let state = match node.prev_sibling() {
        Some(p) => p.next_parse_state(),
        None => match node.parent() {
            Some(p) => p.parse_state(),
            None => return Vec::new(),
        },
    };
    let Some(mut iter) = language.lookahead_iterator(state) else { return Vec::new() };
    let mut names: Vec<String> = Vec::new();
    let mut expression = false;
    for sym in iter.iter_names() {
        let s = match sym {
            "identifier" | "number_literal" | "true" | "false" | "(" | "{" | "-" | "!" => {
                expression = true;
                continue;
            }
            "end" | "comment" | "ERROR" => continue,
            "type" | "float" | "float1" | "float2" | "float3" | "float4" | "bool" | "matrix3" | "matrix4" | "texref"
            | "clampf" | "clampf3" | "clampf4" => "a type".to_string(),
            s if s.starts_with('_') || s.contains("_directive") || s == "directive_name" || s == "directive_argument" => {
                continue
            }
            s => format!("`{s}`"),
        };
        if !names.contains(&s) {
            names.push(s);
        }
    }
    if expression {
        names.insert(0, "an expression".to_string());
    }
    if names.len() > 6 {
        return Vec::new();
    }
    names
}
