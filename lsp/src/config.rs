//! What a document is analysed with: its `rtsl.toml` (found upwards from
//! it) merged with the client's settings (`initializationOptions` and
//! `workspace/configuration`, section `rtsl`), and the loader that only
//! reads open buffers and files inside the workspace and include paths.

use std::path::{Path, PathBuf};

use rtsl_compiler::project::{self, Config};
use rtsl_compiler::{FsLoader, Loader};
use serde::Deserialize;

use crate::documents::Documents;

/// The client's settings; every field optional.
#[derive(Deserialize, Default, Clone, Debug, PartialEq)]
#[serde(rename_all = "camelCase", default)]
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
}

impl Settings {
    /// From a settings object: `{"rtsl": {...}}` or the section itself.
    pub fn from_json(v: &serde_json::Value) -> Option<Settings> {
        let section = v.get("rtsl").unwrap_or(v);
        if section.is_null() {
            return None;
        }
        serde_json::from_value(section.clone()).ok()
    }
}

pub struct Workspace {
    pub folders: Vec<PathBuf>,
    pub settings: Settings,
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
        if let Some(file) = project::discover(doc) {
            // Without workspace folders, a project file above the document is
            // still the user's own configuration.
            if self.folders.is_empty() || self.readable(&file, None) {
                match project::load(&file) {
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

    /// Whether the server may read `path`: inside a workspace folder or a
    /// configured include or light-file directory. Without workspace folders,
    /// the directory of the document being analysed stands in for one.
    pub fn readable(&self, path: &Path, extra: Option<&Config>) -> bool {
        let Ok(canon) = std::fs::canonicalize(path) else { return false };
        let mut roots: Vec<PathBuf> = self.folders.clone();
        if let Some(r) = extra {
            roots.extend(r.options.include_dirs.iter().cloned());
            roots.extend(r.options.light_files.iter().filter_map(|f| f.parent().map(Path::to_path_buf)));
        }
        roots.iter().filter_map(|r| std::fs::canonicalize(r).ok()).any(|r| canon.starts_with(r))
    }
}

/// Open buffers first, then the disk, but only where [`Workspace::readable`].
pub struct GuardedLoader<'a> {
    pub docs: &'a Documents,
    pub ws: &'a Workspace,
    pub config: &'a Config,
    /// The document being analysed: its directory is readable when the
    /// client named no workspace folder.
    pub root: &'a Path,
}

impl GuardedLoader<'_> {
    fn allowed(&self, path: &Path) -> bool {
        if self.ws.readable(path, Some(self.config)) {
            return true;
        }
        self.ws.folders.is_empty()
            && match (std::fs::canonicalize(path), self.root.parent().map(std::fs::canonicalize)) {
                (Ok(p), Some(Ok(dir))) => p.starts_with(dir),
                _ => false,
            }
    }
}

impl Loader for GuardedLoader<'_> {
    fn load(&self, path: &Path) -> Result<String, String> {
        if let Some(d) = self.docs.get(path) {
            return Ok(d.text.clone());
        }
        if !self.allowed(path) {
            return Err(
                "it is outside the workspace folders and include paths, which the language server does not read"
                    .to_string(),
            );
        }
        FsLoader.load(path)
    }
    fn resolve(&self, path: &Path) -> Option<PathBuf> {
        if self.docs.get(path).is_some() {
            return Some(path.to_path_buf());
        }
        FsLoader.resolve(path)
    }
}
