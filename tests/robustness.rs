//! Robustness: no input makes the checker panic, hang or hand out a span
//! outside its text, and every resource bound has its diagnostic.
//!
//! Time bounds are generous (a loaded two-core machine, debug build): they
//! are there to catch exponential or quadratic blow-ups, not to benchmark.
//! Property tests use a fixed seed so that a failure reproduces; set
//! `PROPTEST_RNG_SEED` (and `PROPTEST_CASES`) to explore further.

use std::path::Path;
use std::time::{Duration, Instant};

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use rtsl_compiler::check::freq::MAX_INLINE;
use rtsl_compiler::include::MAX_INCLUDE_DEPTH;
use rtsl_compiler::syntax::{MAX_FILE_SIZE, MAX_NESTING};
use rtsl_compiler::{analyze, analyze_reusing, analyze_str, Analysis, Code, MemoryLoader, Options, Reuse, Span};
use rtsl_tests::{root, summarize, CORPUS};

// ---------------------------------------------------------------- helpers

/// The corpus files: (stem, text).
fn corpus() -> Vec<(&'static str, String)> {
    CORPUS
        .iter()
        .map(|&stem| {
            let path = root().join(format!("examples/{stem}.rtsl"));
            (stem, std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
        })
        .collect()
}

/// Why a span is unusable, if it is.
fn span_problem(a: &Analysis, span: Span) -> Option<String> {
    let files = a.sources.files().count();
    if span.file.0 as usize >= files {
        return Some(format!("file {} of {files}", span.file.0));
    }
    let text = &a.sources.get(span.file).text;
    let (s, e) = (span.start as usize, span.end as usize);
    if s > e {
        return Some(format!("{s}..{e} is reversed"));
    }
    if e > text.len() {
        return Some(format!("{s}..{e} ends past the text ({} bytes)", text.len()));
    }
    if !text.is_char_boundary(s) || !text.is_char_boundary(e) {
        return Some(format!("{s}..{e} is not on char boundaries"));
    }
    // The renderers' conversions must work on it too.
    let _ = a.sources.line_col(span);
    let _ = a.sources.slice(span);
    None
}

/// Every span in every diagnostic: primary, secondary labels, fix edits.
fn bad_spans(a: &Analysis) -> Vec<String> {
    let mut out = Vec::new();
    for d in &a.diagnostics {
        let spans = std::iter::once(("primary", d.primary.span))
            .chain(d.secondary.iter().map(|l| ("secondary", l.span)))
            .chain(d.fixes.iter().flat_map(|f| f.edits.iter().map(|e| ("fix edit", e.span))));
        for (what, span) in spans {
            if let Some(p) = span_problem(a, span) {
                out.push(format!("{} ({}): {what} span {p}", d.code, d.message.chars().take(80).collect::<String>()));
            }
        }
    }
    out
}

fn assert_spans_ok(a: &Analysis, context: &str) {
    let bad = bad_spans(a);
    assert!(bad.is_empty(), "{context}: bad spans:\n{}", bad.join("\n"));
}

fn codes(a: &Analysis) -> Vec<&'static str> {
    a.diagnostics.iter().map(|d| d.code.as_str()).collect()
}

fn has_code(a: &Analysis, code: &str) -> bool {
    a.diagnostics.iter().any(|d| d.code.as_str() == code)
}

/// Runs `f` and fails if it took longer than `limit_s` seconds.
fn within<T>(what: &str, limit_s: f64, f: impl FnOnce() -> T) -> T {
    let t = Instant::now();
    let v = f();
    let took = t.elapsed();
    assert!(took <= Duration::from_secs_f64(limit_s), "{what} took {took:.2?}, over the {limit_s} s bound");
    v
}

/// Analyses a generated file; never fails on its diagnostics, only on
/// broken spans and time.
fn check_generated(what: &str, text: &str, limit_s: f64) -> Analysis {
    let a = within(what, limit_s, || analyze_str(text));
    assert_spans_ok(&a, what);
    a
}

/// A surface shader returning `expr` (a float4).
fn shader_returning(expr: &str) -> String {
    format!("surface shader float4 s() {{\n    return {expr};\n}}\n")
}

// ---------------------------------------------------------------- prefixes

/// Byte offsets just before and just after every `;`, `}` and line end:
/// each statement, block and item end, and each place a missing `;` or `}`
/// would be reported.
fn statement_ends(text: &str) -> Vec<usize> {
    text.match_indices([';', '}', '\n']).flat_map(|(i, _)| [i, i + 1]).collect()
}

/// Every byte in release builds; in debug builds every 16th (the full sweep
/// takes some 20 s there), plus all statement ends. `RTSL_FULL_SWEEP=1`
/// asks for every byte anyway.
fn prefix_step() -> usize {
    if !cfg!(debug_assertions) || std::env::var_os("RTSL_FULL_SWEEP").is_some() {
        1
    } else {
        16
    }
}

/// Prefixes of every corpus file (at char boundaries; see [`prefix_step`])
/// analyse without panic, in bounded time, with sane spans, and a prefix that
/// cuts a function short has an error.
#[test]
fn every_prefix_of_the_corpus() {
    let started = Instant::now();
    let mut analysed = 0usize;
    for (stem, text) in corpus() {
        let full = analyze_str(&text);
        assert_eq!(summarize(&full), Vec::<String>::new(), "{stem} is clean");
        let functions: Vec<(usize, usize)> =
            full.ast.functions.iter().map(|f| (f.span.start as usize, f.span.end as usize)).collect();
        assert!(!functions.is_empty(), "{stem} has functions");
        let mut cuts: Vec<usize> =
            (0..=text.len()).step_by(prefix_step()).chain(statement_ends(&text)).chain([text.len()]).collect();
        cuts.sort_unstable();
        cuts.dedup();
        for cut in cuts.into_iter().filter(|&c| text.is_char_boundary(c)) {
            let prefix = &text[..cut];
            let a = within(&format!("{stem}[..{cut}]"), 5.0, || analyze_str(prefix));
            analysed += 1;
            assert_spans_ok(&a, &format!("{stem}[..{cut}]"));
            if functions.iter().any(|&(s, e)| s < cut && cut < e) {
                assert!(a.errors() > 0, "{stem}[..{cut}] cuts a function short but has no error: {:?}", codes(&a));
            }
        }
    }
    eprintln!("{analysed} prefixes in {:.2?}", started.elapsed());
}

