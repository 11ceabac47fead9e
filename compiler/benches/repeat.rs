//! The front end run again and again on one input, printing JSON: for
//! counting instructions under callgrind, which, unlike wall time, does
//! not drift between runs on a shared machine.
//!
//! `cargo bench -p rtsl-compiler --bench repeat -- INPUT [N]`, INPUT a file
//! or `library` (the 10 000-line library of the `check` bench). Under
//! callgrind: build with `cargo bench --no-run`, then run the printed
//! executable as `valgrind --tool=callgrind --callgrind-out-file=/dev/null
//! EXE INPUT N` for two values of N; the difference of the two instruction
//! totals over the difference of the Ns is the cost of one analysis.

#[path = "support/library.rs"]
mod library;

use std::path::Path;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let input = args.first().map_or("examples/flame.rtsl", String::as_str);
    let n: u32 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(100).max(1);
    let text = if input == "library" {
        library::library(10_000)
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
    let t = Instant::now();
    let mut diagnostics = 0;
    for _ in 0..n {
        diagnostics = std::hint::black_box(rtsl_compiler::analyze_str(&text)).diagnostics.len();
    }
    let us = t.elapsed().as_secs_f64() * 1e6 / n as f64;
    println!("{{\"input\": {input:?}, \"bytes\": {}, \"runs\": {n}, \"us_per_analysis\": {us:.1}, \"diagnostics\": {diagnostics}}}", text.len());
}
