//! Syntax diagnostics from ERROR and MISSING nodes, phrased as what was
//! expected where ("expected `;` after declaration"), never as node kinds.

use tree_sitter::{Language, Node};

use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::source::{FileId, Span};
use crate::suggest::{self, Candidate};

/// Past this many, further syntax errors in one file are not reported: they
/// are almost always one mistake seen many times.
pub const MAX_SYNTAX_ERRORS: usize = 50;

/// Reports the errors of the tree. Errors that reach `cut` or beyond (where
/// an unclosed comment ends the text early) are consequences of that and
/// are not reported.
pub fn collect(file: FileId, text: &str, language: &Language, root: Node, cut: usize, diags: &mut Vec<Diagnostic>) {
    if !root.has_error() {
        return;
    }
    let mut count = 0;
    let mut cursor = root.walk();
    // The path from the root to the current node. `Node::parent` and the
    // sibling methods search down from the root, and for an empty (MISSING)
    // node they recurse once per level: on a deep tree that overflows the
    // stack. So parents and siblings are found from this path instead.
    let mut ancestors: Vec<Node> = Vec::new();
    // Iterative pre-order walk: trees can be very deep.
    'walk: loop {
        let node = cursor.node();
        let mut descend = node.has_error() && !node.is_error();
        if node.is_missing() {
            if prev_token_end(node, &ancestors).unwrap_or(node.start_byte()) < cut {
                diags.push(missing(file, text, node, &ancestors));
                count += 1;
            }
        } else if node.is_error() {
            if node.end_byte() < cut && !is_broken_tail(node, &ancestors) {
                diags.push(unexpected(file, text, language, node, &ancestors));
                count += 1;
            }
            descend = false;
        }
        if count >= MAX_SYNTAX_ERRORS {
            break;
        }
        if descend && cursor.goto_first_child() {
            ancestors.push(node);
            continue;
        }
        loop {
            if cursor.goto_next_sibling() {
                continue 'walk;
            }
            if !cursor.goto_parent() {
                break 'walk;
            }
            ancestors.pop();
        }
    }
}

/// The child of `parent` just before `node`.
fn prev_sibling_in<'t>(parent: Node<'t>, node: Node<'t>) -> Option<Node<'t>> {
    let mut cursor = parent.walk();
    let mut prev = None;
    for c in parent.children(&mut cursor) {
        if c.id() == node.id() {
            return prev;
        }
        prev = Some(c);
    }
    None
}

/// The named child of `parent` just after `node`.
fn next_named_sibling_in<'t>(parent: Node<'t>, node: Node<'t>) -> Option<Node<'t>> {
    let mut cursor = parent.walk();
    let mut kids = parent.children(&mut cursor).skip_while(|c| c.id() != node.id()).skip(1);
    kids.find(|c| c.is_named())
}

/// A file-level error right after a definition that has errors itself: the
/// rest of that body, cut off when the parser closed it early (as after
/// `if (c) { ... }`). The error inside the definition is the one to report.
fn is_broken_tail(node: Node, ancestors: &[Node]) -> bool {
    let Some(&parent) = ancestors.last().filter(|p| p.kind() == "source_file") else { return false };
    prev_sibling_in(parent, node)
        .is_some_and(|p| p.has_error() && matches!(p.kind(), "shader_definition" | "function_definition"))
}

pub(crate) const TYPE_NAMES: &[&str] = &[
    "float", "float1", "float2", "float3", "float4", "bool", "matrix3", "matrix4", "texref", "clampf", "clampf3",
    "clampf4",
];

/// Does the subtree hold an ERROR node (not just MISSING ones)? Iterative:
/// trees can be very deep.
pub fn contains_error(node: Node) -> bool {
    let mut stack = vec![node];
    while let Some(n) = stack.pop() {
        if n.is_error() {
            return true;
        }
        if n.has_error() {
            let mut cursor = n.walk();
            stack.extend(n.children(&mut cursor));
        }
    }
    false
}

/// `float a float b`: a whole parameter wrapped in an ERROR node because
/// the comma after it is missing. Given the ERROR node and its parent,
/// returns the parameter.
pub fn param_in_error<'t>(node: Node<'t>, parent: Node<'t>) -> Option<Node<'t>> {
    if !node.is_error() || parent.kind() != "parameter_list" {
        return None;
    }
    let mut cursor = node.walk();
    let kids: Vec<Node> = node.children(&mut cursor).filter(|k| k.kind() != ",").collect();
    match kids.as_slice() {
        [p] if p.kind() == "parameter" && !p.has_error() => Some(*p),
        _ => None,
    }
}

