//! A file as a sequence of top-level items, each parsed on its own.
//!
//! The text is split lexically (comments and string literals skipped)
//! before parsing, at places where, in text without syntax errors, one
//! item ends and the next begins: so a correct file parses to exactly the
//! tree a whole-file parse gives (tests below). In broken text the split
//! also starts an item at every function or shader header, so an unclosed
//! brace costs only the item it is in. A function whose body's closing brace
//! ends it is parsed as its shell and groups of statements ([`Body`]).
//! `rtsl check` and the language server both parse this way; the server
//! keeps the pieces between edits ([`ItemCache`]) and parses again only
//! those whose text changed.

use std::collections::HashMap;
use std::ops::Range;

use super::ast::Ast;
use super::errors::TYPE_NAMES as TYPES;
use super::lower::ParsedFile;
use crate::diagnostic::Diagnostic;
use crate::source::FileId;

/// What tells where items begin: a word, an opening or closing bracket, a
/// statement end, a directive line, anything else.
#[derive(Copy, Clone, Debug, PartialEq)]
enum Tok {
    Word,
    Open,
    Close,
    Semi,
    Directive,
    Other,
}

/// The significant tokens of `text`: kind and byte range.
fn tokens(text: &str) -> Vec<(Tok, Range<usize>)> {
    let b = text.as_bytes();
    let mut out = Vec::with_capacity(text.len() / 4);
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let s = i;
        let kind = match c {
            b' ' | b'\t' | b'\r' | b'\n' | 0x0b | 0x0c => {
                i += 1;
                continue;
            }
            b'/' if b.get(i + 1) == Some(&b'/') => {
                i = text[i..].find('\n').map_or(b.len(), |k| i + k);
                continue;
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i = text[i + 2..].find("*/").map_or(b.len(), |k| i + 2 + k + 2);
                continue;
            }
            b'"' => {
                i = match text[i + 1..].find(['"', '\n']) {
                    Some(k) if b[i + 1 + k] == b'"' => i + k + 2,
                    _ => i + 1,
                };
                Tok::Other
            }
            b'#' => {
                i = text[i..].find('\n').map_or(b.len(), |k| i + k);
                Tok::Directive
            }
            c if c.is_ascii_alphabetic() || c == b'_' => {
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                    i += 1;
                }
                Tok::Word
            }
            b'{' | b'(' => {
                i += 1;
                Tok::Open
            }
            b'}' | b')' => {
                i += 1;
                Tok::Close
            }
            b';' => {
                i += 1;
                Tok::Semi
            }
            _ => {
                // One character (a UTF-8 sequence whole).
                i += text[i..].chars().next().map_or(1, char::len_utf8);
                Tok::Other
            }
        };
        out.push((kind, s..i));
    }
    out
}

/// Words that can begin a top-level item (besides `#`).
const ITEM_STARTS: &[&str] =
    &["surface", "light", "deformation", "constant", "primitive", "vertex", "fragment", "perlight"];

/// Byte ranges that cover `text`, in order, each a run of whole items when
/// the text has no syntax errors. A boundary sits where the previous item's
/// last token ends (comments before an item belong to it).
pub fn split(text: &str) -> Vec<Range<usize>> {
    Split::new(text).items.into_iter().map(|(bytes, _)| bytes).collect()
}

/// A text's tokens, lexed once, and its items: byte range and token range.
pub(crate) struct Split {
    toks: Vec<(Tok, Range<usize>)>,
    pub items: Vec<(Range<usize>, Range<usize>)>,
}

impl Split {
    /// The [`Body`] of item `i` of `text` (the text this was made of).
    pub fn body(&self, text: &str, i: usize) -> Option<Body> {
        let (bytes, toks) = self.items.get(i)?;
        body_of(text, &self.toks[toks.clone()], bytes.start)
    }

    pub fn new(text: &str) -> Split {
        let toks = tokens(text);
        let word = |k: usize| match toks.get(k) {
            Some((Tok::Word, r)) => &text[r.clone()],
            _ => "",
        };
        // `TYPE NAME (` at `k`: a function header, which no statement or
        // expression contains.
        let header = |k: usize| {
            TYPES.contains(&word(k))
                && !word(k + 1).is_empty()
                && toks.get(k + 2).is_some_and(|(_, r)| &text[r.clone()] == "(")
        };
        let mut cuts = Vec::new();
        let mut depth = 0usize;
        let mut prev: Option<Tok> = None;
        for k in 0..toks.len() {
            let kind = toks[k].0;
            let w = word(k);
            let after_item = depth == 0 && matches!(prev, Some(Tok::Semi | Tok::Close | Tok::Directive));
            let starts = match kind {
                Tok::Directive => true,
                Tok::Word => {
                    (after_item && (TYPES.contains(&w) || ITEM_STARTS.contains(&w)))
                        || (matches!(w, "surface" | "light" | "deformation") && word(k + 1) == "shader")
                        || (matches!(w, "surface" | "light") && header(k + 1))
                        || (header(k) && !matches!(word(k.wrapping_sub(1)), "surface" | "light" | "shader"))
                }
                _ => false,
            };
            if starts && k > 0 {
                cuts.push((toks[k - 1].1.end, k));
                depth = 0;
            }
            match kind {
                Tok::Open => depth += 1,
                Tok::Close => depth = depth.saturating_sub(1),
                _ => {}
            }
            prev = Some(kind);
        }
        let mut items = Vec::with_capacity(cuts.len() + 1);
        let (mut start, mut first) = (0, 0);
        for (c, k) in cuts {
            if c > start {
                items.push((start..c, first..k));
                (start, first) = (c, k);
            }
        }
        items.push((start..text.len(), first..toks.len()));
        Split { toks, items }
    }
}

