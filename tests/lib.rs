//! Shared helpers for the cross-crate tests.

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
