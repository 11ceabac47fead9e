//! A recursive-descent parser for the batch path: text straight to the
//! AST, for files that have nothing to report.
//!
//! The tree-sitter grammar stays the one definition of the syntax. This
//! parser gives up (`None`) on anything it would have to diagnose or that it
//! does not mirror exactly — a syntax error, an unsupported statement or
//! directive, a keyword used as a name, a repeated or contradicting
//! modifier, a non-`constant` file-scope variable, nesting past
//! [`MAX_NESTING`], a non-ASCII character outside comments and strings, NUL —
//! and the caller parses the file with tree-sitter. Where it does not give
//! up, its AST is the one tree-sitter's lowering builds, expression ids and
//! spans included (`tests/parsers.rs` compares them on every corpus, test
//! and fuzzed input).

use rtsl_ir::types::Type;

use super::ast::*;
use super::lower::{ParsedFile, KEYWORDS};
use super::MAX_NESTING;
use crate::source::{FileId, Span};

/// Words the grammar reads as statements of their own (`if`, `while`,
/// `for`, `else`): never names here.
const CONTROL: &[&str] = &["if", "else", "while", "for"];

#[derive(Copy, Clone, PartialEq, Debug)]
enum Kind {
    Word,
    Number,
    Str,
    Include,
    Punct(&'static str),
    End,
}

#[derive(Copy, Clone, Debug)]
struct Tok {
    kind: Kind,
    start: usize,
    end: usize,
}

/// The operators and punctuation of the grammar, longest first.
const PUNCT: &[&str] =
    &["==", "!=", "<=", ">=", "&&", "||", "(", ")", "{", "}", "[", "]", ",", ";", "=", "<", ">", "+", "-", "*", "/", "!"];

fn is_blank(c: u8) -> bool {
    matches!(c, b' ' | b'\t' | b'\n' | b'\r' | 0x0b | 0x0c)
}

fn is_word(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

/// The tokens of `text`, comments and blanks dropped; `None` on anything
/// outside the grammar's tokens.
fn tokens(text: &str) -> Option<Vec<Tok>> {
    // Tree-sitter's lexer reads NUL as the end of input, even in a comment.
    if text.contains('\0') {
        return None;
    }
    let b = text.as_bytes();
    let mut out = Vec::with_capacity(text.len() / 3);
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let start = i;
        if is_blank(c) {
            i += 1;
            continue;
        }
        let kind = match c {
            b'/' if b.get(i + 1) == Some(&b'/') => {
                i = text[i..].find('\n').map_or(b.len(), |k| i + k);
                continue;
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i = i + 2 + text[i + 2..].find("*/")? + 2;
                continue;
            }
            b'a'..=b'z' | b'A'..=b'Z' | b'_' => {
                while i < b.len() && is_word(b[i]) {
                    i += 1;
                }
                Kind::Word
            }
            b'0'..=b'9' | b'.' => {
                number(b, &mut i)?;
                Kind::Number
            }
            b'"' => {
                let k = text[i + 1..].find(['"', '\n'])?;
                if b[i + 1 + k] != b'"' {
                    return None;
                }
                i += k + 2;
                Kind::Str
            }
            b'#' => {
                i += 1;
                while i < b.len() && matches!(b[i], b' ' | b'\t') {
                    i += 1;
                }
                let w = i;
                while i < b.len() && is_word(b[i]) {
                    i += 1;
                }
                if &text[w..i] != "include" {
                    return None;
                }
                Kind::Include
            }
            _ => {
                let p = PUNCT.iter().find(|p| text[i..].starts_with(**p))?;
                i += p.len();
                Kind::Punct(p)
            }
        };
        out.push(Tok { kind, start, end: i });
    }
    out.push(Tok { kind: Kind::End, start: b.len(), end: b.len() });
    Some(out)
}

/// `\d+\.?\d*([eE][+-]?\d+)?` or `\.\d+([eE][+-]?\d+)?`, the longest.
fn number(b: &[u8], i: &mut usize) -> Option<()> {
    let digits = |i: &mut usize| {
        let s = *i;
        while *i < b.len() && b[*i].is_ascii_digit() {
            *i += 1;
        }
        *i > s
    };
    if b[*i] == b'.' {
        *i += 1;
        if !digits(i) {
            return None;
        }
    } else {
        digits(i);
        if b.get(*i) == Some(&b'.') {
            *i += 1;
            digits(i);
        }
    }
    if matches!(b.get(*i), Some(b'e' | b'E')) {
        let mut j = *i + 1;
        if matches!(b.get(j), Some(b'+' | b'-')) {
            j += 1;
        }
        if b.get(j).is_some_and(u8::is_ascii_digit) {
            *i = j;
            digits(i);
        }
    }
    Some(())
}

struct Parser<'a> {
    text: &'a str,
    toks: Vec<Tok>,
    at: usize,
    file: FileId,
    ast: Ast,
    /// Recursion depth of the expression being parsed.
    depth: usize,
}

