use rtsl_compiler::*;

fn pos(a: &Analysis, s: Span) -> String {
    let f = a.sources.get(s.file);
    let (l1, c1) = f.line_col(s.start);
    let (l2, c2) = f.line_col(s.end);
    format!("{l1}:{c1}-{l2}:{c2}")
}

fn dump(a: &Analysis) {
    for d in &a.diagnostics {
        println!("  {} {} {:?} [{}]", d.code, pos(a, d.primary.span), d.message, d.primary.message);
        for s in &d.secondary { println!("     sec {} {:?}", pos(a, s.span), s.message); }
        for n in &d.notes { println!("     note {:?}", n); }
        for f in &d.fixes { for e in &f.edits { println!("     fix {:?} {} {:?}", f.message, pos(a, e.span), e.replacement); } }
    }
}

#[test]
fn scratch() {
    let text = std::fs::read_to_string("/tmp/scratch/in.txt").unwrap();
    for src in text.split("\n=====\n") {
        println!("---- {src}");
        dump(&analyze_str(src));
    }
}

#[test]
fn scratch_mutations() {
    let mut seen = std::collections::BTreeMap::new();
    for stem in rtsl_tests::CORPUS {
        let text = std::fs::read_to_string(format!("{}/examples/{stem}.rtsl", rtsl_tests::root().display())).unwrap();
        let idx: Vec<usize> = text.char_indices().map(|(i, _)| i).collect();
        for (k, &i) in idx.iter().enumerate() {
            if k % 3 != 0 { continue; }
            let c = text[i..].chars().next().unwrap();
            if c.is_whitespace() { continue; }
            let mut variants = vec![format!("{}{}", &text[..i], &text[i + c.len_utf8()..])];
            for ins in [";", "(", "}", "=", ","] { if k % 15 == 0 { variants.push(format!("{}{}{}", &text[..i], ins, &text[i..])); } }
            for v in variants {
                let a = analyze_str(&v);
                for d in &a.diagnostics {
                    if matches!(d.code, Code::SyntaxError | Code::SyntaxMissing) {
                        let mut all = vec![d.message.clone(), d.primary.message.clone()];
                        all.extend(d.secondary.iter().map(|l| l.message.clone()));
                        all.extend(d.fixes.iter().map(|f| f.message.clone()));
                        let bad = all.iter().any(|m| m.contains("ERROR") || m.contains("MISSING") || m.contains('_'));
                        if bad { seen.entry(d.message.clone()).or_insert(d.primary.message.clone()); }
                    }
                }
            }
        }
    }
    for (k, v) in &seen { println!("{k:?} [{v}]"); }
}
