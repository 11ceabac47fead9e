//! `rtsl lsp` end to end over JSON-RPC on stdio: diagnostics as you type,
//! hover with frequency, inlay hints, clean shutdown.

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Command, Stdio};

use serde_json::{json, Value};

struct Client {
    child: std::process::Child,
    out: BufReader<std::process::ChildStdout>,
}

impl Client {
    fn start() -> Client {
        let mut child = Command::new(env!("CARGO_BIN_EXE_rtsl"))
            .arg("lsp")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .expect("start rtsl lsp");
        let out = BufReader::new(child.stdout.take().unwrap());
        Client { child, out }
    }
    fn send(&mut self, v: Value) {
        let body = v.to_string();
        let stdin = self.child.stdin.as_mut().unwrap();
        write!(stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).unwrap();
        stdin.flush().unwrap();
    }
    fn recv(&mut self) -> Value {
        let mut len = 0;
        loop {
            let mut line = String::new();
            self.out.read_line(&mut line).unwrap();
            let line = line.trim_end();
            if line.is_empty() {
                break;
            }
            if let Some(n) = line.strip_prefix("Content-Length: ") {
                len = n.parse().unwrap();
            }
        }
        let mut buf = vec![0; len];
        self.out.read_exact(&mut buf).unwrap();
        serde_json::from_slice(&buf).unwrap()
    }
    /// The next message with this id or method.
    fn wait(&mut self, pred: impl Fn(&Value) -> bool) -> Value {
        for _ in 0..50 {
            let m = self.recv();
            if pred(&m) {
                return m;
            }
        }
        panic!("message not received");
    }
}

const URI: &str = "file:///tmp/rtsl-lsp-test/shader.rtsl";