/// Every shader in the repository (corpus, fixtures, highlight tests) parses
/// item by item exactly as in one piece; the clean ones are split at all.
#[test]
fn every_shader_in_the_repository_splits_exactly() {
    fn walk(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
        for e in std::fs::read_dir(dir).expect("readable").flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rtsl") {
                out.push(p);
            }
        }
    }
    let mut files = Vec::new();
    for d in ["examples", "tests/fixtures", "grammar/test/highlight"] {
        walk(&root().join(d), &mut files);
    }
    assert!(files.len() >= 30, "{} files", files.len());
    for f in &files {
        let text = std::fs::read_to_string(f).expect("readable");
        if let Err(e) = split_is_exact(&text) {
            panic!("{}: {e}", f.display());
        }
    }
    for (stem, text) in corpus() {
        let items = rtsl_compiler::syntax::split_items(&text).len();
        assert!(items >= analyze_str(&text).ast.functions.len(), "{stem}: {items} items");
    }
}

// ---------------------------------------------------------------- properties

/// Tokens and fragments RTSL text is made of, plus some it must survive.
const TOKENS: &[&str] = &[
    "surface",
    "light",
    "deformation",
    "shader",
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
    "constant",
    "primitive",
    "group",
    "vertex",
    "fragment",
    "perlight",
    "return",
    "true",
    "false",
    "integrate",
    "texture",
    "texture3d",
    "select",
    "dot",
    "normalize",
    "rgb",
    "invert",
    "affine",
    "x",
    "y",
    "uv",
    "P",
    "N",
    "L",
    "H",
    "E",
    "Cl",
    "Sdist",
    "__modelview",
    "f",
    "s",
    "_",
    "0",
    "1",
    "2.5",
    ".5",
    "1e3",
    "1e999",
    "0000000000000000000001",
    "(",
    ")",
    "{",
    "}",
    "[",
    "]",
    ";",
    ",",
    "=",
    "+",
    "-",
    "*",
    "/",
    "<",
    "<=",
    ">",
    ">=",
    "==",
    "!=",
    "&&",
    "||",
    "!",
    "#include \"a.rtsl\"",
    "#include \"b.rtsl\"",
    "#include \"missing.rtsl\"",
    "#include",
    "#define X 1",
    "#",
    "\"",
    "//",
    "/*",
    "*/",
    " ",
    " ",
    " ",
    "\n",
    "\n",
    "\r\n",
    "\t",
    "\0",
    "\u{feff}",
    "é",
    "€",
    "𝔵",
    "\u{fffd}",
];

/// Single characters for raw noise.
const CHARS: &[char] = &[
    'a', 'b', 'x', 'P', 'N', '_', '0', '1', '9', '.', 'e', '(', ')', '{', '}', '[', ']', ';', ',', '=', '+', '-', '*',
    '/', '<', '>', '!', '&', '|', '#', '"', ' ', '\n', '\r', '\t', '\0', 'é', '€', '𝔵', '\u{fffd}',
];

fn fragment() -> impl Strategy<Value = String> {
    prop_oneof![
        3 => prop::sample::select(TOKENS).prop_map(str::to_string),
        1 => prop::collection::vec(prop::sample::select(CHARS), 1..6).prop_map(|cs| cs.into_iter().collect()),
    ]
}

#[derive(Clone, Debug)]
enum Mutation {
    /// Delete up to `len` characters at `at` (positions are taken modulo
    /// the text and snapped to char boundaries).
    Delete {
        at: usize,
        len: usize,
    },
    Insert {
        at: usize,
        text: String,
    },
    SwapLines {
        a: usize,
        b: usize,
    },
    DuplicateLine {
        line: usize,
    },
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        3 => (any::<usize>(), 1..12usize).prop_map(|(at, len)| Mutation::Delete { at, len }),
        3 => (any::<usize>(), fragment()).prop_map(|(at, text)| Mutation::Insert { at, text }),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Mutation::SwapLines { a, b }),
        1 => any::<usize>().prop_map(|line| Mutation::DuplicateLine { line }),
    ]
}

