//! The main loop: full-text sync, diagnostics on every change, hover and
//! inlay hints. Every request runs under `catch_unwind`, so a bug answers
//! one request with an error instead of killing the editor's server.

use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use lsp_server::{Connection, ErrorCode, Message, Notification, Request, Response};
use lsp_types::notification::{
    DidChangeTextDocument, DidCloseTextDocument, DidOpenTextDocument, Notification as _, PublishDiagnostics,
};
use lsp_types::request::{
    CodeActionRequest, CodeLensRequest, Completion, GotoDefinition, HoverRequest, InlayHintRequest, Request as _,
    SemanticTokensFullRequest,
};
use lsp_types::{
    CodeActionParams, CodeActionProviderCapability, Diagnostic, DiagnosticRelatedInformation, DiagnosticSeverity,
    GotoDefinitionParams, GotoDefinitionResponse, HoverParams, HoverProviderCapability, InlayHintParams, Location,
    NumberOrString, OneOf, PublishDiagnosticsParams, ServerCapabilities, TextDocumentSyncCapability,
    TextDocumentSyncKind, Uri,
};
use rtsl_compiler::{analyze, Analysis, FsLoader, Loader, Options, Severity};

use crate::{convert, features};

/// Open buffers first, then the disk (for includes).
struct Buffers<'a>(&'a HashMap<PathBuf, String>);

impl Loader for Buffers<'_> {
    fn load(&self, path: &Path) -> Result<String, String> {
        match self.0.get(path) {
            Some(t) => Ok(t.clone()),
            None => FsLoader.load(path),
        }
    }
    fn resolve(&self, path: &Path) -> Option<PathBuf> {
        if self.0.contains_key(path) {
            return Some(path.to_path_buf());
        }
        FsLoader.resolve(path)
    }
}

struct State {
    docs: HashMap<PathBuf, String>,
    uris: HashMap<PathBuf, Uri>,
    versions: HashMap<PathBuf, i32>,
}

impl State {
    fn analysis(&self, path: &Path) -> Option<Analysis> {
        let text = self.docs.get(path)?.clone();
        Some(analyze(path, text, &Buffers(&self.docs), &Options::default()))
    }
}

fn file_uri(path: &Path) -> Option<Uri> {
    format!("file://{}", path.display()).replace(' ', "%20").parse().ok()
}

fn diagnostics(a: &Analysis, uri: &Uri) -> Vec<Diagnostic> {
    let file = a.sources.get(a.root);
    let mut out = Vec::new();
    for d in a.diagnostics.iter().filter(|d| d.primary.span.file == a.root) {
        let related: Vec<DiagnosticRelatedInformation> = d
            .secondary
            .iter()
            .filter_map(|l| {
                let f = a.sources.get(l.span.file);
                let uri = if l.span.file == a.root { Some(uri.clone()) } else { file_uri(&f.path) }?;
                Some(DiagnosticRelatedInformation {
                    location: Location { uri, range: convert::range(f, l.span) },
                    message: l.message.clone(),
                })
            })
            .collect();
        let mut message = d.message.clone();
        for n in &d.notes {
            message.push_str("\nnote: ");
            message.push_str(n);
        }
        out.push(Diagnostic {
            range: convert::range(file, d.primary.span),
            severity: Some(match d.severity {
                Severity::Error => DiagnosticSeverity::ERROR,
                Severity::Warning => DiagnosticSeverity::WARNING,
            }),
            code: Some(NumberOrString::String(d.code.as_str().to_string())),
            source: Some("rtsl".to_string()),
            message,
            related_information: (!related.is_empty()).then_some(related),
            ..Diagnostic::default()
        });
    }
    out
}

fn publish(conn: &Connection, state: &State, path: &Path) {
    let Some(uri) = state.uris.get(path) else { return };
    let diags = state.analysis(path).map(|a| diagnostics(&a, uri)).unwrap_or_default();
    let version = state.versions.get(path).copied();
    let params = PublishDiagnosticsParams { uri: uri.clone(), diagnostics: diags, version };
    let _ = conn.sender.send(Message::Notification(Notification::new(PublishDiagnostics::METHOD.to_string(), params)));
}

