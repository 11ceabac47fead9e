//! The main loop. Messages are read into a queue and handled strictly in
//! order. A request whose `$/cancelRequest` is already queued behind it is
//! answered as cancelled without being run; diagnostics are published only
//! for the last of several queued changes to a document. Every handler runs
//! under `catch_unwind`, so a bug answers one request with an error instead
//! of killing the editor's server.

use std::collections::VecDeque;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use lsp_server::{Connection, ErrorCode, Message, Notification, Request, RequestId, Response};
use lsp_types::notification::{
    Cancel, DidChangeConfiguration, DidChangeTextDocument, DidChangeWorkspaceFolders, DidCloseTextDocument,
    DidOpenTextDocument, Notification as _, PublishDiagnostics,
};
use lsp_types::request::{Request as _, WorkspaceConfiguration};
use lsp_types::{
    ConfigurationItem, ConfigurationParams, InitializeParams, PositionEncodingKind, PublishDiagnosticsParams, Uri,
};
use serde_json::Value;

use std::sync::Arc;

use crate::config::{Settings, Workspace};
use crate::convert::{self, Encoding};
use crate::documents::Document;
use crate::frames::Frames;
use crate::index::{self, Indexer};
use crate::publish::{publish, publish_all, publish_dependents, refresh_limits, send_notification};
use crate::state::{Client, State};
use crate::worker::{self, Worker};
use crate::{capabilities, handlers};

/// Requests answered from the workspace index, which wait until it is
/// current (other requests are answered meanwhile).
const NEEDS_INDEX: &[&str] = &["textDocument/references", "textDocument/rename", "workspace/symbol"];

/// How long the client must be quiet before the limits are recomputed.
const QUIET: std::time::Duration = std::time::Duration::from_millis(40);

/// Whether `m` is a `$/cancelRequest` for request `id`.
fn cancels(m: &Message, id: &RequestId) -> bool {
    cancelled_id(m).as_ref() == Some(id)
}

