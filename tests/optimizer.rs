//! The optimiser changes no result: for every corpus shader, the interpreter
//! gives bit-identical f64 colours with folding and CSE off, each alone, and
//! both on, over random inputs and textures. Also: the interpreter agrees
//! with itself across precisions only where it should (f16 differs).

use proptest::prelude::*;
use rtsl_compiler::ir::builtin::TexDim;
use rtsl_compiler::ir::eval::{color, Inputs};
use rtsl_compiler::ir::numerics::texture::{Filter, Sampler, Texture, Wrap};
use rtsl_compiler::ir::numerics::value::{construct, Value};
use rtsl_compiler::ir::numerics::FragmentInputs;
use rtsl_compiler::ir::numerics::Precision;
use rtsl_compiler::ir::types::Type;
use rtsl_compiler::ir::{Input, Op, Predefined, Program};
use rtsl_compiler::lower::{build_with, LightBinding, Passes};
use rtsl_compiler::Analysis;
use rtsl_tests::{analyze_repo_file, CORPUS};

/// The shared seedable generator (seeded by proptest), drawing values.
struct Rng(rtsl_preview::rng::Rng);

impl Rng {
    /// In [0, 1), on 53 bits.
    fn next(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// In [-2, 2], away from the origin sometimes.
    fn value(&mut self, ty: Type) -> Value {
        let mut v = |n: usize| (0..n).map(|_| self.next() * 4.0 - 2.0).collect::<Vec<_>>();
        match ty {
            Type::Float(n) | Type::Clampf(n) => Value::vector(&v(n as usize)).unwrap(),
            Type::Bool => Value::Bool(self.next() < 0.5),
            Type::Matrix3 | Type::Matrix4 => {
                let k = if ty == Type::Matrix3 { 3 } else { 4 };
                // Near the identity, so inverses are well-conditioned.
                let rows: Vec<Value> = (0..k)
                    .map(|r| {
                        let mut row = v(k);
                        row[r] += 4.0;
                        Value::vector(&row).unwrap()
                    })
                    .collect();
                construct(&rows, true, Precision::F64).unwrap()
            }
            _ => Value::scalar(0.0),
        }
    }
}

fn texture_dim(p: &Program, param: usize) -> TexDim {
    for n in &p.nodes {
        if let Op::Call(f, args) = &n.op {
            if let Some(Op::Input(Input::Param { index, .. })) = args.first().map(|h| &p.node(*h).op) {
                if *index == param {
                    return f.tex().unwrap_or(TexDim::D2);
                }
            }
        }
    }
    TexDim::D2
}

/// Random inputs for every input node of the program, and a texture per
/// texref parameter (unit = parameter index).
fn inputs(p: &Program, seed: u64) -> (Inputs, Vec<(Texture, Sampler)>) {
    let mut rng = Rng(rtsl_preview::rng::Rng::new(seed));
    let mut inp = Inputs { viewport: [640.0, 480.0, 0.0, 0.0], ..Inputs::default() };
    let mut textures = Vec::new();
    for (i, (_, ty, _)) in p.params.iter().enumerate() {
        inp.params.push(if *ty == Type::Texref { Value::Texref(i as u32) } else { rng.value(*ty) });
        let dim = texture_dim(p, i);
        let texel = |rng: &mut Rng| [rng.next() as f32, rng.next() as f32, rng.next() as f32, rng.next() as f32];
        let tex = match dim {
            TexDim::D3 => Texture::new_3d(4, 4, 4, (0..64).map(|_| texel(&mut rng)).collect()).unwrap(),
            TexDim::Cube => Texture::new_cube(2, (0..24).map(|_| texel(&mut rng)).collect()).unwrap(),
            TexDim::D2 => Texture::new_2d(4, 4, (0..16).map(|_| texel(&mut rng)).collect()).unwrap(),
        };
        let sampler = Sampler { filter: Filter::Linear, ..Sampler::new(Filter::Linear, Wrap::Repeat) };
        textures.push((tex, sampler));
    }
    for n in &p.nodes {
        if let Op::Input(Input::Predefined(name)) = &n.op {
            inp.predefined.insert(*name, rng.value(n.ty));
        }
    }
    for (l, light) in p.lights.iter().enumerate() {
        inp.light_positions.push([rng.next() * 10.0 - 5.0, rng.next() * 10.0 - 5.0, rng.next() * 10.0 - 5.0, 1.0]);
        inp.light_params.push(light.params.iter().map(|(_, ty, _)| rng.value(*ty)).collect());
        let _ = l;
    }
    (inp, textures)
}

fn bits(v: &Value) -> Vec<u64> {
    match v {
        Value::Float(x) => x.as_slice().iter().map(|c| c.to_bits()).collect(),
        other => vec![format!("{other:?}").len() as u64],
    }
}

fn programs(a: &Analysis) -> Vec<(&'static str, Program)> {
    let s = a.select_shader(None).unwrap();
    let l = [LightBinding::default_light()];
    [
        ("none", Passes { fold: false, cse: false }),
        ("fold", Passes { fold: true, cse: false }),
        ("cse", Passes { fold: false, cse: true }),
        ("all", Passes::default()),
    ]
    .into_iter()
    .map(|(n, passes)| (n, build_with(a, s, &l, None, &a.freq, passes).expect("lowers")))
    .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn passes_preserve_results(seed in any::<u64>(), x in 0.0f64..640.0, y in 0.0f64..480.0) {
        let frag = FragmentInputs { xyz_screen: [x, y, 0.5, 1.0] };
        for stem in CORPUS {
            let a = analyze_repo_file(&format!("examples/{stem}.rtsl"));
            let ps = programs(&a);
            let (inp, tex) = inputs(&ps[0].1, seed);
            let reference = color(&ps[0].1, &inp, Precision::F64, &tex, &frag).unwrap();
            for (name, p) in &ps[1..] {
                let (inp, tex) = inputs(p, seed);
                let got = color(p, &inp, Precision::F64, &tex, &frag).unwrap();
                prop_assert_eq!(bits(&got), bits(&reference), "{} with passes `{}`", stem, name);
            }
        }
    }
}

#[test]
fn optimised_programs_are_smaller() {
    for stem in CORPUS {
        let a = analyze_repo_file(&format!("examples/{stem}.rtsl"));
        let ps = programs(&a);
        let live = |p: &Program| p.live().iter().filter(|&&l| l).count();
        let (none, all) = (live(&ps[0].1), live(&ps[3].1));
        assert!(all <= none, "{stem}: {all} live nodes optimised vs {none} without");
        // applytexture has nothing to fold or share; the others do.
        if *stem != "applytexture" {
            assert!(all < none, "{stem}: {all} live nodes optimised vs {none} without");
        }
    }
}

#[test]
fn precisions_differ_where_they_should() {
    let a = analyze_repo_file("examples/anisotropic1.rtsl");
    let p = &programs(&a)[3].1;
    let (inp, tex) = inputs(p, 42);
    let frag = FragmentInputs::default();
    let c64 = color(p, &inp, Precision::F64, &tex, &frag).unwrap();
    let c32 = color(p, &inp, Precision::F32, &tex, &frag).unwrap();
    let c16 = color(p, &inp, Precision::F16, &tex, &frag).unwrap();
    let comps = |v: &Value| v.as_vector().unwrap().as_slice().to_vec();
    let err = |v: &Value| comps(v).iter().zip(comps(&c64)).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(err(&c32) < 1e-4, "f32 close to f64: {}", err(&c32));
    assert!(err(&c16) > err(&c32), "f16 further than f32");
    assert!(err(&c16) < 0.1, "but still close: {}", err(&c16));
}

mod pipeline {
    use super::*;
    use rtsl_compiler::ir::eval::shade_triangle;
    use rtsl_compiler::ir::numerics::texture::NoTextures;

