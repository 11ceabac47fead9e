//! Scene files: what a mistake in one says (code, message, the text its
//! span covers), which entries are warned about as unused, and that all of
//! it happens before any GPU work (nothing here opens a device).

use std::path::{Path, PathBuf};

use rtsl_compiler::Severity;
use rtsl_preview::scene::{self, Report};

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

/// A scene file with `body` after the schema line, in its own directory.
fn scene_file(name: &str, body: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("scenes").join(name);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scene.toml");
    let text = body.replace("EXAMPLES", &examples().display().to_string());
    std::fs::write(&path, text).unwrap();
    path
}

const FLAME: &str = r#"schema = "rtsl.scene/1"
[textures.noise]
generate = "noise"
[textures.perm]
generate = "permutation"
[textures.depth]
generate = "packed_depth"
[[object]]
shape = "quad"
shader = "EXAMPLES/flame.rtsl"
params = { uv = "uv", time = "time", permutetex = "perm", noisetex = "noise", depthtex = "depth" }
"#;

fn fails(name: &str, body: &str) -> Report {
    match scene::load(&scene_file(name, body)) {
        Ok(_) => panic!("{name}: the scene loads"),
        Err(r) => r,
    }
}

/// The first error's code and the text its span covers.
fn first_error(r: &Report) -> (&'static str, String, &str) {
    let d = r.diagnostics.iter().find(|d| d.severity == Severity::Error).unwrap_or_else(|| panic!("no error: {r:?}"));
    (d.code, d.message.clone(), &r.text[d.span.clone()])
}

#[test]
fn the_flame_scene_loads_without_warnings() {
    let (s, report) = scene::load(&scene_file("flame_ok", FLAME)).unwrap_or_else(|r| panic!("{r:?}"));
    assert!(report.diagnostics.is_empty(), "{:?}", report.diagnostics);
    assert_eq!(s.objects.len(), 1);
    assert!(s.textures.iter().any(|t| t.packed_depth == Some(1024)));
}

#[test]
fn mistakes_are_reported_at_their_text() {
    let cases: &[(&str, String, &str, &str, &str)] = &[
        ("syntax", FLAME.replace("[[object]]", "[[object]"), "scene-syntax", "", ""),
        (
            "unknown_key",
            FLAME.replace("shape = \"quad\"", "shap = \"quad\""),
            "scene-schema",
            "unknown field `shap`",
            "shap",
        ),
        ("schema", FLAME.replace("rtsl.scene/1", "rtsl.scene/9"), "scene-schema", "unknown schema", "\"rtsl.scene/9\""),
        (
            "texture_name",
            FLAME.replace("noisetex = \"noise\"", "noisetex = \"nois\""),
            "scene-texture",
            "no texture `nois`",
            "\"nois\"",
        ),
        (
            "param_name",
            FLAME.replace("time = \"time\"", "tme = \"time\""),
            "scene-parameter",
            "did you mean `time`?",
            "\"time\"",
        ),
        (
            "range_name",
            FLAME.replace("depthtex = \"depth\" }", "depthtex = \"depth\" }\nranges = { tme = [0, 1] }"),
            "scene-parameter",
            "no parameter `tme` to range",
            "[0, 1]",
        ),
        (
            "range_order",
            FLAME.replace("depthtex = \"depth\" }", "depthtex = \"depth\" }\nranges = { time = [1, 0] }"),
            "scene-value",
            "low < high",
            "[1, 0]",
        ),
        (
            "param_type",
            FLAME.replace("time = \"time\"", "time = [1, 2]"),
            "scene-value",
            "`time` is a `float`",
            "[1, 2]",
        ),
        (
            "generator",
            FLAME.replace("generate = \"noise\"", "generate = \"noize\""),
            "scene-value",
            "no texture generator `noize`",
            "\"noize\"",
        ),
        ("shape", FLAME.replace("shape = \"quad\"", "shape = \"qaud\""), "scene-value", "no shape `qaud`", "\"qaud\""),
        (
            "obj",
            FLAME.replace("shape = \"quad\"", "shape = \"obj\"\nfile = \"missing.obj\""),
            "scene-file",
            "cannot read",
            "\"missing.obj\"",
        ),
        (
            "blend",
            FLAME.replace("shape = \"quad\"", "shape = \"quad\"\nblend = \"over\""),
            "scene-value",
            "blend is",
            "\"over\"",
        ),
        ("shader_file", FLAME.replace("flame.rtsl", "nothere.rtsl"), "scene-file", "cannot read shader", ""),
        (
            "light",
            FLAME.replace("[[object]]", "[[light]]\nshader = \"no_light\"\n[[object]]"),
            "scene-light",
            "no light shader `no_light`",
            "",
        ),
        (
            "size",
            FLAME.replace("[textures.noise]", "size = [0, 10]\n[textures.noise]"),
            "scene-value",
            "each side",
            "[0, 10]",
        ),
        (
            "camera",
            FLAME.replace("[textures.noise]", "[camera]\neye = [0, 0, 1]\nnear = 5.0\nfar = 1.0\n[textures.noise]"),
            "scene-value",
            "must exceed the near",
            "1.0",
        ),
    ];
    for (name, body, code, message, covered) in cases {
        let r = fails(name, body);
        let (c, m, text) = first_error(&r);
        assert_eq!(c, *code, "{name}: {m}");
        assert!(m.contains(message), "{name}: {m:?} lacks {message:?}");
        if !covered.is_empty() {
            assert_eq!(text, *covered, "{name}: {m}");
        }
    }
}

