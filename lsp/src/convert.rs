//! Byte offsets ↔ LSP positions (UTF-16 code units, the protocol default)
//! and file URIs ↔ paths.

use std::path::PathBuf;

use lsp_types::{Position, Range, Uri};
use rtsl_compiler::source::SourceFile;
use rtsl_compiler::Span;

pub fn position(f: &SourceFile, offset: u32) -> Position {
    let line = f.line_index(offset);
    let start = f.line_start(line).unwrap_or(0);
    let end = (offset as usize).min(f.text.len());
    let col: usize = f.text.get(start..end).map_or(0, |s| s.chars().map(char::len_utf16).sum());
    Position { line: line as u32, character: col as u32 }
}

pub fn range(f: &SourceFile, span: Span) -> Range {
    Range { start: position(f, span.start), end: position(f, span.end) }
}

/// The byte offset of an LSP position (clamped into the text).
pub fn offset(f: &SourceFile, p: Position) -> usize {
    let Some(range) = f.line_range(p.line as usize) else { return f.text.len() };
    let line = &f.text[range.clone()];
    let mut units = 0u32;
    for (i, c) in line.char_indices() {
        if units >= p.character || c == '\n' {
            return range.start + i;
        }
        units += c.len_utf16() as u32;
    }
    range.end
}

pub fn path(uri: &Uri) -> PathBuf {
    let s = uri.as_str();
    let raw = s.strip_prefix("file://").unwrap_or(s);
    // Percent-decoding of the path part.
    let bytes = raw.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let (Some(h), Some(l)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    PathBuf::from(String::from_utf8_lossy(&out).into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utf16_columns_round_trip() {
        let f = SourceFile::new("x".into(), "a\n// é𝔵 x\nb".into());
        let x = f.text.rfind('x').unwrap() as u32;
        let p = position(&f, x);
        assert_eq!(p, Position { line: 1, character: 7 }, "é is one unit, 𝔵 two");
        assert_eq!(offset(&f, p), x as usize);
        assert_eq!(offset(&f, Position { line: 9, character: 0 }), f.text.len());
    }

    #[test]
    fn file_uris_decode() {
        let uri: Uri = "file:///tmp/a%20b/c.rtsl".parse().unwrap();
        assert_eq!(path(&uri), PathBuf::from("/tmp/a b/c.rtsl"));
    }
}
