//! The main loop. Messages are read into a queue and handled strictly in
//! order. A request whose `$/cancelRequest` is already queued behind it is
//! answered as cancelled without being run; diagnostics are published only
//! for the last of several queued changes to a document. Every handler runs
//! under `catch_unwind`, so a bug answers one request with an error instead
//! of killing the editor's server.

use std::cell::RefCell;
use std::collections::{HashMap, VecDeque};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::rc::Rc;

use lsp_server::{Connection, ErrorCode, Message, Notification, Request, RequestId, Response};
use lsp_types::notification::{
    Cancel, DidChangeConfiguration, DidChangeTextDocument, DidChangeWorkspaceFolders, DidCloseTextDocument,
    DidOpenTextDocument, Notification as _, PublishDiagnostics,
};
use lsp_types::request::{Request as _, WorkspaceConfiguration};
use lsp_types::{
    ConfigurationItem, ConfigurationParams, InitializeParams, PositionEncodingKind, PublishDiagnosticsParams,
    SemanticToken, Uri,
};
use serde_json::Value;

use crate::config::{GuardedLoader, Settings, Workspace};
use crate::convert::{self, Encoding};
use crate::documents::{Document, Documents};
use crate::features::Ctx;
use crate::snapshot::Snapshot;
use crate::{capabilities, handlers};

/// Analyses kept for reuse; others are dropped (and recomputed on demand),
/// which bounds memory with many open files.
const CACHE: usize = 8;

/// How long the client must be quiet before the limits are recomputed.
const QUIET: std::time::Duration = std::time::Duration::from_millis(40);

/// What the client said it supports, of what the server may ask of it.
#[derive(Default)]
pub struct Client {
    /// `workspace/configuration`.
    pub configuration: bool,
    /// `workspace/{diagnostic,semanticTokens,inlayHint,codeLens}/refresh`.
    pub refresh: Vec<&'static str>,
}

pub struct State {
    pub docs: Documents,
    pub client: Client,
    /// Ids of server-to-client requests; the configuration request in flight.
    next_request: std::cell::Cell<u64>,
    config_request: Option<RequestId>,
    pub ws: Workspace,
    pub enc: Encoding,
    /// The client pulls diagnostics (`textDocument/diagnostic`): don't push.
    pub pull: bool,
    cache: RefCell<VecDeque<(PathBuf, u64, Rc<Snapshot>)>>,
    /// Documents holding a syntax tree for incremental reparsing, latest first.
    treed: RefCell<VecDeque<PathBuf>>,
    /// The files each open document's last analysis read (itself included):
    /// a change to one of them changes that document's diagnostics.
    deps: RefCell<HashMap<PathBuf, Vec<PathBuf>>>,
    /// The limit problems last published per document (shader, diagnostic).
    limits: RefCell<HashMap<PathBuf, Vec<(String, lsp_types::Diagnostic)>>>,
    /// Documents whose limits are to be recomputed once the queue is empty.
    stale_limits: RefCell<Vec<PathBuf>>,
    /// The last semantic tokens sent per document, for deltas.
    pub tokens: RefCell<HashMap<PathBuf, (String, Vec<SemanticToken>)>>,
    pub next_result: std::cell::Cell<u64>,
    /// Bumped whenever recomputed limits differ from those shown: part of
    /// pulled diagnostics' result ids.
    pub limits_rev: std::cell::Cell<u64>,
}

impl State {
    fn new(ws: Workspace, enc: Encoding, pull: bool, client: Client) -> State {
        State {
            docs: Documents::default(),
            client,
            next_request: std::cell::Cell::new(1),
            config_request: None,
            ws,
            enc,
            pull,
            cache: RefCell::new(VecDeque::new()),
            treed: RefCell::new(VecDeque::new()),
            deps: RefCell::new(HashMap::new()),
            limits: RefCell::new(HashMap::new()),
            stale_limits: RefCell::new(Vec::new()),
            tokens: RefCell::new(HashMap::new()),
            next_result: std::cell::Cell::new(1),
            limits_rev: std::cell::Cell::new(0),
        }
    }

    /// Marks `path`'s limits for recomputing at the next quiet moment.
    pub fn mark_stale(&self, path: &Path) {
        let mut stale = self.stale_limits.borrow_mut();
        if !stale.iter().any(|p| p == path) {
            stale.push(path.to_path_buf());
        }
    }