#[test]
fn a_parameter_the_program_reads_must_have_a_value() {
    let r = fails("missing", &FLAME.replace(", depthtex = \"depth\"", ""));
    let (code, m, text) = first_error(&r);
    assert_eq!(code, "scene-parameter");
    assert!(m.contains("reads `depthtex` (texref)"), "{m}");
    assert!(text.contains("flame.rtsl"), "{text}");
    // Its texture is now unread: that is a warning, reported with the error
    // only once the scene is otherwise sound.
}

#[test]
fn unused_entries_are_warned_about_and_the_scene_still_loads() {
    let body = FLAME.replace("[[object]]", "[textures.spare]\ngenerate = \"star\"\n[[object]]");
    let (_, report) = scene::load(&scene_file("unused", &body)).unwrap_or_else(|r| panic!("{r:?}"));
    let w: Vec<_> =
        report.diagnostics.iter().map(|d| (d.code, d.message.as_str(), &report.text[d.span.clone()])).collect();
    assert_eq!(w.len(), 1, "{w:?}");
    assert_eq!(w[0].0, "scene-unused");
    assert!(w[0].1.contains("no object reads texture `spare`"), "{w:?}");
    assert_eq!(w[0].2, "[textures.spare]", "{w:?}");
    // A light no shader reads (the flame uses none).
    let body = FLAME.replace("[[object]]", "[[light]]\nshader = \"default_light\"\n[[object]]");
    let (_, report) = scene::load(&scene_file("unused_light", &body)).unwrap_or_else(|r| panic!("{r:?}"));
    assert!(
        report.diagnostics.iter().any(|d| d.code == "scene-unused" && d.message.contains("light")),
        "{:?}",
        report.diagnostics
    );
}

#[test]
fn a_shader_with_errors_comes_back_with_its_diagnostics() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("scenes").join("broken");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("broken.rtsl"), "surface shader float4 s() { return undefined_name; }\n").unwrap();
    let path = dir.join("scene.toml");
    std::fs::write(&path, "schema = \"rtsl.scene/1\"\n[[object]]\nshape = \"cube\"\nshader = \"broken.rtsl\"\n")
        .unwrap();
    let r = scene::load(&path).unwrap_err();
    assert_eq!(first_error(&r).0, "scene-shader");
    assert_eq!(r.shaders.len(), 1);
    assert!(
        r.shaders[0].diagnostics.iter().any(|d| d.message.contains("undefined_name")),
        "{:?}",
        r.shaders[0].diagnostics
    );
}

