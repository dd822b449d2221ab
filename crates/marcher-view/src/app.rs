//! The window: its state, one sub-state per concern — the [`Document`] (scene, file,
//! saved state, undo), the [`PreviewState`] (renderer, texture, readouts), the
//! [`ExportState`] and the [`Dialogs`] — and the frame that draws the menu, the side
//! panel, the picture and the status line. The dialogs are in `dialogs.rs`, the keyboard
//! and mouse in `input.rs`.

use crate::dialogs::{Dialog, Dialogs, ExportState, Pending};
use crate::document::Document;
use crate::picture::PreviewState;
use crate::timeline::{self, TimelineState};
use crate::{ViewOptions, bench, files, panel};
use eframe::egui::{self, Color32, Vec2};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Width of the side panel, in points: room for the widest row of the field
/// descriptions' widgets.
pub const PANEL_WIDTH: f32 = 360.0;
/// Height of the menu bar and the status line together, in points.
pub const BARS_HEIGHT: f32 = 64.0;
/// About the timeline's height (a row of controls and a row per track), added to a first
/// window for an animated scene.
pub const TIMELINE_HEIGHT: f32 = 90.0;

/// The state of `--bench`.
struct Bench {
    /// Frame of the path shown last; `None` while waiting for the first full picture.
    index: Option<usize>,
    started: Instant,
    path_started: Option<Instant>,
    first_frame: Option<Duration>,
    full_frame: Option<Duration>,
    preview_size: Option<(u32, u32)>,
}

pub(crate) struct ViewerApp {
    /// The scene, its file and its history.
    pub(crate) doc: Document,
    /// The progressive picture and the status line's readouts.
    pub(crate) preview: PreviewState,
    /// PNG export: the size asked for and the export running.
    pub(crate) export: ExportState,
    /// The dialog open and the file browser.
    pub(crate) dialogs: Dialogs,
    /// The status line's message, and whether it is an error.
    message: Option<(String, bool)>,
    clipboard: Option<arboard::Clipboard>,
    /// The scenes of the Presets menu, relative to `scenes_dir`.
    presets: Vec<PathBuf>,
    scenes_dir: Option<PathBuf>,
    bench: Option<Bench>,
    /// Whether to log pictures and events on stderr (`MARCHER_VIEW_LOG=1`).
    pub(crate) log: bool,
    /// Whether the window is closing (no more questions).
    pub(crate) quitting: bool,
    window_title: String,
    /// Frames left in which the window is resized so the picture gets the scene's size.
    fit_frames: u32,
    /// The timeline panel: playing, the field to key, the key selected.
    pub(crate) timeline: TimelineState,
}

/// Prints `marcher-view: <line>` on stderr when `enabled`.
pub(crate) fn log_line(enabled: bool, line: impl FnOnce() -> String) {
    if enabled {
        eprintln!("marcher-view: {}", line());
    }
}

impl ViewerApp {
    pub(crate) fn new(cc: &eframe::CreationContext<'_>, opts: ViewOptions) -> Self {
        Self::with_context(cc.egui_ctx.clone(), opts)
    }

    /// The app drawing into `ctx` (a window's, or a headless one in tests).
    fn with_context(ctx: egui::Context, opts: ViewOptions) -> Self {
        let scenes_dir = files::scenes_dir();
        let presets = scenes_dir
            .as_deref()
            .map(files::presets)
            .unwrap_or_default();
        let start_dir = opts
            .path
            .as_deref()
            .and_then(Path::parent)
            .filter(|p| !p.as_os_str().is_empty())
            .map(Path::to_path_buf)
            .or_else(|| std::env::current_dir().ok())
            .unwrap_or_else(|| PathBuf::from("."));
        let export_size = (opts.scene.image.width, opts.scene.image.height);
        let mut app = ViewerApp {
            doc: Document::animated(opts.scene, opts.animation, opts.path, opts.path_is_toml),
            preview: PreviewState::new(move || ctx.request_repaint()),
            export: ExportState::new(export_size),
            dialogs: Dialogs::new(start_dir),
            message: None,
            clipboard: None,
            presets,
            scenes_dir,
            bench: opts.bench.then(|| Bench {
                index: None,
                started: Instant::now(),
                path_started: None,
                first_frame: None,
                full_frame: None,
                preview_size: None,
            }),
            log: opts.log,
            quitting: false,
            window_title: String::new(),
            fit_frames: if opts.bench { 0 } else { 4 },
            timeline: TimelineState::default(),
        };
        for w in opts.warnings {
            app.say(w, false);
        }
        app
    }

