//! Language-server latency: `rtsl lsp` (this build's binary) driven over
//! stdio by the protocol tests' client, printed as JSON on stdout with a
//! table on stderr. Run with `cargo bench -p rtsl --bench lsp_latency`;
//! `RTSL_BENCH_QUICK=1` cuts every count by about ten for a smoke run;
//! `RTSL_BENCH_BIN=PATH` drives another build's binary instead (run the
//! two builds one after the other to compare them).
//!
//! - typing flame: an empty document, then examples/flame.rtsl one character
//!   per incremental `didChange`, each timed to its version's
//!   `publishDiagnostics`; every 8th character also semantic tokens, hover on
//!   the last identifier typed and completion at the cursor;
//! - 10 000 lines: renamed copies of the corpus, single-space inserts and
//!   deletes at seeded positions, the same four latencies, the front end in
//!   process for comparison, and 10 characters a second typed open loop
//!   (does the server keep up, and how far behind is it);
//! - 1 000 open files: VmHWM and VmRSS of the server once all are published;
//! - a cold open of flame: process start and `initialize`, then first
//!   diagnostics;
//! - a workspace of 1 000 shaders including one library: the index's
//!   warm-up, references to the library function (p99 aim 50 ms), a hover
//!   sent right behind each (aim 10 ms) and workspace symbols;
//! - typing mid-file: ~300 characters (seven lines) in the middle of flame
//!   and of a 5 000-line file deleted, then retyped a character at a time,
//!   each change timed to its diagnostics, split by whether the text had
//!   errors then (aims: flame p99 2 ms, 5 000 lines p99 16 ms).
//!
//! Request latencies are measured after the change's diagnostics arrived
//! (closed loop: one message in flight), so they time the feature on the
//! analysis the server already holds.

#[path = "../tests/support/lsp_client.rs"]
mod lsp_client;

use std::collections::HashSet;
use std::io::Write;
use std::path::Path;
use std::time::{Duration, Instant};

use lsp_client::Client;
use rtsl_compiler::syntax::ast::FnKind;
use serde_json::{json, Value};

const CORPUS: &[&str] = &["anisotropic1", "anisotropic2", "applytexture", "flame", "volume"];
const FLAME_URI: &str = "file:///tmp/rtsl-bench/flame.rtsl";
const LIB_URI: &str = "file:///tmp/rtsl-bench/lib10k.rtsl";

/// Counts, cut by ten under `RTSL_BENCH_QUICK=1`.
struct Plan {
    quick: bool,
    /// Flame's characters replayed: the whole file over this.
    flame_div: usize,
    every: usize,
    edits_10k: usize,
    requests_10k: usize,
    open_loop_keys: usize,
    files: usize,
    cold_runs: usize,
    front_end_runs: usize,
}

impl Plan {
    fn new() -> Plan {
        let quick = std::env::var("RTSL_BENCH_QUICK").is_ok_and(|v| v == "1");
        let d = if quick { 10 } else { 1 };
        Plan {
            quick,
            flame_div: d,
            every: 8,
            edits_10k: 200 / d,
            requests_10k: 50 / d,
            open_loop_keys: 40 / d,
            files: 1000 / d,
            cold_runs: 5 / d.min(5),
            front_end_runs: 5 / d.min(5),
        }
    }
}

#[derive(Default)]
struct Samples(Vec<Duration>);

impl Samples {
    fn push(&mut self, d: Duration) {
        self.0.push(d);
    }

    fn us(d: Duration) -> f64 {
        (d.as_secs_f64() * 1e6).round()
    }

    /// Nearest-rank percentile.
    fn pct(sorted: &[Duration], p: f64) -> Duration {
        let i = ((p * sorted.len() as f64).ceil() as usize).clamp(1, sorted.len()) - 1;
        sorted[i]
    }

