//! End-to-end tests of `rtsl fmt`: rewriting in place, `--check`, standard
//! input, and files it refuses.

use std::path::{Path, PathBuf};

/// Runs `rtsl ARGS` in `dir`, with `input` on standard input.
fn rtsl(dir: &Path, args: &[&str], input: &str) -> Run {
    support::run(dir, args, input)
}

#[path = "support/cli.rs"]
mod support;
use support::{write, Run};

fn scratch(name: &str) -> PathBuf {
    support::scratch("fmt", name)
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap()
}

const MESSY: &str = "float f(float x){ // double\n  return x*2;}\n";
const TIDY: &str = "float f(float x) { // double\n    return x * 2;\n}\n";
const BROKEN: &str = "float f(float x) { return x * 2 }\n";

#[test]
fn rewrites_files_in_place_recursively() {
    let dir = scratch("in_place");
    write(&dir.join("shaders/a.rtsl"), MESSY);
    write(&dir.join("shaders/deep/b.rtsl"), MESSY);
    write(&dir.join("shaders/tidy.rtsl"), TIDY);
    write(&dir.join("shaders/notes.txt"), MESSY);
    let run = rtsl(&dir, &["fmt", "shaders"], "");
    assert_eq!(run.code, 0, "{run:?}");
    assert_eq!(run.stdout, "", "{run:?}");
    assert_eq!(read(&dir.join("shaders/a.rtsl")), TIDY);
    assert_eq!(read(&dir.join("shaders/deep/b.rtsl")), TIDY);
    assert_eq!(read(&dir.join("shaders/tidy.rtsl")), TIDY);
    assert_eq!(read(&dir.join("shaders/notes.txt")), MESSY, "only .rtsl files are searched for");
    // A file named directly is formatted whatever its extension.
    let run = rtsl(&dir, &["fmt", "shaders/notes.txt"], "");
    assert_eq!(run.code, 0, "{run:?}");
    assert_eq!(read(&dir.join("shaders/notes.txt")), TIDY);
}

#[test]
fn check_lists_files_that_would_change() {
    let dir = scratch("check");
    write(&dir.join("a.rtsl"), MESSY);
    write(&dir.join("b.rtsl"), TIDY);
    let run = rtsl(&dir, &["fmt", "--check", "a.rtsl", "b.rtsl"], "");
    assert_eq!(run.code, 1, "{run:?}");
    assert_eq!(run.stdout, "a.rtsl\n", "{run:?}");
    assert_eq!(read(&dir.join("a.rtsl")), MESSY, "--check writes nothing");
    let run = rtsl(&dir, &["fmt", "--check", "b.rtsl"], "");
    assert_eq!((run.code, run.stdout.as_str()), (0, ""), "{run:?}");
    let run = rtsl(&dir, &["fmt", "."], "");
    assert_eq!(run.code, 0, "{run:?}");
    let run = rtsl(&dir, &["fmt", "--check", "."], "");
    assert_eq!((run.code, run.stdout.as_str()), (0, ""), "{run:?}");
}

#[test]
fn standard_input_to_standard_output() {
    let dir = scratch("stdin");
    for args in [&["fmt", "-"][..], &["fmt", "--stdin"]] {
        let run = rtsl(&dir, args, MESSY);
        assert_eq!(run.code, 0, "{args:?}: {run:?}");
        assert_eq!(run.stdout, TIDY, "{args:?}");
    }
    let run = rtsl(&dir, &["fmt", "--check", "-"], MESSY);
    assert_eq!((run.code, run.stdout.as_str()), (1, "<stdin>\n"), "{run:?}");
    let run = rtsl(&dir, &["fmt", "--check", "--stdin"], TIDY);
    assert_eq!((run.code, run.stdout.as_str()), (0, ""), "{run:?}");
    let run = rtsl(&dir, &["fmt", "-"], BROKEN);
    assert_eq!(run.code, 2, "{run:?}");
    assert_eq!(run.stdout, "", "nothing is written for a refused input");
    assert!(run.stderr.starts_with("error: <stdin>: cannot format: missing `;`"), "{run:?}");
}

#[test]
fn syntax_errors_leave_the_file_alone() {
    let dir = scratch("syntax");
    write(&dir.join("bad.rtsl"), BROKEN);
    write(&dir.join("good.rtsl"), MESSY);
    let run = rtsl(&dir, &["fmt", "bad.rtsl", "good.rtsl"], "");
    assert_eq!(run.code, 2, "{run:?}");
    assert_eq!(run.stderr, "error: bad.rtsl: cannot format: missing `;` at line 1, column 32\n", "{run:?}");
    assert_eq!(read(&dir.join("bad.rtsl")), BROKEN);
    assert_eq!(read(&dir.join("good.rtsl")), TIDY, "the other files are still formatted");
    // A syntax error outranks a file that would change.
    write(&dir.join("good.rtsl"), MESSY);
    let run = rtsl(&dir, &["fmt", "--check", "."], "");
    assert_eq!(run.code, 2, "{run:?}");
    assert_eq!(run.stdout, "./good.rtsl\n", "{run:?}");
    let run = rtsl(&dir, &["fmt", "missing.rtsl"], "");
    assert_eq!(run.code, 2, "{run:?}");
    assert!(run.stderr.starts_with("error: missing.rtsl: "), "{run:?}");
}

/// `[format] width` in the project's `rtsl.toml` sets the line width; a
/// width out of range is refused with the bounds.
#[test]
fn the_project_sets_the_line_width() {
    let dir = scratch("width");
    let long = "float f(float alpha, float beta, float gamma, float delta) {\n    return alpha;\n}\n";
    write(&dir.join("rtsl.toml"), "[format]\nwidth = 40\n");
    write(&dir.join("a.rtsl"), long);
    let run = rtsl(&dir, &["fmt", "a.rtsl"], "");
    assert_eq!(run.code, 0, "{run:?}");
    let out = read(&dir.join("a.rtsl"));
    assert!(out.lines().all(|l| l.chars().count() <= 40), "{out}");
    assert!(out.starts_with("float f(float alpha, float beta,\n    float gamma"), "{out}");
    write(&dir.join("rtsl.toml"), "[format]\nwidth = 5\n");
    let run = rtsl(&dir, &["fmt", "a.rtsl"], "");
    assert_eq!(run.code, 2, "{run:?}");
    assert!(run.stderr.contains("the width must be 40 to 400"), "{run:?}");
}
