//! The window under Xvfb: it opens on the flame scene, its screenshot holds
//! exactly the picture `rtsl render` makes of the same frame, and an edit of
//! the shader on disk is shown without restarting.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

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

/// The flame scene and its shaders copied into `dir` (so the test may edit them).
fn copy_flame(dir: &Path) -> PathBuf {
    let scene = std::fs::read_to_string(root().join("examples/scenes/flame.toml"))
        .unwrap()
        .replace("../flame.rtsl", "flame.rtsl");
    std::fs::write(dir.join("flame.toml"), scene).unwrap();
    for (from, to) in [("examples/flame.rtsl", "flame.rtsl"), ("examples/scenes/stone.rtsl", "stone.rtsl")] {
        std::fs::copy(root().join(from), dir.join(to)).unwrap();
    }
    dir.join("flame.toml")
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
