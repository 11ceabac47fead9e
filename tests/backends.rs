//! Every corpus shader through every back end, validated by the peer
//! tools: naga for WGSL, glslangValidator for GLSL.

use std::process::Command;

use rtsl_compiler::backend::{emit, Target};
use rtsl_compiler::ir::build::LightBinding;
use rtsl_tests::{analyze_repo_file, CORPUS};

fn validate_wgsl(name: &str, src: &str) {
    let module = naga::front::wgsl::parse_str(src)
        .unwrap_or_else(|e| panic!("{name}: WGSL does not parse:\n{}\n{src}", e.emit_to_string(src)));
    let mut v = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all());
    if let Err(e) = v.validate(&module) {
        panic!("{name}: WGSL does not validate:\n{}\n{src}", e.emit_to_string(src));
    }
}

fn validate_glsl(name: &str, stage: &str, src: &str) {
    let dir = std::env::temp_dir().join(format!("rtsl-glsl-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.{stage}"));
    std::fs::write(&path, src).unwrap();
    let out = Command::new("glslangValidator")
        .arg("-V")
        .arg(&path)
        .arg("-o")
        .arg(dir.join(format!("{name}.{stage}.spv")))
        .output()
        .expect("glslangValidator must be installed (scripts/test.sh installs glslang-tools)");
    assert!(
        out.status.success(),
        "{name}.{stage}: glslangValidator failed:\n{}\n{src}",
        String::from_utf8_lossy(&out.stdout)
    );
}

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

#[test]
fn dump_for_review() {
    if let Ok(stem) = std::env::var("RTSL_DUMP") {
        let a = analyze_repo_file(&format!("examples/{stem}.rtsl"));
        let shader = a.select_shader(None).unwrap();
        let p = a.lower(shader, &[LightBinding::default_light()]).unwrap();
        println!("{}", rtsl_compiler::ir::text::print(&p));
        println!("{}", emit(&p, &a.sources, Target::Wgsl).0);
        let (v, f, _) = emit(&p, &a.sources, Target::Glsl);
        println!("{v}\n{f}");
    }
}
