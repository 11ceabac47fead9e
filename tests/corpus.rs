//! The five shaders of the reference chapter: zero diagnostics, frequency
//! maps that agree with the chapter, and the listings as printed.

use rtsl_compiler::freqmap;
use rtsl_tests::{analyze_repo_file, summarize, CORPUS};

fn map(stem: &str) -> freqmap::FrequencyMap {
    let a = analyze_repo_file(&format!("examples/{stem}.rtsl"));
    let shader = a.select_shader(None).expect("one surface shader");
    freqmap::build(&a, shader)
}

/// (frequency, perlight) of the shader-level declaration `name`.
fn freq_of(m: &freqmap::FrequencyMap, name: &str) -> (&'static str, bool) {
    let d = m
        .declarations
        .iter()
        .find(|d| d.name == name && d.function.as_deref() == Some(m.shader.as_str()))
        .unwrap_or_else(|| panic!("{name} not in the map of {}", m.shader));
    (d.frequency.expect("called"), d.perlight.expect("called"))
}

#[test]
fn corpus_has_zero_diagnostics() {
    for stem in CORPUS {
        let a = analyze_repo_file(&format!("examples/{stem}.rtsl"));
        assert_eq!(summarize(&a), Vec::<String>::new(), "{stem}");
    }
}

#[test]
fn frequencies_agree_with_the_chapter() {
    let m = map("anisotropic1");
    for v in ["Pey4", "Ldir", "aniso_uv"] {
        assert_eq!(freq_of(&m, v), ("vertex", false), "anisotropic1 {v}");
    }
    for v in ["surf", "anisotrp"] {
        assert_eq!(freq_of(&m, v), ("fragment", false), "anisotropic1 {v}");
    }
    let m = map("anisotropic2");
    assert_eq!(freq_of(&m, "surf_uv"), ("vertex", false));
    assert_eq!(freq_of(&m, "surf"), ("fragment", false));
    assert_eq!(freq_of(&m, "aniso_uv"), ("vertex", true));
    assert_eq!(freq_of(&m, "anisotrp"), ("fragment", true));
    let m = map("flame");
    assert_eq!(freq_of(&m, "freqscale"), ("constant", false));
    for v in ["framediff", "timeval", "ocoord1"] {
        assert_eq!(freq_of(&m, v), ("primitive group", false), "flame {v}");
    }
    for v in ["T", "L1offset", "turb"] {
        assert_eq!(freq_of(&m, v), ("fragment", false), "flame {v}");
    }
    let m = map("volume");
    assert_eq!(freq_of(&m, "worldToTex"), ("primitive group", false));
    assert_eq!(freq_of(&m, "uvw"), ("vertex", false));
    assert!(freq_of(&m, "Hobj").1, "Hobj is perlight");
    assert_eq!(freq_of(&m, "color"), ("fragment", false));
    let m = map("applytexture");
    assert_eq!(freq_of(&m, "uv_vert"), ("vertex", false));
    assert_eq!(freq_of(&m, "uv_frag"), ("fragment", false));
}

#[test]
fn inlined_functions_get_one_entry_per_call_site() {
    let m = map("flame");
    let t: Vec<_> =
        m.declarations.iter().filter(|d| d.function.as_deref() == Some("noise3D") && d.name == "T").collect();
    assert_eq!(t.len(), 4, "noise3D is called four times");
    let mut sites: Vec<usize> = t.iter().map(|d| d.call_site.as_ref().expect("called").line).collect();
    sites.dedup();
    assert_eq!(sites.len(), 4, "four distinct call sites");
    // `abs` is called from noise3D (4x), from the shader body (2x).
    let abs = m.declarations.iter().filter(|d| d.function.as_deref() == Some("abs")).count();
    assert_eq!(abs, 6);
    // A nested instantiation records the whole path.
    let nested = m.declarations.iter().find(|d| d.function.as_deref() == Some("abs") && d.call_path.len() == 2);
    assert!(nested.is_some(), "abs inside noise3D has a two-call path");
}

#[test]
fn uncalled_functions_have_null_frequency() {
    let m = map("volume");
    let v4: Vec<_> =
        m.declarations.iter().filter(|d| d.function.as_deref() == Some("objectspace") && d.ty == "float4").collect();
    assert_eq!(v4.len(), 1);
    assert_eq!(v4[0].frequency, None);
    assert_eq!(v4[0].perlight, None);
}

#[test]
fn frequency_maps_snapshot() {
    for stem in CORPUS {
        let m = map(stem);
        let lines: Vec<String> = m
            .declarations
            .iter()
            .map(|d| {
                let freq = d.frequency.unwrap_or("null");
                let pl = if d.perlight == Some(true) { " perlight" } else { "" };
                let path: Vec<String> = d.call_path.iter().map(|p| format!("{}:{}", p.line, p.column)).collect();
                let via = if path.is_empty() { String::new() } else { format!(" via {}", path.join(" > ")) };
                format!(
                    "{}:{} {} {} {} = {freq}{pl} in {}{via}",
                    d.line,
                    d.column,
                    d.kind,
                    d.ty,
                    d.name,
                    d.function.as_deref().unwrap_or("-")
                )
            })
            .collect();
        insta::assert_snapshot!(format!("frequencies_{stem}"), lines.join("\n"));
    }
}

#[test]
fn listings_as_printed_report_exactly_the_two_typos() {
    let flame = analyze_repo_file("tests/fixtures/printed/flame.rtsl");
    assert_eq!(
        summarize(&flame),
        vec![
            "name-undefined 132:32 cannot find `ledgedensity` in this scope",
            "name-undefined 133:28 cannot find `ledgedensity` in this scope",
        ]
    );
    for d in &flame.diagnostics {
        assert_eq!(d.primary.message, "did you mean `edgedensity`?");
        assert_eq!(d.fixes[0].edits[0].replacement, "edgedensity");
    }
    let volume = analyze_repo_file("tests/fixtures/printed/volume.rtsl");
    assert_eq!(summarize(&volume), vec!["name-undefined 46:30 cannot find `C1` in this scope"]);
    let d = &volume.diagnostics[0];
    assert_eq!(d.primary.message, "did you mean `Cl`?");
    assert_eq!(d.fixes[0].edits[0].replacement, "Cl", "the look-alike ranks first");
}
