//! `rtsl lsp` driven by a real client: headless Neovim (0.7 or later) runs
//! `tests/nvim/client.lua`, which opens a copy of `examples/flame.rtsl`,
//! starts the server with `vim.lsp.start_client`, edits the buffer (so
//! Neovim's own change tracking sends incremental `didChange`s), asks for
//! hover and semantic tokens, shuts the server down and writes what happened
//! as JSON. This file checks that JSON against the file's text.
//!
//! Neovim is required: without `nvim` on `PATH` the test fails (CI installs
//! the Debian package, see `scripts/test.sh`).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

const TIMEOUT: Duration = Duration::from_secs(60);
const CLIENT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/nvim/client.lua");
const FLAME: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../examples/flame.rtsl");

fn fresh_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rtsl-nvim-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The last lines of a file, each cut short: for failure messages.
fn tail(path: &Path, n: usize) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let lines: Vec<&str> = text.lines().collect();
    let cut = |l: &&str| -> String { l.chars().take(400).collect() };
    lines[lines.len().saturating_sub(n)..].iter().map(cut).collect::<Vec<_>>().join("\n")
}

/// Runs the Lua client against `file` under headless Neovim, killed after
/// `TIMEOUT`; returns its JSON report.
fn run_nvim(dir: &Path, file: &Path) -> Value {
    if let Err(e) = Command::new("nvim").arg("--version").stdout(Stdio::null()).stderr(Stdio::null()).status() {
        panic!("nvim not found on PATH ({e}): install Neovim 0.7 or later (Debian: apt-get install neovim)");
    }
    let out = dir.join("out.json");
    let (stdout, stderr) = (dir.join("nvim.stdout"), dir.join("nvim.stderr"));
    let xdg = |sub: &str| dir.join("xdg").join(sub);
    let mut child = Command::new("nvim")
        .args(["--headless", "--clean", "-n", "-i", "NONE", "-u", "NONE"])
        // The script quits itself; `cquit` only runs when it could not.
        .args(["-c", "lua dofile(os.getenv('RTSL_CLIENT'))", "-c", "cquit 3"])
        .env("RTSL_CLIENT", CLIENT)
        .env("RTSL_BIN", env!("CARGO_BIN_EXE_rtsl"))
        .env("RTSL_FILE", file)
        .env("RTSL_OUT", &out)
        // Keep Neovim's logs, shada and caches (lsp.log) inside `dir`.
        .env("XDG_CACHE_HOME", xdg("cache"))
        .env("XDG_STATE_HOME", xdg("state"))
        .env("XDG_DATA_HOME", xdg("data"))
        .env("XDG_CONFIG_HOME", xdg("config"))
        .env("NVIM_LOG_FILE", dir.join("nvim.log"))
        .env_remove("NVIM")
        .env_remove("NVIM_LISTEN_ADDRESS")
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&stdout).unwrap())
        .stderr(std::fs::File::create(&stderr).unwrap())
        .spawn()
        .expect("start nvim");
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break Some(s);
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let log = xdg("cache").join("nvim").join("lsp.log");
    let context = || {
        format!(
            "\n--- nvim stdout\n{}\n--- nvim stderr\n{}\n--- {} (tail)\n{}",
            tail(&stdout, 20),
            tail(&stderr, 20),
            log.display(),
            tail(&log, 40)
        )
    };
    let Some(status) = status else { panic!("nvim did not finish within {TIMEOUT:?}{}", context()) };
    let text = std::fs::read_to_string(&out)
        .unwrap_or_else(|e| panic!("nvim ({status}) wrote no report to {}: {e}{}", out.display(), context()));
    let report: Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("report is not JSON ({e}): {text}"));
    if let Some(err) = report.get("error") {
        panic!(
            "the Neovim client failed: {}\npartial report: {}{}",
            err.as_str().unwrap_or(""),
            report["partial"],
            context()
        );
    }
    assert!(status.success(), "nvim exited with {status}{}", context());
    eprintln!("nvim {} drove rtsl lsp in {:.2?}", report["nvim"].as_str().unwrap_or("?"), start.elapsed());
    report
}

