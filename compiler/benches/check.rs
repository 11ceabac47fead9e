//! Parse + full check (names, types, frequency inference) of each corpus
//! shader and of a generated 10 000-line library; and, for the flame, what
//! `rtsl check` runs after: lowering and the hazards' range analysis.

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, Criterion};
use rtsl_compiler::{analyze, MemoryLoader, Options};

// The allocator of the `rtsl` binary, so that the figures are the ones it gets.
#[global_allocator]
static ALLOC: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[path = "support/library.rs"]
mod library;
use library::library;

const CORPUS: &[&str] = &["anisotropic1", "anisotropic2", "applytexture", "flame", "volume"];

fn benches(c: &mut Criterion) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let loader = MemoryLoader::default();
    let options = Options::default();
    for stem in CORPUS {
        let text = std::fs::read_to_string(root.join(format!("{stem}.rtsl"))).expect("corpus file");
        c.bench_function(&format!("check/{stem}"), |b| {
            b.iter(|| {
                let a = analyze(Path::new("x.rtsl"), black_box(text.clone()), &loader, &options);
                assert!(a.diagnostics.is_empty());
                a
            })
        });
    }
    // What `rtsl check` adds after the analysis: lowering each shader, and
    // the range analysis with its hazards on the lowered program.
    let flame = std::fs::read_to_string(root.join("flame.rtsl")).expect("corpus file");
    let a = analyze(Path::new("flame.rtsl"), flame, &loader, &options);
    let shader = a.select_shader(None).expect("one shader");
    let lights = [rtsl_compiler::lower::LightBinding::default_light()];
    c.bench_function("review/flame/lower", |b| b.iter(|| a.lower(black_box(shader), &lights).expect("lowers")));
    let p = a.lower(shader, &lights).expect("lowers");
    c.bench_function("review/flame/hazards", |b| {
        b.iter(|| rtsl_compiler::hazards::diagnostics(&a, black_box(&p), &rtsl_compiler::ir::range::language_input))
    });
    let lib = library(10_000);
    assert!(lib.lines().count() >= 10_000);
    let mut g = c.benchmark_group("check");
    g.sample_size(20);
    g.bench_function("library_10k_lines", |b| {
        b.iter(|| {
            let a = analyze(Path::new("lib.rtsl"), black_box(lib.clone()), &loader, &options);
            assert!(a.diagnostics.is_empty(), "{:?}", a.diagnostics.first());
            a
        })
    });
    g.finish();
}

criterion_group!(check, benches);
criterion_main!(check);