#[test]
fn diagnostics_hover_inlay_hints_and_shutdown() {
    let mut c = Client::start();
    c.send(json!({"jsonrpc": "2.0", "id": 1, "method": "initialize", "params": {"capabilities": {}}}));
    let init = c.wait(|m| m["id"] == 1);
    assert_eq!(init["result"]["capabilities"]["hoverProvider"], true);
    c.send(json!({"jsonrpc": "2.0", "method": "initialized", "params": {}}));

    // A typo: published as a diagnostic with our code and the did-you-mean.
    let broken =
        "surface shader float4 s(texref t, float4 uv) {\n    float4 surf = texture(t, uv);\n    return sruf;\n}\n";
    c.send(json!({"jsonrpc": "2.0", "method": "textDocument/didOpen", "params": {"textDocument": {"uri": URI, "languageId": "rtsl", "version": 1, "text": broken}}}));
    let d = c.wait(|m| m["method"] == "textDocument/publishDiagnostics");
    let diags = d["params"]["diagnostics"].as_array().unwrap();
    assert_eq!(diags.len(), 1, "{diags:?}");
    assert_eq!(diags[0]["code"], "name-undefined");
    assert_eq!(diags[0]["range"]["start"], json!({"line": 2, "character": 11}));
    assert_eq!(d["params"]["version"], 1);

    // The did-you-mean as a quick fix.
    c.send(json!({"jsonrpc": "2.0", "id": 10, "method": "textDocument/codeAction", "params": {"textDocument": {"uri": URI}, "range": diags[0]["range"], "context": {"diagnostics": []}}}));
    let r = c.wait(|m| m["id"] == 10);
    let action = &r["result"][0];
    assert_eq!(action["title"], "replace with `surf`");
    assert_eq!(action["kind"], "quickfix");
    assert_eq!(action["edit"]["changes"][URI][0]["newText"], "surf");

    // Fixed as you type: the diagnostics go away.
    let fixed = broken.replace("sruf", "surf");
    c.send(json!({"jsonrpc": "2.0", "method": "textDocument/didChange", "params": {"textDocument": {"uri": URI, "version": 2}, "contentChanges": [{"text": fixed}]}}));
    let d = c.wait(|m| m["method"] == "textDocument/publishDiagnostics");
    assert_eq!(d["params"]["diagnostics"], json!([]));

    // Hover on `surf` in the return: its type and where it is computed.
    c.send(json!({"jsonrpc": "2.0", "id": 2, "method": "textDocument/hover", "params": {"textDocument": {"uri": URI}, "position": {"line": 2, "character": 12}}}));
    let h = c.wait(|m| m["id"] == 2);
    let text = h["result"]["contents"]["value"].as_str().unwrap().to_string();
    assert!(text.contains("`float4`") && text.contains("per **fragment**"), "{text}");

    // Go to definition: `surf` in the return goes to its declaration.
    c.send(json!({"jsonrpc": "2.0", "id": 11, "method": "textDocument/definition", "params": {"textDocument": {"uri": URI}, "position": {"line": 2, "character": 12}}}));
    let r = c.wait(|m| m["id"] == 11);
    assert_eq!(r["result"]["uri"], URI);
    assert_eq!(r["result"]["range"]["start"], json!({"line": 1, "character": 11}));

    // Semantic tokens carry the frequency as a modifier.
    let legend = &init["result"]["capabilities"]["semanticTokensProvider"]["legend"];
    let mods: Vec<&str> = legend["tokenModifiers"].as_array().unwrap().iter().map(|m| m.as_str().unwrap()).collect();
    let bit = |m: &str| 1u64 << mods.iter().position(|x| *x == m).unwrap();
    c.send(json!({"jsonrpc": "2.0", "id": 12, "method": "textDocument/semanticTokens/full", "params": {"textDocument": {"uri": URI}}}));
    let r = c.wait(|m| m["id"] == 12);
    let data: Vec<u64> = r["result"]["data"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    let (mut line, mut col) = (0, 0);
    let mut tokens = std::collections::HashMap::new();
    for t in data.chunks(5) {
        line += t[0];
        col = if t[0] == 0 { col + t[1] } else { t[1] };
        tokens.insert((line, col), (t[2], t[3], t[4]));
    }
    let surf_decl = tokens[&(1, 11)];
    assert_eq!(surf_decl.2, bit("declaration") | bit("fragment"), "{surf_decl:?}");
    let texture_call = tokens[&(1, 18)];
    assert_eq!(texture_call.2, bit("defaultLibrary") | bit("fragment"));
    let uv_param = tokens[&(0, 41)];
    assert_eq!(uv_param.2, bit("declaration") | bit("vertex"));

    // Completion inside the body: locals in scope, predefined variables of
    // the context, built-ins with docs, keywords.
    c.send(json!({"jsonrpc": "2.0", "id": 13, "method": "textDocument/completion", "params": {"textDocument": {"uri": URI}, "position": {"line": 2, "character": 11}}}));
    let r = c.wait(|m| m["id"] == 13);
    let items = r["result"].as_array().unwrap();
    let label = |l: &str| items.iter().find(|i| i["label"] == l).cloned();
    assert!(label("surf").is_some() && label("uv").is_some(), "locals and parameters");
    assert!(label("Cl").is_some(), "surface context sees Cl");
    assert!(label("normalize").unwrap()["documentation"].is_string(), "built-ins with docs");
    assert!(label("fragment").is_some(), "keywords");

    // A cost lens on the shader.
    c.send(json!({"jsonrpc": "2.0", "id": 14, "method": "textDocument/codeLens", "params": {"textDocument": {"uri": URI}}}));
    let r = c.wait(|m| m["id"] == 14);
    let title = r["result"][0]["command"]["title"].as_str().unwrap().to_string();
    assert!(title.starts_with("nv30: vertex ") && title.contains("fragment 2 instr (1 tex)"), "{title}");
    assert_eq!(r["result"][0]["range"]["start"], json!({"line": 0, "character": 22}));

    // Inlay hints: each declaration's frequency.
    c.send(json!({"jsonrpc": "2.0", "id": 3, "method": "textDocument/inlayHint", "params": {"textDocument": {"uri": URI}, "range": {"start": {"line": 0, "character": 0}, "end": {"line": 9, "character": 0}}}}));
    let r = c.wait(|m| m["id"] == 3);
    let labels: Vec<String> =
        r["result"].as_array().unwrap().iter().map(|h| h["label"].as_str().unwrap().to_string()).collect();
    assert_eq!(labels, vec![": primitive group", ": vertex", ": fragment"], "t, uv, surf");

    // An unknown request gets an error, not a crash.
    c.send(json!({"jsonrpc": "2.0", "id": 4, "method": "textDocument/foo", "params": {}}));
    assert!(c.wait(|m| m["id"] == 4)["error"].is_object());

    c.send(json!({"jsonrpc": "2.0", "id": 5, "method": "shutdown", "params": null}));
    c.wait(|m| m["id"] == 5);
    c.send(json!({"jsonrpc": "2.0", "method": "exit", "params": null}));
    let status = c.child.wait().unwrap();
    assert!(status.success(), "clean exit: {status}");
}

/// Hundreds of random edits (inserts, deletes, astral characters) and
/// requests at random positions: the server answers everything, and after
/// each edit its diagnostics are those of a fresh check of the same text.
#[test]
fn random_edits_keep_diagnostics_equal_to_a_fresh_check() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut text: Vec<char> = std::fs::read_to_string(root.join("examples/flame.rtsl")).unwrap().chars().collect();
    let uri = "file:///tmp/rtsl-lsp-random/flame.rtsl";
    let mut c = Client::start();
    c.send(json!({"jsonrpc": "2.0", "id": 1, "method": "initialize", "params": {"capabilities": {}}}));
    c.wait(|m| m["id"] == 1);
    c.send(json!({"jsonrpc": "2.0", "method": "initialized", "params": {}}));
    let s: String = text.iter().collect();
    c.send(json!({"jsonrpc": "2.0", "method": "textDocument/didOpen", "params": {"textDocument": {"uri": uri, "languageId": "rtsl", "version": 0, "text": s}}}));
    c.wait(|m| m["method"] == "textDocument/publishDiagnostics");
    let mut seed: u64 = 0x9E3779B97F4A7C15;
    let mut rand = |n: usize| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % n.max(1) as u64) as usize
    };
    const ALPHABET: &[char] =
        &['a', 'x', '1', ' ', ';', '(', ')', '{', '}', '=', '+', '*', '\n', 'é', '𝔵', '/', '[', ','];
    for step in 1..=300 {
        let at = rand(text.len() + 1);
        if rand(2) == 0 && !text.is_empty() {
            text.remove(at.min(text.len() - 1));
        } else {
            text.insert(at, ALPHABET[rand(ALPHABET.len())]);
        }
        let s: String = text.iter().collect();
        c.send(json!({"jsonrpc": "2.0", "method": "textDocument/didChange", "params": {"textDocument": {"uri": uri, "version": step}, "contentChanges": [{"text": s}]}}));
        let d = c.wait(|m| m["method"] == "textDocument/publishDiagnostics");
        assert_eq!(d["params"]["version"], step);
        let got: Vec<String> = d["params"]["diagnostics"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x["code"].as_str().unwrap().to_string())
            .collect();
        let fresh = rtsl_compiler::analyze(
            std::path::Path::new("/tmp/rtsl-lsp-random/flame.rtsl"),
            s.clone(),
            &rtsl_compiler::FsLoader,
            &rtsl_compiler::Options::default(),
        );
        let want: Vec<String> = fresh
            .diagnostics
            .iter()
            .filter(|x| x.primary.span.file == fresh.root)
            .map(|x| x.code.as_str().to_string())
            .collect();
        assert_eq!(got, want, "step {step}");
        if step % 10 == 0 {
            let line = rand(s.lines().count().max(1)) as u64;
            let character = rand(40) as u64;
            for (id, method) in [
                (1000 + step, "textDocument/hover"),
                (2000 + step, "textDocument/semanticTokens/full"),
                (3000 + step, "textDocument/inlayHint"),
            ] {
                c.send(json!({"jsonrpc": "2.0", "id": id, "method": method, "params": {"textDocument": {"uri": uri}, "position": {"line": line, "character": character}, "range": {"start": {"line": 0, "character": 0}, "end": {"line": line, "character": character}}}}));
                let r = c.wait(|m| m["id"] == id);
                assert!(r.get("error").is_none(), "{method} at step {step}: {r}");
            }
        }
    }
    c.send(json!({"jsonrpc": "2.0", "id": 9, "method": "shutdown", "params": null}));
    c.wait(|m| m["id"] == 9);
    c.send(json!({"jsonrpc": "2.0", "method": "exit", "params": null}));
    assert!(c.child.wait().unwrap().success());
}
