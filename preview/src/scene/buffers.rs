//! Unsaved editor buffers: text that stands in for a shader file while an
//! editor holds it (the language server forwards them to the window), so a
//! scene shows what is typed before it is saved.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use rtsl_compiler::{Loader, ProjectLoader};

/// Buffers by file, each with the editor's version of it.
#[derive(Clone, Debug, Default)]
pub struct Buffers {
    texts: BTreeMap<PathBuf, (i64, Arc<str>)>,
}

/// One name per file: canonical where the file exists, else made absolute
/// and normalised (a buffer of a file not saved yet).
fn key(path: &Path) -> PathBuf {
    std::fs::canonicalize(path).unwrap_or_else(|_| {
        let abs = std::env::current_dir().map(|d| d.join(path)).unwrap_or_else(|_| path.to_path_buf());
        rtsl_compiler::include::normalize(&abs)
    })
}

impl Buffers {
    /// Sets (or with `None` drops, the file is read from disk again) the
    /// buffer of `path`; whether anything changed.
    pub fn set(&mut self, path: &Path, version: i64, text: Option<&str>) -> bool {
        let k = key(path);
        match text {
            Some(t) => {
                if self.texts.get(&k).is_some_and(|(v, old)| *v == version && &**old == t) {
                    return false;
                }
                self.texts.insert(k, (version, Arc::from(t)));
                true
            }
            None => self.texts.remove(&k).is_some(),
        }
    }

    /// The unsaved text of `path`, if an editor holds it.
    pub fn text(&self, path: &Path) -> Option<&str> {
        self.texts.get(&key(path)).map(|(_, t)| &**t)
    }

    /// Each buffer's file and version.
    pub fn versions(&self) -> impl Iterator<Item = (&Path, i64)> {
        self.texts.iter().map(|(p, (v, _))| (p.as_path(), *v))
    }

    pub fn is_empty(&self) -> bool {
        self.texts.is_empty()
    }
}

/// The project's loader, reading a buffer instead of the file where there
/// is one (included files too); what may be read at all is unchanged.
pub(super) struct BufferedLoader<'a> {
    pub files: ProjectLoader,
    pub buffers: &'a Buffers,
}

impl Loader for BufferedLoader<'_> {
    fn load(&self, path: &Path) -> Result<String, String> {
        match self.buffers.text(path) {
            Some(t) => {
                self.files.permits(path)?;
                Ok(t.to_string())
            }
            None => self.files.load(path),
        }
    }
    fn resolve(&self, path: &Path) -> Option<PathBuf> {
        self.files.resolve(path)
    }
    fn permits(&self, identity: &Path) -> Result<(), String> {
        self.files.permits(identity)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_buffer_names_its_file_however_it_is_reached_and_closing_drops_it() {
        let dir = std::env::temp_dir().join(format!("rtsl-buffers-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("sub")).unwrap();
        std::fs::write(dir.join("a.rtsl"), "on disk").unwrap();
        let mut b = Buffers::default();
        assert!(b.set(&dir.join("sub/../a.rtsl"), 1, Some("typed")));
        assert_eq!(b.text(&dir.join("a.rtsl")), Some("typed"));
        assert!(!b.set(&dir.join("a.rtsl"), 1, Some("typed")), "the same version again is no change");
        assert!(b.set(&dir.join("a.rtsl"), 2, None));
        assert_eq!(b.text(&dir.join("a.rtsl")), None);
        assert!(b.is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
