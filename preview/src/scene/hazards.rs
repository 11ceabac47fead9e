//! The numerical hazards of a scene's objects: range analysis of each
//! program with the inputs' ranges the scene gives (its values and slider
//! `ranges`, its meshes' attributes, a clock from the scene's time on),
//! falling back to the language's where the scene says nothing.

use rtsl_compiler::ir::numerics::Value;
use rtsl_compiler::ir::range::{analyse, language_input, Interval};
use rtsl_compiler::ir::{Input, Type};

use super::{Object, Scene, Shape, Source};
use crate::frame::{predefined_stream, stream};
use crate::mesh::Mesh;

/// Each component's bounds over a mesh's vertices.
fn bounds(mesh: &Mesh, s: super::Stream, n: usize) -> Vec<Interval> {
    let count = mesh.positions.len();
    (0..n)
        .map(|k| {
            let xs = (0..count).map(|i| stream(mesh, s, i)[k]);
            let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)));
            if lo <= hi {
                Interval::new(lo, hi)
            } else {
                Interval::ANY
            }
        })
        .collect()
}

fn points(v: &Value) -> Option<Vec<Interval>> {
    Some(v.as_vector()?.as_slice().iter().map(|&x| Interval::point(x)).collect())
}

/// The range of input `input` (of type `ty`) of `o`'s program in the scene,
/// whose clock starts at `time` and runs on.
pub fn input_range(o: &Object, time: f64, input: &Input, ty: Type) -> Vec<Interval> {
    let language = || language_input(input, ty);
    let n = language().len();
    let mesh = match &o.shape {
        Shape::Mesh(m) => Some(m),
        Shape::Slices { .. } => None,
    };
    let found = match input {
        Input::Param { index, name } => match o.params.get(*index).cloned().flatten() {
            Some(Source::Value(v)) => points(&v).map(|p| match o.ranges.get(name) {
                // A slider moves the value within its range.
                Some([lo, hi]) => p.iter().map(|c| Interval::new(c.lo.min(*lo), c.hi.max(*hi))).collect(),
                None => p,
            }),
            Some(Source::Time) => Some(vec![Interval::new(time.min(0.0), f64::INFINITY)]),
            Some(Source::Stream(s)) => mesh.map(|m| bounds(m, s, n)),
            _ => None,
        },
        Input::Predefined(p) => predefined_stream(*p).and_then(|s| mesh.map(|m| bounds(m, s, n))),
        Input::LightParam { light, index, .. } => {
            o.light_params.get(*light).and_then(|l| l.get(*index)).and_then(points)
        }
        _ => None,
    };
    match found {
        // Never wider than the language says (a clampf stays in [0, 1]).
        Some(v) if v.len() == n => v.iter().zip(language()).map(|(s, l)| s.meet(l)).collect(),
        _ => language(),
    }
}

impl Scene {
    /// Every object's hazard warnings under the scene's ranges, one line
    /// each, `file:line: [code] message (range)`, without repeats (objects
    /// sharing a shader).
    pub fn hazards(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for o in &self.objects {
            let Some(sources) = &o.sources else { continue };
            let ranges = |i: &Input, ty: Type| input_range(o, self.time, i, ty);
            let found = analyse(&o.program, &ranges).hazards;
            for d in rtsl_compiler::hazards::warnings_in(None, sources, &o.program, &found) {
                let (line, _) = sources.line_col(d.primary.span);
                let file = sources.get(d.primary.span.file).path.display().to_string();
                let text = format!("{file}:{line}: [{}] {} ({})", d.code, d.message, d.primary.message);
                if !out.contains(&text) {
                    out.push(text);
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use std::path::Path;

    #[test]
    fn the_flame_scene_gives_the_clock_and_the_quad_its_bounds() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let (scene, _) = super::super::load(&root.join("examples/scenes/flame.toml")).expect("loads");
        let h = scene.hazards();
        let has = |code: &str, line: usize| h.iter().any(|l| l.contains(&format!("flame.rtsl:{line}: [{code}]")));
        // On the quad v is in [0, 1]: sqrt(v) is defined, 1/sqrt(v) is not at 0.
        assert!(has("hazard-div-zero", 114), "{h:#?}");
        assert!(h.iter().any(|l| l.contains("[hazard-div-zero]") && l.contains("[0, 1]")), "{h:#?}");
        // The window's clock runs on: floor(time * 6) loses its fraction.
        assert!(has("hazard-large-argument", 86), "{h:#?}");
        assert!(!h.iter().any(|l| l.contains("stone.rtsl")), "{h:#?}");
    }
}
