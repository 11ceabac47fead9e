//! The RTSL compiler front end.
//!
//! [`analyze`] loads a file and its includes, parses, resolves names and
//! types, and infers frequencies, returning everything in one [`Analysis`]:
//! the AST, the side tables and the diagnostics. It does no IO of its own
//! (a [`Loader`] supplies text) and never panics on user input.

pub mod binding;
pub mod check;
pub mod codes;
pub mod diagnostic;
pub mod format;
pub mod freqmap;
pub mod hazards;
pub mod include;
pub mod lower;
pub mod project;
pub mod reference;
pub mod review;
pub mod source;
pub mod suggest;
pub mod syntax;
pub mod tune;

/// The layers below the front end, for the compiler's users: the stage IR
/// with the built-in table and the reference numerics, and the back ends
/// with the cost model.
pub use rtsl_backend as backend;
pub use rtsl_ir as ir;

use std::path::{Path, PathBuf};

pub use check::freq::{Freq, FreqTable};
pub use check::sema::Sema;
pub use codes::Code;
pub use diagnostic::{Diagnostic, Severity};
pub use include::{FsLoader, Loader, MemoryLoader, ProjectLoader};
pub use source::{FileId, SourceMap, Span};
use syntax::ast::{Ast, FnId, FnKind};

#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Searched, in order, after the including file's directory.
    pub include_dirs: Vec<PathBuf>,
    /// Light files of a binding, loaded as if the root included them.
    pub light_files: Vec<PathBuf>,
}

/// Everything known about one root file.
#[derive(Debug)]
pub struct Analysis {
    pub sources: SourceMap,
    pub root: FileId,
    pub ast: Ast,
    pub sema: Sema,
    pub freq: FreqTable,
    /// Sorted by position, without repeats.
    pub diagnostics: Vec<Diagnostic>,
}

pub fn analyze(path: &Path, text: String, loader: &dyn Loader, options: &Options) -> Analysis {
    analyze_reusing(path, text, loader, options, None)
}

/// What an analysis of a file keeps for the next analysis of the same file
/// (after an edit): the root's parsed top-level items, what checking found
/// in each function, and what frequency inference found for each shader
/// and uncalled function, each kept for what did not change. Opaque to
/// callers.
#[derive(Debug, Default)]
pub struct Reuse {
    items: syntax::ItemCache,
    sema: check::sema::Memo,
    freq: check::freq::Memo,
}

impl Reuse {
    /// Parsed pieces held.
    pub fn pieces(&self) -> usize {
        self.items.len()
    }
    /// Checked functions held.
    pub fn functions(&self) -> usize {
        self.sema.len()
    }
    /// Checked functions the last analysis took from the one before.
    pub fn functions_reused(&self) -> usize {
        self.sema.replayed()
    }
    /// Frequency roots held.
    pub fn roots(&self) -> usize {
        self.freq.len()
    }
    /// Frequency roots the last analysis took from the one before.
    pub fn roots_reused(&self) -> usize {
        self.freq.replayed()
    }
}