    /// The limit problems last computed for `path`.
    pub fn last_limits(&self, path: &Path) -> Vec<(String, lsp_types::Diagnostic)> {
        self.limits.borrow().get(path).cloned().unwrap_or_default()
    }

    /// Sends a request to the client (its answer is not needed).
    fn ask(&self, conn: &Connection, method: &str, params: serde_json::Value) -> RequestId {
        let n = self.next_request.get();
        self.next_request.set(n + 1);
        let id = RequestId::from(format!("rtsl/{n}"));
        let _ = conn.sender.send(Message::Request(Request::new(id.clone(), method.to_string(), params)));
        id
    }

    /// Asks the client to pull again what it shows (diagnostics when
    /// pulled, tokens, hints, lenses), where it said it can.
    fn refresh_views(&self, conn: &Connection) {
        for m in &self.client.refresh {
            self.ask(conn, m, serde_json::Value::Null);
        }
    }

    pub fn result_id(&self) -> String {
        let n = self.next_result.get();
        self.next_result.set(n + 1);
        n.to_string()
    }

    /// Analyses `text` as if it were the document at `path`.
    pub fn analyse_text(&self, path: &Path, text: String) -> Snapshot {
        self.analyse_reusing(path, text, None).0
    }

    fn analyse_reusing(
        &self,
        path: &Path,
        text: String,
        old: Option<&tree_sitter::Tree>,
    ) -> (Snapshot, Option<tree_sitter::Tree>) {
        let config = self.ws.resolve(path);
        let loader = GuardedLoader { docs: &self.docs, ws: &self.ws, root: path };
        Snapshot::new(path, text, &loader, config, old)
    }

    /// The current analysis of an open document (cached per generation).
    pub fn snapshot(&self, path: &Path) -> Option<Rc<Snapshot>> {
        let gen = self.docs.generation;
        let mut cache = self.cache.borrow_mut();
        if let Some(i) = cache.iter().position(|(p, g, _)| p == path && *g == gen) {
            let hit = cache.remove(i)?;
            let s = hit.2.clone();
            cache.push_front(hit);
            return Some(s);
        }
        let doc = self.docs.get(path)?;
        drop(cache);
        let old = doc.tree.borrow_mut().take();
        let (s, tree) = self.analyse_reusing(path, doc.text.clone(), old.as_ref());
        *doc.tree.borrow_mut() = tree;
        // Only the documents analysed last keep their trees (memory).
        let mut treed = self.treed.borrow_mut();
        treed.retain(|p| p != path);
        treed.push_front(path.to_path_buf());
        let keep = CACHE.min(treed.len());
        for p in treed.split_off(keep) {
            if let Some(d) = self.docs.get(&p) {
                *d.tree.borrow_mut() = None;
            }
        }
        drop(treed);
        let s = Rc::new(s);
        let mut files: Vec<PathBuf> = s.a.sources.files().map(|(_, f)| f.path.clone()).collect();
        // An include not found may be a buffer opened later: depend on "any file".
        if s.a.diagnostics.iter().any(|d| d.code == rtsl_compiler::Code::IncludeNotFound) {
            files.push(PathBuf::new());
        }
        self.deps.borrow_mut().insert(path.to_path_buf(), files);
        let mut cache = self.cache.borrow_mut();
        cache.retain(|(p, g, _)| p != path && *g == gen);
        cache.push_front((path.to_path_buf(), gen, s.clone()));
        cache.truncate(CACHE);
        Some(s)
    }

    /// The snapshot of `uri` with a context to run features in.
    pub fn with<T>(&self, uri: &Uri, f: impl FnOnce(&Ctx) -> T) -> Option<T> {
        let s = self.snapshot(&convert::path(uri))?;
        let doc = convert::path(uri);
        let readable = |p: &Path| self.ws.readable(&doc, p);
        Some(f(&Ctx::new(&s, self.enc, uri, &readable)))
    }

