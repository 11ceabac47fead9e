//! Programs that once checked clean and compiled to the wrong thing, each
//! pinned to the exact value or text it must compile to. (Programs that
//! must be refused are cases of `diagnostics.rs`.)

use rtsl_compiler::backend::{emit, Target};
use rtsl_compiler::ir::eval::{color, Inputs};
use rtsl_compiler::ir::numerics::{FragmentInputs, NoTextures, Precision, Value};
use rtsl_compiler::ir::Predefined;
use rtsl_compiler::lower::LightBinding;
use rtsl_tests::peers::{validate_glsl, validate_wgsl};

fn lowered(src: &str) -> (rtsl_compiler::Analysis, rtsl_compiler::ir::Program) {
    let a = rtsl_compiler::analyze_str(src);
    assert_eq!(a.errors(), 0, "{:?}", rtsl_tests::summarize(&a));
    let p = a
        .lower(a.select_shader(None).unwrap(), &[LightBinding::default_light()])
        .unwrap_or_else(|d| panic!("does not lower: {d:?}"));
    (a, p)
}

/// WGSL and GLSL of `p`, each validated by its peer tool.
fn emitted(name: &str, a: &rtsl_compiler::Analysis, p: &rtsl_compiler::ir::Program) -> (String, String, String) {
    let (wgsl, _, _) = emit(p, &a.sources, Target::Wgsl);
    validate_wgsl(name, &wgsl);
    let (v, f, _) = emit(p, &a.sources, Target::Glsl);
    validate_glsl(name, "vert", &v);
    validate_glsl(name, "frag", &f);
    (wgsl, v, f)
}

/// The colour with the shader's parameters set to `params` (and the
/// vertex at the origin, transformed by the identity).
fn shade(p: &rtsl_compiler::ir::Program, params: Vec<Value>) -> Vec<f64> {
    let mut inputs = Inputs { params, ..Inputs::default() };
    let rows: Vec<Value> =
        (0..4).map(|i| Value::vector(&[0, 1, 2, 3].map(|j| f64::from(u8::from(i == j)))).unwrap()).collect();
    let identity = rtsl_compiler::ir::numerics::construct(&rows, true, Precision::F64).unwrap();
    inputs.predefined.insert(Predefined::ApiMvp, identity);
    inputs.predefined.insert(Predefined::ApiPosition, Value::vector(&[0.0, 0.0, 0.0, 1.0]).unwrap());
    match color(p, &inputs, Precision::F64, &NoTextures, &FragmentInputs::default()) {
        Ok(Value::Float(v)) => v.as_slice().to_vec(),
        other => panic!("colour: {other:?}"),
    }
}

/// Indices folded from built-ins, constants and functions select the right
/// component everywhere (they were all compiled as component 0).
#[test]
fn folded_indices_select_their_component() {
    let (a, p) = lowered(
        "constant float IDX = floor(2.7);
constant float J = max(1, 3);
float one(float x) { return x - 1; }
surface shader float4 s(float4 uv) {
    return {uv[IDX], uv[J], uv[IDX + 1], uv[abs(-1)] + uv[one(1)]};
}
",
    );
    let uv = Value::vector(&[10.0, 11.0, 12.0, 13.0]).unwrap();
    assert_eq!(shade(&p, vec![uv]), vec![12.0, 13.0, 13.0, 21.0]);
    let (wgsl, _, _) = emit(&p, &a.sources, Target::Wgsl);
    for want in ["[2]", "[3]", "[1]", "[0]"] {
        assert!(wgsl.contains(want), "WGSL reads {want}:\n{wgsl}");
    }
    validate_wgsl("indices", &wgsl);
}

/// A constant built-in result is folded into the program, not uploaded.
#[test]
fn constant_calls_are_folded_not_uploaded() {
    let (a, p) = lowered(
        "surface shader float4 s(float4 uv) {
    float3 k = rgb(normalize({3, 0, 4, 0}));
    return {k, 1} * uv;
}
",
    );
    let plan = rtsl_compiler::backend::plan::plan(&p);
    assert!(plan.uniforms.iter().all(|u| u.source != "host"), "{:?}", plan.uniforms);
    let uv = Value::vector(&[1.0, 1.0, 1.0, 1.0]).unwrap();
    assert_eq!(shade(&p, vec![uv]), vec![0.6, 0.0, 0.8, 1.0]);
    let (wgsl, _, _) = emit(&p, &a.sources, Target::Wgsl);
    assert!(wgsl.contains("0.6, 0.0, 0.8"), "{wgsl}");
}