    fn json(&self) -> Value {
        if self.0.is_empty() {
            return json!({"n": 0});
        }
        let mut v = self.0.clone();
        v.sort();
        let mean = v.iter().sum::<Duration>() / v.len() as u32;
        json!({
            "p50_us": Self::us(Self::pct(&v, 0.50)),
            "p99_us": Self::us(Self::pct(&v, 0.99)),
            "max_us": Self::us(v[v.len() - 1]),
            "mean_us": Self::us(mean),
            "n": v.len(),
        })
    }
}

fn start(bin: &str) -> Client {
    let mut c = Client::start(bin);
    // UTF-16 positions (the default); no pull-diagnostics capability, so the
    // server pushes them after each change.
    // Completion list item defaults, as VS Code declares them (LSP 3.17).
    let caps = json!({
        "general": {"positionEncodings": ["utf-16"]},
        "textDocument": {"completion": {"completionList": {"itemDefaults": ["commitCharacters", "editRange", "insertTextFormat", "data"]}}},
    });
    let init = c.initialize(caps, json!({}));
    assert_eq!(init["result"]["capabilities"]["textDocumentSync"]["change"], 2, "incremental sync: {init}");
    c
}

fn diagnostics_for(c: &mut Client, uri: &str, version: i64) -> Value {
    c.wait(|m| {
        m["method"] == "textDocument/publishDiagnostics"
            && m["params"]["uri"] == uri
            && m["params"]["version"] == version
    })
}

fn change(uri: &str, version: i64, (l0, c0): (u32, u32), (l1, c1): (u32, u32), text: &str) -> Value {
    json!({
        "textDocument": {"uri": uri, "version": version},
        "contentChanges": [{"range": {"start": {"line": l0, "character": c0}, "end": {"line": l1, "character": c1}}, "text": text}],
    })
}

/// Applies a ranged change and times it to its version's diagnostics.
fn edit(c: &mut Client, uri: &str, version: i64, start: (u32, u32), end: (u32, u32), text: &str) -> (Duration, Value) {
    let t = Instant::now();
    c.notify("textDocument/didChange", change(uri, version, start, end, text));
    let d = diagnostics_for(c, uri, version);
    (t.elapsed(), d)
}

fn timed(c: &mut Client, method: &str, params: Value) -> (Duration, Value) {
    let t = Instant::now();
    let r = c.request(method, params);
    let e = t.elapsed();
    assert!(r.get("error").is_none(), "{method}: {r}");
    (e, r)
}

struct Features {
    diagnostics: Samples,
    semantic_tokens: Samples,
    hover: Samples,
    completion: Samples,
}

impl Features {
    fn new() -> Features {
        Features {
            diagnostics: Samples::default(),
            semantic_tokens: Samples::default(),
            hover: Samples::default(),
            completion: Samples::default(),
        }
    }

    /// Semantic tokens of the document, hover at `ident`, completion at `cursor`.
    fn requests(&mut self, c: &mut Client, uri: &str, ident: (u32, u32), cursor: (u32, u32)) {
        let doc = json!({"uri": uri});
        let (t, r) = timed(c, "textDocument/semanticTokens/full", json!({"textDocument": doc}));
        assert!(r["result"]["data"].is_array(), "{r}");
        self.semantic_tokens.push(t);
        let pos = |(line, character): (u32, u32)| json!({"line": line, "character": character});
        let (t, _) = timed(c, "textDocument/hover", json!({"textDocument": doc, "position": pos(ident)}));
        self.hover.push(t);
        let (t, _) = timed(c, "textDocument/completion", json!({"textDocument": doc, "position": pos(cursor)}));
        self.completion.push(t);
    }

    fn json(&self) -> serde_json::Map<String, Value> {
        let mut m = serde_json::Map::new();
        for (k, s) in self.rows() {
            m.insert(k.to_string(), s.json());
        }
        m
    }

