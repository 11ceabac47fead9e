//! Where a value comes from: a byte range in one source file. The IR keeps
//! spans for source comments and per-line costs; the files themselves (and
//! their lines) belong to the front end's source map.

/// Index of a file in the front end's source map.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct FileId(pub u32);

/// A byte range in one file.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Default)]
pub struct Span {
    pub file: FileId,
    pub start: u32,
    pub end: u32,
}

impl Span {
    pub fn new(file: FileId, start: usize, end: usize) -> Span {
        Span { file, start: start as u32, end: end as u32 }
    }
    /// The smallest span covering both (same file assumed).
    pub fn to(self, other: Span) -> Span {
        Span { file: self.file, start: self.start.min(other.start), end: self.end.max(other.end) }
    }
    pub fn range(self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }
    /// Whether `inner` lies within this span (same file).
    pub fn contains(self, inner: Span) -> bool {
        self.file == inner.file && self.start <= inner.start && inner.end <= self.end
    }
}

/// File names and lines of spans: what the back ends need of the front
/// end's source map to write `file:line` comments and per-line costs.
pub trait SourceLines {
    /// The file's path as given to the compiler.
    fn path(&self, file: FileId) -> String;
    /// The 1-based line where `span` starts.
    fn line(&self, span: Span) -> usize;
}
