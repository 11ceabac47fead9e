//! Driving a live `rtsl preview` under Xvfb: the window, a tool on its
//! socket, and a language server sending it unsaved buffers (shared by
//! the window tests and the live benchmark).

#![allow(dead_code)]

use std::io::{BufRead, BufReader, Read, Write};
use std::os::unix::net::UnixStream;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, Instant};

use serde_json::{json, Value};

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The flame scene and its shaders copied into `dir` (so they may be edited).
pub fn copy_flame(dir: &Path) -> PathBuf {
    let scene = std::fs::read_to_string(root().join("examples/scenes/flame.toml"))
        .unwrap()
        .replace("../flame.rtsl", "flame.rtsl");
    std::fs::write(dir.join("flame.toml"), scene).unwrap();
    for (from, to) in [("examples/flame.rtsl", "flame.rtsl"), ("examples/scenes/stone.rtsl", "stone.rtsl")] {
        std::fs::copy(root().join(from), dir.join(to)).unwrap();
    }
    dir.join("flame.toml")
}

/// A preview window under `xvfb-run`, listening on its socket.
pub struct Window {
    child: Child,
    pub socket: PathBuf,
    /// Its standard error, line by line.
    pub lines: Receiver<String>,
    pub seen: Vec<String>,
}

impl Window {
    /// Opens `scene` (paused at t = 1.5, 200 × 200) with the socket
    /// directory under `runtime`; returns once the first frame is shown.
    pub fn open(scene: &Path, runtime: &Path) -> Window {
        let mut child = Command::new("xvfb-run")
            .args(["-a", "-s", "-screen 0 1280x800x24"])
            .arg(env!("CARGO_BIN_EXE_rtsl"))
            .args(["preview", scene.to_str().unwrap(), "--size", "200x200", "--time", "1.5", "--paused", "-v"])
            .env("XDG_RUNTIME_DIR", runtime)
            .stderr(Stdio::piped())
            .spawn()
            .expect("xvfb-run (Debian: xvfb)");
        let (tx, lines) = channel();
        let err = child.stderr.take().unwrap();
        std::thread::spawn(move || {
            for l in BufReader::new(err).lines() {
                let Ok(l) = l else { return };
                if tx.send(l).is_err() {
                    return;
                }
            }
        });
        let mut w = Window { child, socket: PathBuf::new(), lines, seen: Vec::new() };
        w.wait_for("first frame shown", Duration::from_secs(120));
        let listening = w.seen.iter().find_map(|l| l.strip_prefix("listening on ")).map(PathBuf::from);
        w.socket = listening.unwrap_or_else(|| panic!("no socket: {:?}", w.seen));
        w
    }

