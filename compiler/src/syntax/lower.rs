//! Lowering of the tree-sitter tree into the AST. Tolerates ERROR and
//! MISSING nodes: whatever is missing becomes `None` or `ExprKind::Error`.

use tree_sitter::{Node, Parser};

use std::collections::HashMap;

use super::ast::Shift;
use super::ast::*;
use super::items::{self, Body, Item, ItemCache, Part};
use super::{errors, MAX_FILE_SIZE, MAX_NESTING};
use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::source::{FileId, Span};
use rtsl_ir::types::Type;

/// What one file contributed to the [`Ast`].
#[derive(Clone, Debug, Default)]
pub struct ParsedFile {
    pub includes: Vec<Include>,
    pub functions: Vec<FnId>,
}

pub fn parse_file(file: FileId, text: &str, ast: &mut Ast, diags: &mut Vec<Diagnostic>) -> ParsedFile {
    parse_file_reusing(file, text, ast, diags, None)
}

/// The recursive-descent parse of `text` appended to `ast`, where that
/// parser takes the file (see `syntax/descent.rs`); `None` leaves `ast` as it was.
pub fn parse_descent(file: FileId, text: &str, ast: &mut Ast) -> Option<ParsedFile> {
    super::descent::parse(file, text, ast)
}

/// As [`parse_file`], always with tree-sitter (what the descent parser is
/// compared with).
pub fn parse_tree_sitter(file: FileId, text: &str, ast: &mut Ast, diags: &mut Vec<Diagnostic>) -> ParsedFile {
    parse_items(file, text, ast, diags, None)
}

/// As [`parse_file`], item by item (see `syntax/items.rs`); with a `cache`, the
/// items whose text it holds are taken from it instead of parsed, and it is
/// left holding this text's items, for the next edit.
pub fn parse_file_reusing(
    file: FileId,
    text: &str,
    ast: &mut Ast,
    diags: &mut Vec<Diagnostic>,
    cache: Option<&mut ItemCache>,
) -> ParsedFile {
    // Without a cache to fill (the batch path), a file with nothing to
    // report takes the faster parser.
    if cache.is_none() && text.len() <= MAX_FILE_SIZE {
        if let Some(parsed) = parse_descent(file, text, ast) {
            return parsed;
        }
    }
    parse_items(file, text, ast, diags, cache)
}

