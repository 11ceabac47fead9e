//! Every corpus shader through every back end, validated by the peer
//! tools: naga for WGSL, glslangValidator for GLSL.

use std::path::{Path, PathBuf};

use rtsl_compiler::backend::{emit, Target};
use rtsl_compiler::binding::{parse_light, resolve};
use rtsl_compiler::ir::{Op, Program};
use rtsl_compiler::lower::LightBinding;
use rtsl_compiler::syntax::ast::Level;
use rtsl_compiler::{analyze, Analysis, Options};
use rtsl_tests::peers::{validate_glsl, validate_wgsl};
use rtsl_tests::{analyze_repo_file, root, RepoLoader, CORPUS};

#[test]
fn corpus_compiles_to_valid_wgsl_and_glsl() {
    for stem in CORPUS {
        let a = analyze_repo_file(&format!("examples/{stem}.rtsl"));
        let shader = a.select_shader(None).unwrap();
        let p = a.lower(shader, &[LightBinding::default_light()]).unwrap_or_else(|d| panic!("{stem}: {d:?}"));
        let (wgsl, _, _) = emit(&p, &a.sources, Target::Wgsl);
        validate_wgsl(stem, &wgsl);
        let (vert, frag, _) = emit(&p, &a.sources, Target::Glsl);
        validate_glsl(stem, "vert", &vert);
        validate_glsl(stem, "frag", &frag);
    }
}

/// A corpus shader with light shaders from the corpus files available.
fn with_light_files(stem: &str) -> Analysis {
    let rel = format!("examples/{stem}.rtsl");
    let text = std::fs::read_to_string(root().join(&rel)).unwrap();
    let mut light_files: Vec<PathBuf> = Vec::new();
    for f in ["examples/anisotropic2.rtsl", "examples/volume.rtsl"] {
        if f != rel {
            light_files.push(PathBuf::from(f));
        }
    }
    let options = Options { light_files, ..Options::default() };
    let a = analyze(Path::new(&rel), text, &RepoLoader, &options);
    assert_eq!(a.errors(), 0, "{stem}: {:?}", a.diagnostics.first());
    a
}

fn lights(a: &Analysis, specs: &[&str]) -> Vec<LightBinding> {
    let specs: Vec<_> = specs.iter().map(|s| parse_light(s).unwrap()).collect();
    resolve(a, &specs).unwrap()
}

const SIMPLE: &str = "simple_light:position=[0,0,5,1],lightcolor=[1,1,1,1],ac=1,al=0.01";
const SIMPLE2: &str = "simple_light:position=[-3,2,1,0],lightcolor=[0.5,0.4,0.3,1],ac=1,al=0.1";
const CONSTANT: &str = "constant_light:position=[1,1,1,0],color=[0.9,0.9,1,1]";

#[test]
fn corpus_with_one_and_two_bound_lights_validates() {
    for stem in CORPUS {
        let a = with_light_files(stem);
        let shader = a.select_shader(None).unwrap();
        for (label, specs) in [
            ("simple", vec![SIMPLE]),
            ("simple x2", vec![SIMPLE, SIMPLE2]),
            ("constant", vec![CONSTANT]),
            ("constant x2", vec![CONSTANT, CONSTANT]),
            ("mixed", vec![SIMPLE, CONSTANT]),
        ] {
            let name = format!("{stem} ({label})");
            let p = a.lower(shader, &lights(&a, &specs)).unwrap_or_else(|d| panic!("{name}: {d:?}"));
            assert_eq!(p.lights.len(), specs.len());
            validate_wgsl(&name, &emit(&p, &a.sources, Target::Wgsl).0);
            let (v, f, _) = emit(&p, &a.sources, Target::Glsl);
            let file = format!("{stem}_{}", label.replace(' ', "_"));
            validate_glsl(&file, "vert", &v);
            validate_glsl(&file, "frag", &f);
        }
    }
}

/// Work per stage: built-in calls and arithmetic, by name.
fn work(p: &Program, stage: Level) -> std::collections::BTreeMap<String, usize> {
    let live = p.live();
    let mut m = std::collections::BTreeMap::new();
    for (i, n) in p.nodes.iter().enumerate() {
        if !live[i] || n.stage != stage {
            continue;
        }
        let k = match &n.op {
            Op::Call(f, _) => f.to_string(),
            Op::Binary(op, ..) => op.as_str().to_string(),
            _ => continue,
        };
        *m.entry(k).or_insert(0) += 1;
    }
    m
}

