//! The parse tree kept between edits for incremental reparsing, opaque to
//! callers: they tell it how the text changed, and hand it back to the
//! next analysis (the parser library stays an implementation detail).

use tree_sitter::{InputEdit, Point, Tree};

/// The syntax tree of an earlier text of a file.
#[derive(Clone, Debug)]
pub struct ReuseTree(pub(crate) Tree);

/// Row and byte column of a byte offset, as the parser counts them.
fn point(text: &str, offset: usize) -> Point {
    let before = &text.as_bytes()[..offset.min(text.len())];
    let row = before.iter().filter(|&&b| b == b'\n').count();
    let column = before.len() - before.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    Point { row, column }
}

impl ReuseTree {
    /// Records that bytes `start..end` of `before` (the text this tree is
    /// of) were replaced by `new`; offsets past the text are clamped.
    pub fn edit(&mut self, before: &str, start: usize, end: usize, new: &str) {
        let end = end.min(before.len());
        let start = start.min(end);
        let (start_position, old_end_position) = (point(before, start), point(before, end));
        let new_end_position = match new.rfind('\n') {
            Some(i) => Point { row: start_position.row + new.matches('\n').count(), column: new.len() - i - 1 },
            None => Point { row: start_position.row, column: start_position.column + new.len() },
        };
        self.0.edit(&InputEdit {
            start_byte: start,
            old_end_byte: end,
            new_end_byte: start + new.len(),
            start_position,
            old_end_position,
            new_end_position,
        });
    }
}
