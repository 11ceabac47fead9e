//! The window's socket (docs/preview-protocol.md): the language server
//! sends unsaved buffers and the active shader; tools set parameters, take
//! screenshots and hear `rtsl/shown` when a change is on screen. One line
//! of JSON per message; a connection's reader runs on a thread of its own
//! and hands messages to the UI thread, which never waits on a socket.

use std::io::{BufRead, BufReader, Read, Write};
use std::os::unix::fs::PermissionsExt;
use std::os::unix::net::{UnixListener, UnixStream};
use std::path::PathBuf;
use std::sync::mpsc::{channel, Receiver, Sender};
use std::sync::{Arc, Mutex};

use serde_json::{json, Value};

/// The longest message read: a shader buffer within the scene file limit.
const MAX_LINE: u64 = 64 << 20;

/// A connected tool, to answer or to tell what is shown.
#[derive(Clone)]
pub struct Client(Arc<Mutex<UnixStream>>);

impl Client {
    fn send(&self, message: &Value) -> bool {
        let mut line = serde_json::to_vec(message).unwrap_or_default();
        line.push(b'\n');
        self.0.lock().map(|mut s| s.write_all(&line).is_ok()).unwrap_or(false)
    }

    /// Answers request `id` (a window that asked for nothing is not answered).
    pub fn reply(&self, id: &Value, result: Result<Value, String>) {
        let message = match result {
            Ok(r) => json!({ "jsonrpc": "2.0", "id": id, "result": r }),
            Err(e) => json!({ "jsonrpc": "2.0", "id": id, "error": { "code": -32000, "message": e } }),
        };
        self.send(&message);
    }
}

/// What a tool asked for.
#[derive(Debug)]
pub enum Message {
    /// The unsaved text of a file (`None`: read it from disk again).
    Buffer {
        path: PathBuf,
        version: i64,
        text: Option<String>,
    },
    /// The shader the editor shows now.
    Follow {
        path: PathBuf,
    },
    /// A primitive-group value of `name` (of `object`, or of every object
    /// that has it); `seq` comes back in `rtsl/shown`.
    SetParameter {
        object: Option<String>,
        name: String,
        value: Vec<f64>,
        seq: Option<u64>,
    },
    /// The window as a PNG at `path`; answered once it is written.
    Screenshot {
        path: PathBuf,
    },
    Close,
}

/// A message, who sent it and the request id to answer, if any.
pub struct Incoming {
    pub message: Result<Message, String>,
    pub from: Client,
    pub id: Option<Value>,
}

/// The listening socket; removed when the window closes.
pub struct Remote {
    pub path: PathBuf,
    rx: Receiver<Incoming>,
    clients: Arc<Mutex<Vec<Client>>>,
}

fn parse(v: &Value) -> Result<Message, String> {
    let p = &v["params"];
    let path = || p["path"].as_str().map(PathBuf::from).ok_or("`params.path` (a string) is missing");
    match v["method"].as_str() {
        Some("rtsl/buffer") => Ok(Message::Buffer {
            path: path()?,
            version: p["version"].as_i64().unwrap_or(0),
            text: match &p["text"] {
                Value::Null => None,
                Value::String(s) => Some(s.clone()),
                _ => return Err("`params.text` is a string or null".into()),
            },
        }),
        Some("rtsl/follow") => Ok(Message::Follow { path: path()? }),
        Some("rtsl/setParameter") => {
            let value = match &p["value"] {
                Value::Number(n) => n.as_f64().into_iter().collect(),
                Value::Array(xs) => xs.iter().map(Value::as_f64).collect::<Option<Vec<f64>>>().unwrap_or_default(),
                _ => Vec::new(),
            };
            if value.is_empty() || value.len() > 4 {
                return Err("`params.value` is a number or 1 to 4 numbers".into());
            }
            Ok(Message::SetParameter {
                object: p["object"].as_str().map(str::to_string),
                name: p["name"].as_str().ok_or("`params.name` (a string) is missing")?.to_string(),
                value,
                seq: p["seq"].as_u64(),
            })
        }
        Some("rtsl/screenshot") => Ok(Message::Screenshot { path: path()? }),
        Some("rtsl/close") => Ok(Message::Close),
        Some(m) => Err(format!("unknown method `{m}`")),
        None => Err("no `method`".into()),
    }
}

