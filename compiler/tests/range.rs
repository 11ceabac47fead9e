//! Range analysis on lowered shaders: each hazard is found where an
//! operand's range reaches it (true positives) and not where the source
//! already guards it (near misses), and the ranges hold every value the
//! reference interpreter computes for inputs inside the input ranges.

use rtsl_compiler::ir::range::{analyse, language_input, HazardKind, Interval};
use rtsl_compiler::ir::Program;
use rtsl_compiler::lower::LightBinding;

fn program(body: &str) -> Program {
    let text = format!(
        "surface shader float4 s(float4 uv, primitive group float k, primitive group clampf c, texref t) {{\n{body}\n}}\n"
    );
    let a = rtsl_compiler::analyze_str(&text);
    assert_eq!(a.errors(), 0, "{text}\n{:?}", a.diagnostics);
    let f = a.select_shader(None).unwrap();
    a.lower(f, &[LightBinding::default_light()]).unwrap()
}

fn hazards(body: &str) -> Vec<HazardKind> {
    let p = program(body);
    analyse(&p, &language_input).hazards.into_iter().map(|h| h.kind).collect()
}

#[test]
fn each_hazard_is_found_where_its_operand_reaches_it() {
    use HazardKind::*;
    let cases = [
        ("fragment float v = uv[1]; return {1.0 / v, 0, 0, 1};", DivByZero),
        ("fragment float v = uv[1]; return {sqrt(v), 0, 0, 1};", SqrtNegative),
        ("fragment float v = uv[1]; return {rsqrt(v), 0, 0, 1};", RsqrtNonPositive),
        ("fragment float v = uv[1]; return {rcp(v), 0, 0, 1};", RcpZero),
        ("fragment float v = uv[1]; return {log2(v), 0, 0, 1};", LogNonPositive),
        ("fragment float v = uv[1]; return {pow(v, 2.5), 0, 0, 1};", PowNegativeBase),
        (
            "fragment float3 d = {uv[0], uv[1], 0}; float3 n = normalize(d); return {n[0], n[1], n[2], 1};",
            NormalizeZero,
        ),
        // The flame's: a texture value in [0, 1] can be 0.
        ("fragment float v = texture(t, {uv[0], uv[1]})[0]; return {1.0 / sqrt(v), 0, 0, 1};", DivByZero),
        // A clampf can be 0.
        ("return {1.0 / c, 0, 0, 1};", DivByZero),
    ];
    for (body, kind) in cases {
        let found = hazards(body);
        assert!(found.contains(&kind), "{body}: {found:?}, not {kind:?}");
    }
}

#[test]
fn guarded_operations_are_not_hazards() {
    let near_misses = [
        "fragment float v = uv[1]; return {1.0 / max(v, 0.001), 0, 0, 1};",
        "fragment float v = uv[1]; return {sqrt(clamp01(v)), 0, 0, 1};",
        "fragment float v = uv[1]; return {sqrt(abs(v)), 0, 0, 1};",
        "fragment float v = uv[1]; return {log2(max(v, 0.5)), 0, 0, 1};",
        "fragment float v = texture(t, {uv[0], uv[1]})[0]; return {1.0 / (v + 0.5), 0, 0, 1};",
        "fragment float v = texture(t, {uv[0], uv[1]})[0]; return {pow(v, 2.2), 0, 0, 1};",
        "fragment float3 d = {1, uv[1], 0}; float3 n = normalize(d); return {n[0], n[1], n[2], 1};",
        "return {1.0 / (c + 1), sqrt(c), 0, 1};",
    ];
    for body in near_misses {
        assert_eq!(hazards(body), vec![], "{body}");
    }
}

#[test]
fn ranges_follow_the_operations() {
    let p = program(
        "fragment float v = texture(t, {uv[0], uv[1]})[0]; return {v * 2 - 1, sin(k), clamp(uv[0], -3, 5), 1};",
    );
    let r = analyse(&p, &language_input);
    let out = r.values[p.color.0 as usize].clone().unwrap();
    assert_eq!(out[0], Interval::new(-1.0, 1.0));
    // sin of an unbounded value: in [-1, 1], or NaN should it be infinite.
    assert_eq!((out[1].lo, out[1].hi, out[1].nan), (-1.0, 1.0, true));
    assert_eq!(out[2], Interval::new(-3.0, 5.0));
    assert_eq!(out[3], Interval::point(1.0));
}
