//! Byte offsets ↔ LSP positions in the negotiated encoding (UTF-8 when the
//! client offers it, else the protocol's default UTF-16), and file URIs ↔
//! paths.

use std::path::{Path, PathBuf};

use lsp_types::{Position, Range, Uri};
use rtsl_compiler::source::SourceFile;
use rtsl_compiler::Span;

#[derive(Copy, Clone, Debug, PartialEq, Eq, Default)]
pub enum Encoding {
    Utf8,
    #[default]
    Utf16,
}

impl Encoding {
    fn width(self, c: char) -> u32 {
        match self {
            Encoding::Utf8 => c.len_utf8() as u32,
            Encoding::Utf16 => c.len_utf16() as u32,
        }
    }
}

/// The column of `offset` on the line starting at byte `start`.
fn column(text: &str, start: usize, offset: usize, enc: Encoding) -> u32 {
    let end = floor_char(text, offset.min(text.len()));
    text.get(start..end).map_or(0, |s| s.chars().map(|c| enc.width(c)).sum())
}

/// The byte offset of column `character` on the line `start..next` (`next`:
/// the next line's start, or the text's end). A column past the line's end
/// is its end, before the `\n` or `\r\n`.
fn offset_at(text: &str, start: usize, next: usize, character: u32, enc: Encoding) -> usize {
    let line = &text[start..next];
    let content = line.strip_suffix('\n').map_or(line, |l| l.strip_suffix('\r').unwrap_or(l));
    let mut units = 0u32;
    for (i, c) in content.char_indices() {
        if units >= character {
            return start + i;
        }
        units += enc.width(c);
    }
    start + content.len()
}

fn floor_char(s: &str, mut i: usize) -> usize {
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// Line starts of a text, for converting without a [`SourceFile`].
pub struct Lines<'a> {
    text: &'a str,
    starts: Vec<usize>,
}

impl<'a> Lines<'a> {
    pub fn new(text: &'a str) -> Lines<'a> {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        Lines { text, starts }
    }

    /// The byte offset where line `line` starts (the text's end past the last).
    pub fn start(&self, line: usize) -> usize {
        self.starts.get(line).copied().unwrap_or(self.text.len())
    }

    pub fn position(&self, enc: Encoding, offset: usize) -> Position {
        let offset = floor_char(self.text, offset.min(self.text.len()));
        let line = self.starts.partition_point(|&s| s <= offset) - 1;
        Position { line: line as u32, character: column(self.text, self.starts[line], offset, enc) }
    }

    /// The byte offset of `p`, clamped into the text: a column past the end
    /// of its line is the line's end, a line past the end is the text's end.
    pub fn offset(&self, enc: Encoding, p: Position) -> usize {
        let Some(&start) = self.starts.get(p.line as usize) else { return self.text.len() };
        offset_at(self.text, start, self.start(p.line as usize + 1), p.character, enc)
    }
}

/// Conversions for one file of an analysis.
#[derive(Copy, Clone)]
pub struct Conv<'a> {
    pub file: &'a SourceFile,
    pub enc: Encoding,
}

impl Conv<'_> {
    pub fn position(&self, offset: u32) -> Position {
        let f = self.file;
        let line = f.line_index(offset);
        let start = f.line_start(line).unwrap_or(0);
        Position { line: line as u32, character: column(&f.text, start, offset as usize, self.enc) }
    }

    pub fn range(&self, span: Span) -> Range {
        Range { start: self.position(span.start), end: self.position(span.end) }
    }

    /// The byte offset of `p` (clamped into the text).
    pub fn offset(&self, p: Position) -> usize {
        let f = self.file;
        let Some(range) = f.line_range(p.line as usize) else { return f.text.len() };
        offset_at(&f.text, range.start, range.end, p.character, self.enc)
    }
}

