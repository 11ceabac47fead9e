//! `rtsl lsp` end to end over JSON-RPC on stdio, one test per area of the
//! protocol; long responses are snapshot-tested.

#[path = "support/lsp_client.rs"]
mod lsp_client;

use std::path::{Path, PathBuf};

use lsp_client::Client;
use serde_json::{json, Value};

const BIN: &str = env!("CARGO_BIN_EXE_rtsl");

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples")
}

fn example(name: &str) -> String {
    std::fs::read_to_string(examples().join(name)).unwrap()
}

#[path = "support/cli.rs"]
mod support;

fn scratch(name: &str) -> PathBuf {
    support::scratch("lsp", name)
}

fn uri(p: &Path) -> String {
    format!("file://{}", p.display())
}

/// The position of the `nth` occurrence of `needle`, UTF-16 columns.
fn pos(text: &str, needle: &str, nth: usize) -> Value {
    let at = text.match_indices(needle).nth(nth).unwrap_or_else(|| panic!("{needle} #{nth}")).0;
    let line = text[..at].matches('\n').count();
    let start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    json!({"line": line, "character": text[start..at].encode_utf16().count()})
}

fn doc(u: &str) -> Value {
    json!({"uri": u})
}

fn at(u: &str, p: Value) -> Value {
    json!({"textDocument": {"uri": u}, "position": p})
}

/// `text` with a list of LSP text edits applied (UTF-16 positions).
fn apply(text: &str, edits: &Value) -> String {
    let offset = |p: &Value| {
        let line = p["line"].as_u64().unwrap() as usize;
        let start: usize = text.split_inclusive('\n').take(line).map(str::len).sum();
        let col = p["character"].as_u64().unwrap() as usize;
        let line_text = &text[start..];
        let mut units = 0;
        for (i, ch) in line_text.char_indices() {
            if units >= col {
                return start + i;
            }
            units += ch.len_utf16();
        }
        text.len()
    };
    let mut edits: Vec<(usize, usize, String)> = edits
        .as_array()
        .unwrap()
        .iter()
        .map(|e| (offset(&e["range"]["start"]), offset(&e["range"]["end"]), e["newText"].as_str().unwrap().to_string()))
        .collect();
    edits.sort_by_key(|e| std::cmp::Reverse((e.0, e.1)));
    let mut out = text.to_string();
    for (s, e, t) in edits {
        out.replace_range(s..e, &t);
    }
    out
}

