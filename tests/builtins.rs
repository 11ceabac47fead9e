//! Generated from the built-in table: every built-in × signature × argument
//! size, called in a tiny surface shader once per vertex and once per
//! fragment, through every back end. WGSL must pass naga, GLSL
//! glslangValidator, ARB programs must load into Mesa with our counts, NV
//! programs must pass the NV checker with our counts. Where an assembly
//! profile cannot express a call, the back end must say so with an
//! `Unsupported` error, and the case must be one this file expects
//! ([`assembly_lacks`], an exhaustive match: a new built-in does not compile
//! here until someone decides what the assembly profiles do with it).

use rtsl_compiler::backend::arb::{emit_arb, ArbCounts};
use rtsl_compiler::backend::nv::{check_nv, emit_nv};
use rtsl_compiler::backend::plan::plan;
use rtsl_compiler::backend::{emit, Error, ErrorKind, Target};
use rtsl_compiler::ir::builtin::{FreqRule, BUILTINS};
use rtsl_compiler::ir::{Builtin, Level, Op, Type};
use rtsl_compiler::lower::LightBinding;
use rtsl_tests::peers::{
    gl, glsl_check_all, validate_wgsl, GL_FRAGMENT_PROGRAM_ARB, GL_VERTEX_PROGRAM_ARB, MESA_PACKAGES,
};
use rtsl_tests::signature_instances;

/// An expression of type `ty` made from the components of `base` (a
/// float4 at the rate under test), rotated by `k` so that arguments differ.
fn value(ty: Type, base: &str, k: usize) -> String {
    let c = |j: usize| format!("{base}[{}]", (j + k) % 4);
    let vector = |n: usize| (0..n).map(c).collect::<Vec<_>>().join(", ");
    match ty {
        Type::Float(1) => c(0),
        Type::Float(n) => format!("{{{}}}", vector(n as usize)),
        Type::Bool => format!("{} < {}", c(0), c(1)),
        Type::Matrix3 => {
            format!("{{{{{}}}, {{{}, {}, {}}}, {{{}, {}, {}}}}}", vector(3), c(1), c(2), c(3), c(2), c(3), c(0))
        }
        Type::Matrix4 => {
            let rows: Vec<String> =
                (0..4).map(|r| format!("{{{}}}", (0..4).map(|j| c(j + r)).collect::<Vec<_>>().join(", "))).collect();
            format!("{{{}}}", rows.join(", "))
        }
        Type::Texref => "tex".into(),
        other => panic!("no test value of type {other}"),
    }
}

/// The result `r` of type `ty` as a float4 colour.
fn colour(ty: Type) -> &'static str {
    match ty {
        Type::Float(1) => "{r, r, r, 1}",
        Type::Float(2) => "{r, 0, 1}",
        Type::Float(3) => "{r, 1}",
        Type::Float(4) => "r",
        Type::Bool => "select(r, {1, 1, 1, 1}, {0, 0, 0, 1})",
        Type::Matrix3 => "{r[0], 1}",
        Type::Matrix4 => "r[1]",
        other => panic!("no colour of type {other}"),
    }
}

/// A surface shader calling `b` with arguments of `args` computed at `rate`.
fn shader(b: Builtin, args: &[Type], ret: Type, rate: Level) -> String {
    let (base, setup) = match rate {
        Level::Vertex => ("uv", ""),
        _ => ("f", "    fragment float4 f = uv;\n"),
    };
    let call: Vec<String> = args.iter().enumerate().map(|(i, &t)| value(t, base, i)).collect();
    format!(
        "surface shader float4 s(float4 uv, texref tex) {{\n{setup}    {} {} r = {}({});\n    return {};\n}}\n",
        rate.as_str(),
        ret.name(),
        b.name(),
        call.join(", "),
        colour(ret)
    )
}

/// Whether the ARB and NV profiles cannot express `b` at `rate` with these
/// arguments (and so must answer `Unsupported`), with the reason.
fn assembly_lacks(b: Builtin, args: &[Type], ret: Type, rate: Level) -> Option<&'static str> {
    use Builtin as B;
    let matrix = args.iter().chain([&ret]).any(|t| t.matrix_size().is_some());
    match b {
        // Matrices live in parameter registers; a computed one has nowhere to be.
        _ if matrix => Some("no matrices in temporaries"),
        B::Sin | B::Cos if rate == Level::Vertex => Some("ARB_vertex_program has no SIN/COS"),
        B::Ddx | B::Ddy => Some("no derivative instructions"),
        B::Texture
        | B::Texture3d
        | B::TextureCube
        | B::XyzScreen
        | B::Integrate
        | B::Normalize
        | B::Dot
        | B::Cross
        | B::Length
        | B::Distance
        | B::Min
        | B::Max
        | B::Clamp
        | B::Clamp01
        | B::Lerp
        | B::Abs
        | B::Floor
        | B::Frac
        | B::Sqrt
        | B::Rsqrt
        | B::Rcp
        | B::Pow
        | B::Exp2
        | B::Log2
        | B::Sin
        | B::Cos
        | B::Select
        | B::Rgb
        | B::Alpha
        | B::Invert
        | B::Transpose
        | B::Affine => None,
    }
}