/// A function or shader item whose body is closed: where the body's braces
/// are, and the body cut into groups of whole statements (positions in the
/// item). Such an item is parsed as its shell (the body emptied) and each
/// group on its own, so an edit in a long body reparses one group.
#[derive(Debug, PartialEq)]
pub(crate) struct Body {
    pub open: usize,
    pub close: usize,
    pub groups: Vec<Range<usize>>,
}

/// A group ends after a statement whose text hashes to 0 modulo `GROUP`
/// once it holds `MIN_GROUP` bytes: where groups end depends on the
/// statements since the last end, not on what was typed further up, and a
/// group is large enough that parsing it costs more than starting a parse.
const GROUP: u64 = 4;
const MIN_GROUP: usize = 384;

/// The [`Body`] of an item (its tokens `toks` in `text`, starting at byte
/// `base`), if it is a function or shader whose body's closing brace ends
/// it and holds more than one group; positions relative to `base`.
fn body_of(text: &str, toks: &[(Tok, Range<usize>)], base: usize) -> Option<Body> {
    let at = |k: usize| toks.get(k).map_or("", |(_, r)| &text[r.clone()]);
    let mut k = 0;
    while matches!(at(k), "surface" | "light" | "deformation" | "shader") {
        k += 1;
    }
    if !(TYPES.contains(&at(k)) && toks.get(k + 1).is_some_and(|t| t.0 == Tok::Word) && at(k + 2) == "(") {
        return None;
    }
    // The parameter list: parentheses only, nothing that ends a statement.
    let (mut k, mut depth) = (k + 2, 0usize);
    loop {
        match at(k) {
            "(" => depth += 1,
            ")" => {
                depth -= 1;
                if depth == 0 {
                    break;
                }
            }
            "{" | "}" | ";" | "" => return None,
            _ => {}
        }
        k += 1;
    }
    k += 1;
    if at(k) != "{" {
        return None;
    }
    let open = k;
    let mut braces = 0usize;
    let close = (open..toks.len()).find(|&j| {
        match at(j) {
            "{" => braces += 1,
            "}" => braces -= 1,
            _ => {}
        }
        braces == 0
    })?;
    if close + 1 != toks.len() {
        return None;
    }
    let (open_at, close_at) = (toks[open].1.start, toks[close].1.start);
    let mut groups = Vec::new();
    let (mut start, mut first, mut depth) = (open_at + 1, None::<usize>, 0usize);
    for (kind, r) in &toks[open + 1..close] {
        first.get_or_insert(r.start);
        match kind {
            Tok::Open => depth += 1,
            Tok::Close => depth = depth.saturating_sub(1),
            Tok::Semi if depth == 0 => {
                let statement = &text[first.take().unwrap_or(r.start)..r.end];
                if r.end - start >= MIN_GROUP && fnv(statement).is_multiple_of(GROUP) {
                    groups.push(start..r.end);
                    start = r.end;
                }
            }
            _ => {}
        }
    }
    if start < close_at {
        groups.push(start..close_at);
    }
    // A body of one group is parsed with its item: one parse, not two.
    let groups: Vec<Range<usize>> = groups.into_iter().map(|g| g.start - base..g.end - base).collect();
    (groups.len() > 1).then_some(Body { open: open_at - base, close: close_at - base, groups })
}

fn fnv(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3))
}

/// One item's parse, positions relative to its start.
#[derive(Clone, Debug)]
pub(crate) struct Item {
    pub ast: Ast,
    pub parsed: ParsedFile,
    /// The parser's syntax errors (at most the per-file cap), in order.
    pub syntax: Vec<Diagnostic>,
    /// Everything else lowering found.
    pub diags: Vec<Diagnostic>,
    /// For a function parsed in parts (when caching): its shell and groups,
    /// which the next parse reuses if this item is edited.
    pub parts: Vec<((Part, Box<str>), Item)>,
}

