//! End-to-end tests of the `rtsl` binary: exit codes, directory walking,
//! and every output format, checked against the real executable.
//!
//! This lives in the `rtsl` package (not `tests/`) because Cargo sets
//! `CARGO_BIN_EXE_rtsl` only for the integration tests of the package that
//! owns the binary. Fixtures are shared with the cross-crate tests, under
//! `tests/fixtures/`; the binary runs in the repository root so that paths
//! in its output are relative (`examples/flame.rtsl`).

use std::collections::{BTreeSet, HashSet};
use std::path::{Path, PathBuf};
use std::process::Command;

use rtsl_compiler::codes::Code;
use rtsl_compiler::Severity;
use serde_json::Value;

// ---------------------------------------------------------------- helpers

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("cli/ has a parent").to_path_buf()
}

/// Runs `rtsl ARGS` in `dir`.
fn rtsl_in(dir: &Path, args: &[&str]) -> Run {
    support::run(dir, args, "")
}

/// Runs `rtsl ARGS` in the repository root.
fn rtsl(args: &[&str]) -> Run {
    rtsl_in(&repo_root(), args)
}

fn json(run: &Run) -> Value {
    serde_json::from_str(&run.stdout).unwrap_or_else(|e| panic!("stdout is not JSON ({e}):\n{run:?}"))
}

#[path = "support/cli.rs"]
mod support;
use support::{write, Run};

fn scratch(name: &str) -> PathBuf {
    support::scratch("cli", name)
}

/// The `.rtsl` files under `examples/` (the scenes' own shaders too),
/// relative to the root, sorted as `rtsl check` walks them.
fn examples() -> Vec<String> {
    fn walk(dir: &Path, rel: &str, out: &mut Vec<String>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let e = e.unwrap();
            let name = e.file_name().to_string_lossy().into_owned();
            if e.path().is_dir() {
                walk(&e.path(), &format!("{rel}/{name}"), out);
            } else if name.ends_with(".rtsl") {
                out.push(format!("{rel}/{name}"));
            }
        }
    }
    let mut v = Vec::new();
    walk(&repo_root().join("examples"), "examples", &mut v);
    v.sort_by(|a, b| Path::new(a).cmp(Path::new(b)));
    assert!(!v.is_empty(), "no examples found");
    v
}

/// The flame's documented hazards (docs/language.md, Hazards): its
/// `1.0/sqrt(v)` at v = 0 and the clamp that meets the NaN it makes.
const FLAME_WARNINGS: u64 = 2;

/// The examples without the flame: no diagnostic at any severity.
fn clean_examples() -> Vec<String> {
    examples().into_iter().filter(|f| f != "examples/flame.rtsl").collect()
}

/// `rtsl check` with `flags` over the clean examples.
fn check_clean(flags: &[&str]) -> Run {
    let files = clean_examples();
    let mut args = vec!["check"];
    args.extend(flags);
    args.extend(files.iter().map(String::as_str));
    rtsl(&args)
}

fn plural(n: u64, word: &str) -> String {
    if n == 1 {
        format!("{n} {word}")
    } else {
        format!("{n} {word}s")
    }
}

fn summary_line(files: u64, errors: u64, warnings: u64) -> String {
    format!("checked {}: {}, {}", plural(files, "file"), plural(errors, "error"), plural(warnings, "warning"))
}

fn last_line(s: &str) -> &str {
    s.lines().last().unwrap_or("")
}

fn as_u64(v: &Value, what: &str) -> u64 {
    v.as_u64().unwrap_or_else(|| panic!("{what} is not a non-negative integer: {v}"))
}

fn as_str<'a>(v: &'a Value, what: &str) -> &'a str {
    v.as_str().unwrap_or_else(|| panic!("{what} is not a string: {v}"))
}

fn as_array<'a>(v: &'a Value, what: &str) -> &'a Vec<Value> {
    v.as_array().unwrap_or_else(|| panic!("{what} is not an array: {v}"))
}

/// Decodes `%XX` escapes.
fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            let hex = std::str::from_utf8(&b[i + 1..i + 3]).unwrap();
            out.push(u8::from_str_radix(hex, 16).unwrap_or_else(|_| panic!("bad escape %{hex} in {s}")));
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).unwrap()
}

// ------------------------------------------------------------- exit codes

#[test]
fn clean_directory_exits_0_with_summary() {
    let run = rtsl(&["check", "examples"]);
    assert_eq!(run.code, 0, "{run:?}");
    assert!(run.stdout.trim_end().ends_with(&summary_line(examples().len() as u64, 0, FLAME_WARNINGS)), "{run:?}");
    assert!(run.stderr.is_empty(), "{run:?}");
    let clean = check_clean(&[]);
    assert_eq!(clean.stdout.trim_end(), summary_line(clean_examples().len() as u64, 0, 0), "{clean:?}");
}

#[test]
fn errors_exit_1_and_summary_matches_json() {
    let human = rtsl(&["check", "tests/fixtures/printed"]);
    assert_eq!(human.code, 1, "{human:?}");
    let j = rtsl(&["check", "--format", "json", "tests/fixtures/printed"]);
    assert_eq!(j.code, 1, "{j:?}");
    let v = json(&j);
    let s = &v["summary"];
    let (files, errors, warnings) =
        (as_u64(&s["files"], "files"), as_u64(&s["errors"], "errors"), as_u64(&s["warnings"], "warnings"));
    assert_eq!(files, 2);
    assert!(errors >= 1, "the printed listings have known errors: {v}");
    assert_eq!(last_line(&human.stdout), summary_line(files, errors, warnings));
    // The known misprints: `ledgedensity` (flame) and `C1` (volume).
    let codes: Vec<&str> =
        as_array(&v["diagnostics"], "diagnostics").iter().map(|d| as_str(&d["code"], "code")).collect();
    assert!(codes.iter().all(|c| *c == "name-undefined"), "{codes:?}");
    assert!(human.stdout.contains("did you mean `edgedensity`?"), "{human:?}");
    assert!(human.stdout.contains("did you mean `Cl`?"), "{human:?}");
}

