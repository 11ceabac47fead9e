//! The source formatter behind `rtsl fmt`.
//!
//! It works on the tree-sitter CST as a flat list of tokens (comments
//! included) and decides only what goes between two tokens: nothing, a
//! space, a line break or a blank line. The text of every token is kept
//! (comments lose trailing blanks and are re-indented as a whole), so the
//! program cannot change; the result is parsed again and its tokens compared
//! to make sure. The line breaks taken from the source are those next to
//! comments, blank lines between statements, and breaks an author made
//! inside an argument, parameter or constructor list (after a comma or the
//! opening bracket, or before the closing one). A list item that would pass
//! the line width starts a new line after its comma. The output is a
//! function of the tokens and those breaks, so it is idempotent: the breaks
//! it adds are kept the next time.
//!
//! The walk is iterative: nesting depth is bounded only by the file size.

use std::fmt;

use tree_sitter::{Language, Node, Parser, Tree};

use crate::syntax::MAX_FILE_SIZE;

/// How a file is laid out.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Options {
    /// Lines longer than this are broken after a list's commas.
    pub width: usize,
    /// Spaces per indentation level; tabs instead when `tabs`.
    pub indent: usize,
    pub tabs: bool,
}

impl Default for Options {
    fn default() -> Options {
        Options { width: 100, indent: 4, tabs: false }
    }
}

/// Why a text was not formatted.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FormatError {
    pub message: String,
}

impl FormatError {
    fn new(message: impl Into<String>) -> FormatError {
        FormatError { message: message.into() }
    }
}

impl fmt::Display for FormatError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for FormatError {}

/// Formats a whole file. Text with syntax errors, or over the file-size
/// limit, is refused rather than guessed at. A UTF-8 byte-order mark is
/// kept (the parser, like `rtsl check`, reads past it).
pub fn format(text: &str) -> Result<String, FormatError> {
    format_with(text, &Options::default())
}

/// [`format`] with a line width and indentation of the caller's choosing.
pub fn format_with(text: &str, opts: &Options) -> Result<String, FormatError> {
    const BOM: &str = "\u{feff}";
    if let Some(rest) = text.strip_prefix(BOM) {
        return format_with(rest, opts).map(|out| format!("{BOM}{out}"));
    }
    if text.len() > MAX_FILE_SIZE {
        return Err(FormatError::new(format!("file is {} bytes; the limit is {MAX_FILE_SIZE} bytes", text.len())));
    }
    let language = Language::from(tree_sitter_rtsl::LANGUAGE);
    let tree = parse(&language, text)?;
    if tree.root_node().has_error() {
        return Err(syntax_error(tree.root_node()));
    }
    let kinds = Kinds::new(&language);
    let tokens = tokens(&kinds, tree.root_node(), text)?;
    let out = layout(&tokens, text, opts);
    // Cheap insurance that no spacing rule ever joined or split a token.
    let again = parse(&language, &out)?;
    if again.root_node().has_error() || signature(tree.root_node(), text) != signature(again.root_node(), &out) {
        return Err(FormatError::new("internal error: formatting would change the program (please report this)"));
    }
    Ok(out)
}

fn parse(language: &Language, text: &str) -> Result<Tree, FormatError> {
    let mut parser = Parser::new();
    parser.set_language(language).map_err(|e| FormatError::new(format!("internal error: {e}")))?;
    parser.parse(text, None).ok_or_else(|| FormatError::new("internal error: the parser gave up"))
}

/// The first ERROR or MISSING node, as a message with its position.
fn syntax_error(root: Node) -> FormatError {
    let mut stack = vec![root];
    while let Some(n) = stack.pop() {
        if n.is_error() || n.is_missing() {
            let p = n.start_position();
            let what = if n.is_missing() { format!("missing `{}`", n.kind()) } else { "syntax error".to_string() };
            return FormatError::new(format!("{what} at line {}, column {}", p.row + 1, p.column + 1));
        }
        if n.has_error() {
            let mut cursor = n.walk();
            let kids: Vec<Node> = n.children(&mut cursor).collect();
            // Reversed so that the first error in the text is found first.
            stack.extend(kids.into_iter().rev());
        }
    }
    FormatError::new("syntax error")
}

