//! Requests: parameters in, JSON out. Each asks the [`State`] for the
//! document's analysis and runs a feature on it.

use std::collections::HashMap;

use lsp_server::{ErrorCode, Request};
use lsp_types::request::Request as _;
use lsp_types::request::*;
use lsp_types::*;
use serde::de::DeserializeOwned;
use serde_json::Value;

use crate::convert;
use crate::features::navigation::{self, Role, Symbol};
use crate::features::{actions, completion, extensions, hints, hover, lens, signature, structure, symbols, tokens};
use crate::index::Index;
use crate::state::State;

pub type Reply = Result<Value, (ErrorCode, String)>;

fn params<P: DeserializeOwned>(req: &Request) -> Result<P, (ErrorCode, String)> {
    serde_json::from_value(req.params.clone()).map_err(|e| (ErrorCode::InvalidParams, e.to_string()))
}

fn json<T: serde::Serialize>(v: Option<T>) -> Reply {
    Ok(serde_json::to_value(v).unwrap_or(Value::Null))
}

fn failed(msg: String) -> (ErrorCode, String) {
    (ErrorCode::RequestFailed, msg)
}

pub fn request(state: &State, req: &Request) -> Reply {
    match req.method.as_str() {
        HoverRequest::METHOD => {
            let p: HoverParams = params(req)?;
            let tp = p.text_document_position_params;
            json(state.with(&tp.text_document.uri, |cx| hover::hover(cx, cx.offset(tp.position))).flatten())
        }
        InlayHintRequest::METHOD => {
            let p: InlayHintParams = params(req)?;
            json(state.with(&p.text_document.uri, |cx| {
                hints::inlay_hints(cx, cx.offset(p.range.start), cx.offset(p.range.end))
            }))
        }
        CodeActionRequest::METHOD => {
            let p: CodeActionParams = params(req)?;
            let path = convert::path(&p.text_document.uri);
            let reanalyse = |text: String| state.analyse_text(&path, text);
            let before = state.docs.get(&path).map(|d| d.text.clone());
            let error = |after: &str| state.frames.as_ref()?.error(&path, before.as_deref()?, after);
            json(state.with(&p.text_document.uri, |cx| actions::code_actions(cx, p.range, &reanalyse, &error)))
        }
        GotoDefinition::METHOD => {
            let p: GotoDefinitionParams = params(req)?;
            let tp = p.text_document_position_params;
            json(state.with(&tp.text_document.uri, |cx| {
                let spans = navigation::definition(cx, cx.offset(tp.position));
                let locs: Vec<Location> = spans.into_iter().filter_map(|s| cx.location(s)).collect();
                match locs.len() {
                    0 => None,
                    1 => Some(GotoDefinitionResponse::Scalar(locs[0].clone())),
                    _ => Some(GotoDefinitionResponse::Array(locs)),
                }
            }))
        }
        DocumentLinkRequest::METHOD => {
            let p: DocumentLinkParams = params(req)?;
            json(state.with(&p.text_document.uri, |cx| {
                let links: Vec<DocumentLink> = navigation::include_links(cx)
                    .into_iter()
                    .filter_map(|(path, target)| {
                        Some(DocumentLink {
                            range: cx.conv().range(path),
                            target: Some(cx.uri_of(target.file)?),
                            tooltip: Some(cx.a.sources.get(target.file).path.display().to_string()),
                            data: None,
                        })
                    })
                    .collect();
                links
            }))
        }
        References::METHOD => references_job(state, req)?(),
        DocumentHighlightRequest::METHOD => {
            let p: DocumentHighlightParams = params(req)?;
            let tp = p.text_document_position_params;
            json(
                state
                    .with(&tp.text_document.uri, |cx| {
                        let (sym, _) = navigation::symbol_at(cx.a, cx.offset(tp.position))?;
                        let conv = cx.conv();
                        let list: Vec<DocumentHighlight> = navigation::occurrences(cx.a, &sym)
                            .into_iter()
                            .filter(|(s, _)| s.file == cx.a.root)
                            .map(|(s, r)| DocumentHighlight {
                                range: conv.range(s),
                                kind: Some(if r == Role::Read {
                                    DocumentHighlightKind::READ
                                } else {
                                    DocumentHighlightKind::WRITE
                                }),
                            })
                            .collect();
                        Some(list)
                    })
                    .flatten(),
            )
        }
        PrepareRenameRequest::METHOD => {
            let p: TextDocumentPositionParams = params(req)?;
            let r = state.with(&p.text_document.uri, |cx| {
                let Some((sym, span)) = navigation::symbol_at(cx.a, cx.offset(p.position)) else {
                    return Err(failed("no name to rename here".to_string()));
                };
                if let Some(why) = navigation::rename_refusal(&sym) {
                    return Err(failed(why));
                }
                let placeholder = cx.a.sources.slice(span).to_string();
                Ok(PrepareRenameResponse::RangeWithPlaceholder { range: cx.conv().range(span), placeholder })
            });
            json(r.transpose()?)
        }
        Rename::METHOD => {
            let p: RenameParams = params(req)?;
            rename(state, &p.text_document_position, &p.new_name)
        }
        DocumentSymbolRequest::METHOD => {
            let p: DocumentSymbolParams = params(req)?;
            json(state.with(&p.text_document.uri, |cx| DocumentSymbolResponse::Nested(symbols::document_symbols(cx))))
        }
        WorkspaceSymbolRequest::METHOD => {
            let p: WorkspaceSymbolParams = params(req)?;
            json(Some(workspace_symbols(state, &p.query)))
        }
        FoldingRangeRequest::METHOD => {
            let p: FoldingRangeParams = params(req)?;
            json(state.with(&p.text_document.uri, structure::folding_ranges))
        }
        SelectionRangeRequest::METHOD => {
            let p: SelectionRangeParams = params(req)?;
            json(state.with(&p.text_document.uri, |cx| {
                let offsets: Vec<usize> = p.positions.iter().map(|&q| cx.offset(q)).collect();
                structure::selection_ranges(cx, &offsets)
            }))
        }
        Formatting::METHOD => {
            let p: DocumentFormattingParams = params(req)?;
            format(state, &p.text_document.uri, &p.options, None)
        }
        RangeFormatting::METHOD => {
            let p: DocumentRangeFormattingParams = params(req)?;
            format(state, &p.text_document.uri, &p.options, Some((p.range.start.line, p.range.end.line)))
        }
        CodeLensRequest::METHOD => {
            let p: CodeLensParams = params(req)?;
            json(state.with(&p.text_document.uri, lens::code_lenses))
        }
        Completion::METHOD => {
            let p: CompletionParams = params(req)?;
            let tp = p.text_document_position;
            let (snippets, defaults) = (state.client.snippets, state.client.edit_range_default);
            let list = state.with(&tp.text_document.uri, |cx| {
                completion::completion(cx, cx.offset(tp.position), snippets, defaults)
            });
            Ok(list.unwrap_or(Value::Null))
        }
        ResolveCompletionItem::METHOD => {
            let it: CompletionItem = params(req)?;
            json(Some(completion::resolve(it)))
        }
        SignatureHelpRequest::METHOD => {
            let p: SignatureHelpParams = params(req)?;
            let tp = p.text_document_position_params;
            json(
                state.with(&tp.text_document.uri, |cx| signature::signature_help(cx, cx.offset(tp.position))).flatten(),
            )
        }
        SemanticTokensFullRequest::METHOD => {
            let p: SemanticTokensParams = params(req)?;
            let Some((id, data, _)) = whole_tokens(state, &p.text_document.uri) else { return json(None::<Value>) };
            json(Some(SemanticTokens { result_id: Some(id), data }))
        }
        SemanticTokensFullDeltaRequest::METHOD => {
            let p: SemanticTokensDeltaParams = params(req)?;
            let Some((id, data, prev)) = whole_tokens(state, &p.text_document.uri) else { return json(None::<Value>) };
            match prev {
                Some((prev_id, old)) if prev_id == p.previous_result_id => {
                    json(Some(SemanticTokensFullDeltaResult::TokensDelta(SemanticTokensDelta {
                        result_id: Some(id),
                        edits: tokens::delta(&old, &data),
                    })))
                }
                _ => json(Some(SemanticTokensFullDeltaResult::Tokens(SemanticTokens { result_id: Some(id), data }))),
            }
        }
        SemanticTokensRangeRequest::METHOD => {
            let p: SemanticTokensRangeParams = params(req)?;
            json(state.with(&p.text_document.uri, |cx| {
                let data = tokens::semantic_tokens(cx, cx.offset(p.range.start), cx.offset(p.range.end));
                SemanticTokensRangeResult::Tokens(SemanticTokens { result_id: None, data })
            }))
        }
        DocumentDiagnosticRequest::METHOD => {
            let p: DocumentDiagnosticParams = params(req)?;
            let uri = p.text_document.uri;
            let path = convert::path(&uri);
            if state.docs.get(&path).is_none() {
                return Err(failed("the document is not open".to_string()));
            }
            // One result per generation of the open documents (an included
            // buffer's change changes this file's diagnostics too).
            let id = format!("{}.{}", state.docs.generation, state.limits_rev.get());
            if p.previous_result_id.as_deref() == Some(id.as_str()) {
                return json(Some(DocumentDiagnosticReportResult::Report(DocumentDiagnosticReport::Unchanged(
                    RelatedUnchangedDocumentDiagnosticReport {
                        related_documents: None,
                        unchanged_document_diagnostic_report: UnchangedDocumentDiagnosticReport { result_id: id },
                    },
                ))));
            }
            // As when pushing: the limits last computed, recomputed when quiet
            // (and the client asked to pull again if they change).
            let old = state.last_limits(&path);
            let items = state
                .with(&uri, |cx| {
                    let mut d = crate::diagnostics::analysis(cx);
                    d.extend(crate::diagnostics::reanchor(cx, &old));
                    d
                })
                .unwrap_or_default();
            state.mark_stale(&path);
            json(Some(DocumentDiagnosticReportResult::Report(DocumentDiagnosticReport::Full(
                RelatedFullDocumentDiagnosticReport {
                    related_documents: None,
                    full_document_diagnostic_report: FullDocumentDiagnosticReport { result_id: Some(id), items },
                },
            ))))
        }
        m if extensions::Request::from_method(m).is_some() => {
            let p: Value = req.params.clone();
            let uri: Uri = p
                .pointer("/textDocument/uri")
                .and_then(Value::as_str)
                .and_then(|s| s.parse().ok())
                .ok_or((ErrorCode::InvalidParams, "missing textDocument.uri".to_string()))?;
            let shader = p.get("shader").and_then(Value::as_str);
            let target = p.get("target").and_then(Value::as_str).unwrap_or("wgsl");
            let request = extensions::Request::from_method(m).ok_or_else(|| failed(format!("no request {m}")))?;
            let r = state
                .with(&uri, |cx| request.answer(cx, target, shader))
                .ok_or_else(|| failed("the document is not open".to_string()))?;
            r.map_err(failed)
        }
        m => Err((ErrorCode::MethodNotFound, format!("unhandled method {m}"))),
    }
}

