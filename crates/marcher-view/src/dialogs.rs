//! The dialogs: open, save as, export (with the export's own state: the size asked for
//! and the export in progress) and unsaved changes. The three file dialogs share one
//! in-window file [`Browser`], so each opens where the last one was.

use crate::app::{ViewerApp, log_line};
use crate::export::{Export, Outcome};
use crate::files::Browser;
use eframe::egui::{self, Key};
use std::path::PathBuf;

/// What the open dialog lists: TOML scenes, the seed's configuration files, PNGs.
const OPEN_EXTENSIONS: &[&str] = &["toml", "txt", "png"];

/// What waits for the answer about unsaved changes.
#[derive(Clone, Debug)]
pub(crate) enum Pending {
    Quit,
    Open(PathBuf),
}

/// A dialog of the window.
pub(crate) enum Dialog {
    Open,
    SaveAs,
    Export,
    Unsaved(Pending),
}

/// The dialog open, if any, and the file browser they share.
pub(crate) struct Dialogs {
    pub(crate) current: Option<Dialog>,
    pub(crate) browser: Browser,
}

impl Dialogs {
    /// No dialog open; the browser starts in `dir`.
    pub(crate) fn new(dir: PathBuf) -> Self {
        Dialogs {
            current: None,
            browser: Browser::new(dir),
        }
    }
}

/// PNG export: the size the dialog asks for, and the export in progress.
pub(crate) struct ExportState {
    /// The export on its thread, until it has finished.
    pub(crate) running: Option<Export>,
    /// The size asked for, in pixels (the scene image's, to begin with).
    pub(crate) size: (u32, u32),
    /// Whether to export at the window's picture size instead of `size`.
    pub(crate) at_view_size: bool,
}

impl ExportState {
    /// Nothing exporting; the size asked for is `size`.
    pub(crate) fn new(size: (u32, u32)) -> Self {
        ExportState {
            running: None,
            size,
            at_view_size: false,
        }
    }
}

impl ViewerApp {
    /// Draws the dialog open, if any, and acts on its answer.
    pub(crate) fn dialogs(&mut self, ctx: &egui::Context) {
        let Some(dialog) = self.dialogs.current.take() else {
            return;
        };
        let keep = match &dialog {
            Dialog::Open => self.open_dialog(ctx),
            Dialog::SaveAs => self.save_as_dialog(ctx),
            Dialog::Export => self.export_dialog(ctx),
            Dialog::Unsaved(pending) => self.unsaved_dialog(ctx, pending.clone()),
        };
        // An answer may have opened another dialog in its place.
        if keep && self.dialogs.current.is_none() {
            self.dialogs.current = Some(dialog);
        }
    }