fn expect_unsupported(what: &str, e: &Error, lacks: Option<&str>, failures: &mut Vec<String>) {
    match lacks {
        Some(_) if e.kind == ErrorKind::Unsupported => {}
        Some(why) => failures.push(format!("{what}: expected Unsupported ({why}), got {:?}: {e}", e.kind)),
        None => failures.push(format!("{what}: not emitted: {e}")),
    }
}

#[test]
fn every_builtin_signature_compiles_at_every_rate_on_every_back_end() {
    let gl = gl().unwrap_or_else(|e| panic!("{MESA_PACKAGES} ({e})"));
    let mut failures = Vec::new();
    let mut cases = 0;
    // Validated together at the end, in parallel.
    let mut glsl = Vec::new();
    for def in BUILTINS {
        let b = def.id;
        // Lowering expands `integrate` over the bound lights; the corpus
        // tests cover it (tests/backends.rs binds one and two lights).
        if def.freq == FreqRule::Integrate {
            continue;
        }
        for sig in b.signatures() {
            for args in signature_instances(&sig.params) {
                let Some(ret) = b.result(&args) else { continue };
                for rate in [Level::Vertex, Level::Fragment] {
                    if rate == Level::Vertex && def.freq == FreqRule::Fragment {
                        continue;
                    }
                    cases += 1;
                    let src = shader(b, &args, ret, rate);
                    let name = format!(
                        "{}_{}_{}",
                        b.name(),
                        args.iter().map(|t| t.name()).collect::<Vec<_>>().join("_"),
                        if rate == Level::Vertex { "v" } else { "f" }
                    );
                    let a = rtsl_compiler::analyze_str(&src);
                    if a.errors() > 0 {
                        failures.push(format!("{name}: does not check:\n{src}{:?}", rtsl_tests::summarize(&a)));
                        continue;
                    }
                    let p = a.lower(a.select_shader(None).unwrap(), &[LightBinding::default_light()]).unwrap();
                    if let Err(e) = rtsl_compiler::ir::validate::validate(&p) {
                        failures.push(format!("{name}: invalid IR: {e}"));
                    }
                    let live = p.live();
                    let at_rate = p
                        .nodes
                        .iter()
                        .zip(&live)
                        .any(|(n, &l)| l && n.stage == rate && matches!(&n.op, Op::Call(c, _) if *c == b));
                    if !at_rate {
                        failures.push(format!("{name}: no live `{b}` call at {} rate\n{src}", rate.as_str()));
                    }
                    validate_wgsl(&name, &emit(&p, &a.sources, Target::Wgsl).0);
                    let (vert, frag, _) = emit(&p, &a.sources, Target::Glsl);
                    glsl.push((name.clone(), "vert", vert));
                    glsl.push((name.clone(), "frag", frag));
                    let lacks = assembly_lacks(b, &args, ret, rate);
                    let plan = plan(&p);
                    match emit_arb(&p, &plan) {
                        Err(e) => expect_unsupported(&format!("{name} (ARB)"), &e, lacks, &mut failures),
                        Ok(_) if lacks.is_some() => {
                            failures.push(format!("{name}: ARB emitted what {} says it lacks", lacks.unwrap_or("")))
                        }
                        Ok(arb) => {
                            for (target, text, ours) in [
                                (GL_VERTEX_PROGRAM_ARB, &arb.vertex, arb.vertex_counts),
                                (GL_FRAGMENT_PROGRAM_ARB, &arb.fragment, arb.fragment_counts),
                            ] {
                                match gl.load(target, text) {
                                    Err(e) => failures.push(format!("{name}: Mesa rejects:\n{e}\n{text}")),
                                    Ok(mesa) => {
                                        // Mesa 22.3 answers 0 texture indirections (see tests/arb.rs).
                                        let ours = ArbCounts {
                                            tex_indirections: if mesa.tex_indirections == 0 {
                                                0
                                            } else {
                                                ours.tex_indirections
                                            },
                                            ..ours
                                        };
                                        if mesa != ours {
                                            failures.push(format!("{name}: ours {ours:?}, Mesa {mesa:?}\n{text}"));
                                        }
                                    }
                                }
                            }
                        }
                    }
                    match emit_nv(&p, &plan) {
                        Err(e) => expect_unsupported(&format!("{name} (NV)"), &e, lacks, &mut failures),
                        Ok(_) if lacks.is_some() => {
                            failures.push(format!("{name}: NV emitted what {} says it lacks", lacks.unwrap_or("")))
                        }
                        Ok(nv) => {
                            for (text, ours) in [(&nv.vertex, nv.vertex_counts), (&nv.fragment, nv.fragment_counts)] {
                                match check_nv(text) {
                                    Err(e) => failures.push(format!("{name}: NV checker rejects: {e}\n{text}")),
                                    Ok(c) if c.counts != ours => {
                                        failures.push(format!("{name}: NV counts {ours:?}, checker {:?}", c.counts))
                                    }
                                    Ok(_) => {}
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    failures.extend(glsl_check_all(&glsl));
    println!("{cases} built-in calls through WGSL, GLSL, ARB and NV");
    assert!(cases > 200, "the table generates the cases ({cases})");
    assert!(failures.is_empty(), "{} of {cases} failed:\n\n{}", failures.len(), failures.join("\n\n"));
}
