//! `rtsl build` end to end: targets, output files, bindings, exit codes.

use std::path::Path;
use std::process::{Command, Output};

fn rtsl(args: &[&str]) -> Output {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    Command::new(env!("CARGO_BIN_EXE_rtsl")).args(args).current_dir(root).output().expect("run rtsl")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

const SIMPLE: &str = "simple_light:position=[0,0,5,1],lightcolor=[1,1,1,1],ac=1,al=0.01";

#[test]
fn every_target_builds_the_corpus() {
    for stem in ["anisotropic1", "anisotropic2", "applytexture", "flame", "volume"] {
        let file = format!("examples/{stem}.rtsl");
        let wgsl = rtsl(&["build", &file, "--target", "wgsl"]);
        assert!(wgsl.status.success(), "{stem}: {}", String::from_utf8_lossy(&wgsl.stderr));
        assert!(stdout(&wgsl).contains("@vertex") && stdout(&wgsl).contains("@fragment"));
        let glsl = rtsl(&["build", &file, "--target", "glsl"]);
        assert!(glsl.status.success());
        assert_eq!(stdout(&glsl).matches("#version 450").count(), 2, "vertex and fragment");
        let ir = rtsl(&["build", &file, "--target", "ir"]);
        assert!(stdout(&ir).contains("color = %"));
        let iface = rtsl(&["build", &file, "--target", "interface"]);
        let v: serde_json::Value = serde_json::from_slice(&iface.stdout).expect("interface is JSON");
        assert_eq!(v["schema"], "rtsl.interface/1");
        assert_eq!(v["lights"][0]["shader"], "default_light");
        assert!(v["uniform_block"]["size"].as_u64().unwrap().is_multiple_of(16));
    }
}

#[test]
fn out_dir_gets_one_file_per_stage() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("build-out");
    let _ = std::fs::remove_dir_all(&dir);
    let d = dir.to_str().unwrap();
    let o = rtsl(&["build", "examples/flame.rtsl", "--target", "glsl", "-o", d]);
    assert!(o.status.success());
    assert!(dir.join("flame.vert").is_file() && dir.join("flame.frag").is_file());
    let o = rtsl(&["build", "examples/flame.rtsl", "-o", d]);
    assert!(o.status.success());
    assert!(std::fs::read_to_string(dir.join("flame.wgsl")).unwrap().contains("fn fs_main"));
}