    /// The open dialog; returns whether it stays open.
    fn open_dialog(&mut self, ctx: &egui::Context) -> bool {
        let mut keep = true;
        egui::Window::new("Open a scene")
            .collapsible(false)
            .show(ctx, |ui| {
                ui.label("TOML scenes, the seed's configuration files, PNGs rendered by Marcher (or drop a file on the window)");
                let picked = self.dialogs.browser.show(ui, OPEN_EXTENSIONS);
                let mut go = picked;
                ui.horizontal(|ui| {
                    if ui.button("Open").clicked() {
                        go = self.dialogs.browser.chosen();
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
        keep
    }

    /// The save-as dialog (a name without an extension gets `.toml`); returns whether it
    /// stays open: until the scene is saved or the dialog cancelled.
    fn save_as_dialog(&mut self, ctx: &egui::Context) -> bool {
        let mut keep = true;
        egui::Window::new("Save the scene as TOML")
            .collapsible(false)
            .show(ctx, |ui| {
                let picked = self.dialogs.browser.show(ui, &["toml"]);
                let mut go = picked;
                ui.horizontal(|ui| {
                    if ui.button("Save").clicked() {
                        go = self.dialogs.browser.chosen();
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
        keep
    }

    /// The export dialog: the export's progress while one runs, else the file, size and
    /// samples to export with; returns whether it stays open.
    fn export_dialog(&mut self, ctx: &egui::Context) -> bool {
        let mut keep = true;
        egui::Window::new("Export a PNG")
            .collapsible(false)
            .show(ctx, |ui| {
                if let Some(e) = &self.export.running {
                    export_progress(ui, e);
                } else {
                    keep = self.export_settings(ui, ctx);
                }
            });
        keep
    }

    /// The export dialog's choices and buttons; returns false once it is closed.
    fn export_settings(&mut self, ui: &mut egui::Ui, ctx: &egui::Context) -> bool {
        let mut keep = true;
        self.dialogs.browser.show(ui, &["png"]);
        let (vw, vh) = self.preview.view_size;
        let export = &mut self.export;
        ui.horizontal(|ui| {
            ui.radio_value(
                &mut export.at_view_size,
                true,
                format!("window size ({vw}×{vh})"),
            );
            ui.radio_value(&mut export.at_view_size, false, "size");
            ui.add_enabled(
                !export.at_view_size,
                egui::DragValue::new(&mut export.size.0).range(1..=65535),
            );
            ui.label("×");
            ui.add_enabled(
                !export.at_view_size,
                egui::DragValue::new(&mut export.size.1).range(1..=65535),
            );
        });
        ui.horizontal(|ui| {
            ui.label("samples N×N");
            ui.add(egui::Slider::new(&mut self.doc.scene.image.samples, 1..=16));
        });
        ui.horizontal(|ui| {
            if ui.button("Export").clicked() {
                self.start_export(ctx);
            }
            if ui.button("Close").clicked() {
                keep = false;
            }
        });
        keep
    }

    /// The unsaved-changes question before `pending` (Enter saves, N discards, Escape
    /// cancels); returns whether it stays open.
    fn unsaved_dialog(&mut self, ctx: &egui::Context, pending: Pending) -> bool {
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
        let mut keep = true;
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
        let Some(save_first) = choice else {
            return keep;
        };
        if save_first && !self.save() {
            // No file yet: the save-as dialog is open; the user saves, then quits or
            // opens again.
            return false;
        }
        match pending {
            Pending::Quit => self.quit(ctx),
            Pending::Open(p) => self.open(p, false),
        }
        false
    }

    /// Opens the export dialog, suggesting a PNG named after the scene.
    pub(crate) fn open_export_dialog(&mut self) {
        let browser = &mut self.dialogs.browser;
        if !browser.name.to_ascii_lowercase().ends_with(".png") {
            browser.name = self.doc.png_name();
        }
        self.dialogs.current = Some(Dialog::Export);
    }

    /// Starts exporting the scene to the file chosen in the browser (`.png` added to a
    /// name without an extension) at the size chosen in the dialog.
    pub(crate) fn start_export(&mut self, ctx: &egui::Context) {
        let Some(path) = self.dialogs.browser.chosen() else {
            return self.say("export: give the PNG a file name", true);
        };
        let path = if path.extension().is_none() {
            path.with_extension("png")
        } else {
            path
        };
        let mut scene = self.doc.scene.clone();
        let (w, h) = if self.export.at_view_size {
            self.preview.view_size
        } else {
            self.export.size
        };
        scene.image.width = w;
        scene.image.height = h;
        let ctx = ctx.clone();
        match Export::start(scene, path, move || ctx.request_repaint()) {
            Ok(e) => {
                log_line(self.log, || format!("export started: {}", e.path.display()));
                self.export.running = Some(e);
            }
            Err(e) => self.say(e, true),
        }
    }

    /// Reports a finished export in the status line.
    pub(crate) fn export_done(&mut self) {
        let Some(outcome) = self.export.running.as_mut().and_then(Export::finished) else {
            return;
        };
        self.export.running = None;
        match outcome {
            Outcome::Written { path, time } => self.say(
                format!("exported {} in {:.1} s", path.display(), time.as_secs_f64()),
                false,
            ),
            Outcome::Cancelled => self.say("export cancelled", false),
            Outcome::Failed(e) => self.say(e, true),
        }
    }
}

/// The export dialog while an export runs: its file, size, time, progress and Cancel.
fn export_progress(ui: &mut egui::Ui, e: &Export) {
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
}
