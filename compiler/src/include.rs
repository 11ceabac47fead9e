//! Loading a root file and its `#include`s (include-once, cycles and depth
//! diagnosed). All IO goes through a [`Loader`], so the core does none.

use std::path::{Path, PathBuf};

use crate::codes::Code;
use crate::diagnostic::Diagnostic;
use crate::source::{FileId, SourceMap, Span};
use crate::syntax::{self, ast::Ast};

/// Include chains deeper than this are cut off (`limit-include-depth`).
pub const MAX_INCLUDE_DEPTH: usize = 32;

/// Where source text comes from: the file system, an editor's buffers, a test.
pub trait Loader {
    /// The text of a file, or why it cannot be read.
    fn load(&self, path: &Path) -> Result<String, String>;
    /// A stable identity for include-once (the canonical path), if it exists.
    fn resolve(&self, path: &Path) -> Option<PathBuf>;
    /// Whether an included file (by its identity) may be read at all, or
    /// why not; read only after this says yes.
    fn permits(&self, _identity: &Path) -> Result<(), String> {
        Ok(())
    }
}

/// Reads from disk.
pub struct FsLoader;

impl Loader for FsLoader {
    fn load(&self, path: &Path) -> Result<String, String> {
        std::fs::read_to_string(path).map_err(|e| e.to_string())
    }
    fn resolve(&self, path: &Path) -> Option<PathBuf> {
        std::fs::canonicalize(path).ok().filter(|p| p.is_file())
    }
}

/// Reads from disk, but only regular files inside the project's
/// directories: a shader linted in CI cannot make the tool read (and quote
/// in a diagnostic) `/etc/passwd`, a device or `/proc`.
pub struct ProjectLoader {
    /// Canonical directories whose files may be included.
    pub roots: Vec<PathBuf>,
    /// Anywhere on disk (regular files only), when the user asks.
    pub anywhere: bool,
}

impl ProjectLoader {
    /// A loader for `roots` (made canonical; missing ones are dropped).
    pub fn new(roots: impl IntoIterator<Item = PathBuf>, anywhere: bool) -> ProjectLoader {
        let roots = roots.into_iter().filter_map(|r| std::fs::canonicalize(r).ok()).collect();
        ProjectLoader { roots, anywhere }
    }
}

/// System directories whose files are not files (`/proc/self/environ`).
const PSEUDO_FS: &[&str] = &["/proc", "/sys", "/dev"];

impl Loader for ProjectLoader {
    fn load(&self, path: &Path) -> Result<String, String> {
        self.permits(path)?;
        FsLoader.load(path)
    }
    fn resolve(&self, path: &Path) -> Option<PathBuf> {
        FsLoader.resolve(path)
    }
    fn permits(&self, identity: &Path) -> Result<(), String> {
        if PSEUDO_FS.iter().any(|d| identity.starts_with(d)) || !identity.is_file() {
            return Err(format!("`{}` is not a regular file", identity.display()));
        }
        if self.anywhere || self.roots.iter().any(|r| identity.starts_with(r)) {
            return Ok(());
        }
        let roots: Vec<String> = self.roots.iter().map(|r| r.display().to_string()).collect();
        Err(format!("it is outside the project ({})", roots.join(", ")))
    }
}

/// In-memory files, for tests and editors.
#[derive(Default)]
pub struct MemoryLoader {
    pub files: Vec<(PathBuf, String)>,
}

impl MemoryLoader {
    pub fn with(mut self, path: impl Into<PathBuf>, text: impl Into<String>) -> Self {
        self.files.push((path.into(), text.into()));
        self
    }
}

impl Loader for MemoryLoader {
    fn load(&self, path: &Path) -> Result<String, String> {
        self.files.iter().find(|(p, _)| p == path).map(|(_, t)| t.clone()).ok_or_else(|| "no such file".to_string())
    }
    fn resolve(&self, path: &Path) -> Option<PathBuf> {
        let norm = normalize(path);
        self.files.iter().any(|(p, _)| *p == norm).then_some(norm)
    }
}

/// Removes `.` and `..` components lexically (`a/./b/../c` is `a/c`; a
/// leading `..` of a relative path stays), so that one file has one path
/// however it was reached.
pub fn normalize(path: &Path) -> PathBuf {
    use std::path::Component;
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => match out.components().next_back() {
                Some(Component::Normal(_)) => {
                    out.pop();
                }
                Some(Component::RootDir | Component::Prefix(_)) => {}
                _ => out.push(".."),
            },
            c => out.push(c),
        }
    }
    out
}

pub struct Loaded {
    pub sources: SourceMap,
    pub ast: Ast,
    /// The root file.
    pub root: FileId,
}