/// As [`analyze`], taking from `reuse` (what an earlier analysis of the
/// file kept) the unchanged top-level items instead of parsing them, the
/// names and types of unchanged functions instead of checking them, and the
/// frequencies of roots whose functions did not change instead of inferring
/// them, and leaving it holding this analysis'. Editors use it; the result
/// is the same.
pub fn analyze_reusing(
    path: &Path,
    text: String,
    loader: &dyn Loader,
    options: &Options,
    mut reuse: Option<&mut Reuse>,
) -> Analysis {
    let mut diags = Vec::new();
    let items = reuse.as_deref_mut().map(|r| &mut r.items);
    let loaded = include::load(path, text, &options.light_files, loader, &options.include_dirs, &mut diags, items);
    // A file that could not be loaded or parsed may declare any name: names
    // are then not reported as undefined, which would only be a cascade.
    let mut incomplete = false;
    for d in &mut diags {
        let lost = match d.code {
            Code::IncludeNotFound | Code::IncludeOutsideProject | Code::LimitIncludeDepth => true,
            Code::LimitFileSize => d.primary.span.file != loaded.root,
            _ => false,
        };
        if lost {
            incomplete = true;
            d.notes.push("undefined names are not reported until this is resolved".to_string());
        }
    }
    let before = diags.len();
    // Reusing: every function's shape, which both checks look results up by.
    let mut reusing = reuse.map(|r| (r, check::prints::shapes(&loaded.ast)));
    let sema = match &mut reusing {
        Some((r, shapes)) => {
            check::sema::analyze_reusing(&loaded.ast, &loaded.sources, &mut diags, shapes, &mut r.sema)
        }
        None => check::sema::analyze(&loaded.ast, &loaded.sources, &mut diags),
    };
    if incomplete {
        let mut i = 0;
        diags.retain(|d| {
            i += 1;
            i <= before || !matches!(d.code, Code::NameUndefined | Code::NameUndefinedFunction)
        });
    }
    let freq = match reusing {
        Some((r, shapes)) => check::freq::infer_reusing(&loaded.ast, &sema, &mut diags, &shapes, &mut r.freq),
        None => check::freq::infer(&loaded.ast, &sema, &mut diags),
    };
    diagnostic::sort_and_dedup(&mut diags);
    Analysis { sources: loaded.sources, root: loaded.root, ast: loaded.ast, sema, freq, diagnostics: diags }
}

/// Analyses a single in-memory file (no includes resolve).
pub fn analyze_str(text: &str) -> Analysis {
    analyze(Path::new("input.rtsl"), text.to_string(), &MemoryLoader::default(), &Options::default())
}

impl Analysis {
    pub fn shaders(&self, kind: FnKind) -> Vec<FnId> {
        self.ast.fn_ids().filter(|&f| self.ast.function(f).kind == kind).collect()
    }

    /// The surface shaders declared in the root file (not its includes).
    pub fn root_surfaces(&self) -> Vec<FnId> {
        let root = self.root;
        self.ast
            .fn_ids()
            .filter(|&f| self.ast.function(f).kind == FnKind::SurfaceShader && self.ast.function(f).span.file == root)
            .collect()
    }

    /// The surface shader named `name`, or the only one in the root file.
    pub fn select_shader(&self, name: Option<&str>) -> Result<FnId, String> {
        let all: Vec<FnId> = self.ast.fn_ids().filter(|&f| self.ast.function(f).kind.is_shader()).collect();
        if let Some(n) = name {
            return all.into_iter().find(|&f| self.ast.function(f).name.name == n).ok_or_else(|| {
                format!(
                    "no shader named `{n}`; shaders here: {}",
                    self.shader_list(&self.shaders(FnKind::SurfaceShader))
                )
            });
        }
        match self.root_surfaces().as_slice() {
            [one] => Ok(*one),
            [] => Err("no surface shader in this file".to_string()),
            many => Err(format!("several surface shaders: {}; choose one with --shader NAME", self.shader_list(many))),
        }
    }

    fn shader_list(&self, ids: &[FnId]) -> String {
        ids.iter().map(|&f| self.ast.function(f).name.name.clone()).collect::<Vec<_>>().join(", ")
    }

    pub fn errors(&self) -> usize {
        self.diagnostics.iter().filter(|d| d.severity == Severity::Error).count()
    }
}

impl Analysis {
    /// Lowers `shader` with these lights to the stage IR. Frequencies are
    /// inferred again for this binding (a light shader's result is `Cl`);
    /// any error there is returned instead.
    pub fn lower(&self, shader: FnId, lights: &[lower::LightBinding]) -> Result<ir::Program, Vec<Diagnostic>> {
        self.lower_with(shader, lights, None)
    }