/// The code actions for `params` once the first one's title carries its
/// error figure (two frames drawn off the server's main loop: the first
/// answer, for a rewrite not measured before, comes without it).
fn actions_with_figure(c: &mut Client, params: Value) -> Value {
    let first = c.request("textDocument/codeAction", params.clone());
    let title = first["result"][0]["title"].as_str().unwrap_or_default().to_string();
    assert!(title.ends_with("(nv30)"), "the first answer comes before the frames are drawn: {title}");
    let mut r = first;
    for _ in 0..600 {
        if r["result"][0]["title"].as_str().is_some_and(|t| t.ends_with(" 8-bit levels")) {
            return r;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
        r = c.request("textDocument/codeAction", params.clone());
    }
    panic!("no error figure in the title: {r}");
}

fn started(caps: Value, options: Value) -> (Client, Value) {
    let mut c = Client::start(BIN);
    let init = c.initialize(caps, options);
    (c, init)
}

/// Semantic tokens as absolute (line, column, length, type, modifiers).
fn decode(data: &Value) -> Vec<[u64; 5]> {
    let data: Vec<u64> = data.as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    let (mut line, mut col) = (0, 0);
    data.chunks(5)
        .map(|t| {
            line += t[0];
            col = if t[0] == 0 { col + t[1] } else { t[1] };
            [line, col, t[2], t[3], t[4]]
        })
        .collect()
}

#[test]
fn capabilities_and_position_encoding() {
    let (c, init) = started(json!({"general": {"positionEncodings": ["utf-8", "utf-16"]}}), Value::Null);
    assert_eq!(init["result"]["capabilities"]["positionEncoding"], "utf-8");
    insta::assert_json_snapshot!("lsp_capabilities", init["result"]["capabilities"]);
    c.shutdown();
    let (c, init) = started(json!({}), Value::Null);
    assert_eq!(init["result"]["capabilities"]["positionEncoding"], "utf-16", "the protocol default");
    assert_eq!(init["result"]["capabilities"]["textDocumentSync"]["change"], 2, "incremental");
    assert!(init["result"]["capabilities"].get("diagnosticProvider").is_none(), "push only");
    c.shutdown();
}

#[test]
fn diagnostics_fixes_hover_definition_tokens_completion_lens_hints() {
    let (mut c, init) = started(json!({}), Value::Null);
    let u = "file:///tmp/rtsl-lsp-test/shader.rtsl";
    // A typo: published as a diagnostic with our code and the did-you-mean.
    let broken =
        "surface shader float4 s(texref t, float4 uv) {\n    float4 surf = texture(t, uv);\n    return sruf;\n}\n";
    c.open(u, broken);
    let d = c.diagnostics(u);
    let diags = d["params"]["diagnostics"].as_array().unwrap().clone();
    assert_eq!(diags.len(), 1, "{diags:?}");
    assert_eq!(diags[0]["code"], "name-undefined");
    assert_eq!(diags[0]["range"]["start"], json!({"line": 2, "character": 11}));
    assert_eq!(d["params"]["version"], 0);

    let r = c.request(
        "textDocument/codeAction",
        json!({"textDocument": doc(u), "range": diags[0]["range"], "context": {"diagnostics": []}}),
    );
    let action = &r["result"][0];
    assert_eq!(action["title"], "replace with `surf`");
    assert_eq!(action["kind"], "quickfix");
    assert_eq!(action["edit"]["changes"][u][0]["newText"], "surf");

    // Fixed as you type (an incremental edit): the diagnostics go away.
    c.notify("textDocument/didChange", json!({"textDocument": {"uri": u, "version": 2}, "contentChanges": [{"range": {"start": {"line": 2, "character": 12}, "end": {"line": 2, "character": 14}}, "text": "ur"}]}));
    let d = c.diagnostics(u);
    assert_eq!(d["params"]["diagnostics"], json!([]));
    assert_eq!(d["params"]["version"], 2);

    let h = c.request("textDocument/hover", at(u, json!({"line": 2, "character": 12})));
    let text = h["result"]["contents"]["value"].as_str().unwrap().to_string();
    assert!(text.contains("`float4`") && text.contains("per **fragment**, in the fragment program"), "{text}");
    assert!(text.contains("`texture` lookups are always per fragment"), "why: {text}");

    let r = c.request("textDocument/definition", at(u, json!({"line": 2, "character": 12})));
    assert_eq!(r["result"]["uri"], u);
    assert_eq!(r["result"]["range"]["start"], json!({"line": 1, "character": 11}));

    // Semantic tokens carry the frequency as a modifier.
    let legend = &init["result"]["capabilities"]["semanticTokensProvider"]["legend"];
    let mods: Vec<&str> = legend["tokenModifiers"].as_array().unwrap().iter().map(|m| m.as_str().unwrap()).collect();
    let bit = |m: &str| 1u64 << mods.iter().position(|x| *x == m).unwrap();
    let r = c.request("textDocument/semanticTokens/full", json!({"textDocument": doc(u)}));
    let tokens: std::collections::HashMap<(u64, u64), [u64; 5]> =
        decode(&r["result"]["data"]).into_iter().map(|t| ((t[0], t[1]), t)).collect();
    assert_eq!(tokens[&(1, 11)][4], bit("declaration") | bit("fragment"), "surf");
    assert_eq!(tokens[&(1, 18)][4], bit("defaultLibrary") | bit("fragment"), "texture");
    assert_eq!(tokens[&(0, 41)][4], bit("declaration") | bit("vertex"), "uv");

    let r = c.request("textDocument/completion", at(u, json!({"line": 2, "character": 11})));
    let items = r["result"].as_array().unwrap();
    let label = |l: &str| items.iter().find(|i| i["label"] == l).cloned();
    assert!(label("surf").is_some() && label("uv").is_some(), "locals and parameters");
    assert!(label("Cl").is_some(), "surface context sees Cl");
    // Documentation comes with `completionItem/resolve`.
    let r = c.request("completionItem/resolve", label("normalize").unwrap());
    let docs = r["result"]["documentation"]["value"].as_str().unwrap_or_default();
    assert!(docs.starts_with("```rtsl\nnormalize (floatN) -> floatN\n```"), "{r}");
    // After `return `: values, not keywords or types.
    assert!(label("fragment").is_none() && label("float4").is_none() && label("return").is_none(), "{items:?}");
    assert!(label("true").is_some());

    let r = c.request("textDocument/codeLens", json!({"textDocument": doc(u)}));
    let title = r["result"][0]["command"]["title"].as_str().unwrap().to_string();
    assert!(
        title.starts_with("nv30 · default_light: vertex ") && title.contains("fragment 2 instr (1 tex)"),
        "{title}"
    );
    assert_eq!(r["result"][0]["range"]["start"], json!({"line": 0, "character": 22}));
    // The lens runs `rtsl.showCost`: where the instructions go, as a message,
    // and the cost report as the command's result.
    let cmd = r["result"][0]["command"].clone();
    assert_eq!(cmd["command"], "rtsl.showCost", "{cmd}");
    let run = c.request("workspace/executeCommand", json!({"command": cmd["command"], "arguments": cmd["arguments"]}));
    assert_eq!(run["result"]["shaders"][0]["shader"], "s", "{run}");
    let m = c.wait(|m| m["method"] == "window/showMessage");
    let text = m["params"]["message"].as_str().unwrap_or_default();
    assert!(
        text.starts_with("`s` (nv30): vertex ")
            && text.contains("the costliest lines: 1 (vertex ")
            && text.contains(", 2 (fragment 2)"),
        "{text}"
    );

    let r = c.request("textDocument/inlayHint", json!({"textDocument": doc(u), "range": {"start": {"line": 0, "character": 0}, "end": {"line": 9, "character": 0}}}));
    let labels: Vec<(u64, u64, String)> = r["result"]
        .as_array()
        .unwrap()
        .iter()
        .map(|h| {
            let p = &h["position"];
            (p["line"].as_u64().unwrap(), p["character"].as_u64().unwrap(), h["label"].as_str().unwrap().to_string())
        })
        .collect();
    // (The texref `t` is always per primitive group: no label, no marker.)
    let want = [(0, 43, ": vertex"), (1, 15, ": fragment"), (1, 31, "⇢ interpolated")];
    assert_eq!(labels, want.map(|(l, c, s)| (l, c, s.to_string())), "uv, surf; uv interpolated");
    // A range selects the hints inside it.
    let r = c.request("textDocument/inlayHint", json!({"textDocument": doc(u), "range": {"start": {"line": 1, "character": 0}, "end": {"line": 1, "character": 28}}}));
    assert_eq!(r["result"].as_array().unwrap().len(), 1);

    // An unknown request gets an error, not a crash.
    assert!(c.request("textDocument/foo", json!({}))["error"].is_object());
    c.notify("textDocument/didClose", json!({"textDocument": doc(u)}));
    assert_eq!(c.diagnostics(u)["params"]["diagnostics"], json!([]), "closing clears");
    c.shutdown();
}

/// An edit after an astral character, in each negotiated encoding.
#[test]
fn incremental_edits_in_utf8_and_utf16() {
    let text = "surface shader float4 s(float4 uv) {\n    float4 surf = uv;\n    return /*𝔵é*/ surf;\n}\n";
    for (encodings, col) in [(json!(["utf-16"]), 19), (json!(["utf-8"]), 22)] {
        let (mut c, init) = started(json!({"general": {"positionEncodings": encodings}}), Value::Null);
        assert_eq!(init["result"]["capabilities"]["positionEncoding"], encodings[0]);
        let u = "file:///tmp/rtsl-lsp-enc/s.rtsl";
        c.open(u, text);
        assert_eq!(c.diagnostics(u)["params"]["diagnostics"], json!([]));
        // `surf` → `sruf` at the encoding's column of `surf`.
        let range = json!({"start": {"line": 2, "character": col + 1}, "end": {"line": 2, "character": col + 3}});
        c.notify(
            "textDocument/didChange",
            json!({"textDocument": {"uri": u, "version": 1}, "contentChanges": [{"range": range, "text": "ru"}]}),
        );
        let d = c.diagnostics(u);
        assert_eq!(d["params"]["diagnostics"][0]["code"], "name-undefined", "{d}");
        assert_eq!(d["params"]["diagnostics"][0]["range"]["start"], json!({"line": 2, "character": col}));
        c.shutdown();
    }
}

#[test]
fn hover_explains_frequency_stage_and_cost() {
    let (mut c, _) = started(json!({}), Value::Null);
    let dir = scratch("hover");
    let (flame, aniso) = (example("flame.rtsl"), example("anisotropic2.rtsl"));
    let (fu, au) = (uri(&dir.join("flame.rtsl")), uri(&dir.join("anisotropic2.rtsl")));
    c.open(&fu, &flame);
    c.open(&au, &aniso);
    let hover = |c: &mut Client, u: &str, text: &str, needle: &str, nth: usize| {
        let r = c.request("textDocument/hover", at(u, pos(text, needle, nth)));
        r["result"]["contents"]["value"].as_str().unwrap().to_string()
    };
    // `framediff` is per draw because `time` is; its line costs nothing on the GPU.
    let h = hover(&mut c, &fu, &flame, "framediff", 1);
    insta::assert_snapshot!("lsp_hover_flame_framediff", h);
    // A per-vertex value, its reasons, and the line's vertex instructions.
    let h = hover(&mut c, &au, &aniso, "surf_uv", 1);
    insta::assert_snapshot!("lsp_hover_aniso_surf_uv", h);
    // A per-light value, computed once per light.
    let h = hover(&mut c, &au, &aniso, "aniso_uv", 1);
    assert!(h.contains("perlight vertex") && h.contains("once for each bound light"), "{h}");
    // Declarations: a variable with its reasons, a shader parameter.
    // One layout for declarations and uses: the declaration as code first.
    let h = hover(&mut c, &fu, &flame, "framediff", 0);
    assert!(
        h.starts_with("```rtsl\nfloat framediff\n```\n\nvariable `framediff` · computed per **primitive group**"),
        "{h}"
    );
    assert!(h.contains("parameter `time` is declared `primitive group`"), "{h}");
    let h = hover(&mut c, &fu, &flame, "uv,", 0);
    assert!(h.starts_with("```rtsl\nfloat4 uv\n```\n\nparameter `uv` of `flame` · computed per **vertex**"), "{h}");
    assert!(h.contains("the default for a `float4` parameter of a surface shader"), "{h}");
    let h = hover(&mut c, &fu, &flame, "fastspline(float", 0);
    assert!(h.starts_with("```rtsl\nfastspline(float) -> float\n```\n\nfunction"), "{h}");
    // An assignment target (not an expression) has its variable's hover.
    let h = hover(&mut c, &fu, &flame, "turb = ", 0);
    assert!(h.starts_with("```rtsl\nfloat turb\n```\n\nvariable `turb` · stored per **fragment**"), "{h}");
    // A call of a user function: its inlined body's instructions, not 0.
    let h = hover(&mut c, &fu, &flame, "noise3D(", 1);
    assert!(h.starts_with("```rtsl\nnoise3D("), "{h}");
    assert!(h.contains("`noise3D`'s inlined body vertex 0, fragment 28 (4 calls in the file)"), "{h}");
    // A literal: its line's cost, nothing dangling.
    let h = hover(&mut c, &fu, &flame, "0.5", 0);
    assert!(h.ends_with("instructions"), "{h}");
    // A computation: its own share of the emitted program (one ADD), and its
    // line's (the ADD, written straight into `T.y`, and the MOV of `u` into `T.x`).
    let h = hover(&mut c, &fu, &flame, "+framediff", 0);
    assert!(h.contains("`float` · computed per **fragment**"), "{h}");
    assert!(
        h.contains(
            "**Cost** (nv30): `flame`: this expression vertex 0, fragment 1; line 71: vertex 0 of 6, fragment 2 of 104"
        ),
        "{h}"
    );
    // A built-in call: documentation and signatures.
    let h = hover(&mut c, &fu, &flame, "texture(noisetex", 0);
    assert!(h.contains("built-in `texture`") && h.contains("texture (texref, float2) -> float4"), "{h}");
    c.shutdown();
}

#[test]
fn inlay_hints_mark_interpolated_and_uploaded_values() {
    let (mut c, _) = started(json!({}), Value::Null);
    let dir = scratch("hints");
    let text = example("flame.rtsl");
    let u = uri(&dir.join("flame.rtsl"));
    c.open(&u, &text);
    let r = c.request("textDocument/inlayHint", json!({"textDocument": doc(&u), "range": {"start": {"line": 60, "character": 0}, "end": {"line": 80, "character": 0}}}));
    let hints: Vec<String> = r["result"]
        .as_array()
        .unwrap()
        .iter()
        .map(|h| format!("{}:{} {}", h["position"]["line"], h["position"]["character"], h["label"].as_str().unwrap()))
        .collect();
    insta::assert_snapshot!("lsp_inlay_hints_flame", hints.join("\n"));
    c.shutdown();
}

#[test]
fn semantic_tokens_range_and_delta() {
    let (mut c, _) = started(json!({}), Value::Null);
    let text = example("flame.rtsl");
    let u = "file:///tmp/rtsl-lsp-tokens/flame.rtsl";
    c.open(u, &text);
    let full = c.request("textDocument/semanticTokens/full", json!({"textDocument": doc(u)}));
    let id = full["result"]["resultId"].as_str().unwrap().to_string();
    let all = decode(&full["result"]["data"]);
    // A range gives the same tokens as the full result, restricted.
    let r = c.request("textDocument/semanticTokens/range", json!({"textDocument": doc(u), "range": {"start": {"line": 61, "character": 0}, "end": {"line": 71, "character": 0}}}));
    let part = decode(&r["result"]["data"]);
    let want: Vec<[u64; 5]> = all.iter().copied().filter(|t| (61..71).contains(&t[0])).collect();
    assert!(!want.is_empty());
    assert_eq!(part, want);
    // An edit, then a delta: applied to the old data it gives the new full data.
    c.notify("textDocument/didChange", json!({"textDocument": {"uri": u, "version": 1}, "contentChanges": [{"range": {"start": {"line": 69, "character": 4}, "end": {"line": 69, "character": 4}}, "text": "float extra = u * 2;\n    "}]}));
    c.diagnostics(u);
    let old: Vec<u64> = full["result"]["data"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    let r =
        c.request("textDocument/semanticTokens/full/delta", json!({"textDocument": doc(u), "previousResultId": id}));
    let edits = r["result"]["edits"].as_array().unwrap();
    assert_eq!(edits.len(), 1);
    let mut data = old.clone();
    let (s, n) = (edits[0]["start"].as_u64().unwrap() as usize, edits[0]["deleteCount"].as_u64().unwrap() as usize);
    let ins: Vec<u64> = edits[0]["data"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    assert!(ins.len() < old.len() / 4, "a small edit, not the whole file");
    data.splice(s..s + n, ins);
    let fresh = c.request("textDocument/semanticTokens/full", json!({"textDocument": doc(u)}));
    let want: Vec<u64> = fresh["result"]["data"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    assert_eq!(data, want);
    // An unknown previous result: the whole tokens instead.
    let r = c
        .request("textDocument/semanticTokens/full/delta", json!({"textDocument": doc(u), "previousResultId": "nope"}));
    assert!(r["result"]["data"].is_array());
    c.shutdown();
}

/// A workspace of three files: a library, a file using it (open) and
/// another using it (on disk only).
fn library_workspace(name: &str) -> (PathBuf, String, String) {
    let dir = scratch(name);
    std::fs::write(
        dir.join("lib.rtsl"),
        "constant float GAIN = 2;\nfloat scale2(float x) {\n    return x * GAIN;\n}\n",
    )
    .unwrap();
    let a = "#include \"lib.rtsl\"\nsurface shader float4 a(float4 uv) {\n    float s = scale2(uv[0]);\n    float t = s + scale2(s);\n    t = t * GAIN;\n    return {s, t, 0, 1};\n}\n";
    std::fs::write(dir.join("a.rtsl"), a).unwrap();
    std::fs::write(
        dir.join("b.rtsl"),
        "#include \"lib.rtsl\"\nsurface shader float4 b(float4 uv) {\n    return {scale2(uv[1]), 0, 0, 1};\n}\n",
    )
    .unwrap();
    std::fs::write(dir.join("other.rtsl"), "float scale2(float x) {\n    return x;\n}\n").unwrap();
    let u = uri(&dir.join("a.rtsl"));
    (dir, u, a.to_string())
}

#[test]
fn navigation_references_and_rename_across_the_workspace() {
    let (dir, u, a) = library_workspace("nav");
    let (mut c, _) = started(json!({}), Value::Null);
    c.send(json!({"jsonrpc": "2.0", "method": "workspace/didChangeWorkspaceFolders", "params": {"event": {"added": [{"uri": uri(&dir), "name": "ws"}], "removed": []}}}));
    c.open(&u, &a);
    assert_eq!(c.diagnostics(&u)["params"]["diagnostics"], json!([]));
    let lib = uri(&dir.join("lib.rtsl"));
    // Definition across the include.
    let r = c.request("textDocument/definition", at(&u, pos(&a, "scale2", 0)));
    assert_eq!(r["result"]["uri"], lib);
    assert_eq!(r["result"]["range"]["start"], json!({"line": 1, "character": 6}));
    // Definition on the `#include` line: the included file.
    let r = c.request("textDocument/definition", at(&u, json!({"line": 0, "character": 12})));
    assert_eq!(r["result"]["uri"], lib);
    assert_eq!(r["result"]["range"]["start"], json!({"line": 0, "character": 0}));
    // The include path is a link to the file.
    let r = c.request("textDocument/documentLink", json!({"textDocument": doc(&u)}));
    assert_eq!(r["result"][0]["target"], lib);
    assert_eq!(
        r["result"][0]["range"],
        json!({"start": {"line": 0, "character": 10}, "end": {"line": 0, "character": 18}})
    );
    // References: the declaration, both calls here, the call in b.rtsl;
    // not other.rtsl's unrelated function of the same name.
    let r = c.request(
        "textDocument/references",
        json!({"textDocument": doc(&u), "position": pos(&a, "scale2", 1), "context": {"includeDeclaration": true}}),
    );
    let mut refs: Vec<String> = r["result"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| {
            format!(
                "{} {}:{}",
                l["uri"].as_str().unwrap().rsplit('/').next().unwrap(),
                l["range"]["start"]["line"],
                l["range"]["start"]["character"]
            )
        })
        .collect();
    refs.sort();
    assert_eq!(refs, ["a.rtsl 2:14", "a.rtsl 3:18", "b.rtsl 2:12", "lib.rtsl 1:6"]);
    // Highlight of a local: its declaration, reads and the write.
    let r = c.request("textDocument/documentHighlight", at(&u, pos(&a, "t = t", 0)));
    let kinds: Vec<(u64, u64)> = r["result"]
        .as_array()
        .unwrap()
        .iter()
        .map(|h| (h["range"]["start"]["line"].as_u64().unwrap(), h["kind"].as_u64().unwrap()))
        .collect();
    assert_eq!(kinds, [(3, 3), (4, 3), (4, 2), (5, 2)], "decl (write), assignment (write), reads");
    // Rename: prepare, refusals, then edits in every file.
    let r = c.request("textDocument/prepareRename", at(&u, pos(&a, "scale2", 0)));
    assert_eq!(r["result"]["placeholder"], "scale2");
    let r = c.request("textDocument/prepareRename", at(&u, pos(&a, "uv[0]", 0)));
    assert_eq!(r["result"]["placeholder"], "uv");
    let r = c.request(
        "textDocument/rename",
        json!({"textDocument": doc(&u), "position": pos(&a, "s ", 0), "newName": "return"}),
    );
    assert!(r["error"]["message"].as_str().unwrap().contains("keyword"), "{r}");
    let r = c
        .request("textDocument/rename", json!({"textDocument": doc(&u), "position": pos(&a, "s ", 0), "newName": "t"}));
    assert!(r["error"]["message"].as_str().unwrap().contains("already declared"), "{r}");
    let r = c.request(
        "textDocument/rename",
        json!({"textDocument": doc(&u), "position": pos(&a, "scale2", 0), "newName": "twice"}),
    );
    let changes = &r["result"]["changes"];
    let count = |f: &str| changes[uri(&dir.join(f))].as_array().map_or(0, |v| v.len());
    assert_eq!((count("a.rtsl"), count("b.rtsl"), count("lib.rtsl"), count("other.rtsl")), (2, 1, 1, 0));
    // `x` would be hidden by scale2's parameter where GAIN is read.
    let r = c.request(
        "textDocument/rename",
        json!({"textDocument": doc(&u), "position": pos(&a, "GAIN", 0), "newName": "x"}),
    );
    assert!(r["error"]["message"].as_str().unwrap().contains("already declared"), "{r}");
    let r = c.request(
        "textDocument/rename",
        json!({"textDocument": doc(&u), "position": pos(&a, "GAIN", 0), "newName": "K"}),
    );
    assert_eq!(
        (r["result"]["changes"][&u].as_array().unwrap().len(), r["result"]["changes"][&lib].as_array().unwrap().len()),
        (1, 2)
    );
    // Symbols of the document, and of the workspace by query.
    let r = c.request("textDocument/documentSymbol", json!({"textDocument": doc(&u)}));
    insta::assert_json_snapshot!("lsp_document_symbols", r["result"]);
    let r = c.request("workspace/symbol", json!({"query": "scl2"}));
    let mut found: Vec<String> = r["result"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| format!("{} in {}", s["name"].as_str().unwrap(), s["containerName"].as_str().unwrap()))
        .collect();
    found.sort();
    assert_eq!(found, ["scale2 in lib.rtsl", "scale2 in other.rtsl"]);
    c.shutdown();
}

#[test]
fn editing_an_included_buffer_updates_its_includers() {
    let (dir, u, a) = library_workspace("deps");
    let (mut c, _) = started(json!({}), Value::Null);
    let lib_path = dir.join("lib.rtsl");
    let lib = uri(&lib_path);
    c.open(&u, &a);
    assert_eq!(c.diagnostics(&u)["params"]["diagnostics"], json!([]));
    c.open(&lib, &std::fs::read_to_string(&lib_path).unwrap());
    // Opening the library republishes its includer (now reading the buffer).
    assert_eq!(c.diagnostics(&u)["params"]["diagnostics"], json!([]));
    // Renaming the function in the (unsaved) library breaks the includer.
    c.notify("textDocument/didChange", json!({"textDocument": {"uri": lib, "version": 1}, "contentChanges": [{"range": {"start": {"line": 1, "character": 6}, "end": {"line": 1, "character": 12}}, "text": "scale3"}]}));
    let d = c.diagnostics(&u);
    let codes: Vec<&str> =
        d["params"]["diagnostics"].as_array().unwrap().iter().map(|d| d["code"].as_str().unwrap()).collect();
    assert_eq!(codes, ["name-undefined-function", "name-undefined-function"], "{d}");
    // Closing the buffer: the includer reads the file on disk again.
    c.notify("textDocument/didClose", json!({"textDocument": doc(&lib)}));
    assert_eq!(c.diagnostics(&u)["params"]["diagnostics"], json!([]));
    c.shutdown();
}

#[test]
fn opening_a_missing_include_resolves_it() {
    let (mut c, _) = started(json!({}), Value::Null);
    let (a, b) = ("file:///tmp/rtsl-lsp-missing/a.rtsl", "file:///tmp/rtsl-lsp-missing/b.rtsl");
    c.open(a, "#include \"b.rtsl\"\nsurface shader float4 s() {\n    return {h(), 0, 0, 1};\n}\n");
    assert_eq!(c.diagnostics(a)["params"]["diagnostics"][0]["code"], "include-not-found");
    // An unsaved buffer with that name: the includer finds it.
    c.open(b, "float h() {\n    return 1;\n}\n");
    assert_eq!(c.diagnostics(a)["params"]["diagnostics"], json!([]));
    c.shutdown();
}

#[test]
fn structure_folding_and_selection() {
    let (mut c, _) = started(json!({}), Value::Null);
    let text = example("flame.rtsl");
    let u = "file:///tmp/rtsl-lsp-structure/flame.rtsl";
    c.open(u, &text);
    let r = c.request("textDocument/foldingRange", json!({"textDocument": doc(u)}));
    let folds: Vec<String> = r["result"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| format!("{}-{} {}", f["startLine"], f["endLine"], f["kind"].as_str().unwrap_or("")))
        .collect();
    insta::assert_snapshot!("lsp_folding_flame", folds.join("\n"));
    // Selection: `time` in `time*0.2` widens to the product, the
    // declaration, the body, the shader.
    let r = c.request(
        "textDocument/selectionRange",
        json!({"textDocument": doc(u), "positions": [pos(&text, "time*0.2", 0)]}),
    );
    let mut chain = Vec::new();
    let mut cur = &r["result"][0];
    while cur.is_object() {
        chain.push(format!(
            "{}:{}-{}:{}",
            cur["range"]["start"]["line"],
            cur["range"]["start"]["character"],
            cur["range"]["end"]["line"],
            cur["range"]["end"]["character"]
        ));
        cur = &cur["parent"];
    }
    assert_eq!(chain, ["69:22-69:26", "69:22-69:30", "69:4-69:31", "63:24-164:1", "60:0-164:1"]);
    c.shutdown();
}

#[test]
fn signature_help_and_include_completion() {
    let dir = scratch("sig");
    std::fs::create_dir_all(dir.join("inc/deep")).unwrap();
    std::fs::write(dir.join("inc/noise.rtsl"), "float n(float x) { return x; }\n").unwrap();
    std::fs::write(dir.join("inc/notes.txt"), "").unwrap();
    std::fs::write(dir.join("common.rtsl"), "").unwrap();
    let (mut c, _) = started(json!({}), json!({"rtsl": {"include": [dir.join("inc")]}}));
    let text = "#include \"\nsurface shader float4 s(float4 uv) {\n    float d = dot(uv, \n}\n";
    let u = uri(&dir.join("s.rtsl"));
    c.open(&u, text);
    let r = c.request("textDocument/completion", at(&u, json!({"line": 0, "character": 10})));
    let mut labels: Vec<&str> = r["result"].as_array().unwrap().iter().map(|i| i["label"].as_str().unwrap()).collect();
    labels.sort();
    assert_eq!(labels, ["common.rtsl", "deep/", "inc/", "noise.rtsl"], "beside the file and in include dirs");
    let r = c.request("textDocument/signatureHelp", at(&u, json!({"line": 2, "character": 22})));
    let h = &r["result"];
    assert_eq!(h["activeParameter"], 1);
    let sig = &h["signatures"][h["activeSignature"].as_u64().unwrap() as usize];
    assert!(sig["label"].as_str().unwrap().starts_with("dot("), "{h}");
    assert!(sig["documentation"].is_string());
    c.shutdown();
}

#[test]
fn formatting_edits_changed_lines_only_and_refuses_broken_text() {
    let (mut c, _) = started(json!({}), Value::Null);
    let u = "file:///tmp/rtsl-lsp-fmt/s.rtsl";
    let messy =
        "// keep me\nsurface shader float4 s(float4 uv){\nfloat4 n=normalize( uv ) ;// and me\n\n\n   return n;}\n";
    c.open(u, messy);
    let opts = json!({"tabSize": 4, "insertSpaces": true});
    let r = c.request("textDocument/formatting", json!({"textDocument": doc(u), "options": opts}));
    let edits = &r["result"];
    let formatted = apply(messy, edits);
    assert_eq!(formatted, rtsl_compiler::format::format(messy).unwrap(), "the same as `rtsl fmt`");
    assert!(formatted.contains("// keep me") && formatted.contains("// and me"), "{formatted}");
    // The client's indentation: tabs, or two spaces.
    let r = c.request(
        "textDocument/formatting",
        json!({"textDocument": doc(u), "options": {"tabSize": 2, "insertSpaces": false}}),
    );
    assert!(apply(messy, &r["result"]).contains("\n\treturn n;\n"), "{r}");
    let r = c.request(
        "textDocument/formatting",
        json!({"textDocument": doc(u), "options": {"tabSize": 2, "insertSpaces": true}}),
    );
    assert!(apply(messy, &r["result"]).contains("\n  return n;\n"), "{r}");
    let first = edits.as_array().unwrap().iter().map(|e| e["range"]["start"]["line"].as_u64().unwrap()).min();
    assert_eq!(first, Some(1), "the unchanged first line is not rewritten");
    // A range: only its lines change.
    let r = c.request("textDocument/rangeFormatting", json!({"textDocument": doc(u), "range": {"start": {"line": 2, "character": 0}, "end": {"line": 2, "character": 5}}, "options": opts}));
    let partial = apply(messy, &r["result"]);
    let (m, p): (Vec<&str>, Vec<&str>) = (messy.lines().collect(), partial.lines().collect());
    assert_eq!((p[0], p[1]), (m[0], m[1]), "lines before the range untouched: {partial:?}");
    assert_eq!(p[2], "    float4 n = normalize(uv); // and me", "{partial:?}");
    assert_eq!(p.last(), m.last(), "lines after the range untouched: {partial:?}");
    // Formatting formatted text changes nothing.
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": u, "version": 1}, "contentChanges": [{"text": formatted}]}),
    );
    let r = c.request("textDocument/formatting", json!({"textDocument": doc(u), "options": opts}));
    assert_eq!(r["result"], json!([]));
    // Broken text is refused with the reason, not mangled.
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": u, "version": 2}, "contentChanges": [{"text": "surface shader float4 s( {"}]}),
    );
    let r = c.request("textDocument/formatting", json!({"textDocument": doc(u), "options": opts}));
    assert_eq!(r["error"]["code"], -32803, "{r}");
    assert!(r["error"]["message"].as_str().unwrap().contains("line 1"), "{r}");
    c.shutdown();
}

#[test]
fn code_actions_fix_and_move_computation_between_stages() {
    let (mut c, _) = started(json!({}), Value::Null);
    let u = "file:///tmp/rtsl-lsp-actions/s.rtsl";
    // A per-light value stored without `perlight`: the fix adds the modifier.
    let text =
        "surface shader float4 s() {\n    fragment float3 l = L;\n    return integrate(Cl * max(dot(N, l), 0));\n}\n";
    c.open(u, text);
    let d = c.diagnostics(u);
    let diag = d["params"]["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .find(|d| d["code"] == "freq-perlight-to-nonperlight")
        .cloned();
    let diag = diag.unwrap_or_else(|| panic!("{d}"));
    let r = c.request(
        "textDocument/codeAction",
        json!({"textDocument": doc(u), "range": diag["range"], "context": {"diagnostics": [diag]}}),
    );
    let fix = r["result"].as_array().unwrap().iter().find(|a| a["title"] == "declare it `perlight`").cloned().unwrap();
    assert_eq!(fix["edit"]["changes"][u][0]["newText"], "perlight ");
    // A per-vertex declaration: "compute per fragment" interpolates its
    // inputs instead of its result, and says what that costs.
    let text = "surface shader float4 s(float4 uv) {\n    float4 n = normalize(uv);\n    return n;\n}\n";
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": u, "version": 1}, "contentChanges": [{"text": text}]}),
    );
    assert_eq!(c.diagnostics(u)["params"]["diagnostics"], json!([]));
    let r = actions_with_figure(
        &mut c,
        json!({"textDocument": doc(u), "range": {"start": {"line": 1, "character": 12}, "end": {"line": 1, "character": 12}}, "context": {"diagnostics": []}}),
    );
    let actions = r["result"].as_array().unwrap();
    assert_eq!(actions.len(), 1, "{actions:?}");
    let edited = apply(text, &actions[0]["edit"]["changes"][u]);
    assert_eq!(edited, "surface shader float4 s(float4 uv) {\n    fragment float4 uv_frag = uv;\n    float4 n = normalize(uv_frag);\n    return n;\n}\n");
    // The change in the title is what `rtsl cost` says of the two texts.
    let cost = |t: &str| {
        let dir = scratch("action-cost");
        std::fs::write(dir.join("s.rtsl"), t).unwrap();
        let out = std::process::Command::new(BIN)
            .args(["cost", "--format", "json"])
            .arg(dir.join("s.rtsl"))
            .output()
            .unwrap();
        let v: Value = serde_json::from_slice(&out.stdout).unwrap();
        let n = |stage: &str| v["cost"][stage]["instructions"].as_i64().unwrap();
        (n("vertex"), n("fragment"))
    };
    let ((v0, f0), (v1, f1)) = (cost(text), cost(&edited));
    assert!(v1 < v0 && f1 > f0, "work moves to the fragment program");
    // The cost change, then how far the picture moves (the default scene,
    // the rewrite in f32 against the original in f64, as `rtsl tune`).
    let title = actions[0]["title"].as_str().unwrap();
    let cost_part = format!(
        "Compute `n` per fragment (interpolate `uv`): vertex −{}, fragment +{} instructions (nv30); max error ",
        v0 - v1,
        f1 - f0
    );
    assert!(title.starts_with(&cost_part) && title.ends_with(" 8-bit levels"), "{title}");
    // A declaration after another on its line: the copy goes before it,
    // the next line indented like this one.
    let text =
        "surface shader float4 s(float4 uv) {\n    float k = 2; float4 n = normalize(uv) * k;\n    return n;\n}\n";
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": u, "version": 3}, "contentChanges": [{"text": text}]}),
    );
    c.diagnostics(u);
    let r = c.request("textDocument/codeAction", json!({"textDocument": doc(u), "range": {"start": pos(text, "n =", 0), "end": pos(text, "n =", 0)}, "context": {"diagnostics": []}}));
    let edited = apply(text, &r["result"][0]["edit"]["changes"][u]);
    assert_eq!(edited, "surface shader float4 s(float4 uv) {\n    float k = 2; fragment float4 uv_frag = uv;\n    float4 n = normalize(uv_frag) * k;\n    return n;\n}\n");
    // A `fragment` declaration of a per-vertex value: "compute per vertex"
    // moves what depends on it to the vertex program (flame's `u`).
    let flame = example("flame.rtsl");
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": u, "version": 4}, "contentChanges": [{"text": flame}]}),
    );
    c.diagnostics(u);
    let r = actions_with_figure(
        &mut c,
        json!({"textDocument": doc(u), "range": {"start": pos(&flame, "fragment float u", 0), "end": pos(&flame, "fragment float u", 0)}, "context": {"diagnostics": []}}),
    );
    let titles: Vec<&str> = r["result"].as_array().unwrap().iter().map(|a| a["title"].as_str().unwrap()).collect();
    assert_eq!(titles.len(), 1, "{titles:?}");
    assert!(
        titles[0].starts_with("Compute `u` per vertex: vertex +") && titles[0].contains("fragment −"),
        "{titles:?}"
    );
    // With the error figure `rtsl tune` measures (the default scene, f32
    // against the original in f64): `u` is linear, so nothing moves.
    assert!(
        titles[0].contains("; max error 1 (p99.9 0) 8-bit levels")
            || titles[0].contains("; max error 0 (p99.9 0) 8-bit levels"),
        "{titles:?}"
    );
    // The flame's hazard (published when the server is idle) has its guard as
    // a quick fix on its line.
    let d = c.diagnostics_with(u, "hazard-div-zero");
    let hazard =
        d["params"]["diagnostics"].as_array().unwrap().iter().find(|d| d["code"] == "hazard-div-zero").cloned();
    let hazard = hazard.expect("the flame's division is reported");
    assert_eq!(hazard["severity"], 2, "a warning");
    assert_eq!(hazard["range"]["start"], pos(&flame, "1.0/sqrt(v)", 0));
    let r = c.request("textDocument/codeAction", json!({"textDocument": doc(u), "range": {"start": pos(&flame, "float x = (1.0", 0), "end": pos(&flame, "float x = (1.0", 0)}, "context": {"diagnostics": []}}));
    let fix = r["result"].as_array().unwrap().iter().find(|a| a["title"] == "keep the divisor at least 1e-6").cloned();
    let edited = apply(&flame, &fix.expect("the guard is offered")["edit"]["changes"][u]);
    assert!(edited.contains("(1.0/max(sqrt(v), 1e-6))"), "the divisor guarded");
    // A rewrite that changes no program is not offered (a copy of an input
    // interpolated either way).
    let text = "surface shader float4 s(float4 uv) {\n    float4 c = uv;\n    return c;\n}\n";
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": u, "version": 5}, "contentChanges": [{"text": text}]}),
    );
    c.diagnostics(u);
    let r = c.request("textDocument/codeAction", json!({"textDocument": doc(u), "range": {"start": pos(text, "c =", 0), "end": pos(text, "c =", 0)}, "context": {"diagnostics": []}}));
    assert_eq!(r["result"], json!([]), "a no-op refactoring: {r}");
    // Quick fixes anywhere on the reported line, not only inside the span.
    let text = "surface shader float4 s(float4 uv) {\n    float4 c = uvv;\n    return c;\n}\n";
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": u, "version": 6}, "contentChanges": [{"text": text}]}),
    );
    c.diagnostics(u);
    for col in [0, 4, 11, 18] {
        let at = json!({"line": 1, "character": col});
        let r = c.request(
            "textDocument/codeAction",
            json!({"textDocument": doc(u), "range": {"start": at, "end": at}, "context": {"diagnostics": []}}),
        );
        let titles: Vec<&str> = r["result"].as_array().unwrap().iter().filter_map(|a| a["title"].as_str()).collect();
        assert!(titles.iter().any(|t| t.contains("`uv`")), "column {col}: {titles:?}");
    }
    c.shutdown();
}

