//! Adapts the compiler's [`SourceMap`] to codespan-reporting.

use codespan_reporting::files::{Error, Files};
use rtsl_compiler::{FileId, SourceMap};

pub struct Sources<'a>(pub &'a SourceMap);

impl<'a> Files<'a> for Sources<'a> {
    type FileId = FileId;
    type Name = String;
    type Source = &'a str;

    fn name(&'a self, id: FileId) -> Result<String, Error> {
        Ok(self.0.get(id).path.display().to_string())
    }
    fn source(&'a self, id: FileId) -> Result<&'a str, Error> {
        Ok(&self.0.get(id).text)
    }
    fn line_index(&'a self, id: FileId, byte_index: usize) -> Result<usize, Error> {
        Ok(self.0.get(id).line_index(byte_index as u32))
    }
    fn line_range(&'a self, id: FileId, line_index: usize) -> Result<std::ops::Range<usize>, Error> {
        let f = self.0.get(id);
        f.line_range(line_index)
            .or_else(|| {
                // One past the last line: an empty range at the end.
                (line_index == f.line_count()).then_some(f.text.len()..f.text.len())
            })
            .ok_or(Error::LineTooLarge { given: line_index, max: f.line_count() })
    }
}