/// The char boundary at or before `at % (len + 1)`.
fn boundary(text: &str, at: usize) -> usize {
    let mut i = at % (text.len() + 1);
    while !text.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn apply(text: &mut String, m: &Mutation) {
    match m {
        Mutation::Delete { at, len } => {
            let start = boundary(text, *at);
            let end = text[start..].char_indices().nth(*len).map_or(text.len(), |(i, _)| start + i);
            text.replace_range(start..end, "");
        }
        Mutation::Insert { at, text: t } => {
            let at = boundary(text, *at);
            text.insert_str(at, t);
        }
        Mutation::SwapLines { a, b } => {
            let mut lines: Vec<&str> = text.split_inclusive('\n').collect();
            if lines.is_empty() {
                return;
            }
            let n = lines.len();
            lines.swap(a % n, b % n);
            *text = lines.concat();
        }
        Mutation::DuplicateLine { line } => {
            let mut lines: Vec<&str> = text.split_inclusive('\n').collect();
            if lines.is_empty() {
                return;
            }
            let i = line % lines.len();
            lines.insert(i, lines[i]);
            *text = lines.concat();
        }
    }
}

/// Corpus file `file` with `edits` applied in turn.
fn edited(file: usize, edits: &[Mutation]) -> String {
    let path = root().join(format!("examples/{}.rtsl", CORPUS[file]));
    let mut text = std::fs::read_to_string(path).expect("corpus file");
    for m in edits {
        apply(&mut text, m);
    }
    text
}

/// A fixed seed (unless `PROPTEST_RNG_SEED` is set) so that every run
/// checks the same cases and a failure reproduces; `cases` unless
/// `PROPTEST_CASES` is set. Failures are also saved by proptest's default
/// file persistence.
fn config(cases: u32) -> ProptestConfig {
    let mut c = ProptestConfig::default();
    if std::env::var_os("PROPTEST_CASES").is_none() {
        c.cases = cases;
    }
    if c.rng_seed == RngSeed::Random {
        c.rng_seed = RngSeed::Fixed(0x5254_534c);
    }
    // Shrinking a slow case must not take forever either.
    c.max_shrink_time = 60_000;
    c
}

/// Per-case bound on one analysis of a corpus-sized input.
const CASE_LIMIT_S: f64 = 5.0;

/// The checks every property shares.
fn check_case(a: &Analysis, took: Duration) -> Result<(), TestCaseError> {
    let bad = bad_spans(a);
    prop_assert!(bad.is_empty(), "bad spans:\n{}", bad.join("\n"));
    prop_assert!(took <= Duration::from_secs_f64(CASE_LIMIT_S), "analysis took {took:.2?}");
    Ok(())
}

/// Text that parses without a syntax error as one piece parses to the same
/// AST and diagnostics item by item (the split never cuts inside an item).
fn split_is_exact(text: &str) -> Result<(), TestCaseError> {
    use rtsl_compiler::syntax::{ast::Ast, parse_file, parse_whole};
    let (mut whole, mut whole_diags) = (Ast::default(), Vec::new());
    parse_whole(rtsl_compiler::FileId(0), text, &mut whole, &mut whole_diags);
    let broken = whole_diags.iter().any(|d| d.code.as_str().starts_with("syntax"))
        || whole.functions.iter().any(|f| f.has_syntax_errors);
    if broken || text.len() > MAX_FILE_SIZE {
        return Ok(());
    }
    let (mut items, mut item_diags) = (Ast::default(), Vec::new());
    parse_file(rtsl_compiler::FileId(0), text, &mut items, &mut item_diags);
    prop_assert_eq!(format!("{whole:?}"), format!("{items:?}"), "AST differs for {:?}", text);
    let key = |d: &[rtsl_compiler::Diagnostic]| {
        let mut v: Vec<String> = d.iter().map(|d| format!("{d:?}")).collect();
        v.sort();
        v
    };
    prop_assert_eq!(key(&whole_diags), key(&item_diags), "diagnostics differ for {:?}", text);
    Ok(())
}

/// Where the recursive-descent parser takes `text`, tree-sitter finds
/// nothing to report in it and lowers it to the same AST (ids, spans,
/// functions and includes); returns whether it took it.
fn descent_agrees(text: &str) -> Result<bool, TestCaseError> {
    use rtsl_compiler::syntax::{ast::Ast, parse_descent, parse_tree_sitter};
    let file = rtsl_compiler::FileId(0);
    let (mut ts, mut diags) = (Ast::default(), Vec::new());
    let ts_parsed = parse_tree_sitter(file, text, &mut ts, &mut diags);
    let mut ds = Ast::default();
    let Some(ds_parsed) = parse_descent(file, text, &mut ds) else { return Ok(false) };
    prop_assert!(diags.is_empty(), "the descent parser took a text tree-sitter reports {:?} in: {:?}", diags, text);
    prop_assert_eq!(format!("{ts:?}"), format!("{ds:?}"), "AST differs for {:?}", text);
    prop_assert_eq!(format!("{ts_parsed:?}"), format!("{ds_parsed:?}"), "items differ for {:?}", text);
    Ok(true)
}

/// Every shader of the repository, the generated 10 000-line library and
/// expressions at the nesting limit: the descent parser takes each one that
/// tree-sitter finds clean, with the same AST; the others go to tree-sitter.
#[test]
fn the_descent_parser_takes_every_clean_file_with_the_same_ast() {
    use rtsl_compiler::syntax::{ast::Ast, parse_tree_sitter};
    let mut texts: Vec<(String, String)> = Vec::new();
    fn walk(dir: &Path, out: &mut Vec<(String, String)>) {
        for e in std::fs::read_dir(dir).expect("readable").flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rtsl") {
                out.push((p.display().to_string(), std::fs::read_to_string(&p).expect("readable")));
            }
        }
    }
    for d in ["examples", "tests/fixtures", "tests/hazards", "grammar/test/highlight", "preview/tests"] {
        walk(&root().join(d), &mut texts);
    }
    texts.push(("library".into(), library::library(10_000)));
    for n in [255, 256, 257] {
        texts.push((format!("{n} parentheses"), shader_returning(&nested("(", "{1, 1, 1, 1}", ")", n))));
        texts.push((format!("{n} negations"), shader_returning(&format!("{}{{1, 1, 1, 1}}", "-".repeat(n)))));
    }
    let (mut taken, mut clean) = (0, 0);
    for (name, text) in &texts {
        let (mut ast, mut diags) = (Ast::default(), Vec::new());
        parse_tree_sitter(rtsl_compiler::FileId(0), text, &mut ast, &mut diags);
        let took = descent_agrees(text).unwrap_or_else(|e| panic!("{name}: {e}"));
        if diags.is_empty() {
            clean += 1;
            assert!(took, "{name}: clean for tree-sitter, refused by the descent parser");
        }
        taken += usize::from(took);
    }
    println!("descent parser: {taken} of {} texts ({clean} clean)", texts.len());
    assert!(clean >= 30 && clean < texts.len(), "{clean} clean of {}: both kinds are tested", texts.len());
}

/// Everything an analysis reports, in a form two analyses compare by:
/// the AST, every diagnostic whole, and the frequency table.
fn analysis_key(a: &Analysis) -> Vec<String> {
    vec![format!("{:?}", a.ast), format!("{:?}", a.diagnostics), format!("{:?}", a.freq)]
}