/// A declaration whose type is not a type name: `flot3 n = N;` (the parser
/// sees an assignment to `flot3` with a stray `n`), `flot3 n;` or `flot3 n`
/// in a parameter list. Given the ERROR node and its parent, returns (type
/// name, declared name).
pub fn unknown_type<'t>(node: Node<'t>, parent: Node<'t>) -> Option<(Node<'t>, Node<'t>)> {
    if !node.is_error() {
        return None;
    }
    let mut cursor = node.walk();
    let kids: Vec<Node> = node.children(&mut cursor).collect();
    let names: Vec<Node> = kids.iter().copied().filter(|k| k.kind() == "identifier").collect();
    match parent.kind() {
        "assignment_statement" | "expression_statement" => {
            let left = parent.child_by_field_name("left").or_else(|| parent.child_by_field_name("expression"))?;
            let ok = left.kind() == "identifier"
                && kids.len() == 1
                && names.len() == 1
                && prev_sibling_in(parent, node).is_some_and(|p| p.id() == left.id());
            ok.then(|| (left, names[0]))
        }
        "parameter_list" => {
            let commas = kids.iter().filter(|k| k.kind() == ",").count();
            let adjacent = kids.windows(2).any(|w| w[0].kind() == "identifier" && w[1].kind() == "identifier");
            (adjacent && names.len() == 2 && names.len() + commas == kids.len()).then(|| (names[0], names[1]))
        }
        _ => None,
    }
}

