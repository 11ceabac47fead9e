//! The workspace index, kept by a background thread: for every `.rtsl`
//! file of the workspace folders (and every open document) the files its
//! analysis read, its top-level names, and where each function and file
//! constant it sees occurs. Workspace symbols and references are answered
//! from it without analysing anything; rename analyses only the files the
//! index names.
//!
//! The thread owns its own analyses (open buffers come from a shared copy
//! of their texts) and never blocks the main loop: the main loop submits
//! jobs numbered by a generation and the thread says, by an internal
//! notification, up to which generation the index is current. A request
//! that needs the index waits in the main loop's pending list until then,
//! while other requests are answered; `$/cancelRequest` answers it.
//!
//! The walk is bounded in directories visited as well as files found, so a
//! folder such as `/` costs at most [`MAX_DIRS`] directory reads.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::{mpsc, Arc, Mutex};

use lsp_server::{Message, Notification, Request, RequestId};
use lsp_types::{Location, SymbolInformation, Uri};

use crate::config::{GuardedLoader, Settings, Workspace};
use crate::convert::{self, Conv, Encoding};
use crate::features::navigation::{self, Role, Symbol};
use crate::features::{symbols, Ctx};
use crate::snapshot::Snapshot;

/// Directories read at most per walk.
pub const MAX_DIRS: usize = 20_000;
/// `.rtsl` files indexed at most.
pub const MAX_FILES: usize = 5_000;
/// Directory depth below a folder.
const MAX_DEPTH: usize = 32;

/// How long edits must pause before the index follows them.
const QUIET: std::time::Duration = std::time::Duration::from_millis(150);

/// The internal notification the thread sends to wake the main loop.
pub const INDEXED: &str = "$/rtsl/indexed";

/// What the index knows of one file.
pub struct Entry {
    pub uri: Uri,
    /// Every file its analysis read, itself included.
    pub reads: Vec<PathBuf>,
    pub symbols: Vec<SymbolInformation>,
    /// Occurrences of each function and constant its analysis sees.
    pub occurrences: Vec<(Symbol, Vec<(Location, Role)>)>,
}

#[derive(Default)]
pub struct Index {
    pub entries: HashMap<PathBuf, Entry>,
    /// The index reflects every job up to this generation.
    pub current: u64,
}

enum Job {
    /// Walk the folders again and index everything.
    Rescan(Vec<PathBuf>, Settings),
    /// Buffers changed (see [`Edits`]).
    Edited,
}

/// The open buffers' texts as the thread sees them, and what changed since
/// it last looked. A keystroke only writes here; the thread is woken once
/// per burst of edits (`woken`), not per key.
#[derive(Default)]
struct Edits {
    buffers: HashMap<PathBuf, String>,
    dirty: HashSet<PathBuf>,
    /// The generation of the last edit.
    generation: u64,
    last: Option<std::time::Instant>,
    woken: bool,
}

/// The main loop's handle on the index thread.
pub struct Indexer {
    jobs: mpsc::Sender<(u64, Job)>,
    pub index: Arc<Mutex<Index>>,
    edits: Arc<Mutex<Edits>>,
    submitted: std::cell::Cell<u64>,
}

impl Indexer {
    /// Starts the thread; it wakes the main loop through `wake` and reports
    /// full scans as `$/progress` on `client` when `progress` is set.
    pub fn start(
        enc: Encoding,
        wake: mpsc::Sender<Message>,
        client: Option<crossbeam_channel::Sender<Message>>,
    ) -> Indexer {
        let (jobs, rx) = mpsc::channel();
        let index = Arc::new(Mutex::new(Index::default()));
        let edits = Arc::new(Mutex::new(Edits::default()));
        let worker = Worker { enc, index: index.clone(), edits: edits.clone(), wake, client, scans: 0 };
        std::thread::spawn(move || worker.run(&rx));
        Indexer { jobs, index, edits, submitted: std::cell::Cell::new(0) }
    }