/// Loads the root and its includes, then `extra` files (light files of a
/// binding) as if the root included them, after its own includes (paths
/// tried as given, then relative to the include directories). The root's
/// unchanged items come from `cache` when given (see
/// [`syntax::parse_file_reusing`]), which is left holding its new ones.
pub fn load(
    root_path: &Path,
    root_text: String,
    extra: &[PathBuf],
    loader: &dyn Loader,
    include_dirs: &[PathBuf],
    diags: &mut Vec<Diagnostic>,
    cache: Option<&mut crate::syntax::ItemCache>,
) -> Loaded {
    let mut l =
        Loading { loader, include_dirs, sources: SourceMap::new(), ast: Ast::default(), ids: Vec::new(), diags, cache };
    let identity = loader.resolve(root_path).unwrap_or_else(|| root_path.to_path_buf());
    let root = l.sources.add(root_path, root_text);
    l.ids.push(identity.clone());
    let mut chain = vec![identity];
    l.file(root, &mut chain);
    let span = Span::new(root, 0, 0);
    for e in extra {
        l.include(Path::new(""), &e.display().to_string(), span, &mut chain);
    }
    Loaded { sources: l.sources, ast: l.ast, root }
}

struct Loading<'a> {
    loader: &'a dyn Loader,
    include_dirs: &'a [PathBuf],
    sources: SourceMap,
    ast: Ast,
    /// Canonical identity of each loaded file, by FileId.
    ids: Vec<PathBuf>,
    diags: &'a mut Vec<Diagnostic>,
    /// The root's parsed items, reused and renewed.
    cache: Option<&'a mut crate::syntax::ItemCache>,
}

impl Loading<'_> {
    fn file(&mut self, id: FileId, chain: &mut Vec<PathBuf>) {
        let text = std::mem::take(self.sources.get_mut_text(id));
        let parsed = if id == FileId(0) {
            syntax::parse_file_reusing(id, &text, &mut self.ast, self.diags, self.cache.as_deref_mut())
        } else {
            syntax::parse_file(id, &text, &mut self.ast, self.diags)
        };
        self.sources.set_text(id, text);
        let dir = self.sources.get(id).path.parent().map(Path::to_path_buf).unwrap_or_default();
        for inc in parsed.includes {
            self.include(&dir, &inc.path, inc.span, chain);
        }
    }

    fn include(&mut self, dir: &Path, rel: &str, span: Span, chain: &mut Vec<PathBuf>) {
        let candidates =
            std::iter::once(normalize(&dir.join(rel))).chain(self.include_dirs.iter().map(|d| normalize(&d.join(rel))));
        let Some((path, identity)) = candidates.into_iter().find_map(|p| self.loader.resolve(&p).map(|id| (p, id)))
        else {
            // A root file named without a directory is in the current one.
            let here = if dir.as_os_str().is_empty() { ".".to_string() } else { dir.display().to_string() };
            let mut searched = vec![here];
            searched.extend(self.include_dirs.iter().map(|d| d.display().to_string()));
            self.diags.push(
                Diagnostic::new(Code::IncludeNotFound, span, format!("cannot find included file `{rel}`"))
                    .label("not found")
                    .note(format!("searched: {}", searched.join(", ")))
                    .note("add a directory with `-I DIR`"),
            );
            return;
        };
        if let Some(pos) = chain.iter().position(|c| *c == identity) {
            let cycle: Vec<String> =
                chain[pos..].iter().chain(std::iter::once(&identity)).map(|p| file_name(p)).collect();
            self.diags.push(
                Diagnostic::new(Code::IncludeCycle, span, format!("`{rel}` is already being included: include cycle"))
                    .label("closes the cycle")
                    .note(format!("cycle: {}", cycle.join(" -> "))),
            );
            return;
        }
        if self.ids.contains(&identity) {
            return; // include-once
        }
        if let Err(why) = self.loader.permits(&identity) {
            self.diags.push(
                Diagnostic::new(Code::IncludeOutsideProject, span, format!("`{rel}` is not read: {why}"))
                    .label("not included")
                    .note("includes resolve inside the project (the directory of `rtsl.toml`, else of the checked file) and the `-I` directories")
                    .note("to read it anyway, pass `--allow-include-anywhere`"),
            );
            return;
        }
        if chain.len() >= MAX_INCLUDE_DEPTH {
            self.diags.push(
                Diagnostic::new(
                    Code::LimitIncludeDepth,
                    span,
                    format!("includes nested more than {MAX_INCLUDE_DEPTH} deep"),
                )
                .label("not included"),
            );
            return;
        }
        let text = match self.loader.load(&identity) {
            Ok(t) => t,
            Err(e) => {
                self.diags.push(
                    Diagnostic::new(Code::IncludeNotFound, span, format!("cannot read included file `{rel}`: {e}"))
                        .label("unreadable"),
                );
                return;
            }
        };
        let id = self.sources.add(path, text);
        self.ids.push(identity.clone());
        chain.push(identity);
        self.file(id, chain);
        chain.pop();
    }
}

fn file_name(p: &Path) -> String {
    p.file_name().map_or_else(|| p.display().to_string(), |n| n.to_string_lossy().into_owned())
}

#[cfg(test)]
mod tests {
    use super::normalize;
    use std::path::{Path, PathBuf};

    #[test]
    fn paths_normalize_lexically() {
        for (from, to) in [
            ("/ws/sub/../a.rtsl", "/ws/a.rtsl"),
            ("/ws/./x/./y.rtsl", "/ws/x/y.rtsl"),
            ("/../a", "/a"),
            ("../a/../b", "../b"),
            ("a/../../b", "../b"),
            ("./a", "a"),
        ] {
            assert_eq!(normalize(Path::new(from)), PathBuf::from(to), "{from}");
        }
    }
}
