//! The formatter (`rtsl fmt`) on every shader of the repository: it is
//! idempotent, keeps every token and comment, keeps the diagnostics, and
//! does not depend on the whitespace it is given.

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use rtsl_compiler::format::format;
use rtsl_compiler::{analyze, Options};
use rtsl_tests::{root, RepoLoader, CORPUS};

/// Every `.rtsl` file of the examples, the test fixtures and the grammar's
/// highlight tests, relative to the repository root.
fn shader_files() -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut dirs: Vec<PathBuf> = ["examples", "tests/fixtures", "grammar/test/highlight"].map(PathBuf::from).to_vec();
    while let Some(dir) = dirs.pop() {
        for entry in std::fs::read_dir(root().join(&dir)).unwrap() {
            let entry = entry.unwrap();
            let rel = dir.join(entry.file_name());
            if entry.file_type().unwrap().is_dir() {
                dirs.push(rel);
            } else if rel.extension().is_some_and(|e| e == "rtsl") {
                out.push(rel);
            }
        }
    }
    out.sort();
    assert!(out.len() >= 20, "found only {out:?}");
    out
}

fn read(rel: &Path) -> String {
    std::fs::read_to_string(root().join(rel)).unwrap_or_else(|e| panic!("{}: {e}", rel.display()))
}

fn parse(text: &str) -> tree_sitter::Tree {
    let mut parser = tree_sitter::Parser::new();
    parser.set_language(&tree_sitter_rtsl::LANGUAGE.into()).unwrap();
    parser.parse(text, None).unwrap()
}

/// A token of the CST: its kind, text and byte range. Directives count as
/// one token (they are kept as written).
struct Leaf {
    kind: String,
    text: String,
    start: usize,
    end: usize,
}