fn unknown_type_diagnostic(file: FileId, text: &str, ty: Node) -> Diagnostic {
    let name = text.get(ty.byte_range()).unwrap_or("");
    let span = Span::new(file, ty.start_byte(), ty.end_byte());
    let best = suggest::rank(name, TYPE_NAMES.iter().map(|&n| Candidate { name: n, fits: true }));
    let d = Diagnostic::new(Code::SyntaxError, span, format!("unknown type `{name}`"));
    match best.first() {
        Some(&b) => d.label(format!("did you mean `{b}`?")).fix(format!("replace with `{b}`"), span, b),
        None => d.label("not a type"),
    }
    .note(format!("the types are {}", TYPE_NAMES.iter().map(|t| format!("`{t}`")).collect::<Vec<_>>().join(", ")))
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
        "type" | "float" | "float1" | "float2" | "float3" | "float4" | "bool" | "matrix3" | "matrix4" | "texref"
        | "clampf" | "clampf3" | "clampf4" => "a type".into(),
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
fn wants_expression(node: Node, parent: Option<Node>) -> bool {
    let Some(parent) = parent else { return false };
    match parent.kind() {
        "binary_expression"
        | "unary_expression"
        | "argument_list"
        | "parenthesized_expression"
        | "constructor_expression"
        | "index_expression"
        | "return_statement"
        | "expression_statement" => true,
        "declaration" | "assignment_statement" => prev_sibling_in(parent, node).is_some_and(|p| p.kind() == "="),
        _ => false,
    }
}

fn missing(file: FileId, text: &str, node: Node, ancestors: &[Node]) -> Diagnostic {
    let parent = ancestors.last().copied();
    let expression = node.kind() == "identifier" && wants_expression(node, parent);
    if expression {
        let at = prev_token_end(node, ancestors).unwrap_or(node.start_byte());
        let prev = parent.and_then(|p| prev_sibling_in(p, node));
        let after = prev.map(|p| p.kind()).filter(|k| !k.chars().any(|c| c.is_ascii_alphabetic()));
        let message = match after {
            Some(op) => format!("expected an expression after `{op}`"),
            None => {
                format!("expected an expression in {}", parent.and_then(|p| construct(p.kind())).unwrap_or("statement"))
            }
        };
        return Diagnostic::new(Code::SyntaxMissing, Span::new(file, at, at), message)
            .label("expression expected here");
    }
    let what = describe_missing(node.kind());
    // Report right after the previous token, where the user would type it.
    let at = prev_token_end(node, ancestors).unwrap_or(node.start_byte());
    let mut message = format!("expected {what}");
    // A missing type keyword sits inside a `type` node: name what holds that.
    let parent = match ancestors {
        [.., holder, ty] if ty.kind() == "type" => Some(*holder),
        [.., p] => Some(*p),
        [] => None,
    };
    if let Some(c) = parent.and_then(|p| construct(p.kind())) {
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

/// The end of the token before `node` (`ancestors`: its path from the root).
fn prev_token_end(node: Node, ancestors: &[Node]) -> Option<usize> {
    let mut n = node;
    for &parent in ancestors.iter().rev() {
        if let Some(p) = prev_sibling_in(parent, n) {
            return Some(p.end_byte());
        }
        n = parent;
    }
    None
}

fn first_leaf(node: Node) -> Node {
    let mut n = node;
    while let Some(c) = n.child(0) {
        n = c;
    }
    n
}

fn unexpected(file: FileId, text: &str, language: &Language, node: Node, ancestors: &[Node]) -> Diagnostic {
    let parent = ancestors.last().copied();
    if let Some((ty, _)) = parent.and_then(|p| unknown_type(node, p)) {
        return unknown_type_diagnostic(file, text, ty);
    }
    let before_param = |p: Node| next_named_sibling_in(p, node).is_some_and(|n| n.kind() == "parameter");
    if let Some(p) = parent.filter(|&p| before_param(p)).and_then(|p| param_in_error(node, p)) {
        let at = Span::new(file, p.end_byte(), p.end_byte());
        return Diagnostic::new(Code::SyntaxMissing, at, "expected `,` between parameters").label("`,` here").fix(
            "insert `,`",
            at,
            ",",
        );
    }
    let leaf = first_leaf(node);
    let whole = text.get(node.byte_range()).unwrap_or("");
    let (span, shown) = if whole.len() <= 24 && !whole.contains('\n') {
        (Span::new(file, node.start_byte(), node.end_byte()), whole.to_string())
    } else {
        let t = text.get(leaf.byte_range()).unwrap_or("");
        let shown: String = t.chars().take(24).collect();
        (Span::new(file, leaf.start_byte(), leaf.end_byte().max(leaf.start_byte() + 1).min(text.len())), shown)
    };
    let expected = expected_tokens(language, node, parent, &shown);
    let shown = if shown.is_empty() { "end of file".to_string() } else { format!("`{shown}`") };
    let mut message = format!("unexpected {shown}");
    if let Some(c) = parent.and_then(|p| construct(p.kind())) {
        message = format!("{message} in {c}");
    }
    let mut d = Diagnostic::new(Code::SyntaxError, span, message.clone());
    if !expected.is_empty() {
        let list = expected.join(", ");
        d.message = format!("{message}; expected {list}");
        d = d.label(format!("expected {list}"));
    } else {
        d = d.label("not valid here");
    }
    if matches!(text.get(leaf.byte_range()), Some("if" | "else" | "for" | "while" | "do")) {
        d = d.note("RTSL has no control flow: write conditionals as `select(condition, a, b)`");
    }
    d
}

/// Up to six tokens the parser would have accepted where the error starts,
/// without `shown` (the unexpected text itself). Only tokens are named: the
/// grammar's own rule names (`parameter_list_repeat1`, ...) never appear.
fn expected_tokens(language: &Language, node: Node, parent: Option<Node>, shown: &str) -> Vec<String> {
    let Some(parent) = parent else { return Vec::new() };
    let state = match prev_sibling_in(parent, node) {
        Some(p) => p.next_parse_state(),
        None => parent.parse_state(),
    };
    let Some(iter) = language.lookahead_iterator(state) else { return Vec::new() };
    let mut names: Vec<String> = Vec::new();
    let mut expression = false;
    for sym in iter {
        if !language.node_kind_is_visible(sym) {
            continue;
        }
        let Some(name) = language.node_kind_for_id(sym) else { continue };
        let s = match name {
            "identifier" | "number_literal" | "boolean_literal" | "true" | "false" | "(" | "{" | "-" | "!" => {
                expression = true;
                continue;
            }
            "type" | "float" | "float1" | "float2" | "float3" | "float4" | "bool" | "matrix3" | "matrix4"
            | "texref" | "clampf" | "clampf3" | "clampf4" => "a type".to_string(),
            "perlight_modifier" => "`perlight`".to_string(),
            "string_literal" => "a quoted file name".to_string(),
            // Other named symbols are rules or tokens such as comments and
            // directives: their first tokens are listed on their own.
            _ if language.node_kind_is_named(sym) => continue,
            "end" | "ERROR" => continue,
            s if s == shown => continue,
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

/// The offset of a `/*` that is never closed, if any (outside `//` comments
/// and string literals, as the lexer sees it).
pub fn unterminated_comment(text: &str) -> Option<usize> {
    let b = text.as_bytes();
    let mut i = 0;
    while i < b.len() {
        match (b[i], b.get(i + 1)) {
            (b'/', Some(b'/')) => i = text[i..].find('\n').map_or(b.len(), |k| i + k),
            (b'/', Some(b'*')) => match text[i + 2..].find("*/") {
                Some(k) => i += 2 + k + 2,
                None => return Some(i),
            },
            (b'"', _) => match text[i + 1..].find(['"', '\n']) {
                Some(k) if b[i + 1 + k] == b'"' => i += k + 2,
                _ => i += 1,
            },
            _ => i += 1,
        }
    }
    None
}

/// `text` with everything from `at` on blanked out (newlines kept), so that
/// offsets, lines and columns stay the same.
pub fn blank_from(text: &str, at: usize) -> String {
    let mut out = String::with_capacity(text.len());
    out.push_str(&text[..at]);
    out.extend(text[at..].bytes().map(|c| if c == b'\n' { '\n' } else { ' ' }));
    out
}