#[test]
fn configuration_drives_lens_limits_and_bindings() {
    let dir = scratch("config");
    std::fs::write(dir.join("rtsl.toml"), "profile = \"arb\"\n[[light]]\nshader = \"simple_light\"\nvalues = { lightcolor = [1, 1, 1, 1], ac = 1, al = 0.01 }\n[budget.fragment]\ninstructions = 3\n").unwrap();
    let text = example("anisotropic2.rtsl");
    let u = uri(&dir.join("anisotropic2.rtsl"));
    let (mut c, _) = started(json!({"workspace": {"configuration": true}}), Value::Null);
    // The server asks for its settings; answer with none at first.
    let req = c.wait(|m| m["method"] == "workspace/configuration");
    assert_eq!(req["params"]["items"][0]["section"], "rtsl");
    c.send(json!({"jsonrpc": "2.0", "id": req["id"], "result": [null]}));
    c.open(&u, &text);
    // rtsl.toml: the arb profile, one simple_light, a fragment budget.
    let d = c.diagnostics_with(&u, "budget-exceeded");
    let codes: Vec<&str> =
        d["params"]["diagnostics"].as_array().unwrap().iter().map(|d| d["code"].as_str().unwrap()).collect();
    assert_eq!(codes, ["budget-exceeded"], "{d}");
    let lens = c.request("textDocument/codeLens", json!({"textDocument": doc(&u)}));
    let title = lens["result"][0]["command"]["title"].as_str().unwrap().to_string();
    assert!(title.starts_with("arb · simple_light: vertex "), "{title}");
    // Client settings override: two lights on nv30.
    c.notify(
        "workspace/didChangeConfiguration",
        json!({"settings": {"rtsl": {"profile": "nv30", "lights": ["simple_light:ac=1", "simple_light:ac=2"]}}}),
    );
    let d = c.diagnostics_with(&u, "budget-exceeded");
    assert!(d["params"]["diagnostics"][0]["message"].as_str().unwrap().contains("(nv30)"), "{d}");
    let lens = c.request("textDocument/codeLens", json!({"textDocument": doc(&u)}));
    let two = lens["result"][0]["command"]["title"].as_str().unwrap().to_string();
    assert!(two.starts_with("nv30 · 2 lights (simple_light, simple_light): vertex "), "{two}");
    // A bad binding is reported on the first line, not silently ignored.
    c.notify("workspace/didChangeConfiguration", json!({"settings": {"rtsl": {"lights": ["no_such_light"]}}}));
    let d = c.diagnostics(&u);
    let bad =
        d["params"]["diagnostics"].as_array().unwrap().iter().find(|d| d["code"] == "bind-unknown-light").cloned();
    assert!(bad.unwrap()["message"].as_str().unwrap().starts_with("configured binding: no light shader"), "{d}");
    c.shutdown();
}

