//! The window: menu, side panel, the progressive picture with the camera controls, the
//! status line, and the dialogs (open, save as, export, unsaved changes).

use crate::export::{Export, Outcome};
use crate::files::{self, Browser};
use crate::history::History;
use crate::panel::{self, ViewSettings};
use crate::preview::{Frame, Previewer, Request};
use crate::{ViewOptions, bench, camera};
use eframe::egui::{self, Color32, Key, KeyboardShortcut, Modifiers, Pos2, Rect, Vec2};
use marcher_core::Scene;
use marcher_core::scene::CameraSpec;
use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Width of the side panel, in points.
pub const PANEL_WIDTH: f32 = 330.0;
/// Height of the menu bar and the status line together, in points.
pub const BARS_HEIGHT: f32 = 64.0;

/// Radians of orbit per point of drag.
const ORBIT_PER_POINT: f64 = 0.008;
/// Distances to the target flown per second.
const FLY_SPEED: f64 = 0.6;

const OPEN_EXTENSIONS: &[&str] = &["toml", "txt", "png"];

const UNDO: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Z);
const REDO: KeyboardShortcut =
    KeyboardShortcut::new(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::Z);
const REDO_Y: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Y);
const SAVE: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::S);
const OPEN: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::O);
const EXPORT: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::E);
const QUIT: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Q);
const COPY: KeyboardShortcut =
    KeyboardShortcut::new(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::C);

/// What waits for the answer about unsaved changes.
#[derive(Clone, Debug)]
enum Pending {
    Quit,
    Open(PathBuf),
}

enum Dialog {
    Open,
    SaveAs,
    Export,
    Unsaved(Pending),
}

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

/// The last picture shown.
struct Shown {
    frame: Frame,
    texture: egui::TextureHandle,
}

pub(crate) struct ViewerApp {
    scene: Scene,
    home: CameraSpec,
    path: Option<PathBuf>,
    path_is_toml: bool,
    saved: Scene,
    history: History,
    settings: ViewSettings,
    previewer: Previewer,
    last_request: Option<(Scene, u32, u32, u32)>,
    request_id: u64,
    shown: Option<Shown>,
    frame_times: VecDeque<Instant>,
    hover_depth: Option<f32>,
    hover_point: Option<[f64; 2]>,
    message: Option<(String, bool)>,
    scene_error: Option<String>,
    dialog: Option<Dialog>,
    browser: Browser,
    export: Option<Export>,
    export_size: (u32, u32),
    export_at_view_size: bool,
    view_size: (u32, u32),
    clipboard: Option<arboard::Clipboard>,
    presets: Vec<PathBuf>,
    scenes_dir: Option<PathBuf>,
    bench: Option<Bench>,
    log: bool,
    quitting: bool,
    window_title: String,
    /// Frames left in which the window is resized so the picture gets the scene's size.
    fit_frames: u32,
    /// The central area's size, in points.
    available: Vec2,
}