    fn rows(&self) -> [(&'static str, &Samples); 4] {
        [
            ("diagnostics", &self.diagnostics),
            ("semantic_tokens", &self.semantic_tokens),
            ("hover", &self.hover),
            ("completion", &self.completion),
        ]
    }
}

fn is_ident(ch: char) -> bool {
    ch.is_ascii_alphanumeric() || ch == '_'
}

/// 1. Types flame into an empty document one character at a time.
fn typing_flame(bin: &str, text: &str, plan: &Plan) -> Features {
    assert!(text.is_ascii() && !text.contains('\r'), "positions below assume ASCII and LF");
    let mut c = start(bin);
    let mut f = Features::new();
    c.open(FLAME_URI, "");
    diagnostics_for(&mut c, FLAME_URI, 0);
    let (mut line, mut col) = (0u32, 0u32);
    let mut ident = (0u32, 0u32);
    let mut prev = '\n';
    let mut last = Value::Null;
    let chars = text.len() / plan.flame_div;
    for (i, ch) in text.chars().take(chars).enumerate() {
        let version = i as i64 + 1;
        let (t, d) = edit(&mut c, FLAME_URI, version, (line, col), (line, col), &ch.to_string());
        f.diagnostics.push(t);
        last = d;
        if is_ident(ch) && !is_ident(prev) {
            ident = (line, col);
        }
        if ch == '\n' {
            (line, col) = (line + 1, 0);
        } else {
            col += ch.len_utf16() as u32;
        }
        prev = ch;
        if (i + 1) % plan.every == 0 {
            f.requests(&mut c, FLAME_URI, ident, (line, col));
        }
    }
    if chars == text.len() {
        // The replayed document is flame again: no diagnostics.
        let n = last["params"]["diagnostics"].as_array().map_or(usize::MAX, Vec::len);
        assert_eq!(n, 0, "flame replayed incrementally should be clean: {last}");
    }
    c.shutdown();
    f
}

/// 6\. Typing mid-file as a person does: about seven lines in the middle of
/// `text` deleted in one change (the text breaks: names undefined, syntax
/// errors), then retyped one character per change until it is whole again,
/// each timed to its diagnostics. Returns the samples, split by whether the
/// text had errors at that version.
fn retype_mid_file(bin: &str, uri: &str, text: &str, chars: usize) -> Value {
    let mut c = start(bin);
    c.open(uri, text);
    diagnostics_for(&mut c, uri, 0);
    let lines: Vec<&str> = text.lines().collect();
    let first = lines.len() / 2;
    // Whole lines from the middle, about `chars` characters.
    let mut last = first;
    let mut n = 0;
    while last < lines.len() && n < chars {
        n += lines[last].len() + 1;
        last += 1;
    }
    let gone: String = lines[first..last].iter().map(|l| format!("{l}\n")).collect();
    let (t, _) = edit(&mut c, uri, 1, (first as u32, 0), (last as u32, 0), "");
    let (mut broken, mut valid) = (Samples::default(), Samples::default());
    broken.push(t);
    let (mut line, mut col) = (first as u32, 0u32);
    for (i, ch) in gone.chars().enumerate() {
        let (t, d) = edit(&mut c, uri, i as i64 + 2, (line, col), (line, col), &ch.to_string());
        let errors = d["params"]["diagnostics"].as_array().is_some_and(|a| a.iter().any(|d| d["severity"] == 1));
        if errors { &mut broken } else { &mut valid }.push(t);
        if ch == '\n' {
            (line, col) = (line + 1, 0);
        } else {
            col += ch.len_utf16() as u32;
        }
    }
    c.shutdown();
    let mut all = Samples::default();
    all.0.extend(broken.0.iter().chain(&valid.0));
    json!({
        "lines": lines.len(),
        "retyped_characters": gone.chars().count(),
        "all": all.json(),
        "while_broken": broken.json(),
        "while_valid": valid.json(),
    })
}

/// Names declared at the top level of `text` (an identifier followed by `(`
/// outside braces and parentheses), comments skipped.
fn top_level_names(text: &str) -> HashSet<String> {
    let b = text.as_bytes();
    let (mut i, mut braces, mut parens) = (0, 0i32, 0i32);
    let mut last_ident: Option<String> = None;
    let mut names = HashSet::new();
    while i < b.len() {
        match b[i] {
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                i += 2;
                while i + 1 < b.len() && !(b[i] == b'*' && b[i + 1] == b'/') {
                    i += 1;
                }
                i += 2;
                continue;
            }
            c if c.is_ascii_alphabetic() || c == b'_' => {
                let s = i;
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                    i += 1;
                }
                last_ident = Some(text[s..i].to_string());
                continue;
            }
            b'(' => {
                if braces == 0 && parens == 0 {
                    names.extend(last_ident.take());
                }
                parens += 1;
            }
            b')' => parens -= 1,
            b'{' => braces += 1,
            b'}' => braces -= 1,
            c if c.is_ascii_whitespace() => {
                i += 1;
                continue;
            }
            _ => {}
        }
        last_ident = None;
        i += 1;
    }
    names
}