#[test]
fn a_limit_overrun_of_the_configured_profile_is_a_diagnostic() {
    let (mut c, _) = started(json!({}), json!({"rtsl": {"profile": "arb"}}));
    let text = example("flame.rtsl");
    let u = "file:///tmp/rtsl-lsp-limit/flame.rtsl";
    c.open(u, &text);
    assert_eq!(c.diagnostics(u)["params"]["diagnostics"], json!([]), "the analysis at once, limits when idle");
    let d = c.diagnostics_with(u, "limit-profile");
    let over: Vec<&Value> =
        d["params"]["diagnostics"].as_array().unwrap().iter().filter(|d| d["code"] == "limit-profile").collect();
    assert!(!over.is_empty(), "{d}");
    assert_eq!(over[0]["range"]["start"], pos(&text, "flame (", 0), "on the shader's name");
    assert!(over[0]["message"].as_str().unwrap().contains("`arb` allows"), "{d}");
    // The same file on nv30 (the default) fits.
    c.notify("workspace/didChangeConfiguration", json!({"settings": {"rtsl": {"profile": "nv30"}}}));
    assert_eq!(c.diagnostics(u)["params"]["diagnostics"], json!([]));
    // Typing keeps the limit problems in place (moved with the shader's
    // name) until they are recomputed: no flicker.
    c.notify("workspace/didChangeConfiguration", json!({"settings": {"rtsl": {"profile": "arb"}}}));
    let before = c.diagnostics_with(u, "limit-profile")["params"]["diagnostics"].clone();
    c.notify("textDocument/didChange", json!({"textDocument": {"uri": u, "version": 5}, "contentChanges": [{"range": {"start": {"line": 0, "character": 0}, "end": {"line": 0, "character": 0}}, "text": "\n"}]}));
    let d = c.diagnostics(u);
    let moved: Vec<Value> = before
        .as_array()
        .unwrap()
        .iter()
        .map(|x| {
            let mut x = x.clone();
            for end in ["start", "end"] {
                x["range"][end]["line"] = json!(x["range"][end]["line"].as_u64().unwrap() + 1);
            }
            x
        })
        .collect();
    assert_eq!(d["params"]["version"], 5);
    assert_eq!(d["params"]["diagnostics"], json!(moved));
    c.shutdown();
}