fn log_line(enabled: bool, line: impl FnOnce() -> String) {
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
        let previewer = Previewer::new(move || ctx.request_repaint());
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
            home: opts.scene.camera.clone(),
            saved: opts.scene.clone(),
            history: History::new(&opts.scene),
            scene: opts.scene,
            path: opts.path,
            path_is_toml: opts.path_is_toml,
            settings: ViewSettings { max_samples: 3 },
            previewer,
            last_request: None,
            request_id: 0,
            shown: None,
            frame_times: VecDeque::new(),
            hover_depth: None,
            hover_point: None,
            message: None,
            scene_error: None,
            dialog: None,
            browser: Browser::new(start_dir),
            export: None,
            export_size,
            export_at_view_size: false,
            view_size: (0, 0),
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
            available: Vec2::ZERO,
        };
        for w in opts.warnings {
            app.say(w, false);
        }
        app
    }

    fn dirty(&self) -> bool {
        self.scene != self.saved
    }

    fn say(&mut self, text: impl Into<String>, error: bool) {
        let text = text.into();
        log_line(self.log, || format!("message: {text}"));
        self.message = Some((text, error));
    }

    fn title(&self) -> String {
        let name = self
            .path
            .as_ref()
            .and_then(|p| p.file_name())
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "untitled".into());
        format!("{}{name} — Marcher", if self.dirty() { "• " } else { "" })
    }

    /// Replaces the scene by the one in `path` (asking first about unsaved changes).
    fn open(&mut self, path: PathBuf, ask: bool) {
        if ask && self.dirty() {
            self.dialog = Some(Dialog::Unsaved(Pending::Open(path)));
            return;
        }
        match files::open(&path) {
            Ok(o) => {
                self.home = o.scene.camera.clone();
                self.history = History::new(&o.scene);
                self.saved = o.scene.clone();
                self.export_size = (o.scene.image.width, o.scene.image.height);
                self.scene = o.scene;
                self.path_is_toml = o.is_toml;
                self.say(format!("opened {}", path.display()), false);
                for w in o.warnings {
                    self.say(w, false);
                }
                self.path = Some(path);
            }
            Err(e) => self.say(e, true),
        }
    }

    /// Saves to the scene's own file if it is TOML, else asks for a name.
    fn save(&mut self) -> bool {
        match (&self.path, self.path_is_toml) {
            (Some(p), true) => {
                let p = p.clone();
                self.save_as(p)
            }
            _ => {
                let suggestion = self
                    .path
                    .as_deref()
                    .map(files::toml_sibling)
                    .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
                    .unwrap_or_else(|| "scene.toml".into());
                self.browser.name = suggestion;
                self.dialog = Some(Dialog::SaveAs);
                false
            }
        }
    }

    fn save_as(&mut self, path: PathBuf) -> bool {
        match files::save_toml(&self.scene, &path) {
            Ok(()) => {
                self.saved = self.scene.clone();
                self.path = Some(path.clone());
                self.path_is_toml = true;
                self.say(format!("saved {}", path.display()), false);
                true
            }
            Err(e) => {
                self.say(e, true);
                false
            }
        }
    }

    fn copy_toml(&mut self) {
        let text = marcher_scene::to_toml_string(&self.scene);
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

    /// Opens the export dialog, suggesting a PNG named after the scene.
    fn open_export_dialog(&mut self) {
        if !self.browser.name.to_ascii_lowercase().ends_with(".png") {
            let stem = self
                .path
                .as_deref()
                .and_then(Path::file_stem)
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "marcher".into());
            self.browser.name = format!("{stem}.png");
        }
        self.dialog = Some(Dialog::Export);
    }

    fn start_export(&mut self, ctx: &egui::Context) {
        let Some(path) = self.browser.chosen() else {
            return self.say("export: give the PNG a file name", true);
        };
        let path = if path.extension().is_none() {
            path.with_extension("png")
        } else {
            path
        };
        let mut scene = self.scene.clone();
        let (w, h) = if self.export_at_view_size {
            self.view_size
        } else {
            self.export_size
        };
        scene.image.width = w;
        scene.image.height = h;
        let ctx = ctx.clone();
        match Export::start(scene, path, move || ctx.request_repaint()) {
            Ok(e) => {
                log_line(self.log, || format!("export started: {}", e.path.display()));
                self.export = Some(e);
            }
            Err(e) => self.say(e, true),
        }
    }

    fn quit(&mut self, ctx: &egui::Context) {
        self.quitting = true;
        log_line(self.log, || "closing".into());
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
    }

    /// Takes a finished preview pass into the texture.
    fn take_frames(&mut self, ctx: &egui::Context) {
        if let Some(e) = self.previewer.take_error() {
            self.say(format!("render failed: {e}"), true);
        }
        let Some(frame) = self.previewer.take_frame() else {
            return;
        };
        let image = egui::ColorImage::from_rgba_unmultiplied(
            [frame.width as usize, frame.height as usize],
            &frame.rgba,
        );
        let options = egui::TextureOptions::LINEAR;
        let texture = match self.shown.take() {
            Some(mut s) => {
                s.texture.set(image, options);
                s.texture
            }
            None => ctx.load_texture("preview", image, options),
        };
        let now = Instant::now();
        self.frame_times.push_back(now);
        while self
            .frame_times
            .front()
            .is_some_and(|t| now.duration_since(*t) > Duration::from_secs(1))
        {
            self.frame_times.pop_front();
        }
        log_line(self.log, || {
            format!(
                "frame request={} pass={}/{} scale={} size={}x{} samples={} render_ms={:.1} latency_ms={:.1}",
                frame.request,
                frame.index + 1,
                frame.passes,
                frame.pass.scale,
                frame.width,
                frame.height,
                frame.pass.samples * frame.pass.samples,
                frame.render_time.as_secs_f64() * 1e3,
                frame.latency.as_secs_f64() * 1e3
            )
        });
        self.shown = Some(Shown { frame, texture });
    }

    /// Submits the scene at the view's size when it (or the size) changed.
    fn request_render(&mut self) {
        let (w, h) = self.view_size;
        if w == 0 || h == 0 {
            return;
        }
        let key = (self.scene.clone(), w, h, self.settings.max_samples);
        if self.last_request.as_ref() == Some(&key) {
            return;
        }
        if let Err(v) = marcher_scene::validate(&self.scene) {
            self.scene_error = Some(format!("{}: {}", v.field, v.message));
            self.last_request = Some(key);
            return;
        }
        self.scene_error = None;
        self.request_id = self.previewer.submit(Request {
            scene: self.scene.clone(),
            width: w,
            height: h,
            max_samples: self.settings.max_samples,
        });
        self.last_request = Some(key);
    }

    fn camera_keys(&mut self, ctx: &egui::Context) {
        if ctx.text_edit_focused() || self.dialog.is_some() {
            return;
        }
        let (fwd, right, up, reset, dt, fast) = ctx.input(|i| {
            // Ctrl+Q, Ctrl+S… are shortcuts, not flight.
            let free = !i.modifiers.command && !i.modifiers.alt;
            let axis = |plus: Key, minus: Key| {
                if free {
                    (i.key_down(plus) as i32 - i.key_down(minus) as i32) as f64
                } else {
                    0.0
                }
            };
            (
                axis(Key::W, Key::S),
                axis(Key::D, Key::A),
                axis(Key::E, Key::Q),
                i.key_pressed(Key::R) && i.modifiers.is_none(),
                i.stable_dt.min(0.1) as f64,
                i.modifiers.shift,
            )
        });
        if reset {
            self.scene.camera = self.home.clone();
        }
        if (fwd != 0.0 || right != 0.0 || up != 0.0) && self.scene.fractal.plane().is_none() {
            let step = FLY_SPEED * dt * if fast { 4.0 } else { 1.0 };
            camera::fly(&mut self.scene.camera, fwd * step, right * step, up * step);
            ctx.request_repaint();
        }
    }

    fn shortcuts(&mut self, ctx: &egui::Context) {
        if self.dialog.is_some() {
            return;
        }
        // A text field being edited keeps its own undo.
        let editing = ctx.text_edit_focused();
        // Redo first: Ctrl+Z also matches Ctrl+Shift+Z (extra Shift is ignored).
        let (redo, undo, save, open, export, quit, copy) = ctx.input_mut(|i| {
            (
                !editing && (i.consume_shortcut(&REDO) || i.consume_shortcut(&REDO_Y)),
                !editing && i.consume_shortcut(&UNDO),
                i.consume_shortcut(&SAVE),
                i.consume_shortcut(&OPEN),
                i.consume_shortcut(&EXPORT),
                i.consume_shortcut(&QUIT),
                i.consume_shortcut(&COPY),
            )
        });
        if copy {
            self.copy_toml();
        }
        if undo {
            self.history.undo(&mut self.scene);
        }
        if redo {
            self.history.redo(&mut self.scene);
        }
        if save {
            self.save();
        }
        if open {
            self.dialog = Some(Dialog::Open);
        }
        if export {
            self.open_export_dialog();
        }
        if quit {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }

    fn menu(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("Open…  (Ctrl+O)").clicked() {
                    self.dialog = Some(Dialog::Open);
                }
                ui.menu_button("Presets", |ui| {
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
                });
                ui.separator();
                if ui.button("Save  (Ctrl+S)").clicked() {
                    self.save();
                }
                if ui.button("Save as…").clicked() {
                    self.browser.name = "scene.toml".into();
                    self.dialog = Some(Dialog::SaveAs);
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
            });
            ui.menu_button("Edit", |ui| {
                if ui
                    .add_enabled(self.history.can_undo(), egui::Button::new("Undo  (Ctrl+Z)"))
                    .clicked()
                {
                    self.history.undo(&mut self.scene);
                }
                if ui
                    .add_enabled(
                        self.history.can_redo(),
                        egui::Button::new("Redo  (Ctrl+Shift+Z)"),
                    )
                    .clicked()
                {
                    self.history.redo(&mut self.scene);
                }
            });
            ui.menu_button("View", |ui| {
                if ui.button("Reset camera  (R)").clicked() {
                    self.scene.camera = self.home.clone();
                }
                ui.label("Orbit: left drag · pan: right or middle drag · zoom: wheel");
                ui.label("Fly: W A S D, Q E (Shift: faster) · reset: R");
            });
        });
    }

    fn status(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            let fps = self.frame_times.len();
            ui.label(format!("{fps} fps"));
            if let Some(s) = &self.shown {
                let f = &s.frame;
                ui.separator();
                ui.label(format!(
                    "{}×{} · {} samples/px · {:.0} ms",
                    f.width,
                    f.height,
                    f.pass.samples * f.pass.samples,
                    f.render_time.as_secs_f64() * 1e3
                ))
                .on_hover_text("Size, samples per pixel and render time of the picture shown");
            }
            if let Some((id, done)) = self.previewer.progress()
                && id == self.request_id
            {
                ui.separator();
                ui.label(format!("refining {:.0} %", 100.0 * done));
            }
            ui.separator();
            if let Some([x, y]) = self.hover_point {
                let sign = if y < 0.0 { '-' } else { '+' };
                ui.label(format!("point {x:.6} {sign} {:.6}i", y.abs()))
                    .on_hover_text("The point of the complex plane under the mouse");
            } else {
                match self.hover_depth {
                    Some(d) => ui.label(format!("distance {d:.5}")),
                    None => ui.label("distance —"),
                }
                .on_hover_text("Distance from the eye to the surface under the mouse");
            }
            if let Some(e) = &self.scene_error {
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

    /// The picture and the mouse camera controls.
    fn picture(&mut self, ui: &mut egui::Ui) {
        let avail = ui.available_rect_before_wrap();
        self.available = avail.size();
        let ppp = ui.ctx().pixels_per_point();
        let aspect = self.scene.image.width as f32 / self.scene.image.height.max(1) as f32;
        let (w, h) = if self.bench.is_some() {
            // The bench renders the scene's own size, whatever the window.
            (
                self.scene.image.width as f32 / ppp,
                self.scene.image.height as f32 / ppp,
            )
        } else {
            let w = avail.width().min(avail.height() * aspect).max(1.0);
            (w, (w / aspect).max(1.0))
        };
        let rect = Rect::from_center_size(avail.center(), Vec2::new(w, h));
        self.view_size = (
            (w * ppp).round().max(1.0) as u32,
            (h * ppp).round().max(1.0) as u32,
        );
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        ui.painter().rect_filled(rect, 0.0, Color32::from_gray(8));
        if let Some(s) = &self.shown {
            ui.painter().image(
                s.texture.id(),
                rect,
                Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
                Color32::WHITE,
            );
        }
        if self.bench.is_some() {
            return;
        }
        let d = response.drag_delta();
        if self.scene.fractal.plane().is_some() {
            // The complex plane: any drag pans, the wheel zooms; the camera plays no part.
            if d != Vec2::ZERO {
                camera::plane_pan(&mut self.scene.fractal, d.x as f64, d.y as f64, w as f64);
            }
            if response.hovered() {
                let scroll = ui.input(|i| i.smooth_scroll_delta.y);
                if scroll != 0.0 {
                    camera::plane_zoom(&mut self.scene.fractal, (-scroll as f64 * 0.002).exp());
                }
            }
            self.hover_point = response.hover_pos().and_then(|p| {
                camera::plane_point(
                    &self.scene.fractal,
                    ((p.x - rect.left()) / rect.width()) as f64,
                    ((p.y - rect.top()) / rect.height()) as f64,
                    aspect as f64,
                )
            });
            self.hover_depth = None;
            return;
        }
        self.hover_point = None;
        if response.dragged_by(egui::PointerButton::Primary) && d != Vec2::ZERO {
            camera::orbit(
                &mut self.scene.camera,
                -d.x as f64 * ORBIT_PER_POINT,
                d.y as f64 * ORBIT_PER_POINT,
            );
        } else if (response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle))
            && d != Vec2::ZERO
        {
            camera::pan(&mut self.scene.camera, d.x as f64, d.y as f64, h as f64);
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                camera::zoom(&mut self.scene.camera, (-scroll as f64 * 0.002).exp());
            }
        }
        self.hover_depth = response.hover_pos().and_then(|p| {
            let s = self.shown.as_ref()?;
            s.frame.depth_at(
                (p.x - rect.left()) / rect.width(),
                (p.y - rect.top()) / rect.height(),
            )
        });
    }

    fn dialogs(&mut self, ctx: &egui::Context) {
        let Some(dialog) = self.dialog.take() else {
            return;
        };
        let mut keep = true;
        match &dialog {
            Dialog::Open => {
                egui::Window::new("Open a scene")
                    .collapsible(false)
                    .show(ctx, |ui| {
                        ui.label("TOML scenes, the seed's configuration files, PNGs rendered by Marcher (or drop a file on the window)");
                        let picked = self.browser.show(ui, OPEN_EXTENSIONS);
                        let mut go = picked;
                        ui.horizontal(|ui| {
                            if ui.button("Open").clicked() {
                                go = self.browser.chosen();
                            }
                            if ui.button("Cancel").clicked() {
                                keep = false;
                            }
                        });
                        if let Some(p) = go {
                            keep = false;
                            self.open(p, true);
                        }
                    });
            }
            Dialog::SaveAs => {
                egui::Window::new("Save the scene as TOML")
                    .collapsible(false)
                    .show(ctx, |ui| {
                        let picked = self.browser.show(ui, &["toml"]);
                        let mut go = picked;
                        ui.horizontal(|ui| {
                            if ui.button("Save").clicked() {
                                go = self.browser.chosen();
                            }
                            if ui.button("Cancel").clicked() {
                                keep = false;
                            }
                        });
                        if let Some(p) = go {
                            let p = if p.extension().is_none() {
                                p.with_extension("toml")
                            } else {
                                p
                            };
                            if self.save_as(p) {
                                keep = false;
                            }
                        }
                    });
            }
            Dialog::Export => {
                egui::Window::new("Export a PNG")
                    .collapsible(false)
                    .show(ctx, |ui| {
                        if let Some(e) = &self.export {
                            ui.label(format!(
                                "rendering {} at {}×{}…  {:.1} s",
                                e.path.display(),
                                e.size.0,
                                e.size.1,
                                e.elapsed().as_secs_f64()
                            ));
                            ui.add(egui::ProgressBar::new(e.progress()).show_percentage());
                            if ui.button("Cancel").clicked() {
                                e.cancel();
                            }
                            return;
                        }
                        self.browser.show(ui, &["png"]);
                        ui.horizontal(|ui| {
                            ui.radio_value(
                                &mut self.export_at_view_size,
                                true,
                                format!("window size ({}×{})", self.view_size.0, self.view_size.1),
                            );
                            ui.radio_value(&mut self.export_at_view_size, false, "size");
                            ui.add_enabled(
                                !self.export_at_view_size,
                                egui::DragValue::new(&mut self.export_size.0).range(1..=65535),
                            );
                            ui.label("×");
                            ui.add_enabled(
                                !self.export_at_view_size,
                                egui::DragValue::new(&mut self.export_size.1).range(1..=65535),
                            );
                        });
                        ui.horizontal(|ui| {
                            ui.label("samples N×N");
                            ui.add(egui::Slider::new(&mut self.scene.image.samples, 1..=16));
                        });
                        ui.horizontal(|ui| {
                            if ui.button("Export").clicked() {
                                self.start_export(ctx);
                            }
                            if ui.button("Close").clicked() {
                                keep = false;
                            }
                        });
                    });
            }
            Dialog::Unsaved(pending) => {
                let pending = pending.clone();
                let what = match &pending {
                    Pending::Quit => "quitting",
                    Pending::Open(_) => "opening another scene",
                };
                let (save, discard, cancel) = ctx.input(|i| {
                    (
                        i.key_pressed(Key::Enter),
                        i.key_pressed(Key::N),
                        i.key_pressed(Key::Escape),
                    )
                });
                let mut choice = None;
                if save {
                    choice = Some(true);
                } else if discard {
                    choice = Some(false);
                } else if cancel {
                    keep = false;
                }
                egui::Modal::new(egui::Id::unique("unsaved")).show(ctx, |ui| {
                    ui.heading("Unsaved changes");
                    ui.label(format!(
                        "The scene has changes that are not saved. Save them before {what}?"
                    ));
                    ui.horizontal(|ui| {
                        if ui.button("Save  (Enter)").clicked() {
                            choice = Some(true);
                        }
                        if ui.button("Don't save  (N)").clicked() {
                            choice = Some(false);
                        }
                        if ui.button("Cancel  (Esc)").clicked() {
                            keep = false;
                        }
                    });
                });
                if let Some(save_first) = choice {
                    keep = false;
                    let go = !save_first || self.save();
                    if save_first && !go {
                        // No file yet: the save-as dialog is open; the user saves, then
                        // quits or opens again.
                        return;
                    }
                    match pending {
                        Pending::Quit => self.quit(ctx),
                        Pending::Open(p) => self.open(p, false),
                    }
                }
            }
        }
        if keep && self.dialog.is_none() {
            self.dialog = Some(dialog);
        }
    }

    fn export_done(&mut self) {
        let Some(outcome) = self.export.as_mut().and_then(Export::finished) else {
            return;
        };
        self.export = None;
        match outcome {
            Outcome::Written { path, time } => self.say(
                format!("exported {} in {:.1} s", path.display(), time.as_secs_f64()),
                false,
            ),
            Outcome::Cancelled => self.say("export cancelled", false),
            Outcome::Failed(e) => self.say(e, true),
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
        let [w, h] = crate::picture_size(self.scene.image.width, self.scene.image.height);
        let want = Vec2::new(w, h) / ppp;
        let Some(inner) = ctx.input(|i| i.viewport().inner_rect) else {
            return;
        };
        let delta = want - self.available;
        if delta.x.abs() >= 0.5 || delta.y.abs() >= 0.5 {
            ctx.send_viewport_cmd(egui::ViewportCommand::InnerSize(inner.size() + delta));
        }
    }

    fn bench_step(&mut self, ctx: &egui::Context) {
        let Some(b) = &mut self.bench else {
            return;
        };
        let Some(s) = &self.shown else {
            ctx.request_repaint();
            return;
        };
        let f = &s.frame;
        if f.request != self.request_id {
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
                    let (w, h) = (self.scene.image.width, self.scene.image.height);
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
            self.scene.camera = bench::camera_at(&self.home, i);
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

        let dropped: Vec<PathBuf> = ctx.input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .collect()
        });
        if let Some(p) = dropped.into_iter().next() {
            self.open(p, true);
        }

        if ctx.input(|i| i.viewport().close_requested()) && !self.quitting {
            if self.dirty() {
                ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
                if !matches!(self.dialog, Some(Dialog::Unsaved(_))) {
                    log_line(self.log, || "unsaved changes: asking before closing".into());
                    self.dialog = Some(Dialog::Unsaved(Pending::Quit));
                }
            } else {
                log_line(self.log, || "closing".into());
                self.quitting = true;
            }
        }

        self.shortcuts(&ctx);
        self.camera_keys(&ctx);

        egui::Panel::top("menu").show(ui, |ui| self.menu(ui));
        egui::Panel::bottom("status").show(ui, |ui| self.status(ui));
        if self.bench.is_none() {
            egui::Panel::left("panel")
                .default_size(PANEL_WIDTH)
                .show(ui, |ui| {
                    egui::ScrollArea::vertical().show(ui, |ui| {
                        if let Some(e) = panel::scene_panel(ui, &mut self.scene, &mut self.settings)
                        {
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
        self.history.observe(&self.scene, settled);
        self.request_render();
        self.previewer.tick();
        if self.previewer.busy() {
            ctx.request_repaint_after(Duration::from_millis(30));
        }
        if self.export.is_some() {
            ctx.request_repaint_after(Duration::from_millis(100));
        }
        let title = self.title();
        if title != self.window_title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.window_title = title;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use egui::{Event, RawInput};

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
            a.shown.as_ref().is_some_and(|s| s.frame.pass.scale == 1)
        });
        let centre = Pos2::new(338.0 + (900.0 - 338.0) / 2.0, 300.0);
        h.frame_with(vec![Event::PointerMoved(centre)], Vec::new());
        h.frame();
        assert!(
            h.app.hover_depth.is_some_and(|d| d > 0.5 && d < 3.0),
            "{:?}",
            h.app.hover_depth
        );
        assert!(!h.app.dirty(), "looking is no change");
    }

    #[test]
    fn a_dropped_file_opens_and_over_unsaved_changes_asks_first() {
        let d = tmp("drop");
        let path = d.join("sphere.toml");
        std::fs::write(&path, "[fractal]\ntype = \"sphere\"\n").unwrap();
        let mut h = Harness::new(small_scene(), None);
        h.frame();
        h.frame_with(Vec::new(), vec![path.clone()]);
        assert_eq!(h.app.scene.fractal.tag(), "sphere");
        assert_eq!(h.app.path.as_deref(), Some(path.as_path()));
        assert!(!h.app.dirty());

        h.app.scene.material.exponent = 3.0;
        h.frame();
        let other = d.join("julia.toml");
        std::fs::write(&other, "[fractal]\ntype = \"quat_julia\"\n").unwrap();
        h.frame_with(Vec::new(), vec![other.clone()]);
        assert!(matches!(
            h.app.dialog,
            Some(Dialog::Unsaved(Pending::Open(_)))
        ));
        assert_eq!(
            h.app.scene.fractal.tag(),
            "sphere",
            "nothing replaced before the answer"
        );
        h.key(Key::N, Modifiers::NONE);
        assert_eq!(h.app.scene.fractal.tag(), "quat_julia");
        assert!(h.app.dialog.is_none());

        let bad = d.join("bad.toml");
        std::fs::write(&bad, "[fractal]\ntype = \"nope\"\n").unwrap();
        h.frame_with(Vec::new(), vec![bad]);
        let (m, error) = h.app.message.clone().unwrap();
        assert!(error && m.contains("bad.toml:2:"), "{m}");
        assert_eq!(
            h.app.scene.fractal.tag(),
            "quat_julia",
            "a bad file changes nothing"
        );
        std::fs::remove_dir_all(d).unwrap();
    }

    #[test]
    fn ctrl_z_undoes_a_parameter_change_and_ctrl_shift_z_redoes_it() {
        let mut h = Harness::new(small_scene(), None);
        h.frame();
        h.app.scene.march.max_steps = 77;
        h.frame();
        h.key(Key::Z, Modifiers::COMMAND);
        assert_eq!(
            h.app.scene.march.max_steps,
            marcher_core::scene::MarchSpec::default().max_steps
        );
        h.key(Key::Z, Modifiers::COMMAND | Modifiers::SHIFT);
        assert_eq!(h.app.scene.march.max_steps, 77);
        h.key(Key::Z, Modifiers::COMMAND);
        h.key(Key::Y, Modifiers::COMMAND);
        assert_eq!(h.app.scene.march.max_steps, 77);
    }

    #[test]
    fn keys_fly_and_reset_the_camera_but_not_with_ctrl() {
        let mut h = Harness::new(small_scene(), None);
        h.frame();
        let home = h.app.scene.camera.clone();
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
            h.app.scene.camera.eye[2] < home.eye[2],
            "W flies towards the target"
        );
        assert!(h.app.dirty(), "a moved camera is an unsaved change");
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
        assert_eq!(h.app.scene.camera, home);
        h.key(Key::S, Modifiers::COMMAND);
        assert_eq!(h.app.scene.camera, home, "Ctrl+S does not fly backwards");
    }

    #[test]
    fn a_scene_the_engine_refuses_is_reported_and_not_rendered() {
        let mut h = Harness::new(small_scene(), None);
        h.frame();
        let before = h.app.request_id;
        h.app.scene.camera.up = [0.0, 0.0, 1.0]; // parallel to the view
        h.frame();
        let e = h.app.scene_error.clone().expect("an error");
        assert!(e.contains("camera.up"), "{e}");
        assert_eq!(h.app.request_id, before, "nothing was sent to the engine");
        h.app.scene.camera.up = [0.0, 1.0, 0.0];
        h.frame();
        assert!(h.app.scene_error.is_none());
    }

    #[test]
    fn saving_asks_for_a_toml_name_unless_the_scene_came_from_one() {
        let d = tmp("save");
        let dir = files::scenes_dir().unwrap();
        let mut h = Harness::new(small_scene(), None);
        h.app
            .open(dir.join("legacy/Configuration_3_julia.txt"), false);
        assert!(!h.app.save(), "a seed configuration is not overwritten");
        assert!(matches!(h.app.dialog, Some(Dialog::SaveAs)));
        assert_eq!(h.app.browser.name, "Configuration_3_julia.toml");
        assert!(h.app.save_as(d.join("mine.toml")));
        assert!(!h.app.dirty());
        h.app.scene.material.exponent = 9.0;
        assert!(h.app.dirty());
        assert!(h.app.save(), "now it saves in place");
        let again = files::open(&d.join("mine.toml")).unwrap();
        assert_eq!(again.scene, h.app.scene);
        std::fs::remove_dir_all(d).unwrap();
    }

    #[test]
    fn export_from_the_window_writes_the_png_and_reports_it() {
        let d = tmp("export");
        let mut h = Harness::new(small_scene(), None);
        h.frame();
        h.key(Key::E, Modifiers::COMMAND);
        assert!(matches!(h.app.dialog, Some(Dialog::Export)));
        assert_eq!(h.app.browser.name, "marcher.png", "a PNG name is suggested");
        h.app.browser.go(d.clone());
        h.app.browser.name = "out".into();
        h.app.export_size = (48, 36);
        h.app.start_export(&h.ctx.clone());
        assert!(h.app.export.is_some());
        h.until("the export", |a| a.export.is_none());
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
