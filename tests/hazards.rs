//! The hazard suite: one file per `hazard-*` code under `tests/hazards/`,
//! each line marked `// expect: CODE` a true positive that must be
//! reported on that line, every other line a near miss that must not be
//! (recall and precision both 100 %). Each offered fix, applied, removes its
//! warning. The corpus reports only its documented true positives.

use rtsl_compiler::ir::range::{analyse, f16_hazards, language_input};
use rtsl_compiler::lower::LightBinding;
use rtsl_compiler::{Analysis, Code, Diagnostic};
use rtsl_tests::{analyze_repo_file, root, CORPUS};

/// The hazard warnings `rtsl check` gives the file (the f16 file: those of
/// its f16 analysis, which only a request for f16 runs).
fn hazards(a: &Analysis, f16: bool) -> Vec<Diagnostic> {
    assert_eq!(a.errors(), 0, "{:?}", a.diagnostics);
    if !f16 {
        let found = rtsl_compiler::review::review(a, None, &[], &[LightBinding::default_light()], None);
        return found.into_iter().filter(|d| d.code.as_str().starts_with("hazard-")).collect();
    }
    let mut out = Vec::new();
    for s in a.root_surfaces() {
        let p = a.lower(s, &[LightBinding::default_light()]).expect("lowers");
        out.extend(rtsl_compiler::hazards::warnings(a, &p, &f16_hazards(&p, &analyse(&p, &language_input))));
    }
    out
}

/// (code, line) of each diagnostic.
fn found(a: &Analysis, ds: &[Diagnostic]) -> Vec<(String, usize)> {
    let mut v: Vec<_> = ds.iter().map(|d| (d.code.to_string(), a.sources.line_col(d.primary.span).0)).collect();
    v.sort();
    v
}

/// (code, line) of each `// expect: CODE, CODE` mark.
fn expected(text: &str) -> Vec<(String, usize)> {
    let mut v = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if let Some((_, codes)) = line.split_once("// expect: hazard-").map(|(a, c)| (a, format!("hazard-{c}"))) {
            v.extend(codes.split(',').map(|c| (c.trim().to_string(), i + 1)));
        }
    }
    v.sort();
    v
}

fn suite() -> Vec<(String, String)> {
    let dir = root().join("tests/hazards");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("tests/hazards")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "rtsl"))
        .collect();
    files.sort();
    files
        .into_iter()
        .map(|p| {
            let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
            (stem.clone(), format!("tests/hazards/{stem}.rtsl"))
        })
        .collect()
}

#[test]
fn every_hazard_code_has_its_file_with_true_positives() {
    let stems: Vec<String> = suite().into_iter().map(|(s, _)| s).collect();
    for code in Code::ALL.iter().filter(|c| c.as_str().starts_with("hazard-")) {
        assert!(stems.iter().any(|s| s == code.as_str()), "no tests/hazards/{code}.rtsl");
        let text = std::fs::read_to_string(root().join(format!("tests/hazards/{code}.rtsl"))).unwrap();
        assert!(expected(&text).iter().any(|(c, _)| c == code.as_str()), "{code}: no true positive");
        assert_eq!(code.severity(), rtsl_compiler::Severity::Warning, "{code}");
    }
}

#[test]
fn each_file_reports_exactly_its_marked_lines() {
    for (stem, rel) in suite() {
        let a = analyze_repo_file(&rel);
        let text = std::fs::read_to_string(root().join(&rel)).unwrap();
        let got = found(&a, &hazards(&a, stem == "hazard-f16-range"));
        assert_eq!(got, expected(&text), "{rel}: found (left) against marked (right)");
    }
}

#[test]
fn each_offered_fix_removes_its_warning() {
    let mut fixes = 0;
    for (stem, rel) in suite() {
        let a = analyze_repo_file(&rel);
        let text = std::fs::read_to_string(root().join(&rel)).unwrap();
        let f16 = stem == "hazard-f16-range";
        for d in hazards(&a, f16) {
            let Some(fix) = d.fixes.first() else { continue };
            let line = a.sources.line_col(d.primary.span).0;
            let mut fixed = text.clone();
            let mut edits = fix.edits.clone();
            edits.sort_by_key(|e| std::cmp::Reverse(e.span.start));
            for e in edits {
                fixed.replace_range(e.span.start as usize..e.span.end as usize, &e.replacement);
            }
            let b = rtsl_compiler::analyze_str(&fixed);
            let after = found(&b, &hazards(&b, f16));
            assert!(
                !after.contains(&(d.code.to_string(), line)),
                "{rel}:{line}: `{}` leaves {} ({after:?})",
                fix.message,
                d.code
            );
            fixes += 1;
        }
    }
    assert!(fixes >= 10, "only {fixes} fixes offered");
}

/// The corpus's hazards are the documented true positives, and nothing else:
/// the flame divides by `sqrt(v)`, zero at the flame's tip (v = 0), and the
/// clamp after it meets the NaN of `inf * 0` there (docs/language.md).
#[test]
fn the_corpus_reports_only_its_documented_hazards() {
    let documented = [("flame", "hazard-div-zero", 114), ("flame", "hazard-nan-operand", 115)];
    let mut all = Vec::new();
    for stem in CORPUS {
        let a = analyze_repo_file(&format!("examples/{stem}.rtsl"));
        for (code, line) in found(&a, &hazards(&a, false)) {
            all.push((*stem, code, line));
        }
    }
    let documented: Vec<(&str, String, usize)> = documented.iter().map(|&(s, c, l)| (s, c.to_string(), l)).collect();
    assert_eq!(all, documented);
    let flame = std::fs::read_to_string(root().join("examples/flame.rtsl")).unwrap();
    assert!(flame.lines().nth(113).unwrap().contains("1.0/sqrt(v)"), "line 114 is the division");
}