#[test]
fn singular_summary() {
    let run = rtsl(&["check", "tests/fixtures/cli/one_each.rtsl"]);
    assert_eq!(run.code, 1, "{run:?}");
    assert_eq!(last_line(&run.stdout), "checked 1 file: 1 error, 1 warning");
}

#[test]
fn nonexistent_path_exits_2() {
    let run = rtsl(&["check", "examples", "no/such/dir.rtsl"]);
    assert_eq!(run.code, 2, "{run:?}");
    assert!(run.stderr.contains("no/such/dir.rtsl"), "{run:?}");
    assert!(run.stdout.is_empty(), "nothing is checked on a usage error: {run:?}");
}

#[test]
fn usage_errors_exit_2() {
    for args in [
        &["check", "--no-such-flag", "examples"][..],
        &["check", "--format", "xml", "examples"],
        &["check"],
        &["no-such-command"],
        &["check", "--explain"],
    ] {
        let run = rtsl(args);
        assert_eq!(run.code, 2, "{args:?}: {run:?}");
        assert!(!run.stderr.is_empty(), "{args:?}: {run:?}");
        assert!(run.stdout.is_empty(), "{args:?}: {run:?}");
    }
}

#[test]
fn deny_warnings_flips_warning_only_file() {
    let file = "tests/fixtures/cli/warnings_only.rtsl";
    let v = json(&rtsl(&["check", "--format", "json", file]));
    assert_eq!(v["summary"]["errors"], 0);
    let warnings = as_u64(&v["summary"]["warnings"], "warnings");
    assert!(warnings >= 1, "{v}");

    let plain = rtsl(&["check", file]);
    assert_eq!(plain.code, 0, "{plain:?}");
    assert_eq!(last_line(&plain.stdout), summary_line(1, 0, warnings));
    for format in ["human", "json", "sarif", "github"] {
        let denied = rtsl(&["check", "--deny-warnings", "--format", format, file]);
        assert_eq!(denied.code, 1, "{format}: {denied:?}");
    }
    // No warnings, nothing to deny; the flame's documented hazards are denied.
    let clean = check_clean(&["--deny-warnings"]);
    assert_eq!(clean.code, 0, "{clean:?}");
    assert_eq!(rtsl(&["check", "--deny-warnings", "examples"]).code, 1);
}

// --------------------------------------------------------- directory walk

#[test]
fn directory_walk_finds_nested_rtsl_only() {
    let dir = scratch("walk");
    let good = "surface shader float4 s (fragment float4 c) { return c; }\n";
    let bad = "surface shader float4 s () { return nope; }\n";
    write(&dir.join("top.rtsl"), good);
    write(&dir.join("a/b/c/deep.rtsl"), good);
    write(&dir.join("a/sibling.rtsl"), good);
    // Not checked: other extensions, hidden files and directories. They
    // hold errors, so including any of them would change the exit status.
    write(&dir.join("notes.txt"), bad);
    write(&dir.join("a/old.rtsl.bak"), bad);
    write(&dir.join("a/rtsl"), bad);
    write(&dir.join(".hidden/skip.rtsl"), bad);
    write(&dir.join("a/.git/skip.rtsl"), bad);
    write(&dir.join("a/.dotfile.rtsl"), bad);
    #[cfg(unix)]
    {
        // A link back up the tree must not loop or duplicate files.
        std::os::unix::fs::symlink("..", dir.join("a/b/up")).unwrap();
    }

    let run = rtsl_in(&dir, &["check", "--format", "json", "."]);
    assert_eq!(run.code, 0, "{run:?}");
    let v = json(&run);
    let files: Vec<String> =
        as_array(&v["files"], "files").iter().map(|f| as_str(f, "file").replace('\\', "/")).collect();
    assert_eq!(files, ["./a/b/c/deep.rtsl", "./a/sibling.rtsl", "./top.rtsl"], "sorted, nested, nothing else");
    assert_eq!(v["summary"]["files"], 3);

    let human = rtsl_in(&dir, &["check", "."]);
    assert_eq!(human.code, 0, "{human:?}");
    assert_eq!(human.stdout.trim_end(), summary_line(3, 0, 0));

    // A file named explicitly is checked whatever its extension.
    let named = rtsl_in(&dir, &["check", "notes.txt"]);
    assert_eq!(named.code, 1, "{named:?}");
}

#[test]
fn empty_directory_is_clean() {
    let dir = scratch("empty");
    let run = rtsl_in(&dir, &["check", "."]);
    assert_eq!(run.code, 0, "{run:?}");
    assert_eq!(run.stdout.trim_end(), summary_line(0, 0, 0));
}

// ------------------------------------------------------------------ human

#[test]
fn no_colour_when_stdout_is_not_a_terminal() {
    let run = rtsl(&["check", "tests/fixtures/printed", "tests/fixtures/cli/warnings_only.rtsl"]);
    assert_eq!(run.code, 1);
    assert!(run.stdout.contains("error[name-undefined]"), "{run:?}");
    assert!(run.stdout.contains("warning[unused-variable]"), "{run:?}");
    assert!(!run.stdout.contains('\u{1b}'), "ANSI escape in piped output: {run:?}");
    assert!(!run.stderr.contains('\u{1b}'), "{run:?}");
}