fn notification(conn: &Connection, state: &mut State, n: Notification) {
    match n.method.as_str() {
        DidOpenTextDocument::METHOD => {
            if let Ok(p) = serde_json::from_value::<lsp_types::DidOpenTextDocumentParams>(n.params) {
                let path = convert::path(&p.text_document.uri);
                state.docs.insert(path.clone(), p.text_document.text);
                state.uris.insert(path.clone(), p.text_document.uri);
                state.versions.insert(path.clone(), p.text_document.version);
                publish(conn, state, &path);
            }
        }
        DidChangeTextDocument::METHOD => {
            if let Ok(p) = serde_json::from_value::<lsp_types::DidChangeTextDocumentParams>(n.params) {
                let path = convert::path(&p.text_document.uri);
                // Full sync: the last change holds the whole text.
                if let Some(c) = p.content_changes.into_iter().last() {
                    state.docs.insert(path.clone(), c.text);
                }
                state.versions.insert(path.clone(), p.text_document.version);
                publish(conn, state, &path);
            }
        }
        DidCloseTextDocument::METHOD => {
            if let Ok(p) = serde_json::from_value::<lsp_types::DidCloseTextDocumentParams>(n.params) {
                let path = convert::path(&p.text_document.uri);
                state.docs.remove(&path);
                let params =
                    PublishDiagnosticsParams { uri: p.text_document.uri, diagnostics: Vec::new(), version: None };
                let _ = conn
                    .sender
                    .send(Message::Notification(Notification::new(PublishDiagnostics::METHOD.to_string(), params)));
                state.uris.remove(&path);
            }
        }
        _ => {}
    }
}

fn request(state: &State, req: &Request) -> Result<serde_json::Value, (ErrorCode, String)> {
    let bad = |e: serde_json::Error| (ErrorCode::InvalidParams, e.to_string());
    match req.method.as_str() {
        HoverRequest::METHOD => {
            let p: HoverParams = serde_json::from_value(req.params.clone()).map_err(bad)?;
            let path = convert::path(&p.text_document_position_params.text_document.uri);
            let Some(a) = state.analysis(&path) else { return Ok(serde_json::Value::Null) };
            let off = convert::offset(a.sources.get(a.root), p.text_document_position_params.position);
            Ok(serde_json::to_value(features::hover(&a, off)).unwrap_or_default())
        }
        InlayHintRequest::METHOD => {
            let p: InlayHintParams = serde_json::from_value(req.params.clone()).map_err(bad)?;
            let path = convert::path(&p.text_document.uri);
            let Some(a) = state.analysis(&path) else { return Ok(serde_json::Value::Null) };
            Ok(serde_json::to_value(features::inlay_hints(&a)).unwrap_or_default())
        }
        CodeActionRequest::METHOD => {
            let p: CodeActionParams = serde_json::from_value(req.params.clone()).map_err(bad)?;
            let path = convert::path(&p.text_document.uri);
            let Some(a) = state.analysis(&path) else { return Ok(serde_json::Value::Null) };
            Ok(serde_json::to_value(features::code_actions(&a, &p.text_document.uri, p.range)).unwrap_or_default())
        }
        GotoDefinition::METHOD => {
            let p: GotoDefinitionParams = serde_json::from_value(req.params.clone()).map_err(bad)?;
            let uri = p.text_document_position_params.text_document.uri;
            let path = convert::path(&uri);
            let Some(a) = state.analysis(&path) else { return Ok(serde_json::Value::Null) };
            let off = convert::offset(a.sources.get(a.root), p.text_document_position_params.position);
            let Some(span) = features::definition(&a, off) else { return Ok(serde_json::Value::Null) };
            let f = a.sources.get(span.file);
            let target = if span.file == a.root { Some(uri) } else { file_uri(&f.path) };
            let loc =
                target.map(|uri| GotoDefinitionResponse::Scalar(Location { uri, range: convert::range(f, span) }));
            Ok(serde_json::to_value(loc).unwrap_or_default())
        }
        CodeLensRequest::METHOD => {
            let p: lsp_types::CodeLensParams = serde_json::from_value(req.params.clone()).map_err(bad)?;
            let path = convert::path(&p.text_document.uri);
            let Some(a) = state.analysis(&path) else { return Ok(serde_json::Value::Null) };
            Ok(serde_json::to_value(features::code_lenses(&a)).unwrap_or_default())
        }
        Completion::METHOD => {
            let p: lsp_types::CompletionParams = serde_json::from_value(req.params.clone()).map_err(bad)?;
            let path = convert::path(&p.text_document_position.text_document.uri);
            let Some(a) = state.analysis(&path) else { return Ok(serde_json::Value::Null) };
            let off = convert::offset(a.sources.get(a.root), p.text_document_position.position);
            Ok(serde_json::to_value(features::completion(&a, off)).unwrap_or_default())
        }
        SemanticTokensFullRequest::METHOD => {
            let p: lsp_types::SemanticTokensParams = serde_json::from_value(req.params.clone()).map_err(bad)?;
            let path = convert::path(&p.text_document.uri);
            let Some(a) = state.analysis(&path) else { return Ok(serde_json::Value::Null) };
            let tokens = lsp_types::SemanticTokens { result_id: None, data: features::semantic_tokens(&a) };
            Ok(serde_json::to_value(tokens).unwrap_or_default())
        }
        m => Err((ErrorCode::MethodNotFound, format!("unhandled method {m}"))),
    }
}

