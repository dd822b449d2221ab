//! The window's input: files dropped on it, requests to close it, the keyboard shortcuts,
//! flying with the keys, and the mouse on the picture (orbit, pan, zoom, and the readout
//! of what is under the pointer).

use crate::app::{ViewerApp, log_line};
use crate::camera;
use crate::dialogs::{Dialog, Pending};
use crate::picture::Placed;
use eframe::egui::{self, Key, KeyboardShortcut, Modifiers, Vec2};
use std::path::PathBuf;

/// Radians of orbit per point of drag.
const ORBIT_PER_POINT: f64 = 0.008;
/// Distances to the target flown per second.
const FLY_SPEED: f64 = 0.6;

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

impl ViewerApp {
    /// The frame's input before anything is drawn: a dropped file, a request to close,
    /// the shortcuts and the flight keys, in that order.
    pub(crate) fn input(&mut self, ctx: &egui::Context) {
        self.dropped_files(ctx);
        self.close_requested(ctx);
        self.shortcuts(ctx);
        self.camera_keys(ctx);
    }

    /// Opens the first file dropped on the window (asking first about unsaved changes).
    fn dropped_files(&mut self, ctx: &egui::Context) {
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
    }

    /// A request to close the window (its close button, Ctrl+Q): with unsaved changes it
    /// is cancelled and the unsaved-changes dialog asks instead.
    fn close_requested(&mut self, ctx: &egui::Context) {
        if !ctx.input(|i| i.viewport().close_requested()) || self.quitting {
            return;
        }
        if self.doc.dirty() {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            if !matches!(self.dialogs.current, Some(Dialog::Unsaved(_))) {
                log_line(self.log, || "unsaved changes: asking before closing".into());
                self.dialogs.current = Some(Dialog::Unsaved(Pending::Quit));
            }
        } else {
            log_line(self.log, || "closing".into());
            self.quitting = true;
        }
    }

    /// Undo, redo, save, open, export, quit and copy, unless a dialog is open.
    fn shortcuts(&mut self, ctx: &egui::Context) {
        if self.dialogs.current.is_some() {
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
            self.doc.history.undo(&mut self.doc.scene);
        }
        if redo {
            self.doc.history.redo(&mut self.doc.scene);
        }
        if save {
            self.save();
        }
        if open {
            self.dialogs.current = Some(Dialog::Open);
        }
        if export {
            self.open_export_dialog();
        }
        if quit {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }

    /// Flight with W A S D Q E (Shift: faster) and R to reset the camera, unless a text
    /// field or a dialog has the keyboard; the complex plane does not fly.
    fn camera_keys(&mut self, ctx: &egui::Context) {
        if ctx.text_edit_focused() || self.dialogs.current.is_some() {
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
        let doc = &mut self.doc;
        if reset {
            doc.scene.camera = doc.home.clone();
        }
        if (fwd != 0.0 || right != 0.0 || up != 0.0) && doc.scene.fractal.plane().is_none() {
            let step = FLY_SPEED * dt * if fast { 4.0 } else { 1.0 };
            camera::fly(&mut doc.scene.camera, fwd * step, right * step, up * step);
            ctx.request_repaint();
        }
    }

    /// The mouse on the picture: on the complex plane a drag pans and the wheel zooms
    /// (the status line shows the point under the pointer); elsewhere a left drag orbits,
    /// a right or middle drag pans, the wheel zooms, and the status line shows the depth
    /// under the pointer.
    pub(crate) fn picture_mouse(&mut self, ui: &egui::Ui, placed: &Placed) {
        if self.doc.scene.fractal.plane().is_some() {
            self.plane_mouse(ui, placed);
        } else {
            self.camera_mouse(ui, placed);
        }
    }

    fn plane_mouse(&mut self, ui: &egui::Ui, placed: &Placed) {
        let Placed {
            rect,
            size,
            aspect,
            response,
        } = placed;
        let fractal = &mut self.doc.scene.fractal;
        // The camera plays no part: any drag pans.
        let d = response.drag_delta();
        if d != Vec2::ZERO {
            camera::plane_pan(fractal, d.x as f64, d.y as f64, size.x as f64);
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                camera::plane_zoom(fractal, (-scroll as f64 * 0.002).exp());
            }
        }
        self.preview.hover_point = response.hover_pos().and_then(|p| {
            camera::plane_point(
                fractal,
                ((p.x - rect.left()) / rect.width()) as f64,
                ((p.y - rect.top()) / rect.height()) as f64,
                *aspect as f64,
            )
        });
        self.preview.hover_depth = None;
    }

    fn camera_mouse(&mut self, ui: &egui::Ui, placed: &Placed) {
        let Placed {
            rect,
            size,
            response,
            ..
        } = placed;
        let cam = &mut self.doc.scene.camera;
        self.preview.hover_point = None;
        let d = response.drag_delta();
        if response.dragged_by(egui::PointerButton::Primary) && d != Vec2::ZERO {
            camera::orbit(
                cam,
                -d.x as f64 * ORBIT_PER_POINT,
                d.y as f64 * ORBIT_PER_POINT,
            );
        } else if (response.dragged_by(egui::PointerButton::Secondary)
            || response.dragged_by(egui::PointerButton::Middle))
            && d != Vec2::ZERO
        {
            camera::pan(cam, d.x as f64, d.y as f64, size.y as f64);
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                camera::zoom(cam, (-scroll as f64 * 0.002).exp());
            }
        }
        self.preview.hover_depth = response.hover_pos().and_then(|p| {
            let s = self.preview.shown.as_ref()?;
            s.frame.depth_at(
                (p.x - rect.left()) / rect.width(),
                (p.y - rect.top()) / rect.height(),
            )
        });
        // A double-click focuses the lens on the surface under the mouse.
        if response.double_clicked()
            && let (Some(p), Some(depth)) = (response.hover_pos(), self.preview.hover_depth)
        {
            let (fx, fy) = (
                ((p.x - rect.left()) / rect.width()) as f64,
                ((p.y - rect.top()) / rect.height()) as f64,
            );
            let aspect = (rect.width() / rect.height().max(1.0)) as f64;
            let cam = &mut self.doc.scene.camera;
            cam.focus_distance = camera::focus_at(cam, fx, fy, aspect, depth as f64);
        }
    }
}