/// The other half: on a terminal the same output is coloured. Needs
/// util-linux `script` to provide a pseudo-terminal; skipped without it.
#[cfg(target_os = "linux")]
#[test]
fn colour_on_a_terminal() {
    let bin = env!("CARGO_BIN_EXE_rtsl");
    let cmd = format!("'{bin}' check tests/fixtures/printed");
    let Ok(out) = Command::new("script").args(["-qec", &cmd, "/dev/null"]).current_dir(repo_root()).output() else {
        eprintln!("skipped: no `script`");
        return;
    };
    let text = String::from_utf8_lossy(&out.stdout);
    if !text.contains("name-undefined") {
        eprintln!("skipped: `script` did not run the command: {text}");
        return;
    }
    assert!(text.contains('\u{1b}'), "no colour on a terminal: {text}");
}

// ------------------------------------------------------------------- JSON

fn check_position(v: &Value, what: &str) -> (u64, u64) {
    let line = as_u64(&v["line"], &format!("{what}.line"));
    let column = as_u64(&v["column"], &format!("{what}.column"));
    assert!(line >= 1 && column >= 1, "{what}: positions are 1-based: {v}");
    (line, column)
}

/// A `span` object: file, start/end positions, byte offsets, consistent
/// with the file's text.
fn check_span(v: &Value, what: &str) {
    let file = as_str(&v["file"], &format!("{what}.file"));
    let start = check_position(&v["start"], &format!("{what}.start"));
    let end = check_position(&v["end"], &format!("{what}.end"));
    assert!(start <= end, "{what}: start after end: {v}");
    let b0 = as_u64(&v["byte_start"], "byte_start") as usize;
    let b1 = as_u64(&v["byte_end"], "byte_end") as usize;
    assert!(b0 <= b1, "{v}");
    let text = std::fs::read_to_string(repo_root().join(file)).unwrap();
    assert!(b1 <= text.len(), "{what}: byte_end past the end of {file}: {v}");
    // line/column (characters) agree with the byte offset.
    let before = &text[..b0];
    let line = before.matches('\n').count() as u64 + 1;
    let column = before.rsplit('\n').next().unwrap().chars().count() as u64 + 1;
    assert_eq!((line, column), start, "{what}: line/column disagree with byte_start: {v}");
}

#[test]
fn json_diagnostics_schema() {
    let paths = [
        "tests/fixtures/printed",
        "tests/fixtures/cli/demotion.rtsl",
        "tests/fixtures/cli/warnings_only.rtsl",
        "tests/fixtures/cli/one_each.rtsl",
    ];
    let run = rtsl(&[&["check", "--format", "json"][..], &paths].concat());
    assert_eq!(run.code, 1, "{run:?}");
    assert!(run.stderr.is_empty(), "{run:?}");
    let v = json(&run);
    assert_eq!(v["schema"], "rtsl.diagnostics/1");
    let files = as_array(&v["files"], "files");
    assert_eq!(files.len(), 5);
    assert!(files.iter().all(|f| f.as_str().is_some_and(|f| f.ends_with(".rtsl"))), "{v}");

    let diags = as_array(&v["diagnostics"], "diagnostics");
    let (mut errors, mut warnings) = (0, 0);
    let (mut saw_labels, mut saw_fixes, mut saw_notes) = (false, false, false);
    for d in diags {
        let code = as_str(&d["code"], "code");
        let known = Code::from_name(code).unwrap_or_else(|| panic!("unknown code {code}"));
        let severity = as_str(&d["severity"], "severity");
        assert_eq!(severity, known.severity().as_str(), "{d}");
        match severity {
            "error" => errors += 1,
            "warning" => warnings += 1,
            s => panic!("bad severity {s}"),
        }
        assert!(!as_str(&d["message"], "message").is_empty(), "{d}");
        as_str(&d["label"], "label");
        check_span(&d["span"], "span");
        assert!(files.contains(&d["span"]["file"]), "diagnostic outside the checked files: {d}");
        for l in as_array(&d["labels"], "labels") {
            check_span(&l["span"], "labels[].span");
            assert!(!as_str(&l["message"], "labels[].message").is_empty(), "{d}");
            saw_labels = true;
        }
        for n in as_array(&d["notes"], "notes") {
            as_str(n, "note");
            saw_notes = true;
        }
        for f in as_array(&d["fixes"], "fixes") {
            assert!(!as_str(&f["message"], "fixes[].message").is_empty(), "{d}");
            let edits = as_array(&f["edits"], "fixes[].edits");
            assert!(!edits.is_empty(), "{d}");
            for e in edits {
                check_span(&e["span"], "edits[].span");
                as_str(&e["replacement"], "replacement");
            }
            saw_fixes = true;
        }
    }
    assert!(saw_labels && saw_fixes && saw_notes, "the inputs exercise labels, fixes and notes");
    assert_eq!(v["summary"]["files"], 5);
    assert_eq!(v["summary"]["errors"], errors);
    assert_eq!(v["summary"]["warnings"], warnings);
    assert!(errors > 0 && warnings > 0);

    // The demotion: primary on the value, labels on the declarations, a fix
    // that raises the variable's frequency.
    let demote = diags.iter().find(|d| d["code"] == "freq-demotion").expect("freq-demotion reported");
    assert_eq!(demote["span"]["file"], "tests/fixtures/cli/demotion.rtsl");
    assert_eq!(demote["span"]["start"]["line"], 6);
    assert_eq!(demote["labels"].as_array().unwrap().len(), 2);
    assert_eq!(demote["fixes"][0]["edits"][0]["replacement"], "fragment");
}

#[test]
fn json_clean_has_empty_diagnostics() {
    let run = check_clean(&["--format", "json"]);
    assert_eq!(run.code, 0, "{run:?}");
    let v = json(&run);
    assert_eq!(v["schema"], "rtsl.diagnostics/1");
    assert_eq!(v["diagnostics"], serde_json::json!([]));
    assert_eq!(v["summary"], serde_json::json!({ "files": clean_examples().len(), "errors": 0, "warnings": 0 }));
    let files: Vec<&str> = as_array(&v["files"], "files").iter().map(|f| as_str(f, "file")).collect();
    assert_eq!(files, clean_examples());
}

