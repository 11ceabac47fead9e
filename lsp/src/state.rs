//! The server's state: open documents, workspace and client capabilities,
//! and the analyses (a small cache, what recent documents keep for the next
//! analysis, what each document read, the limits last shown).

use std::cell::RefCell;
use std::collections::{HashMap, VecDeque};
use std::path::{Path, PathBuf};
use std::rc::Rc;

use lsp_server::{Connection, Message, Request, RequestId};
use lsp_types::{SemanticToken, Uri};

use crate::config::{GuardedLoader, Workspace};
use crate::convert::{self, Encoding};
use crate::documents::Documents;
use crate::features::Ctx;
use crate::index::Indexer;
use crate::snapshot::Snapshot;
use rtsl_compiler::Reuse;

/// Analyses kept for reuse; others are dropped (and recomputed on demand),
/// which bounds memory with many open files.
const CACHE: usize = 8;

/// Analyses of workspace files not open (for references and rename).
const DISK_CACHE: usize = 256;

/// The files an analysis read (its own included), and whether an include
/// was not found (a buffer opened later may be it).
pub struct Reads {
    pub files: Vec<PathBuf>,
    pub missing: bool,
}

type DiskEntry = (Option<std::time::SystemTime>, u64, Rc<Snapshot>);

/// What the client said it supports, of what the server may ask of it.
#[derive(Default)]
pub struct Client {
    /// `workspace/configuration`.
    pub configuration: bool,
    /// `workspace/{diagnostic,semanticTokens,inlayHint,codeLens}/refresh`.
    pub refresh: Vec<&'static str>,
    /// Snippets in completion items.
    pub snippets: bool,
    /// `itemDefaults.editRange` in completion lists (LSP 3.17).
    pub edit_range_default: bool,
}

pub struct State {
    pub docs: Documents,
    pub client: Client,
    /// Ids of server-to-client requests; the configuration request in flight.
    pub(crate) next_request: std::cell::Cell<u64>,
    pub(crate) config_request: Option<RequestId>,
    pub ws: Workspace,
    pub enc: Encoding,
    /// The client pulls diagnostics (`textDocument/diagnostic`): don't push.
    pub pull: bool,
    pub(crate) cache: RefCell<VecDeque<(PathBuf, u64, Rc<Snapshot>)>>,
    /// Analyses of files on disk: (modified time, generation, analysis).
    disk: RefCell<HashMap<PathBuf, DiskEntry>>,
    /// Documents holding what their last analysis kept for reuse, latest first.
    pub(crate) reusing: RefCell<VecDeque<PathBuf>>,
    /// What each open document's last analysis read: a change to one of
    /// those files changes that document's diagnostics.
    pub(crate) deps: RefCell<HashMap<PathBuf, Reads>>,
    /// The limit problems last published per document (shader, diagnostic).
    pub(crate) limits: RefCell<HashMap<PathBuf, Vec<(crate::diagnostics::Anchor, lsp_types::Diagnostic)>>>,
    /// Documents whose limits are to be recomputed once the queue is empty.
    pub(crate) stale_limits: RefCell<Vec<PathBuf>>,
    /// The last semantic tokens sent per document, for deltas.
    pub tokens: RefCell<HashMap<PathBuf, (String, Vec<SemanticToken>)>>,
    pub next_result: std::cell::Cell<u64>,
    /// Bumped whenever recomputed limits differ from those shown: part of
    /// pulled diagnostics' result ids.
    pub limits_rev: std::cell::Cell<u64>,
    /// The workspace index, kept by its own thread.
    pub index: Indexer,
    /// Running preview windows, sent the open shaders' unsaved text.
    pub previews: crate::previews::Previews,
    /// What renders for the server (`rtsl/frame`, the error figures of the
    /// frequency actions), lent by the binary.
    pub frames: Option<std::sync::Arc<dyn crate::frames::Frames>>,
}