#[test]
fn the_default_scene_gives_every_read_parameter_a_value() {
    for stem in ["anisotropic1", "anisotropic2", "applytexture", "flame", "volume"] {
        let (s, report) = scene::default_for(&examples().join(format!("{stem}.rtsl")), None, &Default::default())
            .unwrap_or_else(|r| panic!("{stem}: {r:?}"));
        assert!(report.diagnostics.is_empty(), "{stem}");
        let o = &s.objects[0];
        let reads = o.params.iter().filter(|p| p.is_some()).count();
        assert!(reads > 0, "{stem}");
        // Every frame's host program evaluates: nothing is unbound.
        rtsl_preview::frame::frame(&s, 0.0, [8, 8], rtsl_compiler::ir::numerics::Precision::F32)
            .unwrap_or_else(|e| panic!("{stem}: {e}"));
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 48, ..Default::default() })]
    /// No edit of a scene file makes the loader panic: any byte deleted,
    /// replaced or inserted gives a scene or diagnostics with spans inside
    /// the text.
    #[test]
    fn mutated_scenes_load_or_are_diagnosed(edits in proptest::collection::vec((0usize..10_000, 0u8..3, 0u8..128), 1..6)) {
        let mut text = FLAME.replace("EXAMPLES", &examples().display().to_string()).into_bytes();
        for (at, kind, byte) in edits {
            let at = at % (text.len() + 1);
            match kind {
                0 if at < text.len() => { text.remove(at); }
                1 if at < text.len() => text[at] = byte,
                _ => text.insert(at, byte),
            }
        }
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("scenes").join("mutated");
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("scene.toml");
        std::fs::write(&path, &text).unwrap();
        match scene::load(&path) {
            Ok(_) => {}
            Err(r) => {
                proptest::prop_assert!(r.errors() > 0);
                for d in &r.diagnostics {
                    proptest::prop_assert!(d.span.end <= r.text.len() && d.span.start <= d.span.end, "{d:?}");
                }
            }
        }
    }
}

#[test]
fn unsaved_buffers_stand_in_for_the_shader_and_its_included_files() {
    let scene_path = examples().join("scenes/flame.toml");
    let flame = examples().join("flame.rtsl");
    let wgsl = |s: &scene::Scene| s.objects.iter().find(|o| o.name == "flame").unwrap().wgsl.clone();
    let (disk, _) = scene::load(&scene_path).unwrap();
    let text = std::fs::read_to_string(&flame).unwrap();
    let hotter = text.replace("float FlameTemperature = 0.6;", "float FlameTemperature = 0.9;");
    assert_ne!(hotter, text);
    let mut buffers = scene::Buffers::default();
    buffers.set(&flame, 1, Some(&hotter));
    let mut cache = scene::TextureCache::default();
    let (edited, _) = scene::load_cached(&scene_path, &mut cache, &buffers).unwrap();
    assert_ne!(wgsl(&disk), wgsl(&edited), "the buffer was not read");
    // Broken as typed: the shader's own diagnostics come back.
    buffers.set(&flame, 2, Some("surface shader float4 flame("));
    let r = scene::load_cached(&scene_path, &mut cache, &buffers).unwrap_err();
    assert!(r.shaders.iter().any(|a| !a.diagnostics.is_empty()), "{:?}", r.diagnostics);

    // An included file's buffer is read too.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("scenes").join("buffered_include");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("lib.rtsl"), "float k() { return 0.25; }\n").unwrap();
    let main = "#include \"lib.rtsl\"\nsurface shader float4 s() { return {k(), k(), k(), 1}; }\n";
    std::fs::write(dir.join("s.rtsl"), main).unwrap();
    let colour = |b: &scene::Buffers| {
        let (s, _) = scene::default_for(&dir.join("s.rtsl"), None, b).unwrap();
        s.objects[0].wgsl.clone()
    };
    let mut b = scene::Buffers::default();
    let before = colour(&b);
    b.set(&dir.join("lib.rtsl"), 1, Some("float k() { return 0.75; }\n"));
    assert_ne!(colour(&b), before, "the included file's buffer was not read");
}

#[test]
fn slider_ranges_hold_the_value() {
    use rtsl_compiler::ir::Type;
    assert_eq!(scene::slider_range(Type::Clampf(1), 0.3), [0.0, 1.0]);
    assert_eq!(scene::slider_range(Type::Float(1), 0.6), [0.0, 1.2]);
    assert_eq!(scene::slider_range(Type::Float(1), -3.0), [-6.0, 0.0]);
    assert_eq!(scene::slider_range(Type::Float(1), 0.0), [0.0, 1.0]);
}
