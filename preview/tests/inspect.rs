//! The pixel inspector (CPU reference): the fragment it reports is the one
//! the reference renderer wrote at that pixel, and its variables are the
//! program's, with their stages.

use std::path::{Path, PathBuf};

use rtsl_compiler::ir::numerics::{Precision, Value};
use rtsl_compiler::ir::Level;
use rtsl_preview::{cpu, scene};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn scalar(i: &cpu::Inspection, name: &str) -> f64 {
    let v = i.variables.iter().rev().find(|v| v.name == name).unwrap_or_else(|| panic!("no `{name}`"));
    v.value.as_scalar().unwrap_or_else(|| panic!("`{name}` = {:?}", v.value))
}

#[test]
fn the_inspected_fragment_is_the_rendered_pixel() {
    let size = [64, 64];
    for (scene_path, pixels) in [
        ("examples/scenes/flame.toml", [[32, 38], [30, 50], [5, 5]]),
        ("preview/tests/scenes/derivatives.toml", [[40, 40], [41, 41], [20, 50]]),
        ("examples/scenes/volume.toml", [[32, 32], [33, 30], [10, 40]]),
    ] {
        let (s, _) = scene::load(&root().join(scene_path)).unwrap_or_else(|r| panic!("{r:?}"));
        let image = cpu::render(&s, s.time, size, Precision::F32).unwrap();
        for at in pixels {
            let i = cpu::inspect(&s, s.time, size, Precision::F32, at)
                .unwrap()
                .unwrap_or_else(|| panic!("{scene_path} {at:?}"));
            assert_eq!(i.pixel, image.pixels[(at[1] * size[0] + at[0]) as usize], "{scene_path} at {at:?}");
        }
    }
}

#[test]
fn the_flame_s_variables_have_their_stages_and_values() {
    let (s, _) = scene::load(&root().join("examples/scenes/flame.toml")).unwrap();
    let i = cpu::inspect(&s, 2.1, [64, 64], Precision::F64, [32, 40]).unwrap().unwrap();
    assert_eq!(i.object, "flame");
    let stage = |name: &str| i.variables.iter().find(|v| v.name == name).map(|v| v.stage);
    assert_eq!(stage("framediff"), Some(Level::PrimitiveGroup));
    assert_eq!(stage("atten"), Some(Level::Fragment));
    // The host program runs in the reference's precision: in f32 this
    // would be 0.42000001668930054.
    assert_eq!(scalar(&i, "framediff"), 2.1 * 0.2);
    // `u` is interpolated per vertex and promoted: both show the same value.
    let u: Vec<f64> = i.variables.iter().filter(|v| v.name == "u").filter_map(|v| v.value.as_scalar()).collect();
    assert_eq!(u.len(), 2, "{:?}", i.variables.iter().filter(|v| v.name == "u").collect::<Vec<_>>());
    assert!((u[0] - u[1]).abs() < 1e-12 && (0.0..1.0).contains(&u[0]), "{u:?}");
    // The output is what `atten` and `density` make of it.
    let alpha = scalar(&i, "density") * scalar(&i, "atten").min(1.0);
    let Value::Float(c) = i.color else { panic!("{:?}", i.color) };
    assert!((c.as_slice()[3] - alpha).abs() < 1e-12, "{alpha} vs {:?}", i.color);
    assert!(i.variables.iter().all(|v| v.at.contains("flame.rtsl:")), "{:?}", i.variables[0]);
}

#[test]
fn the_background_has_no_fragment_and_outside_is_an_error() {
    let (s, _) = scene::default_for(&root().join("examples/applytexture.rtsl"), None, &Default::default()).unwrap();
    assert!(cpu::inspect(&s, 0.0, [32, 32], Precision::F32, [0, 0]).unwrap().is_none());
    assert!(cpu::inspect(&s, 0.0, [32, 32], Precision::F32, [16, 16]).unwrap().is_some());
    assert!(cpu::inspect(&s, 0.0, [32, 32], Precision::F32, [32, 0]).is_err());
}