#[test]
fn pull_diagnostics_with_result_ids() {
    let (mut c, init) = started(json!({"textDocument": {"diagnostic": {}}}), Value::Null);
    assert_eq!(init["result"]["capabilities"]["diagnosticProvider"]["identifier"], "rtsl");
    let u = "file:///tmp/rtsl-lsp-pull/s.rtsl";
    c.open(u, "surface shader float4 s() {\n    return {1, 2, 3};\n}\n");
    let r = c.request("textDocument/diagnostic", json!({"textDocument": doc(u)}));
    assert_eq!(r["result"]["kind"], "full");
    assert_eq!(r["result"]["items"][0]["code"], "type-mismatch");
    let id = r["result"]["resultId"].clone();
    let r = c.request("textDocument/diagnostic", json!({"textDocument": doc(u), "previousResultId": id}));
    assert_eq!(r["result"]["kind"], "unchanged");
    c.notify("textDocument/didChange", json!({"textDocument": {"uri": u, "version": 1}, "contentChanges": [{"text": "surface shader float4 s() {\n    return {1, 2, 3, 4};\n}\n"}]}));
    let r = c.request("textDocument/diagnostic", json!({"textDocument": doc(u), "previousResultId": id}));
    assert_eq!((r["result"]["kind"].as_str(), r["result"]["items"].as_array().map(Vec::len)), (Some("full"), Some(0)));
    // Nothing was pushed: the first message after these is our response.
    let probe = c.send_request("textDocument/hover", at(u, json!({"line": 0, "character": 0})));
    let next = c.wait(|_| true);
    assert_eq!(next["id"], probe, "{next}");
    c.shutdown();
}

/// Pulled diagnostics get the profile's limits too: computed when the
/// client is quiet, then the client is asked to pull again.
#[test]
fn pulled_diagnostics_are_refreshed_when_limits_arrive() {
    let caps = json!({"textDocument": {"diagnostic": {}}, "workspace": {"diagnostic": {"refreshSupport": true}}});
    let (mut c, _) = started(caps, json!({"rtsl": {"profile": "arb"}}));
    let u = "file:///tmp/rtsl-lsp-pull-refresh/flame.rtsl";
    c.open(u, &example("flame.rtsl"));
    let r = c.request("textDocument/diagnostic", json!({"textDocument": doc(u)}));
    assert_eq!(r["result"]["items"], json!([]), "the analysis at once");
    let id = r["result"]["resultId"].clone();
    let refresh = c.wait(|m| m["method"] == "workspace/diagnostic/refresh");
    c.send(json!({"jsonrpc": "2.0", "id": refresh["id"], "result": null}));
    let r = c.request("textDocument/diagnostic", json!({"textDocument": doc(u), "previousResultId": id}));
    assert_eq!(r["result"]["kind"], "full", "{r}");
    assert!(r["result"]["items"].as_array().unwrap().iter().any(|d| d["code"] == "limit-profile"), "{r}");
    c.shutdown();
}

/// Files changed outside the editor: the server registers a watcher and
/// re-analyses when told.
#[test]
fn watched_files_changing_on_disk_update_diagnostics() {
    let (dir, u, a) = library_workspace("watch");
    let caps = json!({"workspace": {"didChangeWatchedFiles": {"dynamicRegistration": true}}});
    let (mut c, _) = started(caps, Value::Null);
    let reg = c.wait(|m| m["method"] == "client/registerCapability");
    assert_eq!(reg["params"]["registrations"][0]["method"], "workspace/didChangeWatchedFiles");
    c.send(json!({"jsonrpc": "2.0", "id": reg["id"], "result": null}));
    c.open(&u, &a);
    assert_eq!(c.diagnostics(&u)["params"]["diagnostics"], json!([]));
    std::fs::write(dir.join("lib.rtsl"), "constant float GAIN = 2;\n").unwrap();
    c.notify("workspace/didChangeWatchedFiles", json!({"changes": [{"uri": uri(&dir.join("lib.rtsl")), "type": 2}]}));
    let d = c.diagnostics(&u);
    let codes: Vec<&str> =
        d["params"]["diagnostics"].as_array().unwrap().iter().map(|d| d["code"].as_str().unwrap()).collect();
    assert_eq!(codes, ["name-undefined-function", "name-undefined-function"], "{d}");
    c.shutdown();
}

#[test]
fn a_cancelled_request_still_queued_is_not_run() {
    let (mut c, _) = started(json!({}), Value::Null);
    let u = "file:///tmp/rtsl-lsp-cancel/big.rtsl";
    let big = example("flame.rtsl").replace("flame (", "flame0 (");
    let mut lib = String::new();
    for i in 0..60 {
        lib.push_str(&big.replace("flame0", &format!("flame{i}")).replace("float abs(", &format!("float abs{i}(")));
    }
    c.open(u, &lib);
    c.diagnostics(u);
    // One write: a change (slow to analyse), a hover, and its cancellation.
    let frames: String = [
        json!({"jsonrpc": "2.0", "method": "textDocument/didChange", "params": {"textDocument": {"uri": u, "version": 1}, "contentChanges": [{"range": {"start": {"line": 0, "character": 0}, "end": {"line": 0, "character": 0}}, "text": " "}]}}),
        json!({"jsonrpc": "2.0", "id": 777, "method": "textDocument/hover", "params": at(u, json!({"line": 70, "character": 10}))}),
        json!({"jsonrpc": "2.0", "method": "$/cancelRequest", "params": {"id": 777}}),
    ]
    .iter()
    .map(|m| format!("Content-Length: {}\r\n\r\n{m}", m.to_string().len()))
    .collect();
    use std::io::Write;
    let stdin = c.child.stdin.as_mut().unwrap();
    stdin.write_all(frames.as_bytes()).unwrap();
    stdin.flush().unwrap();
    let r = c.wait(|m| m["id"] == 777);
    assert_eq!(r["error"]["code"], -32800, "RequestCancelled: {r}");
    // The server goes on.
    let h = c.request("textDocument/hover", at(u, json!({"line": 70, "character": 10})));
    assert!(h.get("error").is_none());
    c.shutdown();
}

#[test]
fn reads_only_inside_workspace_folders_and_include_paths() {
    let dir = scratch("guard");
    std::fs::create_dir_all(dir.join("ws")).unwrap();
    std::fs::create_dir_all(dir.join("outside")).unwrap();
    std::fs::write(dir.join("outside/secret.rtsl"), "float secret(float x) { return x; }\n").unwrap();
    // A project file in the workspace cannot open the disk for it.
    std::fs::write(dir.join("ws/rtsl.toml"), "include = [\"../outside\", \"/\"]\n").unwrap();
    let text = "#include \"../outside/secret.rtsl\"\nsurface shader float4 s(float4 uv) {\n    return {secret(uv[0]), 0, 0, 1};\n}\n";
    let u = uri(&dir.join("ws/s.rtsl"));
    let mut c = Client::start(BIN);
    c.request(
        "initialize",
        json!({"capabilities": {}, "workspaceFolders": [{"uri": uri(&dir.join("ws")), "name": "ws"}]}),
    );
    c.notify("initialized", json!({}));
    c.open(&u, text);
    let d = c.diagnostics(&u);
    let msg = d["params"]["diagnostics"][0]["message"].as_str().unwrap().to_string();
    assert!(msg.contains("outside the workspace folders"), "{msg}");
    // Include-path completion does not list directories outside either.
    let probe = "#include \"../../\n";
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": u, "version": 1}, "contentChanges": [{"text": probe}]}),
    );
    c.diagnostics(&u);
    let r = c.request("textDocument/completion", at(&u, json!({"line": 0, "character": 16})));
    assert_eq!(r["result"], json!([]), "{r}");
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": u, "version": 2}, "contentChanges": [{"text": text}]}),
    );
    c.diagnostics(&u);
    // Naming the directory as an include path in the settings makes it readable.
    c.notify("workspace/didChangeConfiguration", json!({"settings": {"rtsl": {"include": [dir.join("outside")]}}}));
    assert_eq!(c.diagnostics(&u)["params"]["diagnostics"], json!([]));
    c.shutdown();
}

#[test]
fn custom_requests_compiled_cost_frequencies() {
    let dir = scratch("custom");
    let text = example("flame.rtsl");
    let path = dir.join("flame.rtsl");
    std::fs::write(&path, &text).unwrap();
    let u = uri(&path);
    let (mut c, init) = started(json!({}), Value::Null);
    assert_eq!(init["result"]["capabilities"]["experimental"]["rtsl"]["requests"][0], "rtsl/compiled");
    c.open(&u, &text);
    let r = c.request("rtsl/compiled", json!({"textDocument": doc(&u), "target": "wgsl"}));
    let file = &r["result"]["shaders"][0]["files"][0];
    assert_eq!(file["name"], "flame.wgsl");
    let out: Vec<&str> = file["text"].as_str().unwrap().lines().collect();
    let map = file["sourceMap"].as_array().unwrap();
    assert!(map.len() > 20, "{map:?}");
    let src: Vec<&str> = text.lines().collect();
    for m in map {
        let (o, s) = (m["outputLine"].as_u64().unwrap() as usize, m["line"].as_u64().unwrap() as usize);
        assert_eq!(m["uri"], u);
        assert!(out[o].ends_with(&format!("flame.rtsl:{}", s + 1)), "{}", out[o]);
        assert!(s < src.len());
    }
    let built = std::process::Command::new(BIN).args(["build", "--target", "nv30"]).arg(&path).output().unwrap();
    let r = c.request("rtsl/compiled", json!({"textDocument": doc(&u), "target": "nv30"}));
    let files = r["result"]["shaders"][0]["files"].as_array().unwrap();
    let joined =
        format!("{}# ---- flame.fp1 ----\n{}", files[0]["text"].as_str().unwrap(), files[1]["text"].as_str().unwrap());
    assert_eq!(joined, String::from_utf8_lossy(&built.stdout), "the same programs as `rtsl build`");
    // Assembly maps too: every instruction of the fragment program computes a source line.
    let fp_map = files[1]["sourceMap"].as_array().unwrap();
    let fp_text = files[1]["text"].as_str().unwrap();
    let instructions =
        fp_text.lines().filter(|l| !["!!", "#", "DECLARE", "DEFINE", "END"].iter().any(|p| l.starts_with(p))).count();
    assert_eq!(fp_map.len(), instructions);
    assert!(fp_map.len() >= 100, "{}", fp_map.len());
    assert!(c.request("rtsl/compiled", json!({"textDocument": doc(&u), "target": "hlsl"}))["error"]["message"]
        .as_str()
        .unwrap()
        .contains("targets: wgsl"));
    let r = c.request("rtsl/cost", json!({"textDocument": doc(&u)}));
    let cli = std::process::Command::new(BIN).args(["cost", "--format", "json"]).arg(&path).output().unwrap();
    let cli: Value = serde_json::from_slice(&cli.stdout).unwrap();
    assert_eq!(r["result"]["shaders"][0]["cost"], cli["cost"]);
    let r = c.request("rtsl/frequencies", json!({"textDocument": doc(&u)}));
    let cli = std::process::Command::new(BIN)
        .args(["check", "--emit", "frequencies", "--format", "json"])
        .arg(&path)
        .output()
        .unwrap();
    let cli: Value = serde_json::from_slice(&cli.stdout).unwrap();
    assert_eq!(r["result"], cli);
    c.shutdown();
}