// ------------------------------------------------------------------ SARIF

const SARIF_LEVELS: &[&str] = &["error", "warning", "note", "none"];

fn check_region(r: &Value, what: &str) -> (u64, u64) {
    let l1 = as_u64(&r["startLine"], &format!("{what}.startLine"));
    assert!(l1 >= 1, "{what}: {r}");
    let c1 = as_u64(&r["startColumn"], &format!("{what}.startColumn"));
    assert!(c1 >= 1, "{what}: {r}");
    if let Some(l2) = r.get("endLine") {
        let l2 = as_u64(l2, "endLine");
        assert!(l2 >= l1, "{what}: {r}");
        if let Some(c2) = r.get("endColumn") {
            let c2 = as_u64(c2, "endColumn");
            assert!(c2 >= 1 && (l2 > l1 || c2 >= c1), "{what}: {r}");
        }
    }
    (l1, c1)
}

fn check_location(loc: &Value, what: &str) -> (String, u64, u64) {
    let phys = &loc["physicalLocation"];
    let uri = as_str(&phys["artifactLocation"]["uri"], &format!("{what}.uri"));
    assert!(!uri.is_empty() && !uri.contains([' ', '#', '?', '\\']), "{what}: not a URI reference: {uri}");
    let (l, c) = check_region(&phys["region"], &format!("{what}.region"));
    (uri.to_string(), l, c)
}

/// Validates what SARIF 2.1.0 requires of a log, and returns its results.
fn check_sarif(v: &Value) -> Vec<Value> {
    assert_eq!(v["version"], "2.1.0");
    let schema = as_str(&v["$schema"], "$schema");
    assert!(schema.starts_with("https://") && schema.contains("sarif") && schema.contains("2.1.0"), "{schema}");
    let runs = as_array(&v["runs"], "runs");
    assert_eq!(runs.len(), 1);
    let run = &runs[0];
    if let Some(k) = run.get("columnKind") {
        assert!(k == "unicodeCodePoints" || k == "utf16CodeUnits", "{k}");
    }
    let driver = &run["tool"]["driver"];
    assert_eq!(driver["name"], "rtsl");
    let rules = as_array(&driver["rules"], "rules");
    let ids: Vec<&str> = rules.iter().map(|r| as_str(&r["id"], "rules[].id")).collect();
    let unique: HashSet<&&str> = ids.iter().collect();
    assert_eq!(unique.len(), ids.len(), "rule ids are unique");
    let all: Vec<&str> = Code::ALL.iter().map(|c| c.as_str()).collect();
    assert_eq!(ids, all, "one rule per diagnostic code");
    for (r, c) in rules.iter().zip(Code::ALL) {
        assert_eq!(r["shortDescription"]["text"], c.summary());
        assert_eq!(r["fullDescription"]["text"], c.doc());
        assert!(SARIF_LEVELS.contains(&as_str(&r["defaultConfiguration"]["level"], "level")));
    }
    let results = as_array(&run["results"], "results");
    for r in results {
        let rule_id = as_str(&r["ruleId"], "ruleId");
        let index = as_u64(&r["ruleIndex"], "ruleIndex") as usize;
        assert!(index < rules.len(), "{r}");
        assert_eq!(rules[index]["id"], rule_id, "ruleIndex points at the rule with that id");
        assert!(SARIF_LEVELS.contains(&as_str(&r["level"], "level")), "{r}");
        assert!(!as_str(&r["message"]["text"], "message.text").is_empty(), "{r}");
        let locs = as_array(&r["locations"], "locations");
        assert!(!locs.is_empty(), "{r}");
        check_location(&locs[0], "locations[0]");
        if let Some(related) = r.get("relatedLocations") {
            let mut seen = HashSet::new();
            for l in as_array(related, "relatedLocations") {
                check_location(l, "relatedLocations[]");
                let id = as_u64(&l["id"], "relatedLocations[].id");
                assert!(seen.insert(id), "relatedLocations ids are unique: {r}");
            }
        }
        if let Some(fixes) = r.get("fixes") {
            for f in as_array(fixes, "fixes") {
                let changes = as_array(&f["artifactChanges"], "artifactChanges");
                assert!(!changes.is_empty(), "{f}");
                for c in changes {
                    as_str(&c["artifactLocation"]["uri"], "artifactChanges[].uri");
                    let reps = as_array(&c["replacements"], "replacements");
                    assert!(!reps.is_empty(), "{f}");
                    for rep in reps {
                        check_region(&rep["deletedRegion"], "deletedRegion");
                        as_str(&rep["insertedContent"]["text"], "insertedContent.text");
                    }
                }
            }
        }
    }
    results.clone()
}

#[test]
fn sarif_is_valid_and_matches_json() {
    let paths = ["tests/fixtures/printed", "tests/fixtures/cli/demotion.rtsl", "tests/fixtures/cli/warnings_only.rtsl"];
    let run = rtsl(&[&["check", "--format", "sarif"][..], &paths].concat());
    assert_eq!(run.code, 1, "{run:?}");
    let sarif: Value = serde_json::from_str(&run.stdout).expect("SARIF is JSON");
    let results = check_sarif(&sarif);
    let j = json(&rtsl(&[&["check", "--format", "json"][..], &paths].concat()));
    let diags = as_array(&j["diagnostics"], "diagnostics");
    assert_eq!(results.len(), diags.len(), "one result per diagnostic");
    let mut saw_related = false;
    for (r, d) in results.iter().zip(diags) {
        assert_eq!(r["ruleId"], d["code"]);
        assert_eq!(r["level"], d["severity"]);
        assert!(as_str(&r["message"]["text"], "text").starts_with(as_str(&d["message"], "message")));
        let (uri, line, col) = check_location(&r["locations"][0], "locations[0]");
        assert_eq!(uri, as_str(&d["span"]["file"], "file"));
        assert_eq!((line, col), (as_u64(&d["span"]["start"]["line"], "l"), as_u64(&d["span"]["start"]["column"], "c")));
        let labels = as_array(&d["labels"], "labels").len();
        let related = r.get("relatedLocations").map_or(0, |v| v.as_array().unwrap().len());
        assert_eq!(related, labels, "{r}");
        saw_related |= related > 1;
        assert_eq!(r.get("fixes").map_or(0, |v| v.as_array().unwrap().len()), as_array(&d["fixes"], "fixes").len());
    }
    assert!(saw_related, "the demotion has several related locations");
}