/// Every leaf in order, comments compared without their whitespace (they
/// are re-indented).
fn signature(root: Node, text: &str) -> Vec<(u16, String)> {
    let mut out = Vec::new();
    let mut cursor = root.walk();
    'walk: loop {
        let node = cursor.node();
        if node.child_count() == 0 {
            let t = text.get(node.byte_range()).unwrap_or("");
            let t = if node.is_extra() { t.split_whitespace().collect() } else { t.to_string() };
            out.push((node.kind_id(), t));
        } else if cursor.goto_first_child() {
            continue;
        }
        while !cursor.goto_next_sibling() {
            if !cursor.goto_parent() {
                break 'walk;
            }
        }
    }
    out
}

/// Node kinds the layout looks at, by id.
struct Kinds {
    source_file: u16,
    block: u16,
    constructor: u16,
    arguments: u16,
    parameters: u16,
    unary: u16,
    include: u16,
    directive: u16,
}

impl Kinds {
    fn new(language: &Language) -> Kinds {
        let id = |k: &str| language.id_for_node_kind(k, true);
        Kinds {
            source_file: id("source_file"),
            block: id("block"),
            constructor: id("constructor_expression"),
            arguments: id("argument_list"),
            parameters: id("parameter_list"),
            unary: id("unary_expression"),
            include: id("include_directive"),
            directive: id("preproc_directive"),
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Class {
    Word,
    Comma,
    Semi,
    /// `(` of an argument or parameter list: no space before it.
    OpenList,
    OpenParen,
    CloseParen,
    OpenBracket,
    CloseBracket,
    OpenBlock,
    CloseBlock,
    OpenCtor,
    CloseCtor,
    Unary,
    Other,
    LineComment,
    BlockComment,
    /// A whole `#include` line, as written.
    Include,
    /// A whole other directive, as written; its argument runs to the end of
    /// the line, so nothing may follow it there.
    Directive,
}

impl Class {
    fn is_comment(self) -> bool {
        matches!(self, Class::LineComment | Class::BlockComment)
    }
}

struct Token<'a> {
    text: &'a str,
    class: Class,
    start: usize,
    /// Line breaks in the source between the previous token and this one.
    breaks: usize,
    /// First token of a file-scope item or a statement.
    unit_start: bool,
    /// Directly inside the file or a block (not within a statement).
    top: bool,
    /// Directly inside an argument, parameter or constructor list.
    list: bool,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Parent {
    Container,
    Constructor,
    List,
    Unary,
    Other,
}

fn tokens<'a>(k: &Kinds, root: Node, text: &'a str) -> Result<Vec<Token<'a>>, FormatError> {
    let mut out: Vec<Token<'a>> = Vec::new();
    // Ancestors of the cursor's node: an explicit stack, not recursion.
    let mut parents: Vec<Parent> = Vec::new();
    let mut pending_unit = false;
    let mut prev_end = 0usize;
    let mut cursor = root.walk();
    'walk: loop {
        let node = cursor.node();
        let kind = node.kind_id();
        let parent = parents.last().copied();
        if parent == Some(Parent::Container) && !node.is_extra() && node.child_count() > 0 {
            pending_unit = true;
        }
        let whole = kind == k.include || kind == k.directive;
        if whole || (node.child_count() == 0 && kind != k.source_file) {
            let range = node.byte_range();
            let Some(t) = text.get(range.clone()) else {
                return Err(FormatError::new("internal error: token outside the text"));
            };
            let gap = text.get(prev_end..range.start).unwrap_or("");
            if !gap.chars().all(char::is_whitespace) {
                return Err(FormatError::new("internal error: text the parser skipped"));
            }
            let class = classify(t, node.is_extra(), whole.then_some(kind == k.include), parent);
            let unit_start = pending_unit && !class.is_comment();
            if unit_start {
                pending_unit = false;
            }
            out.push(Token {
                text: t,
                class,
                start: range.start,
                breaks: gap.matches('\n').count(),
                unit_start,
                top: parent == Some(Parent::Container),
                list: matches!(parent, Some(Parent::List | Parent::Constructor)),
            });
            prev_end = range.end;
        } else if cursor.goto_first_child() {
            parents.push(if kind == k.source_file || kind == k.block {
                Parent::Container
            } else if kind == k.constructor {
                Parent::Constructor
            } else if kind == k.arguments || kind == k.parameters {
                Parent::List
            } else if kind == k.unary {
                Parent::Unary
            } else {
                Parent::Other
            });
            continue;
        }
        while !cursor.goto_next_sibling() {
            if !cursor.goto_parent() {
                break 'walk;
            }
            parents.pop();
        }
    }
    Ok(out)
}

