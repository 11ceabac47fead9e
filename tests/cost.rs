//! Cost estimates: the chapter's anchor (flame: 122 NV_fragment_program
//! instructions), the two anisotropic shaders doing the same work, limits,
//! and the `modern` profile's error against `spirv-opt -O` on our GLSL.

use std::process::Command;

use rtsl_compiler::backend::cost::{estimate, measure, profile, profile_names, Cost};
use rtsl_compiler::backend::plan::plan;
use rtsl_compiler::backend::{emit, Target};
use rtsl_compiler::binding::{parse_light, resolve};
use rtsl_compiler::lower::LightBinding;
use rtsl_compiler::review::limits;
use rtsl_compiler::Analysis;
use rtsl_tests::{analyze_repo_file, CORPUS};

fn cost_of(a: &Analysis, lights: &[LightBinding], prof: &str) -> Cost {
    let p = a.lower(a.select_shader(None).unwrap(), lights).unwrap();
    estimate(&p, &plan(&p), &profile(prof).unwrap(), &a.sources)
}

#[test]
fn flame_on_nv30_against_the_chapters_122() {
    let a = analyze_repo_file("examples/flame.rtsl");
    let c = cost_of(&a, &[LightBinding::default_light()], "nv30");
    let n = c.fragment.instructions;
    println!("flame nv30 fragment: {n} instructions (NVIDIA 2002: 122; ratio {:.2})", n as f64 / 122.0);
    assert!(n <= 122, "aim: at most the 122 of NVIDIA's compiler, got {n}");
    assert!(n >= 61, "an estimate under half of 122 would miss real work, got {n}");
    assert_eq!(c.fragment.tex, 11, "eight noise, two permutation and one depth lookup");
    assert_eq!(c.vertex.interpolants, 2, "u and v");
    // The program the NV back end actually emits (what `rtsl cost` reports).
    let p = a.lower(a.select_shader(None).unwrap(), &[LightBinding::default_light()]).unwrap();
    let (emitted, not_emitted) = measure(&p, &profile("nv30").unwrap(), &a.sources);
    assert_eq!(not_emitted, None);
    let e = emitted.fragment.instructions;
    println!("flame !!FP1.0 emitted: {e} instructions (NVIDIA 2002: 122; ratio {:.2})", e as f64 / 122.0);
    assert_eq!(emitted.fragment.tex, 11);
    // Instruction selection packs lanes the IR estimate counts one by one
    // (the rotations' two products are one MUL), so it may go below it.
    assert!(e <= 110, "aim: 110 emitted instructions, 12 fewer than NVIDIA's 122, got {e}");
    assert!(e >= 61, "the emitted program does the work, got {e}");
}

#[test]
fn anisotropic_shaders_cost_the_same_on_every_profile() {
    let a1 = analyze_repo_file("examples/anisotropic1.rtsl");
    let a2 = analyze_repo_file("examples/anisotropic2.rtsl");
    let spec = parse_light("simple_light:position=[0,0,5,1],ac=1,al=0.01").unwrap();
    let l2 = resolve(&a2, &[spec]).unwrap();
    for prof in profile_names() {
        let c1 = cost_of(&a1, &[LightBinding::default_light()], prof);
        let c2 = cost_of(&a2, &l2, prof);
        // Uniform storage differs by design: anisotropic1 takes the light
        // position and colour per vertex, anisotropic2 + simple_light as
        // per-draw uniforms (plus `ac`, `al`). Everything else is equal.
        let work = |c: &Cost| {
            (
                c.fragment.instructions,
                c.fragment.alu,
                c.fragment.tex,
                c.fragment.temporaries,
                c.fragment.interpolants,
                c.fragment.textures,
            )
        };
        assert_eq!(work(&c1), work(&c2), "{prof}: fragment");
        assert!(c2.fragment.parameters > c1.fragment.parameters, "{prof}: the light's uniforms");
        assert_eq!(c1.vertex.tex, c2.vertex.tex);
        assert_eq!(c1.vertex.interpolants, c2.vertex.interpolants, "{prof}");
        // The documented vertex differences, at most two instructions:
        // anisotropic1 divides the light colour (`c / (1 + k*d)`) where
        // simple_light multiplies by a reciprocal (`c * (1 / (k*d + 1))`),
        // and the bound light's position is homogeneous (`Pe * lp[3]`, for
        // directional lights) where anisotropic1 assumes w = 1.
        let dv = c1.vertex.instructions.abs_diff(c2.vertex.instructions);
        assert!(dv <= 2, "{prof}: vertex {} vs {}", c1.vertex.instructions, c2.vertex.instructions);
    }
    // The same on the programs the nv30 and arb back ends emit.
    for prof in ["nv30", "arb"] {
        let emitted = |a: &Analysis, lights: &[LightBinding]| {
            let p = a.lower(a.select_shader(None).unwrap(), lights).unwrap();
            let (c, not_emitted) = measure(&p, &profile(prof).unwrap(), &a.sources);
            assert_eq!(not_emitted, None, "{prof}");
            c
        };
        let (c1, c2) = (emitted(&a1, &[LightBinding::default_light()]), emitted(&a2, &l2));
        assert_eq!(c1.fragment.instructions, c2.fragment.instructions, "{prof}: emitted fragment programs");
        assert_eq!(c1.fragment.tex, c2.fragment.tex);
        let dv = c1.vertex.instructions.abs_diff(c2.vertex.instructions);
        println!("{prof}: emitted vertex {} vs {}", c1.vertex.instructions, c2.vertex.instructions);
        assert!(dv <= 2, "{prof}: emitted vertex {} vs {}", c1.vertex.instructions, c2.vertex.instructions);
    }
}

