//! The server's own requests (documented in docs/lsp-extensions.md):
//! `rtsl/compiled` (generated code per target with a source map),
//! `rtsl/cost` and `rtsl/frequencies`.

use rtsl_compiler::backend::{artifacts, Artifact};
use serde::Serialize;
use serde_json::{json, Value};

use super::Ctx;

/// The server's own requests, advertised under the `rtsl` experimental
/// capability and documented one section each in docs/lsp-extensions.md.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Request {
    Compiled,
    Cost,
    Frequencies,
}

impl Request {
    pub const ALL: [Request; 3] = [Request::Compiled, Request::Cost, Request::Frequencies];

    pub fn method(self) -> &'static str {
        match self {
            Request::Compiled => "rtsl/compiled",
            Request::Cost => "rtsl/cost",
            Request::Frequencies => "rtsl/frequencies",
        }
    }

    pub fn from_method(m: &str) -> Option<Request> {
        Request::ALL.into_iter().find(|r| r.method() == m)
    }

    /// Answers the request for the document of `cx`.
    pub fn answer(self, cx: &Ctx, target: &str, shader: Option<&str>) -> Result<Value, String> {
        match self {
            Request::Compiled => compiled(cx, target, shader),
            Request::Cost => cost(cx, shader),
            Request::Frequencies => frequencies(cx, shader),
        }
    }
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct MapEntry {
    /// 0-based line of the generated text.
    output_line: usize,
    uri: String,
    /// 0-based source line.
    line: usize,
}

#[derive(Serialize)]
#[serde(rename_all = "camelCase")]
struct File {
    name: String,
    text: String,
    source_map: Vec<MapEntry>,
}

/// `// flame.rtsl:12` (WGSL, GLSL) or `# flame.rtsl:12` (ARB, NV) at a
/// line's end names its source line.
fn source_map(cx: &Ctx, text: &str) -> Vec<MapEntry> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let Some(pos) = line.rfind("// ").map(|p| p + 3).or_else(|| line.rfind("# ").map(|p| p + 2)) else { continue };
        let Some((file, n)) = line[pos..].trim().rsplit_once(':') else { continue };
        let Ok(n) = n.parse::<usize>() else { continue };
        let found = cx.a.sources.files().find(|(_, f)| f.path.file_name().is_some_and(|x| x.to_string_lossy() == file));
        let Some(uri) = found.and_then(|(id, _)| cx.uri_of(id)) else { continue };
        out.push(MapEntry { output_line: i, uri: uri.as_str().to_string(), line: n.saturating_sub(1) });
    }
    out
}

fn shader_costs(cx: &Ctx, shader: Option<&str>) -> Result<Vec<std::rc::Rc<crate::snapshot::ShaderCost>>, String> {
    if cx.a.errors() > 0 {
        return Err(format!("the file has {} error(s)", cx.a.errors()));
    }
    let all: Vec<_> = cx.s.costs().into_iter().filter(|c| shader.is_none_or(|n| c.program.shader == n)).collect();
    if all.is_empty() {
        return Err(match shader {
            Some(n) => format!("no surface shader `{n}` that compiles in this file"),
            None => "no surface shader that compiles in this file".to_string(),
        });
    }
    Ok(all)
}

fn compiled(cx: &Ctx, target: &str, shader: Option<&str>) -> Result<Value, String> {
    let t = Artifact::from_name(target).ok_or_else(|| {
        let names: Vec<&str> = Artifact::ALL.iter().map(|a| a.name()).collect();
        format!("unknown target `{target}`; targets: {}", names.join(", "))
    })?;
    let mut shaders = Vec::new();
    for c in shader_costs(cx, shader)? {
        match artifacts(&c.program, &cx.a.sources, t) {
            Ok(files) => {
                let files: Vec<File> = files
                    .into_iter()
                    .map(|(name, text)| File { source_map: source_map(cx, &text), name, text })
                    .collect();
                shaders.push(json!({"shader": c.program.shader, "target": t.name(), "files": files}));
            }
            // The assembly profiles cannot express every shader.
            Err(e) => shaders
                .push(json!({"shader": c.program.shader, "target": t.name(), "files": [], "error": e.to_string()})),
        }
    }
    Ok(json!({ "shaders": shaders }))
}

fn cost(cx: &Ctx, shader: Option<&str>) -> Result<Value, String> {
    let list: Vec<Value> =
        shader_costs(cx, shader)?.iter().map(|c| json!({"shader": c.program.shader, "cost": c.cost})).collect();
    // The profile's limits, so that a client can show the counts against them.
    let limits = rtsl_compiler::backend::cost::profile(&cx.s.config.profile)
        .map(|p| json!({ "vertex": p.vertex, "fragment": p.fragment }));
    Ok(json!({ "profile": cx.s.config.profile, "limits": limits, "shaders": list }))
}

fn frequencies(cx: &Ctx, shader: Option<&str>) -> Result<Value, String> {
    let s = cx.a.select_shader(shader)?;
    serde_json::to_value(rtsl_compiler::freqmap::build(cx.a, s)).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::Request;

    #[test]
    fn every_request_is_documented_and_every_documented_one_exists() {
        let doc = include_str!("../../../docs/lsp-extensions.md");
        let documented: Vec<&str> =
            doc.lines().filter_map(|l| l.strip_prefix("## `rtsl/")?.strip_suffix('`')).collect();
        // The document's own requests, then `rtsl/frame` (answered by a renderer).
        let served: Vec<&str> = Request::ALL
            .iter()
            .map(|r| r.method())
            .chain([crate::frames::METHOD])
            .map(|m| &m["rtsl/".len()..])
            .collect();
        assert_eq!(documented, served, "docs/lsp-extensions.md sections vs the server's requests");
    }
}