/// `text` with every identifier in `names` suffixed with `_{k}`.
fn rename(text: &str, names: &HashSet<String>, k: usize) -> String {
    let mut out = String::with_capacity(text.len() + 256);
    let b = text.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_alphabetic() || b[i] == b'_' {
            let s = i;
            while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                i += 1;
            }
            out.push_str(&text[s..i]);
            if names.contains(&text[s..i]) {
                out.push_str(&format!("_{k}"));
            }
        } else {
            let s = i;
            while i < b.len() && !(b[i].is_ascii_alphabetic() || b[i] == b'_') {
                i += 1;
            }
            out.push_str(&text[s..i]);
        }
    }
    out
}

/// About `lines` lines: the corpus shaders again and again, each copy's
/// top-level functions and shaders renamed apart.
fn library(corpus: &[String], lines: usize) -> (String, usize) {
    let named: Vec<(&String, HashSet<String>)> = corpus.iter().map(|t| (t, top_level_names(t))).collect();
    let mut s = String::new();
    let (mut k, mut n) = (0, 0);
    while n < lines {
        for (text, names) in &named {
            let copy = rename(text, names, k);
            n += copy.lines().count() + 1;
            s.push_str(&copy);
            s.push('\n');
        }
        k += 1;
    }
    (s, k)
}

/// A small deterministic generator (64-bit LCG, high bits).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self, n: usize) -> usize {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((self.0 >> 33) % n as u64) as usize
    }
}

struct Edit10k {
    f: Features,
    insert: Samples,
    delete: Samples,
    open_us: f64,
    front_end_us: f64,
    lower_cost_us: f64,
    surface_shaders: usize,
    open_loop: Value,
}

/// In-process median of the front end alone and of lowering + nv30 cost of
/// every surface shader (what publishing a clean file's limits adds).
fn in_process(lib: &str, runs: usize) -> (f64, f64, usize) {
    let (mut fe, mut lc, mut shaders) = (Vec::new(), Vec::new(), 0);
    let prof = rtsl_compiler::backend::cost::profile("nv30").expect("nv30 profile");
    let light = [rtsl_compiler::lower::LightBinding::default_light()];
    for _ in 0..runs {
        let t = Instant::now();
        let a = rtsl_compiler::analyze_str(lib);
        fe.push(t.elapsed());
        assert_eq!(a.errors(), 0, "the generated library checks: {:?}", a.diagnostics.first());
        let t = Instant::now();
        shaders = a.shaders(FnKind::SurfaceShader).len();
        for s in a.shaders(FnKind::SurfaceShader) {
            let p = a.lower_with(s, &light, None).expect("lowers");
            std::hint::black_box(rtsl_compiler::backend::cost::measure(&p, &prof, &a.sources));
        }
        lc.push(t.elapsed());
    }
    fe.sort();
    lc.sort();
    (Samples::us(fe[fe.len() / 2]), Samples::us(lc[lc.len() / 2]), shaders)
}