/// Malformed parameters for every method, and notifications about
/// documents never opened: answered with errors or nothing, never a crash.
#[test]
fn malformed_messages_are_answered_not_fatal() {
    let (mut c, init) = started(json!({}), Value::Null);
    let caps = init["result"]["capabilities"].to_string();
    assert!(caps.contains("hoverProvider"));
    let methods = [
        "textDocument/hover",
        "textDocument/completion",
        "textDocument/signatureHelp",
        "textDocument/definition",
        "textDocument/references",
        "textDocument/documentHighlight",
        "textDocument/prepareRename",
        "textDocument/rename",
        "textDocument/documentSymbol",
        "workspace/symbol",
        "textDocument/foldingRange",
        "textDocument/selectionRange",
        "textDocument/formatting",
        "textDocument/rangeFormatting",
        "textDocument/codeLens",
        "textDocument/codeAction",
        "textDocument/inlayHint",
        "textDocument/semanticTokens/full",
        "textDocument/semanticTokens/full/delta",
        "textDocument/semanticTokens/range",
        "textDocument/diagnostic",
        "rtsl/compiled",
        "rtsl/cost",
        "rtsl/frequencies",
    ];
    let unopened = "file:///tmp/rtsl-lsp-never-opened/x.rtsl";
    for m in methods {
        for params in [
            json!(42),
            json!({}),
            json!(null),
            json!({"textDocument": {"uri": unopened}, "position": {"line": 0, "character": 0}, "range": {"start": {"line": 0, "character": 0}, "end": {"line": 9, "character": 9}}, "positions": [], "query": "", "newName": "y", "previousResultId": "1", "context": {"diagnostics": [], "includeDeclaration": true}, "options": {"tabSize": 4, "insertSpaces": true}}),
        ] {
            let r = c.request(m, params.clone());
            let code = r["error"]["code"].as_i64();
            assert!(code != Some(-32603), "{m} {params}: internal error {r}");
        }
    }
    // Notifications with nonsense are ignored.
    for m in [
        "textDocument/didChange",
        "textDocument/didClose",
        "textDocument/didOpen",
        "workspace/didChangeConfiguration",
        "$/cancelRequest",
        "workspace/didChangeWorkspaceFolders",
    ] {
        c.notify(m, json!({"textDocument": {"uri": unopened, "version": 3}, "contentChanges": [{"text": "x"}]}));
        c.notify(m, json!(17));
    }
    // Still serving.
    c.open(unopened, "surface shader float4 s() {\n    return {1, 1, 1, 1};\n}\n");
    assert_eq!(c.diagnostics(unopened)["params"]["diagnostics"], json!([]));
    c.shutdown();
}

/// Thousands of random edits (inserts, deletes, undo; ASCII, é and astral
/// 𝔵), sent as incremental changes in UTF-16, with requests of every kind
/// at random positions: the server answers everything without an internal
/// error, and after each edit its diagnostics are those of a fresh check.
#[test]
fn random_edits_keep_diagnostics_equal_to_a_fresh_check() {
    let corpus = ["flame.rtsl", "anisotropic2.rtsl", "volume.rtsl"];
    let (mut c, _) = started(json!({}), Value::Null);
    let mut seed: u64 = 0x9E3779B97F4A7C15;
    let mut rand = move |n: usize| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed % n.max(1) as u64) as usize
    };
    const ALPHABET: &[&str] = &[
        "a",
        "x",
        "1",
        " ",
        ";",
        "(",
        ")",
        "{",
        "}",
        "=",
        "+",
        "*",
        "\n",
        "é",
        "𝔵",
        "/",
        "[",
        ",",
        "float ",
        "perlight ",
        "uv",
    ];
    const REQUESTS: &[&str] = &[
        "textDocument/hover",
        "textDocument/semanticTokens/full",
        "textDocument/inlayHint",
        "textDocument/completion",
        "textDocument/signatureHelp",
        "textDocument/definition",
        "textDocument/references",
        "textDocument/documentHighlight",
        "textDocument/prepareRename",
        "textDocument/codeAction",
        "textDocument/codeLens",
        "textDocument/documentSymbol",
        "textDocument/foldingRange",
        "textDocument/selectionRange",
        "textDocument/formatting",
        "textDocument/rangeFormatting",
        "textDocument/semanticTokens/range",
    ];
    let steps_per_file = 700;
    for (fi, name) in corpus.iter().enumerate() {
        let path = format!("/tmp/rtsl-lsp-random/{name}");
        let u = format!("file://{path}");
        let mut text = example(name);
        c.open(&u, &text);
        c.diagnostics(&u);
        let mut history: Vec<(usize, usize, String)> = Vec::new(); // (start, inserted len, removed text)
        for step in 1..=steps_per_file {
            let version = (fi * 10_000 + step) as i64;
            let chars: Vec<(usize, char)> = text.char_indices().collect();
            let (start, end, insert) = if rand(6) == 0 && !history.is_empty() {
                // Undo the last edit.
                let (s, len, removed) = history.pop().unwrap();
                (s, s + len, removed)
            } else {
                let i = rand(chars.len() + 1);
                let s = chars.get(i).map_or(text.len(), |c| c.0);
                let e = if rand(2) == 0 { chars.get(i + 1 + rand(3)).map_or(text.len(), |c| c.0) } else { s };
                let ins =
                    if s == e || rand(2) == 0 { ALPHABET[rand(ALPHABET.len())].to_string() } else { String::new() };
                history.push((s, ins.len(), text[s..e].to_string()));
                (s, e, ins)
            };
            let lsp_pos = |off: usize| {
                let line = text[..off].matches('\n').count();
                let ls = text[..off].rfind('\n').map_or(0, |i| i + 1);
                json!({"line": line, "character": text[ls..off].encode_utf16().count()})
            };
            let range = json!({"start": lsp_pos(start), "end": lsp_pos(end)});
            c.notify("textDocument/didChange", json!({"textDocument": {"uri": u, "version": version}, "contentChanges": [{"range": range, "text": insert}]}));
            text.replace_range(start..end, &insert);
            let d = c.diagnostics(&u);
            assert_eq!(d["params"]["version"], version);
            let got: Vec<String> = d["params"]["diagnostics"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| {
                    format!(
                        "{} {}",
                        x["code"].as_str().unwrap_or(""),
                        x["message"].as_str().unwrap().lines().next().unwrap()
                    )
                })
                .collect();
            let fresh = rtsl_compiler::analyze(
                Path::new(&path),
                text.clone(),
                &rtsl_compiler::FsLoader,
                &rtsl_compiler::Options::default(),
            );
            let want: Vec<String> = fresh
                .diagnostics
                .iter()
                .filter(|x| x.primary.span.file == fresh.root)
                .map(|x| {
                    let label = &x.primary.message;
                    let suffix = if label.is_empty() || x.message.contains(label.as_str()) {
                        String::new()
                    } else {
                        format!(" ({label})")
                    };
                    format!("{} {}{suffix}", x.code.as_str(), x.message)
                })
                .collect();
            assert_eq!(got, want, "{name} step {step}:\n{text}");
            if step % 7 == 0 {
                let lines = text.lines().count().max(1);
                let p = json!({"line": rand(lines + 1), "character": rand(50)});
                let q = json!({"line": rand(lines + 1), "character": rand(50)});
                let method = REQUESTS[rand(REQUESTS.len())];
                let params = json!({
                    "textDocument": {"uri": u}, "position": p, "positions": [p, q],
                    "range": {"start": p, "end": q}, "context": {"diagnostics": [], "includeDeclaration": true, "triggerKind": 1, "isRetrigger": false},
                    "options": {"tabSize": 4, "insertSpaces": true},
                });
                let r = c.request(method, params);
                let code = r["error"]["code"].as_i64();
                // Failures are for the user (nothing to rename, cannot format), never internal.
                assert!(code.is_none() || code == Some(-32803), "{method} at {name} step {step}: {r}");
            }
        }
        c.notify("textDocument/didClose", json!({"textDocument": {"uri": u}}));
        c.diagnostics(&u);
    }
    c.shutdown();
}

/// What only compiling finds (an index known once calls are inlined) is a
/// diagnostic in the editor too, as in `rtsl check`.
#[test]
fn errors_only_lowering_finds_are_diagnostics() {
    let (mut c, _) = started(json!({}), Value::Null);
    let text = "float two(float x) { return x * 2; }\nsurface shader float4 s(float4 uv) {\n    return {uv[two(2)], 0, 0, 1};\n}\n";
    let u = "file:///tmp/rtsl-lsp-lowering/s.rtsl";
    c.open(u, text);
    let d = c.diagnostics_with(u, "type-index-range");
    let found: Vec<&Value> =
        d["params"]["diagnostics"].as_array().unwrap().iter().filter(|d| d["code"] == "type-index-range").collect();
    assert_eq!(found.len(), 1, "{d}");
    assert!(found[0]["message"].as_str().unwrap().starts_with("component index 4 is out of range for `float4`"), "{d}");
    assert_eq!(found[0]["range"]["start"], pos(text, "two(2)", 0));
    c.shutdown();
}

fn frame(body: &[u8]) -> Vec<u8> {
    let mut f = format!("Content-Length: {}\r\n\r\n", body.len()).into_bytes();
    f.extend_from_slice(body);
    f
}

