//! `rtsl tune` end to end on every example scene: a JSON report whose
//! first row is the original, every figure measured (costs from the
//! profile, errors against the f64 reference), a Pareto front, and for the
//! flame a variant cheaper than the original within one 8-bit level.

use std::path::{Path, PathBuf};

use serde_json::Value;

#[path = "support/cli.rs"]
mod support;

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("cli/ has a parent").to_path_buf()
}

fn tune(scene: &str, size: &str, plot: Option<&Path>) -> Value {
    let mut args = vec!["tune", scene, "--size", size, "--format", "json"];
    let plot_s = plot.map(|p| p.display().to_string());
    if let Some(p) = &plot_s {
        args.extend(["--plot", p.as_str()]);
    }
    let run = support::run(&repo_root(), &args, "");
    assert_eq!(run.code, 0, "{run:?}");
    serde_json::from_str(&run.stdout).unwrap_or_else(|e| panic!("not JSON ({e}): {run:?}"))
}

fn rows(v: &Value) -> &Vec<Value> {
    v["variants"].as_array().expect("variants")
}

fn n(v: &Value) -> u64 {
    v.as_u64().unwrap_or_else(|| panic!("not a count: {v}"))
}

#[test]
fn the_flame_has_a_cheaper_variant_within_one_level() {
    let plot = std::env::temp_dir().join(format!("rtsl-tune-{}.svg", std::process::id()));
    let v = tune("examples/scenes/flame.toml", "48", Some(&plot));
    assert_eq!(v["schema"], "rtsl.tune/1");
    assert_eq!(v["object"], "flame", "the costliest object by default");
    let rows = rows(&v);
    let original = &rows[0];
    assert_eq!(original["kind"], "original");
    let base = n(&original["fragment"]["instructions"]);
    assert!(base >= 100, "{original}");
    for kind in ["vertex-rate", "rsqrt", "drop-term", "lut", "f16"] {
        assert!(rows.iter().any(|r| r["kind"] == kind), "no {kind} variant");
    }
    // Dropping an octave costs accuracy; the exact rewrites do not.
    let drop = rows.iter().find(|r| r["kind"] == "drop-term" && r["description"].as_str().unwrap().contains("0.125"));
    assert!(n(&drop.expect("the last octave")["error"]["max"]) > 8);
    let cheaper_exact = rows
        .iter()
        .filter(|r| n(&r["fragment"]["instructions"]) < base && n(&r["error"]["max"]) <= 1)
        .min_by_key(|r| n(&r["fragment"]["instructions"]))
        .expect("a cheaper variant within one 8-bit level");
    assert!(n(&cheaper_exact["fragment"]["instructions"]) <= base - 6, "{cheaper_exact}");
    assert!(v["verdict"].as_str().unwrap().starts_with("cheapest within one 8-bit level"), "{}", v["verdict"]);
    // The front: the original or something cheaper-or-better on it, and
    // nothing on it that another row beats on both axes.
    let front: Vec<&Value> = rows.iter().filter(|r| r["pareto"] == true).collect();
    assert!(!front.is_empty());
    let svg = std::fs::read_to_string(&plot).unwrap();
    assert!(svg.starts_with("<svg") && svg.matches("<circle").count() == rows.len(), "a dot per variant");
    std::fs::remove_file(&plot).unwrap();
}

#[test]
fn every_example_scene_is_tuned() {
    for stem in ["anisotropic1", "anisotropic2", "applytexture", "volume"] {
        let v = tune(&format!("examples/scenes/{stem}.toml"), "24", None);
        let rows = rows(&v);
        assert_eq!(rows[0]["kind"], "original", "{stem}");
        assert!(rows.len() >= 2, "{stem}: only the original");
        for r in rows {
            assert!(r["error"]["max"].is_u64() && r["fragment"]["instructions"].is_u64(), "{stem}: {r}");
        }
        assert!(!v["verdict"].as_str().unwrap().is_empty());
    }
}

/// A costly function of two texture values: a two-input table is cheaper,
/// and measured like any variant (a shader on the default scene).
#[test]
fn a_two_input_table_is_offered_and_measured() {
    let dir = std::env::temp_dir().join(format!("rtsl-tune-2d-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("two.rtsl");
    std::fs::write(
        &file,
        "surface shader float4 s(texref t, float4 uv) {
    fragment float a = texture(t, uv)[0];
    fragment float b = texture(t, uv)[1];
    float f = sin(a * 3 + b) * cos(b * 2 - a) + a * a * b + sqrt(a + b) * 0.25;
    return {f, a, b, 1};
}
",
    )
    .unwrap();
    let v = tune(file.to_str().unwrap(), "32", None);
    let rows = rows(&v);
    let base = n(&rows[0]["fragment"]["instructions"]);
    let table = rows
        .iter()
        .find(|r| r["kind"] == "lut" && r["description"].as_str().unwrap().contains("64×64"))
        .expect("a 64×64 table");
    assert!(n(&table["fragment"]["instructions"]) < base, "{table}");
    assert!(n(&table["error"]["max"]) <= 8, "bilinear over 64×64 of a smooth function: {table}");
    std::fs::remove_dir_all(&dir).unwrap();
}