/// The whole of `text` as an AST (spans in `file`, ids from 0), or `None`
/// where tree-sitter must parse it.
pub(super) fn parse(file: FileId, text: &str) -> Option<(Ast, ParsedFile)> {
    let toks = tokens(text)?;
    let mut p = Parser { text, toks, at: 0, file, ast: Ast::default(), depth: 0 };
    let mut out = ParsedFile::default();
    while p.kind() != Kind::End {
        p.item(&mut out)?;
    }
    Some((p.ast, out))
}

impl Parser<'_> {
    fn tok(&self) -> Tok {
        self.toks[self.at]
    }
    fn kind(&self) -> Kind {
        self.tok().kind
    }
    fn peek_text(&self, k: usize) -> &str {
        let t = self.toks[(self.at + k).min(self.toks.len() - 1)];
        &self.text[t.start..t.end]
    }
    fn word(&self) -> Option<&str> {
        (self.kind() == Kind::Word).then(|| self.peek_text(0))
    }
    fn span(&self, start: usize) -> Span {
        Span::new(self.file, start, self.toks[self.at - 1].end)
    }
    fn bump(&mut self) -> Tok {
        let t = self.tok();
        self.at += 1;
        t
    }
    fn eat(&mut self, p: &'static str) -> Option<Tok> {
        (self.kind() == Kind::Punct(p)).then(|| self.bump())
    }
    fn is(&self, p: &'static str) -> bool {
        self.kind() == Kind::Punct(p)
    }

    /// A name: an identifier that is no keyword.
    fn ident(&mut self) -> Option<Ident> {
        let w = self.word()?;
        if KEYWORDS.contains(&w) || CONTROL.contains(&w) {
            return None;
        }
        let t = self.bump();
        Some(Ident { name: self.text[t.start..t.end].to_string(), span: Span::new(self.file, t.start, t.end) })
    }

    fn ty(&mut self) -> Option<(Type, Span)> {
        let ty = Type::from_keyword(self.word()?)?;
        let t = self.bump();
        Some((ty, Span::new(self.file, t.start, t.end)))
    }

    fn is_type(&self) -> bool {
        self.word().is_some_and(|w| Type::from_keyword(w).is_some())
    }

    fn is_modifier(&self) -> bool {
        matches!(self.word(), Some("constant" | "primitive" | "vertex" | "fragment" | "perlight"))
    }

    fn item(&mut self, out: &mut ParsedFile) -> Option<()> {
        let start = self.tok().start;
        if self.kind() == Kind::Include {
            self.bump();
            let s = self.bump();
            if s.kind != Kind::Str {
                return None;
            }
            let path = self.text[s.start + 1..s.end - 1].to_string();
            out.includes.push(Include { path, span: self.span(start) });
            return Some(());
        }
        let (kind, shader) = match (self.word(), self.peek_text(1)) {
            (Some("surface"), "shader") => (FnKind::SurfaceShader, true),
            (Some("light"), "shader") => (FnKind::LightShader, true),
            (Some("deformation"), "shader") => (FnKind::DeformationShader, true),
            (Some("surface"), _) => (FnKind::Surface, false),
            (Some("light"), _) => (FnKind::Light, false),
            _ => (FnKind::Plain, false),
        };
        if kind != FnKind::Plain {
            self.bump();
            if shader {
                self.bump();
            }
        } else if self.is_modifier() {
            // File scope: `constant` only, with its value.
            let d = self.declaration()?;
            if !matches!(d.mods.freq, Some((Level::Constant, _))) || d.mods.perlight.is_some() || d.init.is_none() {
                return None;
            }
            self.ast.constants.push(d);
            return Some(());
        } else if !(self.is_type() && self.peek_text(2) == "(") {
            // A file-scope variable without `constant`, or not an item.
            return None;
        }
        let (ret, ret_span) = self.ty()?;
        let name = self.ident()?;
        let params = self.params()?;
        let (body, body_span) = self.block()?;
        self.ast.functions.push(Function {
            kind,
            ret: Some(ret),
            ret_span,
            name,
            params,
            body,
            broken_decls: Vec::new(),
            broken_stmts: Vec::new(),
            has_syntax_errors: false,
            span: self.span(start),
            body_span,
        });
        out.functions.push(FnId(self.ast.functions.len() as u32 - 1));
        Some(())
    }

    fn modifiers(&mut self) -> Option<Modifiers> {
        let mut mods = Modifiers::default();
        while self.is_modifier() {
            let t = self.bump();
            let level = match &self.text[t.start..t.end] {
                "perlight" => {
                    if mods.perlight.replace(Span::new(self.file, t.start, t.end)).is_some() {
                        return None;
                    }
                    continue;
                }
                "constant" => Level::Constant,
                "vertex" => Level::Vertex,
                "fragment" => Level::Fragment,
                _ => {
                    if self.word() != Some("group") {
                        return None;
                    }
                    self.bump();
                    Level::PrimitiveGroup
                }
            };
            if mods.freq.replace((level, self.span(t.start))).is_some() {
                return None;
            }
        }
        Some(mods)
    }

    fn params(&mut self) -> Option<Vec<Param>> {
        self.eat("(")?;
        let mut params = Vec::new();
        if self.eat(")").is_some() {
            return Some(params);
        }
        loop {
            let start = self.tok().start;
            let mods = self.modifiers()?;
            let (ty, _) = self.ty()?;
            let name = self.ident()?;
            params.push(Param { mods, ty: Some(ty), name, span: self.span(start) });
            if self.eat(")").is_some() {
                return Some(params);
            }
            self.eat(",")?;
        }
    }

    fn block(&mut self) -> Option<(Vec<Stmt>, Span)> {
        let open = self.eat("{")?;
        let mut body = Vec::new();
        while self.eat("}").is_none() {
            body.push(self.statement()?);
        }
        Some((body, self.span(open.start)))
    }

    fn declaration(&mut self) -> Option<Decl> {
        let start = self.tok().start;
        let mods = self.modifiers()?;
        let (ty, _) = self.ty()?;
        let name = self.ident()?;
        let init = if self.eat("=").is_some() { Some(self.expr()?) } else { None };
        self.eat(";")?;
        Some(Decl { mods, ty: Some(ty), name, init, span: self.span(start) })
    }

    fn statement(&mut self) -> Option<Stmt> {
        let start = self.tok().start;
        let kind = if self.word() == Some("return") {
            self.bump();
            let value = if self.is(";") { None } else { Some(self.expr()?) };
            self.eat(";")?;
            StmtKind::Return(value)
        } else if self.is_modifier() || self.is_type() {
            StmtKind::Decl(self.declaration()?)
        } else if self.kind() == Kind::Word && self.toks[self.at + 1].kind == Kind::Punct("=") {
            let target = self.ident()?;
            self.bump();
            let value = Some(self.expr()?);
            self.eat(";")?;
            StmtKind::Assign { target, value }
        } else {
            let e = self.expr()?;
            self.eat(";")?;
            StmtKind::Expr(e)
        };
        Some(Stmt { kind, span: self.span(start) })
    }

    /// A whole expression, given up on past the nesting limit (measured as
    /// the lowering measures it: the depth of the deepest node).
    fn expr(&mut self) -> Option<ExprId> {
        let first = self.ast.exprs.len();
        let e = self.binary(1)?;
        // Children come before their parents in the arena.
        let mut height = vec![0usize; self.ast.exprs.len() - first];
        for i in first..self.ast.exprs.len() {
            let mut h = 0;
            self.ast.each_child(ExprId(i as u32), |c| h = h.max(height[c.0 as usize - first] + 1));
            height[i - first] = h;
        }
        (height.last().copied().unwrap_or(0) <= MAX_NESTING).then_some(e)
    }

    fn binary(&mut self, min: u8) -> Option<ExprId> {
        let start = self.tok().start;
        let mut lhs = self.unary()?;
        loop {
            let Kind::Punct(p) = self.kind() else { break };
            let (prec, op) = match p {
                "||" => (1, BinaryOp::Or),
                "&&" => (2, BinaryOp::And),
                "==" => (3, BinaryOp::Eq),
                "!=" => (3, BinaryOp::Ne),
                "<" => (4, BinaryOp::Lt),
                "<=" => (4, BinaryOp::Le),
                ">" => (4, BinaryOp::Gt),
                ">=" => (4, BinaryOp::Ge),
                "+" => (5, BinaryOp::Add),
                "-" => (5, BinaryOp::Sub),
                "*" => (6, BinaryOp::Mul),
                "/" => (6, BinaryOp::Div),
                _ => break,
            };
            if prec < min {
                break;
            }
            self.bump();
            let rhs = self.binary(prec + 1)?;
            lhs = self.ast.add_expr(ExprKind::Binary { op, lhs, rhs }, self.span(start));
        }
        Some(lhs)
    }

    fn unary(&mut self) -> Option<ExprId> {
        self.depth += 1;
        // Deep enough to reach the limit the height check applies exactly.
        let e = if self.depth > MAX_NESTING + 8 { None } else { self.unary_inner() };
        self.depth -= 1;
        e
    }

    fn unary_inner(&mut self) -> Option<ExprId> {
        let start = self.tok().start;
        let op = match self.kind() {
            Kind::Punct("-") => Some(UnaryOp::Neg),
            Kind::Punct("!") => Some(UnaryOp::Not),
            _ => None,
        };
        if let Some(op) = op {
            self.bump();
            let operand = self.unary()?;
            return Some(self.ast.add_expr(ExprKind::Unary { op, operand }, self.span(start)));
        }
        let mut e = self.primary()?;
        while self.eat("[").is_some() {
            let index = self.binary(1)?;
            self.eat("]")?;
            e = self.ast.add_expr(ExprKind::Index { base: e, index }, self.span(start));
        }
        Some(e)
    }

    fn primary(&mut self) -> Option<ExprId> {
        let t = self.tok();
        let kind = match t.kind {
            Kind::Number => {
                self.bump();
                self.text[t.start..t.end].parse::<f64>().map_or(ExprKind::Error, ExprKind::Number)
            }
            Kind::Word if matches!(self.word(), Some("true" | "false")) => {
                self.bump();
                ExprKind::Bool(&self.text[t.start..t.end] == "true")
            }
            Kind::Word => {
                let name = self.ident()?;
                if self.eat("(").is_some() {
                    let mut args = Vec::new();
                    if self.eat(")").is_none() {
                        loop {
                            args.push(self.binary(1)?);
                            if self.eat(")").is_some() {
                                break;
                            }
                            self.eat(",")?;
                        }
                    }
                    ExprKind::Call { callee: name, args }
                } else {
                    ExprKind::Name(name)
                }
            }
            Kind::Punct("(") => {
                self.bump();
                let inner = self.binary(1)?;
                self.eat(")")?;
                ExprKind::Paren(inner)
            }
            Kind::Punct("{") => {
                self.bump();
                let mut elems = Vec::new();
                while self.eat("}").is_none() {
                    elems.push(self.binary(1)?);
                    if self.eat(",").is_none() {
                        self.eat("}")?;
                        break;
                    }
                }
                let rows = !elems.is_empty()
                    && elems.iter().all(|&e| matches!(self.ast.expr(e).kind, ExprKind::Brace { .. }));
                ExprKind::Brace { elems, rows }
            }
            _ => return None,
        };
        Some(self.ast.add_expr(kind, self.span(t.start)))
    }
}
