//! Shared helpers for the cross-crate tests.

pub mod peers;

use rtsl_compiler::ir::builtin::Pat;
use rtsl_compiler::ir::Type;

use std::path::{Path, PathBuf};

use rtsl_compiler::{analyze, Analysis, FsLoader, Loader, Options};

/// The repository root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("tests/ has a parent").to_path_buf()
}

/// The five corpus shaders of the reference chapter, by file stem.
pub const CORPUS: &[&str] = &["anisotropic1", "anisotropic2", "applytexture", "flame", "volume"];

/// Reads repository files by paths relative to the root, so that paths in
/// results (and snapshots) do not depend on where the checkout is.
pub struct RepoLoader;

impl Loader for RepoLoader {
    fn load(&self, path: &Path) -> Result<String, String> {
        FsLoader.load(&root().join(path))
    }
    fn resolve(&self, path: &Path) -> Option<PathBuf> {
        FsLoader.resolve(&root().join(path))
    }
}

/// Analyses a file of the repository, named relative to its root.
pub fn analyze_repo_file(rel: &str) -> Analysis {
    let text = std::fs::read_to_string(root().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"));
    analyze(Path::new(rel), text, &RepoLoader, &Options::default())
}

/// `code line:col message` per diagnostic, for compact assertions.
pub fn summarize(a: &Analysis) -> Vec<String> {
    a.diagnostics
        .iter()
        .map(|d| {
            let (l, c) = a.sources.line_col(d.primary.span);
            format!("{} {l}:{c} {}", d.code, d.message)
        })
        .collect()
}

/// Every corpus shader lowered with the default light, plus anisotropic2
/// with `simple_light` bound: the programs the back-end tests emit.
pub fn corpus_programs() -> Vec<(String, rtsl_compiler::ir::Program, rtsl_compiler::SourceMap)> {
    use rtsl_compiler::binding::{parse_light, resolve};
    use rtsl_compiler::lower::LightBinding;
    let mut v = Vec::new();
    for stem in CORPUS {
        let a = analyze_repo_file(&format!("examples/{stem}.rtsl"));
        let p = a.lower(a.select_shader(None).expect("one surface shader"), &[LightBinding::default_light()]);
        v.push((stem.to_string(), p.expect("corpus shaders lower"), a.sources));
    }
    let a = analyze_repo_file("examples/anisotropic2.rtsl");
    let spec = parse_light("simple_light:position=[0,0,5,1],lightcolor=[1,1,1,1],ac=1,al=0.01").expect("spec");
    let lights = resolve(&a, &[spec]).expect("simple_light binds");
    let p = a.lower(a.select_shader(None).expect("one surface shader"), &lights).expect("lowers");
    v.push(("anisotropic2+simple".into(), p, a.sources));
    v
}

/// The concrete argument lists a signature stands for: every `floatN`
/// size with all sizes equal, plus each `floatN|float` parameter alone as a
/// scalar (sizes 3 for the rest); `T` as float, float3 and float4; `matrixN`
/// as both matrices.
pub fn signature_instances(params: &[Pat]) -> Vec<Vec<Type>> {
    let with = |n: u8, scalar: Option<usize>, m: Type, t: Type| -> Vec<Type> {
        params
            .iter()
            .enumerate()
            .map(|(i, p)| match *p {
                Pat::Exact(ty) => ty,
                Pat::FloatN => Type::Float(n),
                Pat::FloatNOrScalar if scalar == Some(i) => Type::Float(1),
                Pat::FloatNOrScalar => Type::Float(n),
                Pat::Any | Pat::Numeric => t,
                Pat::MatrixN => m,
            })
            .collect()
    };
    let sized = params.iter().any(|p| matches!(p, Pat::FloatN | Pat::FloatNOrScalar));
    let mut out = Vec::new();
    for m in [Type::Matrix3, Type::Matrix4] {
        for t in [Type::Float(1), Type::Float(3), Type::Float(4)] {
            for n in if sized { 1..=4 } else { 4..=4 } {
                out.push(with(n, None, m, t));
            }
            for (i, p) in params.iter().enumerate() {
                if *p == Pat::FloatNOrScalar {
                    out.push(with(3, Some(i), m, t));
                }
            }
        }
    }
    out.sort_by_key(|v| format!("{v:?}"));
    out.dedup();
    out
}

/// `inputs` with `__mvp` and `__position.w` that put the vertex on the
/// headless device's one pixel.
pub fn on_the_pixel(mut inputs: rtsl_compiler::ir::eval::Inputs) -> rtsl_compiler::ir::eval::Inputs {
    let rows: Vec<rtsl_compiler::ir::numerics::Value> = rtsl_preview::headless::POINT_MVP
        .iter()
        .map(|r| rtsl_compiler::ir::numerics::Value::vector(r).unwrap())
        .collect();
    inputs.predefined.insert(
        rtsl_compiler::ir::Predefined::ApiMvp,
        rtsl_compiler::ir::numerics::construct(&rows, true, rtsl_compiler::ir::numerics::Precision::F64).unwrap(),
    );
    let pos = inputs
        .predefined
        .get(&rtsl_compiler::ir::Predefined::ApiPosition)
        .and_then(|v| v.as_vector())
        .map(|v| v.as_slice().to_vec());
    let pos = pos.unwrap_or(vec![0.0; 4]);
    inputs.predefined.insert(
        rtsl_compiler::ir::Predefined::ApiPosition,
        rtsl_compiler::ir::numerics::Value::vector(&[pos[0], pos[1], pos[2], 1.0]).unwrap(),
    );
    inputs
}