/// Reads one connection's lines until it closes or sends one too long.
fn serve(stream: UnixStream, from: Client, tx: Sender<Incoming>, wake: impl Fn()) {
    let mut reader = BufReader::new(stream);
    loop {
        let mut line = Vec::new();
        match (&mut reader).take(MAX_LINE + 1).read_until(b'\n', &mut line) {
            Ok(0) | Err(_) => return,
            Ok(_) => {}
        }
        if line.len() as u64 > MAX_LINE {
            from.send(&json!({ "jsonrpc": "2.0", "method": "rtsl/error",
                "params": { "message": format!("a message over {} MiB; the connection is closed", MAX_LINE >> 20) } }));
            return;
        }
        if line.iter().all(u8::is_ascii_whitespace) {
            continue;
        }
        let (message, id) = match serde_json::from_slice::<Value>(&line) {
            Ok(v) => (parse(&v), v.get("id").cloned()),
            Err(e) => (Err(format!("not JSON: {e}")), None),
        };
        if tx.send(Incoming { message, from: from.clone(), id }).is_err() {
            return;
        }
        wake();
    }
}

impl Remote {
    /// Listens on this process's socket; `wake` is called when a message
    /// waits (the UI repaints to take it).
    pub fn listen(wake: impl Fn() + Clone + Send + 'static) -> Result<Remote, String> {
        let dir = rtsl_lsp::previews::socket_dir()?;
        let path = rtsl_lsp::previews::socket_path(&dir, std::process::id());
        let _ = std::fs::remove_file(&path);
        let listener = UnixListener::bind(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o600))
            .map_err(|e| format!("{}: {e}", path.display()))?;
        let (tx, rx) = channel();
        let clients = Arc::new(Mutex::new(Vec::new()));
        let kept = clients.clone();
        std::thread::spawn(move || {
            for stream in listener.incoming() {
                let Ok(stream) = stream else { continue };
                let Ok(writer) = stream.try_clone() else { continue };
                // Answers and broadcasts are written on the UI thread: a tool
                // that stops reading is dropped, it never stalls a frame.
                let _ = writer.set_write_timeout(Some(std::time::Duration::from_millis(50)));
                let client = Client(Arc::new(Mutex::new(writer)));
                if let Ok(mut c) = kept.lock() {
                    c.push(client.clone());
                }
                let (tx, wake) = (tx.clone(), wake.clone());
                std::thread::spawn(move || serve(stream, client, tx, wake));
            }
        });
        Ok(Remote { path, rx, clients })
    }

    /// The messages that arrived since the last call.
    pub fn take(&self) -> Vec<Incoming> {
        self.rx.try_iter().collect()
    }

    /// Tells every connected tool (those gone are forgotten).
    pub fn broadcast(&self, method: &str, params: Value) {
        let message = json!({ "jsonrpc": "2.0", "method": method, "params": params });
        if let Ok(mut c) = self.clients.lock() {
            c.retain(|c| c.send(&message));
        }
    }
}

impl Drop for Remote {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_are_read_and_bad_ones_named() {
        let ok = |s: &str| parse(&serde_json::from_str(s).unwrap());
        assert!(matches!(
            ok(r#"{"method":"rtsl/buffer","params":{"path":"/a.rtsl","version":7,"text":"x"}}"#),
            Ok(Message::Buffer { version: 7, text: Some(_), .. })
        ));
        assert!(matches!(
            ok(r#"{"method":"rtsl/buffer","params":{"path":"/a.rtsl","text":null}}"#),
            Ok(Message::Buffer { text: None, .. })
        ));
        assert!(matches!(
            ok(r#"{"method":"rtsl/setParameter","params":{"name":"k","value":[1,2,3],"seq":4}}"#),
            Ok(Message::SetParameter { seq: Some(4), .. })
        ));
        assert!(ok(r#"{"method":"rtsl/setParameter","params":{"name":"k","value":"red"}}"#).is_err());
        assert!(ok(r#"{"method":"rtsl/buffer","params":{"text":"x"}}"#).unwrap_err().contains("path"));
        assert!(ok(r#"{"method":"rtsl/launch"}"#).unwrap_err().contains("unknown method"));
    }
}
