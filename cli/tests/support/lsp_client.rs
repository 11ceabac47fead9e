//! A minimal LSP client over the `rtsl lsp` binary's stdio, shared by the
//! protocol tests and the latency bench: framing, ids, waiting with a
//! timeout (a hung server fails the test instead of hanging it).

#![allow(dead_code)] // Each user needs a different part of it.

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{channel, Receiver};
use std::time::Duration;

use serde_json::{json, Value};

/// A server left running by a failing test would hold the test's output
/// pipes open: it is killed when its client goes.
impl Drop for Client {
    fn drop(&mut self) {
        let _ = self.child.kill();
    }
}

pub struct Client {
    pub child: Child,
    rx: Receiver<Value>,
    next_id: i64,
    /// Messages received while waiting for something else.
    pub backlog: Vec<Value>,
}

const TIMEOUT: Duration = Duration::from_secs(60);

impl Client {
    pub fn start(bin: &str) -> Client {
        Client::start_with(bin, Stdio::inherit())
    }

    /// With the server's log (stderr) sent to `stderr`.
    pub fn start_with(bin: &str, stderr: Stdio) -> Client {
        Client::start_in(bin, stderr, None)
    }

    /// Also in working directory `cwd`.
    pub fn start_in(bin: &str, stderr: Stdio, cwd: Option<&std::path::Path>) -> Client {
        let mut cmd = Command::new(bin);
        if let Some(d) = cwd {
            cmd.current_dir(d);
        }
        let mut child =
            cmd.arg("lsp").stdin(Stdio::piped()).stdout(Stdio::piped()).stderr(stderr).spawn().expect("start rtsl lsp");
        let mut out = BufReader::new(child.stdout.take().expect("stdout"));
        let (tx, rx) = channel();
        std::thread::spawn(move || loop {
            let mut len = None;
            loop {
                let mut line = String::new();
                if out.read_line(&mut line).unwrap_or(0) == 0 {
                    return;
                }
                let line = line.trim_end();
                if line.is_empty() {
                    break;
                }
                if let Some(n) = line.strip_prefix("Content-Length: ") {
                    len = n.parse::<usize>().ok();
                }
            }
            let mut buf = vec![0; len.unwrap_or(0)];
            if out.read_exact(&mut buf).is_err() {
                return;
            }
            match serde_json::from_slice(&buf) {
                Ok(v) => {
                    if tx.send(v).is_err() {
                        return;
                    }
                }
                Err(_) => return,
            }
        });
        Client { child, rx, next_id: 1, backlog: Vec::new() }
    }

    pub fn send(&mut self, v: Value) {
        let body = v.to_string();
        let stdin = self.child.stdin.as_mut().expect("stdin");
        write!(stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).expect("write");
        stdin.flush().expect("flush");
    }

    /// Bytes written as they are (malformed frames).
    pub fn send_raw(&mut self, bytes: &[u8]) {
        let stdin = self.child.stdin.as_mut().expect("stdin");
        stdin.write_all(bytes).expect("write");
        stdin.flush().expect("flush");
    }

    /// The server's peak resident memory so far, in kB (`VmHWM`).
    pub fn peak_memory_kb(&self) -> u64 {
        let status = std::fs::read_to_string(format!("/proc/{}/status", self.child.id())).unwrap_or_default();
        status
            .lines()
            .find_map(|l| l.strip_prefix("VmHWM:"))
            .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
            .unwrap_or(0)
    }

    pub fn notify(&mut self, method: &str, params: Value) {
        self.send(json!({"jsonrpc": "2.0", "method": method, "params": params}));
    }

    /// Sends a request and returns its id.
    pub fn send_request(&mut self, method: &str, params: Value) -> i64 {
        let id = self.next_id;
        self.next_id += 1;
        self.send(json!({"jsonrpc": "2.0", "id": id, "method": method, "params": params}));
        id
    }

    /// The whole response (with `result` or `error`).
    pub fn request(&mut self, method: &str, params: Value) -> Value {
        let id = self.send_request(method, params);
        self.wait(|m| m["id"] == id && m.get("method").is_none())
    }

    /// The next message matching `pred` (earlier unmatched ones are kept).
    pub fn wait(&mut self, pred: impl Fn(&Value) -> bool) -> Value {
        if let Some(i) = self.backlog.iter().position(&pred) {
            return self.backlog.remove(i);
        }
        loop {
            let m = self.rx.recv_timeout(TIMEOUT).expect("no message from the server in time");
            if pred(&m) {
                return m;
            }
            self.backlog.push(m);
            if self.backlog.len() > 10_000 {
                self.backlog.drain(..5_000);
            }
        }
    }

    /// The next diagnostics published for `uri`.
    pub fn diagnostics(&mut self, uri: &str) -> Value {
        self.wait(|m| m["method"] == "textDocument/publishDiagnostics" && m["params"]["uri"] == uri)
    }

    /// The next diagnostics published for `uri` that hold one with `code`
    /// (limit and budget problems follow the others once the server is idle).
    /// Earlier publications for `uri` are dropped.
    pub fn diagnostics_with(&mut self, uri: &str, code: &str) -> Value {
        loop {
            let m = self.diagnostics(uri);
            if m["params"]["diagnostics"].as_array().is_some_and(|d| d.iter().any(|d| d["code"] == code)) {
                return m;
            }
        }
    }

    pub fn initialize(&mut self, capabilities: Value, options: Value) -> Value {
        let init = self.request(
            "initialize",
            json!({"processId": null, "rootUri": null, "capabilities": capabilities, "initializationOptions": options}),
        );
        self.notify("initialized", json!({}));
        init
    }

    pub fn open(&mut self, uri: &str, text: &str) {
        self.notify(
            "textDocument/didOpen",
            json!({"textDocument": {"uri": uri, "languageId": "rtsl", "version": 0, "text": text}}),
        );
    }

    pub fn shutdown(mut self) {
        let r = self.request("shutdown", Value::Null);
        assert!(r.get("error").is_none(), "{r}");
        self.notify("exit", Value::Null);
        let status = self.child.wait().expect("wait");
        assert!(status.success(), "clean exit: {status}");
    }
}