    /// As [`Analysis::lower`], with a deformation shader whose result
    /// replaces `__position` downstream.
    pub fn lower_with(
        &self,
        shader: FnId,
        lights: &[lower::LightBinding],
        deformation: Option<FnId>,
    ) -> Result<ir::Program, Vec<Diagnostic>> {
        let bound: Vec<FnId> = lights.iter().filter_map(|l| l.shader).collect();
        if bound.is_empty() {
            // The default binding: the table `analyze` computed is the one
            // (it analysed every deformation shader too).
            return lower::build(self, shader, lights, deformation, &self.freq);
        }
        let mut diags = Vec::new();
        let table = check::freq::infer_bound(&self.ast, &self.sema, shader, &bound, deformation, &mut diags);
        diags.retain(|d| d.severity == Severity::Error);
        diagnostic::sort_and_dedup(&mut diags);
        if !diags.is_empty() {
            return Err(diags);
        }
        lower::build(self, shader, lights, deformation, &table)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reusing_gives_the_fresh_analysis() {
        let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/flame.rtsl"));
        let mut text = std::fs::read_to_string(path).unwrap();
        let mut cache = Reuse::default();
        analyze_reusing(path, text.clone(), &FsLoader, &Options::default(), Some(&mut cache));
        // Valid edits, then broken ones, then back: each analysis equals a
        // fresh one.
        let edits: &[(&str, &str)] = &[
            ("float u = uv[0];", "float u = uv[1];"),
            ("time*0.2", "time * 0.25"),
            ("// Animate", "// Animate faster"),
            ("float v = uv[1];", "float v = uv[1]"),
            ("float v = uv[1]", "float v = uv[1];"),
            ("return", "retrun"),
        ];
        for (from, to) in edits {
            let start = text.find(from).unwrap();
            text.replace_range(start..start + from.len(), to);
            let a = analyze_reusing(path, text.clone(), &FsLoader, &Options::default(), Some(&mut cache));
            let fresh = analyze(path, text.clone(), &FsLoader, &Options::default());
            let key = |a: &Analysis| -> Vec<String> {
                a.diagnostics
                    .iter()
                    .map(|d| format!("{} {:?} {}", d.code.as_str(), d.primary.span, d.message))
                    .collect()
            };
            assert_eq!(key(&a), key(&fresh), "after {from:?} -> {to:?}");
            assert_eq!(format!("{:?}", a.ast), format!("{:?}", fresh.ast), "same AST after {from:?} -> {to:?}");
            assert_eq!(
                format!("{:?}", a.freq),
                format!("{:?}", fresh.freq),
                "same frequencies after {from:?} -> {to:?}"
            );
            let mut fresh_cache = Reuse::default();
            analyze_reusing(path, text.clone(), &FsLoader, &Options::default(), Some(&mut fresh_cache));
            assert_eq!(cache.pieces(), fresh_cache.pieces(), "the cache holds this text's pieces only");
            assert_eq!(cache.roots(), fresh_cache.roots(), "and this analysis' roots only");
            assert_eq!(cache.functions(), fresh_cache.functions(), "and this analysis' functions only");
        }
    }

    #[test]
    fn provenance_explains_a_value_in_a_called_function() {
        let text = "float h(float x) { return x * 2; }\nfloat unused(float x) { return x; }\nsurface shader float4 s(float4 uv) {\n    float y = h(uv[0]);\n    return {y, y, y, 1};\n}\n";
        let a = analyze_str(text);
        let at = text.find("x * 2").unwrap() as u32;
        let e = a.ast.exprs.iter().position(|e| e.span.start == at && e.span.end == at + 5).unwrap();
        let chain = check::freq::provenance(&a.ast, &a.sema, syntax::ast::ExprId(e as u32));
        let texts: Vec<&str> = chain.iter().map(|(_, t)| t.as_str()).collect();
        assert!(texts.iter().any(|t| t.contains("`uv`") && t.contains("vertex")), "{texts:?}");
    }
}