/// The document's tokens under a new result id, kept for the next delta,
/// with the previous (id, tokens).
type Previous = Option<(String, Vec<SemanticToken>)>;
fn whole_tokens(state: &State, uri: &Uri) -> Option<(String, Vec<SemanticToken>, Previous)> {
    let data = state.with(uri, |cx| tokens::semantic_tokens(cx, 0, usize::MAX))?;
    let id = state.result_id();
    let prev = state.tokens.borrow_mut().insert(convert::path(uri), (id.clone(), data.clone()));
    Some((id, data, prev))
}

/// `rtsl fmt` of the buffer as edits (those meeting `lines` only, when given).
/// `workspace/executeCommand`: the cost lens's command. The answer, and a
/// message for the user (`window/showMessage`).
pub fn execute_command(state: &State, req: &Request) -> (Reply, Option<String>) {
    let p: ExecuteCommandParams = match params(req) {
        Ok(p) => p,
        Err(e) => return (Err(e), None),
    };
    if p.command != lens::SHOW_COST {
        return (Err(failed(format!("no command `{}`", p.command))), None);
    }
    let uri = p.arguments.first().and_then(|v| v.as_str()).and_then(|s| s.parse::<Uri>().ok());
    let shader = p.arguments.get(1).and_then(|v| v.as_str()).map(str::to_string);
    let (Some(uri), Some(shader)) = (uri, shader) else {
        return (Err((ErrorCode::InvalidParams, "arguments: the document's URI and a shader name".into())), None);
    };
    let found = state.with(&uri, |cx| {
        let summary = lens::cost_summary(cx, &shader)?;
        let report = extensions::Request::Cost.answer(cx, "", Some(&shader)).ok()?;
        Some((summary, report))
    });
    match found.flatten() {
        Some((summary, report)) => (Ok(report), Some(summary)),
        None => (Err(failed(format!("no cost for `{shader}` in this document"))), None),
    }
}