/// `ddy` is taken upwards, the direction of `xyz_screen`'s y, on targets
/// whose window y grows downwards.
#[test]
fn ddy_follows_the_lower_left_convention() {
    let (a, p) = lowered(
        "surface shader float4 s(float4 uv) {
    fragment float4 f = uv;
    return {ddx(f[0]), ddy(f[1]), 0, 1};
}
",
    );
    let (wgsl, _, f) = emitted("ddy", &a, &p);
    assert!(wgsl.contains("(-dpdy(") && wgsl.contains("dpdx(") && !wgsl.contains("-dpdx("), "{wgsl}");
    assert!(f.contains("(-dFdy(") && !f.contains("-dFdx("), "{f}");
}

/// A literal beyond the f32 range is the largest float on every target and
/// in the reference (it was the largest float in WGSL/GLSL but 0 in ARB/NV).
#[test]
fn overflowing_literals_are_the_largest_float_everywhere() {
    let a = rtsl_compiler::analyze_str("surface shader float4 s(float4 uv) {\n    return uv * 1e39;\n}\n");
    assert_eq!(a.errors(), 0);
    let p = a.lower(a.select_shader(None).unwrap(), &[LightBinding::default_light()]).unwrap();
    let uv = Value::vector(&[1.0, -1.0, 0.5, 0.0]).unwrap();
    let max = f32::MAX as f64;
    assert_eq!(shade(&p, vec![uv]), vec![max, -max, max * 0.5, 0.0]);
    let (wgsl, _, _) = emit(&p, &a.sources, Target::Wgsl);
    assert!(wgsl.contains("(vin.p_uv * 3.4028235e38)"), "{wgsl}");
    let files = rtsl_compiler::backend::artifacts(&p, &a.sources, rtsl_compiler::backend::Artifact::Arb).unwrap();
    assert!(
        files[0].1.contains("PARAM c0 = {3.4028235e38, 3.4028235e38, 3.4028235e38, 3.4028235e38};"),
        "{}",
        files[0].1
    );
}

/// Matrices crossing from the vertex to the fragment stage, and a matrix
/// vertex attribute: one location per column (WGSL cannot pass a matrix at
/// all, GLSL's take several locations that must not overlap).
#[test]
fn matrices_cross_stages_one_location_per_column() {
    let (a, p) = lowered(
        "surface shader float4 s(float4 uv, vertex matrix4 m) {
    matrix3 vm = {{N[0], 0, 0}, {0, 1, 0}, {0, 0, 1}};
    fragment matrix3 fmx = vm;
    fragment matrix4 fm = m;
    return {fmx * rgb(uv), 1} + fm * ddx(uv);
}
",
    );
    let plan = rtsl_compiler::backend::plan::plan(&p);
    let slots = |v: &[(u32, &str)]| {
        let mut used = Vec::new();
        for &(location, ty) in v {
            used.extend((0..rtsl_compiler::backend::plan::locations(ty)).map(|i| location + i));
        }
        let n = used.len();
        used.sort_unstable();
        used.dedup();
        (n, used.len())
    };
    let interps: Vec<(u32, &str)> = plan.interpolants.iter().map(|i| (i.location, i.ty)).collect();
    let attrs: Vec<(u32, &str)> = plan.attributes.iter().map(|i| (i.location, i.ty)).collect();
    let (n, distinct) = slots(&interps);
    assert_eq!(n, distinct, "interpolant locations overlap: {interps:?}");
    assert!(n >= 8, "two matrices cross: {interps:?}");
    let (n, distinct) = slots(&attrs);
    assert_eq!(n, distinct, "attribute locations overlap: {attrs:?}");
    let (wgsl, _, _) = emitted("matrix-io", &a, &p);
    assert!(wgsl.contains("p_m_c3: vec4<f32>"), "{wgsl}");
}

