//! The hard-case suite: built-ins and the example scenes at the edges of
//! their inputs — zero and negative zero, subnormals, 1e30, a clock at one
//! day and one week, a vanishing `w`, grazing angles, texture coordinates
//! outside [0, 1] — in the reference's f64, f32 and f16 and on the GPU
//! (lavapipe in CI). Each case writes down what is expected of each; the
//! reasons are in docs/accuracy.md.

use rtsl_compiler::ir::eval::{color, Inputs};
use rtsl_compiler::ir::numerics::{FragmentInputs, NoTextures, Precision, Value};
use rtsl_tests::on_the_pixel;

/// What an oracle must give.
#[derive(Copy, Clone, Debug)]
enum Expect {
    /// This value (within 1e-6 relative, or 2 f32 ulps).
    Is(f64),
    /// Within `tol` of the f64 reference's value.
    Near(f64),
    Nan,
    Inf,
    NegInf,
    /// +0 or -0.
    Zero,
    /// Any number in [-1, 1] (a sine far from zero).
    Unit,
    /// Anything: WGSL leaves the result indeterminate (a hazard's point).
    Undefined,
}

struct Case {
    expr: &'static str,
    a: [f64; 4],
    f64: Expect,
    f32: Expect,
    f16: Expect,
    gpu: Expect,
}

const DAY: f64 = 86400.0;
const WEEK: f64 = 604800.0;
const TINY: f64 = 1e-40; // an f32 subnormal; below f16's range