    fn next_generation(&self) -> u64 {
        let g = self.submitted.get() + 1;
        self.submitted.set(g);
        g
    }

    /// Whether every job submitted so far is reflected.
    pub fn is_current(&self) -> bool {
        self.index.lock().map(|i| i.current >= self.submitted.get()).unwrap_or(true)
    }

    pub fn rescan(&self, ws: &Workspace) {
        let g = self.next_generation();
        let _ = self.jobs.send((g, Job::Rescan(ws.folders.clone(), ws.settings.clone())));
    }

    /// An open document's text changed (or, with `None`, it was closed).
    pub fn buffer(&self, path: &Path, text: Option<&str>) {
        let g = self.next_generation();
        let Ok(mut e) = self.edits.lock() else { return };
        match text {
            Some(t) => e.buffers.insert(path.to_path_buf(), t.to_string()),
            None => e.buffers.remove(path),
        };
        e.dirty.insert(path.to_path_buf());
        e.generation = g;
        e.last = Some(std::time::Instant::now());
        if !e.woken {
            e.woken = true;
            let _ = self.jobs.send((g, Job::Edited));
        }
    }
}

struct Worker {
    enc: Encoding,
    index: Arc<Mutex<Index>>,
    edits: Arc<Mutex<Edits>>,
    wake: mpsc::Sender<Message>,
    client: Option<crossbeam_channel::Sender<Message>>,
    scans: u64,
}

/// Open buffers as the index thread sees them.
struct Buffers(HashMap<PathBuf, String>);

impl crate::config::Buffers for Buffers {
    fn text(&self, path: &Path) -> Option<String> {
        self.0.get(path).cloned()
    }
}

impl Worker {
    fn run(mut self, rx: &mpsc::Receiver<(u64, Job)>) {
        let mut ws = Workspace::new(Vec::new(), Settings::default());
        let mut walked: HashSet<PathBuf> = HashSet::new();
        while let Ok(first) = rx.recv() {
            let mut todo: Vec<(u64, Job)> = vec![first];
            todo.extend(rx.try_iter());
            let mut rescan = false;
            // Edits come a keystroke at a time: reindex once typing pauses,
            // not on every key (the analysis would compete with the main
            // loop's for the cores). A rescan starts at once.
            if !todo.iter().any(|(_, j)| matches!(j, Job::Rescan(..))) {
                loop {
                    let since = self.edits.lock().ok().and_then(|e| e.last).map(|t| t.elapsed());
                    match since {
                        Some(d) if d < QUIET => std::thread::sleep(QUIET - d),
                        _ => break,
                    }
                }
                todo.extend(rx.try_iter());
            }
            let mut last = todo.iter().map(|(g, _)| *g).max().unwrap_or(0);
            for (_, job) in todo {
                if let Job::Rescan(folders, settings) = job {
                    ws = Workspace::new(folders, settings);
                    rescan = true;
                }
            }
            let (buffers, dirty) = match self.edits.lock() {
                Ok(mut e) => {
                    e.woken = false;
                    last = last.max(e.generation);
                    (Buffers(e.buffers.clone()), std::mem::take(&mut e.dirty))
                }
                Err(_) => (Buffers(HashMap::new()), HashSet::new()),
            };
            if rescan {
                let (files, truncated) = walk(&ws.folders, MAX_DIRS, MAX_FILES);
                if let Some(why) = truncated {
                    eprintln!("rtsl lsp: the workspace walk {why}; files past that are not indexed");
                }
                walked = files.iter().cloned().collect();
                let mut all = files;
                all.extend(buffers.0.keys().filter(|p| !walked.contains(*p)).cloned());
                let entries = self.analyse_all(&ws, &buffers, &all);
                if let Ok(mut i) = self.index.lock() {
                    i.entries = entries;
                }
            } else {
                // The changed files and every file whose analysis read one.
                let mut redo: Vec<PathBuf> = dirty.iter().cloned().collect();
                if let Ok(i) = self.index.lock() {
                    for (p, e) in &i.entries {
                        if !dirty.contains(p) && e.reads.iter().any(|r| dirty.contains(r)) {
                            redo.push(p.clone());
                        }
                    }
                }
                for p in redo {
                    let keep = walked.contains(&p) || buffers.0.contains_key(&p);
                    let entry = if keep { self.analyse(&ws, &buffers, &p) } else { None };
                    if let Ok(mut i) = self.index.lock() {
                        match entry {
                            Some(e) => i.entries.insert(p, e),
                            None => i.entries.remove(&p),
                        };
                    }
                }
            }
            if let Ok(mut i) = self.index.lock() {
                i.current = last;
            }
            let _ = self.wake.send(Message::Notification(Notification::new(INDEXED.to_string(), last)));
        }
    }

