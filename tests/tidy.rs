//! Mirrors of the built-in and predefined-variable tables kept in step:
//! the editors' highlight query and the language reference list the same
//! names (and, for built-ins, the same signatures and docs) as the tables in
//! `compiler/ir`. A row added to a table fails here until its mirrors follow.
//! (Completion and hover read the tables directly; `docs/numerics.md` is
//! checked by the interpreter's tests, `docs/lsp-extensions.md` by the
//! server's.)

use std::collections::BTreeSet;

use rtsl_compiler::ir::builtin::{FreqRule, BUILTINS};
use rtsl_compiler::ir::predefined::PREDEFINED;

fn read(rel: &str) -> String {
    std::fs::read_to_string(rtsl_tests::root().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// The quoted names of every `(#PREDICATE @CAPTURE "a" "b" …)` in a query.
fn predicate_names(query: &str, predicate: &str, capture: &str) -> Vec<BTreeSet<String>> {
    let head = format!("(#{predicate} @{capture}");
    let mut out = Vec::new();
    let mut rest = query;
    while let Some(at) = rest.find(&head) {
        let body = &rest[at + head.len()..];
        let end = body.find(')').unwrap_or(body.len());
        out.push(body[..end].split('"').skip(1).step_by(2).map(str::to_string).collect());
        rest = &body[end..];
    }
    out
}

#[test]
fn highlight_query_names_every_builtin_and_predefined_variable() {
    let query = tree_sitter_rtsl::HIGHLIGHTS_QUERY;
    let builtins: BTreeSet<String> = BUILTINS.iter().map(|b| b.name.to_string()).collect();
    // `__name` variables are matched by a pattern; the others are listed.
    let lighting: BTreeSet<String> =
        PREDEFINED.iter().filter(|p| !p.id.is_api_input()).map(|p| p.name.to_string()).collect();
    assert!(PREDEFINED.iter().filter(|p| p.id.is_api_input()).all(|p| p.name.starts_with("__")));
    for (predicate, capture, want) in [
        ("any-of?", "function.builtin", &builtins),
        ("not-any-of?", "function.call", &builtins),
        ("any-of?", "variable.builtin", &lighting),
        ("not-any-of?", "variable", &lighting),
    ] {
        let lists = predicate_names(query, predicate, capture);
        assert!(!lists.is_empty(), "highlights.scm has no `#{predicate} @{capture}` list");
        for got in lists {
            let missing: Vec<_> = want.difference(&got).collect();
            let extra: Vec<_> = got.difference(want).collect();
            assert!(
                missing.is_empty() && extra.is_empty(),
                "grammar/queries/highlights.scm `#{predicate} @{capture}`: missing {missing:?}, unknown {extra:?}"
            );
        }
    }
}

/// The cells of the markdown table whose header row starts with `header`.
fn table(doc: &str, header: &str) -> Vec<Vec<String>> {
    let start = doc.find(header).unwrap_or_else(|| panic!("no table headed {header:?}"));
    doc[start..]
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            // Split on `|` that is not escaped as `\|`.
            let l = l.replace("\\|", "\u{1}");
            l.trim_matches('|').split('|').map(|c| c.trim().replace('\u{1}', "|")).collect()
        })
        .collect()
}

/// `` `a`, `b` `` → [a, b]; `` `x0` … `x7` `` → x0..x7.
fn names(cell: &str) -> Vec<String> {
    let quoted: Vec<&str> = cell.split('`').skip(1).step_by(2).collect();
    if let ([first, last], true) = (quoted.as_slice(), cell.contains('…')) {
        let stem = first.trim_end_matches(|c: char| c.is_ascii_digit());
        let (a, b): (u32, u32) = (first[stem.len()..].parse().unwrap(), last[stem.len()..].parse().unwrap());
        return (a..=b).map(|i| format!("{stem}{i}")).collect();
    }
    quoted.into_iter().map(str::to_string).collect()
}

#[test]
fn language_reference_lists_every_builtin_with_its_signatures_and_doc() {
    let doc = read("docs/language.md");
    let rows = table(&doc, "| built-in | signatures | frequency | doc |");
    let listed: Vec<String> = rows.iter().map(|r| names(&r[0]).join(",")).collect();
    let table: Vec<String> = BUILTINS.iter().map(|b| b.name.to_string()).collect();
    assert_eq!(listed, table, "docs/language.md: the built-in table's rows, in the table's order");
    for (row, b) in rows.iter().zip(BUILTINS) {
        let sigs: Vec<String> = b.sigs.iter().map(|s| format!("`{s}`")).collect();
        assert_eq!(row[1], sigs.join(", "), "docs/language.md: signatures of `{}`", b.name);
        assert_eq!(row[3], b.doc, "docs/language.md: doc of `{}`", b.name);
        let freq_ok = match b.freq {
            FreqRule::Fragment => row[2] == "fragment",
            FreqRule::Join => row[2].starts_with("join"),
            FreqRule::Integrate => row[2].contains("not perlight"),
        };
        assert!(freq_ok, "docs/language.md: frequency of `{}` is {:?}, the row says {:?}", b.name, b.freq, row[2]);
    }
}