impl Item {
    /// A copy without the parts (what assembling a file needs).
    pub fn unparted(&self) -> Item {
        let Item { ast, parsed, syntax, diags, parts: _ } = self;
        Item {
            ast: ast.clone(),
            parsed: parsed.clone(),
            syntax: syntax.clone(),
            diags: diags.clone(),
            parts: Vec::new(),
        }
    }
}

/// What a cached parse is of.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Part {
    /// An item parsed whole, cut where an unclosed comment starts.
    Whole { cut: usize },
    /// A function with its body emptied.
    Shell,
    /// Statements of a body, parsed in a function of their own.
    Group,
}

/// The items of a file's last parse, by text (with their parts): what the
/// next parse of the file (after an edit) reuses instead of parsing again.
/// Opaque to callers.
#[derive(Clone, Debug, Default)]
pub struct ItemCache {
    pub(crate) file: FileId,
    pub(crate) items: HashMap<(Part, Box<str>), Item>,
}

impl ItemCache {
    pub fn len(&self) -> usize {
        self.items.len()
    }
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(text: &str) -> Option<Body> {
        body_of(text, &tokens(text), 0)
    }

    fn pieces(text: &str) -> Vec<&str> {
        split(text).into_iter().map(|r| &text[r]).collect()
    }

    #[test]
    fn items_split_where_they_end() {
        let text = "#include \"a.rtsl\"\n// noise\nfloat f(float x) { return x; }\nconstant float k = 2;\nfloat4 c = {1, 2, 3, 4};\nsurface shader float4 s() { return c; }\n";
        assert_eq!(
            pieces(text),
            [
                "#include \"a.rtsl\"",
                "\n// noise\nfloat f(float x) { return x; }",
                "\nconstant float k = 2;",
                "\nfloat4 c = {1, 2, 3, 4};",
                "\nsurface shader float4 s() { return c; }\n",
            ]
        );
        // A brace list at file scope is not an item's end; words inside
        // comments and strings are not tokens; context functions split
        // before their context.
        let text = "float4 c = {1, 2} /* float f() { */ ;\nlight float g(float x) { return x; } surface float h() { float y = 1; return y; }";
        assert_eq!(
            pieces(text),
            [
                "float4 c = {1, 2} /* float f() { */ ;",
                "\nlight float g(float x) { return x; }",
                " surface float h() { float y = 1; return y; }"
            ]
        );
    }

    #[test]
    fn a_header_ends_an_unclosed_item() {
        let text = "float f(float x) {\n    return x;\nfloat g(float y) { return (y; }\nsurface shader float4 s() {";
        assert_eq!(
            pieces(text),
            ["float f(float x) {\n    return x;", "\nfloat g(float y) { return (y; }", "\nsurface shader float4 s() {"]
        );
        // Unindented statements are not headers.
        let text = "float f(float x) {\nfloat y = x;\nreturn float3(y);\n}\n";
        assert_eq!(pieces(text), [text]);
    }

    #[test]
    fn a_closed_body_is_cut_into_groups_of_statements() {
        let text = "surface shader float4 s(float4 uv) {\n    float a = f(1; 2);\n    float4 c = {1, 2, 3, 4};\n    a = 2; // x;\n    return c;\n}";
        assert_eq!(body(text), None, "a short body is parsed with its item");
        // A long body: groups cover its inside, each but the last ending
        // after a `;` outside brackets, none shorter than the minimum.
        let stmts: String = (0..80).map(|i| format!("    float v{i} = f({i}; {{1, {i}}});\n")).collect();
        let text = format!("float g(float x) {{\n{stmts}    return x;\n}}");
        let b = body(&text).expect("a body");
        assert_eq!((&text[b.open..=b.open], &text[b.close..]), ("{", "}"));
        assert!(b.groups.len() >= 4, "{} groups", b.groups.len());
        assert_eq!(b.groups.first().map(|g| g.start), Some(b.open + 1));
        assert_eq!(b.groups.last().map(|g| g.end), Some(b.close));
        assert!(b.groups.windows(2).all(|w| w[0].end == w[1].start));
        for g in &b.groups[..b.groups.len() - 1] {
            assert!(text[g.clone()].ends_with(';') && g.len() >= MIN_GROUP, "{:?}", &text[g.clone()]);
        }
        // An edit changes only the groups around it.
        let texts =
            |t: &str| -> Vec<String> { body(t).unwrap().groups.iter().map(|g| t[g.clone()].to_string()).collect() };
        let before = texts(&text);
        let edited = text.replace("float v40 = f(40;", "float v40 = f(40 + 1;");
        let changed = texts(&edited).iter().filter(|g| !before.contains(g)).count();
        assert!(changed <= 2, "{changed} of {} groups changed", before.len());
        // Not split: a declaration, an unclosed body, a body followed by more.
        assert_eq!(body("float4 c = {1, 2, 3, 4};"), None);
        assert_eq!(body("float f() { return 1;"), None);
        assert_eq!(body("float f() { return 1; } ;"), None);
        assert_eq!(body("float f(float x { return 1; }"), None);
    }
}
