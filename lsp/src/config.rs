//! What a document is analysed with: its `rtsl.toml` (found upwards from
//! it) merged with the client's settings (`initializationOptions` and
//! `workspace/configuration`, section `rtsl`), and the loader that only
//! reads open buffers and files inside the workspace and include paths.

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

use rtsl_compiler::project::{self, Config};
use rtsl_compiler::{FsLoader, Loader};

use crate::documents::Documents;

/// The client's settings; every field optional.
#[derive(Default, Clone, Debug, PartialEq)]
pub struct Settings {
    /// Hardware profile for lenses, hovers and limits (`nv30`, `arb`, `modern`).
    pub profile: Option<String>,
    /// Extra include directories (relative ones: to the first workspace folder).
    pub include: Vec<PathBuf>,
    /// Extra light files.
    pub light_files: Vec<PathBuf>,
    /// Lights to bind, as `rtsl build --light` specs; replace `rtsl.toml`'s.
    pub lights: Vec<String>,
    /// A deformation shader to bind.
    pub deformation: Option<String>,
    /// Where a diagnostic code's documentation is: a URL with `{code}` in
    /// it, given to each diagnostic as its `codeDescription`.
    pub code_url: Option<String>,
}

impl Settings {
    const KEYS: [&'static str; 6] = ["profile", "include", "lightFiles", "lights", "deformation", "codeUrl"];

    /// From a settings object: `{"rtsl": {...}}` or the section itself.
    /// `None` when it holds no `rtsl` settings at all (other servers' or an
    /// empty object: ask with `workspace/configuration` instead). A value of
    /// the wrong type drops that key only.
    pub fn from_json(v: &serde_json::Value) -> Option<Settings> {
        let section = match v.get("rtsl") {
            Some(s) => s,
            None if Self::KEYS.iter().any(|k| v.get(k).is_some()) => v,
            None => return None,
        };
        if !section.is_object() {
            return None;
        }
        let text = |k: &str| section.get(k).and_then(|x| x.as_str()).map(str::to_string);
        let list = |k: &str| -> Vec<String> {
            section
                .get(k)
                .and_then(|x| x.as_array())
                .into_iter()
                .flatten()
                .filter_map(|x| x.as_str())
                .map(str::to_string)
                .collect()
        };
        Some(Settings {
            profile: text("profile"),
            include: list("include").into_iter().map(PathBuf::from).collect(),
            light_files: list("lightFiles").into_iter().map(PathBuf::from).collect(),
            lights: list("lights"),
            deformation: text("deformation"),
            // Only a URL that names the code, and parses as a URI once it does.
            code_url: text("codeUrl").filter(|u| {
                u.contains("{code}") && u.replace("{code}", "syntax-error").parse::<lsp_types::Uri>().is_ok()
            }),
        })
    }
}

/// A file's modified time and length, when it has them.
type Stamp = Option<(SystemTime, u64)>;
type ProjectFile = Result<project::Project, String>;

pub struct Workspace {
    pub folders: Vec<PathBuf>,
    pub settings: Settings,
    /// Project files read, by path, with their modified time: every
    /// analysis resolves its configuration, and most keystrokes must not
    /// re-read and re-parse `rtsl.toml`.
    projects: RefCell<HashMap<PathBuf, (Stamp, ProjectFile)>>,
}

impl Workspace {
    fn absolute(&self, p: &Path) -> PathBuf {
        match self.folders.first() {
            Some(base) if p.is_relative() => base.join(p),
            _ => p.to_path_buf(),
        }
    }

    /// The configuration of `doc`: its `rtsl.toml` (when readable) with
    /// the client's settings over it.
    pub fn resolve(&self, doc: &Path) -> Config {
        let mut proj = project::Project::default();
        let mut problem = None;
        // A document that is not a file takes the first folder's project.
        let doc = &self.unsaved_home(doc).unwrap_or_else(|| doc.to_path_buf());
        if let Some(file) = project::discover(doc).filter(|f| !f.starts_with(crate::convert::UNSAVED)) {
            // Without workspace folders the project's directory is the root,
            // so a project file that links elsewhere is not read either.
            if self.readable(doc, &file) {
                match self.project(&file) {
                    Ok(p) => proj = p,
                    Err(e) => problem = Some(e),
                }
            }
        }
        let s = &self.settings;
        let over = project::Overrides {
            include: s.include.iter().map(|p| self.absolute(p)).collect(),
            light_files: s.light_files.iter().map(|p| self.absolute(p)).collect(),
            lights: s.lights.clone(),
            lights_label: "rtsl.lights setting".to_string(),
            deformation: s.deformation.clone(),
            deformation_label: "rtsl.deformation setting".to_string(),
            profile: s.profile.clone(),
            budgets: Vec::new(),
        };
        let mut c = Config::new(&proj, &over);
        c.problem = problem.or(c.problem);
        c
    }

    pub fn new(folders: Vec<PathBuf>, settings: Settings) -> Workspace {
        Workspace { folders, settings, projects: RefCell::new(HashMap::new()) }
    }