fn leaves(text: &str) -> Vec<Leaf> {
    let tree = parse(text);
    assert!(!tree.root_node().has_error());
    let mut out = Vec::new();
    let mut cursor = tree.walk();
    'walk: loop {
        let n = cursor.node();
        let whole = n.kind().ends_with("directive");
        if whole || (n.child_count() == 0 && n.kind() != "source_file") {
            let range = n.byte_range();
            out.push(Leaf {
                kind: n.kind().to_string(),
                text: text[range.clone()].to_string(),
                start: range.start,
                end: range.end,
            });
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

/// The token sequence with whitespace ignored: comments are compared word
/// by word (the formatter re-indents them), directives line by line.
fn token_sequence(text: &str) -> Vec<(String, String)> {
    leaves(text)
        .into_iter()
        .map(|l| {
            let t = match l.kind.as_str() {
                "comment" => l.text.split_whitespace().collect::<Vec<_>>().join(" "),
                // Kept as written, but for trailing blanks.
                k if k.ends_with("directive") => l.text.lines().map(str::trim_end).collect::<Vec<_>>().join("\n"),
                _ => l.text,
            };
            (l.kind, t)
        })
        .collect()
}

fn codes(rel: &Path, text: String) -> Vec<&'static str> {
    let a = analyze(rel, text, &RepoLoader, &Options::default());
    a.diagnostics.iter().map(|d| d.code.as_str()).collect()
}

#[test]
fn every_shader_formats_idempotently_with_the_same_tokens() {
    for rel in shader_files() {
        let text = read(&rel);
        let name = rel.display();
        if parse(&text).root_node().has_error() {
            assert!(format(&text).is_err(), "{name}: has syntax errors, yet formatted");
            continue;
        }
        let once = format(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(format(&once).as_ref(), Ok(&once), "{name}: not idempotent");
        assert_eq!(token_sequence(&once), token_sequence(&text), "{name}: tokens changed");
        assert!(once.ends_with('\n') && !once.ends_with("\n\n"), "{name}: one trailing newline");
        for (i, line) in once.lines().enumerate() {
            assert_eq!(line.trim_end(), line, "{name}:{}: trailing whitespace", i + 1);
        }
        assert!(!once.contains("\n\n\n"), "{name}: two blank lines in a row");
    }
}

#[test]
fn formatting_keeps_the_diagnostics() {
    for rel in shader_files() {
        let text = read(&rel);
        let Ok(formatted) = format(&text) else { continue };
        assert_eq!(codes(&rel, formatted), codes(&rel, text), "{}", rel.display());
    }
}

#[test]
fn corpus_shaders_as_formatted() {
    for stem in CORPUS {
        let out = format(&read(Path::new(&format!("examples/{stem}.rtsl")))).unwrap();
        insta::assert_snapshot!(format!("format_{stem}"), out);
    }
}

#[test]
fn messy_input() {
    let messy = r#"
#include   "lib.rtsl"   // the library


// Constants
constant float  K=2;constant float3 up = { 0,1 , 0, } ;
surface   float4
  shade ( float4 uv ,primitive  group matrix4 m ) // light function
{
      float3 n = normalize( rgb( m*uv ) ) ;   /* normal */



  float d=dot(n,up)*K+-1/( 2-K );
  /* dim */ d = select( d<0||!(d>=1) , 0 , d ) ;
    return { n*d ,
             1 };  // done
}
float abs(float x){return(select(x < 0, -x, x));}
"#;
    let out = format(messy).unwrap();
    assert_eq!(format(&out).unwrap(), out);
    insta::assert_snapshot!("format_messy", out);
}

// ---------------------------------------------------------------- property

fn config(cases: u32) -> ProptestConfig {
    let mut c = ProptestConfig::default();
    if std::env::var_os("PROPTEST_CASES").is_none() {
        c.cases = cases;
    }
    if c.rng_seed == RngSeed::Random {
        c.rng_seed = RngSeed::Fixed(0x666d_7421);
    }
    c
}

/// A small deterministic generator, so that one `u64` describes a whole
/// perturbation.
struct Rng(u64);

impl Rng {
    fn below(&mut self, n: u64) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0 % n
    }
    /// Blanks and tabs, `min..=3` of them.
    fn blanks(&mut self, min: u64, out: &mut String) {
        for _ in 0..min + self.below(4 - min) {
            out.push(if self.below(3) == 0 { '\t' } else { ' ' });
        }
    }
    /// `lines` line breaks (LF or CRLF) with random blanks around them;
    /// never empty when `nonempty`.
    fn gap(&mut self, lines: usize, nonempty: bool) -> String {
        let mut s = String::new();
        for _ in 0..lines {
            self.blanks(0, &mut s);
            s.push_str(if self.below(2) == 0 { "\r\n" } else { "\n" });
        }
        self.blanks(u64::from(nonempty && lines == 0), &mut s);
        s
    }
}

/// The text with the whitespace between tokens replaced at random, keeping
/// what the formatter reads from it: whether a comment has a line break
/// before or after it, and where the blank lines are.
fn perturb(text: &str, seed: u64) -> String {
    let leaves = leaves(text);
    let mut rng = Rng(seed | 1);
    let mut out = String::new();
    let mut prev_end = 0;
    let mut prev_comment = true;
    let mut prev_text = String::new();
    for leaf in &leaves {
        let gap = &text[prev_end..leaf.start];
        let breaks = gap.matches('\n').count();
        let comment = leaf.kind == "comment";
        if comment && leaf.text.contains('\n') {
            // A multi-line comment is re-indented by how far it moves.
            out.push_str(gap);
        } else {
            // An author's break inside a list is kept by the formatter.
            let in_list = matches!(prev_text.as_str(), "," | "(" | "{") || matches!(leaf.text.as_str(), ")" | "}");
            let lines = match breaks {
                0 | 1 if in_list => breaks,
                0 | 1 if !prev_comment && !comment => rng.below(2) as usize,
                0 | 1 => breaks,
                _ => 2 + rng.below(3) as usize,
            };
            out.push_str(&rng.gap(lines, !gap.is_empty()));
        }
        out.push_str(&leaf.text);
        prev_end = leaf.end;
        prev_comment = comment;
        prev_text = leaf.text.clone();
    }
    let lines = rng.below(3) as usize;
    out.push_str(&rng.gap(lines, false));
    out
}

/// The text with comments and line breaks inserted between random tokens.
fn add_comments(text: &str, seed: u64) -> String {
    const EXTRAS: &[&str] = &[
        "// line\n",
        "/* block */",
        "\n/* own line */\n",
        "/* two\n     lines */",
        "\n\n",
        "\n",
        "\t/**/",
        "\n// own\n\n",
    ];
    let mut rng = Rng(seed | 1);
    let mut out = String::new();
    let mut prev_end = 0;
    for leaf in leaves(text) {
        out.push_str(&text[prev_end..leaf.start]);
        if rng.below(4) == 0 {
            out.push(' ');
            out.push_str(EXTRAS[rng.below(EXTRAS.len() as u64) as usize]);
            out.push(' ');
        }
        out.push_str(&leaf.text);
        prev_end = leaf.end;
    }
    out.push_str(&text[prev_end..]);
    out
}

proptest! {
    #![proptest_config(config(64))]

    /// Comments anywhere in any shader of the repository survive, in order,
    /// and formatting stays idempotent.
    #[test]
    fn comments_anywhere(file in prop::sample::select(shader_files()), seed in any::<u64>()) {
        let text = add_comments(&read(&file), seed);
        let once = format(&text).map_err(|e| TestCaseError::fail(format!("{e}:\n{text}")))?;
        let twice = format(&once);
        prop_assert_eq!(twice.as_ref(), Ok(&once), "input:\n{}", text);
        prop_assert_eq!(token_sequence(&once), token_sequence(&text));
        prop_assert!(once.lines().all(|l| l.trim_end() == l), "trailing whitespace:\n{}", once);
    }

    /// Whitespace-perturbed corpus shaders format to what the originals do.
    #[test]
    fn whitespace_does_not_matter(file in 0..CORPUS.len(), seed in any::<u64>()) {
        let text = read(Path::new(&format!("examples/{}.rtsl", CORPUS[file])));
        let perturbed = perturb(&text, seed);
        prop_assert_eq!(format(&perturbed), format(&text), "perturbed:\n{}", perturbed);
    }
}
