//! Parsing: tree-sitter CST to [`ast`], plus syntax diagnostics.

pub mod ast;
mod errors;
mod lower;
mod reuse;

pub(crate) use lower::missing_initializer;
pub use lower::{parse_file, parse_file_reusing, ParsedFile, KEYWORDS};
pub use reuse::ReuseTree;

/// Expressions nested deeper than this are not analysed (`limit-nesting`).
pub const MAX_NESTING: usize = 256;
/// Files larger than this are not parsed (`limit-file-size`).
pub const MAX_FILE_SIZE: usize = 4 << 20;
