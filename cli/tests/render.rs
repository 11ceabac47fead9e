//! `rtsl render` end to end: pictures written, numbered frames and
//! animations, the CPU backend, and the exit codes and messages of bad
//! scenes and unwritable paths.

use std::path::{Path, PathBuf};

#[path = "support/cli.rs"]
mod support;
use support::{write, Run};

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("cli/ has a parent").to_path_buf()
}

fn rtsl(args: &[&str]) -> Run {
    support::run(&repo_root(), args, "")
}

/// Width, height and frame count of a PNG.
fn png_info(path: &Path) -> (u32, u32, u32) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let reader = png::Decoder::new(std::io::Cursor::new(bytes)).read_info().unwrap();
    let info = reader.info();
    (info.width, info.height, info.animation_control().map_or(1, |a| a.num_frames))
}

#[test]
fn the_flame_scene_renders_to_a_png_of_the_asked_size() {
    let dir = support::scratch("render", "flame");
    let out = dir.join("flame.png");
    let run = rtsl(&["render", "examples/scenes/flame.toml", "-o", out.to_str().unwrap(), "--size", "96x64", "-v"]);
    assert_eq!(run.code, 0, "{run:?}");
    assert!(run.stderr.contains("adapter: "), "-v names the adapter: {run:?}");
    assert_eq!(png_info(&out), (96, 64, 1));
}

#[test]
fn frames_are_numbered_or_one_animated_png() {
    let dir = support::scratch("render", "frames");
    let out = dir.join("f.png");
    let args = [
        "render",
        "examples/scenes/flame.toml",
        "-o",
        out.to_str().unwrap(),
        "--size",
        "32x32",
        "--frames",
        "3",
        "--fps",
        "10",
    ];
    let run = rtsl(&args);
    assert_eq!(run.code, 0, "{run:?}");
    for i in 0..3 {
        assert_eq!(png_info(&dir.join(format!("f-{i:04}.png"))), (32, 32, 1));
    }
    assert!(!out.exists());
    let run = rtsl(&[&args[..], &["--animate"]].concat());
    assert_eq!(run.code, 0, "{run:?}");
    assert_eq!(png_info(&out), (32, 32, 3));
}

#[test]
fn a_bare_shader_renders_on_the_default_scene_with_either_backend() {
    let dir = support::scratch("render", "bare");
    for backend in ["gpu", "cpu"] {
        let out = dir.join(format!("{backend}.png"));
        let run = rtsl(&[
            "render",
            "examples/applytexture.rtsl",
            "-o",
            out.to_str().unwrap(),
            "--size",
            "48x48",
            "--backend",
            backend,
        ]);
        assert_eq!(run.code, 0, "{run:?}");
        assert_eq!(png_info(&out), (48, 48, 1));
    }
    let gpu = std::fs::read(dir.join("gpu.png")).unwrap();
    let cpu = std::fs::read(dir.join("cpu.png")).unwrap();
    let decode = |b: Vec<u8>| {
        let mut r = png::Decoder::new(std::io::Cursor::new(b)).read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size().unwrap()];
        r.next_frame(&mut buf).unwrap();
        buf
    };
    let (g, c) = (decode(gpu), decode(cpu));
    let worst = g.iter().zip(&c).map(|(a, b)| a.abs_diff(*b)).max().unwrap();
    assert!(worst <= 3, "GPU and CPU differ by {worst} levels");
}

#[test]
fn bad_scenes_fail_with_a_span_and_exit_1() {
    let dir = support::scratch("render", "bad");
    let scene = dir.join("bad.toml");
    write(
        &scene,
        &format!(
            "schema = \"rtsl.scene/1\"\n[textures.star]\ngenerate = \"star\"\n[[object]]\nshape = \"quad\"\nshader = \"{}\"\nparams = {{ uv = \"uv\", star = \"stars\" }}\n",
            repo_root().join("examples/applytexture.rtsl").display()
        ),
    );
    let out = dir.join("out.png");
    let run = rtsl(&["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(run.code, 1, "{run:?}");
    assert!(run.stderr.contains("error[scene-texture]: no texture `stars`"), "{run:?}");
    assert!(run.stderr.contains("bad.toml:7:"), "the span points into the scene: {run:?}");
    assert!(run.stderr.contains("textures: star"), "{run:?}");
    assert!(!out.exists());
    let run = rtsl(&["render", "examples/scenes/flame.toml", "-o", "/nonexistent/dir/x.png"]);
    assert_eq!(run.code, 2, "{run:?}");
    assert!(run.stderr.contains("is not a directory"), "{run:?}");
    let run = rtsl(&["render", "examples/scenes/flame.toml", "-o", out.to_str().unwrap(), "--size", "0x10"]);
    assert_eq!(run.code, 2, "{run:?}");
    let run = rtsl(&["render", "examples/scenes/flame.toml", "-o", out.to_str().unwrap(), "--shader", "flame"]);
    assert_eq!(run.code, 2, "{run:?}");
    let run =
        rtsl(&["render", "examples/scenes/flame.toml", "-o", out.to_str().unwrap(), "--frames", "2", "--fps", "0"]);
    assert_eq!(run.code, 2, "{run:?}");
    let huge = [
        "render",
        "examples/scenes/flame.toml",
        "-o",
        out.to_str().unwrap(),
        "--size",
        "4096x4096",
        "--frames",
        "100",
        "--animate",
    ];
    let run = rtsl(&huge);
    assert_eq!(run.code, 2, "{run:?}");
    assert!(run.stderr.contains("--animate holds every frame"), "{run:?}");
}

#[test]
fn no_vulkan_adapter_names_the_package_and_exits_2() {
    let out = support::scratch("render", "noadapter").join("x.png");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_rtsl"))
        .args(["render", "examples/scenes/applytexture.toml", "-o", out.to_str().unwrap()])
        .current_dir(repo_root())
        // The Vulkan loader finds no driver at all.
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("no Vulkan adapter") && stderr.contains("mesa-vulkan-drivers"), "{stderr}");
    assert!(!out.exists());
    // The CPU backend needs none.
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_rtsl"))
        .args([
            "render",
            "examples/scenes/applytexture.toml",
            "-o",
            out.to_str().unwrap(),
            "--backend",
            "cpu",
            "--size",
            "16x16",
        ])
        .current_dir(repo_root())
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(0), "{}", String::from_utf8_lossy(&run.stderr));
}

