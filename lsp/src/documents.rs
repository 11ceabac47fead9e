//! Open documents: text and version, changed in order by full or ranged
//! (incremental) edits in the negotiated position encoding.

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

use lsp_types::{TextDocumentContentChangeEvent, Uri};
use rtsl_compiler::Reuse;

use crate::convert::{Encoding, Lines};

pub struct Document {
    pub uri: Uri,
    pub text: String,
    pub version: i32,
    /// What the last analysis kept (parsed items, checked functions,
    /// frequencies): the next one redoes only what changed.
    pub reuse: RefCell<Reuse>,
}

impl Document {
    pub fn new(uri: Uri, text: String, version: i32) -> Document {
        Document { uri, text, version, reuse: RefCell::default() }
    }
}

#[derive(Default)]
pub struct Documents {
    docs: HashMap<PathBuf, Document>,
    /// Bumped on every change: analyses of other files may include this one.
    pub generation: u64,
}

impl Documents {
    pub fn open(&mut self, path: PathBuf, doc: Document) {
        self.docs.insert(path, doc);
        self.generation += 1;
    }

    pub fn close(&mut self, path: &Path) -> Option<Document> {
        self.generation += 1;
        self.docs.remove(path)
    }

    pub fn get(&self, path: &Path) -> Option<&Document> {
        self.docs.get(path)
    }

    pub fn iter(&self) -> impl Iterator<Item = (&PathBuf, &Document)> {
        self.docs.iter()
    }

    /// Applies `changes` in order. A change with a range replaces that range
    /// (positions clamped into the text); one without replaces everything.
    pub fn change(&mut self, path: &Path, version: i32, changes: Vec<TextDocumentContentChangeEvent>, enc: Encoding) {
        let Some(doc) = self.docs.get_mut(path) else { return };
        for c in changes {
            match c.range {
                None => doc.text = c.text,
                Some(r) => {
                    let lines = Lines::new(&doc.text);
                    let start = lines.offset(enc, r.start);
                    let end = lines.offset(enc, r.end).max(start);
                    doc.text.replace_range(start..end, &c.text);
                }
            }
        }
        doc.version = version;
        self.generation += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lsp_types::{Position, Range};

    fn edit(l0: u32, c0: u32, l1: u32, c1: u32, text: &str) -> TextDocumentContentChangeEvent {
        TextDocumentContentChangeEvent {
            range: Some(Range { start: Position::new(l0, c0), end: Position::new(l1, c1) }),
            range_length: None,
            text: text.to_string(),
        }
    }

    #[test]
    fn ranged_edits_apply_in_order_in_either_encoding() {
        let mut d = Documents::default();
        let uri: Uri = "file:///t.rtsl".parse().unwrap();
        d.open(PathBuf::from("/t.rtsl"), Document::new(uri, "a𝔵b\ncd\n".into(), 1));
        let p = Path::new("/t.rtsl");
        // UTF-16: 𝔵 is two units, so column 3 is after it.
        d.change(p, 2, vec![edit(0, 3, 0, 4, "B"), edit(1, 0, 1, 1, "")], Encoding::Utf16);
        assert_eq!(d.get(p).unwrap().text, "a𝔵B\nd\n");
        // UTF-8: 𝔵 is four bytes; an end past the line's end stops at it.
        d.change(p, 3, vec![edit(0, 1, 0, 5, "x"), edit(1, 0, 1, 99, "e")], Encoding::Utf8);
        assert_eq!(d.get(p).unwrap().text, "axB\ne\n");
        // A reversed range inserts; lines past the end append.
        d.change(p, 4, vec![edit(0, 2, 0, 1, "-"), edit(9, 0, 9, 0, "!")], Encoding::Utf16);
        assert_eq!(d.get(p).unwrap().text, "ax-B\ne\n!");
        assert_eq!(d.get(p).unwrap().version, 4);
    }
}