/// Tree-sitter, item by item.
fn parse_items(
    file: FileId,
    text: &str,
    ast: &mut Ast,
    diags: &mut Vec<Diagnostic>,
    mut cache: Option<&mut ItemCache>,
) -> ParsedFile {
    if text.len() > MAX_FILE_SIZE {
        diags.push(
            Diagnostic::new(
                Code::LimitFileSize,
                Span::new(file, 0, 0),
                format!("file is {} bytes; the limit is {} bytes", text.len(), MAX_FILE_SIZE),
            )
            .label("file not parsed"),
        );
        return ParsedFile::default();
    }
    let Some((parser, language)) = new_parser() else { return ParsedFile::default() };
    let fields = Fields::new(&language);
    // An unclosed `/*` comments out the rest of the file: parse without it,
    // and drop the syntax errors that only say the file ends too soon.
    let unclosed = errors::unterminated_comment(text);
    let masked;
    let text = match unclosed {
        Some(at) => {
            masked = errors::blank_from(text, at);
            masked.as_str()
        }
        None => text,
    };
    let cut = unclosed.map_or(usize::MAX, |at| text[..at].trim_end().len());
    let mut old = match cache.as_deref_mut() {
        Some(c) if c.file == file => std::mem::take(&mut c.items),
        _ => HashMap::new(),
    };
    let mut pieces = Pieces { parser, language, fields, file, parts: HashMap::new(), caching: cache.is_some() };
    let split = items::Split::new(text);
    // Where an unclosed comment cuts an item, relative to its start.
    let cut_in = |r: &std::ops::Range<usize>| if cut < r.end { cut.saturating_sub(r.start) } else { usize::MAX };
    let key = |r: &std::ops::Range<usize>| (Part::Whole { cut: cut_in(r) }, Box::<str>::from(&text[r.clone()]));
    // Each item's key (its text copied) made once, when caching. Unchanged
    // items first; the parts of the old items left over (those edited)
    // serve to parse the new ones.
    let mut keyed: Vec<Option<(Part, Box<str>)>> =
        split.items.iter().map(|(r, _)| pieces.caching.then(|| key(r))).collect();
    let mut found: Vec<Option<Item>> = keyed.iter().map(|k| old.remove(k.as_ref()?)).collect();
    pieces.parts = old.into_values().flat_map(|i| i.parts).collect();
    let mut kept = HashMap::new();
    let mut out = ParsedFile::default();
    let (mut syntax_left, mut nesting_reported) = (errors::MAX_SYNTAX_ERRORS, false);
    for (i, (((range, _), found), key)) in split.items.iter().zip(&mut found).zip(&mut keyed).enumerate() {
        let body = || split.body(text, i);
        let item = match key.take() {
            Some(key) => {
                let item = match found.take().or_else(|| kept.get(&key).cloned()) {
                    Some(item) => item,
                    None => pieces.item(&key.1, cut_in(range), body),
                };
                kept.entry(key).or_insert(item).unparted()
            }
            None => pieces.item(&text[range.clone()], cut_in(range), body),
        };
        let Item { ast: item_ast, parsed, syntax, diags: found, parts: _ } = item;
        let to = Shift::by(range.start as u32);
        let first = ast.append(item_ast, to);
        out.functions.extend(parsed.functions.iter().map(|f| FnId(f.0 + first)));
        out.includes.extend(parsed.includes.into_iter().map(|i| Include { path: i.path, span: to.span(i.span) }));
        let n = syntax.len().min(syntax_left);
        syntax_left -= n;
        diags.extend(syntax.into_iter().take(n).map(|d| d.moved(|s| to.span(s))));
        for d in found {
            // The nesting limit is reported once per file.
            if d.code == Code::LimitNesting && std::mem::replace(&mut nesting_reported, true) {
                continue;
            }
            diags.push(d.moved(|s| to.span(s)));
        }
    }
    if let Some(c) = cache {
        (c.file, c.items) = (file, kept);
    }
    if let Some(at) = unclosed {
        diags.push(
            Diagnostic::new(
                Code::SyntaxError,
                Span::new(file, at, at + 2),
                "unterminated comment: this `/*` has no closing `*/`",
            )
            .label("comment starts here")
            .note("everything from here to the end of the file is part of the comment"),
        );
    }
    out
}

/// The whole text parsed as one piece, without the item split: what the
/// split must agree with on text without syntax errors (tests compare them).
pub fn parse_whole(file: FileId, text: &str, ast: &mut Ast, diags: &mut Vec<Diagnostic>) -> ParsedFile {
    let Some((mut parser, language)) = new_parser() else { return ParsedFile::default() };
    let item = parse_item(&mut parser, &language, Fields::new(&language), file, text, usize::MAX);
    ast.append(item.ast, Shift::by(0));
    diags.extend(item.syntax.into_iter().chain(item.diags));
    item.parsed
}

fn new_parser() -> Option<(Parser, tree_sitter::Language)> {
    let mut parser = Parser::new();
    let language = tree_sitter::Language::from(tree_sitter_rtsl::LANGUAGE);
    parser.set_language(&language).ok()?;
    Some((parser, language))
}

/// A body's statements are parsed after this (and before a `}`): a function
/// of their own, so that they parse as they do in any body.
const GROUP_PREFIX: &str = "bool a(){";

/// The parser, and the parts (shells and groups) of the edited items of the
/// last parse.
struct Pieces {
    parser: Parser,
    language: tree_sitter::Language,
    fields: Fields,
    file: FileId,
    parts: HashMap<(Part, Box<str>), Item>,
    caching: bool,
}

impl Pieces {
    /// The parse of `text` as `part`, reused when the last parse had it;
    /// `wrap` is what the parser sees around it (positions stay relative to
    /// the wrapped text). Recorded in `used` when caching.
    fn part(&mut self, part: Part, text: &str, wrap: (&str, &str), used: &mut Vec<((Part, Box<str>), Item)>) -> Item {
        let key = (part, Box::<str>::from(text));
        let item = self.parts.remove(&key).unwrap_or_else(|| {
            let wrapped = format!("{}{text}{}", wrap.0, wrap.1);
            parse_item(&mut self.parser, &self.language, self.fields, self.file, &wrapped, usize::MAX)
        });
        if self.caching {
            used.push((key, item.clone()));
        }
        item
    }

