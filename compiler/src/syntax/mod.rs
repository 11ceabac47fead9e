//! Parsing: tree-sitter CST to [`ast`] item by item, plus syntax diagnostics;
//! for files with nothing to report, a recursive-descent parser that builds
//! the same AST faster (`descent.rs`).

pub mod ast;
mod descent;
mod errors;
mod items;
mod lower;

pub use items::{split as split_items, ItemCache};
pub(crate) use lower::missing_initializer;
pub use lower::{parse_descent, parse_file, parse_file_reusing, parse_tree_sitter, parse_whole, ParsedFile, KEYWORDS};

/// Expressions nested deeper than this are not analysed (`limit-nesting`).
pub const MAX_NESTING: usize = 256;
/// Files larger than this are not parsed (`limit-file-size`).
pub const MAX_FILE_SIZE: usize = 4 << 20;
