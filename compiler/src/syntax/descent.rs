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
use super::lower::ParsedFile;
use super::MAX_NESTING;
use crate::source::{FileId, Span};

/// Words the grammar reads as statements of their own (`if`, `while`,
/// `for`, `else`): never names here.
const CONTROL: &[&str] = &["if", "else", "while", "for"];

#[derive(Copy, Clone, PartialEq, Debug)]
enum Kind {
    /// An identifier that is no keyword.
    Ident,
    Word(W),
    Number,
    Str,
    Include,
    P(P),
    End,
}

/// The grammar's keywords ([`KEYWORDS`](super::KEYWORDS) and [`CONTROL`]).
#[derive(Copy, Clone, PartialEq, Debug)]
enum W {
    Surface,
    Light,
    Deformation,
    Shader,
    Constant,
    Primitive,
    Group,
    Vertex,
    Fragment,
    Perlight,
    Return,
    True,
    False,
    Type(Type),
    Control,
}

/// Punctuation and operators.
#[derive(Copy, Clone, PartialEq, Debug)]
enum P {
    LParen,
    RParen,
    LBrace,
    RBrace,
    LBracket,
    RBracket,
    Comma,
    Semi,
    Assign,
    Not,
    Bin(BinaryOp),
}

#[derive(Copy, Clone, Debug)]
struct Tok {
    kind: Kind,
    start: usize,
    end: usize,
}

/// The operators and punctuation of the grammar, longest first.
const PUNCT: &[(&str, P)] = &[
    ("==", P::Bin(BinaryOp::Eq)),
    ("!=", P::Bin(BinaryOp::Ne)),
    ("<=", P::Bin(BinaryOp::Le)),
    (">=", P::Bin(BinaryOp::Ge)),
    ("&&", P::Bin(BinaryOp::And)),
    ("||", P::Bin(BinaryOp::Or)),
    ("(", P::LParen),
    (")", P::RParen),
    ("{", P::LBrace),
    ("}", P::RBrace),
    ("[", P::LBracket),
    ("]", P::RBracket),
    (",", P::Comma),
    (";", P::Semi),
    ("=", P::Assign),
    ("<", P::Bin(BinaryOp::Lt)),
    (">", P::Bin(BinaryOp::Gt)),
    ("+", P::Bin(BinaryOp::Add)),
    ("-", P::Bin(BinaryOp::Sub)),
    ("*", P::Bin(BinaryOp::Mul)),
    ("/", P::Bin(BinaryOp::Div)),
    ("!", P::Not),
];

fn word(w: &str) -> Kind {
    Kind::Word(match w {
        "surface" => W::Surface,
        "light" => W::Light,
        "deformation" => W::Deformation,
        "shader" => W::Shader,
        "constant" => W::Constant,
        "primitive" => W::Primitive,
        "group" => W::Group,
        "vertex" => W::Vertex,
        "fragment" => W::Fragment,
        "perlight" => W::Perlight,
        "return" => W::Return,
        "true" => W::True,
        "false" => W::False,
        _ if CONTROL.contains(&w) => W::Control,
        _ => match Type::from_keyword(w) {
            Some(t) => W::Type(t),
            None => return Kind::Ident,
        },
    })
}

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
                word(&text[start..i])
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
                let (p, k) = PUNCT.iter().find(|(p, _)| text[i..].starts_with(*p))?;
                i += p.len();
                Kind::P(*k)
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
    ast: &'a mut Ast,
    /// The first expression of this file in `ast`.
    base: usize,
    /// Per expression of this file, the depth of its deepest descendant.
    height: Vec<u32>,
    /// Recursion depth of the expression being parsed.
    depth: usize,
}

/// The whole of `text` appended to `ast` (spans in `file`), or `None`, with
/// `ast` as it was, where tree-sitter must parse it.
pub(super) fn parse(file: FileId, text: &str, ast: &mut Ast) -> Option<ParsedFile> {
    let toks = tokens(text)?;
    let lens = (ast.functions.len(), ast.constants.len(), ast.exprs.len());
    // Every expression has a token of its own: room for all of them at
    // once, not a copy at each doubling.
    ast.exprs.reserve(toks.len());
    let height = Vec::with_capacity(toks.len());
    let mut p = Parser { text, toks, at: 0, file, base: lens.2, ast, height, depth: 0 };
    let mut out = ParsedFile::default();
    while p.kind() != Kind::End {
        if p.item(&mut out).is_none() {
            ast_truncate(p.ast, lens);
            return None;
        }
    }
    Some(out)
}

fn ast_truncate(ast: &mut Ast, (functions, constants, exprs): (usize, usize, usize)) {
    ast.functions.truncate(functions);
    ast.constants.truncate(constants);
    ast.exprs.truncate(exprs);
}