    fn program(src: &str) -> Program {
        let a = rtsl_compiler::analyze_str(src);
        assert!(a.diagnostics.is_empty(), "{:?}", a.diagnostics);
        a.lower(a.select_shader(None).unwrap(), &[LightBinding::default_light()]).unwrap()
    }

    fn vertex(uv: [f64; 4], w: f64) -> Inputs {
        let mut inp = Inputs::default();
        inp.params.push(Value::vector(&uv).unwrap());
        let identity = construct(
            &(0..4)
                .map(|r| Value::vector(&[0, 1, 2, 3].map(|c| if c == r { 1.0 } else { 0.0 })).unwrap())
                .collect::<Vec<_>>(),
            true,
            Precision::F64,
        )
        .unwrap();
        inp.predefined.insert(Predefined::ApiMvp, identity);
        inp.predefined.insert(Predefined::ApiPosition, Value::vector(&[0.0, 0.0, 0.0, w]).unwrap());
        inp
    }

    fn comps(v: &Value) -> Vec<f64> {
        v.as_vector().unwrap().as_slice().to_vec()
    }

    #[test]
    fn vertex_values_are_interpolated_perspective_correctly() {
        let p = program("surface shader float4 s(float4 uv) { return uv; }");
        let vs =
            [vertex([0.0, 0.0, 0.0, 1.0], 1.0), vertex([1.0, 0.0, 0.0, 1.0], 2.0), vertex([0.0, 1.0, 0.0, 1.0], 4.0)];
        let b = [0.2, 0.3, 0.5];
        let got = comps(&shade_triangle(&p, &vs, b, Precision::F64, &NoTextures, &FragmentInputs::default()).unwrap());
        let w = [1.0, 2.0, 4.0];
        let total: f64 = (0..3).map(|i| b[i] / w[i]).sum();
        assert!((got[0] - (b[1] / w[1]) / total).abs() < 1e-12, "{got:?}");
        assert!((got[1] - (b[2] / w[2]) / total).abs() < 1e-12, "{got:?}");
        assert!((got[3] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn where_a_value_is_computed_changes_the_result() {
        // normalize per vertex then interpolate, versus interpolate then
        // normalize per fragment: the chapter's speed/quality lever.
        let per_vertex =
            program("surface shader float4 s(float4 uv) { float3 n = normalize(rgb(uv)); return {n, 1}; }");
        let per_fragment = program(
            "surface shader float4 s(float4 uv) { fragment float3 n = rgb(uv); n = normalize(n); return {n, 1}; }",
        );
        let vs =
            [vertex([1.0, 0.0, 0.0, 1.0], 1.0), vertex([0.0, 1.0, 0.0, 1.0], 1.0), vertex([0.0, 0.0, 1.0, 1.0], 1.0)];
        let b = [1.0 / 3.0; 3];
        let frag = FragmentInputs::default();
        let a = comps(&shade_triangle(&per_vertex, &vs, b, Precision::F64, &NoTextures, &frag).unwrap());
        let f = comps(&shade_triangle(&per_fragment, &vs, b, Precision::F64, &NoTextures, &frag).unwrap());
        let len = |v: &[f64]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        assert!((len(&f) - 1.0).abs() < 1e-12, "normalised per fragment: unit length");
        assert!((len(&a) - 1.0 / 3f64.sqrt()).abs() < 1e-12, "interpolated unit vectors are shorter: {}", len(&a));
    }
}