/// The client's `tabSize`/`insertSpaces`, and the width of the document's
/// `rtsl.toml` (`[format] width`, default 100).
fn format(state: &State, uri: &Uri, options: &FormattingOptions, lines: Option<(u32, u32)>) -> Reply {
    let path = convert::path(uri);
    let Some(doc) = state.docs.get(&path) else { return json(None::<Value>) };
    let mut opts = rtsl_compiler::format::Options {
        indent: (options.tab_size as usize).clamp(1, 16),
        tabs: !options.insert_spaces,
        ..Default::default()
    };
    if let Some(w) = state.ws.resolve(&path).format_width {
        opts.width = w;
    }
    let mut formatted = rtsl_compiler::format::format_with(&doc.text, &opts).map_err(|e| failed(e.to_string()))?;
    // The formatter writes `\n`; a CRLF buffer keeps its line endings.
    if doc.text.contains("\r\n") {
        formatted = formatted.replace('\n', "\r\n");
    }
    json(Some(crate::format::edits(&doc.text, &formatted, state.enc, lines)))
}

/// The symbol at `pos`, its occurrences in this document's analysis, and
/// the files declaring it.
type Local = (Symbol, Vec<(Location, Role)>, Vec<std::path::PathBuf>);

fn local_occurrences(state: &State, uri: &Uri, pos: Position) -> Option<Local> {
    state
        .with(uri, |cx| {
            let (sym, _) = navigation::symbol_at(cx.a, cx.offset(pos))?;
            let all = navigation::occurrences(cx.a, &sym);
            let here: Vec<(Location, Role)> = all.iter().filter_map(|&(s, r)| Some((cx.location(s)?, r))).collect();
            let decl_files: Vec<std::path::PathBuf> = all
                .iter()
                .filter(|(_, r)| *r == Role::Declaration)
                .map(|(s, _)| cx.a.sources.get(s.file).path.clone())
                .collect();
            Some((sym, here, decl_files))
        })
        .flatten()
}

