//! Every corpus shader through the ARB assembly back ends, loaded into
//! Mesa (EGL, surfaceless, compatibility profile): the programs must load
//! without error and Mesa's counts must equal the ones the compiler reports.

use rtsl_compiler::backend::arb::{emit_arb, ArbCounts};
use rtsl_compiler::backend::plan::plan;
use rtsl_compiler::ir::Program;
use rtsl_tests::peers::{gl, GL_FRAGMENT_PROGRAM_ARB, GL_RENDERER, GL_VERSION, GL_VERTEX_PROGRAM_ARB, MESA_PACKAGES};

fn cases() -> Vec<(String, Program, rtsl_compiler::SourceMap)> {
    rtsl_tests::corpus_programs()
}

fn row(c: &ArbCounts) -> String {
    format!(
        "{:>4} {:>4} {:>4} {:>4} {:>4} {:>4}",
        c.instructions, c.alu_instructions, c.tex_instructions, c.tex_indirections, c.temporaries, c.parameters
    )
}

#[test]
fn arb_programs_load_into_mesa_with_our_counts() {
    let gl = gl().unwrap_or_else(|e| panic!("{MESA_PACKAGES} ({e})"));
    println!("Mesa: {} / {}", gl.string(GL_RENDERER), gl.string(GL_VERSION));
    println!(
        "{:<22} {:<5} {:<4} {:>29} | {:>29}",
        "shader", "stage", "", "ours: inst alu tex ind tmp par", "mesa: inst alu tex ind tmp par"
    );
    let mut failures = Vec::new();
    for (name, p, sources) in cases() {
        let plan = plan(&p);
        // The text users get from `rtsl build`, with `# file:line` comments.
        let files = rtsl_compiler::backend::artifacts(&p, &sources, rtsl_compiler::backend::Artifact::Arb);
        let (progs, files) = match (emit_arb(&p, &plan), files) {
            (Ok(x), Ok(files)) => (x, files),
            (Err(e), _) | (_, Err(e)) => {
                failures.push(format!("{name}: not expressible in ARB: {e}"));
                continue;
            }
        };
        for (stage, target, src, ours) in [
            ("vp", GL_VERTEX_PROGRAM_ARB, &files[0].1, progs.vertex_counts),
            ("fp", GL_FRAGMENT_PROGRAM_ARB, &files[1].1, progs.fragment_counts),
        ] {
            match gl.load(target, src) {
                Err(e) => failures.push(format!("{name} {stage}: Mesa rejects the program: {e}\n{src}")),
                Ok(mesa) => {
                    println!("{name:<22} {stage:<5}      {:>29} | {:>29}", row(&ours), row(&mesa));
                    // Mesa 22.3's ARB parser never computes texture indirections: the
                    // query answers 0. Ours follow ARB_fragment_program issue 24; they
                    // must match any Mesa that does report them.
                    let comparable = ArbCounts {
                        tex_indirections: if mesa.tex_indirections == 0 { 0 } else { ours.tex_indirections },
                        ..ours
                    };
                    if mesa != comparable {
                        failures.push(format!("{name} {stage}: counts differ: ours {ours:?}, Mesa {mesa:?}\n{src}"));
                    }
                    if std::env::var_os("RTSL_ARB_DUMP").is_some() {
                        println!("{src}");
                    }
                    if name == "flame" && stage == "fp" {
                        println!(
                            "flame fragment program: {} ARB instructions ({} without END); the chapter reports 122 NV_fragment_program instructions",
                            ours.instructions,
                            ours.instructions - 1
                        );
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}
