//! Scratch files for the CLI's end-to-end tests.

#![allow(dead_code)] // Each test file uses a different part.

use std::path::{Path, PathBuf};

/// A fresh, empty directory for one test, under Cargo's temporary
/// directory for this package's tests (`area` keeps test files apart).
pub fn scratch(area: &str, name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(area).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Writes `text` at `path`, creating its directory.
pub fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}