/// Constant operations whose value is infinite or NaN are not folded; WGSL
/// must still not evaluate them when the shader is created (naga rejected
/// `1.0 / 0.0` and a lookup at a constant projective coordinate with q = 0).
#[test]
fn non_finite_constants_stay_run_time_values_in_wgsl() {
    let (a, p) = lowered(
        "surface shader float4 s(float4 uv, texref t) {
    float4 c = texture(t, {0.5, -2, 1, 0});
    return {1 / 0, log2(0), sqrt(-1), 0} * uv + c;
}
",
    );
    let (wgsl, _, _) = emitted("non-finite", &a, &p);
    assert!(wgsl.contains("rtsl_keep_"), "{wgsl}");
}

/// Inputs the reference defines but GPUs leave undefined are guarded where
/// the arguments are not known safe: `clamp` with lo > hi is `min(max())`,
/// `rsqrt(±0)` is ±∞, `pow(0, 0)` is 1 (docs/numerics.md).
#[test]
fn undefined_gpu_inputs_are_guarded() {
    let (a, p) = lowered(
        "surface shader float4 s(float4 uv, float4 lo) {
    float3 v = rgb(uv);
    float4 c = clamp(uv, lo, uv[2]);
    float4 safe = clamp(uv, 0, 1) + pow(uv, 2) + rsqrt(4);
    return c + {rsqrt(v), uv[3]} + pow(uv, lo) + {rsqrt(uv[0]), 0, 0, pow(uv[1], uv[2])} + safe;
}
",
    );
    let (wgsl, v, _) = emitted("guards", &a, &p);
    assert!(wgsl.contains("min(max("), "clamp with run-time bounds: {wgsl}");
    assert!(wgsl.contains("clamp(vin.p_uv, vec4<f32>(0.0), vec4<f32>(1.0))") || wgsl.contains("clamp("), "{wgsl}");
    assert!(wgsl.contains("select(inverseSqrt("), "rsqrt guarded: {wgsl}");
    assert!(wgsl.contains("select(pow("), "pow guarded: {wgsl}");
    assert!(wgsl.contains("pow(vin.p_uv, vec4<f32>(2.0))"), "a non-zero constant exponent is not guarded: {wgsl}");
    assert!(v.contains("min(max(") && v.contains("mix(inversesqrt("), "{v}");
}

/// A light shader's texref parameter is a texture of the program, one per
/// bound light (it was declared as a `bool` uniform and sampled under an
/// undefined name).
#[test]
fn a_light_shaders_texture_is_bound_per_light() {
    let a = rtsl_compiler::analyze_str(
        "light shader float4 spot(texref cookie, float4 lc) {
    return lc * texture(cookie, {L[0], L[1]});
}
surface shader float4 s() {
    return integrate(Cl * max(dot(N, L), 0));
}
",
    );
    assert_eq!(a.errors(), 0, "{:?}", rtsl_tests::summarize(&a));
    let spot = a.shaders(rtsl_compiler::syntax::ast::FnKind::LightShader)[0];
    let light = |x: f64| LightBinding { shader: Some(spot), position: [x, 0.0, 1.0, 1.0], values: Vec::new() };
    let p = a.lower(a.select_shader(Some("s")).unwrap(), &[light(1.0), light(-1.0)]).unwrap();
    let (wgsl, _, frag) = emitted("light-texture", &a, &p);
    let plan = rtsl_compiler::backend::plan::plan(&p);
    let names: Vec<&str> = plan.textures.iter().map(|t| t.name.as_str()).collect();
    assert_eq!(names, ["light0_p_cookie", "light1_p_cookie"]);
    assert!(plan.uniforms.iter().all(|u| !u.name.contains("cookie")), "{:?}", plan.uniforms);
    assert!(wgsl.contains("textureSample(light1_p_cookie_tex, light1_p_cookie_smp"), "{wgsl}");
    assert!(frag.contains("uniform sampler2D light0_p_cookie;"), "{frag}");
    let arb = rtsl_compiler::backend::arb::emit_arb(&p, &plan).unwrap();
    assert!(arb.fragment.contains("texture[0], 2D") && arb.fragment.contains("texture[1], 2D"), "{}", arb.fragment);
}