    /// Files of the workspace folders and open documents (for workspace-wide
    /// symbols, references and rename), bounded in number and depth.
    pub fn workspace_files(&self) -> Vec<PathBuf> {
        const MAX_FILES: usize = 2000;
        let mut out: Vec<PathBuf> = self.docs.iter().map(|(p, _)| p.clone()).collect();
        let mut stack: Vec<(PathBuf, usize)> = self.ws.folders.iter().map(|f| (f.clone(), 0)).collect();
        while let Some((dir, depth)) = stack.pop() {
            let Ok(entries) = std::fs::read_dir(&dir) else { continue };
            for e in entries.flatten() {
                let path = e.path();
                let name = e.file_name().to_string_lossy().into_owned();
                if name.starts_with('.') || name == "target" || name == "node_modules" {
                    continue;
                }
                match e.file_type() {
                    Ok(t) if t.is_dir() && depth < 16 => stack.push((path, depth + 1)),
                    Ok(t) if t.is_file() && path.extension().is_some_and(|x| x == "rtsl") && !out.contains(&path) => {
                        out.push(path)
                    }
                    _ => {}
                }
                if out.len() >= MAX_FILES {
                    return out;
                }
            }
        }
        out
    }

    /// An analysis of a workspace file: the open document's, else the disk's.
    pub fn analyse_file(&self, path: &Path) -> Option<Rc<Snapshot>> {
        if self.docs.get(path).is_some() {
            return self.snapshot(path);
        }
        if !self.ws.readable(path, path) {
            return None;
        }
        let text = std::fs::read_to_string(path).ok()?;
        Some(Rc::new(self.analyse_text(path, text)))
    }
}

fn send_notification<P: serde::Serialize>(conn: &Connection, method: &str, params: P) {
    let _ = conn.sender.send(Message::Notification(Notification::new(method.to_string(), params)));
}

fn send_diagnostics(conn: &Connection, uri: Uri, version: i32, diagnostics: Vec<lsp_types::Diagnostic>) {
    let params = PublishDiagnosticsParams { uri, diagnostics, version: Some(version) };
    send_notification(conn, PublishDiagnostics::METHOD, params);
}

/// Publishes a document's diagnostics at once, with its earlier limit
/// problems carried over; the limits themselves (which lower and cost every
/// shader) are recomputed when the server is idle, see [`refresh_limits`].
fn publish(conn: &Connection, state: &State, path: &Path) {
    if state.pull {
        return;
    }
    let Some(doc) = state.docs.get(path) else { return };
    let (uri, version) = (doc.uri.clone(), doc.version);
    let old = state.last_limits(path);
    let diagnostics = state
        .with(&uri, |cx| {
            let mut d = crate::diagnostics::analysis(cx);
            d.extend(crate::diagnostics::reanchor(cx, &old));
            d
        })
        .unwrap_or_default();
    send_diagnostics(conn, uri, version, diagnostics);
    state.mark_stale(path);
}

/// Recomputes the limit problems of documents changed since, publishing
/// again where they differ from what was published. Stops as soon as a
/// message arrives (the rest is done at the next idle moment).
fn refresh_limits(conn: &Connection, state: &State, interrupted: &mut dyn FnMut() -> bool) {
    loop {
        let Some(path) = state.stale_limits.borrow().first().cloned() else { return };
        // Off the list first: a failure below must not repeat at every quiet moment.
        state.stale_limits.borrow_mut().retain(|p| *p != path);
        let Some(doc) = state.docs.get(&path) else { continue };
        let (uri, version) = (doc.uri.clone(), doc.version);
        let old = state.last_limits(&path);
        let found = state.with(&uri, |cx| {
            let new = crate::diagnostics::limits(cx, interrupted)?;
            let published = crate::diagnostics::reanchor(cx, &old);
            let mut all = crate::diagnostics::analysis(cx);
            all.extend(new.iter().map(|(_, d)| d.clone()));
            Some((published, new, all))
        });
        let Some(found) = found else { continue };
        let Some((published, new, all)) = found else {
            // Interrupted: the rest at the next quiet moment.
            state.stale_limits.borrow_mut().insert(0, path);
            return;
        };
        let now: Vec<lsp_types::Diagnostic> = new.iter().map(|(_, d)| d.clone()).collect();
        state.limits.borrow_mut().insert(path.clone(), new);
        if now != published {
            state.limits_rev.set(state.limits_rev.get() + 1);
            if state.pull {
                if state.client.refresh.contains(&"workspace/diagnostic/refresh") {
                    state.ask(conn, "workspace/diagnostic/refresh", serde_json::Value::Null);
                }
            } else {
                send_diagnostics(conn, uri, version, all);
            }
        }
    }
}

