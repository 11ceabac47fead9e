//! The live window's latencies under Xvfb on lavapipe, as JSON on stdout:
//! an unsaved edit typed in the editor (through `rtsl lsp`) until its
//! pixels are on screen, the same edit sent straight to the window's
//! socket, and a parameter set (what a slider does) until it is on screen.
//! "On screen" is the window's `rtsl/shown`, sent at the start of the
//! frame after the one that drew the change (so that frame was painted).
//! Each change waits for the last to be shown, then 200 ms (typing pace:
//! the window is idle when a keystroke arrives, as in an editor; the
//! closed-loop throughput is the window test's thousand streamed edits).
//! Run with `cargo bench -p rtsl --bench live [-- N]` (N edits of each
//! kind, default 40).

#[path = "../tests/support/live.rs"]
mod live;

use std::path::Path;
use std::time::{Duration, Instant};

use live::{copy_flame, Lsp, Tool, Window};
use serde_json::json;

const PACE: Duration = Duration::from_millis(200);

/// Milliseconds each of `n` changes took (`change(i)` returns once it is
/// on screen), one every `PACE` at least.
fn paced(n: usize, mut change: impl FnMut(usize)) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let t = Instant::now();
            change(i);
            let ms = t.elapsed().as_secs_f64() * 1e3;
            std::thread::sleep(PACE);
            ms
        })
        .collect()
}

fn summary(mut ms: Vec<f64>) -> serde_json::Value {
    ms.sort_by(f64::total_cmp);
    let at = |q: f64| ms[((ms.len() - 1) as f64 * q).round() as usize];
    json!({ "n": ms.len(), "p50_ms": at(0.5), "p99_ms": at(0.99), "max_ms": at(1.0) })
}

/// The flame source with its temperature constant set to `k` thousandths.
fn flame_with(original: &str, k: usize) -> String {
    let edited = original.replace("float FlameTemperature = 0.6;", &format!("float FlameTemperature = 0.{k:03};"));
    assert_ne!(edited, original, "the flame's temperature constant moved");
    edited
}

fn main() {
    let n: usize = std::env::args().skip(1).find_map(|a| a.parse().ok()).unwrap_or(40);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("live-bench");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scene = copy_flame(&dir);
    let flame = dir.join("flame.rtsl");
    let original = std::fs::read_to_string(&flame).unwrap();
    let opened = Instant::now();
    let mut w = Window::open(&scene, &dir);
    let first_frame_ms = opened.elapsed().as_secs_f64() * 1e3;
    let mut tool = Tool::connect(&w.socket);
    let limit = Duration::from_secs(30);

    // Typed in the editor: didChange -> server -> socket -> load, pipeline -> frame.
    let mut lsp = Lsp::start(&dir, &dir);
    lsp.open(&flame, &original);
    tool.shown(&flame, 1, limit).expect("the opened buffer is shown");
    let through_server = paced(n, |i| {
        let version = 2 + i as i64;
        lsp.change(&flame, version, &flame_with(&original, 500 + i));
        tool.shown(&flame, version, limit).expect("edit shown");
    });
    // Straight to the socket: the window's own share.
    let direct = paced(n, |i| {
        let version = 10_000 + i as i64;
        tool.buffer(&flame, version, &flame_with(&original, 700 + i));
        tool.shown(&flame, version, limit).expect("edit shown");
    });
    // A slider: the wall's `repeat`, no recompilation.
    let parameter = paced(n, |i| {
        let seq = i as u64 + 1;
        let value = 2.0 + 0.01 * i as f64;
        tool.notify("rtsl/setParameter", json!({ "object": "wall", "name": "repeat", "value": value, "seq": seq }));
        tool.wait(limit, |m| m["method"] == "rtsl/shown" && m["params"]["parameter"] == seq).expect("parameter shown");
    });
    let status = w.close(&mut tool);
    assert!(status.success(), "{:?}", w.seen);
    let out = json!({
        "scene": "examples/scenes/flame.toml at 200x200, Xvfb, lavapipe",
        "first_frame_ms": first_frame_ms,
        "unsaved_edit_through_server": summary(through_server),
        "unsaved_edit_to_socket": summary(direct),
        "parameter_to_pixels": summary(parameter),
    });
    println!("{}", serde_json::to_string_pretty(&out).unwrap());
}