/// 2. Single-space edits on a 10 000-line document.
fn edit_10k(bin: &str, lib: &str, plan: &Plan) -> Edit10k {
    let lines: Vec<&str> = lib.lines().collect();
    let (front_end_us, lower_cost_us, surface_shaders) = in_process(lib, plan.front_end_runs);
    let mut c = start(bin);
    let t = Instant::now();
    c.open(LIB_URI, lib);
    diagnostics_for(&mut c, LIB_URI, 0);
    let open_us = Samples::us(t.elapsed());
    let mut f = Features::new();
    let (mut insert, mut delete) = (Samples::default(), Samples::default());
    let mut rng = Lcg(0x5eed_1234_abcd);
    let mut version = 0;
    let pairs = plan.edits_10k / 2;
    let every = (pairs / plan.requests_10k.max(1)).max(1);
    for k in 0..pairs {
        let line = rng.next(lines.len());
        let text = lines[line];
        let col = rng.next(text.len() + 1) as u32;
        let l = line as u32;
        version += 1;
        let (t, _) = edit(&mut c, LIB_URI, version, (l, col), (l, col), " ");
        insert.push(t);
        f.diagnostics.push(t);
        version += 1;
        let (t, d) = edit(&mut c, LIB_URI, version, (l, col), (l, col + 1), "");
        delete.push(t);
        f.diagnostics.push(t);
        assert_eq!(d["params"]["diagnostics"].as_array().map(Vec::len), Some(0), "restored: {d}");
        if k % every == 0 && f.hover.0.len() < plan.requests_10k {
            // Hover on the first identifier at or after the edit.
            let ident =
                text.bytes().skip(col as usize).position(|b| b.is_ascii_alphabetic()).map_or(col, |i| col + i as u32);
            f.requests(&mut c, LIB_URI, (l, ident), (l, col));
        }
    }
    let open_loop = open_loop(&mut c, &lines, version, plan.open_loop_keys);
    c.shutdown();
    Edit10k { f, insert, delete, open_us, front_end_us, lower_cost_us, surface_shaders, open_loop }
}

/// Ten characters a second typed into a comment at the end of the middle
/// line, sent on schedule whatever the server is doing: how many versions
/// it published (the rest were coalesced) and how far behind each was.
fn open_loop(c: &mut Client, lines: &[&str], from: i64, keys: usize) -> Value {
    const INTERVAL: Duration = Duration::from_millis(100);
    let line = lines.len() / 2;
    let col0 = lines[line].len() as u32;
    let typed: Vec<char> = " // typed at ten characters a second, on schedule".chars().cycle().take(keys).collect();
    let msgs: Vec<String> = typed
        .iter()
        .enumerate()
        .map(|(i, ch)| {
            let col = col0 + i as u32;
            let body = json!({"jsonrpc": "2.0", "method": "textDocument/didChange", "params": change(LIB_URI, from + 1 + i as i64, (line as u32, col), (line as u32, col), &ch.to_string())}).to_string();
            format!("Content-Length: {}\r\n\r\n{body}", body.len())
        })
        .collect();
    let mut stdin = c.child.stdin.take().expect("stdin");
    let t0 = Instant::now();
    let writer = std::thread::spawn(move || {
        for (i, m) in msgs.iter().enumerate() {
            let at = INTERVAL * i as u32;
            if let Some(wait) = at.checked_sub(t0.elapsed()) {
                std::thread::sleep(wait);
            }
            stdin.write_all(m.as_bytes()).and_then(|_| stdin.flush()).expect("write");
        }
        stdin
    });
    let last = from + keys as i64;
    let mut lags = Samples::default();
    let mut published = 0;
    let final_lag = loop {
        let d = c.diagnostics(LIB_URI);
        let v = d["params"]["version"].as_i64().unwrap_or(0);
        let sent = INTERVAL * (v - from - 1).max(0) as u32;
        let lag = t0.elapsed().saturating_sub(sent);
        published += 1;
        lags.push(lag);
        if v == last {
            break lag;
        }
    };
    c.child.stdin = Some(writer.join().expect("writer"));
    json!({
        "interval_ms": INTERVAL.as_millis() as u64,
        "keystrokes": keys,
        "versions_published": published,
        "lag": lags.json(),
        "last_keystroke_to_its_diagnostics_us": Samples::us(final_lag),
    })
}