#[test]
fn sarif_clean_run_is_valid() {
    let run = check_clean(&["--format", "sarif"]);
    assert_eq!(run.code, 0, "{run:?}");
    let v: Value = serde_json::from_str(&run.stdout).unwrap();
    assert!(check_sarif(&v).is_empty());
}

#[cfg(unix)]
#[test]
fn sarif_uris_are_percent_encoded() {
    let dir = scratch("sarif-uri");
    write(&dir.join("odd dir/a#1?b%c.rtsl"), "surface shader float4 s () { return nope; }\n");
    let run = rtsl_in(&dir, &["check", "--format", "sarif", "odd dir"]);
    assert_eq!(run.code, 1, "{run:?}");
    let v: Value = serde_json::from_str(&run.stdout).unwrap();
    let results = check_sarif(&v);
    assert!(!results.is_empty());
    let uri = as_str(&results[0]["locations"][0]["physicalLocation"]["artifactLocation"]["uri"], "uri");
    assert_eq!(percent_decode(uri), "odd dir/a#1?b%c.rtsl", "{uri}");

    // Absolute paths become file: URIs.
    let abs = dir.join("odd dir/a#1?b%c.rtsl");
    let run = rtsl(&["check", "--format", "sarif", abs.to_str().unwrap()]);
    let v: Value = serde_json::from_str(&run.stdout).unwrap();
    let results = check_sarif(&v);
    let uri = as_str(&results[0]["locations"][0]["physicalLocation"]["artifactLocation"]["uri"], "uri");
    let path = uri.strip_prefix("file://").unwrap_or_else(|| panic!("not a file URI: {uri}"));
    assert_eq!(percent_decode(path), abs.to_str().unwrap());
}

// ----------------------------------------------------------------- GitHub

/// Reverses the workflow-command escaping (`%25`, `%0D`, `%0A`, `%3A`, `%2C`).
fn unescape_command(s: &str) -> String {
    percent_decode(s)
}

struct Annotation {
    kind: String,
    props: Vec<(String, String)>,
    message: String,
}

impl Annotation {
    fn prop(&self, key: &str) -> Option<&str> {
        self.props.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }
}

/// Parses `::KIND key=value,...::message`; escaped values contain no raw
/// `,` or `:`, so splitting on them is exact.
fn parse_annotation(line: &str) -> Annotation {
    let rest = line.strip_prefix("::").unwrap_or_else(|| panic!("not a workflow command: {line}"));
    let (kind, rest) = rest.split_once(' ').unwrap();
    let (props, message) = rest.split_once("::").unwrap_or_else(|| panic!("no `::` before the message: {line}"));
    let props = props
        .split(',')
        .map(|kv| {
            let (k, v) = kv.split_once('=').unwrap_or_else(|| panic!("bad property `{kv}` in {line}"));
            assert!(!v.contains(':'), "unescaped `:` in property: {line}");
            (k.to_string(), unescape_command(v))
        })
        .collect();
    assert!(!message.contains('\r'), "unescaped carriage return: {line}");
    let bad_percent =
        message.match_indices('%').any(|(i, _)| !matches!(message.get(i + 1..i + 3), Some("25" | "0A" | "0D")));
    assert!(!bad_percent, "unescaped `%` in the message: {line}");
    Annotation { kind: kind.to_string(), props, message: unescape_command(message) }
}

/// Every diagnostic is one annotation at its position, with the message and
/// primary label; then the summary line.
fn check_github_against_json(dir: &Path, paths: &[&str]) -> Vec<Annotation> {
    let gh = rtsl_in(dir, &[&["check", "--format", "github"][..], paths].concat());
    let j = json(&rtsl_in(dir, &[&["check", "--format", "json"][..], paths].concat()));
    let diags = as_array(&j["diagnostics"], "diagnostics");
    let lines: Vec<&str> = gh.stdout.lines().collect();
    assert_eq!(lines.len(), diags.len() + 1, "one line per diagnostic plus the summary: {gh:?}");
    let s = &j["summary"];
    assert_eq!(
        *lines.last().unwrap(),
        summary_line(as_u64(&s["files"], "f"), as_u64(&s["errors"], "e"), as_u64(&s["warnings"], "w"))
    );
    let mut out = Vec::new();
    for (line, d) in lines.iter().zip(diags) {
        let a = parse_annotation(line);
        assert_eq!(a.kind, as_str(&d["severity"], "severity"), "{line}");
        assert_eq!(a.prop("file"), d["span"]["file"].as_str(), "{line}");
        assert_eq!(a.prop("line"), Some(d["span"]["start"]["line"].to_string().as_str()), "{line}");
        assert_eq!(a.prop("col"), Some(d["span"]["start"]["column"].to_string().as_str()), "{line}");
        let end = &d["span"]["end"];
        if end["line"] == d["span"]["start"]["line"] {
            assert_eq!(a.prop("endColumn"), Some(end["column"].to_string().as_str()), "{line}");
        } else {
            assert_eq!(a.prop("endLine"), Some(end["line"].to_string().as_str()), "{line}");
        }
        assert_eq!(a.prop("title"), Some(format!("rtsl {}", as_str(&d["code"], "code")).as_str()));
        let label = as_str(&d["label"], "label");
        let mut expected = as_str(&d["message"], "message").to_string();
        if !label.is_empty() {
            expected.push_str(&format!(" ({label})"));
        }
        assert_eq!(a.message, expected, "{line}");
        out.push(a);
    }
    let expected_code = if as_u64(&s["errors"], "e") > 0 { 1 } else { 0 };
    assert_eq!(gh.code, expected_code, "{gh:?}");
    out
}

