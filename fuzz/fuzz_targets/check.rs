//! Arbitrary bytes, read as (lossy) UTF-8, through the whole front end: no
//! panic, no hang, and every span of every diagnostic inside its file's
//! text and on char boundaries.

#![no_main]

use libfuzzer_sys::fuzz_target;
use rtsl_compiler::{analyze_str, Analysis, Span};

fn check_span(a: &Analysis, span: Span, what: &str) {
    let files = a.sources.files().count();
    assert!((span.file.0 as usize) < files, "{what}: file {} of {files}", span.file.0);
    let text = &a.sources.get(span.file).text;
    let (s, e) = (span.start as usize, span.end as usize);
    assert!(s <= e && e <= text.len(), "{what}: {s}..{e} outside {} bytes", text.len());
    assert!(text.is_char_boundary(s) && text.is_char_boundary(e), "{what}: {s}..{e} not on char boundaries");
    let _ = a.sources.line_col(span);
}

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let a = analyze_str(&text);
    for d in &a.diagnostics {
        check_span(&a, d.primary.span, d.code.as_str());
        for l in &d.secondary {
            check_span(&a, l.span, d.code.as_str());
        }
        for f in &d.fixes {
            for e in &f.edits {
                check_span(&a, e.span, d.code.as_str());
            }
        }
    }
});
