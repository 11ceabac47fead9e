//! Range analysis on lowered shaders: what makes a hazard reportable, the
//! ranges and lengths it computes. (Soundness against the interpreter is
//! checked on random programs by tests/differential.rs.)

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

/// The same operations on an operand nothing is known of (a vertex
/// attribute) and on one with a bound holding the bad value (a texture
/// result): only the second is a hazard. (The suite of true positives and
/// near misses per hazard is tests/hazards/.)
#[test]
fn a_hazard_needs_a_bound_that_holds_the_bad_value() {
    use HazardKind::*;
    let cases = [
        ("1.0 / v", DivByZero),
        ("sqrt(v - 0.5)", SqrtNegative),
        ("rsqrt(v)", RsqrtNonPositive),
        ("rcp(v)", RcpZero),
        ("log2(v)", LogNonPositive),
        ("pow(v - 0.5, 2.5)", PowNegativeBase),
        ("normalize({v, v, v})[0]", NormalizeZero),
    ];
    for (e, kind) in cases {
        let unknown = format!("fragment float v = uv[1]; return {{{e}, 0, 0, 1}};");
        assert_eq!(hazards(&unknown), vec![], "{unknown}");
        let bounded = format!("fragment float v = texture(t, {{uv[0], uv[1]}})[0]; return {{{e}, 0, 0, 1}};");
        assert_eq!(hazards(&bounded), vec![kind], "{bounded}");
    }
    // A clampf parameter is bounded by its type.
    assert_eq!(hazards("return {1.0 / c, 0, 0, 1};"), vec![DivByZero]);
}

/// Unit vectors keep their length through negation, scaling and
/// interpolation, and sums of them are bounded by the triangle inequality.
#[test]
fn vector_lengths_are_tracked_for_unit_vectors() {
    let p = program("vertex float3 n = __normal; fragment float3 m = -2 * n; float3 s = m + __normal; return {s, 1};");
    let r = analyse(&p, &language_input);
    let lengths: Vec<Interval> = r.lengths.iter().flatten().copied().collect();
    assert!(lengths.contains(&Interval::point(1.0)), "{lengths:?}");
    assert!(lengths.contains(&Interval::point(2.0)), "-2 n: {lengths:?}");
    assert!(lengths.contains(&Interval::new(1.0, 3.0)), "|-2n + n'| in [1, 3]: {lengths:?}");
    assert_eq!(hazards("float3 d = normalize(-2 * __normal + __normal); return {d, 1};"), vec![]);
    assert_eq!(
        hazards("float3 d = normalize(__normal - __normal * c); return {d, 1};"),
        vec![HazardKind::NormalizeZero]
    );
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
