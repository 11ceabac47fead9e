//! Deformation shaders (the corpus has none): checked like surface shaders,
//! with predefined `__` names only and a result of at most vertex frequency.

use rtsl_compiler::freqmap;
use rtsl_tests::{analyze_repo_file, summarize};

#[test]
fn ripple_checks_clean_and_runs_per_vertex() {
    let a = analyze_repo_file("tests/fixtures/deformation/wave.rtsl");
    assert_eq!(summarize(&a), Vec::<String>::new());
    let ripple = a.select_shader(Some("ripple")).expect("ripple exists");
    let m = freqmap::build(&a, ripple);
    let freq = |n: &str| {
        m.declarations.iter().find(|d| d.name == n && d.function.as_deref() == Some("ripple")).and_then(|d| d.frequency)
    };
    assert_eq!(freq("time"), Some("primitive group"));
    assert_eq!(freq("uv"), Some("vertex"), "unqualified float parameters default to vertex");
    assert_eq!(freq("phase"), Some("vertex"));
    assert_eq!(freq("offset"), Some("vertex"));
    assert_eq!(a.freq.results.get(&ripple).map(|f| f.level.as_str()), Some("vertex"));
}

#[test]
fn several_shaders_need_a_choice_only_when_ambiguous() {
    let a = analyze_repo_file("tests/fixtures/deformation/wave.rtsl");
    // One surface shader: chosen by default even beside a deformation shader.
    let s = a.select_shader(None).expect("the only surface shader");
    assert_eq!(a.ast.function(s).name.name, "checker");
    assert!(a.select_shader(Some("nope")).is_err());
}

#[test]
fn texture_in_a_deformation_shader_is_a_stage_error() {
    let a = analyze_repo_file("tests/fixtures/deformation/textured.rtsl");
    assert_eq!(
        summarize(&a),
        vec![
            "freq-stage-output 6:12 a deformation shader's position must be computed per vertex, but this is fragment"
        ]
    );
    let d = &a.diagnostics[0];
    let labels: Vec<&str> = d.secondary.iter().map(|l| l.message.as_str()).collect();
    assert!(labels.contains(&"`texture` lookups are always per fragment"), "{labels:?}");
}

#[test]
fn deformation_context_has_no_surface_variables() {
    let a = rtsl_compiler::analyze_str("deformation shader float4 d() { return P; }");
    assert_eq!(
        summarize(&a),
        vec!["name-not-in-context 1:40 predefined variable `P` is not available in a deformation shader"]
    );
}