impl Parser<'_> {
    fn tok(&self) -> Tok {
        self.toks[self.at]
    }
    fn kind(&self) -> Kind {
        self.tok().kind
    }
    fn peek(&self, k: usize) -> Kind {
        self.toks[(self.at + k).min(self.toks.len() - 1)].kind
    }
    fn span(&self, start: usize) -> Span {
        Span::new(self.file, start, self.toks[self.at - 1].end)
    }
    fn bump(&mut self) -> Tok {
        let t = self.tok();
        self.at += 1;
        t
    }
    fn eat(&mut self, p: P) -> Option<Tok> {
        self.is(p).then(|| self.bump())
    }
    fn is(&self, p: P) -> bool {
        self.kind() == Kind::P(p)
    }

    /// A name: an identifier that is no keyword.
    fn ident(&mut self) -> Option<Ident> {
        if self.kind() != Kind::Ident {
            return None;
        }
        let t = self.bump();
        Some(Ident { name: self.text[t.start..t.end].to_string(), span: Span::new(self.file, t.start, t.end) })
    }

    fn ty(&mut self) -> Option<(Type, Span)> {
        let Kind::Word(W::Type(ty)) = self.kind() else { return None };
        let t = self.bump();
        Some((ty, Span::new(self.file, t.start, t.end)))
    }

    fn is_type(&self) -> bool {
        matches!(self.kind(), Kind::Word(W::Type(_)))
    }

    fn is_modifier(&self) -> bool {
        matches!(self.kind(), Kind::Word(W::Constant | W::Primitive | W::Vertex | W::Fragment | W::Perlight))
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
        let shader = self.peek(1) == Kind::Word(W::Shader);
        let kind = match (self.kind(), shader) {
            (Kind::Word(W::Surface), true) => FnKind::SurfaceShader,
            (Kind::Word(W::Light), true) => FnKind::LightShader,
            (Kind::Word(W::Deformation), true) => FnKind::DeformationShader,
            (Kind::Word(W::Surface), false) => FnKind::Surface,
            (Kind::Word(W::Light), false) => FnKind::Light,
            _ => FnKind::Plain,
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
        } else if !(self.is_type() && self.peek(2) == Kind::P(P::LParen)) {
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
            let level = match t.kind {
                Kind::Word(W::Perlight) => {
                    if mods.perlight.replace(Span::new(self.file, t.start, t.end)).is_some() {
                        return None;
                    }
                    continue;
                }
                Kind::Word(W::Constant) => Level::Constant,
                Kind::Word(W::Vertex) => Level::Vertex,
                Kind::Word(W::Fragment) => Level::Fragment,
                _ => {
                    if self.kind() != Kind::Word(W::Group) {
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
        self.eat(P::LParen)?;
        let mut params = Vec::new();
        if self.eat(P::RParen).is_some() {
            return Some(params);
        }
        loop {
            let start = self.tok().start;
            let mods = self.modifiers()?;
            let (ty, _) = self.ty()?;
            let name = self.ident()?;
            params.push(Param { mods, ty: Some(ty), name, span: self.span(start) });
            if self.eat(P::RParen).is_some() {
                return Some(params);
            }
            self.eat(P::Comma)?;
        }
    }

    fn block(&mut self) -> Option<(Vec<Stmt>, Span)> {
        let open = self.eat(P::LBrace)?;
        let mut body = Vec::new();
        while self.eat(P::RBrace).is_none() {
            body.push(self.statement()?);
        }
        Some((body, self.span(open.start)))
    }

    fn declaration(&mut self) -> Option<Decl> {
        let start = self.tok().start;
        let mods = self.modifiers()?;
        let (ty, _) = self.ty()?;
        let name = self.ident()?;
        let init = if self.eat(P::Assign).is_some() { Some(self.expr()?) } else { None };
        self.eat(P::Semi)?;
        Some(Decl { mods, ty: Some(ty), name, init, span: self.span(start) })
    }

    fn statement(&mut self) -> Option<Stmt> {
        let start = self.tok().start;
        let kind = if self.kind() == Kind::Word(W::Return) {
            self.bump();
            let value = if self.is(P::Semi) { None } else { Some(self.expr()?) };
            self.eat(P::Semi)?;
            StmtKind::Return(value)
        } else if self.is_modifier() || self.is_type() {
            StmtKind::Decl(self.declaration()?)
        } else if self.kind() == Kind::Ident && self.peek(1) == Kind::P(P::Assign) {
            let target = self.ident()?;
            self.bump();
            let value = Some(self.expr()?);
            self.eat(P::Semi)?;
            StmtKind::Assign { target, value }
        } else {
            let e = self.expr()?;
            self.eat(P::Semi)?;
            StmtKind::Expr(e)
        };
        Some(Stmt { kind, span: self.span(start) })
    }

    /// A whole expression, given up on past the nesting limit (measured as
    /// the lowering measures it: the depth of the deepest node).
    fn expr(&mut self) -> Option<ExprId> {
        let e = self.binary(1)?;
        (self.h(e) as usize <= MAX_NESTING).then_some(e)
    }

    fn h(&self, e: ExprId) -> u32 {
        self.height[e.0 as usize - self.base]
    }

    /// Adds an expression spanning from `start` to the last token.
    fn add(&mut self, kind: ExprKind, start: usize) -> ExprId {
        let mut h = 0;
        kind.each_child(|c| h = h.max(self.height[c.0 as usize - self.base] + 1));
        self.height.push(h);
        let span = self.span(start);
        self.ast.add_expr(kind, span)
    }

    fn binary(&mut self, min: u8) -> Option<ExprId> {
        let start = self.tok().start;
        let mut lhs = self.unary()?;
        while let Kind::P(P::Bin(op)) = self.kind() {
            let prec = match op {
                BinaryOp::Or => 1,
                BinaryOp::And => 2,
                BinaryOp::Eq | BinaryOp::Ne => 3,
                BinaryOp::Lt | BinaryOp::Le | BinaryOp::Gt | BinaryOp::Ge => 4,
                BinaryOp::Add | BinaryOp::Sub => 5,
                BinaryOp::Mul | BinaryOp::Div => 6,
            };
            if prec < min {
                break;
            }
            self.bump();
            let rhs = self.binary(prec + 1)?;
            lhs = self.add(ExprKind::Binary { op, lhs, rhs }, start);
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
            Kind::P(P::Bin(BinaryOp::Sub)) => Some(UnaryOp::Neg),
            Kind::P(P::Not) => Some(UnaryOp::Not),
            _ => None,
        };
        if let Some(op) = op {
            self.bump();
            let operand = self.unary()?;
            return Some(self.add(ExprKind::Unary { op, operand }, start));
        }
        let mut e = self.primary()?;
        while self.eat(P::LBracket).is_some() {
            let index = self.binary(1)?;
            self.eat(P::RBracket)?;
            e = self.add(ExprKind::Index { base: e, index }, start);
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
            Kind::Word(W::True | W::False) => {
                self.bump();
                ExprKind::Bool(t.kind == Kind::Word(W::True))
            }
            Kind::Ident => {
                let name = self.ident()?;
                if self.eat(P::LParen).is_some() {
                    let mut args = Vec::new();
                    if self.eat(P::RParen).is_none() {
                        loop {
                            args.push(self.binary(1)?);
                            if self.eat(P::RParen).is_some() {
                                break;
                            }
                            self.eat(P::Comma)?;
                        }
                    }
                    ExprKind::Call { callee: name, args }
                } else {
                    ExprKind::Name(name)
                }
            }
            Kind::P(P::LParen) => {
                self.bump();
                let inner = self.binary(1)?;
                self.eat(P::RParen)?;
                ExprKind::Paren(inner)
            }
            Kind::P(P::LBrace) => {
                self.bump();
                let mut elems = Vec::new();
                while self.eat(P::RBrace).is_none() {
                    elems.push(self.binary(1)?);
                    if self.eat(P::Comma).is_none() {
                        self.eat(P::RBrace)?;
                        break;
                    }
                }
                let rows =
                    !elems.is_empty() && elems.iter().all(|&e| matches!(self.ast.expr(e).kind, ExprKind::Brace { .. }));
                ExprKind::Brace { elems, rows }
            }
            _ => return None,
        };
        Some(self.add(kind, t.start))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every keyword of the grammar is a keyword token here (never a name),
    /// and nothing else is.
    #[test]
    fn keywords_are_the_grammars() {
        for w in super::super::KEYWORDS.iter().chain(CONTROL) {
            assert_ne!(word(w), Kind::Ident, "{w}");
        }
        for w in ["surfaces", "float5", "x", "clampf2", "Return", "_"] {
            assert_eq!(word(w), Kind::Ident, "{w}");
        }
    }

    #[test]
    fn numbers_are_the_longest_grammar_match() {
        let lex = |t: &'static str| tokens(t).map(|v| v.iter().map(|k| &t[k.start..k.end]).collect::<Vec<_>>());
        assert_eq!(
            lex("1.5e3 .5 2. 3e 4e+ 7E-2"),
            Some(vec!["1.5e3", ".5", "2.", "3", "e", "4", "e", "+", "7E-2", ""])
        );
        assert_eq!(lex("a . b"), None, "a lone dot is no token");
        assert_eq!(lex("x /* y */ // z\n w"), Some(vec!["x", "w", ""]));
        assert_eq!(lex("x /* open"), None);
    }
}