/// The request a `$/cancelRequest` names (ids as the transport reads them,
/// so one outside i32 matches too).
fn cancelled_id(m: &Message) -> Option<RequestId> {
    let Message::Notification(n) = m else { return None };
    if n.method != Cancel::METHOD {
        return None;
    }
    crate::transport::id_from_json(n.params.get("id")?)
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
                state.index.buffer(&path, Some(&d.text));
                state.previews.buffer(&path, d.version, Some(&d.text));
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
                    state.index.buffer(&path, state.docs.get(&path).map(|d| d.text.as_str()));
                    if let Some(d) = state.docs.get(&path) {
                        state.previews.buffer(&path, d.version, Some(&d.text));
                    }
                    publish(conn, state, &path);
                    publish_dependents(conn, state, &path, false);
                }
            }
        }
        DidCloseTextDocument::METHOD => {
            if let Ok(p) = serde_json::from_value::<lsp_types::DidCloseTextDocumentParams>(n.params) {
                let path = convert::path(&p.text_document.uri);
                let closed = state.docs.close(&path);
                state.index.buffer(&path, None);
                state.previews.buffer(&path, closed.map_or(0, |d| d.version), None);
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
        // The editor's active shader (sent by the extension): a preview
        // window of a bare shader follows it.
        "rtsl/activeDocument" => {
            if let Ok(d) = serde_json::from_value::<lsp_types::TextDocumentIdentifier>(n.params) {
                state.previews.follow(&convert::path(&d.uri));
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
                state.index.rescan(&state.ws);
                state.docs.generation += 1;
                state.limits.borrow_mut().clear();
                publish_all(conn, state);
                state.refresh_views(conn);
            }
        }
        // Files changed on disk (headers, `rtsl.toml`): everything may differ.
        "workspace/didChangeWatchedFiles" => {
            state.index.rescan(&state.ws);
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
        state.index.rescan(&state.ws);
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
    worker::respond(req.id.clone(), &req.method, handler)
}

/// Answers `req`: on the worker thread for references (over the index),
/// here for everything else.
fn dispatch(conn: &Connection, state: &State, worker: &Worker, frames: Option<&Arc<dyn Frames>>, req: &Request) {
    if req.method == crate::frames::METHOD {
        frame(conn, state, frames, req);
        return;
    }
    if req.method == "workspace/executeCommand" {
        let mut message = None;
        let resp = answer(req, || {
            let (reply, m) = handlers::execute_command(state, req);
            message = m;
            reply
        });
        if let Some(m) = message {
            let params = lsp_types::ShowMessageParams { typ: lsp_types::MessageType::INFO, message: m };
            send_notification(conn, "window/showMessage", params);
        }
        let _ = conn.sender.send(Message::Response(resp));
        return;
    }
    if req.method == "textDocument/references" {
        match catch_unwind(AssertUnwindSafe(|| handlers::references_job(state, req))) {
            Ok(Ok(job)) => return worker.run(req.id.clone(), &req.method, job),
            Ok(Err(e)) => {
                let _ = conn.sender.send(Message::Response(answer(req, || Err(e))));
                return;
            }
            Err(_) => {}
        }
    }
    let resp = answer(req, || handlers::request(state, req));
    let _ = conn.sender.send(Message::Response(resp));
}

/// `rtsl/frame` on a thread of its own, with the open documents' text.
fn frame(conn: &Connection, state: &State, frames: Option<&Arc<dyn Frames>>, req: &Request) {
    let Some(frames) = frames.cloned() else {
        let resp = answer(req, || Err((ErrorCode::MethodNotFound, "this server renders no frames".to_string())));
        let _ = conn.sender.send(Message::Response(resp));
        return;
    };
    let buffers = state.docs.iter().map(|(p, d)| (p.clone(), d.version, d.text.clone())).collect();
    let (params, id, method, sender) = (req.params.clone(), req.id.clone(), req.method.clone(), conn.sender.clone());
    std::thread::spawn(move || {
        let resp = worker::respond(id, &method, || {
            let r = crate::frames::request(params, buffers).map_err(|e| (ErrorCode::InvalidParams, e))?;
            frames.frame(r).map_err(|e| (ErrorCode::RequestFailed, e))
        });
        let _ = sender.send(Message::Response(resp));
    });
}

/// Serves on standard input and output until the client shuts down.
pub fn run_stdio() -> Result<(), String> {
    run_stdio_with(None)
}

/// [`run_stdio`], answering `rtsl/frame` with `frames`.
pub fn run_stdio_with(frames: Option<Arc<dyn Frames>>) -> Result<(), String> {
    let (conn, io) = crate::transport::stdio();
    let served = serve_with(&conn, frames);
    // The writer ends once the connection (and its sender) is gone.
    drop(conn);
    io.join().map_err(|e| e.to_string())?;
    served
}

/// Waits for `initialize`: other requests are answered
/// `ServerNotInitialized`, other notifications dropped; `exit` (or the end
/// of the input) ends the server.
fn initialize_request(conn: &Connection) -> Result<(RequestId, Value), String> {
    for m in &conn.receiver {
        match m {
            Message::Request(r) if r.method == "initialize" => return Ok((r.id, r.params)),
            Message::Request(r) => {
                let code = ErrorCode::ServerNotInitialized as i32;
                let resp = Response::new_err(r.id, code, format!("`{}` before `initialize`", r.method));
                let _ = conn.sender.send(Message::Response(resp));
            }
            Message::Notification(n) if n.method == "exit" => return Err("exit before initialize".into()),
            _ => {}
        }
    }
    Err("the client went away before initialize".into())
}

/// Runs the server on a connection (stdio, or in memory in tests).
pub fn serve(conn: &Connection) -> Result<(), String> {
    serve_with(conn, None)
}

/// [`serve`], answering `rtsl/frame` with `frames` (else an error).
pub fn serve_with(conn: &Connection, frames: Option<Arc<dyn Frames>>) -> Result<(), String> {
    let (id, params) = initialize_request(conn)?;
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
    let completion = caps.text_document.as_ref().and_then(|t| t.completion.as_ref());
    let snippets = completion.and_then(|c| c.completion_item.as_ref()).and_then(|i| i.snippet_support).unwrap_or(false);
    let edit_range_default = completion
        .and_then(|c| c.completion_list.as_ref())
        .and_then(|l| l.item_defaults.as_ref())
        .is_some_and(|d| d.iter().any(|x| x == "editRange"));
    let mut client = Client {
        configuration: ws_caps.and_then(|w| w.configuration).unwrap_or(false),
        refresh: Vec::new(),
        snippets,
        edit_range_default,
    };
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
        "capabilities": capabilities::server(enc, pull, frames.is_some()),
        "serverInfo": {"name": "rtsl", "version": env!("CARGO_PKG_VERSION")},
    });
    // `initialized` is not waited for: the main loop ignores it, and a
    // client that sends something else first is served all the same.
    let _ = conn.sender.send(Message::Response(Response::new_ok(id, result)));
    // Everything the client sends, and the index thread's wake-ups, arrive
    // on one channel (see below).
    let (tx, rx) = std::sync::mpsc::channel();
    let progress = caps.window.as_ref().and_then(|w| w.work_done_progress).unwrap_or(false);
    let indexer = Indexer::start(enc, tx.clone(), progress.then(|| conn.sender.clone()));
    let mut state = State::new(Workspace::new(folders, settings), enc, pull, client, indexer);
    state.frames = frames.clone();
    state.index.rescan(&state.ws);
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
    // A thread forwards the connection into that channel, where the index
    // thread's wake-ups arrive too; the main loop drains it at once (changes
    // superseded, requests cancelled).
    let incoming = conn.receiver.clone();
    std::thread::spawn(move || {
        for m in incoming {
            if tx.send(m).is_err() {
                break;
            }
        }
    });
    let worker = Worker::start(conn.sender.clone());
    let mut queue: VecDeque<Message> = VecDeque::new();
    // Requests waiting for the workspace index to be current.
    let mut pending: Vec<Request> = Vec::new();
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
                    let _ = conn.sender.send(Message::Response(worker::cancelled(req.id)));
                    continue;
                }
                if NEEDS_INDEX.contains(&req.method.as_str()) && !state.index.is_current() {
                    pending.push(req);
                    continue;
                }
                dispatch(conn, &state, &worker, frames.as_ref(), &req);
            }
            Message::Notification(n) if n.method == "exit" => {
                return if shut_down { Ok(()) } else { Err("exit before shutdown".to_string()) };
            }
            // The index caught up: answer what waited for it.
            Message::Notification(n) if n.method == index::INDEXED => {
                if state.index.is_current() {
                    for req in std::mem::take(&mut pending) {
                        dispatch(conn, &state, &worker, frames.as_ref(), &req);
                    }
                }
            }
            // A request waiting for the index is answered here; one on the
            // worker's queue is dropped there (one already answered: nothing).
            Message::Notification(n) if n.method == Cancel::METHOD => {
                let Some(id) = cancelled_id(&Message::Notification(n)) else { continue };
                match pending.iter().position(|r| r.id == id) {
                    Some(i) => {
                        let _ = conn.sender.send(Message::Response(worker::cancelled(pending.remove(i).id)));
                    }
                    None => worker.cancel(id),
                }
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
