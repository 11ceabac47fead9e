//! Formatting as edits: one per changed run of lines (a line diff of the
//! buffer against the formatter's output), so that the cursor, folds and
//! marks elsewhere stay put, and a range can be formatted alone.

use lsp_types::{Range, TextEdit};
use similar::{DiffTag, TextDiff};

use crate::convert::{Encoding, Lines};

/// The edits turning `old` into `new`; with `only`, those whose lines meet
/// that line range of `old` (range formatting).
pub fn edits(old: &str, new: &str, enc: Encoding, only: Option<(u32, u32)>) -> Vec<TextEdit> {
    let (lines, new_lines) = (Lines::new(old), Lines::new(new));
    let diff = TextDiff::from_lines(old, new);
    let mut out = Vec::new();
    // A run replacing as many lines as it removes is one edit per line.
    let mut runs = Vec::new();
    for op in diff.ops() {
        let (o, n) = (op.old_range(), op.new_range());
        match op.tag() {
            DiffTag::Equal => {}
            DiffTag::Replace if o.len() == n.len() => runs.extend(o.zip(n).map(|(a, b)| (a..a + 1, b..b + 1))),
            _ => runs.push((o, n)),
        }
    }
    for (o, n) in runs {
        if let Some((first, last)) = only {
            // A pure insertion sits between two lines: it meets a range touching either.
            let (lo, hi) = (o.start as u32, (o.end.max(o.start + 1) - 1) as u32);
            if hi < first || lo > last {
                continue;
            }
        }
        let (start, end) = (lines.start(o.start), lines.start(o.end));
        let text = &new[new_lines.start(n.start)..new_lines.start(n.end)];
        let range = Range { start: lines.position(enc, start), end: lines.position(enc, end) };
        out.push(TextEdit { range, new_text: text.to_string() });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Applies edits as a client does: all against the original text.
    fn apply(old: &str, e: &[TextEdit], enc: Encoding) -> String {
        let l = Lines::new(old);
        let mut spans: Vec<(usize, usize, &str)> =
            e.iter().map(|e| (l.offset(enc, e.range.start), l.offset(enc, e.range.end), e.new_text.as_str())).collect();
        spans.sort_by_key(|x| std::cmp::Reverse(x.0));
        let mut s = old.to_string();
        for (a, b, t) in spans {
            s.replace_range(a..b, t);
        }
        s
    }

    #[test]
    fn line_edits_reproduce_the_output() {
        let cases = [
            ("a  =1;\n", "a = 1;\n"),
            ("x\né𝔵 y\n", "x\né𝔵  y\n"),
            ("same", "same"),
            ("ab", ""),
            ("", "ab"),
            ("éé", "é"),
            ("a\nb\nc\nd\n", "A\nb\nc\nD\nE\n"),
            ("keep\n\n\nx\n", "keep\n\nx\n"),
            ("no newline", "no newline\n"),
        ];
        for (old, new) in cases {
            for enc in [Encoding::Utf8, Encoding::Utf16] {
                let e = edits(old, new, enc, None);
                assert_eq!(apply(old, &e, enc), new, "{old:?} -> {new:?}");
                assert_eq!(e.is_empty(), old == new);
            }
        }
        // Two separate changes are two edits; a range keeps only its own.
        let e = edits("a\nb\nc\nd\n", "A\nb\nc\nD\n", Encoding::Utf16, None);
        assert_eq!(e.len(), 2);
        let e = edits("a\nb\nc\nd\n", "A\nb\nc\nD\n", Encoding::Utf16, Some((2, 3)));
        assert_eq!(apply("a\nb\nc\nd\n", &e, Encoding::Utf16), "a\nb\nc\nD\n");
    }
}