    /// Waits for a line of standard error starting with `prefix`.
    pub fn wait_for(&mut self, prefix: &str, limit: Duration) -> String {
        let end = Instant::now() + limit;
        loop {
            let left = end.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(l) => {
                    self.seen.push(l.clone());
                    if l.starts_with(prefix) {
                        return l;
                    }
                }
                Err(_) => panic!("no `{prefix}` within {limit:?}: {:?}", self.seen),
            }
        }
    }

    /// Asks it to close; its exit status.
    pub fn close(&mut self, tool: &mut Tool) -> std::process::ExitStatus {
        tool.notify("rtsl/close", json!({}));
        let end = Instant::now() + Duration::from_secs(30);
        while Instant::now() < end {
            if let Some(s) = self.child.try_wait().unwrap() {
                return s;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        panic!("the window did not close: {:?}", self.seen);
    }
}

impl Drop for Window {
    fn drop(&mut self) {
        if self.child.try_wait().ok().flatten().is_none() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// A tool on a window's socket.
pub struct Tool {
    writer: UnixStream,
    pub messages: Receiver<Value>,
    next_id: u64,
}

impl Tool {
    pub fn connect(socket: &Path) -> Tool {
        let writer = UnixStream::connect(socket).unwrap_or_else(|e| panic!("{}: {e}", socket.display()));
        let reader = writer.try_clone().unwrap();
        let (tx, messages) = channel();
        std::thread::spawn(move || {
            for l in BufReader::new(reader).lines() {
                let Ok(l) = l else { return };
                let Ok(v) = serde_json::from_str::<Value>(&l) else { return };
                if tx.send(v).is_err() {
                    return;
                }
            }
        });
        Tool { writer, messages, next_id: 1 }
    }

    pub fn notify(&mut self, method: &str, params: Value) {
        let mut line = serde_json::to_vec(&json!({ "jsonrpc": "2.0", "method": method, "params": params })).unwrap();
        line.push(b'\n');
        let _ = self.writer.write_all(&line);
    }

    /// Sends request `method` and waits for its answer (other messages
    /// that arrive meanwhile are dropped).
    pub fn request(&mut self, method: &str, params: Value, limit: Duration) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        let message = json!({ "jsonrpc": "2.0", "id": id, "method": method, "params": params });
        let mut line = serde_json::to_vec(&message).unwrap();
        line.push(b'\n');
        self.writer.write_all(&line).unwrap();
        self.wait(limit, |m| m["id"] == id).unwrap_or_else(|| panic!("no answer to {method} within {limit:?}"))
    }

    /// The first message that `pred` accepts, within `limit`.
    pub fn wait(&mut self, limit: Duration, pred: impl Fn(&Value) -> bool) -> Option<Value> {
        let end = Instant::now() + limit;
        loop {
            let left = end.saturating_duration_since(Instant::now());
            match self.messages.recv_timeout(left) {
                Ok(m) if pred(&m) => return Some(m),
                Ok(_) => {}
                Err(_) => return None,
            }
        }
    }

    /// The `rtsl/shown` that shows version `version` of `path`.
    pub fn shown(&mut self, path: &Path, version: i64, limit: Duration) -> Option<Value> {
        let key = std::fs::canonicalize(path).unwrap().display().to_string();
        self.wait(limit, |m| m["method"] == "rtsl/shown" && m["params"]["buffers"][&key] == version)
    }

    /// Sends the unsaved text of `path`.
    pub fn buffer(&mut self, path: &Path, version: i64, text: &str) {
        self.notify("rtsl/buffer", json!({ "path": path, "version": version, "text": text }));
    }
}

/// `rtsl lsp` on pipes, its answers drained on a thread.
pub struct Lsp {
    child: Child,
    stdin: ChildStdin,
}

impl Lsp {
    pub fn start(runtime: &Path, workspace: &Path) -> Lsp {
        let mut child = Command::new(env!("CARGO_BIN_EXE_rtsl"))
            .arg("lsp")
            .env("XDG_RUNTIME_DIR", runtime)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        let mut out = child.stdout.take().unwrap();
        std::thread::spawn(move || {
            let mut sink = [0u8; 8192];
            while matches!(out.read(&mut sink), Ok(n) if n > 0) {}
        });
        let stdin = child.stdin.take().unwrap();
        let mut l = Lsp { child, stdin };
        let root = format!("file://{}", workspace.display());
        l.send(json!({ "jsonrpc": "2.0", "id": 1, "method": "initialize",
            "params": { "processId": null, "rootUri": root, "capabilities": {} } }));
        l.send(json!({ "jsonrpc": "2.0", "method": "initialized", "params": {} }));
        l
    }

    fn send(&mut self, message: Value) {
        let body = serde_json::to_vec(&message).unwrap();
        write!(self.stdin, "Content-Length: {}\r\n\r\n", body.len()).unwrap();
        self.stdin.write_all(&body).unwrap();
        self.stdin.flush().unwrap();
    }

    pub fn open(&mut self, path: &Path, text: &str) {
        let uri = format!("file://{}", path.display());
        self.send(json!({ "jsonrpc": "2.0", "method": "textDocument/didOpen",
            "params": { "textDocument": { "uri": uri, "languageId": "rtsl", "version": 1, "text": text } } }));
    }

    /// The whole text of `path` replaced, as version `version`.
    pub fn change(&mut self, path: &Path, version: i64, text: &str) {
        let uri = format!("file://{}", path.display());
        self.send(json!({ "jsonrpc": "2.0", "method": "textDocument/didChange",
            "params": { "textDocument": { "uri": uri, "version": version }, "contentChanges": [{ "text": text }] } }));
    }

    /// The editor's active shader (the extension's notification).
    pub fn activate(&mut self, path: &Path) {
        let uri = format!("file://{}", path.display());
        self.send(json!({ "jsonrpc": "2.0", "method": "rtsl/activeDocument", "params": { "uri": uri } }));
    }
}

impl Drop for Lsp {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}