    /// One item parsed: a function with a closed body (`body`, asked for
    /// only here) as its shell and its groups of statements, anything else
    /// whole.
    fn item(&mut self, text: &str, cut: usize, body: impl FnOnce() -> Option<Body>) -> Item {
        let Some(body) = (cut == usize::MAX).then(body).flatten() else {
            return parse_item(&mut self.parser, &self.language, self.fields, self.file, text, cut);
        };
        let mut parts = Vec::new();
        let shell_text = format!("{}{}", &text[..=body.open], &text[body.close..]);
        let shell = self.part(Part::Shell, &shell_text, ("", ""), &mut parts);
        // Positions after the emptied body move back to where the body ends.
        let to = Shift { delta: 0, from: body.open as u32 + 1, extra: (body.close - body.open - 1) as u32 };
        let mut ast = Ast::default();
        ast.append(shell.ast, to);
        let mut syntax: Vec<Diagnostic> = shell.syntax.into_iter().map(|d| d.moved(|s| to.span(s))).collect();
        let mut diags: Vec<Diagnostic> = shell.diags.into_iter().map(|d| d.moved(|s| to.span(s))).collect();
        for g in &body.groups {
            let group = self.part(Part::Group, &text[g.clone()], (GROUP_PREFIX, "}"), &mut parts);
            let to = Shift::by((g.start as u32).wrapping_sub(GROUP_PREFIX.len() as u32));
            ast.splice_body(0, group.ast, to);
            syntax.extend(group.syntax.into_iter().map(|d| d.moved(|s| to.span(s))));
            diags.extend(group.diags.into_iter().map(|d| d.moved(|s| to.span(s))));
        }
        syntax.sort_by_key(|d| d.primary.span.start);
        syntax.truncate(errors::MAX_SYNTAX_ERRORS);
        Item { ast, parsed: shell.parsed, syntax, diags, parts }
    }
}

/// One item parsed and lowered on its own (positions from its start).
fn parse_item(
    parser: &mut Parser,
    language: &tree_sitter::Language,
    f: Fields,
    file: FileId,
    text: &str,
    cut: usize,
) -> Item {
    let (mut ast, mut diags, mut syntax) = (Ast::default(), Vec::new(), Vec::new());
    let Some(tree) = parser.parse(text, None) else {
        return Item { ast, parsed: ParsedFile::default(), syntax, diags, parts: Vec::new() };
    };
    errors::collect(file, text, language, tree.root_node(), cut, &mut syntax);
    let mut lowerer = Lowerer { f, file, text, ast: &mut ast, diags: &mut diags, nesting_reported: false };
    let parsed = lowerer.source_file(tree.root_node());
    Item { ast, parsed, syntax, diags, parts: Vec::new() }
}

/// Field ids, looked up once per parse (by-name lookup scans a table).
#[derive(Copy, Clone)]
struct Fields {
    arguments: u16,
    body: u16,
    context: u16,
    directive: u16,
    element: u16,
    expression: u16,
    function: u16,
    index: u16,
    kind: u16,
    left: u16,
    modifier: u16,
    name: u16,
    operand: u16,
    operator: u16,
    parameters: u16,
    path: u16,
    return_type: u16,
    right: u16,
    ty: u16,
    value: u16,
}

impl Fields {
    fn new(language: &tree_sitter::Language) -> Fields {
        let id = |n: &str| language.field_id_for_name(n).map_or(0, |f| f.get());
        Fields {
            arguments: id("arguments"),
            body: id("body"),
            context: id("context"),
            directive: id("directive"),
            element: id("element"),
            expression: id("expression"),
            function: id("function"),
            index: id("index"),
            kind: id("kind"),
            left: id("left"),
            modifier: id("modifier"),
            name: id("name"),
            operand: id("operand"),
            operator: id("operator"),
            parameters: id("parameters"),
            path: id("path"),
            return_type: id("return_type"),
            right: id("right"),
            ty: id("type"),
            value: id("value"),
        }
    }
}

fn field_children(node: Node, field: u16) -> Vec<Node> {
    let Some(id) = std::num::NonZeroU16::new(field) else { return Vec::new() };
    let mut cursor = node.walk();
    node.children_by_field_id(id, &mut cursor).collect()
}