    /// Shows `text` in the status line (in red if it is an `error`).
    pub(crate) fn say(&mut self, text: impl Into<String>, error: bool) {
        let text = text.into();
        log_line(self.log, || format!("message: {text}"));
        self.message = Some((text, error));
    }

    /// Replaces the scene by the one in `path` (asking first about unsaved changes).
    pub(crate) fn open(&mut self, path: PathBuf, ask: bool) {
        if ask && self.doc.dirty() {
            self.dialogs.current = Some(Dialog::Unsaved(Pending::Open(path)));
            return;
        }
        match files::open(&path) {
            Ok(o) => {
                self.export.size = (o.scene.image.width, o.scene.image.height);
                let warnings = self.doc.replace(o);
                self.say(format!("opened {}", path.display()), false);
                for w in warnings {
                    self.say(w, false);
                }
            }
            Err(e) => self.say(e, true),
        }
    }

    /// Saves to the scene's own file if it is TOML, else asks for a name.
    pub(crate) fn save(&mut self) -> bool {
        match (&self.doc.path, self.doc.path_is_toml) {
            (Some(p), true) => {
                let p = p.clone();
                self.save_as(p)
            }
            _ => {
                self.dialogs.browser.name = self.doc.toml_name();
                self.dialogs.current = Some(Dialog::SaveAs);
                false
            }
        }
    }

    /// Saves the scene as TOML to `path`, which becomes its file.
    pub(crate) fn save_as(&mut self, path: PathBuf) -> bool {
        match self.doc.save_to(path.clone()) {
            Ok(()) => {
                self.say(format!("saved {}", path.display()), false);
                true
            }
            Err(e) => {
                self.say(e, true);
                false
            }
        }
    }

    /// Copies the scene, as TOML, to the clipboard.
    pub(crate) fn copy_toml(&mut self) {
        let text = files::scene_toml(&self.doc.scene, self.doc.animation.as_ref());
        if self.clipboard.is_none() {
            match arboard::Clipboard::new() {
                Ok(c) => self.clipboard = Some(c),
                Err(e) => return self.say(format!("no clipboard: {e}"), true),
            }
        }
        let result = self.clipboard.as_mut().map(|c| c.set_text(text));
        match result {
            Some(Ok(())) => self.say("scene TOML copied to the clipboard", false),
            Some(Err(e)) => self.say(format!("cannot copy: {e}"), true),
            None => {}
        }
    }

    /// Closes the window, asking nothing more.
    pub(crate) fn quit(&mut self, ctx: &egui::Context) {
        self.quitting = true;
        log_line(self.log, || "closing".into());
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
    }

    /// Takes a finished preview pass into the texture, and reports a failed render.
    fn take_frames(&mut self, ctx: &egui::Context) {
        if let Some(e) = self.preview.previewer.take_error() {
            self.say(format!("render failed: {e}"), true);
        }
        self.preview.take_frame(ctx, self.log);
    }