#[test]
fn inspect_prints_the_variables_and_the_gpu_pixel() {
    let run = rtsl(&["render", "examples/scenes/flame.toml", "--inspect", "256,300"]);
    assert_eq!(run.code, 0, "{run:?}");
    assert!(run.stdout.starts_with("pixel 256,300 of `flame`"), "{run:?}");
    assert!(run.stdout.contains("GPU pixel"), "{run:?}");
    let atten = run.stdout.lines().find(|l| l.contains(" atten ")).unwrap_or_else(|| panic!("{run:?}"));
    assert!(atten.trim_start().starts_with("fragment") && atten.contains("flame.rtsl:"), "{atten}");
    let run = rtsl(&["render", "examples/scenes/flame.toml", "--inspect", "9999,1"]);
    assert_eq!(run.code, 2, "{run:?}");
    let run = rtsl(&["render", "examples/scenes/flame.toml"]);
    assert_eq!(run.code, 2, "-o or --inspect is needed: {run:?}");
}

#[test]
fn error_map_compares_the_gpu_with_the_f64_reference() {
    let dir = support::scratch("render", "error_map");
    let (out, map) = (dir.join("f.png"), dir.join("err.png"));
    let run = rtsl(&[
        "render",
        "examples/scenes/flame.toml",
        "-o",
        out.to_str().unwrap(),
        "--size",
        "48x48",
        "--error-map",
        map.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 0, "{run:?}");
    assert!(run.stdout.starts_with("GPU vs f64 reference: max "), "{run:?}");
    assert_eq!(png_info(&map), (48, 48, 1));
    let run = rtsl(&[
        "render",
        "examples/scenes/flame.toml",
        "-o",
        out.to_str().unwrap(),
        "--backend",
        "cpu",
        "--error-map",
        map.to_str().unwrap(),
    ]);
    assert_eq!(run.code, 2, "{run:?}");
}

#[test]
fn inspect_json_holds_the_fragment_and_its_variables() {
    let run = rtsl(&["render", "examples/scenes/flame.toml", "--inspect", "256,300", "--json", "--size", "512x512"]);
    assert_eq!(run.code, 0, "{run:?}");
    let v: serde_json::Value = serde_json::from_str(&run.stdout).unwrap_or_else(|e| panic!("{e}: {run:?}"));
    assert_eq!(v["schema"], "rtsl.inspect/1");
    assert_eq!(v["pixel"], serde_json::json!([256, 300]));
    let f = &v["fragment"];
    assert_eq!(f["object"], "flame");
    assert_eq!(f["pixel"], v["gpu_pixel"], "GPU and reference agree here");
    let atten = f["variables"].as_array().unwrap().iter().find(|x| x["name"] == "atten").unwrap();
    assert_eq!((atten["stage"].as_str(), atten["type"].as_str()), (Some("fragment"), Some("float")));
    assert!(atten["at"].as_str().unwrap().starts_with("examples/flame.rtsl:"), "{atten}");
    assert_eq!(atten["value"].as_array().map(|a| a.len()), Some(1));
    // The background: no fragment.
    let run = rtsl(&["render", "examples/applytexture.rtsl", "--inspect", "0,0", "--json", "--backend", "cpu"]);
    let v: serde_json::Value = serde_json::from_str(&run.stdout).unwrap_or_else(|e| panic!("{e}: {run:?}"));
    assert!(v["fragment"].is_null() && v["gpu_pixel"].is_null(), "{v}");
}