/// Publishes for the open documents (other than `changed`) whose last
/// analysis read `changed`.
/// `opened`: the file was just opened, so documents that could not find an
/// include may find it now.
fn publish_dependents(conn: &Connection, state: &State, changed: &Path, opened: bool) {
    let dependents: Vec<PathBuf> = state
        .deps
        .borrow()
        .iter()
        .filter(|(d, files)| {
            d.as_path() != changed && files.iter().any(|f| f == changed || (opened && f.as_os_str().is_empty()))
        })
        .map(|(d, _)| d.clone())
        .collect();
    if !dependents.is_empty() {
        state.refresh_views(conn);
    }
    for d in dependents {
        publish(conn, state, &d);
    }
}

fn publish_all(conn: &Connection, state: &State) {
    let paths: Vec<PathBuf> = state.docs.iter().map(|(p, _)| p.clone()).collect();
    for p in paths {
        publish(conn, state, &p);
    }
}

/// Whether `m` is a `$/cancelRequest` for request `id`.
fn cancels(m: &Message, id: &RequestId) -> bool {
    let Message::Notification(n) = m else { return false };
    if n.method != Cancel::METHOD {
        return false;
    }
    match serde_json::from_value::<lsp_types::CancelParams>(n.params.clone()).map(|p| p.id) {
        Ok(lsp_types::NumberOrString::Number(x)) => RequestId::from(x) == *id,
        Ok(lsp_types::NumberOrString::String(x)) => RequestId::from(x) == *id,
        Err(_) => false,
    }
}

/// Whether a later queued message changes or closes the same document.
fn superseded(queue: &VecDeque<Message>, uri: &Uri) -> bool {
    queue.iter().any(|m| match m {
        Message::Notification(n)
            if n.method == DidChangeTextDocument::METHOD || n.method == DidCloseTextDocument::METHOD =>
        {
            n.params.pointer("/textDocument/uri").and_then(Value::as_str) == Some(uri.as_str())
        }
        _ => false,
    })
}

fn notification(conn: &Connection, state: &mut State, n: Notification, queue: &mut VecDeque<Message>) {
    match n.method.as_str() {
        DidOpenTextDocument::METHOD => {
            if let Ok(p) = serde_json::from_value::<lsp_types::DidOpenTextDocumentParams>(n.params) {
                let path = convert::path(&p.text_document.uri);
                let d = p.text_document;
                state.docs.open(path.clone(), Document::new(d.uri, d.text, d.version));
                publish(conn, state, &path);
                publish_dependents(conn, state, &path, true);
            }
        }
        DidChangeTextDocument::METHOD => {
            if let Ok(p) = serde_json::from_value::<lsp_types::DidChangeTextDocumentParams>(n.params) {
                let path = convert::path(&p.text_document.uri);
                state.docs.change(&path, p.text_document.version, p.content_changes, state.enc);
                if !superseded(queue, &p.text_document.uri) {
                    publish(conn, state, &path);
                    publish_dependents(conn, state, &path, false);
                }
            }
        }
        DidCloseTextDocument::METHOD => {
            if let Ok(p) = serde_json::from_value::<lsp_types::DidCloseTextDocumentParams>(n.params) {
                let path = convert::path(&p.text_document.uri);
                state.docs.close(&path);
                state.tokens.borrow_mut().remove(&path);
                state.deps.borrow_mut().remove(&path);
                state.limits.borrow_mut().remove(&path);
                // Includers now read the file from disk.
                publish_dependents(conn, state, &path, false);
                if !state.pull {
                    let params =
                        PublishDiagnosticsParams { uri: p.text_document.uri, diagnostics: Vec::new(), version: None };
                    send_notification(conn, PublishDiagnostics::METHOD, params);
                }
            }
        }
        DidChangeConfiguration::METHOD => {
            let p: Option<lsp_types::DidChangeConfigurationParams> = serde_json::from_value(n.params).ok();
            match p.and_then(|p| Settings::from_json(&p.settings)) {
                Some(s) => apply_settings(conn, state, s),
                // Settings not in the notification: ask for them.
                None => request_configuration(conn, state),
            }
        }
        DidChangeWorkspaceFolders::METHOD => {
            if let Ok(p) = serde_json::from_value::<lsp_types::DidChangeWorkspaceFoldersParams>(n.params) {
                let removed: Vec<PathBuf> = p.event.removed.iter().map(|f| convert::path(&f.uri)).collect();
                state.ws.folders.retain(|f| !removed.contains(f));
                state.ws.folders.extend(p.event.added.iter().map(|f| convert::path(&f.uri)));
                state.docs.generation += 1;
                state.limits.borrow_mut().clear();
                publish_all(conn, state);
                state.refresh_views(conn);
            }
        }
        // Files changed on disk (headers, `rtsl.toml`): everything may differ.
        "workspace/didChangeWatchedFiles" => {
            state.docs.generation += 1;
            state.limits.borrow_mut().clear();
            publish_all(conn, state);
            state.refresh_views(conn);
        }
        // A cancellation after its request: that request was answered
        // already (one still queued is answered as cancelled when reached).
        Cancel::METHOD => {}
        _ => {}
    }
}

