//! The window's UI driven headless: egui runs the real frame (the picture
//! read back from a headless renderer instead of lent to a painter), the
//! widgets are found in egui's accessibility tree by role and name, and
//! pointer events are sent at their places.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use eframe::egui;
use egui::accesskit::{Node, Role};
use rtsl_preview::gpu::Renderer;
use rtsl_preview::scene::Source;

use crate::app::Preview;
use crate::save::Edit;
use crate::Options;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

struct Harness {
    ctx: egui::Context,
    app: Preview,
    events: Vec<egui::Event>,
    nodes: Vec<Node>,
}

impl Harness {
    fn new(input: &Path) -> Harness {
        let ctx = egui::Context::default();
        crate::fonts(&ctx).unwrap();
        ctx.enable_accesskit();
        let options = Options {
            input: input.to_path_buf(),
            shader: None,
            size: Some([64, 64]),
            screenshot: None,
            time: Some(1.5),
            paused: true,
            verbose: false,
            profile: "nv30".into(),
            error_view: false,
            listen: false,
        };
        let app = Preview::new(&ctx, options, Renderer::new().unwrap()).unwrap();
        let mut h = Harness { ctx, app, events: Vec::new(), nodes: Vec::new() };
        h.step();
        h.step();
        h
    }

    fn step(&mut self) {
        let raw = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1000.0, 900.0))),
            events: std::mem::take(&mut self.events),
            ..Default::default()
        };
        let app = &mut self.app;
        let mut out = self.ctx.run_ui(raw, |ui| app.frame(ui, None));
        // No painter: the textures are not uploaded anywhere.
        out.textures_delta.clear();
        if let Some(update) = out.platform_output.accesskit_update {
            self.nodes = update.nodes.into_iter().map(|(_, n)| n).collect();
        }
    }

    /// The widget of `role` named `label`.
    fn find(&self, role: Role, label: &str) -> Option<&Node> {
        self.nodes.iter().find(|n| n.role() == role && n.label() == Some(label))
    }

    fn texts(&self) -> Vec<String> {
        self.nodes.iter().filter_map(|n| n.label().or(n.value()).map(str::to_string)).collect()
    }

    fn centre(n: &Node) -> egui::Pos2 {
        let b = n.bounds().expect("a widget has bounds");
        egui::pos2(((b.x0 + b.x1) / 2.0) as f32, ((b.y0 + b.y1) / 2.0) as f32)
    }

    /// A left click at `at`, over two frames (press, release).
    fn click(&mut self, at: egui::Pos2) {
        let button = |pressed| egui::Event::PointerButton {
            pos: at,
            button: egui::PointerButton::Primary,
            pressed,
            modifiers: Default::default(),
        };
        self.events.push(egui::Event::PointerMoved(at));
        self.step();
        self.events.push(button(true));
        self.step();
        self.events.push(button(false));
        self.step();
    }

    /// Steps until `done` holds (threads finish), failing after a minute.
    fn until(&mut self, what: &str, done: impl Fn(&Harness) -> bool) {
        let end = Instant::now() + Duration::from_secs(60);
        while !done(self) {
            assert!(Instant::now() < end, "{what} did not happen: {:?}", self.texts());
            std::thread::sleep(Duration::from_millis(10));
            self.step();
        }
    }
}

fn flame() -> PathBuf {
    root().join("examples/scenes/flame.toml")
}

#[test]
fn the_panel_lists_every_parameter_with_its_type_and_frequency() {
    let h = Harness::new(&flame());
    let texts = h.texts();
    let scene = h.app.scene.as_ref().unwrap();
    for o in &scene.objects {
        assert!(texts.contains(&o.name), "object {} missing: {texts:?}", o.name);
        for (name, ty, level) in o.program.params.iter() {
            assert!(texts.contains(name), "{}.{name} missing", o.name);
            let kind = format!("{ty} · {}", level.as_str());
            assert!(texts.contains(&kind), "{}.{name}: no `{kind}`", o.name);
        }
    }
    // A slider for the float, a colour picker for the colour, a texture picker.
    assert!(h.find(Role::Slider, "repeat").is_some(), "{texts:?}");
    assert!(h.find(Role::ColorWell, "tint").is_some() || h.find(Role::SpinButton, "tint[0]").is_some());
    assert!(texts.iter().any(|t| t == "grain"), "the texture picker shows the texture's name");
    // Costs against the profile's limits.
    assert!(texts.iter().any(|t| t.starts_with("fragment: ") && t.contains("instructions")), "{texts:?}");
    // The scene's hazards, under its ranges (the quad's v, the running clock).
    assert!(texts.contains(&"hazards (3)".to_string()), "{texts:?}");
    assert!(h.app.hazards.iter().any(|l| l.contains("flame.rtsl:114: [hazard-div-zero]")), "{:?}", h.app.hazards);
    assert!(h.app.problems.is_empty(), "hazards are not the frame's problems: {:?}", h.app.problems);
}