    /// Indexes `files`, reporting progress to the client when it can show it.
    fn analyse_all(&mut self, ws: &Workspace, buffers: &Buffers, files: &[PathBuf]) -> HashMap<PathBuf, Entry> {
        self.scans += 1;
        let token = format!("rtsl/index/{}", self.scans);
        let progress = |value: serde_json::Value| {
            if let Some(c) = &self.client {
                let params = serde_json::json!({"token": token, "value": value});
                let _ = c.send(Message::Notification(Notification::new("$/progress".to_string(), params)));
            }
        };
        if let Some(c) = &self.client {
            let id = RequestId::from(format!("rtsl/index-progress/{}", self.scans));
            let params = serde_json::json!({"token": token});
            let _ = c.send(Message::Request(Request::new(id, "window/workDoneProgress/create".to_string(), params)));
        }
        progress(serde_json::json!({"kind": "begin", "title": "Indexing RTSL files", "percentage": 0}));
        let mut out = HashMap::new();
        for (k, p) in files.iter().enumerate() {
            if let Some(e) = self.analyse(ws, buffers, p) {
                out.insert(p.clone(), e);
            }
            if k % 100 == 99 {
                let pct = 100 * (k + 1) / files.len().max(1);
                progress(
                    serde_json::json!({"kind": "report", "message": format!("{} of {}", k + 1, files.len()), "percentage": pct}),
                );
            }
        }
        progress(serde_json::json!({"kind": "end", "message": format!("{} files", out.len())}));
        out
    }

    /// One file's entry (its buffer if open, else the disk's text); none
    /// for a document that is not a file.
    fn analyse(&self, ws: &Workspace, buffers: &Buffers, path: &Path) -> Option<Entry> {
        if path.starts_with(crate::convert::UNSAVED) {
            return None;
        }
        let text = match buffers.0.get(path) {
            Some(t) => t.clone(),
            None if ws.readable(path, path) => std::fs::read_to_string(path).ok()?,
            None => return None,
        };
        let uri = convert::uri(path)?;
        // A bug in the analysis of one file must not stop the index (the
        // requests waiting for it would wait for ever): that file is left out.
        let run = std::panic::AssertUnwindSafe(|| {
            let loader = GuardedLoader { docs: buffers, ws, root: path };
            let s = Snapshot::new(path, text, &loader, ws.resolve(path), None);
            let readable = |p: &Path| ws.readable(path, p);
            let cx = Ctx::new(&s, self.enc, &uri, &readable);
            entry(&cx)
        });
        match std::panic::catch_unwind(run) {
            Ok(e) => Some(e),
            Err(_) => {
                eprintln!("rtsl lsp: indexing {} failed; it is left out of the index", path.display());
                None
            }
        }
    }
}

