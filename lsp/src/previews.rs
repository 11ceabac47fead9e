//! The link to running `rtsl preview` windows (docs/preview-protocol.md):
//! each window listens on a Unix socket in the user's runtime directory,
//! which only that user can enter; the server sends each open shader's
//! unsaved text and the editor's active shader there. Sending runs on a
//! thread of its own and coalesces (the latest text of a file wins), so
//! a slow or stuck window never delays the editor.

use std::collections::HashMap;
use std::io::Write;
use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
use std::os::unix::net::UnixStream;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, RecvTimeoutError, Sender};
use std::sync::Arc;
use std::time::Duration;

/// Where windows listen: `$XDG_RUNTIME_DIR/rtsl` (else a directory of the
/// user's own under the temporary directory), made private to the user; an
/// existing one that another user owns, or that others may enter, is refused.
pub fn socket_dir() -> Result<PathBuf, String> {
    let uid = uid()?;
    private_dir(match std::env::var_os("XDG_RUNTIME_DIR").filter(|d| !d.is_empty()) {
        Some(d) => PathBuf::from(d).join("rtsl"),
        None => std::env::temp_dir().join(format!("rtsl-{uid}")),
    })
}

/// `dir`, made if missing, if it is a directory only this user may enter.
fn private_dir(dir: PathBuf) -> Result<PathBuf, String> {
    let uid = uid()?;
    match std::fs::DirBuilder::new().mode(0o700).create(&dir) {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
        Err(e) => return Err(format!("{}: {e}", dir.display())),
    }
    let meta = std::fs::symlink_metadata(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    if !meta.is_dir() || meta.uid() != uid || meta.permissions().mode() & 0o077 != 0 {
        return Err(format!("{} is not a directory private to this user", dir.display()));
    }
    Ok(dir)
}

/// This process's user (the owner of its `/proc` entry).
fn uid() -> Result<u32, String> {
    Ok(std::fs::metadata("/proc/self").map_err(|e| format!("/proc/self: {e}"))?.uid())
}

/// The socket a window of process `pid` listens on.
pub fn socket_path(dir: &Path, pid: u32) -> PathBuf {
    dir.join(format!("preview-{pid}.sock"))
}

enum Out {
    /// A file's unsaved text (`None`: the editor closed it).
    Buffer { path: PathBuf, version: i32, text: Option<Arc<str>> },
    /// The shader the user is editing now.
    Follow(PathBuf),
}

/// Sends to the windows; the thread is made when the first message is.
#[derive(Default)]
pub struct Previews {
    tx: Option<Sender<Out>>,
    /// Where the windows listen, when not [`socket_dir`] (tests).
    dir: Option<PathBuf>,
}

impl Previews {
    #[cfg(test)]
    fn in_dir(dir: PathBuf) -> Previews {
        Previews { tx: None, dir: Some(dir) }
    }

    pub fn buffer(&mut self, path: &Path, version: i32, text: Option<&str>) {
        self.send(Out::Buffer { path: path.to_path_buf(), version, text: text.map(Arc::from) });
    }

    pub fn follow(&mut self, path: &Path) {
        self.send(Out::Follow(path.to_path_buf()));
    }

    fn send(&mut self, out: Out) {
        let dir = self.dir.clone();
        let tx = self.tx.get_or_insert_with(|| {
            let (tx, rx) = channel();
            std::thread::spawn(move || forward(rx, dir));
            tx
        });
        let _ = tx.send(out);
    }
}

fn line(method: &str, params: serde_json::Value) -> Vec<u8> {
    let mut l = serde_json::to_vec(&serde_json::json!({ "jsonrpc": "2.0", "method": method, "params": params }))
        .unwrap_or_default();
    l.push(b'\n');
    l
}

fn buffer_line(path: &Path, version: i32, text: Option<&str>) -> Vec<u8> {
    line("rtsl/buffer", serde_json::json!({ "path": path, "version": version, "text": text }))
}

/// The sending thread: keeps every open buffer (a window that starts later
/// is sent them all) and a connection per window, found by listing the
/// socket directory after each batch and every second.
fn forward(rx: std::sync::mpsc::Receiver<Out>, dir: Option<PathBuf>) {
    let Some(dir) = dir.map(private_dir).unwrap_or_else(socket_dir).ok() else { return };
    let mut open: HashMap<PathBuf, (i32, Arc<str>)> = HashMap::new();
    let mut follow: Option<PathBuf> = None;
    let mut windows: HashMap<PathBuf, UnixStream> = HashMap::new();
    loop {
        let mut batch = Vec::new();
        match rx.recv_timeout(Duration::from_secs(1)) {
            Ok(o) => batch.push(o),
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => return,
        }
        batch.extend(rx.try_iter());
        // Coalesced: what changed in this batch, latest per file.
        let mut changed: HashMap<PathBuf, i32> = HashMap::new();
        let mut followed = false;
        for o in batch {
            match o {
                Out::Buffer { path, version, text } => {
                    match text {
                        Some(t) => open.insert(path.clone(), (version, t)),
                        None => open.remove(&path),
                    };
                    changed.insert(path, version);
                }
                Out::Follow(p) => {
                    follow = Some(p);
                    followed = true;
                }
            }
        }
        let mut lines = Vec::new();
        for (path, version) in &changed {
            let text = open.get(path).map(|(_, t)| &**t);
            lines.extend(buffer_line(path, *version, text));
        }
        if let Some(p) = follow.as_ref().filter(|_| followed) {
            lines.extend(line("rtsl/follow", serde_json::json!({ "path": p })));
        }
        let sockets: Vec<PathBuf> = std::fs::read_dir(&dir)
            .map(|d| {
                d.filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.file_name().is_some_and(|n| n.to_string_lossy().starts_with("preview-")))
                    .collect()
            })
            .unwrap_or_default();
        windows.retain(|p, _| sockets.contains(p));
        for s in sockets {
            if let Some(w) = windows.get_mut(&s) {
                if lines.is_empty() || w.write_all(&lines).is_ok() {
                    continue;
                }
                windows.remove(&s);
                continue;
            }
            // A new window: everything open, then the active shader.
            let Ok(mut w) = UnixStream::connect(&s) else { continue };
            let _ = w.set_write_timeout(Some(Duration::from_millis(500)));
            let mut first = Vec::new();
            for (path, (version, text)) in &open {
                first.extend(buffer_line(path, *version, Some(text)));
            }
            if let Some(p) = &follow {
                first.extend(line("rtsl/follow", serde_json::json!({ "path": p })));
            }
            if w.write_all(&first).is_ok() {
                windows.insert(s, w);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::BufRead;

    #[test]
    fn the_socket_directory_is_private_and_a_shared_one_is_refused() {
        let base = std::env::temp_dir().join(format!("rtsl-previews-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&base);
        std::fs::create_dir_all(&base).unwrap();
        let dir = private_dir(base.join("rtsl")).unwrap();
        assert_eq!(std::fs::metadata(&dir).unwrap().permissions().mode() & 0o777, 0o700);
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o755)).unwrap();
        assert!(private_dir(dir.clone()).unwrap_err().contains("not a directory private"));
        std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700)).unwrap();

        // A window listening gets what was open before it started, then each change.
        let mut p = Previews::in_dir(dir.clone());
        p.buffer(Path::new("/w/a.rtsl"), 3, Some("surface shader"));
        std::thread::sleep(Duration::from_millis(50));
        let listener = std::os::unix::net::UnixListener::bind(socket_path(&dir, 1)).unwrap();
        let (conn, _) = listener.accept().unwrap();
        let mut r = std::io::BufReader::new(conn);
        let mut l = String::new();
        r.read_line(&mut l).unwrap();
        let v: serde_json::Value = serde_json::from_str(&l).unwrap();
        assert_eq!(v["method"], "rtsl/buffer");
        assert_eq!(v["params"]["version"], 3);
        assert_eq!(v["params"]["text"], "surface shader");
        p.buffer(Path::new("/w/a.rtsl"), 4, None);
        p.follow(Path::new("/w/b.rtsl"));
        let mut got = Vec::new();
        for _ in 0..2 {
            l.clear();
            r.read_line(&mut l).unwrap();
            got.push(serde_json::from_str::<serde_json::Value>(&l).unwrap());
        }
        assert_eq!(got[0]["params"]["text"], serde_json::Value::Null, "{got:?}");
        assert_eq!(got[1]["method"], "rtsl/follow");
        assert_eq!(got[1]["params"]["path"], "/w/b.rtsl");
        std::fs::remove_dir_all(&base).unwrap();
    }
}