#[test]
fn a_slider_changes_the_value_without_recompiling_and_it_can_be_saved() {
    let dir = std::env::temp_dir().join(format!("rtsl-ui-slider-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let scene = std::fs::read_to_string(flame()).unwrap().replace("../flame.rtsl", "flame.rtsl");
    std::fs::write(dir.join("flame.toml"), scene).unwrap();
    std::fs::copy(root().join("examples/flame.rtsl"), dir.join("flame.rtsl")).unwrap();
    std::fs::copy(root().join("examples/scenes/stone.rtsl"), dir.join("stone.rtsl")).unwrap();
    let mut h = Harness::new(&dir.join("flame.toml"));
    let before = h.app.renderer.counters.clone();
    let wall = |h: &Harness| {
        let o = &h.app.scene.as_ref().unwrap().objects[0];
        let i = o.program.params.iter().position(|(n, _, _)| n == "repeat").unwrap();
        match &o.params[i] {
            Some(Source::Value(v)) => crate::save::numbers(v).unwrap()[0],
            other => panic!("{other:?}"),
        }
    };
    assert_eq!(wall(&h), 2.0);
    // A click near the right end of the wall's slider rail (the rail is
    // the slider's first `slider_width` points, its value box follows).
    let slider = h
        .nodes
        .iter()
        .filter(|n| n.role() == Role::Slider && n.label() == Some("repeat"))
        .min_by(|a, b| a.bounds().unwrap().y0.total_cmp(&b.bounds().unwrap().y0))
        .expect("the wall's slider (the first)")
        .clone();
    let b = slider.bounds().unwrap();
    let rail = h.ctx.global_style().spacing.slider_width as f64;
    let at = egui::pos2((b.x0 + rail.min(b.x1 - b.x0) * 0.9) as f32, ((b.y0 + b.y1) / 2.0) as f32);
    h.click(at);
    let after = wall(&h);
    assert!(after > 2.0, "the slider did not move the value ({after})");
    assert!(h.app.edits.iter().any(|e| matches!(e, Edit::Param { object: 0, name, .. } if name == "repeat")));
    assert_eq!(h.app.renderer.counters.pipelines_built, before.pipelines_built, "a value is not a recompilation");
    // Saved back into the scene file.
    let save = Harness::centre(h.find(Role::Button, "save values").expect("the save button"));
    h.click(save);
    let saved: toml::Value = toml::from_str(&std::fs::read_to_string(dir.join("flame.toml")).unwrap()).unwrap();
    let repeat = saved["object"][0]["params"]["repeat"].as_float().unwrap();
    assert!((repeat - after).abs() < 1e-9, "saved {repeat}, set {after}");
}

#[test]
fn a_click_on_the_picture_inspects_that_pixel() {
    let mut h = Harness::new(&flame());
    let picture = h.nodes.iter().find(|n| n.role() == Role::Image).expect("the picture").clone();
    h.click(Harness::centre(&picture));
    h.until("the inspection", |h| h.app.inspecting.is_none() && h.app.inspected.is_some());
    h.step();
    let (at, _, result) = h.app.inspected.as_ref().unwrap();
    let inspection = result.as_ref().unwrap().as_ref().expect("the flame is at the centre");
    assert_eq!(inspection.object, "flame");
    assert!((28..=36).contains(&at[0]) && (28..=36).contains(&at[1]), "{at:?}");
    let texts = h.texts();
    assert!(texts.iter().any(|t| t.starts_with(&format!("pixel {}, {}", at[0], at[1]))), "{texts:?}");
    assert!(texts.iter().any(|t| t.contains("GPU pixel")), "{texts:?}");
    // Every variable, with its stage.
    for v in &inspection.variables {
        assert!(texts.contains(&v.name), "{} not shown", v.name);
        assert!(texts.iter().any(|t| t == v.stage.as_str()));
    }
}

#[test]
fn a_png_file_can_be_bound_to_a_texture_parameter() {
    let mut h = Harness::new(&flame());
    let dir = std::env::temp_dir().join(format!("rtsl-ui-png-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let red = rtsl_preview::image::Image { width: 8, height: 8, pixels: vec![[255, 0, 0, 255]; 64] };
    std::fs::write(dir.join("red.png"), red.png(true).unwrap()).unwrap();
    std::fs::write(dir.join("not.png"), "text").unwrap();
    let grain =
        h.app.scene.as_ref().unwrap().objects[0].program.params.iter().position(|(n, _, _)| n == "grain").unwrap();
    assert!(h.app.load_png(0, grain, &dir.join("not.png")).is_err());
    let before = h.app.revision;
    h.app.load_png(0, grain, &dir.join("red.png")).unwrap();
    let scene = h.app.scene.as_ref().unwrap();
    assert!(matches!(scene.objects[0].params[grain], Some(Source::Texture(i)) if i == scene.textures.len() - 1));
    assert_eq!(scene.textures.last().unwrap().name, dir.join("red.png").display().to_string());
    assert!(h.app.revision > before, "the frame is drawn again");
    h.step();
    assert!(h.app.problems.is_empty(), "{:?}", h.app.problems);
    std::fs::remove_dir_all(&dir).unwrap();
}