/// The index entry of an analysed file.
#[allow(deprecated)] // `SymbolInformation::deprecated` must be named to build one.
fn entry(cx: &Ctx) -> Entry {
    let a = cx.a;
    let file = a.sources.get(a.root);
    let conv = Conv { file, enc: cx.enc };
    let symbols = symbols::top_level(&a.ast, a.root)
        .into_iter()
        .map(|(name, kind, span)| SymbolInformation {
            name,
            kind,
            tags: None,
            deprecated: None,
            location: Location { uri: cx.uri.clone(), range: conv.range(span) },
            container_name: file.path.file_name().map(|n| n.to_string_lossy().into_owned()),
        })
        .collect();
    let mut seen: Vec<Symbol> = Vec::new();
    for f in &a.ast.functions {
        let s = Symbol::Function(f.name.name.clone());
        if !seen.contains(&s) {
            seen.push(s);
        }
    }
    for c in &a.ast.constants {
        let s = Symbol::Constant(c.name.name.clone(), a.sources.get(c.span.file).path.clone());
        if !seen.contains(&s) {
            seen.push(s);
        }
    }
    let occurrences = seen
        .into_iter()
        .map(|sym| {
            let occ = navigation::occurrences(a, &sym)
                .into_iter()
                .filter_map(|(span, role)| Some((cx.location(span)?, role)))
                .collect();
            (sym, occ)
        })
        .collect();
    Entry { uri: cx.uri.clone(), reads: a.sources.files().map(|(_, f)| f.path.clone()).collect(), symbols, occurrences }
}

/// The `.rtsl` files under `folders`, at most `max_files`, reading at most
/// `max_dirs` directories (hidden ones, `target` and `node_modules`
/// skipped; symbolic links to directories not followed); why it stopped
/// early, if it did.
pub fn walk(folders: &[PathBuf], max_dirs: usize, max_files: usize) -> (Vec<PathBuf>, Option<String>) {
    let mut out = Vec::new();
    let mut dirs = 0;
    let mut stack: Vec<(PathBuf, usize)> = folders.iter().map(|f| (f.clone(), 0)).collect();
    while let Some((dir, depth)) = stack.pop() {
        if dirs == max_dirs {
            return (out, Some(format!("stopped after reading {max_dirs} directories")));
        }
        dirs += 1;
        let Ok(entries) = std::fs::read_dir(&dir) else { continue };
        for e in entries.flatten() {
            let name = e.file_name();
            let name = name.to_string_lossy();
            if name.starts_with('.') || name == "target" || name == "node_modules" {
                continue;
            }
            let path = e.path();
            match e.file_type() {
                Ok(t) if t.is_dir() && depth < MAX_DEPTH => stack.push((path, depth + 1)),
                Ok(t) if t.is_file() && path.extension().is_some_and(|x| x == "rtsl") => {
                    out.push(path);
                    if out.len() == max_files {
                        return (out, Some(format!("stopped at {max_files} files")));
                    }
                }
                _ => {}
            }
        }
    }
    (out, None)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_walk_is_bounded_in_directories_read() {
        let root = std::env::temp_dir().join(format!("rtsl-walk-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        // A deep chain and a wide fan of empty directories, one shader deep down.
        let mut deep = root.clone();
        for i in 0..40 {
            deep = deep.join(format!("d{i}"));
        }
        std::fs::create_dir_all(&deep).unwrap();
        std::fs::write(root.join("d0/d1/a.rtsl"), "").unwrap();
        std::fs::write(deep.join("too-deep.rtsl"), "").unwrap();
        for i in 0..50 {
            std::fs::create_dir_all(root.join(format!("w{i}"))).unwrap();
        }
        let (files, truncated) = walk(std::slice::from_ref(&root), MAX_DIRS, MAX_FILES);
        assert_eq!(files, vec![root.join("d0/d1/a.rtsl")]);
        assert_eq!(truncated, None);
        let (_, truncated) = walk(std::slice::from_ref(&root), 20, MAX_FILES);
        assert_eq!(truncated.as_deref(), Some("stopped after reading 20 directories"));
        let _ = std::fs::remove_dir_all(&root);
    }
}
