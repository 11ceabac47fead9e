//! Formatting as the smallest edit: the formatter's output differs from
//! the buffer only between their common prefix and suffix, so one edit
//! replaces just that (the cursor and folds elsewhere stay put).

use lsp_types::{Range, TextEdit};

use crate::convert::{Encoding, Lines};

pub fn edits(old: &str, new: &str, enc: Encoding) -> Vec<TextEdit> {
    if old == new {
        return Vec::new();
    }
    let mut prefix = old.bytes().zip(new.bytes()).take_while(|(a, b)| a == b).count();
    while !old.is_char_boundary(prefix) || !new.is_char_boundary(prefix) {
        prefix -= 1;
    }
    let max_suffix = old.len().min(new.len()) - prefix;
    let mut suffix = old.bytes().rev().zip(new.bytes().rev()).take(max_suffix).take_while(|(a, b)| a == b).count();
    while !old.is_char_boundary(old.len() - suffix) || !new.is_char_boundary(new.len() - suffix) {
        suffix -= 1;
    }
    let lines = Lines::new(old);
    let range = Range { start: lines.position(enc, prefix), end: lines.position(enc, old.len() - suffix) };
    vec![TextEdit { range, new_text: new[prefix..new.len() - suffix].to_string() }]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn apply(old: &str, e: &[TextEdit], enc: Encoding) -> String {
        let mut s = old.to_string();
        for e in e {
            let l = Lines::new(old);
            let (a, b) = (l.offset(enc, e.range.start), l.offset(enc, e.range.end));
            s.replace_range(a..b, &e.new_text);
        }
        s
    }

    #[test]
    fn one_minimal_edit_reproduces_the_output() {
        for (old, new) in [
            ("a  =1;\n", "a = 1;\n"),
            ("x\né𝔵 y\n", "x\né𝔵  y\n"),
            ("same", "same"),
            ("ab", ""),
            ("", "ab"),
            ("éé", "é"),
        ] {
            for enc in [Encoding::Utf8, Encoding::Utf16] {
                let e = edits(old, new, enc);
                assert_eq!(apply(old, &e, enc), new, "{old:?} -> {new:?}");
                assert!(e.len() <= 1);
            }
        }
    }
}