    fn menu(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| self.file_menu(ui));
            ui.menu_button("Edit", |ui| {
                let doc = &mut self.doc;
                if ui
                    .add_enabled(doc.history.can_undo(), egui::Button::new("Undo  (Ctrl+Z)"))
                    .clicked()
                {
                    doc.history.undo(&mut doc.scene);
                }
                if ui
                    .add_enabled(
                        doc.history.can_redo(),
                        egui::Button::new("Redo  (Ctrl+Shift+Z)"),
                    )
                    .clicked()
                {
                    doc.history.redo(&mut doc.scene);
                }
                ui.separator();
                if ui
                    .add_enabled(doc.animation.is_none(), egui::Button::new("Animate"))
                    .on_hover_text("Give the scene an [animation] of 48 frames at 24 fps and show the timeline, to key its fields and camera")
                    .clicked()
                {
                    timeline::animate(doc);
                }
            });
            ui.menu_button("View", |ui| {
                if ui.button("Reset camera  (R)").clicked() {
                    self.doc.scene.camera = self.doc.home.clone();
                }
                ui.label("Orbit: left drag · pan: right or middle drag · zoom: wheel");
                ui.label("Fly: W A S D, Q E (Shift: faster) · reset: R");
            });
        });
    }

    fn file_menu(&mut self, ui: &mut egui::Ui) {
        if ui.button("Open…  (Ctrl+O)").clicked() {
            self.dialogs.current = Some(Dialog::Open);
        }
        ui.menu_button("Presets", |ui| self.presets_menu(ui));
        ui.separator();
        if ui.button("Save  (Ctrl+S)").clicked() {
            self.save();
        }
        if ui.button("Save as…").clicked() {
            self.dialogs.browser.name = "scene.toml".into();
            self.dialogs.current = Some(Dialog::SaveAs);
        }
        if ui.button("Export PNG…  (Ctrl+E)").clicked() {
            self.open_export_dialog();
        }
        if ui.button("Copy scene TOML  (Ctrl+Shift+C)").clicked() {
            self.copy_toml();
        }
        ui.separator();
        if ui.button("Quit  (Ctrl+Q)").clicked() {
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }

    fn presets_menu(&mut self, ui: &mut egui::Ui) {
        egui::ScrollArea::vertical()
            .max_height(480.0)
            .show(ui, |ui| {
                let mut chosen = None;
                for p in &self.presets {
                    if ui.button(p.display().to_string()).clicked() {
                        chosen = Some(p.clone());
                    }
                }
                if let (Some(p), Some(dir)) = (chosen, &self.scenes_dir) {
                    let path = dir.join(p);
                    self.open(path, true);
                }
                if self.presets.is_empty() {
                    ui.label("no scenes/ folder found");
                }
            });
    }

    fn status(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            self.preview.status(ui);
            if let Some(e) = &self.preview.scene_error {
                ui.separator();
                ui.colored_label(ui.visuals().error_fg_color, e);
            } else if let Some((m, error)) = &self.message {
                ui.separator();
                if *error {
                    ui.colored_label(ui.visuals().error_fg_color, m);
                } else {
                    ui.label(m);
                }
            }
        });
    }

    /// The picture and, but for the bench, the mouse camera controls.
    fn picture(&mut self, ui: &mut egui::Ui) {
        let bench = self.bench.is_some();
        let placed = self.preview.paint(ui, &self.doc.scene.image, bench);
        if !bench {
            self.picture_mouse(ui, &placed);
        }
    }

    /// In the first frames, resizes the window so the picture area is the scene's image
    /// size (the seed's WindowSize): the panels' sizes are known only once drawn.
    fn fit_window(&mut self, ctx: &egui::Context) {
        if self.fit_frames == 0 {
            return;
        }
        self.fit_frames -= 1;
        let ppp = ctx.pixels_per_point();
        let image = &self.doc.scene.image;
        let [w, h] = crate::picture_size(image.width, image.height);
        let want = Vec2::new(w, h) / ppp;
        let Some(inner) = ctx.input(|i| i.viewport().inner_rect) else {
            return;
        };
        let delta = want - self.preview.available;
        if delta.x.abs() >= 0.5 || delta.y.abs() >= 0.5 {
            ctx.send_viewport_cmd(egui::ViewportCommand::InnerSize(inner.size() + delta));
        }
    }

    fn bench_step(&mut self, ctx: &egui::Context) {
        let Some(b) = &mut self.bench else {
            return;
        };
        let Some(s) = &self.preview.shown else {
            ctx.request_repaint();
            return;
        };
        let f = &s.frame;
        if f.request != self.preview.request_id {
            return;
        }
        match b.index {
            None => {
                b.first_frame.get_or_insert(b.started.elapsed());
                if f.pass.scale == 1 {
                    b.full_frame = Some(b.started.elapsed());
                    b.index = Some(0);
                    b.path_started = Some(Instant::now());
                }
            }
            Some(i) => {
                if i > 0 {
                    b.preview_size.get_or_insert((f.width, f.height));
                }
                if i + 1 >= bench::FRAMES {
                    let secs = b
                        .path_started
                        .map(|t| t.elapsed().as_secs_f64())
                        .unwrap_or(0.0);
                    let fps = (bench::FRAMES - 1) as f64 / secs.max(1e-9);
                    let (pw, ph) = b.preview_size.unwrap_or((f.width, f.height));
                    let (w, h) = (self.doc.scene.image.width, self.doc.scene.image.height);
                    println!(
                        "bench: {} frames of the camera path in {secs:.2} s: {fps:.1} frames per second while moving ({w}×{h}, preview passes {pw}×{ph})",
                        bench::FRAMES - 1,
                    );
                    println!(
                        "bench: first picture after {:.0} ms, full resolution after {:.0} ms",
                        b.first_frame.unwrap_or_default().as_secs_f64() * 1e3,
                        b.full_frame.unwrap_or_default().as_secs_f64() * 1e3,
                    );
                    self.bench = None;
                    self.quit(ctx);
                    return;
                }
                b.index = Some(i + 1);
            }
        }
        if let Some(i) = b.index {
            self.doc.scene.camera = bench::camera_at(&self.doc.home, i);
        }
    }
}

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.frame(ui);
    }
}