/// Serves on standard input and output until the client shuts down.
pub fn run_stdio() -> Result<(), String> {
    let (conn, io) = Connection::stdio();
    let caps = ServerCapabilities {
        text_document_sync: Some(TextDocumentSyncCapability::Kind(TextDocumentSyncKind::FULL)),
        hover_provider: Some(HoverProviderCapability::Simple(true)),
        inlay_hint_provider: Some(OneOf::Left(true)),
        code_action_provider: Some(CodeActionProviderCapability::Simple(true)),
        definition_provider: Some(OneOf::Left(true)),
        completion_provider: Some(lsp_types::CompletionOptions::default()),
        code_lens_provider: Some(lsp_types::CodeLensOptions { resolve_provider: Some(false) }),
        semantic_tokens_provider: Some(lsp_types::SemanticTokensServerCapabilities::SemanticTokensOptions(
            lsp_types::SemanticTokensOptions {
                legend: lsp_types::SemanticTokensLegend {
                    token_types: features::TOKEN_TYPES.iter().map(|t| lsp_types::SemanticTokenType::new(t)).collect(),
                    token_modifiers: features::TOKEN_MODIFIERS
                        .iter()
                        .map(|m| lsp_types::SemanticTokenModifier::new(m))
                        .collect(),
                },
                full: Some(lsp_types::SemanticTokensFullOptions::Bool(true)),
                range: None,
                ..lsp_types::SemanticTokensOptions::default()
            },
        )),
        ..ServerCapabilities::default()
    };
    let caps = serde_json::to_value(caps).map_err(|e| e.to_string())?;
    conn.initialize(caps).map_err(|e| e.to_string())?;
    let mut state = State { docs: HashMap::new(), uris: HashMap::new(), versions: HashMap::new() };
    for msg in &conn.receiver {
        match msg {
            Message::Request(req) => {
                if conn.handle_shutdown(&req).map_err(|e| e.to_string())? {
                    break;
                }
                let result = catch_unwind(AssertUnwindSafe(|| request(&state, &req))).unwrap_or_else(|_| {
                    Err((ErrorCode::InternalError, "the server failed on this request".to_string()))
                });
                let resp = match result {
                    Ok(v) => Response::new_ok(req.id.clone(), v),
                    Err((code, msg)) => Response::new_err(req.id.clone(), code as i32, msg),
                };
                let _ = conn.sender.send(Message::Response(resp));
            }
            Message::Notification(n) => {
                let _ = catch_unwind(AssertUnwindSafe(|| notification(&conn, &mut state, n)));
            }
            Message::Response(_) => {}
        }
    }
    // The IO threads end once the connection (and its sender) is gone.
    drop(conn);
    io.join().map_err(|e| e.to_string())
}