/// `constant` declarations must give their value (file scope and bodies).
pub(crate) fn missing_initializer(name: &Ident) -> Diagnostic {
    Diagnostic::new(Code::DeclMissingInitializer, name.span, format!("constant `{}` has no value", name.name))
        .label("needs `= value`")
}

/// Words of the grammar that cannot name a variable, parameter or function.
pub const KEYWORDS: &[&str] = &[
    "surface",
    "light",
    "deformation",
    "shader",
    "constant",
    "primitive",
    "group",
    "vertex",
    "fragment",
    "perlight",
    "return",
    "true",
    "false",
    "float",
    "float1",
    "float2",
    "float3",
    "float4",
    "bool",
    "matrix3",
    "matrix4",
    "texref",
    "clampf",
    "clampf3",
    "clampf4",
];

struct Lowerer<'a> {
    f: Fields,
    file: FileId,
    text: &'a str,
    ast: &'a mut Ast,
    diags: &'a mut Vec<Diagnostic>,
    nesting_reported: bool,
}

impl Lowerer<'_> {
    fn span(&self, node: Node) -> Span {
        Span::new(self.file, node.start_byte(), node.end_byte())
    }
    fn text(&self, node: Node) -> &str {
        self.text.get(node.byte_range()).unwrap_or("")
    }
    fn ident(&self, node: Option<Node>) -> Option<Ident> {
        let node = node?;
        if node.is_missing() || node.kind() != "identifier" {
            return None;
        }
        Some(Ident { name: self.text(node).to_string(), span: self.span(node) })
    }

    /// A declared name; keywords are refused (the parser's context-aware
    /// lexing would otherwise accept `float return = 1;`).
    fn binding_ident(&mut self, node: Option<Node>) -> Option<Ident> {
        let id = self.ident(node)?;
        if KEYWORDS.contains(&id.name.as_str()) {
            self.diags.push(
                Diagnostic::new(
                    Code::SyntaxError,
                    id.span,
                    format!("`{}` is a keyword and cannot be used as a name", id.name),
                )
                .label("keyword"),
            );
        }
        Some(id)
    }

    fn source_file(&mut self, root: Node) -> ParsedFile {
        let mut out = ParsedFile::default();
        let mut cursor = root.walk();
        for item in root.named_children(&mut cursor) {
            match item.kind() {
                "shader_definition" | "function_definition" => {
                    if let Some(f) = self.function(item) {
                        self.ast.functions.push(f);
                        out.functions.push(FnId(self.ast.functions.len() as u32 - 1));
                    }
                }
                "declaration" => {
                    if let Some(d) = self.declaration(item) {
                        if !matches!(d.mods.freq, Some((Level::Constant, _))) {
                            self.diags.push(
                                Diagnostic::new(
                                    Code::ModifierFileScope,
                                    d.name.span,
                                    format!("file-scope variable `{}` must be `constant`", d.name.name),
                                )
                                .label("declared outside any function")
                                .fix(
                                    "declare it `constant`",
                                    Span::new(self.file, item.start_byte(), item.start_byte()),
                                    "constant ",
                                ),
                            );
                        }
                        if let Some(span) = d.mods.perlight {
                            self.diags.push(
                                Diagnostic::new(
                                    Code::ModifierPerlightContext,
                                    span,
                                    "`perlight` on a file-scope constant",
                                )
                                .label("constants have one value for every light")
                                .fix("remove `perlight`", span, ""),
                            );
                        }
                        if d.init.is_none() {
                            self.diags.push(missing_initializer(&d.name));
                        }
                        self.ast.constants.push(d);
                    }
                }
                "include_directive" => {
                    if let Some(path) = item.child_by_field_id(self.f.path).filter(|p| !p.is_missing()) {
                        let raw = self.text(path);
                        let inner = raw.strip_prefix('"').and_then(|s| s.strip_suffix('"')).unwrap_or(raw);
                        out.includes.push(Include { path: inner.to_string(), span: self.span(item) });
                    }
                }
                "preproc_directive" => {
                    let name = item.child_by_field_id(self.f.directive).map(|d| self.text(d)).unwrap_or("#");
                    let name: String = name.chars().filter(|c| !c.is_whitespace()).collect();
                    self.diags.push(
                        Diagnostic::new(
                            Code::SyntaxUnsupportedDirective,
                            self.span(item),
                            format!("unsupported preprocessor directive `{name}`"),
                        )
                        .label("ignored")
                        .note("only `#include \"file.rtsl\"` is supported; the rest of the file is still checked"),
                    );
                }
                _ => {}
            }
        }
        out
    }

    fn modifiers(&mut self, node: Node) -> Modifiers {
        let mut mods = Modifiers::default();
        let list = field_children(node, self.f.modifier);
        for m in list {
            let span = self.span(m);
            if m.kind() == "perlight_modifier" {
                if mods.perlight.is_some() {
                    self.duplicate_modifier(span, "perlight");
                }
                mods.perlight = Some(span);
                continue;
            }
            let level = match m.child(0).map(|c| c.kind()) {
                Some("constant") => Level::Constant,
                Some("primitive") => Level::PrimitiveGroup,
                Some("vertex") => Level::Vertex,
                Some("fragment") => Level::Fragment,
                _ => continue,
            };
            match mods.freq {
                Some((old, _)) if old == level => self.duplicate_modifier(span, level.as_str()),
                Some((old, old_span)) => self.diags.push(
                    Diagnostic::new(
                        Code::ModifierConflict,
                        span,
                        format!("`{}` contradicts the earlier `{}`", level.as_str(), old.as_str()),
                    )
                    .label("second frequency")
                    .secondary(old_span, "first frequency")
                    .fix("remove this modifier", span, ""),
                ),
                None => mods.freq = Some((level, span)),
            }
        }
        mods
    }

    fn duplicate_modifier(&mut self, span: Span, name: &str) {
        self.diags.push(
            Diagnostic::new(Code::ModifierDuplicate, span, format!("`{name}` is written twice")).label("repeated").fix(
                "remove the repeated modifier",
                span,
                "",
            ),
        );
    }

    fn ty(&self, node: Option<Node>) -> Option<Type> {
        let node = node.filter(|n| !n.is_missing() && n.kind() == "type")?;
        Type::from_keyword(self.text(node))
    }

    fn function(&mut self, node: Node) -> Option<Function> {
        let kind = if node.kind() == "shader_definition" {
            match node.child_by_field_id(self.f.kind).map(|k| self.text(k)) {
                Some("surface") => FnKind::SurfaceShader,
                Some("light") => FnKind::LightShader,
                _ => FnKind::DeformationShader,
            }
        } else {
            match node.child_by_field_id(self.f.context).map(|k| self.text(k)) {
                Some("surface") => FnKind::Surface,
                Some("light") => FnKind::Light,
                _ => FnKind::Plain,
            }
        };
        let name = self.binding_ident(node.child_by_field_id(self.f.name))?;
        let ret_node = node.child_by_field_id(self.f.return_type);
        let ret = self.ty(ret_node);
        let ret_span = ret_node.map_or(name.span, |n| self.span(n));
        let mut params = Vec::new();
        if let Some(list) = node.child_by_field_id(self.f.parameters) {
            let mut cursor = list.walk();
            let nodes: Vec<Node> =
                list.named_children(&mut cursor).filter(|n| n.kind() == "parameter" || n.is_error()).collect();
            for p in nodes {
                if let Some((_, name)) = errors::unknown_type(p, list) {
                    // `flot3 a`: already reported; a parameter of unknown type.
                    let name = self.ident(Some(name))?;
                    params.push(Param { mods: Modifiers::default(), ty: None, name, span: self.span(p) });
                    continue;
                }
                // `float a float b`: the first parameter, without its comma.
                let p = errors::param_in_error(p, list).unwrap_or(p);
                let Some(pname) = self.binding_ident(p.child_by_field_id(self.f.name)) else { continue };
                let mods = self.modifiers(p);
                params.push(Param {
                    mods,
                    ty: self.ty(p.child_by_field_id(self.f.ty)),
                    name: pname,
                    span: self.span(p),
                });
            }
        }
        let mut body = Vec::new();
        let mut broken_decls = Vec::new();
        let mut broken_stmts = Vec::new();
        let mut unsupported = false;
        let body_node = node.child_by_field_id(self.f.body);
        if let Some(block) = body_node {
            let mut cursor = block.walk();
            let nodes: Vec<Node> = block.named_children(&mut cursor).collect();
            let mut after_error = false;
            for s in nodes {
                if s.is_error() {
                    self.broken_declarations(s, &mut broken_decls);
                    after_error = true;
                    continue;
                }
                if s.kind() == "comment" {
                    continue;
                }
                // Skipped control flow: like a syntax error, the body is incomplete.
                unsupported |= s.kind() == "unsupported_statement";
                if let Some(stmt) = self.statement(s) {
                    if errors::contains_error(s) || (after_error && s.kind() == "expression_statement") {
                        broken_stmts.push(body.len());
                    }
                    body.push(stmt);
                }
                after_error = false;
            }
        }
        Some(Function {
            kind,
            ret,
            ret_span,
            name,
            params,
            body,
            broken_decls,
            broken_stmts,
            has_syntax_errors: node.has_error() || unsupported,
            span: self.span(node),
            body_span: body_node.map_or(self.span(node), |b| self.span(b)),
        })
    }

    /// Names that an ERROR node appears to declare (`type name ...`).
    fn broken_declarations(&self, node: Node, out: &mut Vec<String>) {
        let mut cursor = node.walk();
        let kids: Vec<Node> = node.children(&mut cursor).collect();
        for pair in kids.windows(2) {
            if pair[0].kind() == "type" && pair[1].kind() == "identifier" {
                out.push(self.text(pair[1]).to_string());
            }
        }
        for k in kids {
            if k.kind() == "declaration" {
                if let Some(n) = self.ident(k.child_by_field_id(self.f.name)) {
                    out.push(n.name);
                }
            }
        }
    }

    fn declaration(&mut self, node: Node) -> Option<Decl> {
        let name = self.binding_ident(node.child_by_field_id(self.f.name))?;
        let mods = self.modifiers(node);
        let ty = self.ty(node.child_by_field_id(self.f.ty));
        let init = match node.child_by_field_id(self.f.value) {
            Some(v) => Some(self.expr(v, 0)),
            None => {
                // `float x = "hi";`: the initialiser is lost to a syntax error
                // (already reported), but the variable was meant to have one.
                let mut cursor = node.walk();
                let lost = node.children(&mut cursor).find(|c| c.is_error() || c.kind() == "=");
                lost.map(|c| self.ast.add_expr(ExprKind::Error, self.span(c)))
            }
        };
        Some(Decl { mods, ty, name, init, span: self.span(node) })
    }

    fn statement(&mut self, node: Node) -> Option<Stmt> {
        let span = self.span(node);
        let kind = match node.kind() {
            "declaration" => StmtKind::Decl(self.declaration(node)?),
            "assignment_statement" => {
                let mut cursor = node.walk();
                let typo = node.children(&mut cursor).find_map(|c| errors::unknown_type(c, node));
                if let Some((_, name)) = typo {
                    // `flot3 n = N;`: already reported; a local of unknown type.
                    let name = self.ident(Some(name))?;
                    let init = node.child_by_field_id(self.f.right).map(|v| self.expr(v, 0));
                    return Some(Stmt {
                        kind: StmtKind::Decl(Decl { mods: Modifiers::default(), ty: None, name, init, span }),
                        span,
                    });
                }
                let target = self.ident(node.child_by_field_id(self.f.left))?;
                let value = node.child_by_field_id(self.f.right).map(|v| self.expr(v, 0));
                StmtKind::Assign { target, value }
            }
            "expression_statement" => {
                let mut cursor = node.walk();
                let typo = node.children(&mut cursor).find_map(|c| errors::unknown_type(c, node));
                if let Some((_, name)) = typo {
                    // `flot3 n;`: already reported; a local of unknown type.
                    let name = self.ident(Some(name))?;
                    return Some(Stmt {
                        kind: StmtKind::Decl(Decl { mods: Modifiers::default(), ty: None, name, init: None, span }),
                        span,
                    });
                }
                StmtKind::Expr(self.expr(node.child_by_field_id(self.f.expression)?, 0))
            }
            "return_statement" => StmtKind::Return(node.child_by_field_id(self.f.value).map(|v| self.expr(v, 0))),
            "unsupported_statement" => {
                let kw = node.child(0).filter(|k| !k.is_named());
                let at = kw.map_or(span, |k| self.span(k));
                let word = kw.map_or("if", |k| k.kind());
                self.diags.push(
                    Diagnostic::new(Code::SyntaxUnsupportedStatement, at, format!("RTSL has no `{word}` statement"))
                        .label("skipped: the statements after it are still checked")
                        .note("RTSL has no control flow: choose values with `select(condition, a, b)`, which evaluates both"),
                );
                return None;
            }
            _ => return None,
        };
        Some(Stmt { kind, span })
    }

    fn expr(&mut self, node: Node, depth: usize) -> ExprId {
        let span = self.span(node);
        if depth > MAX_NESTING {
            if !self.nesting_reported {
                self.nesting_reported = true;
                self.diags.push(
                    Diagnostic::new(
                        Code::LimitNesting,
                        Span::new(self.file, node.start_byte(), node.start_byte() + 1),
                        format!("expression nested more than {MAX_NESTING} levels deep"),
                    )
                    .label("nesting limit reached here")
                    .note("the enclosing expression is not analysed"),
                );
            }
            return self.ast.add_expr(ExprKind::Error, span);
        }
        if node.is_missing() || node.is_error() {
            return self.ast.add_expr(ExprKind::Error, span);
        }
        let d = depth + 1;
        let kind = match node.kind() {
            "identifier" => ExprKind::Name(Ident { name: self.text(node).to_string(), span }),
            "number_literal" => match self.text(node).parse::<f64>() {
                Ok(v) => ExprKind::Number(v),
                Err(_) => ExprKind::Error,
            },
            "boolean_literal" => ExprKind::Bool(self.text(node) == "true"),
            "call_expression" => {
                let Some(callee) = self.ident(node.child_by_field_id(self.f.function)) else {
                    return self.ast.add_expr(ExprKind::Error, span);
                };
                let mut args = Vec::new();
                if let Some(list) = node.child_by_field_id(self.f.arguments) {
                    let mut cursor = list.walk();
                    let nodes: Vec<Node> = list.named_children(&mut cursor).filter(|n| n.kind() != "comment").collect();
                    for a in nodes {
                        args.push(self.expr(a, d));
                    }
                }
                ExprKind::Call { callee, args }
            }
            "index_expression" => {
                let (Some(b), Some(i)) = (node.child_by_field_id(self.f.value), node.child_by_field_id(self.f.index))
                else {
                    return self.ast.add_expr(ExprKind::Error, span);
                };
                let base = self.expr(b, d);
                let index = self.expr(i, d);
                ExprKind::Index { base, index }
            }
            "parenthesized_expression" => match node.child_by_field_id(self.f.expression) {
                Some(inner) => ExprKind::Paren(self.expr(inner, d)),
                None => ExprKind::Error,
            },
            "constructor_expression" => {
                let nodes = field_children(node, self.f.element);
                let rows = !nodes.is_empty() && nodes.iter().all(|n| n.kind() == "constructor_expression");
                let elems = nodes.into_iter().map(|e| self.expr(e, d)).collect();
                ExprKind::Brace { elems, rows }
            }
            "unary_expression" => {
                let op = match node.child_by_field_id(self.f.operator).map(|o| o.kind()) {
                    Some("!") => UnaryOp::Not,
                    _ => UnaryOp::Neg,
                };
                match node.child_by_field_id(self.f.operand) {
                    Some(o) => ExprKind::Unary { op, operand: self.expr(o, d) },
                    None => ExprKind::Error,
                }
            }
            "binary_expression" => {
                let op = match node.child_by_field_id(self.f.operator).map(|o| o.kind()) {
                    Some("+") => BinaryOp::Add,
                    Some("-") => BinaryOp::Sub,
                    Some("*") => BinaryOp::Mul,
                    Some("/") => BinaryOp::Div,
                    Some("<") => BinaryOp::Lt,
                    Some("<=") => BinaryOp::Le,
                    Some(">") => BinaryOp::Gt,
                    Some(">=") => BinaryOp::Ge,
                    Some("==") => BinaryOp::Eq,
                    Some("!=") => BinaryOp::Ne,
                    Some("&&") => BinaryOp::And,
                    _ => BinaryOp::Or,
                };
                let (Some(l), Some(r)) = (node.child_by_field_id(self.f.left), node.child_by_field_id(self.f.right))
                else {
                    return self.ast.add_expr(ExprKind::Error, span);
                };
                let lhs = self.expr(l, d);
                let rhs = self.expr(r, d);
                ExprKind::Binary { op, lhs, rhs }
            }
            _ => ExprKind::Error,
        };
        self.ast.add_expr(kind, span)
    }
}