/// The 0-based line and the UTF-16 column of `needle`'s first occurrence.
fn locate(text: &str, needle: &str) -> (u64, u64) {
    for (i, line) in text.lines().enumerate() {
        if let Some(c) = line.find(needle) {
            return (i as u64, line[..c].encode_utf16().count() as u64);
        }
    }
    panic!("{needle:?} not in the text");
}

fn range(r: &Value) -> (u64, u64, u64, u64) {
    let n = |v: &Value| v.as_u64().unwrap_or(u64::MAX);
    (n(&r["start"]["line"]), n(&r["start"]["character"]), n(&r["end"]["line"]), n(&r["end"]["character"]))
}

/// Exactly one `name-undefined` error for `name` at (line, start column).
fn assert_undefined(diags: &Value, name: &str, line: u64, col: u64, meant: Option<&str>) {
    let list = diags.as_array().unwrap_or_else(|| panic!("not a list: {diags}"));
    assert_eq!(list.len(), 1, "expected one diagnostic: {diags:#}");
    let d = &list[0];
    assert_eq!(d["code"], "name-undefined", "{d:#}");
    assert_eq!(d["severity"], 1, "an error: {d:#}");
    let end = col + name.encode_utf16().count() as u64;
    assert_eq!(range(&d["range"]), (line, col, line, end), "range of `{name}`: {d:#}");
    let message = d["message"].as_str().unwrap_or("");
    assert!(message.contains(&format!("`{name}`")), "message names `{name}`: {message}");
    if let (Some(meant), true) = (meant, message.contains("did you mean")) {
        assert!(message.contains(meant), "did-you-mean names `{meant}`: {message}");
    }
}

fn assert_empty(report: &Value, key: &str) {
    assert_eq!(report[key], Value::Array(vec![]), "`{key}`: diagnostics not cleared: {:#}", report[key]);
}

/// Semantic tokens as (line, start, length, type, modifiers), absolute.
fn decode(data: &Value) -> Vec<[u64; 5]> {
    let data: Vec<u64> = data.as_array().expect("token data").iter().map(|v| v.as_u64().unwrap()).collect();
    assert!(!data.is_empty(), "no semantic tokens");
    assert_eq!(data.len() % 5, 0, "token data is not a multiple of 5: {}", data.len());
    let (mut line, mut start) = (0, 0);
    data.chunks(5)
        .map(|t| {
            if t[0] > 0 {
                line += t[0];
                start = t[1];
            } else {
                start += t[1];
            }
            [line, start, t[2], t[3], t[4]]
        })
        .collect()
}