#[test]
fn github_annotations_match_json() {
    let anns = check_github_against_json(
        &repo_root(),
        &["tests/fixtures/printed", "tests/fixtures/cli/demotion.rtsl", "tests/fixtures/cli/warnings_only.rtsl"],
    );
    assert!(anns.iter().any(|a| a.kind == "error") && anns.iter().any(|a| a.kind == "warning"));
    let clean = check_clean(&["--format", "github"]);
    assert_eq!(clean.code, 0);
    assert_eq!(clean.stdout.trim_end(), summary_line(clean_examples().len() as u64, 0, 0), "no annotations when clean");
}

#[cfg(unix)]
#[test]
fn github_escapes_properties_and_messages() {
    let dir = scratch("github-escape");
    // A path with `,` `:` `%`, and messages that quote source text holding a
    // `%` and a line break.
    let name = "we,ird:dir/p%c.rtsl";
    write(
        &dir.join(name),
        "surface shader float4 w () {\n    float x = 1 % 2;\n    float y = 1 @\n @ 2;\n    return {1, 1, 1, 1};\n}\n",
    );
    let anns = check_github_against_json(&dir, &[name]);
    assert!(!anns.is_empty());
    let gh = rtsl_in(&dir, &["check", "--format", "github", name]);
    let first = gh.stdout.lines().next().unwrap();
    assert!(first.contains("file=we%2Cird%3Adir/p%25c.rtsl,"), "{first}");
    assert!(anns.iter().all(|a| a.prop("file") == Some(name)));
    // The inputs must reach the escaping of the message part.
    assert!(anns.iter().any(|a| a.message.contains('%')), "no message with `%`: {gh:?}");
    assert!(anns.iter().any(|a| a.message.contains('\n')), "no message with a line break: {gh:?}");
    assert!(gh.stdout.contains("%25") && gh.stdout.contains("%0A"), "{gh:?}");
}

// ---------------------------------------------------------------- explain

#[test]
fn explain_every_code() {
    for &code in Code::ALL {
        let run = rtsl(&["check", "--explain", code.as_str()]);
        assert_eq!(run.code, 0, "{code}: {run:?}");
        assert!(run.stderr.is_empty(), "{code}: {run:?}");
        let severity = match code.severity() {
            Severity::Error => "error",
            Severity::Warning => "warning",
        };
        let first = run.stdout.lines().next().unwrap_or("");
        assert_eq!(first, format!("{code} ({severity})"), "{code}");
        assert!(run.stdout.contains(code.summary()), "{code}: {run:?}");
        assert!(run.stdout.contains(code.doc()), "{code}: {run:?}");
    }
}

#[test]
fn explain_unknown_code_suggests() {
    for (typo, meant) in
        [("name-undefind", "name-undefined"), ("freq-demotoin", "freq-demotion"), ("unused-varible", "unused-variable")]
    {
        let run = rtsl(&["check", "--explain", typo]);
        assert_eq!(run.code, 2, "{run:?}");
        assert!(run.stdout.is_empty(), "{run:?}");
        assert!(run.stderr.contains(&format!("unknown diagnostic code `{typo}`")), "{run:?}");
        assert!(run.stderr.contains(&format!("did you mean `{meant}`?")), "{run:?}");
    }
    let far = rtsl(&["check", "--explain", "qqqqqqqqqqqqqqqqqqqq"]);
    assert_eq!(far.code, 2, "{far:?}");
    assert!(far.stderr.contains("unknown diagnostic code"), "{far:?}");
    assert!(!far.stderr.contains("did you mean"), "no suggestion for a far name: {far:?}");
}

// ------------------------------------------------------------ frequencies

const FREQUENCIES: &[&str] = &["constant", "primitive group", "vertex", "fragment"];

fn check_pos_object(v: &Value, what: &str) {
    as_str(&v["file"], &format!("{what}.file"));
    check_position(v, what);
}

/// Validates a `rtsl.frequencies/1` document and returns its declarations.
fn check_frequency_map(v: &Value, file: &str) -> Vec<Value> {
    assert_eq!(v["schema"], "rtsl.frequencies/1");
    assert_eq!(v["file"], file);
    let shader = as_str(&v["shader"], "shader");
    assert!(!shader.is_empty());
    assert_eq!(v["binding"]["name"], "default");
    for l in as_array(&v["binding"]["lights"], "lights") {
        as_str(&l["shader"], "lights[].shader");
        let p = as_array(&l["position"], "lights[].position");
        assert_eq!(p.len(), 4);
        assert!(p.iter().all(Value::is_number));
    }
    let decls = as_array(&v["declarations"], "declarations");
    assert!(!decls.is_empty());
    for d in decls {
        let name = as_str(&d["name"], "name");
        let kind = as_str(&d["kind"], "kind");
        assert!(["constant", "variable", "parameter"].contains(&kind), "{d}");
        let dfile = as_str(&d["file"], "file");
        let (line, column) = check_position(d, "declaration");
        as_str(&d["type"], "type");
        match &d["frequency"] {
            Value::Null => assert!(d["perlight"].is_null(), "perlight is null with frequency: {d}"),
            Value::String(f) => {
                assert!(FREQUENCIES.contains(&f.as_str()), "{d}");
                assert!(d["perlight"].is_boolean(), "{d}");
            }
            other => panic!("frequency {other}"),
        }
        match &d["function"] {
            Value::Null => assert_eq!(kind, "constant", "only file-scope constants have no function: {d}"),
            Value::String(f) => assert!(!f.is_empty()),
            other => panic!("function {other}"),
        }
        let path = as_array(&d["call_path"], "call_path");
        for p in path {
            check_pos_object(p, "call_path[]");
        }
        match &d["call_site"] {
            Value::Null => assert!(path.is_empty(), "{d}"),
            site => {
                check_pos_object(site, "call_site");
                assert_eq!(Some(site), path.last(), "call_site is the innermost call: {d}");
            }
        }
        // The position is where the name is written.
        let text = std::fs::read_to_string(repo_root().join(dfile)).unwrap();
        let src_line = text.lines().nth(line as usize - 1).unwrap_or_else(|| panic!("{dfile} has no line {line}"));
        let at: String = src_line.chars().skip(column as usize - 1).collect();
        assert!(at.starts_with(name), "{dfile}:{line}:{column} is `{at}`, not `{name}`");
    }
    decls.clone()
}

