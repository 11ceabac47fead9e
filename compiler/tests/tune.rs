//! `rtsl tune`'s rewrites: every variant of every example shader is a
//! valid program, each kind appears where the shader has what it needs,
//! and a lookup table holds the function it stands for. (What each costs
//! and how far its picture is from the reference: cli/tests/tune.rs.)

use rtsl_compiler::ir::range::{analyse, language_input};
use rtsl_compiler::lower::LightBinding;
use rtsl_compiler::tune::variants;

fn example(stem: &str) -> (rtsl_compiler::Analysis, rtsl_compiler::ir::Program) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../examples/{stem}.rtsl"));
    let text = std::fs::read_to_string(&path).unwrap();
    let a = rtsl_compiler::analyze(&path, text, &rtsl_compiler::FsLoader, &Default::default());
    let p = a.lower(a.select_shader(None).unwrap(), &[LightBinding::default_light()]).unwrap();
    (a, p)
}

#[test]
fn every_variant_of_every_example_is_a_valid_program() {
    for stem in ["anisotropic1", "anisotropic2", "applytexture", "flame", "volume"] {
        let (_, p) = example(stem);
        let r = analyse(&p, &language_input);
        let vs = variants(&p, &r, &|n| format!("{:?}", n.name), true);
        let kinds: Vec<&str> = vs.iter().map(|v| v.kind).collect();
        println!("{stem}: {kinds:?}");
        for v in &vs {
            assert_eq!(rtsl_compiler::ir::validate::validate(&v.program), Ok(()), "{stem}: {}", v.description);
        }
    }
}

#[test]
fn the_flame_has_every_kind_and_its_tables_hold_the_spline() {
    let (_, p) = example("flame");
    let r = analyse(&p, &language_input);
    let label = |n: &rtsl_compiler::ir::Node| n.name.clone().unwrap_or_default();
    let vs = variants(&p, &r, &label, true);
    for kind in ["vertex-rate", "fragment-rate", "rsqrt", "drop-term", "lut", "f16"] {
        assert!(vs.iter().any(|v| v.kind == kind), "no {kind}");
    }
    // `T` is linear in (u, v): computed per vertex, one fewer fragment value.
    assert!(vs.iter().any(|v| v.kind == "vertex-rate" && v.description.starts_with("T ")), "T per vertex");
    // edgedensity = 12.5 * fastspline(clamp(x, 0, 1)): 10 at 0, 0 at 1.
    let lut = vs
        .iter()
        .filter_map(|v| v.lut.as_ref().filter(|_| v.description.starts_with("edgedensity")))
        .find(|l| l.samples.len() == 256)
        .expect("a 256-texel table of edgedensity");
    assert_eq!(lut.axes, vec![[0.0, 1.0]]);
    assert!((lut.samples[0] - 10.0).abs() < 1e-9, "{}", lut.samples[0]);
    assert!(lut.samples[255].abs() < 1e-9, "{}", lut.samples[255]);
}

/// A costly function of two bounded values (two texture reads) gets a
/// two-input table, row by row, the first input along a row.
#[test]
fn a_function_of_two_bounded_values_gets_a_two_input_table() {
    let text = "surface shader float4 s(texref t, float4 uv) {
    fragment float a = texture(t, uv)[0];
    fragment float b = texture(t, uv)[1];
    float f = sin(a * 3 + b) * cos(b * 2 - a) + a * a * b + sqrt(a + b) * 0.25;
    return {f, a, b, 1};
}
";
    let a = rtsl_compiler::analyze_str(text);
    assert_eq!(a.errors(), 0, "{:?}", a.diagnostics);
    let p = a.lower(a.select_shader(None).unwrap(), &[LightBinding::default_light()]).unwrap();
    let r = analyse(&p, &language_input);
    let vs = variants(&p, &r, &|n| n.name.clone().unwrap_or_default(), false);
    let lut = vs
        .iter()
        .filter_map(|v| v.lut.as_ref().filter(|l| l.axes.len() == 2 && l.n == 16))
        .next()
        .expect("a 16×16 table");
    assert_eq!(lut.axes, vec![[0.0, 1.0], [0.0, 1.0]]);
    assert_eq!(lut.samples.len(), 256);
    let f = |a: f64, b: f64| (a * 3.0 + b).sin() * (b * 2.0 - a).cos() + a * a * b + (a + b).sqrt() * 0.25;
    for (i, j) in [(0, 0), (15, 0), (0, 15), (15, 15), (7, 3)] {
        let (x, y) = (i as f64 / 15.0, j as f64 / 15.0);
        assert!((lut.samples[j * 16 + i] - f(x, y)).abs() < 1e-12, "({i}, {j})");
    }
    for v in &vs {
        assert_eq!(rtsl_compiler::ir::validate::validate(&v.program), Ok(()), "{}", v.description);
    }
}