/// Each text in turn analysed reusing the analysis before it equals a
/// fresh analysis of that text; returns the frequency roots reused.
fn reuse_is_exact(texts: &[String]) -> Result<usize, TestCaseError> {
    let mut reuse = Reuse::default();
    let mut reused = 0;
    let path = Path::new("input.rtsl");
    for text in texts {
        let (loader, options) = (MemoryLoader::default(), Options::default());
        let a = analyze_reusing(path, text.clone(), &loader, &options, Some(&mut reuse));
        let fresh = analyze(path, text.clone(), &loader, &options);
        let (got, want) = (analysis_key(&a), analysis_key(&fresh));
        for (what, (g, w)) in ["AST", "diagnostics", "frequencies"].iter().zip(got.iter().zip(&want)) {
            prop_assert!(g == w, "{what} differ after reuse for {:?}", text);
        }
        reused += reuse.roots_reused();
    }
    Ok(reused)
}

fn analyze_timed(text: &str) -> (Analysis, Duration) {
    let t = Instant::now();
    let a = analyze_str(text);
    (a, t.elapsed())
}

proptest! {
    #![proptest_config(config(256))]

    /// Random edits of corpus files.
    #[test]
    fn mutated_corpus_files(file in 0..CORPUS.len(), edits in prop::collection::vec(mutation(), 1..8)) {
        let text = edited(file, &edits);
        let (a, took) = analyze_timed(&text);
        check_case(&a, took)?;
        split_is_exact(&text)?;
        descent_agrees(&text)?;
    }

    /// Edited corpus files that still check clean compile through every
    /// back end (the assembly ones with their rewrites) without a panic (a
    /// back end may refuse with an error).
    #[test]
    fn mutated_clean_files_compile(file in 0..CORPUS.len(), edits in prop::collection::vec(mutation(), 1..3)) {
        let text = edited(file, &edits);
        let (a, _) = analyze_timed(&text);
        if a.errors() == 0 {
            if let Ok(shader) = a.select_shader(None) {
                let light = rtsl_compiler::lower::LightBinding::default_light();
                if let Ok(p) = a.lower(shader, &[light]) {
                    for target in [rtsl_compiler::backend::Target::Wgsl, rtsl_compiler::backend::Target::Glsl] {
                        let (_, _, plan) = rtsl_compiler::backend::emit(&p, &a.sources, target);
                        let _ = rtsl_compiler::backend::arb::emit_arb(&p, &plan);
                        let _ = rtsl_compiler::backend::nv::emit_nv(&p, &plan);
                    }
                }
            }
        }
    }

    /// Random token soup.
    #[test]
    fn random_token_strings(tokens in prop::collection::vec(fragment(), 0..160), spaced in any::<bool>()) {
        let text = tokens.join(if spaced { " " } else { "" });
        let (a, took) = analyze_timed(&text);
        check_case(&a, took)?;
        split_is_exact(&text)?;
        descent_agrees(&text)?;
    }

    /// Corpus files with a few edits (most break them; some stay clean):
    /// whatever the descent parser takes, tree-sitter lowers the same.
    #[test]
    fn the_descent_parser_agrees_with_tree_sitter(file in 0..CORPUS.len(), edits in prop::collection::vec(mutation(), 1..4)) {
        let text = edited(file, &edits);
        descent_agrees(&text)?;
    }

    /// Random characters.
    #[test]
    fn random_characters(chars in prop::collection::vec(prop::sample::select(CHARS), 0..400)) {
        let text: String = chars.into_iter().collect();
        let (a, took) = analyze_timed(&text);
        check_case(&a, took)?;
        split_is_exact(&text)?;
        descent_agrees(&text)?;
    }

    /// Two random files that may include each other (and themselves, and
    /// a file that does not exist): spans in included files are checked
    /// against those files.
    #[test]
    fn random_files_with_includes(
        a in prop::collection::vec(fragment(), 0..80),
        b in prop::collection::vec(fragment(), 0..80),
    ) {
        let (a, b) = (a.join(" "), b.join(" "));
        let a = format!("#include \"b.rtsl\"\n{a}");
        let loader = MemoryLoader::default().with("a.rtsl", a.clone()).with("b.rtsl", b);
        let t = Instant::now();
        let an = analyze(Path::new("a.rtsl"), a, &loader, &Options::default());
        check_case(&an, t.elapsed())?;
    }
}

proptest! {
    // Each case analyses a 700-line file twice per edit.
    #![proptest_config(config(64))]

    /// The corpus in one file, edited again and again: each analysis that
    /// reuses the one before (parsed items, frequencies of the roots whose
    /// functions did not change) equals a fresh analysis.
    #[test]
    fn edits_analysed_by_reuse_are_exact(edits in prop::collection::vec(mutation(), 1..12)) {
        let mut text: String = corpus().into_iter().map(|(_, t)| t).collect::<Vec<_>>().join("\n");
        let mut texts = vec![text.clone()];
        for m in &edits {
            apply(&mut text, m);
            texts.push(text.clone());
        }
        reuse_is_exact(&texts)?;
    }
}

#[path = "../compiler/benches/support/library.rs"]
mod library;

/// An edit inside one helper of a generated library checks only that
/// helper again and re-infers only the roots that reach it (the shaders
/// calling it, directly or not, and the uncalled helpers above it); every
/// other function and root is taken from the analysis before, and the
/// result is still that of a fresh analysis.
#[test]
fn an_edit_in_one_function_reinfers_only_the_roots_that_reach_it() {
    let before = library::library(400);
    let at = before.find("float3 a = x * 17.0").expect("helper 17");
    let mut after = before.clone();
    after.replace_range(at..at + "float3 a = x * 17.0".len(), "float3 a = x * 17.5");
    let fresh = analyze_str(&after);
    let edited = fresh.ast.fn_ids().find(|&f| fresh.ast.function(f).name.name == "f17").expect("f17");
    let mut called = vec![false; fresh.ast.functions.len()];
    for f in fresh.ast.fn_ids() {
        if fresh.ast.function(f).kind.is_shader() {
            for g in fresh.ast.fn_ids() {
                called[g.0 as usize] |= fresh.sema.reaches(f, g);
            }
        }
    }
    let roots: Vec<_> =
        fresh.ast.fn_ids().filter(|&f| fresh.ast.function(f).kind.is_shader() || !called[f.0 as usize]).collect();
    let reaching = roots.iter().filter(|&&r| fresh.sema.reaches(r, edited)).count();
    assert!(reaching >= 1 && reaching < roots.len(), "{reaching} of {}", roots.len());
    let mut reuse = Reuse::default();
    let (loader, options, path) = (MemoryLoader::default(), Options::default(), Path::new("input.rtsl"));
    analyze_reusing(path, before, &loader, &options, Some(&mut reuse));
    assert_eq!(reuse.roots(), roots.len(), "every root of the library is kept");
    let a = analyze_reusing(path, after, &loader, &options, Some(&mut reuse));
    assert_eq!(reuse.roots_reused(), roots.len() - reaching);
    assert_eq!(reuse.functions_reused(), fresh.ast.functions.len() - 1, "only the edited function is checked again");
    assert_eq!(analysis_key(&a), analysis_key(&fresh));
}