#[test]
fn lights_bind_from_the_file_and_from_light_files() {
    let o =
        rtsl(&["build", "examples/anisotropic2.rtsl", "--target", "interface", "--light", SIMPLE, "--light", SIMPLE]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let lights = v["lights"].as_array().unwrap();
    assert_eq!(lights.len(), 2);
    assert_eq!(lights[0]["position"], serde_json::json!([0.0, 0.0, 5.0, 1.0]));
    assert_eq!(lights[0]["parameters"][1]["name"], "ac");
    assert_eq!(lights[0]["parameters"][1]["initial"], serde_json::json!([1.0]));
    // A light shader from another file.
    let o = rtsl(&[
        "build",
        "examples/flame.rtsl",
        "--light-file",
        "examples/volume.rtsl",
        "--light",
        "constant_light:color=[1,1,1,1]",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn binding_errors_exit_2_with_a_code() {
    let o = rtsl(&["build", "examples/anisotropic2.rtsl", "--light", "simple_lite"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("[bind-unknown-light]") && err.contains("did you mean `simple_light`"), "{err}");
    let o = rtsl(&["build", "examples/anisotropic2.rtsl", "--light", "simple_light:colour=[1,1,1,1]"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("[bind-unknown-parameter]"));
    let o = rtsl(&["build", "examples/anisotropic2.rtsl", "--light", "simple_light:ac=[1,2]"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("[bind-value]"));
    let o = rtsl(&["build", "examples/anisotropic2.rtsl", "--light", "simple_light:ac=[1,2"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn shader_errors_exit_1_like_check() {
    let o = rtsl(&["build", "tests/fixtures/printed/flame.rtsl"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(o.stdout.is_empty(), "nothing is emitted");
    assert!(String::from_utf8_lossy(&o.stderr).contains("name-undefined"));
    let o = rtsl(&["build", "no/such/file.rtsl"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn project_file_names_light_files_and_lights() {
    let o = rtsl(&["build", "tests/fixtures/project/shaders/lit.rtsl", "--target", "interface"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["lights"][0]["shader"], "spot");
    assert_eq!(v["lights"][0]["position"], serde_json::json!([0.0, 2.0, 4.0, 1.0]));
    assert_eq!(v["lights"][0]["parameters"][1]["initial"], serde_json::json!([0.05]));
    // --light wins over the project's lights.
    let o = rtsl(&[
        "build",
        "tests/fixtures/project/shaders/lit.rtsl",
        "--target",
        "interface",
        "--light",
        "default_light",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["lights"][0]["shader"], "default_light");
    // The shader checks on its own too (the default headlight).
    assert!(rtsl(&["check", "tests/fixtures/project/shaders/lit.rtsl"]).status.success());
}

#[test]
fn a_deformation_shader_replaces_the_position() {
    let file = "tests/fixtures/deformation/wave.rtsl";
    let o = rtsl(&["build", file, "--target", "interface", "--deformation", "ripple"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let sources: Vec<&str> =
        v["attributes"].as_array().unwrap().iter().map(|a| a["source"].as_str().unwrap()).collect();
    assert!(sources.contains(&"deformation"), "ripple's uv is a vertex attribute: {sources:?}");
    let uniforms: Vec<&str> =
        v["uniform_block"]["fields"].as_array().unwrap().iter().map(|u| u["name"].as_str().unwrap()).collect();
    assert!(uniforms.contains(&"deform_time") && uniforms.contains(&"deform_amplitude"), "{uniforms:?}");
    let wgsl = String::from_utf8_lossy(&rtsl(&["build", file, "--deformation", "ripple"]).stdout).into_owned();
    assert!(wgsl.contains("sin("), "the ripple is computed in the vertex program");
    let plain = String::from_utf8_lossy(&rtsl(&["build", file]).stdout).into_owned();
    assert!(!plain.contains("sin("));
    let o = rtsl(&["build", file, "--deformation", "nope"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("[bind-unknown-deformation]"));
}

#[test]
fn cost_reports_per_stage_and_limits() {
    let o = rtsl(&["cost", "examples/flame.rtsl"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = stdout(&o);
    assert!(t.starts_with("profile nv30") && t.contains("fragment") && t.contains("largest lines"), "{t}");
    let o = rtsl(&["cost", "examples/flame.rtsl", "--profile", "modern", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["schema"], "rtsl.cost/1");
    assert_eq!(v["cost"]["fragment"]["tex"], 11);
    assert!(v["cost"]["lines"][0]["fragment"].as_u64().unwrap() > 0);
    let o = rtsl(&["cost", "examples/flame.rtsl", "--profile", "arb"]);
    assert_eq!(o.status.code(), Some(1), "over the arb limits");
    assert!(String::from_utf8_lossy(&o.stderr).contains("limit-profile"));
    let o = rtsl(&["cost", "examples/flame.rtsl", "--profile", "gf2"]);
    assert_eq!(o.status.code(), Some(2));
}

/// One cost truth: on every profile, each stage's per-line figures sum to
/// its instruction count (for nv30 and arb, those of the emitted programs).
#[test]
fn cost_lines_sum_to_each_stages_instructions() {
    for stem in ["anisotropic1", "anisotropic2", "applytexture", "flame", "volume"] {
        for prof in ["nv30", "arb", "modern"] {
            let file = format!("examples/{stem}.rtsl");
            let o = rtsl(&["cost", &file, "--profile", prof, "--format", "json"]);
            let v: serde_json::Value = serde_json::from_slice(&o.stdout)
                .unwrap_or_else(|e| panic!("{stem} {prof}: {e}: {}", String::from_utf8_lossy(&o.stderr)));
            assert!(!String::from_utf8_lossy(&o.stderr).contains("not emitted"), "{stem} {prof}: estimate only");
            let lines = v["cost"]["lines"].as_array().unwrap();
            for stage in ["vertex", "fragment"] {
                let sum: u64 = lines.iter().map(|l| l[stage].as_u64().unwrap()).sum();
                let total = v["cost"][stage]["instructions"].as_u64().unwrap();
                assert_eq!(sum, total, "{stem} on {prof}: {stage} lines sum to {sum}, the stage has {total}");
            }
        }
    }
}

#[test]
fn budgets_from_flags_and_the_project_file() {
    let o = rtsl(&["check", "examples/flame.rtsl", "--budget", "fragment.instructions=50"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stdout(&o).contains("budget-exceeded"), "{}", stdout(&o));
    assert!(rtsl(&["check", "examples/flame.rtsl", "--budget", "fragment.instructions=500"]).status.success());
    let o = rtsl(&["check", "examples/flame.rtsl", "--budget", "pixel.instructions=5"]);
    assert_eq!(o.status.code(), Some(2));
    let o = rtsl(&["check", "tests/fixtures/budget/"]);
    assert_eq!(o.status.code(), Some(1), "rtsl.toml's [budget] applies");
    assert!(stdout(&o).contains("`blend`: fragment instructions is"), "{}", stdout(&o));
}

#[test]
fn cost_shows_each_lights_marginal_cost_and_a_baseline_diff() {
    let two = [
        "cost",
        "examples/anisotropic2.rtsl",
        "--format",
        "json",
        "--light",
        "simple_light:position=[0,0,5,1]",
        "--light",
        "simple_light",
    ];
    let v: serde_json::Value = serde_json::from_slice(&rtsl(&two).stdout).unwrap();
    let lights = v["lights"].as_array().unwrap();
    assert_eq!(lights.len(), 2);
    assert!(lights[0]["vertex_instructions"].as_i64().unwrap() > 0, "a light adds vertex work: {lights:?}");
    assert!(lights[0]["fragment_instructions"].as_i64().unwrap() > 0, "and fragment work (one more texture term)");
    // Against a baseline: the printed listing of flame has no errors in the
    // functions but fails to check; the same file against itself is zero.
    let o = rtsl(&["cost", "examples/flame.rtsl", "--baseline", "examples/flame.rtsl"]);
    assert!(stdout(&o).contains("fragment  instructions +0"), "{}", stdout(&o));
    let o =
        rtsl(&["cost", "examples/anisotropic2.rtsl", "--baseline", "examples/anisotropic1.rtsl", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["baseline"]["fragment"]["instructions"].is_u64());
}

#[test]
fn arb_target_and_cost_use_the_emitted_programs() {
    let o = rtsl(&["build", "examples/applytexture.rtsl", "--target", "arb"]);
    assert!(o.status.success());
    let t = stdout(&o);
    assert!(t.starts_with("!!ARBvp1.0") && t.contains("# ---- applytexture.arbfp ----\n!!ARBfp1.0"), "{t}");
    let o = rtsl(&["cost", "examples/applytexture.rtsl", "--profile", "arb", "--format", "json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // TXP and the MOV to result.color: the emitted program, END excluded.
    assert_eq!(v["cost"]["fragment"]["instructions"], 2, "{v}");
    assert_eq!(v["cost"]["fragment"]["tex"], 1);
}

#[test]
fn nv30_target_passes_the_in_repo_checker() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("nv-out");
    let _ = std::fs::remove_dir_all(&dir);
    let o = rtsl(&["build", "examples/flame.rtsl", "--target", "nv30", "-o", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let fp = std::fs::read_to_string(dir.join("flame.fp1")).unwrap();
    let vp = std::fs::read_to_string(dir.join("flame.vp2")).unwrap();
    assert!(fp.starts_with("!!FP1.0") && vp.starts_with("!!VP2.0"));
    let check = rtsl_compiler::backend::nv::check_nv(&fp).expect("FP1.0 passes the checker");
    let v: serde_json::Value =
        serde_json::from_slice(&rtsl(&["cost", "examples/flame.rtsl", "--format", "json"]).stdout).unwrap();
    assert_eq!(
        v["cost"]["fragment"]["instructions"].as_u64().unwrap() as u32,
        check.counts.instructions,
        "cost reports the emitted program"
    );
}

#[test]
fn the_project_file_chooses_the_profile() {
    let o = rtsl(&["cost", "tests/fixtures/project/shaders/lit.rtsl"]);
    assert!(stdout(&o).starts_with("profile arb"), "{}", stdout(&o));
    let o = rtsl(&["cost", "tests/fixtures/project/shaders/lit.rtsl", "--profile", "modern"]);
    assert!(stdout(&o).starts_with("profile modern"), "the flag wins");
    assert!(stdout(&rtsl(&["cost", "examples/flame.rtsl"])).starts_with("profile nv30"), "nv30 by default");
}

/// `rtsl check` analyses frequencies under the lights `rtsl.toml` binds, as
/// `build` does: a per-fragment light makes `Cl` fragment, so storing it in
/// a `vertex` variable is a demotion, and the reason names the bound light.
#[test]
fn check_uses_the_bound_lights_like_build() {
    for cmd in [
        &["check", "tests/fixtures/bound-light/lit.rtsl"][..],
        &["build", "tests/fixtures/bound-light/lit.rtsl", "--target", "wgsl"],
    ] {
        let o = rtsl(cmd);
        let out = format!("{}{}", stdout(&o), String::from_utf8_lossy(&o.stderr));
        assert_eq!(o.status.code(), Some(1), "{cmd:?}: {out}");
        assert!(
            out.contains("error[freq-demotion]: `vertex` variable `c` cannot hold a fragment value"),
            "{cmd:?}: {out}"
        );
        assert!(out.contains("its light shader's result, here fragment"), "{cmd:?}: {out}");
        assert!(!out.contains("default headlight"), "{cmd:?}: {out}");
    }
}

/// An assembly target that cannot express the shader writes nothing and
/// exits 1 with `target-unsupported`, naming its own profile.
#[test]
fn an_inexpressible_assembly_target_fails_and_names_its_profile() {
    for (target, profile) in [("arb", "ARB"), ("nv30", "NV30")] {
        let o = rtsl(&["build", "tests/fixtures/cli/vertex-sine.rtsl", "--target", target]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{target}: {err}");
        assert!(o.stdout.is_empty(), "{target}: nothing is written");
        assert!(
            err.contains(&format!(
                "error[target-unsupported]: the `{target}` target cannot express s (vertex program, {profile})"
            )),
            "{err}"
        );
        assert!(err.contains("vertex-sine.rtsl:3:22"), "at the call: {err}");
    }
    let o = rtsl(&["build", "tests/fixtures/cli/vertex-sine.rtsl", "--target", "wgsl"]);
    assert!(o.status.success());
}

/// A shader linted in CI cannot make the tool read and quote a file outside
/// its project, nor a `/proc` file, even with includes anywhere allowed.
#[test]
fn includes_outside_the_project_are_not_read() {
    let o = rtsl(&["check", "tests/fixtures/outside/project/shader.rtsl"]);
    let out = stdout(&o);
    assert_eq!(o.status.code(), Some(1), "{out}");
    assert!(out.contains("error[include-outside-project]: `../secret.rtsl` is not read"), "{out}");
    assert!(!out.contains("SECRET-TOKEN") && !out.contains("root:"), "nothing quoted: {out}");
    let o = rtsl(&["check", "--allow-include-anywhere", "tests/fixtures/outside/project/shader.rtsl"]);
    assert!(!stdout(&o).contains("`../secret.rtsl` is not read"), "{}", stdout(&o));
    let dir = std::env::temp_dir().join(format!("rtsl-proc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("p.rtsl"),
        "#include \"/proc/self/environ\"\nsurface shader float4 s(float4 uv) { return uv; }\n",
    )
    .unwrap();
    let file = dir.join("p.rtsl");
    let o = rtsl(&["check", "--allow-include-anywhere", file.to_str().unwrap()]);
    let out = stdout(&o);
    assert!(out.contains("is not a regular file"), "{out}");
    assert!(!out.contains("PATH="), "{out}");
    // A project file linking outside its directory is not read (its parse
    // error would quote the target's first line).
    std::fs::write(dir.join("secret.txt"), "SECRET-TOKEN-LINE\n").unwrap();
    std::fs::create_dir_all(dir.join("proj")).unwrap();
    std::os::unix::fs::symlink(dir.join("secret.txt"), dir.join("proj/rtsl.toml")).unwrap();
    std::fs::write(dir.join("proj/s.rtsl"), "surface shader float4 s(float4 uv) {\n    return uv;\n}\n").unwrap();
    let o = rtsl(&["check", dir.join("proj/s.rtsl").to_str().unwrap()]);
    let all = format!("{}{}", stdout(&o), String::from_utf8_lossy(&o.stderr));
    assert!(all.contains("rtsl.toml: not read"), "{all}");
    assert!(!all.contains("SECRET-TOKEN"), "{all}");
    std::fs::remove_dir_all(&dir).ok();
}
