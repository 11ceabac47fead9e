//! Publishing diagnostics: at once after a change (with the limits last
//! computed, moved with their shader), the limits themselves when the
//! client is quiet, and the documents that read a changed one.

use std::path::{Path, PathBuf};

use lsp_server::{Connection, Message, Notification};
use lsp_types::notification::{Notification as _, PublishDiagnostics};
use lsp_types::{PublishDiagnosticsParams, Uri};

use crate::state::State;

pub fn send_notification<P: serde::Serialize>(conn: &Connection, method: &str, params: P) {
    let _ = conn.sender.send(Message::Notification(Notification::new(method.to_string(), params)));
}

pub fn send_diagnostics(conn: &Connection, uri: Uri, version: i32, diagnostics: Vec<lsp_types::Diagnostic>) {
    let params = PublishDiagnosticsParams { uri, diagnostics, version: Some(version) };
    send_notification(conn, PublishDiagnostics::METHOD, params);
}

/// Publishes a document's diagnostics at once, with its earlier limit
/// problems carried over; the limits themselves (which lower and cost every
/// shader) are recomputed when the server is idle, see [`refresh_limits`].
pub fn publish(conn: &Connection, state: &State, path: &Path) {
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
pub fn refresh_limits(conn: &Connection, state: &State, interrupted: &mut dyn FnMut() -> bool) {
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
pub fn publish_dependents(conn: &Connection, state: &State, changed: &Path, opened: bool) {
    let dependents: Vec<PathBuf> = state
        .deps
        .borrow()
        .iter()
        .filter(|(d, r)| d.as_path() != changed && ((opened && r.missing) || r.files.iter().any(|f| f == changed)))
        .map(|(d, _)| d.clone())
        .collect();
    if !dependents.is_empty() {
        state.refresh_views(conn);
    }
    for d in dependents {
        publish(conn, state, &d);
    }
}

pub fn publish_all(conn: &Connection, state: &State) {
    let paths: Vec<PathBuf> = state.docs.iter().map(|(p, _)| p.clone()).collect();
    for p in paths {
        publish(conn, state, &p);
    }
}