fn cases() -> Vec<Case> {
    use Expect::*;
    let c = |expr, a: [f64; 4], f64, f32, f16, gpu| Case { expr, a, f64, f32, f16, gpu };
    vec![
        c("1.0 / a[0]", [0.0; 4], Inf, Inf, Inf, Inf),
        c("1.0 / a[0]", [-0.0, 0.0, 0.0, 0.0], NegInf, NegInf, NegInf, NegInf),
        c("1.0 / a[0]", [TINY, 0.0, 0.0, 0.0], Is(1e40), Inf, Inf, Inf),
        c("a[0] * a[0]", [1e30, 0.0, 0.0, 0.0], Is(1e60), Inf, Inf, Inf),
        c("a[0] * 1e-20", [1e30, 0.0, 0.0, 0.0], Is(1e10), Is(1e10), Nan, Is(1e10)),
        c("sqrt(a[0])", [-0.0, 0.0, 0.0, 0.0], Zero, Zero, Zero, Zero),
        c("sqrt(a[0])", [-1.0, 0.0, 0.0, 0.0], Nan, Nan, Nan, Nan),
        // f32 keeps the subnormal (as 9.99995e-41); the GPU flushes it to 0.
        c("rsqrt(a[0])", [TINY, 0.0, 0.0, 0.0], Is(1e20), Near(1e15), Inf, Inf),
        c("log2(a[0])", [TINY, 0.0, 0.0, 0.0], Near(1e-9), Near(1e-4), NegInf, NegInf),
        // exp2(2 log2(-2)) is NaN; llvmpipe gives 4, other GPUs NaN.
        c("pow(a[0], 2)", [-2.0, 0.0, 0.0, 0.0], Nan, Nan, Nan, Undefined),
        c("pow(a[0], 0.5)", [0.0; 4], Zero, Zero, Zero, Zero),
        // Its squared length is subnormal: flushed on the GPU, which then
        // returns the vector unchanged (WGSL: indeterminate); f16 holds 0.
        c("normalize({a[0], a[1], a[2]})[0]", [1e-20, 0.0, 0.0, 0.0], Is(1.0), Is(1.0), Zero, Undefined),
        // Its squared length overflows f32 on the GPU (x / inf = 0); the
        // reference rounds once per operation, so its normalize is exact.
        c(
            "normalize({a[0], a[1], a[2]})[0]",
            [1e30, 1e30, 0.0, 0.0],
            Is(std::f64::consts::FRAC_1_SQRT_2),
            Is(std::f64::consts::FRAC_1_SQRT_2),
            Nan,
            Zero,
        ),
        // A vanishing w: the perspective divide.
        c("a[0] / a[3]", [1.0, 0.0, 0.0, 1e-30], Is(1e30), Is(1e30), Inf, Is(1e30)),
        // A grazing angle: cos^20 of nearly 90 degrees underflows.
        c("pow(a[0], 20)", [1e-3, 0.0, 0.0, 0.0], Is(1e-60), Zero, Zero, Zero),
        // The clock: sin and frac of time after a day and a week.
        c("sin(a[0])", [DAY + 0.3, 0.0, 0.0, 0.0], Near(1e-9), Near(0.01), Nan, Unit),
        c("sin(a[0] * 6)", [WEEK + 0.3, 0.0, 0.0, 0.0], Near(1e-9), Near(0.5), Nan, Unit),
        c("frac(a[0] * 6)", [DAY + 0.3, 0.0, 0.0, 0.0], Near(1e-6), Near(0.04), Nan, Near(0.04)),
        // After a week f32 has no fraction left at this instant: 0, not 0.8.
        c("frac(a[0] * 6)", [WEEK + 0.3, 0.0, 0.0, 0.0], Near(1e-6), Zero, Nan, Zero),
        c("floor(a[0])", [1e30, 0.0, 0.0, 0.0], Is(1e30), Is(1e30), Inf, Is(1e30)),
        // Every other float built-in at an edge of its own.
        c("rcp(a[0])", [-0.0, 0.0, 0.0, 0.0], NegInf, NegInf, NegInf, NegInf),
        c("exp2(a[0])", [200.0, 0.0, 0.0, 0.0], Is(1.6069380442589903e60), Inf, Inf, Inf),
        c("exp2(a[0])", [-200.0, 0.0, 0.0, 0.0], Is(6.223015277861142e-61), Zero, Zero, Zero),
        c("cos(a[0])", [1e30, 0.0, 0.0, 0.0], Unit, Unit, Nan, Unit),
        c("abs(a[0])", [-0.0, 0.0, 0.0, 0.0], Zero, Zero, Zero, Zero),
        // frac of a tiny negative number is 1, not below 1 (x - floor(x));
        // flushed to -0 it is 0.
        c("frac(a[0])", [-TINY, 0.0, 0.0, 0.0], Is(1.0), Is(1.0), Zero, Zero),
        c("clamp01(a[0])", [f64::NAN, 0.0, 0.0, 0.0], Zero, Zero, Zero, Zero),
        c("min(a[0], a[1])", [f64::NAN, 2.0, 0.0, 0.0], Is(2.0), Is(2.0), Is(2.0), Is(2.0)),
        c("max(a[0], a[1])", [-1e30, -0.0, 0.0, 0.0], Zero, Zero, Zero, Zero),
        c("clamp(a[0], a[1], a[2])", [5.0, 1.0, 0.0, 0.0], Zero, Zero, Zero, Zero),
        c("lerp(a[0], a[1], a[2])", [1e30, -1e30, 0.5, 0.0], Zero, Zero, Nan, Zero),
        c("dot({a[0], a[1], a[2]}, {a[0], a[1], a[2]})", [1e20, 1e20, 1e20, 0.0], Is(3e40), Inf, Inf, Inf),
        c(
            "length({a[0], a[1], a[2]})",
            [1e20, 1e20, 1e20, 0.0],
            Is(1.732050807568877e20),
            Is(1.732050807568877e20),
            Inf,
            Inf,
        ),
        c("distance({a[0], 0, 0}, {a[1], 0, 0})", [1e30, -1e30, 0.0, 0.0], Is(2e30), Is(2e30), Inf, Inf),
        c("cross({a[0], a[1], 0}, {a[1], a[0], 0})[2]", [1e30, 1e30, 0.0, 0.0], Zero, Zero, Nan, Undefined),
        c("select(a[0] < 0, -a[0], a[0])", [-0.0, 0.0, 0.0, 0.0], Zero, Zero, Zero, Zero),
        c("alpha(a)", [0.0, 0.0, 0.0, 1e30], Is(1e30), Is(1e30), Inf, Is(1e30)),
        c("rgb(a)[0]", [TINY, 0.0, 0.0, 0.0], Is(TINY), Is(TINY), Zero, Undefined),
        c("invert({{a[0], 0, 0}, {0, 1, 0}, {0, 0, 1}})[0][0]", [0.0; 4], Nan, Nan, Nan, Undefined),
        c("invert({{a[0], 0, 0}, {0, 1, 0}, {0, 0, 1}})[0][0]", [TINY, 0.0, 0.0, 0.0], Is(1e40), Inf, Nan, Undefined),
        c(
            "transpose({{1, a[0], 0}, {0, 1, 0}, {0, 0, 1}})[1][0]",
            [1e30, 0.0, 0.0, 0.0],
            Is(1e30),
            Is(1e30),
            Inf,
            Is(1e30),
        ),
        c(
            "affine({{a[0], 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}})[0][0]",
            [1e30, 0.0, 0.0, 0.0],
            Is(1e30),
            Is(1e30),
            Inf,
            Is(1e30),
        ),
    ]
}

fn holds(e: Expect, x: f64, reference: f64) -> bool {
    match e {
        Expect::Is(v) => {
            x == v
                || (x - v).abs() <= 1e-6 * v.abs()
                || (x as f32 - v as f32).abs() <= 2.0 * f32::EPSILON * v.abs() as f32
        }
        Expect::Near(tol) => (x - reference).abs() <= tol,
        Expect::Nan => x.is_nan(),
        Expect::Inf => x == f64::INFINITY,
        Expect::NegInf => x == f64::NEG_INFINITY,
        Expect::Zero => x == 0.0,
        Expect::Unit => (-1.0..=1.0).contains(&x),
        Expect::Undefined => true,
    }
}