#[test]
fn language_reference_lists_every_predefined_variable_with_its_type_and_level() {
    let doc = read("docs/language.md");
    let rows = table(&doc, "| name | type | level | perlight | contexts | doc |");
    let mut seen = BTreeSet::new();
    for row in &rows {
        for name in names(&row[0]) {
            let Some((_, p)) = rtsl_compiler::ir::predefined::lookup(&name) else {
                panic!("docs/language.md lists `{name}`, which is not a predefined variable");
            };
            assert_eq!(row[1], p.ty.name(), "docs/language.md: type of `{name}`");
            // `Cl` takes the bound light's frequency (a sentence, not a level).
            if !p.is_light_color() {
                assert_eq!(row[2], p.level.as_str(), "docs/language.md: level of `{name}`");
            }
            assert_eq!(p.perlight, !row[3].is_empty(), "docs/language.md: perlight of `{name}`");
            seen.insert(name);
        }
    }
    let all: BTreeSet<String> = PREDEFINED.iter().map(|p| p.name.to_string()).collect();
    let missing: Vec<_> = all.difference(&seen).collect();
    assert!(missing.is_empty(), "docs/language.md does not list {missing:?}");
}

/// The names in the `[dependencies]` table of a crate's manifest.
fn dependencies(manifest: &str) -> Vec<String> {
    let text = read(manifest);
    let Some(start) = text.find("\n[dependencies]\n") else { return Vec::new() };
    text[start + "\n[dependencies]\n".len()..]
        .lines()
        .take_while(|l| !l.starts_with('['))
        .filter(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .map(|l| l.split(['=', '.']).next().unwrap_or("").trim().to_string())
        .collect()
}

/// The layering ARCHITECTURE.md describes, held by the manifests: the IR
/// depends on nothing; the back ends on the IR, serialisation and a hasher only;
/// only the language server speaks the protocol; only the window has egui.
#[test]
fn crates_keep_their_layers() {
    assert_eq!(dependencies("compiler/ir/Cargo.toml"), Vec::<String>::new(), "rtsl-ir depends on nothing");
    let backend = dependencies("compiler/backend/Cargo.toml");
    assert_eq!(backend, ["rtsl-ir", "rustc-hash", "serde", "serde_json", "toml"], "rtsl-backend's dependencies");
    for manifest in ["compiler/Cargo.toml", "cli/Cargo.toml", "grammar/Cargo.toml"] {
        let deps = dependencies(manifest);
        assert!(!deps.iter().any(|d| d.starts_with("lsp-")), "{manifest}: only lsp/ speaks the protocol ({deps:?})");
    }
    let lsp = dependencies("lsp/Cargo.toml");
    assert!(!lsp.iter().any(|d| d.starts_with("tree-sitter")), "lsp/ reparses through the compiler's handle");
    // The renderer builds without a windowing toolkit; only window/ has one.
    for manifest in ["preview/Cargo.toml", "compiler/Cargo.toml", "lsp/Cargo.toml"] {
        let deps = dependencies(manifest);
        assert!(
            !deps.iter().any(|d| d.starts_with("egui") || d == "eframe"),
            "{manifest}: only window/ has egui ({deps:?})"
        );
    }
    assert!(dependencies("window/Cargo.toml").contains(&"eframe".to_string()));
}

#[test]
fn language_reference_lists_every_diagnostic_code() {
    let doc = read("docs/language.md");
    let rows = table(&doc, "| code | sev. | rule (section) |");
    let listed: BTreeSet<String> = rows.iter().flat_map(|r| names(&r[0])).collect();
    for &code in rtsl_compiler::Code::ALL {
        assert!(listed.contains(code.as_str()), "docs/language.md's code table has no row for `{code}`");
        let row = rows.iter().find(|r| names(&r[0]) == [code.as_str()]).unwrap();
        let severity = match code.severity() {
            rtsl_compiler::Severity::Error => "error",
            rtsl_compiler::Severity::Warning => "warning",
        };
        assert_eq!(row[1], severity, "docs/language.md: severity of `{code}`");
    }
    let known: BTreeSet<&str> = rtsl_compiler::Code::ALL.iter().map(|c| c.as_str()).collect();
    let unknown: Vec<_> = listed.iter().filter(|c| !known.contains(c.as_str())).collect();
    assert!(unknown.is_empty(), "docs/language.md lists unknown codes {unknown:?}");
}