// ---------------------------------------------------------------- nesting

/// `n` levels of `open`, then `inner`, then `n` of `close`.
fn nested(open: &str, inner: &str, close: &str, n: usize) -> String {
    format!("{}{inner}{}", open.repeat(n), close.repeat(n))
}

#[test]
fn ten_thousand_nested_parentheses() {
    let text = shader_returning(&nested("(", "{1, 1, 1, 1}", ")", 10_000));
    let a = check_generated("10 000 nested parentheses", &text, 2.0);
    assert!(has_code(&a, "limit-nesting"), "{:?}", codes(&a));
    // Reported once, not once per level.
    assert_eq!(codes(&a).iter().filter(|&&c| c == "limit-nesting").count(), 1, "{:?}", codes(&a));
}

/// Every kind of nesting, closed and left open at the end of the file.
#[test]
fn deep_nesting_of_every_kind() {
    let n = 10_000;
    let shapes: &[(&str, &str, &str, &str)] = &[
        ("parentheses", "(", "1", ")"),
        ("braces", "{", "1", "}"),
        ("calls", "abs(", "1", ")"),
        ("indexing", "x[", "0", "]"),
        ("negation", "-", "1", ""),
        ("not", "!", "true", ""),
        ("mixed", "({-abs(", "1", ")})"),
    ];
    for &(what, open, inner, close) in shapes {
        let closed = format!("float4 f(float4 x) {{ return {}; }}\n", nested(open, inner, close, n));
        let a = check_generated(&format!("{n} nested {what}"), &closed, 2.0);
        assert!(has_code(&a, "limit-nesting"), "{what}: {:?}", codes(&a));
        // Cut off at the innermost point: nothing is closed.
        let open_only = format!("float4 f(float4 x) {{ return {}", open.repeat(n));
        let a = check_generated(&format!("{n} unclosed {what}"), &open_only, 2.0);
        assert!(a.errors() > 0, "{what} unclosed");
    }
}

#[test]
fn two_hundred_nested_parentheses_are_legal() {
    const { assert!(200 < MAX_NESTING) };
    let text = shader_returning(&nested("(", "{1, 1, 1, 1}", ")", 200));
    let a = check_generated("200 nested parentheses", &text, 2.0);
    assert_eq!(summarize(&a), Vec::<String>::new());
    // Mixed kinds, also under the limit.
    let expr = nested("(-abs(", "{1, 1, 1, 1}", "))", 60);
    let a = check_generated("60 x (-abs(", &shader_returning(&expr), 2.0);
    assert_eq!(summarize(&a), Vec::<String>::new());
}

#[test]
fn three_hundred_nested_brace_constructors() {
    let text = shader_returning(&nested("{", "1", "}", 300));
    let a = check_generated("300 nested braces", &text, 2.0);
    assert!(has_code(&a, "limit-nesting"), "{:?}", codes(&a));
    // Under the limit: a type error (a one-element matrix row list), no crash.
    let text = shader_returning(&nested("{", "1", "}", 200));
    let a = check_generated("200 nested braces", &text, 2.0);
    assert!(a.errors() > 0 && !has_code(&a, "limit-nesting"), "{:?}", codes(&a));
}

#[test]
fn long_operator_chains() {
    // Left-associative chains nest one level per operator.
    let legal = format!("float f(float a) {{ return a{}; }}\n", " + a".repeat(200));
    let a = check_generated("a + a ... (200)", &legal, 2.0);
    assert_eq!(summarize(&a), Vec::<String>::new());
    for (what, op) in [("+", " + a"), ("*", "*a"), ("&&", " && b"), ("mixed", " + a * a - a / a")] {
        let n = 30_000;
        let text =
            format!("float f(float a, bool b) {{ bool c = b{}; return a{}; }}\n", " && b".repeat(n), op.repeat(n));
        let a = check_generated(&format!("{n} x `{what}`"), &text, 10.0);
        assert!(has_code(&a, "limit-nesting"), "{what}: {:?}", codes(&a));
    }
}

// ---------------------------------------------------------------- size

#[test]
fn five_megabyte_file_is_refused() {
    let body = "float f(float x) { return x; }\n";
    let text = body.repeat(5_000_000 / body.len() + 1);
    assert!(text.len() > MAX_FILE_SIZE);
    let a = check_generated("5 MB file", &text, 1.0);
    assert_eq!(codes(&a), vec!["limit-file-size"]);
    // The same file, included.
    let loader = MemoryLoader::default().with("big.rtsl", text);
    let root_text = "#include \"big.rtsl\"\n".to_string();
    let a = within("5 MB include", 1.0, || analyze(Path::new("main.rtsl"), root_text, &loader, &Options::default()));
    assert_spans_ok(&a, "5 MB include");
    assert_eq!(codes(&a), vec!["limit-file-size"]);
}

