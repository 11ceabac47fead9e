use std::time::Instant;
include!("/tmp/libgen.rs");
fn main() {
    let text = match std::env::args().nth(1) { Some(p) => std::fs::read_to_string(p).unwrap(), None => library(10_000) };
    let n = 20;
    let mut parser = tree_sitter::Parser::new();
    parser.set_language(&tree_sitter_rtsl::LANGUAGE.into()).unwrap();
    let t = Instant::now();
    for _ in 0..n { let _ = parser.parse(&text, None); }
    println!("ts parse {:?}", t.elapsed() / n);
    let t = Instant::now();
    for _ in 0..n {
        let mut ast = rtsl_compiler::syntax::ast::Ast::default();
        let mut d = Vec::new();
        rtsl_compiler::syntax::parse_file(rtsl_compiler::FileId(0), &text, &mut ast, &mut d);
    }
    println!("parse+lower {:?}", t.elapsed() / n);
    let t = Instant::now();
    for _ in 0..n { rtsl_compiler::analyze_str(&text); }
    println!("all {:?}", t.elapsed() / n);
    let a = rtsl_compiler::analyze_str(&text);
    for d in a.diagnostics.iter().take(3) { println!("{:?} {:?}", d.message, a.sources.line_col(d.primary.span)); }
    println!("{} bytes", text.len());
}
