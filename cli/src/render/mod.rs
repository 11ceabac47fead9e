//! Diagnostic output formats.

pub mod github;
pub mod human;
pub mod json;
pub mod sarif;

pub fn summary(files: usize, errors: usize, warnings: usize) -> String {
    let plural = |n: usize, w: &str| if n == 1 { format!("{n} {w}") } else { format!("{n} {w}s") };
    format!("checked {}: {}, {}", plural(files, "file"), plural(errors, "error"), plural(warnings, "warning"))
}