fn apply_settings(conn: &Connection, state: &mut State, s: Settings) {
    if s != state.ws.settings {
        state.ws.settings = s;
        state.docs.generation += 1;
        // Limits of another profile or binding are not carried over.
        state.limits.borrow_mut().clear();
        publish_all(conn, state);
        state.refresh_views(conn);
    }
}

/// Asks the client for the `rtsl` settings (if it can answer); only the
/// answer to the latest such request is applied.
fn request_configuration(conn: &Connection, state: &mut State) {
    if !state.client.configuration {
        return;
    }
    let params =
        ConfigurationParams { items: vec![ConfigurationItem { scope_uri: None, section: Some("rtsl".to_string()) }] };
    let id = state.ask(conn, WorkspaceConfiguration::METHOD, serde_json::to_value(params).unwrap_or_default());
    state.config_request = Some(id);
}

/// The response to `req` from `handler`; a panic in it is an
/// `InternalError` answer naming the method, and the server goes on.
fn answer(req: &Request, handler: impl FnOnce() -> handlers::Reply) -> Response {
    let result = catch_unwind(AssertUnwindSafe(handler))
        .unwrap_or_else(|_| Err((ErrorCode::InternalError, format!("the server failed on `{}`", req.method))));
    match result {
        Ok(v) => Response::new_ok(req.id.clone(), v),
        Err((code, msg)) => Response::new_err(req.id.clone(), code as i32, msg),
    }
}

/// Serves on standard input and output until the client shuts down.
pub fn run_stdio() -> Result<(), String> {
    let (conn, io) = Connection::stdio();
    serve(&conn)?;
    // The IO threads end once the connection (and its sender) is gone.
    drop(conn);
    io.join().map_err(|e| e.to_string())
}