#[test]
fn file_at_the_size_limit_is_parsed() {
    let head = "float f(float x) { return x; }\n// ";
    let text = format!("{head}{}\n", "x".repeat(MAX_FILE_SIZE - head.len() - 1));
    assert_eq!(text.len(), MAX_FILE_SIZE);
    let a = check_generated("file of exactly MAX_FILE_SIZE", &text, 5.0);
    assert_eq!(summarize(&a), Vec::<String>::new());
    let over = format!("{text} ");
    let a = check_generated("MAX_FILE_SIZE + 1", &over, 1.0);
    assert_eq!(codes(&a), vec!["limit-file-size"]);
}

/// Some 3.5 MB of generated functions, overloads, constants and a shader
/// that calls a few of them: legal, and analysed in bounded time.
#[test]
fn large_legal_file() {
    let mut text = String::from("constant float scale = 2;\n");
    let mut i = 0;
    while text.len() < 3_500_000 {
        text.push_str(&format!(
            "surface float3 g{i}(float3 v, float k) {{\n    float3 w = v * (k + {i}.5) + N;\n    return normalize(w) * scale;\n}}\n\
             float3 g{i}(float3 v) {{ return {{v[0], v[1] * 2, v[2] - {i}}}; }}\n"
        ));
        i += 1;
    }
    text.push_str(
        "surface shader float4 big(float4 uv) {\n    float3 a = g0(rgb(uv), uv[0]) + g1(rgb(uv)) + g7(g3(N), 1);\n    return {a, 1};\n}\n",
    );
    assert!(text.len() < MAX_FILE_SIZE);
    let a = check_generated(&format!("{} bytes, {} functions", text.len(), 2 * i), &text, 60.0);
    assert_eq!(summarize(&a), Vec::<String>::new());
}

#[test]
fn a_one_megabyte_line() {
    // Many statements on one line.
    let mut line = String::from("surface shader float4 s(float4 uv) { float a0 = uv[0];");
    let mut i = 0;
    while line.len() < 1 << 20 {
        line.push_str(&format!(" float a{} = a{i} * 0.5 + 1;", i + 1));
        i += 1;
    }
    line.push_str(&format!(" return {{a{i}, a{i}, a{i}, 1}}; }}\n"));
    let a = check_generated("1 MB line of statements", &line, 60.0);
    assert_eq!(summarize(&a), Vec::<String>::new());
    // A 1 MB comment, a 1 MB number, a 1 MB name (used and undefined), a
    // 1 MB string in an #include.
    let long = "x".repeat(1 << 20);
    let digits = "9".repeat(1 << 20);
    let cases = [
        ("1 MB comment", format!("// {long}\n{}", shader_returning("{1, 1, 1, 1}")), true),
        // Only `literal-overflow`, which must not quote the megabyte.
        ("1 MB number", shader_returning(&format!("{{{digits}.5, 1, 1, 1}}")), true),
        (
            "1 MB name",
            format!(
                "float4 {long}(float4 v) {{ return v; }}\n{}",
                shader_returning(&format!("{long}({{1, 1, 1, 1}})"))
            ),
            true,
        ),
        ("1 MB undefined name", shader_returning(&format!("{{{long}, 1, 1, 1}}")), false),
        ("1 MB undefined function", shader_returning(&format!("{long}()")), false),
        (
            "1 MB misspelled name",
            format!("surface shader float4 s() {{ float {long} = 1; return {{{long}y, 1, 1, 1}}; }}\n"),
            false,
        ),
        ("1 MB include", format!("#include \"{long}\"\n"), false),
        ("1 MB of one bad character", format!("float f() {{ {} }}", "@".repeat(1 << 20)), false),
    ];
    for (what, text, clean) in cases {
        let a = check_generated(what, &text, 10.0);
        if clean {
            let found: Vec<String> = summarize(&a).into_iter().filter(|d| !d.starts_with("literal-overflow")).collect();
            assert_eq!(found, Vec::<String>::new(), "{what}");
            assert!(a.diagnostics.iter().all(|d| d.message.len() < 200), "{what}: messages quote at most a little");
        } else {
            assert!(a.errors() > 0, "{what}");
        }
    }
}

// ---------------------------------------------------------------- includes

fn analyze_in(loader: &MemoryLoader, path: &str) -> Analysis {
    let text = loader.files.iter().find(|(p, _)| p == Path::new(path)).map(|(_, t)| t.clone()).expect("root file");
    let a = within(path, 2.0, || analyze(Path::new(path), text, loader, &Options::default()));
    assert_spans_ok(&a, path);
    a
}

#[test]
fn include_cycles_terminate() {
    let f = |name: &str| format!("float {name}(float x) {{ return x; }}\n");
    let loader = MemoryLoader::default()
        .with("a.rtsl", format!("#include \"b.rtsl\"\n{}", f("fa")))
        .with("b.rtsl", format!("#include \"a.rtsl\"\n{}", f("fb")))
        .with("self.rtsl", format!("#include \"self.rtsl\"\n{}", f("fs")))
        .with("dot.rtsl", format!("#include \"./sub/../dot.rtsl\"\n{}", f("fd")))
        .with("sub/x.rtsl", f("fx"));
    for root in ["a.rtsl", "b.rtsl", "self.rtsl", "dot.rtsl"] {
        let a = analyze_in(&loader, root);
        assert_eq!(codes(&a), vec!["include-cycle"], "{root}: {:?}", summarize(&a));
    }
}

fn include_chain(n: usize) -> MemoryLoader {
    let mut loader = MemoryLoader::default();
    for i in 0..n {
        let text = format!("#include \"f{}.rtsl\"\nfloat g{i}(float x) {{ return x; }}\n", i + 1);
        loader = loader.with(format!("f{i}.rtsl"), text);
    }
    loader.with(format!("f{n}.rtsl"), "float last(float x) { return x; }\n")
}

#[test]
fn forty_deep_include_chain() {
    let a = analyze_in(&include_chain(40), "f0.rtsl");
    assert_eq!(codes(&a), vec!["limit-include-depth"], "{:?}", summarize(&a));
    // Just within the limit: the root plus MAX_INCLUDE_DEPTH - 1 nested files.
    let a = analyze_in(&include_chain(MAX_INCLUDE_DEPTH - 1), "f0.rtsl");
    assert_eq!(summarize(&a), Vec::<String>::new());
    let a = analyze_in(&include_chain(MAX_INCLUDE_DEPTH), "f0.rtsl");
    assert_eq!(codes(&a), vec!["limit-include-depth"]);
}

