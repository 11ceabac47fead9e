//! Every corpus shader through the NV30 back end (`!!VP2.0`, `!!FP1.0`):
//! the programs must pass the in-repo checker written from the
//! NV_vertex_program2 / NV_fragment_program specifications, with the
//! checker's counts equal to the ones the compiler reports. No NV driver is
//! involved (none exists on Mesa); the checker is the reference.

use rtsl_compiler::backend::nv::{check_nv, emit_nv, NvCounts};
use rtsl_compiler::backend::plan::plan;
use rtsl_compiler::ir::Program;

/// The flame fragment program's instruction count reported by the NVIDIA compiler in the chapter.
const FLAME_NV_FP_CHAPTER: u32 = 122;

fn cases() -> Vec<(String, Program, rtsl_compiler::SourceMap)> {
    rtsl_tests::corpus_programs()
}

fn row(c: &NvCounts) -> String {
    format!("{:>4} {:>4} {:>4} {:>4}", c.instructions, c.tex_instructions, c.temporaries, c.half_slots)
}

#[test]
fn nv_programs_pass_the_checker_with_our_counts() {
    println!("{:<22} {:<5} {:>19} | {:>19}", "shader", "stage", "ours: inst tex tmp hs", "check: inst tex tmp hs");
    let mut failures = Vec::new();
    for (name, p, sources) in cases() {
        let plan = plan(&p);
        // The text users get from `rtsl build`, with `# file:line` comments.
        let files = rtsl_compiler::backend::artifacts(&p, &sources, rtsl_compiler::backend::Artifact::Nv30);
        let (progs, files) = match (emit_nv(&p, &plan), files) {
            (Ok(x), Ok(files)) => (x, files),
            (Err(e), _) | (_, Err(e)) => {
                failures.push(format!("{name}: not expressible for NV30: {e}"));
                continue;
            }
        };
        for (stage, src, ours, fragment) in
            [("vp", &files[0].1, progs.vertex_counts, false), ("fp", &files[1].1, progs.fragment_counts, true)]
        {
            if std::env::var_os("RTSL_NV_DUMP").is_some() {
                println!("{src}");
            }
            match check_nv(src) {
                Err(e) => failures.push(format!("{name} {stage}: the checker rejects the program: {e}\n{src}")),
                Ok(c) => {
                    println!("{name:<22} {stage:<5} {:>21} | {:>22}", row(&ours), row(&c.counts));
                    if c.counts != ours || c.fragment != fragment {
                        failures.push(format!("{name} {stage}: counts differ: ours {ours:?}, checker {c:?}\n{src}"));
                    }
                    if name == "flame" && stage == "fp" {
                        println!(
                            "flame FP1.0: {} instructions (END excluded) vs the chapter's {FLAME_NV_FP_CHAPTER} \
                             (NVIDIA compiler): ratio {:.2}",
                            ours.instructions,
                            ours.instructions as f64 / FLAME_NV_FP_CHAPTER as f64
                        );
                    }
                }
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

const GOOD_FP: &str = "!!FP1.0\nDEFINE K0 = {0.5, 1.0, 2.0, 0.0};\nTEX R0, f[TEX0], TEX0, 2D;\n\
                       MULR R1.xyz, R0, K0.x;\nMOVR_SAT o[COLR], R1;\nEND\n";
const GOOD_VP: &str = "!!VP2.0\n# comment\nDP4 o[HPOS].x, c[0], v[0];\nDP4 o[HPOS].y, c[1], v[0];\n\
                       DP4 o[HPOS].z, c[2], v[0];\nDP4 o[HPOS].w, c[3], v[0];\nMOV R0, v[1];\n\
                       RSQ R1.x, R0.w;\nMUL o[TEX0], R0, R1.x;\nEND\n";

#[test]
fn checker_accepts_hand_written_programs() {
    let fp = check_nv(GOOD_FP).unwrap();
    assert!(fp.fragment);
    assert_eq!(fp.counts, NvCounts { instructions: 3, tex_instructions: 1, temporaries: 2, half_slots: 4 });
    let vp = check_nv(GOOD_VP).unwrap();
    assert!(!vp.fragment);
    assert_eq!(vp.counts, NvCounts { instructions: 7, tex_instructions: 0, temporaries: 2, half_slots: 4 });
    let h = check_nv("!!FP1.0\nMOVH H3, f[COL0];\nADDH o[COLH], H3, -H3;\nEND").unwrap();
    assert_eq!(h.counts.half_slots, 1);
}

fn rejects(text: &str, why: &str) {
    match check_nv(text) {
        Ok(c) => panic!("{why}: accepted ({c:?}):\n{text}"),
        Err(e) => println!("{why}: {e}"),
    }
}

#[test]
fn checker_rejects_bad_programs() {
    rejects(&GOOD_FP.replace("MULR", "FOOR"), "unknown opcode");
    rejects(&GOOD_VP.replace("RSQ", "TEX"), "fragment-only opcode in a vertex program");
    rejects(&GOOD_VP.replace("MOV R0", "MOV R16"), "temporary out of range (VP2)");
    rejects(&GOOD_FP.replace("MULR R1.xyz", "MULR R32.xyz"), "temporary out of range (FP1)");
    rejects(&GOOD_VP.replace("c[3]", "c[256]"), "parameter out of range");
    rejects(&GOOD_FP.replace("f[TEX0]", "f[TEX8]"), "bad attribute");
    rejects(&GOOD_VP.replace("o[TEX0]", "o[COLR]"), "bad output register");
    rejects(&GOOD_FP.replace("END\n", ""), "missing END");
    rejects(&GOOD_FP.replace("TEX R0", "END;\nTEX R0"), "END not last");
    rejects(&GOOD_VP.replace("!!VP2.0", "!!ARBvp1.0"), "bad header");
    rejects(&GOOD_VP.replace("R0.w", "R0.wx"), "bad scalar swizzle");
    rejects(&GOOD_VP.replace("MOV R0, v[1]", "MOV R0, v[1].xyq"), "bad swizzle");
    rejects(&GOOD_FP.replace("R1.xyz", "R1.zyx"), "bad write mask");
    rejects(&GOOD_VP.replace("MOV R0, v[1]", "MOV R0, v[1], v[2]"), "operand count");
    rejects(&GOOD_VP.replace("DP4 o[HPOS].x, c[0], v[0]", "DP4 o[HPOS].x, c[0], c[4]"), "two distinct c[]");
    rejects(&GOOD_FP.replace("TEX0, 2D", "TEX0, 4D"), "bad texture target");
    rejects(&GOOD_VP.replace("o[HPOS]", "o[TEX1]"), "no o[HPOS] write");
    let long_vp = format!("!!VP2.0\n{}MOV o[HPOS], v[0];\nEND\n", "ADD R0, R0, v[0];\n".repeat(256));
    rejects(&long_vp, "over the VP2 instruction limit");
    let long_fp = format!("!!FP1.0\n{}MOVR o[COLR], R0;\nEND\n", "ADDR R0, R0, f[TEX0];\n".repeat(1024));
    rejects(&long_fp, "over the FP1 instruction limit");
    let ok_fp = format!("!!FP1.0\n{}MOVR o[COLR], R0;\nEND\n", "ADDR R0, R0, f[TEX0];\n".repeat(1023));
    assert_eq!(check_nv(&ok_fp).unwrap().counts.instructions, 1024);
}