/// `local` completed, for functions and constants, with their occurrences
/// in every other indexed file whose analysis read a declaring file; and
/// those files. Runs on any thread.
fn indexed_occurrences(
    index: &Index,
    this: &std::path::Path,
    local: Local,
) -> (Vec<(Location, Role)>, Vec<std::path::PathBuf>) {
    let (sym, mut out, decl_files) = local;
    let mut files: Vec<std::path::PathBuf> = Vec::new();
    if !matches!(sym, Symbol::Function(_) | Symbol::Constant(..)) {
        return (out, files);
    }
    let mut more: Vec<(Location, Role)> = Vec::new();
    for (path, e) in index.entries.iter().filter(|(p, _)| p.as_path() != this) {
        if !decl_files.iter().any(|d| e.reads.contains(d)) {
            continue;
        }
        files.push(path.clone());
        if let Some((_, occ)) = e.occurrences.iter().find(|(s, _)| *s == sym) {
            more.extend(occ.iter().cloned());
        }
    }
    fn key(l: &Location) -> (&str, u32, u32) {
        (l.uri.as_str(), l.range.start.line, l.range.start.character)
    }
    more.sort_by(|(a, _), (b, _)| key(a).cmp(&key(b)));
    let mut seen: std::collections::HashSet<(String, u32, u32)> =
        out.iter().map(|(l, _)| key(l)).map(|(u, a, b)| (u.to_string(), a, b)).collect();
    for (loc, role) in more {
        let (u, a, b) = key(&loc);
        if seen.insert((u.to_string(), a, b)) {
            out.push((loc, role));
        }
    }
    files.sort();
    (out, files)
}

