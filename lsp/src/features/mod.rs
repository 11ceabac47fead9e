//! Request handlers' logic, one module per feature, over a [`Ctx`]: one
//! analysed document and the position encoding.

pub mod actions;
pub mod completion;
pub mod extensions;
pub mod hints;
pub mod hover;
pub mod lens;
pub mod navigation;
pub mod signature;
pub mod structure;
pub mod symbols;
pub mod tokens;

use lsp_types::{Location, Position, Uri};
use rtsl_compiler::syntax::ast::{ExprId, FnId};
use rtsl_compiler::{Analysis, FileId, Freq, Span};

use crate::convert::{self, Conv, Encoding};
use crate::snapshot::Snapshot;

pub struct Ctx<'a> {
    pub s: &'a Snapshot,
    pub a: &'a Analysis,
    pub enc: Encoding,
    pub uri: &'a Uri,
    /// Whether the server may read a path on disk for this document.
    pub readable: &'a dyn Fn(&std::path::Path) -> bool,
    /// The `codeUrl` setting: where each code's documentation is.
    pub code_url: Option<&'a str>,
}

impl<'a> Ctx<'a> {
    pub fn new(
        s: &'a Snapshot,
        enc: Encoding,
        uri: &'a Uri,
        readable: &'a dyn Fn(&std::path::Path) -> bool,
    ) -> Ctx<'a> {
        Ctx { s, a: &s.a, enc, uri, readable, code_url: None }
    }

    /// Conversions in the root file.
    pub fn conv(&self) -> Conv<'a> {
        Conv { file: self.a.sources.get(self.a.root), enc: self.enc }
    }

    pub fn offset(&self, p: Position) -> usize {
        self.conv().offset(p)
    }

    pub fn uri_of(&self, file: FileId) -> Option<Uri> {
        if file == self.a.root {
            Some(self.uri.clone())
        } else {
            convert::uri(&self.a.sources.get(file).path)
        }
    }

    pub fn location(&self, span: Span) -> Option<Location> {
        let conv = Conv { file: self.a.sources.get(span.file), enc: self.enc };
        Some(Location { uri: self.uri_of(span.file)?, range: conv.range(span) })
    }

    /// The innermost expression of the root file containing `offset`.
    pub fn expr_at(&self, offset: usize) -> Option<ExprId> {
        let mut best: Option<(u32, ExprId)> = None;
        for (i, e) in self.a.ast.exprs.iter().enumerate() {
            let s = e.span;
            if s.file == self.a.root && (s.start as usize) <= offset && offset < s.end as usize {
                let len = s.end - s.start;
                if best.is_none_or(|(l, _)| len < l) {
                    best = Some((len, ExprId(i as u32)));
                }
            }
        }
        best.map(|(_, e)| e)
    }

    /// The function of the root file whose text contains `offset`.
    pub fn function_at(&self, offset: usize) -> Option<FnId> {
        self.a.ast.fn_ids().find(|&f| {
            let s = self.a.ast.function(f).span;
            s.file == self.a.root && (s.start as usize) <= offset && offset <= s.end as usize
        })
    }

    pub fn expr_freq(&self, e: ExprId) -> Option<Freq> {
        self.a.freq.expr.get(e.0 as usize).copied().flatten()
    }
}

pub fn freq_text(f: Freq) -> String {
    if f.perlight {
        format!("perlight {}", f.level.as_str())
    } else {
        f.level.as_str().to_string()
    }
}