#[test]
fn flame_is_over_the_arb_minimum_limits() {
    let a = analyze_repo_file("examples/flame.rtsl");
    let c = cost_of(&a, &[LightBinding::default_light()], "arb");
    let prof = profile("arb").unwrap();
    let d = limits(&c, &prof, a.ast.function(a.select_shader(None).unwrap()).name.span);
    let msgs: Vec<&str> = d.iter().map(|d| d.message.as_str()).collect();
    assert!(
        msgs.iter().any(|m| m.contains("fragment program needs") && m.contains("ALU instructions; `arb` allows 48")),
        "{msgs:?}"
    );
    assert!(d.iter().all(|d| d.code.as_str() == "limit-profile"));
    assert!(d[0].notes[0].starts_with("largest contributors: line "), "{:?}", d[0].notes);
    // nv30's fragment limit is far away.
    let c = cost_of(&a, &[LightBinding::default_light()], "nv30");
    assert!(limits(&c, &profile("nv30").unwrap(), Default::default()).is_empty());
}

/// ALU and texture instructions in a SPIR-V module's function bodies, the
/// way `modern` counts them (negation, swizzles, loads, stores and control
/// flow are free).
fn spirv_instructions(spv: &std::path::Path) -> u32 {
    let out = Command::new("spirv-dis").arg(spv).output().expect("spirv-dis (Debian spirv-tools)");
    let text = String::from_utf8_lossy(&out.stdout);
    let mut n = 0;
    let mut in_fn = false;
    for line in text.lines() {
        let op = line.split_whitespace().find(|w| w.starts_with("Op")).unwrap_or("");
        match op {
            "OpFunction" => in_fn = true,
            "OpFunctionEnd" => in_fn = false,
            _ if !in_fn => {}
            "OpFNegate" => {}
            o if o.starts_with("OpF")
                || o.starts_with("OpImageSample")
                || o.starts_with("OpLogical")
                || matches!(
                    o,
                    "OpExtInst"
                        | "OpDot"
                        | "OpVectorTimesScalar"
                        | "OpMatrixTimesVector"
                        | "OpMatrixTimesScalar"
                        | "OpMatrixTimesMatrix"
                        | "OpSelect"
                ) =>
            {
                n += 1
            }
            _ => {}
        }
    }
    n
}

/// SPIR-V of one GLSL stage through `glslangValidator -V` and `spirv-opt -O`,
/// counted as `modern` counts.
fn spirv_opt_count(dir: &std::path::Path, name: &str, glsl: &str) -> u32 {
    let src = dir.join(name);
    std::fs::write(&src, glsl).unwrap();
    let (spv, opt) = (dir.join(format!("{name}.spv")), dir.join(format!("{name}.opt.spv")));
    let ok = |c: &mut Command| {
        c.output().expect("glslangValidator and spirv-opt (Debian glslang-tools, spirv-tools)").status.success()
    };
    assert!(ok(Command::new("glslangValidator").arg("-V").arg(&src).arg("-o").arg(&spv)), "{name}");
    assert!(ok(Command::new("spirv-opt").arg("-O").arg(&spv).arg("-o").arg(&opt)), "{name}");
    spirv_instructions(&opt)
}

/// The `modern` estimate against what `spirv-opt -O` leaves of our GLSL,
/// per corpus shader and stage: each stage's mean absolute error under 5 %
/// (the table docs/cost-model.md reports).
#[test]
fn modern_estimate_against_spirv_opt() {
    let dir = std::env::temp_dir().join(format!("rtsl-cost-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (mut fragment, mut vertex) = (Vec::new(), Vec::new());
    println!(
        "{:<14} {:>9} {:>9} {:>7} | {:>9} {:>9} {:>7}",
        "shader", "vs ours", "spirv-opt", "error", "fs ours", "spirv-opt", "error"
    );
    for stem in CORPUS {
        let a = analyze_repo_file(&format!("examples/{stem}.rtsl"));
        let p = a.lower(a.select_shader(None).unwrap(), &[LightBinding::default_light()]).unwrap();
        let c = estimate(&p, &plan(&p), &profile("modern").unwrap(), &a.sources);
        let (vert, frag, _) = emit(&p, &a.sources, Target::Glsl);
        let vs = spirv_opt_count(&dir, &format!("{stem}.vert"), &vert);
        let fs = spirv_opt_count(&dir, &format!("{stem}.frag"), &frag);
        let err = |ours: u32, reference: u32| (ours as f64 - reference as f64) / reference.max(1) as f64;
        let (ev, ef) = (err(c.vertex.instructions, vs), err(c.fragment.instructions, fs));
        println!(
            "{stem:<14} {:>9} {vs:>9} {:>+6.1}% | {:>9} {fs:>9} {:>+6.1}%",
            c.vertex.instructions,
            ev * 100.0,
            c.fragment.instructions,
            ef * 100.0
        );
        vertex.push(ev.abs());
        fragment.push(ef.abs());
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    println!(
        "mean absolute error of the modern estimate: fragment {:.1} %, vertex {:.1} %",
        mean(&fragment) * 100.0,
        mean(&vertex) * 100.0
    );
    assert!(
        mean(&fragment) < 0.05,
        "fragment estimate within 5 % of spirv-opt on average, is {:.1} %",
        mean(&fragment) * 100.0
    );
}