#[test]
fn frequencies_for_every_example() {
    for file in examples() {
        let run = rtsl(&["check", "--emit", "frequencies", "--format", "json", &file]);
        assert_eq!(run.code, 0, "{file}: {run:?}");
        let v = json(&run);
        let decls = check_frequency_map(&v, &file);
        // The chosen shader is declared as a surface shader in the file.
        let text = std::fs::read_to_string(repo_root().join(&file)).unwrap();
        let shader = v["shader"].as_str().unwrap();
        assert!(text.contains("surface shader") && text.contains(shader), "{file}");
        assert!(decls.iter().any(|d| d["function"] == shader), "{file}: nothing inside {shader}");
    }
}

#[test]
fn frequencies_human_table() {
    let run = rtsl(&["check", "--emit", "frequencies", "examples/applytexture.rtsl"]);
    assert_eq!(run.code, 0, "{run:?}");
    assert!(run.stdout.starts_with("examples/applytexture.rtsl `applytexture` under the default binding\n"), "{run:?}");
    let v = json(&rtsl(&["check", "--emit", "frequencies", "--format", "json", "examples/applytexture.rtsl"]));
    assert_eq!(run.stdout.lines().count(), 1 + v["declarations"].as_array().unwrap().len());
}

#[test]
fn frequencies_usage_errors() {
    // More than one file.
    let run = rtsl(&["check", "--emit", "frequencies", "--format", "json", "examples"]);
    assert_eq!(run.code, 2, "{run:?}");
    assert!(run.stderr.contains("exactly one file"), "{run:?}");
    assert!(run.stdout.is_empty());
    // Formats that cannot carry a frequency map.
    for format in ["sarif", "github"] {
        let run = rtsl(&["check", "--emit", "frequencies", "--format", format, "examples/flame.rtsl"]);
        assert_eq!(run.code, 2, "{format}: {run:?}");
        assert!(run.stdout.is_empty(), "{format}: {run:?}");
    }
}

#[test]
fn frequencies_exit_1_on_errors() {
    let run = rtsl(&["check", "--emit", "frequencies", "--format", "json", "tests/fixtures/printed/volume.rtsl"]);
    assert_eq!(run.code, 1, "{run:?}");
    check_frequency_map(&json(&run), "tests/fixtures/printed/volume.rtsl");
    assert!(run.stderr.contains("frequencies may be incomplete"), "{run:?}");
}

#[test]
fn shader_must_be_chosen_among_several() {
    let file = "tests/fixtures/cli/two_shaders.rtsl";
    // Checking does not need a choice.
    assert_eq!(rtsl(&["check", file]).code, 0);

    let run = rtsl(&["check", "--emit", "frequencies", "--format", "json", file]);
    assert_eq!(run.code, 2, "{run:?}");
    assert!(run.stdout.is_empty(), "{run:?}");
    assert!(run.stderr.contains("matte") && run.stderr.contains("tinted"), "lists the shaders: {run:?}");
    assert!(run.stderr.contains("--shader"), "{run:?}");

    let unknown = rtsl(&["check", "--emit", "frequencies", "--shader", "glossy", file]);
    assert_eq!(unknown.code, 2, "{unknown:?}");
    assert!(unknown.stderr.contains("glossy") && unknown.stderr.contains("matte, tinted"), "{unknown:?}");

    for (shader, other) in [("tinted", "matte"), ("matte", "tinted")] {
        let run = rtsl(&["check", "--emit", "frequencies", "--format", "json", "--shader", shader, file]);
        assert_eq!(run.code, 0, "{shader}: {run:?}");
        let v = json(&run);
        assert_eq!(v["shader"], shader);
        let decls = check_frequency_map(&v, file);
        assert!(decls.iter().any(|d| d["function"] == shader), "{v}");
        assert!(decls.iter().all(|d| d["function"] != other), "only the chosen shader: {v}");
        // The file-scope constant is listed either way.
        let grey = decls.iter().find(|d| d["name"] == "grey").expect("file-scope constant");
        assert_eq!(grey["kind"], "constant");
        assert_eq!(grey["frequency"], "constant");
        assert!(grey["function"].is_null());
    }
    // Frequencies of the chosen shader's declarations.
    let v = json(&rtsl(&["check", "--emit", "frequencies", "--format", "json", "--shader", "tinted", file]));
    let freq_of = |name: &str| {
        v["declarations"].as_array().unwrap().iter().find(|d| d["name"] == name).map(|d| d["frequency"].clone())
    };
    assert_eq!(freq_of("tint"), Some("primitive group".into()));
    assert_eq!(freq_of("lit"), Some("vertex".into()));
    assert_eq!(freq_of("shaded"), Some("fragment".into()));
}