/// References, as a job for the worker thread: the symbol is found here,
/// the workspace's occurrences are gathered there from the index.
pub fn references_job(state: &State, req: &Request) -> Result<crate::worker::Job, (ErrorCode, String)> {
    let p: ReferenceParams = params(req)?;
    let tp = p.text_document_position;
    let decl = p.context.include_declaration;
    let local = local_occurrences(state, &tp.text_document.uri, tp.position);
    let index = state.index.index.clone();
    let this = convert::path(&tp.text_document.uri);
    Ok(Box::new(move || {
        let Some(local) = local else { return json(Some(Vec::<Location>::new())) };
        let (occ, _) = match index.lock() {
            Ok(i) => indexed_occurrences(&i, &this, local),
            Err(_) => (local.1, Vec::new()),
        };
        let locs: Vec<Location> =
            occ.into_iter().filter(|(_, r)| decl || *r != Role::Declaration).map(|(l, _)| l).collect();
        json(Some(locs))
    }))
}

/// Every occurrence of the symbol at `pos` for renaming it to `new_name`:
/// fails where that name would clash in any analysis that sees the symbol,
/// or an occurrence lies outside the workspace.
fn rename_occurrences(
    state: &State,
    uri: &Uri,
    pos: Position,
    new_name: &str,
) -> Result<Vec<(Location, Role)>, (ErrorCode, String)> {
    let Some(local) = local_occurrences(state, uri, pos) else { return Ok(Vec::new()) };
    let sym = local.0.clone();
    let (out, files) = match state.index.index.lock() {
        Ok(i) => indexed_occurrences(&i, &convert::path(uri), local),
        Err(_) => return Err(failed("the workspace index is unavailable".to_string())),
    };
    for path in files {
        let Some(s) = state.analyse_file(&path) else { continue };
        if let Some(why) = navigation::conflict(&s.a, &sym, new_name) {
            return Err(failed(format!("{why} (in {})", path.display())));
        }
    }
    let outside = out
        .iter()
        .map(|(l, _)| convert::path(&l.uri))
        .find(|p| state.docs.get(p).is_none() && !state.ws.readable(p, p));
    if let Some(p) = outside {
        return Err(failed(format!("{} is outside the workspace folders: not renamed there", p.display())));
    }
    Ok(out)
}

// `WorkspaceEdit::changes` is lsp-types' own map keyed by `Uri`.
#[allow(clippy::mutable_key_type)]
fn rename(state: &State, tp: &TextDocumentPositionParams, new_name: &str) -> Reply {
    let check = state.with(&tp.text_document.uri, |cx| {
        let (sym, _) = navigation::symbol_at(cx.a, cx.offset(tp.position))?;
        Some(
            navigation::rename_refusal(&sym)
                .or_else(|| navigation::invalid_name(new_name))
                .or_else(|| navigation::conflict(cx.a, &sym, new_name)),
        )
    });
    match check.flatten() {
        None => return Err(failed("no name to rename here".to_string())),
        Some(Some(why)) => return Err(failed(why)),
        Some(None) => {}
    }
    let mut changes: HashMap<Uri, Vec<TextEdit>> = HashMap::new();
    for (loc, _) in rename_occurrences(state, &tp.text_document.uri, tp.position, new_name)? {
        changes.entry(loc.uri).or_default().push(TextEdit { range: loc.range, new_text: new_name.to_string() });
    }
    json(Some(WorkspaceEdit { changes: Some(changes), ..WorkspaceEdit::default() }))
}

/// Top-level names of the workspace's files matching `query`, from the
/// index (current: the main loop waits for it), in path order, at most 1000.
fn workspace_symbols(state: &State, query: &str) -> Vec<SymbolInformation> {
    let Ok(index) = state.index.index.lock() else { return Vec::new() };
    let mut paths: Vec<&std::path::PathBuf> = index.entries.keys().collect();
    paths.sort();
    let mut out = Vec::new();
    for p in paths {
        let e = &index.entries[p];
        let uri = state.docs.get(p).map(|d| &d.uri).unwrap_or(&e.uri);
        for s in e.symbols.iter().filter(|s| symbols::matches(query, &s.name)) {
            let mut s = s.clone();
            s.location.uri = uri.clone();
            out.push(s);
        }
        if out.len() >= 1000 {
            out.truncate(1000);
            break;
        }
    }
    out
}