#[test]
fn wide_and_repeated_includes() {
    // One file included 10 000 times, and 500 distinct files: include-once.
    let mut root = "#include \"one.rtsl\"\n".repeat(10_000);
    let mut loader = MemoryLoader::default().with("one.rtsl", "float one(float x) { return x; }\n");
    for i in 0..500 {
        root.push_str(&format!("#include \"w{i}.rtsl\"\n"));
        loader = loader
            .with(format!("w{i}.rtsl"), format!("#include \"one.rtsl\"\nfloat w{i}(float x) {{ return one(x); }}\n"));
    }
    let loader = loader.with("root.rtsl", root);
    let a = analyze_in(&loader, "root.rtsl");
    assert_eq!(summarize(&a), Vec::<String>::new());
}

// ---------------------------------------------------------------- inlining

/// `f0` .. `f{depth}`, each calling the next `fan` times; a shader calls f0.
fn fan_out(depth: usize, fan: usize) -> String {
    let mut text = format!("float f{depth}(float x) {{ return x * 2; }}\n");
    for i in (0..depth).rev() {
        let calls = vec![format!("f{}(x)", i + 1); fan].join(" + ");
        text.push_str(&format!("float f{i}(float x) {{ return {calls}; }}\n"));
    }
    text.push_str("surface shader float4 s(float4 uv) {\n    float y = f0(uv[0]);\n    return {y, y, y, 1};\n}\n");
    text
}

#[test]
fn deep_call_fan_out_hits_the_inline_limit() {
    // 4^13 leaf calls: far past MAX_INLINE.
    assert!(4usize.pow(13) > MAX_INLINE);
    let a = check_generated("f0..f12, fan-out 4", &fan_out(12, 4), 10.0);
    assert!(has_code(&a, "limit-inline-size"), "{:?}", summarize(&a));
    // Without a shader, every function is still analysed (uncalled).
    let text = fan_out(12, 4);
    let text = &text[..text.find("surface shader").expect("shader")];
    let a = check_generated("f0..f12 uncalled", text, 10.0);
    assert!(has_code(&a, "limit-inline-size"), "{:?}", summarize(&a));
    // Small fan-out stays legal.
    let a = check_generated("f0..f6, fan-out 3", &fan_out(6, 3), 10.0);
    assert_eq!(summarize(&a), Vec::<String>::new());
}

/// Once a limit stops inference, values are unknown: the checks that read
/// them (demotion, stage output, ...) must not report what is not there.
#[test]
fn nothing_is_reported_past_the_inline_limit() {
    let text = fan_out(12, 4);
    let text = &text[..text.find("surface shader").expect("shader")];
    let text = format!(
        "{text}surface shader float4 s(float4 uv, vertex float w) {{\n    float y = f0(uv[0]);\n    \
         vertex float z = uv[1] + w;\n    return {{y, z, z, 1}};\n}}\n\
         deformation shader float4 d(float4 p) {{\n    float y = f0(p[0]);\n    return {{y, y, y, 1}};\n}}\n"
    );
    let a = check_generated("fan-out, then checked declarations", &text, 10.0);
    assert_eq!(codes(&a), vec!["limit-inline-size", "limit-inline-size"], "{:?}", summarize(&a));
}

/// `x0 = x1; x1 = x2; ... xn = uv[0];`: each fixpoint pass moves the
/// frequency one variable back, so passes are quadratic in `n`.
fn backward_assignments(n: usize) -> String {
    let mut t = String::from("surface shader float4 s(float4 uv) {\n");
    for i in 0..=n {
        t.push_str(&format!("    float x{i} = 0;\n"));
    }
    for i in 0..n {
        t.push_str(&format!("    x{i} = x{};\n", i + 1));
    }
    t.push_str(&format!("    x{n} = uv[0];\n    return {{x0, x0, x0, 1}};\n}}\n"));
    t
}

#[test]
fn slow_fixpoints_are_cut_off() {
    let a = check_generated("100 backward assignments", &backward_assignments(100), 5.0);
    assert_eq!(summarize(&a), Vec::<String>::new());
    // 10 000 of them (300 kB) would take some 3 * 10^8 evaluations.
    let a = check_generated("10 000 backward assignments", &backward_assignments(10_000), 20.0);
    assert_eq!(codes(&a), vec!["limit-inline-size"], "{:?}", summarize(&a));
}

/// `c0` .. `c{n}`, each calling the next once inside `parens` parentheses;
/// with a shader calling `c0` if `shader`.
fn call_chain(n: usize, parens: usize, shader: bool) -> String {
    let mut text = format!("float c{n}(float x) {{ return x * 2; }}\n");
    for i in (0..n).rev() {
        let call = nested("(", &format!("c{}(x)", i + 1), ")", parens);
        text.push_str(&format!("float c{i}(float x) {{ return {call} + 1; }}\n"));
    }
    if shader {
        text.push_str("surface shader float4 s(float4 uv) {\n    float y = c0(uv[0]);\n    return {y, y, y, 1};\n}\n");
    }
    text
}

/// Inference inlines calls recursively: a long chain of calls must stop at
/// `limit-inline-size` (once), not overflow the stack.
#[test]
fn long_call_chains() {
    let a = check_generated("call chain of 50", &call_chain(50, 0, true), 5.0);
    assert_eq!(summarize(&a), Vec::<String>::new());
    for n in [100, 2_000] {
        for shader in [true, false] {
            let what = format!("call chain of {n}{}", if shader { "" } else { ", uncalled" });
            let a = check_generated(&what, &call_chain(n, 0, shader), 20.0);
            assert_eq!(codes(&a), vec!["limit-inline-size"], "{what}: {:?}", summarize(&a));
        }
    }
}

