//! The front end run again and again on one input, printing JSON: for
//! counting instructions under callgrind, which, unlike wall time, does
//! not drift between runs on a shared machine.
//!
//! `cargo bench -p rtsl-compiler --bench repeat -- INPUT [N]`, INPUT a file
//! or `library` (the 10 000-line library of the `check` bench; `library5000`
//! for 5 000 lines, and so on). Under
//! callgrind: build with `cargo bench --no-run`, then run the printed
//! executable as `valgrind --tool=callgrind --callgrind-out-file=/dev/null
//! EXE INPUT N` for two values of N; the difference of the two instruction
//! totals over the difference of the Ns is the cost of one analysis.
//!
//! `... -- INPUT N edit` times an editor's keystroke instead: the text
//! analysed once, then N times with one character in its middle changed
//! back and forth, each analysis reusing what the one before kept
//! (`rtsl_compiler::analyze_reusing`), as the language server does.

// The allocator of the `rtsl` binary, so that the figures are the ones it gets.
#[global_allocator]
static ALLOC: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[path = "support/library.rs"]
mod library;

use std::path::Path;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let input = args.first().map_or("examples/flame.rtsl", String::as_str);
    let n: u32 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(100).max(1);
    let text = if let Some(lines) = input.strip_prefix("library") {
        library::library(lines.parse().unwrap_or(10_000))
    } else {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let path = if Path::new(input).is_absolute() { input.into() } else { root.join(input) };
        match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("repeat: {}: {e}", path.display());
                std::process::exit(2);
            }
        }
    };
    if args.get(2).is_some_and(|a| a == "edit") {
        return edits(input, &text, n);
    }
    let t = Instant::now();
    let mut diagnostics = 0;
    for _ in 0..n {
        diagnostics = std::hint::black_box(rtsl_compiler::analyze_str(&text)).diagnostics.len();
    }
    let us = t.elapsed().as_secs_f64() * 1e6 / n as f64;
    println!("{{\"input\": {input:?}, \"bytes\": {}, \"runs\": {n}, \"us_per_analysis\": {us:.1}, \"diagnostics\": {diagnostics}}}", text.len());
}

/// `n` keystrokes in the middle of `text`: the first letter at or after its
/// middle changed to `X` and back, each analysis reusing the last.
fn edits(input: &str, text: &str, n: u32) {
    use rtsl_compiler::{analyze_reusing, MemoryLoader, Options, Reuse};
    let at = text.len() / 2 + text[text.len() / 2..].find(|c: char| c.is_ascii_lowercase()).unwrap_or(0);
    let (loader, options, path) = (MemoryLoader::default(), Options::default(), Path::new("input.rtsl"));
    let mut reuse = Reuse::default();
    analyze_reusing(path, text.to_string(), &loader, &options, Some(&mut reuse));
    let t = Instant::now();
    let (mut functions, mut roots) = (0, 0);
    for i in 0..n {
        let mut edited = text.to_string();
        if i % 2 == 0 {
            edited.replace_range(at..at + 1, "X");
        }
        std::hint::black_box(analyze_reusing(path, edited, &loader, &options, Some(&mut reuse)));
        (functions, roots) = (functions + reuse.functions_reused(), roots + reuse.roots_reused());
    }
    let us = t.elapsed().as_secs_f64() * 1e6 / n as f64;
    println!(
        "{{\"input\": {input:?}, \"bytes\": {}, \"keystrokes\": {n}, \"us_per_keystroke\": {us:.1}, \"functions\": {}, \"functions_reused_per_keystroke\": {:.1}, \"roots\": {}, \"roots_reused_per_keystroke\": {:.1}}}",
        text.len(),
        reuse.functions(),
        functions as f64 / n as f64,
        reuse.roots(),
        roots as f64 / n as f64
    );
}