#[test]
fn neovim_client_diagnostics_edits_hover_tokens_shutdown() {
    let dir = fresh_dir("flame");
    let file = dir.join("flame.rtsl");
    let text = std::fs::read_to_string(FLAME).expect("examples/flame.rtsl");
    // Written, not copied: the example is read-only in some checkouts.
    std::fs::write(&file, &text).unwrap();
    let r = run_nvim(&dir, &file);

    // (a) didOpen: flame is clean.
    assert_empty(&r, "initial");

    // (b) `edgedensity` misspelt in edgecolor's initializer.
    let (line, col) = locate(&text, "edgedensity;");
    assert_eq!(r["edit_line"], line);
    assert_eq!(r["edited_line_text"], text.lines().nth(line as usize).unwrap().replace("edgedensity;", "edgedenstiy;"));
    assert_undefined(&r["edited"], "edgedenstiy", line, col, Some("edgedensity"));
    assert_eq!(r["edited_version"], r["edited_buf_version"], "diagnostics carry the buffer's version");

    // (c) Hover on a fragment-rate local.
    assert_eq!(r["hover_at"]["line"], locate(&text, "turbscale*turb").0);
    let hover = r["hover"].as_str().unwrap_or_else(|| panic!("no hover text: {}", r["hover"]));
    for part in ["`float`", "computed per", "fragment", "`turbscale`"] {
        assert!(hover.contains(part), "hover lacks {part:?}: {hover}");
    }

    // (d) Semantic tokens, with frequencies as modifiers.
    let modifiers: Vec<&str> =
        r["legend"]["tokenModifiers"].as_array().expect("legend").iter().filter_map(Value::as_str).collect();
    let types: Vec<&str> =
        r["legend"]["tokenTypes"].as_array().expect("legend").iter().filter_map(Value::as_str).collect();
    assert!(modifiers.contains(&"vertex"), "{modifiers:?}");
    let fragment = 1u64 << modifiers.iter().position(|m| *m == "fragment").expect("`fragment` modifier");
    let toks = decode(&r["tokens_edited"]);
    assert!(toks.iter().any(|t| t[4] & fragment != 0), "no token carries `fragment`");
    // turbscale's declaration: a variable, computed per fragment.
    let (tl, tc) = locate(&text, "turbscale =");
    let t = toks.iter().find(|t| t[0] == tl && t[1] == tc).expect("a token on turbscale's declaration");
    assert_eq!((t[2], types[t[3] as usize]), (9, "variable"), "{t:?}");
    assert!(t[4] & fragment != 0, "turbscale is fragment: {t:?}");
    let initial = decode(&r["tokens_initial"]);

    // (e) Undo: clean again, and the server's text is the file's again.
    assert_eq!(r["undone_line_text"], text.lines().nth(line as usize).unwrap());
    assert_empty(&r, "undone");
    assert_eq!(r["undone_version"], r["undone_buf_version"]);
    assert_eq!(decode(&r["tokens_undone"]), initial, "tokens after undo");

    // (f) Lines appended after the last one, then deleted.
    let appended = text.lines().count() as u64 + 2;
    assert_eq!(r["appended_line"], appended);
    assert_undefined(&r["appended"], "bogus", appended, "    return a + ".len() as u64, None);
    assert_empty(&r, "deleted");
    assert_eq!(decode(&r["tokens_deleted"]), initial, "tokens after deleting the appended lines");

    // (g) UTF-16 columns: an astral character (two UTF-16 units) and a
    // Latin-1 one before the misspelt name.
    let edited = text
        .lines()
        .nth(line as usize)
        .unwrap()
        .replace("FlameColor * edgedensity;", "/*\u{1D535}\u{E9}*/ FlameColor * edgedenstiy;");
    assert_eq!(r["utf16_line_text"], edited);
    let ucol = edited[..edited.find("edgedenstiy").unwrap()].encode_utf16().count() as u64;
    assert_eq!(ucol, col + 8, "the comment is 8 UTF-16 units");
    assert_undefined(&r["utf16"], "edgedenstiy", line, ucol, Some("edgedensity"));
    let fcol = edited[..edited.find("FlameColor").unwrap()].encode_utf16().count() as u64;
    assert_eq!(
        (r["utf16_hover_at"]["line"].as_u64(), r["utf16_hover_at"]["character"].as_u64()),
        (Some(line), Some(fcol))
    );
    let h = r["utf16_hover"].as_str().unwrap_or_else(|| panic!("no hover text: {}", r["utf16_hover"]));
    assert!(h.contains("`float3`") && h.contains("`FlameColor`"), "{h}");
    assert_eq!(range(&r["utf16_hover_range"]), (line, fcol, line, fcol + 10), "{}", r["utf16_hover_range"]);
    assert_empty(&r, "restored");
    assert_eq!(decode(&r["tokens_restored"]), initial, "tokens after restoring the line");

    // Shutdown and exit through Neovim's client: the server exits 0.
    assert_eq!(r["stopped"], true, "the server did not exit after shutdown/exit");
    assert_eq!((r["exit"]["code"].as_i64(), r["exit"]["signal"].as_i64()), (Some(0), Some(0)));

    let _ = std::fs::remove_dir_all(&dir);
}