/// Frames that cannot be read are skipped, each with a logged error, and
/// the server answers what follows: bad JSON, a JSON array, invalid UTF-8,
/// an empty body, bad and lying lengths, a length of 1e9 with no body (no
/// allocation: the peak memory stays small) and of 99999999999. Ids outside
/// i32 and string ids are answered with the id sent.
#[test]
fn malformed_frames_are_skipped_and_the_server_goes_on() {
    let (mut c, _) = started(json!({}), Value::Null);
    let hover = |id: &str| {
        format!(
            r#"{{"jsonrpc":"2.0","id":{id},"method":"textDocument/hover","params":{{"textDocument":{{"uri":"file:///tmp/x.rtsl"}},"position":{{"line":0,"character":0}}}}}}"#
        )
    };
    let bad: Vec<Vec<u8>> = vec![
        frame(b"{not json"),
        frame(b"[1, 2, 3]"),
        frame(b"\"\xff\xfe\""),
        frame(b""),
        b"Content-Length: -4\r\n\r\n".to_vec(),
        b"Content-Length: abc\r\n\r\n{}".to_vec(),
        b"Content-Type: text/plain\r\n\r\n{}".to_vec(),
        format!("Content-Length: 9000\r\n\r\n{}", hover("1")).into_bytes(),
        b"Content-Length: 1000000000\r\n\r\n".to_vec(),
        b"Content-Length: 99999999999\r\n\r\n".to_vec(),
    ];
    for (i, b) in bad.iter().enumerate() {
        c.send_raw(b);
        let id = 100 + i;
        c.send_raw(&frame(hover(&id.to_string()).as_bytes()));
        let r = c.wait(|m| m["id"] == id);
        assert!(r.get("result").is_some(), "after {:?}: {r}", String::from_utf8_lossy(b));
    }
    for id in ["2147483648", "-2147483649", "\"a string\"", "1.5"] {
        c.send_raw(&frame(hover(id).as_bytes()));
        let want: Value = serde_json::from_str(id).unwrap();
        let r = c.wait(|m| m["id"] == want);
        assert!(r.get("result").is_some(), "{id}: {r}");
    }
    // A request whose method is not a string is answered InvalidRequest.
    c.send_raw(&frame(br#"{"jsonrpc":"2.0","id":77,"method":5}"#));
    let r = c.wait(|m| m["id"] == 77);
    assert_eq!(r["error"]["code"], -32600, "{r}");
    let peak = c.peak_memory_kb();
    assert!(peak < 200_000, "peak memory {peak} kB");
    c.shutdown();
}

/// The transport fuzzed: 10 000 random byte-level frames (truncated,
/// oversized, invalid UTF-8, lying lengths, random bytes), each followed by
/// a well-formed request of a random kind: the server never exits, its peak
/// memory stays bounded, and every well-formed request is answered.
#[test]
fn ten_thousand_random_frames_never_stop_the_server() {
    // Each skipped frame is logged: 10 000 lines kept out of the test output.
    let mut c = Client::start_with(BIN, std::process::Stdio::null());
    c.initialize(json!({}), Value::Null);
    let u = "file:///tmp/rtsl-fuzz/a.rtsl";
    let text = "surface shader float4 s(float4 uv) {\n    float k = uv[0] * 2;\n    return {k, k, k, 1};\n}\n";
    c.open(u, text);
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    let methods =
        ["textDocument/hover", "textDocument/completion", "textDocument/definition", "textDocument/documentSymbol"];
    let count = 10_000;
    for i in 0..count {
        let line = next() % 5;
        let ch = next() % 30;
        let req = json!({"jsonrpc": "2.0", "id": i, "method": methods[(next() % 4) as usize],
            "params": {"textDocument": {"uri": u}, "position": {"line": line, "character": ch}}})
        .to_string();
        let cut = (next() as usize) % req.len();
        let junk: Vec<u8> = (0..next() % 40).map(|_| (next() % 256) as u8).collect();
        let bad: Vec<u8> = match next() % 7 {
            0 => frame(&req.as_bytes()[..cut]),
            1 => format!("Content-Length: {}\r\n\r\n{}", cut, &req[..cut / 2]).into_bytes(),
            2 => format!("Content-Length: {}\r\n\r\n{}", req.len() + 1 + (next() % 200) as usize, &req[..cut])
                .into_bytes(),
            3 => frame(&junk),
            4 => junk.clone(),
            5 => format!("Content-Length: {}\r\n\r\n", 70_000_000 + next() % 1_000_000).into_bytes(),
            _ => {
                let mut b = req.clone().into_bytes();
                b[cut] = 0xff;
                frame(&b)
            }
        };
        // A bad frame must not be able to carry a well-formed request's id.
        let bad = String::from_utf8_lossy(&bad).replace(&format!("\"id\":{i}"), "\"id\":-1").into_bytes();
        c.send_raw(&bad);
        c.send_raw(&frame(req.as_bytes()));
    }
    let mut answered = std::collections::HashSet::new();
    while answered.len() < count as usize {
        let r = c.wait(|m| m.get("method").is_none() && m["id"].as_i64().is_some_and(|i| i >= 0));
        assert!(r.get("result").is_some(), "{r}");
        answered.insert(r["id"].as_i64().unwrap_or(-1));
    }
    let peak = c.peak_memory_kb();
    assert!(peak < 300_000, "peak memory {peak} kB");
    c.shutdown();
}

/// `p`-th percentile of `xs` (sorted here), in milliseconds.
fn percentile(xs: &mut [f64], p: f64) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[((xs.len() as f64 - 1.0) * p).round() as usize]
}

/// A workspace of 1 000 shaders including one library: references come
/// from the background index, a hover sent while the index is still being
/// built is answered at once (the references request waits for the index,
/// not the hover), and a waiting request can be cancelled. The latency
/// bounds here are for the debug build and this test's debug JSON client
/// (the release figures, aims 50 and 10 ms, are the `lsp_latency` bench's);
/// re-analysing the workspace per request took 1.5 s.
#[test]
fn workspace_requests_come_from_an_index_and_never_block() {
    let dir = scratch("index-1000");
    let lib = "float shade_k(float x) {\n    return x * 2;\n}\n";
    std::fs::write(dir.join("lib.rtsl"), lib).unwrap();
    for i in 0..1000 {
        let s = format!(
            "#include \"lib.rtsl\"\nsurface shader float4 s{i}(float4 uv) {{\n    return {{shade_k(uv[0]), {i}, 0, 1}};\n}}\n"
        );
        std::fs::write(dir.join(format!("s{i}.rtsl")), s).unwrap();
    }
    let mut c = Client::start(BIN);
    c.send(json!({"jsonrpc": "2.0", "id": 0, "method": "initialize", "params": {"processId": null, "rootUri": uri(&dir), "capabilities": {"window": {"workDoneProgress": true}}}}));
    c.wait(|m| m["id"] == 0);
    c.notify("initialized", json!({}));
    let lu = uri(&dir.join("lib.rtsl"));
    c.open(&lu, lib);
    let refs = json!({"textDocument": doc(&lu), "position": {"line": 0, "character": 8}, "context": {"includeDeclaration": true}});
    // While the index is built: a references request and a hover behind it.
    let t = std::time::Instant::now();
    let waiting = c.send_request("textDocument/references", refs.clone());
    let cancelled = c.send_request("textDocument/references", refs.clone());
    c.notify("$/cancelRequest", json!({"id": cancelled}));
    let h = c.request("textDocument/hover", at(&lu, json!({"line": 0, "character": 8})));
    let hover_ms = t.elapsed().as_secs_f64() * 1000.0;
    assert!(h["result"]["contents"]["value"].as_str().is_some_and(|v| v.contains("shade_k")), "{h}");
    let r = c.wait(|m| m["id"] == cancelled);
    assert_eq!(r["error"]["code"], -32800, "{r}");
    let r = c.wait(|m| m["id"] == waiting);
    let ms_index = t.elapsed().as_secs_f64() * 1000.0;
    assert_eq!(r["result"].as_array().map(Vec::len), Some(1001), "the declaration and 1 000 calls");
    assert!(hover_ms < ms_index, "the hover ({hover_ms} ms) did not wait for the index ({ms_index} ms)");
    // Progress was reported for the scan.
    let ended = c.wait(|m| m["method"] == "$/progress" && m["params"]["value"]["kind"] == "end");
    assert!(ended["params"]["value"]["message"].as_str().is_some_and(|m| m.starts_with("1001 files")), "{ended}");
    // Warm: references p99, and a hover right after a references request.
    let mut times = Vec::new();
    let mut hovers = Vec::new();
    for _ in 0..50 {
        let t = std::time::Instant::now();
        let r = c.request("textDocument/references", refs.clone());
        times.push(t.elapsed().as_secs_f64() * 1000.0);
        assert_eq!(r["result"].as_array().map(Vec::len), Some(1001));
        let id = c.send_request("textDocument/references", refs.clone());
        let t = std::time::Instant::now();
        c.request("textDocument/hover", at(&lu, json!({"line": 0, "character": 8})));
        hovers.push(t.elapsed().as_secs_f64() * 1000.0);
        c.wait(|m| m["id"] == id);
    }
    let p99 = percentile(&mut times, 0.99);
    let hover_p99 = percentile(&mut hovers, 0.99);
    println!("references on 1 000 shaders: p50 {:.1} ms, p99 {p99:.1} ms; hover behind one: p99 {hover_p99:.1} ms (first answer after {ms_index:.0} ms)", percentile(&mut times, 0.5));
    assert!(p99 < 200.0, "references p99 {p99} ms");
    assert!(hover_p99 < 50.0, "hover behind references p99 {hover_p99} ms");
    // Workspace symbols from the index too.
    let r = c.request("workspace/symbol", json!({"query": "s99"}));
    let names: Vec<&str> = r["result"].as_array().unwrap().iter().filter_map(|s| s["name"].as_str()).collect();
    assert!(names.contains(&"s99") && names.contains(&"s999"), "{names:?}");
    c.shutdown();
}

/// `/` as a workspace folder: the walk reads a bounded number of
/// directories, so requests are answered in bounded time and memory.
#[test]
fn the_root_directory_as_a_folder_is_bounded() {
    let mut c = Client::start(BIN);
    c.send(json!({"jsonrpc": "2.0", "id": 0, "method": "initialize", "params": {"processId": null, "rootUri": "file:///", "capabilities": {}}}));
    c.wait(|m| m["id"] == 0);
    c.notify("initialized", json!({}));
    let u = "file:///tmp/rtsl-root-folder/a.rtsl";
    let text = "float k(float x) {\n    return x;\n}\n";
    c.open(u, text);
    let t = std::time::Instant::now();
    let h = c.request("textDocument/hover", at(u, json!({"line": 0, "character": 6})));
    let hover_ms = t.elapsed().as_secs_f64() * 1000.0;
    assert!(h.get("result").is_some(), "{h}");
    let r = c.request("workspace/symbol", json!({"query": "zzzz-no-such-name"}));
    let all_ms = t.elapsed().as_secs_f64() * 1000.0;
    assert_eq!(r["result"], json!([]), "{r}");
    let peak = c.peak_memory_kb();
    println!("`/` as a folder: hover {hover_ms:.0} ms, workspace symbols after {all_ms:.0} ms, peak {peak} kB");
    assert!(all_ms < 120_000.0, "{all_ms} ms");
    assert!(peak < 600_000, "peak memory {peak} kB");
    c.shutdown();
}

/// Single-file mode (no workspace folders): a project file that links
/// outside the document's directory is not read, so nothing of it is
/// quoted; includes outside get one message whether or not they exist.
#[test]
fn links_and_paths_outside_the_project_are_not_read_or_told_apart() {
    let dir = scratch("symlink-guard");
    let secret = dir.join("secret.txt");
    std::fs::write(&secret, "TOP-SECRET-LINE = 1\n[[light]]\n").unwrap();
    let proj = dir.join("proj");
    std::fs::create_dir_all(&proj).unwrap();
    let link = proj.join("rtsl.toml");
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink(&secret, &link).unwrap();
    let text = "#include \"../secret.txt\"\n#include \"../no-such-file.rtsl\"\nsurface shader float4 s(float4 uv) {\n    return uv;\n}\n";
    let u = uri(&proj.join("s.rtsl"));
    let mut c = Client::start(BIN);
    c.initialize(json!({}), Value::Null);
    c.open(&u, text);
    let d = c.diagnostics(&u);
    let all = d["params"]["diagnostics"].to_string();
    assert!(!all.contains("TOP-SECRET"), "the linked file was quoted: {all}");
    let msgs: Vec<String> = d["params"]["diagnostics"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|d| d["range"]["start"]["line"] == 0 || d["range"]["start"]["line"] == 1)
        .map(|d| {
            let m = d["message"].as_str().unwrap_or_default();
            m.replace("secret.txt", "X").replace("no-such-file.rtsl", "X")
        })
        .collect();
    assert_eq!(msgs.len(), 2, "{all}");
    assert_eq!(msgs[0], msgs[1], "existing and missing outside files are told apart");
    assert!(msgs[0].contains("outside"), "{msgs:?}");
    c.shutdown();
}

/// Unused and unreachable code is tagged `Unnecessary` (editors fade it);
/// a `file://localhost/` URI names the same file as `file:///`.
#[test]
fn unused_code_is_tagged_and_localhost_uris_are_files() {
    let (mut c, _) = started(json!({}), Value::Null);
    let dir = scratch("tags");
    let path = dir.join("t.rtsl");
    let text = "surface shader float4 s(float4 uv, float4 w) {\n    float k = 1;\n    return uv;\n}\n";
    std::fs::write(&path, text).unwrap();
    let u = format!("file://localhost{}", path.display());
    c.open(&u, text);
    let d = c.diagnostics(&u);
    let list = d["params"]["diagnostics"].as_array().unwrap().clone();
    let tagged: Vec<&str> =
        list.iter().filter(|d| d["tags"] == json!([1])).filter_map(|d| d["code"].as_str()).collect();
    assert_eq!(tagged, ["unused-parameter", "unused-variable"], "{list:?}");
    // Definition of `uv` lands in this document, under the URI it was opened with.
    let r = c.request("textDocument/definition", at(&u, json!({"line": 2, "character": 12})));
    assert_eq!(r["result"]["uri"], u, "{r}");
    c.shutdown();
}

/// With a `codeUrl` setting each diagnostic links its code's documentation
/// (`codeDescription`); without one, or with one that names no code, none.
#[test]
fn diagnostics_link_their_codes_documentation_when_configured() {
    let text = "surface shader float4 s(float4 uv) {\n    return uvv;\n}\n";
    let hrefs = |options: Value| {
        let (mut c, _) = started(json!({}), options);
        c.open("file:///tmp/rtsl-code-url/t.rtsl", text);
        let d = c.diagnostics("file:///tmp/rtsl-code-url/t.rtsl");
        c.shutdown();
        let list = d["params"]["diagnostics"].as_array().unwrap().clone();
        assert!(!list.is_empty(), "{d}");
        list.iter().map(|d| d["codeDescription"]["href"].as_str().map(str::to_string)).collect::<Vec<_>>()
    };
    let linked = hrefs(json!({"rtsl": {"codeUrl": "https://example.org/rtsl/codes#{code}"}}));
    assert_eq!(linked[0].as_deref(), Some("https://example.org/rtsl/codes#name-undefined"), "{linked:?}");
    assert!(linked.iter().all(Option::is_some), "{linked:?}");
    assert!(hrefs(Value::Null).iter().all(Option::is_none));
    assert!(hrefs(json!({"rtsl": {"codeUrl": "https://example.org/codes"}})).iter().all(Option::is_none));
}

/// Completion by syntactic place, ranked (locals by proximity, then
/// parameters, constants and functions, built-ins, predefined), expected
/// type first, shadowed predefined names left out, `textEdit`s over the
/// typed word, call snippets where the client takes them.
#[test]
fn completion_is_filtered_by_place_and_ranked() {
    let mut c = Client::start(BIN);
    c.initialize(json!({"textDocument": {"completion": {"completionItem": {"snippetSupport": true}}}}), Value::Null);
    let u = "file:///tmp/rtsl-lsp-complete/c.rtsl";
    let text = "float3 h(float3 a) {\n    return a;\n}\nsurface shader float4 s(float4 uv, float3 col) {\n    float3 T = col;\n    float k = uv[0];\n    float3 x = h(T);\n    \n    return {x, k};\n}\n";
    c.open(u, text);
    c.diagnostics(u);
    let complete = |c: &mut Client, line: u32, character: u32| -> Vec<Value> {
        let r = c.request("textDocument/completion", at(u, json!({"line": line, "character": character})));
        let mut items = r["result"].as_array().cloned().unwrap_or_default();
        items.sort_by(|a, b| a["sortText"].as_str().cmp(&b["sortText"].as_str()));
        items
    };
    let labels =
        |items: &[Value]| items.iter().filter_map(|i| i["label"].as_str().map(str::to_string)).collect::<Vec<_>>();
    // Inside `float3 x = h(T)`, at `T` (line 6, column 17): values only.
    let items = complete(&mut c, 6, 17);
    let l = labels(&items);
    for kw in ["surface", "shader", "return", "float", "vertex"] {
        assert!(!l.iter().any(|x| x == kw), "{kw} in an expression: {l:?}");
    }
    assert_eq!(l.iter().filter(|x| *x == "T").count(), 1, "the local shadows predefined `T`: {l:?}");
    assert!(!l.iter().any(|x| x == "x"), "`x` is not visible in its own initialiser: {l:?}");
    // Ranked: locals, then parameters, functions, built-ins, predefined;
    // `h` takes a float3, so float3 values lead (`T` before the nearer `k`).
    let rank = |name: &str| l.iter().position(|x| x == name).unwrap_or_else(|| panic!("{name} missing: {l:?}"));
    assert!(rank("T") < rank("k") && rank("k") < rank("uv") && rank("uv") < rank("h"), "{l:?}");
    assert!(rank("h") < rank("normalize") && rank("normalize") < rank("N"), "{l:?}");
    // Nearest local first where no type is expected (in `{x, k}`).
    let near = labels(&complete(&mut c, 8, 12));
    let place = |name: &str| near.iter().position(|x| x == name).unwrap_or(usize::MAX);
    assert!(place("x") < place("k") && place("k") < place("T"), "{near:?}");
    // The item replaces the typed word.
    let t = &items[rank("T")];
    assert_eq!(t["textEdit"]["range"]["start"], json!({"line": 6, "character": 17}), "{t}");
    assert_eq!(t["textEdit"]["newText"], "T");
    // Predefined variables with their frequency.
    let n = &items[rank("N")];
    assert_eq!(n["detail"], "float3 · vertex", "{n}");
    // Calls as snippets with their parameters.
    let h = &items[rank("h")];
    assert_eq!(h["textEdit"]["newText"], "h(${1:a})", "{h}");
    assert_eq!(h["insertTextFormat"], 2);
    // The expected type first: after `float3 x = ` float3 values lead each group.
    let text2 = text.replace("    float3 x = h(T);", "    float3 x = ");
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": u, "version": 1}, "contentChanges": [{"text": text2}]}),
    );
    c.diagnostics(u);
    let l = labels(&complete(&mut c, 6, 15));
    let rank = |name: &str| l.iter().position(|x| x == name).unwrap_or_else(|| panic!("{name} missing: {l:?}"));
    assert!(rank("T") < rank("k"), "float3 `T` before float `k`: {l:?}");
    assert!(rank("col") < rank("uv"), "float3 `col` before float4 `uv`: {l:?}");
    // Inside a call: the parameter's type (`h` takes a float3).
    let text3 = text.replace("    float3 x = h(T);", "    float3 x = h(");
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": u, "version": 9}, "contentChanges": [{"text": text3}]}),
    );
    c.diagnostics(u);
    let l = labels(&complete(&mut c, 6, 17));
    let rank = |name: &str| l.iter().position(|x| x == name).unwrap_or_else(|| panic!("{name} missing: {l:?}"));
    assert!(rank("T") < rank("k") && rank("col") < rank("uv"), "float3 first in `h(`: {l:?}");
    c.notify(
        "textDocument/didChange",
        json!({"textDocument": {"uri": u, "version": 2}, "contentChanges": [{"text": text}]}),
    );
    c.diagnostics(u);
    // A statement's start: `return`, types, modifiers and the variables.
    let l = labels(&complete(&mut c, 7, 4));
    assert!(["return", "float3", "fragment", "k", "uv"].iter().all(|w| l.iter().any(|x| x == w)), "{l:?}");
    assert!(!l.iter().any(|x| x == "normalize" || x == "surface"), "{l:?}");
    // Right after a type: a new name, nothing to offer.
    assert!(complete(&mut c, 5, 10).is_empty());
    // Top level: declarations.
    let l = labels(&complete(&mut c, 10, 0));
    assert!(l.iter().any(|x| x == "surface") && !l.iter().any(|x| x == "uv" || x == "normalize"), "{l:?}");
    c.shutdown();
    // A client taking LSP 3.17 item defaults gets the range once, and each
    // item's text only where it is not the label.
    let mut c = Client::start(BIN);
    c.initialize(json!({"textDocument": {"completion": {"completionItem": {"snippetSupport": true}, "completionList": {"itemDefaults": ["editRange"]}}}}), Value::Null);
    c.open(u, text);
    c.diagnostics(u);
    let r = c.request("textDocument/completion", at(u, json!({"line": 6, "character": 17})));
    assert_eq!(r["result"]["itemDefaults"]["editRange"]["start"], json!({"line": 6, "character": 17}), "{r}");
    let items = r["result"]["items"].as_array().unwrap();
    let h = items.iter().find(|i| i["label"] == "h").unwrap();
    assert_eq!(h["textEditText"], "h(${1:a})", "{h}");
    assert!(items.iter().all(|i| i.get("textEdit").is_none()), "no per-item edits");
    let t = items.iter().find(|i| i["label"] == "T").unwrap();
    assert!(t.get("textEditText").is_none(), "{t}");
    c.shutdown();
}