/// Deep expressions around calls in a call chain: the stack they take
/// together is bounded too.
#[test]
fn deep_expressions_in_call_chains() {
    let a = check_generated("3 calls in 100 parentheses", &call_chain(3, 100, true), 5.0);
    assert_eq!(summarize(&a), Vec::<String>::new());
    for (n, parens) in [(3, 250), (10, 120), (100, 60), (1_000, 20)] {
        let what = format!("{n} calls in {parens} parentheses");
        let a = check_generated(&what, &call_chain(n, parens, true), 20.0);
        assert_eq!(codes(&a), vec!["limit-inline-size"], "{what}: {:?}", summarize(&a));
    }
}

// ---------------------------------------------------------------- odd text

#[test]
fn nul_bytes_and_replaced_invalid_utf8() {
    for (stem, text) in corpus() {
        // NULs at every statement end.
        let nul = text.replace(";\n", ";\0\n");
        let a = check_generated(&format!("{stem} with NULs"), &nul, 5.0);
        assert!(a.errors() > 0, "{stem}: NULs are not RTSL");
        // Invalid UTF-8 bytes, read lossily (U+FFFD, three bytes each).
        let mut bytes = text.clone().into_bytes();
        for i in (0..bytes.len()).step_by(97) {
            bytes[i] = [0xff, 0xc3, 0x80, 0xe2][i % 4];
        }
        let lossy = String::from_utf8_lossy(&bytes).into_owned();
        let a = check_generated(&format!("{stem} lossy"), &lossy, 5.0);
        assert!(a.errors() > 0, "{stem}: replacement characters are not RTSL");
    }
    let a = check_generated("only NULs", &"\0".repeat(10_000), 2.0);
    assert!(a.errors() > 0);
    let a = check_generated("only U+FFFD", &"\u{fffd}".repeat(10_000), 2.0);
    assert!(a.errors() > 0);
}

#[test]
fn crlf_corpus_is_clean() {
    for (stem, text) in corpus() {
        let crlf = text.replace('\n', "\r\n");
        let a = check_generated(&format!("{stem} CRLF"), &crlf, 5.0);
        assert_eq!(summarize(&a), Vec::<String>::new(), "{stem} with CRLF line ends");
        // Old Mac line ends are whitespace too.
        let cr = text.replace('\n', "\r");
        let a = check_generated(&format!("{stem} CR"), &cr, 5.0);
        assert_spans_ok(&a, stem);
    }
}

/// Thousands of overloads of one name, and calls that match none of them:
/// duplicate detection and the candidate list must not be quadratic.
#[test]
fn many_overloads() {
    // Distinct arithmetic types only: `clampf3` and `float3` overloads clash.
    let ty = ["float", "float2", "float3", "float4", "bool", "matrix3", "matrix4", "texref"];
    let n = 8 * 8 * 8 * 8;
    let mut text = String::new();
    for i in 0..n {
        let (a, b, c, d) = (ty[i % 8], ty[i / 8 % 8], ty[i / 64 % 8], ty[i / 512 % 8]);
        text.push_str(&format!("float f({a} _a, {b} _b, {c} _c, {d} _d) {{ return 1; }}\n"));
    }
    // A repeat of the first: one duplicate.
    text.push_str("float f(float _a, float _b, float _c, float _d) { return 2; }\n");
    text.push_str("surface shader float4 s(float4 uv) {\n    float a = 0;\n");
    for _ in 0..100 {
        text.push_str("    a = a + f(uv, uv, uv, uv, uv);\n");
    }
    text.push_str("    return {a, a, a, 1};\n}\n");
    let a = check_generated(&format!("{n} overloads"), &text, 20.0);
    assert_eq!(codes(&a).iter().filter(|&&c| c == "name-duplicate-function").count(), 1);
    let arity: Vec<_> = a.diagnostics.iter().filter(|d| d.code.as_str() == "type-arity").collect();
    assert_eq!(arity.len(), 100, "{:?}", codes(&a));
    for d in arity {
        let listed: usize = d.notes.iter().map(|n| n.lines().count()).sum();
        assert!(listed < 40, "the candidate list is cut short, not {listed} lines");
    }
}

/// "Did you mean" ranks every visible name: it is given to the first
/// undefined names of a file only, so thousands of them stay fast.
#[test]
fn suggestions_are_bounded_per_file() {
    let mut src = String::from("surface shader float4 s(float4 uv) {\n    float e0 = 1;\n");
    for i in 1..=20_000 {
        src.push_str(&format!("    float e{i} = e{}x;\n", i - 1));
    }
    src.push_str("    return uv;\n}\n");
    let start = std::time::Instant::now();
    let a = analyze_str(&src);
    let took = start.elapsed();
    let undefined: Vec<_> = a.diagnostics.iter().filter(|d| d.code == Code::NameUndefined).collect();
    assert_eq!(undefined.len(), 20_000);
    let suggested = undefined.iter().filter(|d| !d.fixes.is_empty()).count();
    assert_eq!(suggested, rtsl_compiler::check::sema::MAX_SUGGESTED, "`e1x` is one edit from `e1`");
    let noted = undefined.iter().filter(|d| d.notes.iter().any(|n| n.contains("no suggestions past"))).count();
    assert_eq!(noted, 1);
    assert!(took.as_secs() < 20, "20 000 undefined names took {took:?}");
}

/// Did-you-mean suggestions stop after a file's allowance: functions
/// taken from the analysis before spend it as checking them would.
#[test]
fn reuse_spends_the_suggestion_allowance_as_checking_does() {
    let mut text = String::new();
    for i in 0..60 {
        text.push_str(&format!("float g{i}(float x) {{\n    float y = x + valuex{i} + valuey{i} + valuez{i} + valuew{i};\n    return y;\n}}\n"));
    }
    let mut texts = vec![text.clone()];
    for at in ["valuex3 ", "valuey40 ", "valuex59 "] {
        let i = text.find(at).expect("name");
        text.replace_range(i..i + at.len(), "vluex ");
        texts.push(text.clone());
    }
    let reused = reuse_is_exact(&texts).map_err(|e| e.to_string()).unwrap();
    assert!(reused > 0);
}