/// The directory that stands for the documents that are not files
/// (`untitled:`): absolute, so that nothing about them resolves against the
/// server's working directory, and under no root the server reads.
pub const UNSAVED: &str = "/<rtsl-unsaved>";

pub fn path(uri: &Uri) -> PathBuf {
    let s = uri.as_str();
    if !s.starts_with("file:") {
        return Path::new(UNSAVED).join(s.replace('/', "%2F"));
    }
    // `file://localhost/p` names the same file as `file:///p` (RFC 8089).
    let raw = s.strip_prefix("file://localhost/").map(|r| &s[s.len() - r.len() - 1..]);
    let raw = raw.or_else(|| s.strip_prefix("file://")).unwrap_or(s);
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
    // One path per file, as includes name them (`a/../b` is `b`).
    rtsl_compiler::include::normalize(Path::new(&*String::from_utf8_lossy(&out)))
}

pub fn uri(path: &Path) -> Option<Uri> {
    let mut s = String::from("file://");
    for b in path.to_string_lossy().bytes() {
        match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'/' | b'-' | b'_' | b'.' | b'~' => s.push(b as char),
            _ => s.push_str(&format!("%{b:02X}")),
        }
    }
    s.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_round_trip_in_both_encodings() {
        let f = SourceFile::new("x".into(), "a\n// é𝔵 x\nb".into());
        let x = f.text.rfind('x').unwrap() as u32;
        let c16 = Conv { file: &f, enc: Encoding::Utf16 };
        let p = c16.position(x);
        assert_eq!(p, Position { line: 1, character: 7 }, "é is one unit, 𝔵 two");
        assert_eq!(c16.offset(p), x as usize);
        assert_eq!(c16.offset(Position { line: 9, character: 0 }), f.text.len());
        let c8 = Conv { file: &f, enc: Encoding::Utf8 };
        let p = c8.position(x);
        assert_eq!(p, Position { line: 1, character: 10 }, "é is two bytes, 𝔵 four");
        assert_eq!(c8.offset(p), x as usize);
        let lines = Lines::new(&f.text);
        for enc in [Encoding::Utf8, Encoding::Utf16] {
            for off in 0..=f.text.len() {
                if f.text.is_char_boundary(off) {
                    let conv = Conv { file: &f, enc };
                    assert_eq!(lines.position(enc, off), conv.position(off as u32));
                    assert_eq!(lines.offset(enc, lines.position(enc, off)), off);
                }
            }
        }
        // A column past a CRLF line's end stops before its `\r`.
        let crlf = SourceFile::new("x".into(), "ab\r\ncd".into());
        for enc in [Encoding::Utf8, Encoding::Utf16] {
            assert_eq!(Lines::new(&crlf.text).offset(enc, Position { line: 0, character: 99 }), 2);
            assert_eq!(Conv { file: &crlf, enc }.offset(Position { line: 0, character: 99 }), 2);
            assert_eq!(Lines::new(&crlf.text).offset(enc, Position { line: 1, character: 1 }), 5);
        }
        // A position inside a surrogate pair rounds up past the character.
        assert_eq!(lines.offset(Encoding::Utf16, Position { line: 1, character: 5 }), x as usize - 1);
    }

    #[test]
    fn file_uris_round_trip() {
        let uri: Uri = "file:///tmp/a%20b/c.rtsl".parse().unwrap();
        assert_eq!(path(&uri), PathBuf::from("/tmp/a b/c.rtsl"));
        assert_eq!(super::uri(&path(&uri)).unwrap().as_str(), uri.as_str());
        let local: Uri = "file://localhost/tmp/a%20b/c.rtsl".parse().unwrap();
        assert_eq!(path(&local), PathBuf::from("/tmp/a b/c.rtsl"));
        let unsaved: Uri = "untitled:Untitled-1".parse().unwrap();
        assert_eq!(path(&unsaved), PathBuf::from("/<rtsl-unsaved>/untitled:Untitled-1"));
    }
}