fn status_mib(pid: u32, key: &str) -> f64 {
    let s = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    let kb = s
        .lines()
        .find_map(|l| l.strip_prefix(key).and_then(|r| r.trim_start_matches(':').split_whitespace().next()))
        .and_then(|n| n.parse::<f64>().ok())
        .unwrap_or(f64::NAN);
    (kb / 1024.0 * 10.0).round() / 10.0
}

/// 3. Many open documents: the server's memory once all are published.
fn open_many(bin: &str, corpus: &[String], files: usize) -> Value {
    let mut c = start(bin);
    let pid = c.child.id();
    let idle = status_mib(pid, "VmRSS");
    let t = Instant::now();
    let uris: Vec<String> = (0..files).map(|i| format!("file:///tmp/rtsl-bench/many/{i:03}.rtsl")).collect();
    for (i, uri) in uris.iter().enumerate() {
        c.open(uri, &corpus[i % corpus.len()]);
    }
    let mut seen = HashSet::new();
    while seen.len() < files {
        let d = c.wait(|m| m["method"] == "textDocument/publishDiagnostics");
        seen.insert(d["params"]["uri"].as_str().unwrap_or_default().to_string());
    }
    let seconds = t.elapsed().as_secs_f64();
    let (hwm, rss) = (status_mib(pid, "VmHWM"), status_mib(pid, "VmRSS"));
    c.shutdown();
    json!({
        "files": files,
        "vmhwm_mib": hwm,
        "vmrss_mib": rss,
        "vmrss_after_initialize_mib": idle,
        "seconds": (seconds * 1000.0).round() / 1000.0,
    })
}

/// 4. A fresh server: start and `initialize`, then open flame.
fn cold_open(bin: &str, flame: &str, runs: usize) -> Value {
    let (mut init, mut first) = (Samples::default(), Samples::default());
    for _ in 0..runs {
        let t = Instant::now();
        let mut c = start(bin);
        init.push(t.elapsed());
        let t = Instant::now();
        c.open(FLAME_URI, flame);
        let d = diagnostics_for(&mut c, FLAME_URI, 0);
        first.push(t.elapsed());
        assert_eq!(d["params"]["diagnostics"].as_array().map(Vec::len), Some(0), "{d}");
        c.shutdown();
    }
    json!({"start_and_initialize": init.json(), "open_to_first_diagnostics": first.json()})
}