impl ViewerApp {
    /// One frame of the window.
    fn frame(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        self.take_frames(&ctx);
        self.export_done();
        self.input(&ctx);

        egui::Panel::top("menu").show(ui, |ui| self.menu(ui));
        egui::Panel::bottom("status").show(ui, |ui| self.status(ui));
        // The timeline shows for an animated scene (Edit › Animate makes one).
        if self.bench.is_none() && self.doc.animation.is_some() {
            egui::Panel::bottom("timeline").show(ui, |ui| {
                if let Some(e) = timeline::timeline_panel(ui, &mut self.doc, &mut self.timeline) {
                    self.say(e, true);
                }
            });
        }
        if self.bench.is_none() {
            // Exactly this wide, so the first window (`window_size`) fits the picture
            // before any frame is drawn: a panel sized by its content came out a few
            // points narrower or wider than any constant.
            egui::Panel::left("panel")
                .exact_size(PANEL_WIDTH)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| {
                        let (scene, settings) = (&mut self.doc.scene, &mut self.preview.settings);
                        if let Some(e) = panel::scene_panel(ui, scene, settings) {
                            self.say(e, true);
                        }
                    });
                });
        }
        egui::CentralPanel::default()
            .frame(egui::Frame::NONE.fill(Color32::from_gray(20)))
            .show(ui, |ui| self.picture(ui));
        self.dialogs(&ctx);
        self.fit_window(&ctx);

        self.bench_step(&ctx);
        let settled = !ctx.input(|i| i.pointer.any_down());
        self.doc.history.observe(&self.doc.scene, settled);
        if timeline::play_step(&mut self.doc, &mut self.timeline, Instant::now()) {
            log_line(self.log, || format!("timeline: frame {}", self.doc.frame));
        }
        if self.timeline.playing.is_some() {
            ctx.request_repaint_after(Duration::from_millis(10));
        }
        self.preview.request(&timeline::shown(&self.doc));
        self.preview.previewer.tick();
        if self.preview.previewer.busy() {
            ctx.request_repaint_after(Duration::from_millis(30));
        }
        if self.export.running.is_some() {
            ctx.request_repaint_after(Duration::from_millis(100));
        }
        let title = self.doc.title();
        if title != self.window_title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.window_title = title;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::{Event, Key, Modifiers, Pos2, RawInput, Rect};
    use marcher_core::Scene;

    #[derive(Debug)]
    struct Dropped(PathBuf);

    impl egui::DroppedFile for Dropped {
        fn path(&self) -> &Path {
            &self.0
        }
        fn bytes(&self) -> Result<Vec<u8>, String> {
            std::fs::read(&self.0).map_err(|e| e.to_string())
        }
    }

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("marcher-app-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn small_scene() -> Scene {
        let mut s = Scene::default();
        s.image.width = 96;
        s.image.height = 72;
        s
    }

    /// A viewer on a headless egui context.
    struct Harness {
        ctx: egui::Context,
        app: ViewerApp,
    }

    impl Harness {
        fn new(scene: Scene, path: Option<PathBuf>) -> Self {
            let ctx = egui::Context::default();
            let app = ViewerApp::with_context(
                ctx.clone(),
                ViewOptions {
                    scene,
                    animation: None,
                    path_is_toml: path.is_some(),
                    path,
                    warnings: Vec::new(),
                    bench: false,
                    log: false,
                },
            );
            Harness { ctx, app }
        }

        fn frame_with(&mut self, events: Vec<Event>, dropped: Vec<PathBuf>) {
            let input = RawInput {
                screen_rect: Some(Rect::from_min_size(Pos2::ZERO, Vec2::new(900.0, 600.0))),
                events,
                dropped_files: dropped
                    .into_iter()
                    .map(|p| std::sync::Arc::new(Dropped(p)) as egui::DroppedFileHandle)
                    .collect(),
                ..RawInput::default()
            };
            let app = &mut self.app;
            self.ctx
                .run_ui(input, |ui| app.frame(ui))
                .drop_without_applying_deltas();
        }

        fn frame(&mut self) {
            self.frame_with(Vec::new(), Vec::new());
        }

        fn key(&mut self, key: Key, modifiers: Modifiers) {
            let ev = |pressed| Event::Key {
                key,
                physical_key: None,
                pressed,
                repeat: false,
                modifiers,
            };
            self.frame_with(vec![ev(true)], Vec::new());
            self.frame_with(vec![ev(false)], Vec::new());
        }

        /// Runs frames until `done` holds, for at most a minute.
        fn until(&mut self, what: &str, done: impl Fn(&ViewerApp) -> bool) {
            let deadline = Instant::now() + Duration::from_secs(60);
            while !done(&self.app) {
                assert!(Instant::now() < deadline, "timed out waiting for {what}");
                std::thread::sleep(Duration::from_millis(10));
                self.frame();
            }
        }
    }

    #[test]
    fn the_picture_arrives_and_the_mouse_reads_its_depth() {
        let mut h = Harness::new(small_scene(), None);
        h.until("a full-resolution picture", |a| {
            a.preview
                .shown
                .as_ref()
                .is_some_and(|s| s.frame.pass.scale == 1)
        });
        let centre = Pos2::new(338.0 + (900.0 - 338.0) / 2.0, 300.0);
        h.frame_with(vec![Event::PointerMoved(centre)], Vec::new());
        h.frame();
        assert!(
            h.app
                .preview
                .hover_depth
                .is_some_and(|d| d > 0.5 && d < 3.0),
            "{:?}",
            h.app.preview.hover_depth
        );
        assert!(!h.app.doc.dirty(), "looking is no change");
    }

    #[test]
    fn an_animated_preset_opens_at_frame_0_and_plays_its_orbit_in_the_picture() {
        let mut h = Harness::new(small_scene(), None);
        let preset = files::scenes_dir().unwrap().join("anim_julia_morph.toml");
        h.app.open(preset, false);
        assert_eq!(h.app.doc.animation.as_ref().unwrap().frames, Some(96));
        assert_eq!(h.app.doc.frame, 0);
        h.frame();
        let first = h.app.preview.request_id;
        let eye = timeline::shown(&h.app.doc).camera.eye;
        h.app.timeline.playing = Some(Instant::now() - Duration::from_secs(1));
        h.frame();
        assert_eq!(h.app.doc.frame, 1, "one frame on");
        assert_ne!(
            timeline::shown(&h.app.doc).camera.eye,
            eye,
            "the orbit turns"
        );
        assert_ne!(h.app.preview.request_id, first, "the picture follows");
        assert!(!h.app.doc.dirty(), "playing is no change");
    }

    #[test]
    fn a_dropped_file_opens_and_over_unsaved_changes_asks_first() {
        let d = tmp("drop");
        let path = d.join("sphere.toml");
        std::fs::write(&path, "[fractal]\ntype = \"sphere\"\n").unwrap();
        let mut h = Harness::new(small_scene(), None);
        h.frame();
        h.frame_with(Vec::new(), vec![path.clone()]);
        assert_eq!(h.app.doc.scene.fractal.tag(), "sphere");
        assert_eq!(h.app.doc.path.as_deref(), Some(path.as_path()));
        assert!(!h.app.doc.dirty());

        h.app.doc.scene.material.exponent = 3.0;
        h.frame();
        let other = d.join("julia.toml");
        std::fs::write(&other, "[fractal]\ntype = \"quat_julia\"\n").unwrap();
        h.frame_with(Vec::new(), vec![other.clone()]);
        assert!(matches!(
            h.app.dialogs.current,
            Some(Dialog::Unsaved(Pending::Open(_)))
        ));
        assert_eq!(
            h.app.doc.scene.fractal.tag(),
            "sphere",
            "nothing replaced before the answer"
        );
        h.key(Key::N, Modifiers::NONE);
        assert_eq!(h.app.doc.scene.fractal.tag(), "quat_julia");
        assert!(h.app.dialogs.current.is_none());

        let bad = d.join("bad.toml");
        std::fs::write(&bad, "[fractal]\ntype = \"nope\"\n").unwrap();
        h.frame_with(Vec::new(), vec![bad]);
        let (m, error) = h.app.message.clone().unwrap();
        assert!(error && m.contains("bad.toml:2:"), "{m}");
        assert_eq!(
            h.app.doc.scene.fractal.tag(),
            "quat_julia",
            "a bad file changes nothing"
        );
        std::fs::remove_dir_all(d).unwrap();
    }

    #[test]
    fn ctrl_z_undoes_a_parameter_change_and_ctrl_shift_z_redoes_it() {
        let mut h = Harness::new(small_scene(), None);
        h.frame();
        h.app.doc.scene.march.max_steps = 77;
        h.frame();
        h.key(Key::Z, Modifiers::COMMAND);
        assert_eq!(
            h.app.doc.scene.march.max_steps,
            marcher_core::scene::MarchSpec::default().max_steps
        );
        h.key(Key::Z, Modifiers::COMMAND | Modifiers::SHIFT);
        assert_eq!(h.app.doc.scene.march.max_steps, 77);
        h.key(Key::Z, Modifiers::COMMAND);
        h.key(Key::Y, Modifiers::COMMAND);
        assert_eq!(h.app.doc.scene.march.max_steps, 77);
    }

    #[test]
    fn keys_fly_and_reset_the_camera_but_not_with_ctrl() {
        let mut h = Harness::new(small_scene(), None);
        h.frame();
        let home = h.app.doc.scene.camera.clone();
        h.frame_with(
            vec![Event::Key {
                key: Key::W,
                physical_key: None,
                pressed: true,
                repeat: false,
                modifiers: Modifiers::NONE,
            }],
            Vec::new(),
        );
        for _ in 0..5 {
            h.frame();
        }
        assert!(
            h.app.doc.scene.camera.eye[2] < home.eye[2],
            "W flies towards the target"
        );
        assert!(h.app.doc.dirty(), "a moved camera is an unsaved change");
        h.frame_with(
            vec![Event::Key {
                key: Key::W,
                physical_key: None,
                pressed: false,
                repeat: false,
                modifiers: Modifiers::NONE,
            }],
            Vec::new(),
        );
        h.key(Key::R, Modifiers::NONE);
        assert_eq!(h.app.doc.scene.camera, home);
        h.key(Key::S, Modifiers::COMMAND);
        assert_eq!(
            h.app.doc.scene.camera, home,
            "Ctrl+S does not fly backwards"
        );
    }

    #[test]
    fn a_scene_the_engine_refuses_is_reported_and_not_rendered() {
        let mut h = Harness::new(small_scene(), None);
        h.frame();
        let before = h.app.preview.request_id;
        h.app.doc.scene.camera.up = [0.0, 0.0, 1.0]; // parallel to the view
        h.frame();
        let e = h.app.preview.scene_error.clone().expect("an error");
        assert!(e.contains("camera.up"), "{e}");
        assert_eq!(
            h.app.preview.request_id, before,
            "nothing was sent to the engine"
        );
        h.app.doc.scene.camera.up = [0.0, 1.0, 0.0];
        h.frame();
        assert!(h.app.preview.scene_error.is_none());
    }

    #[test]
    fn saving_asks_for_a_toml_name_unless_the_scene_came_from_one() {
        let d = tmp("save");
        let dir = files::scenes_dir().unwrap();
        let mut h = Harness::new(small_scene(), None);
        h.app
            .open(dir.join("legacy/Configuration_3_julia.txt"), false);
        assert!(!h.app.save(), "a seed configuration is not overwritten");
        assert!(matches!(h.app.dialogs.current, Some(Dialog::SaveAs)));
        assert_eq!(h.app.dialogs.browser.name, "Configuration_3_julia.toml");
        assert!(h.app.save_as(d.join("mine.toml")));
        assert!(!h.app.doc.dirty());
        h.app.doc.scene.material.exponent = 9.0;
        assert!(h.app.doc.dirty());
        assert!(h.app.save(), "now it saves in place");
        let again = files::open(&d.join("mine.toml")).unwrap();
        assert_eq!(again.scene, h.app.doc.scene);
        std::fs::remove_dir_all(d).unwrap();
    }

    #[test]
    fn export_from_the_window_writes_the_png_and_reports_it() {
        let d = tmp("export");
        let mut h = Harness::new(small_scene(), None);
        h.frame();
        h.key(Key::E, Modifiers::COMMAND);
        assert!(matches!(h.app.dialogs.current, Some(Dialog::Export)));
        assert_eq!(
            h.app.dialogs.browser.name, "marcher.png",
            "a PNG name is suggested"
        );
        h.app.dialogs.browser.go(d.clone());
        h.app.dialogs.browser.name = "out".into();
        h.app.export.size = (48, 36);
        h.app.start_export(&h.ctx.clone());
        assert!(h.app.export.running.is_some());
        h.until("the export", |a| a.export.running.is_none());
        let (m, error) = h.app.message.clone().unwrap();
        assert!(!error && m.contains("exported"), "{m}");
        let written = files::open(&d.join("out.png")).unwrap();
        assert_eq!(
            (written.scene.image.width, written.scene.image.height),
            (48, 36)
        );
        std::fs::remove_dir_all(d).unwrap();
    }
}