fn classify(t: &str, extra: bool, directive: Option<bool>, parent: Option<Parent>) -> Class {
    if let Some(include) = directive {
        return if include { Class::Include } else { Class::Directive };
    }
    if extra {
        return if t.starts_with("//") { Class::LineComment } else { Class::BlockComment };
    }
    if t.starts_with(|c: char| c.is_ascii_alphanumeric() || c == '_' || c == '.' || c == '"') {
        return Class::Word;
    }
    match (t, parent) {
        (",", _) => Class::Comma,
        (";", _) => Class::Semi,
        ("(", Some(Parent::List)) => Class::OpenList,
        ("(", _) => Class::OpenParen,
        (")", _) => Class::CloseParen,
        ("[", _) => Class::OpenBracket,
        ("]", _) => Class::CloseBracket,
        ("{", Some(Parent::Container)) => Class::OpenBlock,
        ("}", Some(Parent::Container)) => Class::CloseBlock,
        ("{", _) => Class::OpenCtor,
        ("}", _) => Class::CloseCtor,
        ("-" | "!", Some(Parent::Unary)) => Class::Unary,
        _ => Class::Other,
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Sep {
    None,
    Space,
    Line,
    Blank,
}

/// What goes between `a` and `b`; `a_first` says `a` begins its line.
fn separator(a: &Token, a_first: bool, b: &Token) -> Sep {
    use Class::*;
    // A line break, doubled where the source has a blank line, except just
    // inside a block's braces.
    let brk = || {
        if b.breaks >= 2 && a.class != OpenBlock && b.class != CloseBlock {
            Sep::Blank
        } else {
            Sep::Line
        }
    };
    if a.class == LineComment {
        return brk();
    }
    if a.class == Directive {
        // `#endif/* c */`: a blank would make the comment the argument.
        return if b.class.is_comment() && b.breaks == 0 { Sep::None } else { brk() };
    }
    if b.class.is_comment() {
        return if b.breaks == 0 { inline(a, b) } else { brk() };
    }
    if a.class == BlockComment {
        if b.breaks > 0 {
            return brk();
        }
        // `/* c */ float x;` on a line of its own stays together.
        if a_first && b.class != CloseBlock {
            return inline(a, b);
        }
    }
    if b.unit_start || matches!(b.class, Include | Directive | CloseBlock) || matches!(a.class, OpenBlock | Include) {
        return brk();
    }
    // An author's break inside a list stays (one line, no blank).
    let opens = matches!(a.class, OpenList | OpenCtor) || (a.class == Comma && a.list);
    let closes = matches!(b.class, CloseParen | CloseCtor) && b.list;
    if b.breaks > 0 && (opens || closes) {
        return Sep::Line;
    }
    inline(a, b)
}

/// For each token that starts a list item (after `(`, `{` of a constructor
/// or a comma), the columns the item takes up to its comma or closing
/// bracket, written on one line. A multi-line comment counts its first line
/// only: the others are re-indented, so counting them would make the result
/// depend on the input's indentation (and formatting not idempotent).
fn item_widths(tokens: &[Token]) -> Vec<usize> {
    use Class::*;
    let mut widths = vec![0; tokens.len()];
    // Open items: (index of its first token, columns so far), one per level.
    let mut open: Vec<(usize, usize)> = Vec::new();
    for (i, t) in tokens.iter().enumerate() {
        let len = t.text.split('\n').next().unwrap_or("").chars().count() + 1;
        let comma = t.class == Comma && t.list;
        // A closing bracket or a list comma ends the item open at its level
        // (the comma counted in it).
        if comma || matches!(t.class, CloseParen | CloseBracket | CloseCtor) {
            if let Some((start, w)) = open.pop() {
                if let Some(slot) = widths.get_mut(start) {
                    *slot = w + usize::from(comma);
                }
            }
        }
        if !comma {
            if let Some(top) = open.last_mut() {
                top.1 += len;
            }
        }
        // An opening bracket or a comma starts an item after it.
        if comma || matches!(t.class, OpenList | OpenParen | OpenBracket | OpenCtor) {
            open.push((i + 1, 0));
        }
    }
    widths
}

fn inline(a: &Token, b: &Token) -> Sep {
    use Class::*;
    match (a.class, b.class) {
        (_, LineComment) => Sep::Space,
        (_, Comma | Semi) => Sep::None,
        (OpenList | OpenParen | OpenBracket | OpenCtor, _) => Sep::None,
        (_, CloseParen | CloseBracket | CloseCtor) => Sep::None,
        (_, BlockComment) | (BlockComment, _) | (Comma, _) => Sep::Space,
        (_, OpenList | OpenBracket) => Sep::None,
        // `- -x`, not `--x`.
        (Unary, Unary) if a.text == "-" && b.text == "-" => Sep::Space,
        (Unary, _) => Sep::None,
        _ => Sep::Space,
    }
}

fn layout(tokens: &[Token], text: &str, opts: &Options) -> String {
    let mut out = String::with_capacity(text.len() + text.len() / 8);
    let mut depth = 0usize;
    // Brackets open within the current statement (for continuation indent).
    let mut nest = 0usize;
    let mut a_first = true;
    let widths = item_widths(tokens);
    let unit = if opts.tabs { "\t".to_string() } else { " ".repeat(opts.indent) };
    let column = |out: &str| {
        let line = &out[out.rfind('\n').map_or(0, |n| n + 1)..];
        line.chars().map(|c| if c == '\t' { opts.indent } else { 1 }).sum::<usize>()
    };
    for (i, tok) in tokens.iter().enumerate() {
        if tok.class == Class::CloseBlock {
            depth = depth.saturating_sub(1);
        }
        if matches!(tok.class, Class::CloseParen | Class::CloseBracket | Class::CloseCtor) {
            nest = nest.saturating_sub(1);
        }
        if tok.unit_start {
            nest = 0;
        }
        let mut sep = i.checked_sub(1).map(|p| separator(&tokens[p], a_first, tok));
        // A list item that would pass the width starts a line after its comma.
        let after_comma = i > 0 && tokens[i - 1].class == Class::Comma && tokens[i - 1].list;
        if sep == Some(Sep::Space) && after_comma && column(&out) + 1 + widths[i] > opts.width {
            sep = Some(Sep::Line);
        }
        let first = match sep {
            None => true,
            Some(Sep::None) => false,
            Some(Sep::Space) => {
                out.push(' ');
                false
            }
            Some(sep) => {
                out.push('\n');
                if sep == Sep::Blank {
                    out.push('\n');
                }
                true
            }
        };
        if first {
            // A line inside a statement is a continuation: one level more,
            // and one per bracket open beyond the first.
            // (A closing bracket lines up with what opened it.)
            let closing = matches!(tok.class, Class::CloseParen | Class::CloseBracket | Class::CloseCtor);
            let extra = if tok.unit_start || tok.top {
                0
            } else if closing {
                nest
            } else {
                nest.max(1)
            };
            for _ in 0..depth + extra {
                out.push_str(&unit);
            }
        }
        match tok.class {
            Class::LineComment => out.push_str(tok.text.trim_end()),
            Class::BlockComment => {
                let column = out[out.rfind('\n').map_or(0, |n| n + 1)..].chars().count();
                push_lines(&mut out, tok.text, source_column(text, tok.start), column);
            }
            // A directive can run on over a comment into the next line
            // (`#endif` NL `/* c */ rest`): kept exactly, less trailing blanks.
            Class::Include | Class::Directive => push_lines(&mut out, tok.text, 0, 0),
            _ => out.push_str(tok.text),
        }
        if tok.class == Class::OpenBlock {
            depth += 1;
        }
        if matches!(tok.class, Class::OpenList | Class::OpenParen | Class::OpenBracket | Class::OpenCtor) {
            nest += 1;
        }
        a_first = first;
    }
    if !tokens.is_empty() {
        out.push('\n');
    }
    out
}

/// Characters between the start of `at`'s line and `at`.
fn source_column(text: &str, at: usize) -> usize {
    let line = text[..at].rfind('\n').map_or(0, |n| n + 1);
    text[line..at].chars().count()
}

/// A multi-line token without trailing blanks, its later lines shifted by
/// as much as its first moved (from column `from` to `to`).
fn push_lines(out: &mut String, t: &str, from: usize, to: usize) {
    for (i, line) in t.split('\n').enumerate() {
        let line = line.trim_end();
        if i == 0 {
            out.push_str(line);
            continue;
        }
        out.push('\n');
        if line.is_empty() {
            continue;
        }
        if to >= from {
            out.extend(std::iter::repeat_n(' ', to - from));
            out.push_str(line);
        } else {
            let blanks = line.len() - line.trim_start_matches([' ', '\t']).len();
            out.push_str(&line[blanks.min(from - to)..]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::format;

    /// Formats, and checks that formatting again changes nothing.
    fn fmt(text: &str) -> String {
        let once = format(text).unwrap_or_else(|e| panic!("{e}:\n{text}"));
        let twice = format(&once).unwrap_or_else(|e| panic!("second pass: {e}:\n{once}"));
        assert_eq!(once, twice, "not idempotent");
        once
    }

    #[test]
    fn spacing_braces_and_indentation() {
        let src = "float  f ( float x,float y ){return x*2+-y/(x-1)  ;}\n";
        assert_eq!(fmt(src), "float f(float x, float y) {\n    return x * 2 + -y / (x - 1);\n}\n");
        let src = "surface shader float4\nflame (float4 uv,\n   primitive  group float time)\n{\n\n\n  float3 T = {uv[0],uv[1] , 0,};\n  return {T,time};\n\n}";
        // The author's break in the parameter list stays; the others go.
        assert_eq!(
            fmt(src),
            "surface shader float4 flame(float4 uv,\n    primitive group float time) {\n    float3 T = {uv[0], uv[1], 0,};\n    return {T, time};\n}\n"
        );
        assert_eq!(
            fmt("float f() { return - -x + !(a<b)*f(); }"),
            "float f() {\n    return - -x + !(a < b) * f();\n}\n"
        );
        assert_eq!(fmt("float f() {}"), "float f() {\n}\n");
        assert_eq!(
            fmt("float f() { return(select(x < 0, -x, x)); }"),
            "float f() {\n    return (select(x < 0, -x, x));\n}\n"
        );
    }

    #[test]
    fn breaks_inside_lists_are_kept_and_long_lists_wrap() {
        // Breaks after `(` and commas and before `)` in a call are kept,
        // the closing bracket lines up with the statement.
        let src = "float f(float a, float b) { return a; }\nfloat g(float x) {\n    return f(\n        x,\n   x * 2\n    );\n}\n";
        assert_eq!(
            fmt(src),
            "float f(float a, float b) {\n    return a;\n}\nfloat g(float x) {\n    return f(\n        x,\n        x * 2\n    );\n}\n"
        );
        // A call longer than the width breaks after the comma before the
        // item that would pass it; nested lists indent once more.
        let args: Vec<String> = (0..12).map(|i| format!("value_number_{i}")).collect();
        let src =
            format!("float g(float x) {{\n    return h({}, k(x, {}));\n}}\n", args.join(", "), args[..6].join(", "));
        let out = fmt(&src);
        assert!(out.lines().all(|l| l.chars().count() <= 100), "{out}");
        assert!(out.lines().count() > 3, "{out}");
        let o = super::Options { width: 60, ..super::Options::default() };
        let narrow = super::format_with(&src, &o).unwrap();
        assert!(narrow.lines().all(|l| l.chars().count() <= 60), "{narrow}");
        assert_eq!(super::format_with(&narrow, &o).unwrap(), narrow, "idempotent at another width");
    }

    #[test]
    fn tabs_and_indent_width_are_options() {
        let src = "float f(float x) { return x; }\n";
        let tabs = super::Options { tabs: true, ..super::Options::default() };
        assert_eq!(super::format_with(src, &tabs).unwrap(), "float f(float x) {\n\treturn x;\n}\n");
        let two = super::Options { indent: 2, ..super::Options::default() };
        assert_eq!(super::format_with(src, &two).unwrap(), "float f(float x) {\n  return x;\n}\n");
    }

    #[test]
    fn a_byte_order_mark_is_kept() {
        let src = "\u{feff}float  f(){return 1;}\n";
        assert_eq!(fmt(src), "\u{feff}float f() {\n    return 1;\n}\n");
        assert_eq!(fmt(&fmt(src)), fmt(src), "idempotent");
    }

    #[test]
    fn statements_one_per_line_blank_lines_collapsed() {
        let src = "constant float a = 1; constant float b = 2;\n\n\n\nfloat f() { float x = a; x = b;\n\n\n return x; }\n\n\n";
        assert_eq!(
            fmt(src),
            "constant float a = 1;\nconstant float b = 2;\n\nfloat f() {\n    float x = a;\n    x = b;\n\n    return x;\n}\n"
        );
    }

    #[test]
    fn comments_stay_in_place() {
        let src = "\
// head

/* block
   comment */
float f(float x /* inline */) { // trailing
  // own line
    float y = x; /* after */
  /* before */ y = y
      // inside
      + 1;
    return f(x, // arg
             y);
} // end
// tail
";
        let want = "\
// head

/* block
   comment */
float f(float x /* inline */) { // trailing
    // own line
    float y = x; /* after */
    /* before */ y = y
        // inside
        + 1;
    return f(x, // arg
        y);
} // end
// tail
";
        assert_eq!(fmt(src), want);
    }

    #[test]
    fn block_comments_are_reindented_as_a_whole() {
        let src = "float f() {\n        /*\n         * doc\n         */\n    return 1;\n}\n";
        assert_eq!(fmt(src), "float f() {\n    /*\n     * doc\n     */\n    return 1;\n}\n");
        // A trailing comment followed by a statement on the same line.
        assert_eq!(
            fmt("float f() { x = 1; /* c */ return x; }"),
            "float f() {\n    x = 1; /* c */\n    return x;\n}\n"
        );
        assert_eq!(fmt("float f() { /* c */ }"), "float f() { /* c */\n}\n");
        assert_eq!(fmt("float f() {\n/* c */ }"), "float f() {\n    /* c */\n}\n");
    }

    #[test]
    fn directives_are_kept_as_written() {
        let src = "#  include \"lib.rtsl\" // lib\n#define X  1   \n#endif/* c */\nfloat f() { return 1; }";
        assert_eq!(
            fmt(src),
            "#  include \"lib.rtsl\" // lib\n#define X  1\n#endif/* c */\nfloat f() {\n    return 1;\n}\n"
        );
        // The grammar lets an argument follow a comment on the next line.
        let src = "  #endif  \n \t/**/ float x;\nfloat y;";
        assert_eq!(fmt(src), "#endif\n \t/**/ float x;\nfloat y;\n");
    }

    #[test]
    fn crlf_and_trailing_blanks_go() {
        let src = "float f() {  \r\n  return 1; // one  \r\n}\r\n/* a  \r\n   b */\r\n";
        assert_eq!(fmt(src), "float f() {\n    return 1; // one\n}\n/* a\n   b */\n");
        assert_eq!(fmt(""), "");
        assert_eq!(fmt(" \n\n "), "");
    }

    #[test]
    fn syntax_errors_are_refused() {
        for src in [
            "float f() { return 1 }",
            "float f( { ",
            "flot3 n = N;",
            "float f() { return 1; }\n/* open",
            "float f() {\n#define X\n}",
            "float f() { return $; }",
        ] {
            let e = format(src).expect_err(src);
            assert!(e.message.contains("line"), "{src}: {e}");
        }
        assert_eq!(format("float f() { return 1 }").unwrap_err().message, "missing `;` at line 1, column 21");
    }

    #[test]
    fn oversized_files_are_refused() {
        let big = format!("// {}\n", "x".repeat(crate::syntax::MAX_FILE_SIZE));
        assert!(format(&big).unwrap_err().message.contains("limit"));
    }

    #[test]
    fn deep_nesting_does_not_overflow() {
        let n = 10_000;
        let cases = [
            format!("float f() {{ return {}x{}; }}", "(".repeat(n), ")".repeat(n)),
            format!("float f() {{ return {}x; }}", "-".repeat(n)),
            format!("float f() {{ return {}x{}; }}", "g(".repeat(n), ")".repeat(n)),
            format!("float f() {{ return {}1{}; }}", "{".repeat(n), "}".repeat(n)),
            format!("float f() {{ return x{}; }}", "[0]".repeat(n)),
            format!("float f() {{ return x{}; }}", " + x".repeat(n)),
        ];
        let strip = |s: &str| s.split_whitespace().collect::<String>();
        for src in cases {
            assert_eq!(strip(&fmt(&src)), strip(&src));
        }
    }
}