#[test]
fn anisotropic1_and_anisotropic2_with_simple_light_do_the_same_work() {
    let a1 = analyze_repo_file("examples/anisotropic1.rtsl");
    let p1 = a1.lower(a1.select_shader(None).unwrap(), &[LightBinding::default_light()]).unwrap();
    let a2 = analyze_repo_file("examples/anisotropic2.rtsl");
    let p2 = a2
        .lower(a2.select_shader(None).unwrap(), &lights(&a2, &["simple_light:position=[0,0,5,1],ac=1,al=0.01"]))
        .unwrap();
    // The same built-in work per stage: normalize, dot, length, max, texture.
    let calls = |m: std::collections::BTreeMap<String, usize>| {
        // `rgb` and `alpha` are swizzles: free on the hardware.
        m.into_iter()
            .filter(|(k, _)| k.chars().all(|c| c.is_ascii_alphabetic()) && k != "rgb" && k != "alpha")
            .collect::<Vec<_>>()
    };
    assert_eq!(calls(work(&p1, Level::Vertex)), calls(work(&p2, Level::Vertex)), "vertex built-ins");
    assert_eq!(calls(work(&p1, Level::Fragment)), calls(work(&p2, Level::Fragment)), "fragment built-ins");
    // Arithmetic differs only by `a / b` versus `a * (1 / b)`.
    let ops = |p: &Program, s| {
        let w = work(p, s);
        ["+", "-", "*", "/"].iter().map(|o| w.get(*o).copied().unwrap_or(0)).sum::<usize>()
    };
    let (v1, v2) = (ops(&p1, Level::Vertex), ops(&p2, Level::Vertex));
    assert!(v1.abs_diff(v2) <= 2, "vertex arithmetic {v1} vs {v2}");
    assert_eq!(ops(&p1, Level::Fragment), ops(&p2, Level::Fragment), "fragment arithmetic");
    // The same interfaces between the stages.
    let (_, _, plan1) = emit(&p1, &a1.sources, Target::Wgsl);
    let (_, _, plan2) = emit(&p2, &a2.sources, Target::Wgsl);
    assert_eq!(plan1.interpolants.len(), plan2.interpolants.len(), "interpolants");
    assert_eq!(plan1.textures.len(), plan2.textures.len());
}

#[test]
fn only_what_is_needed_is_modelled() {
    // An unused parameter and an unused texture reach no output.
    let a = rtsl_compiler::analyze_str(
        "surface shader float4 s(texref used, texref _unused, float4 uv, float4 _extra) {
    float4 dead = texture(_unused, uv) * 2;
    return texture(used, uv);
}",
    );
    let p = a.lower(a.select_shader(None).unwrap(), &[LightBinding::default_light()]).unwrap();
    let (wgsl, _, plan) = emit(&p, &a.sources, Target::Wgsl);
    validate_wgsl("needed", &wgsl);
    assert_eq!(plan.textures.iter().map(|t| t.name.as_str()).collect::<Vec<_>>(), vec!["p_used"]);
    let attrs: Vec<&str> = plan.attributes.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(attrs, vec!["p_uv", "api_position"], "only referenced vertex inputs");
    assert_eq!(plan.interpolants.len(), 1, "only uv crosses to the fragment stage");
    assert!(!wgsl.contains("extra") && !wgsl.contains("dead"));
}

#[test]
fn emitted_code_snapshots() {
    for stem in CORPUS {
        let a = analyze_repo_file(&format!("examples/{stem}.rtsl"));
        let p = a.lower(a.select_shader(None).unwrap(), &[LightBinding::default_light()]).unwrap();
        let (wgsl, _, _) = emit(&p, &a.sources, Target::Wgsl);
        insta::assert_snapshot!(format!("wgsl_{stem}"), wgsl);
        let (v, f, _) = emit(&p, &a.sources, Target::Glsl);
        insta::assert_snapshot!(format!("glsl_{stem}"), format!("{v}\n{f}"));
    }
}

#[test]
fn deformation_shader_output_validates() {
    let a = analyze_repo_file("tests/fixtures/deformation/wave.rtsl");
    let shader = a.select_shader(None).unwrap();
    let ripple = a.select_shader(Some("ripple")).unwrap();
    let p = a.lower_with(shader, &[LightBinding::default_light()], Some(ripple)).unwrap();
    assert!(p.deformation.is_some());
    let (wgsl, _, plan) = emit(&p, &a.sources, Target::Wgsl);
    validate_wgsl("wave", &wgsl);
    assert!(plan.attributes.iter().any(|x| x.source == "deformation"));
    let (v, f, _) = emit(&p, &a.sources, Target::Glsl);
    validate_glsl("wave", "vert", &v);
    validate_glsl("wave", "frag", &f);
    // P (for N.L lighting) and the clip position both use the rippled point.
    assert!(v.contains("sin("), "{v}");
}

#[test]
fn names_never_collide_and_stay_out_of_keywords() {
    // A parameter named like a predefined input, one like a generated
    // temporary, a texref named like the uniform block, underscores.
    // Locals named with GLSL's reserved `gl_` prefix and WGSL keywords.
    let a = rtsl_compiler::analyze_str(
        "surface shader float4 s(primitive group float4 mvp, primitive group float4 t5, texref u, float4 position, float4 _x, float4 x, float4 gl_) {
    float4 sample = texture(u, position) * mvp + t5 * _x * x;
    float4 gl_Position = sample * 3;
    float4 gl = gl_Position * gl_;
    float4 let = gl * 2;
    return let;
}",
    );
    assert!(a.diagnostics.is_empty(), "{:?}", a.diagnostics);
    let p = a.lower(a.select_shader(None).unwrap(), &[LightBinding::default_light()]).unwrap();
    let (wgsl, _, plan) = emit(&p, &a.sources, Target::Wgsl);
    validate_wgsl("collisions", &wgsl);
    let (v, f, _) = emit(&p, &a.sources, Target::Glsl);
    validate_glsl("collisions", "vert", &v);
    validate_glsl("collisions", "frag", &f);
    let mut names: Vec<&str> =
        plan.uniforms.iter().map(|u| u.name.as_str()).chain(plan.attributes.iter().map(|a| a.name.as_str())).collect();
    let n = names.len();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), n, "unique names: {names:?}");
    assert!(!plan.names.iter().any(|n| n.starts_with("gl_")), "{:?}", plan.names);
}