/// 5\. A workspace of `files` shaders including one library, as a folder:
/// the background index's warm-up, then references to the library's
/// function (answered from the index), a hover sent right behind each, and
/// workspace symbols.
fn workspace_index(bin: &str, files: usize, runs: usize) -> Value {
    let dir = std::env::temp_dir().join(format!("rtsl-bench-ws-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("bench workspace");
    let lib = "float shade_k(float x) {\n    return x * 2;\n}\n";
    std::fs::write(dir.join("lib.rtsl"), lib).expect("write");
    for i in 0..files {
        let s = format!("#include \"lib.rtsl\"\nsurface shader float4 s{i}(float4 uv) {{\n    return {{shade_k(uv[0]), {i}, 0, 1}};\n}}\n");
        std::fs::write(dir.join(format!("s{i}.rtsl")), s).expect("write");
    }
    let root = format!("file://{}", dir.display());
    let lu = format!("{root}/lib.rtsl");
    let mut c = Client::start(bin);
    let t = Instant::now();
    c.send(json!({"jsonrpc": "2.0", "id": 0, "method": "initialize", "params": {"processId": null, "rootUri": root, "capabilities": {}}}));
    c.wait(|m| m["id"] == 0);
    c.notify("initialized", json!({}));
    c.open(&lu, lib);
    let refs = json!({"textDocument": {"uri": lu}, "position": {"line": 0, "character": 8}, "context": {"includeDeclaration": true}});
    let first = c.request("textDocument/references", refs.clone());
    let warm_up = t.elapsed();
    assert_eq!(first["result"].as_array().map(Vec::len), Some(files + 1), "{first}");
    let (mut references, mut hover_behind, mut symbols) = (Samples::default(), Samples::default(), Samples::default());
    let hover = json!({"textDocument": {"uri": lu}, "position": {"line": 0, "character": 8}});
    for _ in 0..runs {
        references.push(timed(&mut c, "textDocument/references", refs.clone()).0);
        let id = c.send_request("textDocument/references", refs.clone());
        hover_behind.push(timed(&mut c, "textDocument/hover", hover.clone()).0);
        c.wait(|m| m["id"] == id);
        symbols.push(timed(&mut c, "workspace/symbol", json!({"query": "s1"})).0);
    }
    c.shutdown();
    let _ = std::fs::remove_dir_all(&dir);
    json!({
        "files": files,
        "index_warm_up_to_first_references_us": Samples::us(warm_up),
        "references": references.json(),
        "hover_behind_references": hover_behind.json(),
        "workspace_symbols": symbols.json(),
    })
}

fn worst_p99(f: &Features) -> (f64, &'static str) {
    f.rows().iter().filter_map(|(k, s)| Some((s.json()["p99_us"].as_f64()?, *k))).fold((0.0, ""), |a, b| {
        if b.0 > a.0 {
            b
        } else {
            a
        }
    })
}

fn table(rows: &mut Vec<String>, section: &str, f: &Features) {
    for (k, s) in f.rows() {
        let j = s.json();
        let ms = |k: &str| j[k].as_f64().map_or("-".to_string(), |v| format!("{:.3}", v / 1000.0));
        rows.push(format!(
            "{section:<16} {k:<16} {:>6} {:>10} {:>10} {:>10} {:>10}",
            j["n"],
            ms("p50_us"),
            ms("p99_us"),
            ms("max_us"),
            ms("mean_us")
        ));
    }
}

fn main() {
    // Another build of the server (`RTSL_BENCH_BIN`), for comparing two
    // builds in one sitting: wall time on a shared machine drifts between runs.
    let bin_var = std::env::var("RTSL_BENCH_BIN").ok();
    let bin = bin_var.as_deref().unwrap_or(env!("CARGO_BIN_EXE_rtsl"));
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples");
    let corpus: Vec<String> =
        CORPUS.iter().map(|s| std::fs::read_to_string(root.join(format!("{s}.rtsl"))).expect("corpus file")).collect();
    let flame = corpus[3].clone();
    let plan = Plan::new();
    let t_all = Instant::now();

    let t = Instant::now();
    let cold = cold_open(bin, &flame, plan.cold_runs);
    let typing = typing_flame(bin, &flame, &plan);
    let t_flame = t.elapsed();

    let t = Instant::now();
    let (lib, copies) = library(&corpus, 10_000);
    let e = edit_10k(bin, &lib, &plan);
    let t_10k = t.elapsed();

    let t = Instant::now();
    let many = open_many(bin, &corpus, plan.files);
    let t_many = t.elapsed();

    let t = Instant::now();
    let ws = workspace_index(bin, plan.files, if plan.quick { 10 } else { 100 });
    let t_ws = t.elapsed();

    let t = Instant::now();
    let retype = if plan.quick { 30 } else { 300 };
    let (lib5k, _) = library(&corpus, 5_000);
    let mid = json!({
        "flame": retype_mid_file(bin, FLAME_URI, &flame, retype),
        "lines_5000": retype_mid_file(bin, LIB_URI, &lib5k, retype),
    });
    let t_mid = t.elapsed();

    let (flame_p99, flame_worst) = worst_p99(&typing);
    let (k10_p99, k10_worst) = worst_p99(&e.f);
    let hwm = many["vmhwm_mib"].as_f64().unwrap_or(f64::NAN);
    let mut edit = e.f.json();
    edit.insert("diagnostics_after_insert".into(), e.insert.json());
    edit.insert("diagnostics_after_delete".into(), e.delete.json());
    let out = json!({
        "schema": "rtsl.bench.lsp/1",
        "machine": {"cores": std::thread::available_parallelism().map_or(0, |n| n.get())},
        "quick": plan.quick,
        "typing_flame": Value::Object(typing.json()),
        "edit_10k_lines": {
            "lines": lib.lines().count(),
            "bytes": lib.len(),
            "corpus_copies": copies,
            "surface_shaders": e.surface_shaders,
            "open_to_first_diagnostics_us": e.open_us,
            "in_process_front_end_us": e.front_end_us,
            "in_process_lower_and_cost_all_surface_shaders_us": e.lower_cost_us,
            "latency": Value::Object(edit),
            "open_loop_typing": e.open_loop,
        },
        "open_1000_files": many,
        "workspace_index": ws,
        "retype_mid_file": mid,
        "open_flame_cold": cold,
        "aims": {
            "typing_flame_p99_under_2000_us": {"worst_p99_us": flame_p99, "of": flame_worst, "met": flame_p99 < 2000.0},
            "edit_10k_lines_p99_under_30000_us": {"worst_p99_us": k10_p99, "of": k10_worst, "met": k10_p99 < 30000.0},
            "open_1000_files_under_100_mib": {"vmhwm_mib": hwm, "met": hwm < 100.0},
            "retype_mid_flame_p99_under_2000_us": {
                "p99_us": mid["flame"]["all"]["p99_us"],
                "met": mid["flame"]["all"]["p99_us"].as_f64().is_some_and(|v| v < 2000.0),
            },
            "retype_mid_5000_lines_p99_under_16000_us": {
                "p99_us": mid["lines_5000"]["all"]["p99_us"],
                "met": mid["lines_5000"]["all"]["p99_us"].as_f64().is_some_and(|v| v < 16000.0),
            },
            "references_p99_under_50000_us": {
                "p99_us": ws["references"]["p99_us"],
                "met": ws["references"]["p99_us"].as_f64().is_some_and(|v| v < 50000.0),
            },
            "hover_behind_references_p99_under_10000_us": {
                "p99_us": ws["hover_behind_references"]["p99_us"],
                "met": ws["hover_behind_references"]["p99_us"].as_f64().is_some_and(|v| v < 10000.0),
            },
        },
        "seconds": {
            "flame": (t_flame.as_secs_f64() * 10.0).round() / 10.0,
            "edit_10k": (t_10k.as_secs_f64() * 10.0).round() / 10.0,
            "open_many": (t_many.as_secs_f64() * 10.0).round() / 10.0,
            "workspace_index": (t_ws.as_secs_f64() * 10.0).round() / 10.0,
            "retype_mid_file": (t_mid.as_secs_f64() * 10.0).round() / 10.0,
            "total": (t_all.elapsed().as_secs_f64() * 10.0).round() / 10.0,
        },
    });

    let mut rows = vec![format!(
        "{:<16} {:<16} {:>6} {:>10} {:>10} {:>10} {:>10}",
        "section", "measure", "n", "p50 ms", "p99 ms", "max ms", "mean ms"
    )];
    table(&mut rows, "typing flame", &typing);
    table(&mut rows, "edit 10k lines", &e.f);
    eprintln!("{}", rows.join("\n"));
    eprintln!(
        "10k lines: open {:.1} ms; in process front end {:.1} ms, lower + cost {:.1} ms; open loop {}",
        e.open_us / 1e3,
        e.front_end_us / 1e3,
        e.lower_cost_us / 1e3,
        out["edit_10k_lines"]["open_loop_typing"]
    );
    eprintln!("{} files open: {many}", plan.files);
    eprintln!("cold flame: {}", out["open_flame_cold"]);
    eprintln!("workspace index: {}", out["workspace_index"]);
    eprintln!("retyping mid-file: {}", out["retype_mid_file"]);
    println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
}
