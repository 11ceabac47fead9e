//! What a document is analysed with: its `rtsl.toml` (found upwards from
//! it) merged with the client's settings (`initializationOptions` and
//! `workspace/configuration`, section `rtsl`), and the loader that only
//! reads open buffers and files inside the workspace and include paths.

use std::path::{Path, PathBuf};

use rtsl_compiler::{project, FsLoader, Loader, Options};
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

/// The configuration of one document.
#[derive(Clone, Debug, Default)]
pub struct Resolved {
    pub options: Options,
    /// (where it came from, `--light` spec).
    pub lights: Vec<(String, String)>,
    pub deformation: Option<String>,
    pub profile: String,
    pub budgets: Vec<rtsl_compiler::cost::Budget>,
    /// A broken `rtsl.toml` or setting, reported to the user.
    pub problem: Option<String>,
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

    pub fn resolve(&self, doc: &Path) -> Resolved {
        let mut r = Resolved::default();
        let mut proj = project::Project::default();
        if let Some(file) = project::discover(doc) {
            // Without workspace folders, a project file above the document is
            // still the user's own configuration.
            if self.folders.is_empty() || self.readable(&file, None) {
                match project::load(&file) {
                    Ok(p) => proj = p,
                    Err(e) => r.problem = Some(e),
                }
            }
        }
        let s = &self.settings;
        r.options.include_dirs = s.include.iter().map(|p| self.absolute(p)).chain(proj.include).collect();
        r.options.light_files = s.light_files.iter().map(|p| self.absolute(p)).chain(proj.light_files).collect();
        r.lights = if s.lights.is_empty() {
            proj.lights.into_iter().map(|l| ("rtsl.toml light".to_string(), l)).collect()
        } else {
            s.lights.iter().map(|l| ("rtsl.lights setting".to_string(), l.clone())).collect()
        };
        r.deformation = s.deformation.clone().or(proj.deformation);
        r.profile = s.profile.clone().or(proj.profile).unwrap_or_else(|| "nv30".to_string());
        if rtsl_compiler::cost::profile(&r.profile).is_none() {
            let names = rtsl_compiler::cost::profile_names().join(", ");
            r.problem = Some(format!("unknown profile `{}`; profiles: {names}", r.profile));
        }
        for b in &proj.budget {
            match rtsl_compiler::cost::parse_budget(b) {
                Ok(b) => r.budgets.push(b),
                Err(e) => r.problem = Some(format!("rtsl.toml budget `{b}`: {e}")),
            }
        }
        r
    }

    /// Whether the server may read `path`: inside a workspace folder or a
    /// configured include or light-file directory. Without workspace folders,
    /// the directory of the document being analysed stands in for one.
    pub fn readable(&self, path: &Path, extra: Option<&Resolved>) -> bool {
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
    pub config: &'a Resolved,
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