/// Runs the server on a connection (stdio, or in memory in tests).
pub fn serve(conn: &Connection) -> Result<(), String> {
    let (id, params) = conn.initialize_start().map_err(|e| e.to_string())?;
    let init: InitializeParams = serde_json::from_value(params).unwrap_or_default();
    let caps = &init.capabilities;
    let utf8 = caps
        .general
        .as_ref()
        .and_then(|g| g.position_encodings.as_ref())
        .is_some_and(|e| e.contains(&PositionEncodingKind::UTF8));
    let enc = if utf8 { Encoding::Utf8 } else { Encoding::Utf16 };
    let pull = caps.text_document.as_ref().is_some_and(|t| t.diagnostic.is_some());
    let ws_caps = caps.workspace.as_ref();
    let mut client =
        Client { configuration: ws_caps.and_then(|w| w.configuration).unwrap_or(false), refresh: Vec::new() };
    let supported = [
        ("workspace/diagnostic/refresh", ws_caps.and_then(|w| w.diagnostic.as_ref()).and_then(|d| d.refresh_support)),
        (
            "workspace/semanticTokens/refresh",
            ws_caps.and_then(|w| w.semantic_tokens.as_ref()).and_then(|d| d.refresh_support),
        ),
        ("workspace/inlayHint/refresh", ws_caps.and_then(|w| w.inlay_hint.as_ref()).and_then(|d| d.refresh_support)),
        ("workspace/codeLens/refresh", ws_caps.and_then(|w| w.code_lens.as_ref()).and_then(|d| d.refresh_support)),
    ];
    client.refresh = supported.into_iter().filter(|(_, s)| *s == Some(true)).map(|(m, _)| m).collect();
    let watch =
        ws_caps.and_then(|w| w.did_change_watched_files.as_ref()).and_then(|d| d.dynamic_registration).unwrap_or(false);
    #[allow(deprecated)] // `root_uri`: clients without workspace folders still send it.
    let mut folders: Vec<PathBuf> = init.workspace_folders.iter().flatten().map(|f| convert::path(&f.uri)).collect();
    #[allow(deprecated)]
    if folders.is_empty() {
        folders.extend(init.root_uri.as_ref().map(convert::path));
    }
    let settings = init.initialization_options.as_ref().and_then(Settings::from_json).unwrap_or_default();
    let result = serde_json::json!({
        "capabilities": capabilities::server(enc, pull),
        "serverInfo": {"name": "rtsl", "version": env!("CARGO_PKG_VERSION")},
    });
    conn.initialize_finish(id, result).map_err(|e| e.to_string())?;
    let mut state = State::new(Workspace { folders, settings }, enc, pull, client);
    request_configuration(conn, &mut state);
    if watch {
        // Headers and project files changed outside the editor.
        let registration = serde_json::json!({"registrations": [{
            "id": "rtsl-files",
            "method": "workspace/didChangeWatchedFiles",
            "registerOptions": {"watchers": [{"globPattern": "**/*.rtsl"}, {"globPattern": "**/rtsl.toml"}]},
        }]});
        state.ask(conn, "client/registerCapability", registration);
    }
    // lsp-server hands messages over one at a time (a rendezvous channel):
    // a thread drains it into an unbounded one, so that what the client has
    // sent is seen at once (changes superseded, requests cancelled).
    let (tx, rx) = std::sync::mpsc::channel();
    let incoming = conn.receiver.clone();
    std::thread::spawn(move || {
        for m in incoming {
            if tx.send(m).is_err() {
                break;
            }
        }
    });
    let mut queue: VecDeque<Message> = VecDeque::new();
    let mut shut_down = false;
    loop {
        queue.extend(rx.try_iter());
        // Limits are recomputed once the client has been quiet for a moment
        // (not between two keystrokes), and give way to any message.
        if queue.is_empty() && !state.stale_limits.borrow().is_empty() {
            match rx.recv_timeout(QUIET) {
                Ok(m) => queue.push_back(m),
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                    let mut interrupted = || {
                        queue.extend(rx.try_iter());
                        !queue.is_empty()
                    };
                    let _ = catch_unwind(AssertUnwindSafe(|| refresh_limits(conn, &state, &mut interrupted)));
                }
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => return Ok(()),
            }
        }
        if queue.is_empty() {
            match rx.recv() {
                Ok(m) => queue.push_back(m),
                Err(_) => return Ok(()),
            }
        }
        queue.extend(rx.try_iter());
        let Some(msg) = queue.pop_front() else { continue };
        match msg {
            Message::Request(req) => {
                if shut_down {
                    let resp = Response::new_err(req.id, ErrorCode::InvalidRequest as i32, "shut down".to_string());
                    let _ = conn.sender.send(Message::Response(resp));
                    continue;
                }
                if req.method == "shutdown" {
                    shut_down = true;
                    let _ = conn.sender.send(Message::Response(Response::new_ok(req.id, ())));
                    continue;
                }
                if let Some(i) = queue.iter().position(|m| cancels(m, &req.id)) {
                    queue.remove(i);
                    let resp = Response::new_err(req.id, ErrorCode::RequestCanceled as i32, "cancelled".to_string());
                    let _ = conn.sender.send(Message::Response(resp));
                    continue;
                }
                let resp = answer(&req, || handlers::request(&state, &req));
                let _ = conn.sender.send(Message::Response(resp));
            }
            Message::Notification(n) if n.method == "exit" => {
                return if shut_down { Ok(()) } else { Err("exit before shutdown".to_string()) };
            }
            Message::Notification(n) => {
                let _ = catch_unwind(AssertUnwindSafe(|| notification(conn, &mut state, n, &mut queue)));
            }
            Message::Response(r) => {
                if state.config_request.as_ref() == Some(&r.id) {
                    state.config_request = None;
                    let first = r.response_result.as_ref().ok().and_then(|v| v.get(0)).cloned();
                    if let Some(s) = first.as_ref().and_then(Settings::from_json) {
                        let _ = catch_unwind(AssertUnwindSafe(|| apply_settings(conn, &mut state, s)));
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panicking_handler_is_an_error_answer() {
        let req = Request::new(RequestId::from(7), "textDocument/hover".to_string(), serde_json::Value::Null);
        let r = answer(&req, || panic!("a bug"));
        let e = r.response_result.unwrap_err();
        assert_eq!(e.code, ErrorCode::InternalError as i32);
        assert!(e.message.contains("textDocument/hover"));
        let ok = answer(&req, || Ok(serde_json::json!(1)));
        assert_eq!(ok.response_result.unwrap(), serde_json::json!(1));
    }
}
