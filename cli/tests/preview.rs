//! The window under Xvfb: it opens on the flame scene, its screenshot holds
//! exactly the picture `rtsl render` makes of the same frame; an edit of
//! the shader on disk, or unsaved in an editor (through the language
//! server), is shown without restarting; a thousand random edits streamed
//! to it never break it.

#[path = "support/live.rs"]
mod live;

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

use live::{copy_flame, root, Lsp, Tool, Window};
use rtsl_preview::rng::Rng;
use serde_json::json;

fn decode(path: &Path) -> (u32, u32, Vec<[u8; 4]>) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut r = png::Decoder::new(std::io::Cursor::new(bytes)).read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgba);
    (info.width, info.height, buf.chunks_exact(4).map(|c| [c[0], c[1], c[2], c[3]]).collect())
}

/// Where `small` appears in `big` exactly (top-left corner), if it does.
fn find(big: &(u32, u32, Vec<[u8; 4]>), small: &(u32, u32, Vec<[u8; 4]>)) -> Option<(u32, u32)> {
    let (bw, bh, b) = big;
    let (sw, sh, s) = small;
    (0..bh.saturating_sub(*sh) + 1).flat_map(|y| (0..bw.saturating_sub(*sw) + 1).map(move |x| (x, y))).find(
        |&(x, y)| {
            (0..*sh).all(|j| {
                let row = ((y + j) * bw + x) as usize;
                b[row..row + *sw as usize] == s[(j * sw) as usize..((j + 1) * sw) as usize]
            })
        },
    )
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("window").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn render(scene: &Path, out: &Path) {
    let run = Command::new(env!("CARGO_BIN_EXE_rtsl"))
        .args(["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--size", "200x200", "--time", "1.5"])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
}

/// Runs the preview on the flame copy in `dir`, paused at t = 1.5; after the
/// first frame, `edit` rewrites the flame's source. Returns what it said on
/// standard error; the screenshot is `dir/shot.png`.
fn preview_with_edit(dir: &Path, edit: impl FnOnce(String) -> String) -> Vec<String> {
    let scene = dir.join("flame.toml");
    let shot = dir.join("shot.png");
    let mut child = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1280x800x24"])
        .arg(env!("CARGO_BIN_EXE_rtsl"))
        .args(["preview", scene.to_str().unwrap(), "--size", "200x200", "--time", "1.5", "--paused", "-v"])
        .args(["--screenshot", shot.to_str().unwrap(), "--after", "60"])
        .env("XDG_RUNTIME_DIR", dir)
        .stderr(Stdio::piped())
        .spawn()
        .expect("xvfb-run (Debian: xvfb)");
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let mut seen = Vec::new();
    for line in lines.by_ref() {
        let line = line.unwrap();
        seen.push(line.clone());
        if line == "first frame shown" {
            break;
        }
    }
    assert!(seen.iter().any(|l| l == "first frame shown"), "{seen:?}");
    let source = std::fs::read_to_string(dir.join("flame.rtsl")).unwrap();
    std::fs::write(dir.join("flame.rtsl"), edit(source)).unwrap();
    seen.extend(lines.map(|l| l.unwrap()));
    let status = child.wait().unwrap();
    assert!(status.success(), "{seen:?}");
    seen
}

#[test]
fn the_window_shows_the_rendered_flame_and_follows_an_edit() {
    let dir = scratch("flame");
    let scene = copy_flame(&dir);
    // Hotter flame: the colour constant changed on disk while it runs.
    let seen = preview_with_edit(&dir, |s| s.replace("float FlameTemperature = 0.6;", "float FlameTemperature = 0.9;"));
    assert!(seen.iter().any(|l| l.starts_with("reloaded: 0 problem")), "{seen:?}");
    // The window shows exactly the headless render of the edited scene.
    let expected = dir.join("expected.png");
    render(&scene, &expected);
    let (big, small) = (decode(&dir.join("shot.png")), decode(&expected));
    assert!(find(&big, &small).is_some(), "the screenshot ({}x{}) does not contain the 200x200 render", big.0, big.1);
}

#[test]
fn a_broken_edit_keeps_the_last_good_frame() {
    let dir = scratch("broken");
    let scene = copy_flame(&dir);
    let expected = dir.join("expected.png");
    render(&scene, &expected);
    let seen = preview_with_edit(&dir, |s| s.replace("float FlameTemperature = 0.6;", "float FlameTemperature = ;"));
    assert!(seen.iter().any(|l| l.starts_with("reloaded: ") && !l.starts_with("reloaded: 0 ")), "{seen:?}");
    let (big, small) = (decode(&dir.join("shot.png")), decode(&expected));
    assert!(find(&big, &small).is_some(), "the last good frame is not shown");
}

fn screenshot(tool: &mut Tool, path: &Path) -> (u32, u32, Vec<[u8; 4]>) {
    let answer = tool.request("rtsl/screenshot", json!({ "path": path }), Duration::from_secs(60));
    assert!(answer.get("result").is_some(), "{answer}");
    decode(path)
}

/// `rtsl render` of the flame scene with the flame's source `text`, made in
/// a directory of its own.
fn render_flame(name: &str, text: &str) -> (u32, u32, Vec<[u8; 4]>) {
    let dir = scratch(name);
    let scene = copy_flame(&dir);
    std::fs::write(dir.join("flame.rtsl"), text).unwrap();
    render(&scene, &dir.join("expected.png"));
    decode(&dir.join("expected.png"))
}

#[test]
fn an_unsaved_edit_from_the_language_server_changes_the_pixels() {
    let dir = scratch("unsaved");
    let scene = copy_flame(&dir);
    let flame = dir.join("flame.rtsl");
    let original = std::fs::read_to_string(&flame).unwrap();
    let mut w = Window::open(&scene, &dir);
    let mut tool = Tool::connect(&w.socket);
    let before = screenshot(&mut tool, &dir.join("before.png"));

    // Typed in the editor, not saved: the server forwards the buffer.
    let hotter = original.replace("float FlameTemperature = 0.6;", "float FlameTemperature = 0.9;");
    assert_ne!(hotter, original);
    let mut lsp = Lsp::start(&dir, &dir);
    lsp.open(&flame, &hotter);
    let shown = tool.shown(&flame, 1, Duration::from_secs(60)).expect("the unsaved buffer is never shown");
    assert_eq!(shown["params"]["problems"], json!([]), "{shown}");
    let after = screenshot(&mut tool, &dir.join("after.png"));
    let expected = render_flame("unsaved-expected", &hotter);
    assert!(find(&after, &expected).is_some(), "the window does not show the unsaved edit");
    assert!(find(&before, &expected).is_none(), "the edit did not change the pixels");
    assert_eq!(std::fs::read_to_string(&flame).unwrap(), original, "nothing was written to disk");

    // Broken as typed: the problems are told, the last good frame stays.
    lsp.change(&flame, 2, &hotter.replace("float FlameTemperature = 0.9;", "float FlameTemperature = ;"));
    let shown = tool.shown(&flame, 2, Duration::from_secs(60)).expect("the broken buffer is never reported");
    let problems = shown["params"]["problems"].as_array().unwrap();
    assert!(problems.iter().any(|p| p.as_str().unwrap().contains("flame.rtsl:")), "{shown}");
    assert!(find(&screenshot(&mut tool, &dir.join("broken.png")), &expected).is_some(), "the last good frame is gone");
    assert!(w.close(&mut tool).success(), "{:?}", w.seen);
}

#[test]
fn a_preview_of_a_shader_follows_the_active_editor() {
    let dir = scratch("follow");
    for f in ["applytexture.rtsl", "anisotropic1.rtsl"] {
        std::fs::copy(root().join("examples").join(f), dir.join(f)).unwrap();
    }
    let mut w = Window::open(&dir.join("applytexture.rtsl"), &dir);
    let mut tool = Tool::connect(&w.socket);
    let mut lsp = Lsp::start(&dir, &dir);
    let other = dir.join("anisotropic1.rtsl");
    lsp.activate(&other);
    let input = other.display().to_string();
    let shown = tool.wait(Duration::from_secs(60), |m| m["method"] == "rtsl/shown" && m["params"]["input"] == input);
    let shown = shown.expect("the window does not follow the editor");
    assert_eq!(shown["params"]["problems"], json!([]), "{shown}");
    let shot = screenshot(&mut tool, &dir.join("shot.png"));
    let expected = dir.join("expected.png");
    render(&other, &expected);
    assert!(find(&shot, &decode(&expected)).is_some(), "the window does not show the followed shader");
    assert!(w.close(&mut tool).success(), "{:?}", w.seen);
}

/// The flame's source with one to three random edits: numbers changed
/// (mostly still valid), bytes deleted or inserted, lines doubled.
fn mutate(rng: &mut Rng, text: &str) -> String {
    let mut t = text.as_bytes().to_vec();
    for _ in 0..1 + rng.below(3) {
        let at = rng.below(t.len());
        match rng.below(10) {
            0..=3 => {
                let digits: Vec<usize> = (0..t.len()).filter(|&i| t[i].is_ascii_digit()).collect();
                let i = digits[rng.below(digits.len())];
                t[i] = b'0' + rng.below(10) as u8;
            }
            4 | 5 => {
                let n = 1 + rng.below(20);
                t.drain(at..(at + n).min(t.len()));
            }
            6 | 7 => {
                const BYTES: &[u8] = b"(){};+-*/.,= abxyz019\n";
                for _ in 0..1 + rng.below(4) {
                    let b = BYTES[rng.below(BYTES.len())];
                    t.insert(at, b);
                }
            }
            _ => {
                let start = t[..at].iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
                let end = t[at..].iter().position(|&b| b == b'\n').map_or(t.len(), |i| at + i + 1);
                let line = t[start..end].to_vec();
                t.splice(start..start, line);
            }
        }
    }
    String::from_utf8(t).expect("ASCII source")
}

#[test]
fn a_thousand_random_edits_streamed_never_break_the_window() {
    let dir = scratch("random");
    let scene = copy_flame(&dir);
    let flame = dir.join("flame.rtsl");
    let original = std::fs::read_to_string(&flame).unwrap();
    assert!(original.is_ascii());
    let mut w = Window::open(&scene, &dir);
    let mut tool = Tool::connect(&w.socket);
    let mut rng = Rng::new(0x5eed_f1a3e);
    let mut cache = rtsl_preview::scene::TextureCache::default();
    let (mut valid, mut longest) = (0, 0.0f64);
    let mut last_valid = original.clone();
    let started = std::time::Instant::now();
    for version in 1..=1000i64 {
        let text = mutate(&mut rng, &original);
        tool.buffer(&flame, version, &text);
        // The oracle: the same scene loaded here with that buffer.
        let mut buffers = rtsl_preview::scene::Buffers::default();
        buffers.set(&flame, version, Some(&text));
        if rtsl_preview::scene::load_cached(&scene, &mut cache, &buffers).is_err() {
            continue;
        }
        // Every valid version is shown (the invalid ones before it were
        // streamed without waiting).
        valid += 1;
        let shown = tool.shown(&flame, version, Duration::from_secs(60));
        let shown = shown.unwrap_or_else(|| panic!("valid version {version} never shown: {:?}", w.seen));
        assert_eq!(shown["params"]["problems"], json!([]), "version {version}: {shown}");
        longest = longest.max(shown["params"]["longestFrameMs"].as_f64().unwrap());
        last_valid = text;
    }
    // A broken last version: told, and the last valid frame still shown.
    tool.buffer(&flame, 1001, "surface shader float4 broken(");
    let shown = tool.shown(&flame, 1001, Duration::from_secs(60)).expect("the last version is never reported");
    assert_ne!(shown["params"]["problems"], json!([]), "{shown}");
    longest = longest.max(shown["params"]["longestFrameMs"].as_f64().unwrap());
    let shot = screenshot(&mut tool, &dir.join("last.png"));
    assert!(
        find(&shot, &render_flame("random-expected", &last_valid)).is_some(),
        "the last valid version is not shown"
    );
    eprintln!(
        "1000 edits ({valid} valid) in {:.1} s; longest UI frame {longest:.1} ms",
        started.elapsed().as_secs_f64()
    );
    assert!(valid > 100, "too few valid versions ({valid}) to say much");
    // Responsive: loading and compiling happen on threads, never in a frame.
    assert!(longest < 500.0, "a UI frame took {longest} ms");
    assert!(w.close(&mut tool).success(), "{:?}", w.seen);
}