impl State {
    pub fn new(ws: Workspace, enc: Encoding, pull: bool, client: Client, index: Indexer) -> State {
        State {
            docs: Documents::default(),
            client,
            next_request: std::cell::Cell::new(1),
            config_request: None,
            ws,
            enc,
            pull,
            cache: RefCell::new(VecDeque::new()),
            disk: RefCell::new(HashMap::new()),
            reusing: RefCell::new(VecDeque::new()),
            deps: RefCell::new(HashMap::new()),
            limits: RefCell::new(HashMap::new()),
            stale_limits: RefCell::new(Vec::new()),
            tokens: RefCell::new(HashMap::new()),
            next_result: std::cell::Cell::new(1),
            limits_rev: std::cell::Cell::new(0),
            index,
            previews: Default::default(),
            frames: None,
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
    pub fn last_limits(&self, path: &Path) -> Vec<(crate::diagnostics::Anchor, lsp_types::Diagnostic)> {
        self.limits.borrow().get(path).cloned().unwrap_or_default()
    }

    /// Sends a request to the client (its answer is not needed).
    pub fn ask(&self, conn: &Connection, method: &str, params: serde_json::Value) -> RequestId {
        let n = self.next_request.get();
        self.next_request.set(n + 1);
        let id = RequestId::from(format!("rtsl/{n}"));
        let _ = conn.sender.send(Message::Request(Request::new(id.clone(), method.to_string(), params)));
        id
    }

    /// Asks the client to pull again what it shows (diagnostics when
    /// pulled, tokens, hints, lenses), where it said it can.
    pub fn refresh_views(&self, conn: &Connection) {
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
        self.analyse_reusing(path, text, None)
    }

    fn analyse_reusing(&self, path: &Path, text: String, reuse: Option<&mut Reuse>) -> Snapshot {
        let config = self.ws.resolve(path);
        let loader = GuardedLoader { docs: &self.docs, ws: &self.ws, root: path };
        Snapshot::new(path, text, &loader, config, reuse)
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
        let s = self.analyse_reusing(path, doc.text.clone(), Some(&mut doc.reuse.borrow_mut()));
        // Only the documents analysed last keep what they reuse (memory).
        let mut reusing = self.reusing.borrow_mut();
        reusing.retain(|p| p != path);
        reusing.push_front(path.to_path_buf());
        let keep = CACHE.min(reusing.len());
        for p in reusing.split_off(keep) {
            if let Some(d) = self.docs.get(&p) {
                *d.reuse.borrow_mut() = Reuse::default();
            }
        }
        drop(reusing);
        let s = Rc::new(s);
        let reads = Reads {
            files: s.a.sources.files().map(|(_, f)| f.path.clone()).collect(),
            missing: s.a.diagnostics.iter().any(|d| d.code == rtsl_compiler::Code::IncludeNotFound),
        };
        self.deps.borrow_mut().insert(path.to_path_buf(), reads);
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
        let cx = Ctx { code_url: self.ws.settings.code_url.as_deref(), ..Ctx::new(&s, self.enc, uri, &readable) };
        Some(f(&cx))
    }

    /// An analysis of a workspace file: the open document's, else the disk's.
    pub fn analyse_file(&self, path: &Path) -> Option<Rc<Snapshot>> {
        if self.docs.get(path).is_some() {
            return self.snapshot(path);
        }
        if !self.ws.readable(path, path) {
            return None;
        }
        // Reused while the file, and every open buffer, are unchanged.
        let modified = std::fs::metadata(path).and_then(|m| m.modified()).ok();
        let gen = self.docs.generation;
        if let Some((m, g, s)) = self.disk.borrow().get(path) {
            if *m == modified && *g == gen {
                return Some(s.clone());
            }
        }
        let text = std::fs::read_to_string(path).ok()?;
        let s = Rc::new(self.analyse_text(path, text));
        let mut disk = self.disk.borrow_mut();
        disk.retain(|_, (_, g, _)| *g == gen);
        if disk.len() >= DISK_CACHE {
            disk.clear();
        }
        disk.insert(path.to_path_buf(), (modified, gen, s.clone()));
        Some(s)
    }
}