/// A document over the size limit: one `limit-file-size` diagnostic, and
/// the structure requests answer at once with nothing (they scanned the
/// whole text).
#[test]
fn a_document_over_the_size_limit_is_not_scanned() {
    let (mut c, _) = started(json!({}), Value::Null);
    let u = "file:///tmp/rtsl-lsp-huge/huge.rtsl";
    let text = "// x\n".repeat(1_100_000);
    c.open(u, &text);
    let d = c.diagnostics(u);
    assert_eq!(d["params"]["diagnostics"][0]["code"], "limit-file-size", "{d}");
    let t = std::time::Instant::now();
    let r = c.request("textDocument/foldingRange", json!({"textDocument": doc(u)}));
    assert_eq!(r["result"], json!([]), "{r}");
    assert!(t.elapsed() < std::time::Duration::from_secs(2), "{:?}", t.elapsed());
    c.shutdown();
}

/// An unsaved (`untitled:`) document: its includes resolve in the first
/// workspace folder, and without one nothing of the server's working
/// directory is read for it.
#[test]
fn unsaved_documents_never_read_the_working_directory() {
    let dir = scratch("unsaved");
    std::fs::create_dir_all(dir.join("ws")).unwrap();
    std::fs::create_dir_all(dir.join("cwd")).unwrap();
    let lib = "float gain(float x) {\n    return x * 2;\n}\n";
    std::fs::write(dir.join("ws/lib.rtsl"), lib).unwrap();
    std::fs::write(dir.join("cwd/lib.rtsl"), lib).unwrap();
    std::fs::write(dir.join("cwd/rtsl.toml"), "profile = \"no-such-profile\"\n").unwrap();
    let text = "#include \"lib.rtsl\"\nsurface shader float4 s(float4 uv) {\n    return {gain(uv[0]), 0, 0, 1};\n}\n";
    let u = "untitled:Untitled-1";
    // No folder, started in a directory holding lib.rtsl and an rtsl.toml.
    let mut c = Client::start_in(BIN, std::process::Stdio::inherit(), Some(&dir.join("cwd")));
    c.initialize(json!({}), Value::Null);
    c.open(u, text);
    let d = c.diagnostics(u);
    let all = d["params"]["diagnostics"].to_string();
    assert!(all.contains("include-not-found"), "the working directory's lib.rtsl was read: {all}");
    assert!(!all.contains("no-such-profile"), "the working directory's rtsl.toml was read: {all}");
    c.shutdown();
    // With a folder: the include resolves there.
    let mut c = Client::start_in(BIN, std::process::Stdio::inherit(), Some(&dir.join("cwd")));
    c.request(
        "initialize",
        json!({"capabilities": {}, "workspaceFolders": [{"uri": uri(&dir.join("ws")), "name": "ws"}]}),
    );
    c.notify("initialized", json!({}));
    c.open(u, text);
    assert_eq!(c.diagnostics(u)["params"]["diagnostics"], json!([]));
    c.shutdown();
}

/// Flame's hints without noise: texrefs (always per primitive group, a
/// handle) get no frequency label and no "uploaded" marker, and an argument
/// uploaded to a function is marked at its first call with that argument
/// only (noise3D is called four times with the same ones).
#[test]
fn inlay_hints_leave_out_texrefs_and_repeated_uploads() {
    let (mut c, _) = started(json!({}), Value::Null);
    let flame = example("flame.rtsl");
    let u = "file:///tmp/rtsl-lsp-hints/flame.rtsl";
    c.open(u, &flame);
    c.diagnostics(u);
    let r = c.request("textDocument/inlayHint", json!({"textDocument": doc(u), "range": {"start": {"line": 0, "character": 0}, "end": {"line": 999, "character": 0}}}));
    let lines: Vec<&str> = flame.lines().collect();
    let hints: Vec<(String, String)> = r["result"]
        .as_array()
        .unwrap()
        .iter()
        .map(|h| {
            let (l, ch) = (
                h["position"]["line"].as_u64().unwrap() as usize,
                h["position"]["character"].as_u64().unwrap() as usize,
            );
            (lines[l][..ch].to_string(), h["label"].as_str().unwrap().to_string())
        })
        .collect();
    for (before, label) in &hints {
        let word = before.rsplit(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).next().unwrap_or("");
        assert!(!["noisetex", "permutetex", "depthtex"].contains(&word), "a hint after texref `{word}`: {label}");
    }
    let l1 = hints
        .iter()
        .filter(|(b, l)| b.ends_with("L1weight") && b.contains("noise3D") && l.contains("uploaded"))
        .count();
    assert_eq!(l1, 1, "{hints:?}");
    assert!(hints.iter().any(|(b, l)| b.ends_with("v+framediff") && l.contains("uploaded")), "the useful ones stay");
    c.shutdown();
}

/// `Cl` is offered with the frequency of the light bound to the file (a
/// light that samples a texture makes it per fragment).
#[test]
fn completion_shows_cl_at_the_bound_lights_frequency() {
    let dir = scratch("cl-freq");
    std::fs::write(dir.join("rtsl.toml"), "[[light]]\nshader = \"spot\"\n").unwrap();
    let text = "light shader float4 spot(texref cookie) {\n    return texture(cookie, {L[0], L[1]});\n}\nsurface shader float4 s() {\n    return integrate(Cl);\n}\n";
    let path = dir.join("s.rtsl");
    std::fs::write(&path, text).unwrap();
    let u = uri(&path);
    let (mut c, _) = started(json!({}), Value::Null);
    c.open(&u, text);
    c.diagnostics(&u);
    let r = c.request("textDocument/completion", at(&u, json!({"line": 4, "character": 21})));
    let cl = r["result"].as_array().unwrap().iter().find(|i| i["label"] == "Cl").cloned().unwrap_or_default();
    assert_eq!(cl["detail"], "float4 · perlight fragment", "{cl}");
    c.shutdown();
}