fn shader(expr: &str) -> (rtsl_compiler::Analysis, rtsl_compiler::ir::Program) {
    let src = format!("surface shader float4 s(float4 a) {{\n    return {{{expr}, 0, 0, 1}};\n}}\n");
    let a = rtsl_compiler::analyze_str(&src);
    assert_eq!(a.errors(), 0, "{src}");
    let p = a.lower(a.select_shader(Some("s")).unwrap(), &[]).unwrap();
    (a, p)
}

#[test]
fn built_ins_at_the_edges_in_every_precision_and_on_the_gpu() {
    let gpu = rtsl_preview::headless::Headless::new().unwrap_or_else(|e| panic!("no GPU adapter (lavapipe): {e}"));
    let frag = FragmentInputs { xyz_screen: rtsl_preview::headless::POINT_XYZ_SCREEN };
    let mut wrong = Vec::new();
    for case in cases() {
        let (a, p) = shader(case.expr);
        let inputs = on_the_pixel(Inputs { params: vec![Value::vector(&case.a).unwrap()], ..Inputs::default() });
        let at = |prec| match color(&p, &inputs, prec, &NoTextures, &frag) {
            Ok(Value::Float(v)) => v.as_slice()[0],
            other => panic!("{}: {other:?}", case.expr),
        };
        let reference = at(Precision::F64);
        let got = [
            ("f64", at(Precision::F64), case.f64),
            ("f32", at(Precision::F32), case.f32),
            ("f16", at(Precision::F16), case.f16),
            ("gpu", gpu.shade_point(&p, &a.sources, &inputs, &[]).map(|c| c[0] as f64).unwrap_or(f64::NAN), case.gpu),
        ];
        for (who, x, e) in got {
            if !holds(e, x, reference) {
                wrong.push(format!("{} at {:?}: {who} gives {x:e}, expected {e:?}", case.expr, case.a));
            }
        }
    }
    assert!(wrong.is_empty(), "{} hard cases differ on {}:\n{}", wrong.len(), gpu.gpu.adapter, wrong.join("\n"));
}

/// (scene, time, the 99.9th-percentile difference from the f64 reference
/// of the f32 and of the f16-fragment renderings as [low, high] bounds,
/// and the bound on the GPU's from the f32 reference), in 8-bit levels over
/// a 64 × 64 picture. A low bound above 0 is a degradation that must show.
type SceneCase = (&'static str, Option<f64>, [u8; 2], [u8; 2], u8);

/// The example scenes, the flame's clock also after a day and a week
/// (docs/accuracy.md, "Hard cases", says why each bound is what it is).
const SCENES: &[SceneCase] = &[
    ("anisotropic1", None, [0, 1], [0, 12], 1),
    ("anisotropic2", None, [0, 1], [0, 12], 1),
    // One pixel on a triangle's edge is covered in f64 and not in f32
    // (max 191): the 99.9th percentile is the picture's.
    ("applytexture", None, [0, 1], [0, 20], 1),
    ("volume", None, [0, 1], [0, 6], 1),
    ("flame", None, [0, 1], [0, 24], 2),
    // time · 6 keeps 4 (a day) and 2 (a week) bits of fraction in f32: the
    // noise weights step (hazard-large-argument); f16 cannot hold the time.
    ("flame", Some(DAY), [6, 24], [64, 255], 2),
    ("flame", Some(WEEK), [24, 100], [64, 255], 2),
];

#[test]
fn example_scenes_at_hard_times_in_every_precision_and_on_the_gpu() {
    use rtsl_preview::{cpu, image::compare, scene};
    let root = rtsl_tests::root();
    let mut gpu = rtsl_preview::gpu::Renderer::new().unwrap_or_else(|e| panic!("no GPU adapter (lavapipe): {e}"));
    let size = [64, 64];
    let mut report = Vec::new();
    let mut wrong = Vec::new();
    for &(stem, time, f32_bounds, f16_bounds, gpu_max) in SCENES {
        let (s, _) = scene::load(&root.join(format!("examples/scenes/{stem}.toml"))).expect("loads");
        let t = time.unwrap_or(s.time);
        let reference = cpu::render(&s, t, size, Precision::F64).unwrap();
        let f32 = cpu::render(&s, t, size, Precision::F32).unwrap();
        let f16 = cpu::render_fragments_in(&s, t, size, Precision::F32, Precision::F16).unwrap();
        let on_gpu = gpu.render(&s, t, size).unwrap();
        let d = |a, b| compare(a, b).map_or((255, 255), |d| (d.max, d.p999));
        let got = [
            ("f32", d(&reference, &f32), f32_bounds),
            ("f16", d(&reference, &f16), f16_bounds),
            ("gpu", d(&f32, &on_gpu), [0, gpu_max]),
        ];
        report.push(format!("{stem} t={t}: {got:?}"));
        for (who, (_, x), [lo, hi]) in got {
            if x < lo || x > hi {
                wrong.push(format!("{stem} at t = {t}: {who} is {x} levels off (p99.9), expected {lo} to {hi}"));
            }
        }
    }
    println!("{}", report.join("\n"));
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}