    /// `file` loaded, or as loaded before if it has not changed since.
    fn project(&self, file: &Path) -> Result<project::Project, String> {
        let modified: Stamp = std::fs::metadata(file).ok().and_then(|m| Some((m.modified().ok()?, m.len())));
        if let Some((m, p)) = self.projects.borrow().get(file) {
            if *m == modified && modified.is_some() {
                return p.clone();
            }
        }
        let p = project::load(file);
        self.projects.borrow_mut().insert(file.to_path_buf(), (modified, p.clone()));
        p
    }

    /// Whether the server may read `path` for the document `doc`: inside a
    /// workspace folder, or a directory the client's settings name (include
    /// directories, light files). A project file's own include and light
    /// paths count only inside those: `rtsl.toml` is content, and cannot
    /// open the disk. Without workspace folders, the project's directory (or
    /// the document's) stands in for one.
    pub fn readable(&self, doc: &Path, path: &Path) -> bool {
        let Ok(canon) = std::fs::canonicalize(path) else { return false };
        self.roots(doc).iter().filter_map(|r| std::fs::canonicalize(r).ok()).any(|r| canon.starts_with(r))
    }

    /// Where a path under [`crate::convert::UNSAVED`] (a document that is not
    /// a file, or what it includes) stands: the same name in the first
    /// workspace folder, if there is one.
    fn unsaved_home(&self, path: &Path) -> Option<PathBuf> {
        let rest = path.strip_prefix(crate::convert::UNSAVED).ok()?;
        Some(self.folders.first()?.join(rest))
    }

    /// The directories [`Workspace::readable`] allows for `doc`.
    fn roots(&self, doc: &Path) -> Vec<PathBuf> {
        let mut roots: Vec<PathBuf> = self.folders.clone();
        roots.extend(self.settings.include.iter().map(|p| self.absolute(p)));
        roots.extend(self.settings.light_files.iter().filter_map(|f| self.absolute(f).parent().map(Path::to_path_buf)));
        // (A document that is not a file has no directory of its own.)
        if self.folders.is_empty() && !doc.starts_with(crate::convert::UNSAVED) {
            let project = project::discover(doc).and_then(|f| f.parent().map(Path::to_path_buf));
            roots.extend(project.or_else(|| doc.parent().map(Path::to_path_buf)));
        }
        roots
    }

    /// Whether `path`, taken lexically (no file system access), lies under
    /// one of `doc`'s roots: a path outside is refused without looking at
    /// it, so the answer cannot tell whether it exists.
    fn lexically_inside(&self, doc: &Path, path: &Path) -> bool {
        let p = rtsl_compiler::include::normalize(&self.absolute(path));
        self.roots(doc).iter().any(|r| {
            p.starts_with(rtsl_compiler::include::normalize(r))
                || std::fs::canonicalize(r).is_ok_and(|c| p.starts_with(c))
        })
    }
}

/// The texts of open documents, which stand for their files on disk.
pub trait Buffers {
    fn text(&self, path: &Path) -> Option<String>;
}

impl Buffers for Documents {
    fn text(&self, path: &Path) -> Option<String> {
        self.get(path).map(|d| d.text.clone())
    }
}

/// Open buffers first, then the disk, but only where [`Workspace::readable`].
pub struct GuardedLoader<'a> {
    pub docs: &'a dyn Buffers,
    pub ws: &'a Workspace,
    /// The document being analysed.
    pub root: &'a Path,
}

impl Loader for GuardedLoader<'_> {
    fn load(&self, path: &Path) -> Result<String, String> {
        if let Some(t) = self.docs.text(path) {
            return Ok(t);
        }
        if !self.ws.readable(self.root, path) {
            return Err(
                "it is outside the workspace folders and include paths, which the language server does not read"
                    .to_string(),
            );
        }
        FsLoader.load(path)
    }
    fn resolve(&self, path: &Path) -> Option<PathBuf> {
        if self.docs.text(path).is_some() {
            return Some(path.to_path_buf());
        }
        // An unsaved document's includes resolve in the first folder.
        if let Some(home) = self.ws.unsaved_home(path) {
            return self.resolve(&home);
        }
        // Outside: "found", so that `load` refuses it with the same message
        // whether or not it exists.
        if !self.ws.lexically_inside(self.root, path) {
            return Some(rtsl_compiler::include::normalize(path));
        }
        FsLoader.resolve(path)
    }
}

#[cfg(test)]
mod tests {
    use super::Settings;
    use serde_json::json;

    #[test]
    fn settings_parse_leniently_and_ignore_other_servers() {
        let s =
            Settings::from_json(&json!({"rtsl": {"profile": "arb", "include": ["a", 3], "lights": "bad"}})).unwrap();
        assert_eq!(s.profile.as_deref(), Some("arb"));
        assert_eq!(s.include, vec![std::path::PathBuf::from("a")], "the bad element only is dropped");
        assert!(s.lights.is_empty(), "a wrong type drops that key only");
        assert_eq!(Settings::from_json(&json!({"profile": "modern"})).unwrap().profile.as_deref(), Some("modern"));
        assert_eq!(Settings::from_json(&json!({})), None, "nothing of ours: ask");
        assert_eq!(Settings::from_json(&json!({"rust-analyzer": {}})), None);
        assert_eq!(Settings::from_json(&json!(null)), None);
    }
}