#[test]
fn booleans_cross_stages_as_stored_floats() {
    let a = rtsl_compiler::analyze_str(
        "surface shader float4 s(bool on, primitive group bool lit, fragment float k) {
    fragment bool both = on && lit;
    return select(both, {k, k, k, 1}, {0, 0, 0, 1});
}",
    );
    assert!(a.diagnostics.is_empty(), "{:?}", a.diagnostics);
    let p = a.lower(a.select_shader(None).unwrap(), &[LightBinding::default_light()]).unwrap();
    let (wgsl, _, _) = emit(&p, &a.sources, Target::Wgsl);
    validate_wgsl("bools", &wgsl);
    assert!(wgsl.contains("@interpolate(flat)"), "{wgsl}");
    let (v, f, _) = emit(&p, &a.sources, Target::Glsl);
    validate_glsl("bools", "vert", &v);
    validate_glsl("bools", "frag", &f);
}

#[test]
fn arb_program_snapshots() {
    for stem in CORPUS {
        let a = analyze_repo_file(&format!("examples/{stem}.rtsl"));
        let p = a.lower(a.select_shader(None).unwrap(), &[LightBinding::default_light()]).unwrap();
        let (_, _, plan) = emit(&p, &a.sources, Target::Wgsl);
        let arb = rtsl_compiler::backend::arb::emit_arb(&p, &plan).unwrap_or_else(|e| panic!("{stem}: {e}"));
        insta::assert_snapshot!(format!("arb_{stem}"), format!("{}\n{}", arb.vertex, arb.fragment));
    }
}

#[test]
fn select_of_matrices_validates() {
    let a = rtsl_compiler::analyze_str(
        "surface shader float4 s(float4 uv, matrix4 m, matrix4 n) {
    matrix4 k = select(uv[0] > 0.5, m, n);
    return k * uv;
}",
    );
    assert!(a.diagnostics.is_empty(), "{:?}", a.diagnostics);
    let p = a.lower(a.select_shader(None).unwrap(), &[LightBinding::default_light()]).unwrap();
    let (wgsl, _, _) = emit(&p, &a.sources, Target::Wgsl);
    validate_wgsl("select-matrix", &wgsl);
    let (v, f, _) = emit(&p, &a.sources, Target::Glsl);
    validate_glsl("select-matrix", "vert", &v);
    validate_glsl("select-matrix", "frag", &f);
}

/// Parameter modifiers decide where the application supplies a value
/// (docs/language.md, "Where the application supplies them"): only `vertex`
/// surface parameters are attributes; `constant`, `primitive group` and
/// `fragment` ones are per-draw uniforms, and so is every light parameter.
#[test]
fn parameter_modifiers_choose_attribute_or_uniform() {
    let a = rtsl_compiler::analyze_str(
        "light shader float4 lamp(vertex float4 tint, fragment float gain) {
    return tint * gain;
}
surface shader float4 s(float4 uv, constant float4 c, primitive group float4 g, fragment float4 f) {
    fragment float4 x = f * uv;
    return integrate(Cl * Sdist) * x * c + uv * g;
}",
    );
    assert!(a.diagnostics.is_empty(), "{:?}", rtsl_tests::summarize(&a));
    let spec = parse_light("lamp:tint=[1,1,1,1],gain=2").unwrap();
    let lights = resolve(&a, &[spec]).unwrap();
    let p = a.lower(a.select_shader(None).unwrap(), &lights).unwrap();
    let (wgsl, _, plan) = emit(&p, &a.sources, Target::Wgsl);
    validate_wgsl("param-modifiers", &wgsl);
    let attrs: Vec<&str> =
        plan.attributes.iter().filter(|a| a.source == "parameter").map(|a| a.name.as_str()).collect();
    assert_eq!(attrs, ["p_uv"], "only the vertex parameter is an attribute");
    let uniforms: Vec<(&str, &str)> = plan.uniforms.iter().map(|u| (u.name.as_str(), u.source)).collect();
    for (name, source) in [
        ("p_c", "parameter"),
        ("p_g", "parameter"),
        ("p_f", "parameter"),
        ("light0_p_tint", "light"),
        ("light0_p_gain", "light"),
    ] {
        assert!(uniforms.contains(&(name, source)), "{name} is a {source} uniform: {uniforms:?}");
    }
}
