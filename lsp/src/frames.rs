//! `rtsl/frame`: a rendered frame of the document (the extension's preview
//! pane asks for them, so the picture comes from the server and works over
//! remote connections). The server does not render itself: whoever starts
//! it (the `rtsl` binary) lends it a [`Frames`], and the request runs on a
//! thread of its own so that diagnostics never wait for a picture.

use std::path::PathBuf;

use serde::Deserialize;
use serde_json::Value;

pub const METHOD: &str = "rtsl/frame";

/// One frame to render, with the open documents' text.
#[derive(Debug)]
pub struct FrameRequest {
    /// The shader's file (drawn on the default scene unless `scene` is set).
    pub path: PathBuf,
    /// A scene file (`rtsl.scene/1`) to draw instead.
    pub scene: Option<PathBuf>,
    /// Open documents: path, version and unsaved text.
    pub buffers: Vec<(PathBuf, i32, String)>,
    /// Seconds; `None`: the scene's.
    pub time: Option<f64>,
    pub size: [u32; 2],
    /// Values set in the pane: object (or every object), parameter, value.
    pub params: Vec<(Option<String>, String, Vec<f64>)>,
}

/// What renders frames for the server.
pub trait Frames: Send + Sync {
    /// The `rtsl/frame` result (docs/lsp-extensions.md), or why there is none.
    fn frame(&self, request: FrameRequest) -> Result<Value, String>;

    /// How far the shader at `path` rewritten as `after` draws from `before`
    /// (as `rtsl tune` measures: `after` in f32 against `before` in f64 on
    /// the default scene), as words for an action's title; `None` when it
    /// cannot be drawn or is not measured yet (an implementation measures
    /// off the caller's thread: code actions are answered on the main loop).
    fn error(&self, path: &std::path::Path, before: &str, after: &str) -> Option<String> {
        let _ = (path, before, after);
        None
    }
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct Param {
    object: Option<String>,
    name: String,
    value: Vec<f64>,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct Params {
    text_document: lsp_types::TextDocumentIdentifier,
    scene: Option<String>,
    time: Option<f64>,
    size: Option<[u32; 2]>,
    #[serde(default)]
    params: Vec<Param>,
}

/// The largest side a client may ask for.
pub const MAX_SIDE: u32 = 2048;

/// Reads the request's parameters.
pub fn request(params: Value, buffers: Vec<(PathBuf, i32, String)>) -> Result<FrameRequest, String> {
    let p: Params = serde_json::from_value(params).map_err(|e| e.to_string())?;
    let size = p.size.unwrap_or([256, 256]);
    if size.iter().any(|&s| s == 0 || s > MAX_SIDE) {
        return Err(format!("each side of `size` is 1 to {MAX_SIDE} pixels"));
    }
    if p.params.iter().any(|x| x.value.is_empty() || x.value.len() > 4) {
        return Err("a parameter's `value` is 1 to 4 numbers".into());
    }
    Ok(FrameRequest {
        path: crate::convert::path(&p.text_document.uri),
        scene: p.scene.map(PathBuf::from),
        buffers,
        time: p.time.filter(|t| t.is_finite()),
        size,
        params: p.params.into_iter().map(|x| (x.object, x.name, x.value)).collect(),
    })
}