// --------------------------------------------------------------- includes

#[test]
fn include_dir_resolves_include() {
    let file = "tests/fixtures/include/uses_lib.rtsl";
    let without = rtsl(&["check", "--format", "json", file]);
    assert_eq!(without.code, 1, "{without:?}");
    let codes: BTreeSet<String> = as_array(&json(&without)["diagnostics"], "diagnostics")
        .iter()
        .map(|d| d["code"].as_str().unwrap().to_string())
        .collect();
    assert!(codes.contains("include-not-found"), "{codes:?}");

    for flag in ["-I", "--include"] {
        let with = rtsl(&["check", "--format", "json", flag, "tests/fixtures/include/lib", file]);
        assert_eq!(with.code, 0, "{flag}: {with:?}");
        let v = json(&with);
        assert_eq!(v["diagnostics"], serde_json::json!([]), "{v}");
        assert_eq!(v["files"], serde_json::json!([file]), "included files are not roots");
    }
    // A directory that lacks the file does not help.
    let wrong = rtsl(&["check", "-I", "examples", file]);
    assert_eq!(wrong.code, 1, "{wrong:?}");

    // The included function's parameter appears, inlined at the call.
    let run = rtsl(&["check", "--emit", "frequencies", "--format", "json", "-I", "tests/fixtures/include/lib", file]);
    assert_eq!(run.code, 0, "{run:?}");
    let decls = check_frequency_map(&json(&run), file);
    let v = decls.iter().find(|d| d["name"] == "v").expect("scale2's parameter");
    assert_eq!(v["file"], "tests/fixtures/include/lib/common.rtsl");
    assert_eq!(v["function"], "scale2");
    assert_eq!(v["call_site"]["file"], file);
    assert_eq!(v["frequency"], "vertex");
}

/// A closed pipe (`rtsl … | head`) ends the program quietly, not with a
/// panic about a broken pipe.
#[test]
fn a_closed_stdout_is_not_a_panic() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_rtsl"))
        .args(["build", "--target", "ir", "examples/flame.rtsl"])
        .current_dir(repo_root())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
}

/// `rtsl check` reads the file's `rtsl.toml` as the language server does:
/// its include directories, its lights (a bad one is an error) and its
/// profile's limits.
#[test]
fn check_uses_the_project_configuration() {
    let dir = scratch("project");
    write(&dir.join("inc/lib.rtsl"), "float twice(float x) {\n    return x * 2;\n}\n");
    write(
        &dir.join("s.rtsl"),
        "#include \"lib.rtsl\"\nsurface shader float4 s(float4 uv) {\n    return {twice(uv[0]), 0, 0, 1};\n}\n",
    );
    write(&dir.join("rtsl.toml"), "include = [\"inc\"]\n");
    let r = rtsl_in(&dir, &["check", "s.rtsl"]);
    assert_eq!(r.code, 0, "{r:?}");
    write(&dir.join("rtsl.toml"), "include = [\"inc\"]\n[[light]]\nshader = \"no_such_light\"\n");
    let r = rtsl_in(&dir, &["check", "--format", "json", "s.rtsl"]);
    assert_eq!(r.code, 1, "{r:?}");
    assert!(r.stdout.contains("bind-unknown-light"), "{r:?}");
    // The flame is over the ARB minimum limits, not nv30's.
    write(&dir.join("rtsl.toml"), "profile = \"arb\"\n");
    std::fs::copy(repo_root().join("examples/flame.rtsl"), dir.join("flame.rtsl")).unwrap();
    let r = rtsl_in(&dir, &["check", "--format", "json", "flame.rtsl"]);
    assert!(r.stdout.contains("limit-profile"), "{r:?}");
    let r = rtsl_in(&dir, &["check", "--profile", "nv30", "flame.rtsl"]);
    assert_eq!(r.code, 0, "{r:?}");
}

/// A problem in a shared header is reported once, not once per shader
/// that includes it (nor again with the header itself).
#[test]
fn problems_of_an_included_file_are_reported_once() {
    let dir = scratch("shared-header");
    write(&dir.join("common.rtsl"), "float f(float x) {\n    return y;\n}\n");
    for s in ["a", "b"] {
        write(
            &dir.join(format!("{s}.rtsl")),
            &format!("#include \"common.rtsl\"\nsurface shader float4 {s}() {{\n    return {{f(1), 0, 0, 1}};\n}}\n"),
        );
    }
    let r = rtsl_in(&dir, &["check", "--format", "json", "a.rtsl", "b.rtsl"]);
    assert_eq!(r.stdout.matches("cannot find `y`").count(), 1, "{r:?}");
    assert_eq!(r.code, 1);
    let r = rtsl_in(&dir, &["check", "--format", "json", "."]);
    assert_eq!(r.stdout.matches("cannot find `y`").count(), 1, "{r:?}");
}

/// SARIF is written one result at a time (it once held every result as a
/// JSON tree: 16 000 warnings took 372 MB); the log stays one valid document.
#[test]
fn sarif_streams_many_results() {
    let dir = support::scratch("cli", "sarif-many");
    let mut src = String::from("surface shader float4 s(float4 uv) {\n");
    for i in 0..5000 {
        src.push_str(&format!("    float unused{i} = 1;\n"));
    }
    src.push_str("    return uv;\n}\n");
    write(&dir.join("many.rtsl"), &src);
    let run = rtsl_in(&dir, &["check", "--format", "sarif", "many.rtsl"]);
    let v: Value = serde_json::from_str(&run.stdout).expect("one JSON document");
    let results = v["runs"][0]["results"].as_array().expect("results");
    assert_eq!(results.len(), 5000);
    assert_eq!(results[4999]["ruleId"], "unused-variable");
}
