//! The preview in the window: the handle of the progressive renderer ([`Previewer`]),
//! what was last asked of it, the texture of the last pass shown, and the readouts of the
//! status line (frames per second, the depth or plane point under the mouse, the engine's
//! refusal of the scene). The mouse controls on the picture are in `input.rs`.

use crate::panel::ViewSettings;
use crate::preview::{Frame, Previewer, Request};
use eframe::egui::{self, Color32, Pos2, Rect, Vec2};
use marcher_core::Scene;
use marcher_core::scene::Image;
use std::collections::VecDeque;
use std::time::{Duration, Instant};

/// The last picture shown.
pub(crate) struct Shown {
    /// The pass it is.
    pub(crate) frame: Frame,
    /// Its pixels, on the GPU.
    pub(crate) texture: egui::TextureHandle,
}

/// Where the picture was drawn, for the mouse controls.
pub(crate) struct Placed {
    /// The picture's rectangle, in points.
    pub(crate) rect: Rect,
    /// Its size, in points.
    pub(crate) size: Vec2,
    /// Its width over its height (the scene image's).
    pub(crate) aspect: f32,
    /// The clicks, drags and hovering over it.
    pub(crate) response: egui::Response,
}

/// The preview's state.
pub(crate) struct PreviewState {
    /// The progressive renderer.
    pub(crate) previewer: Previewer,
    /// The viewer's own settings (the preview's samples).
    pub(crate) settings: ViewSettings,
    /// The scene, view size and samples asked for last (sent, or refused by validation).
    last_request: Option<(Scene, u32, u32, u32)>,
    /// The id of the request sent last.
    pub(crate) request_id: u64,
    /// The last pass shown.
    pub(crate) shown: Option<Shown>,
    /// When the passes of the last second arrived.
    frame_times: VecDeque<Instant>,
    /// Distance from the eye to the surface under the mouse.
    pub(crate) hover_depth: Option<f32>,
    /// The point of the complex plane under the mouse (plane formulas).
    pub(crate) hover_point: Option<[f64; 2]>,
    /// Why the engine refuses the scene, while it does.
    pub(crate) scene_error: Option<String>,
    /// The picture's size, in pixels.
    pub(crate) view_size: (u32, u32),
    /// The central area's size, in points.
    pub(crate) available: Vec2,
}

impl PreviewState {
    /// A preview with nothing asked yet; `repaint` is called when a pass is ready.
    pub(crate) fn new(repaint: impl Fn() + Send + Sync + 'static) -> Self {
        PreviewState {
            previewer: Previewer::new(repaint),
            settings: ViewSettings { max_samples: 3 },
            last_request: None,
            request_id: 0,
            shown: None,
            frame_times: VecDeque::new(),
            hover_depth: None,
            hover_point: None,
            scene_error: None,
            view_size: (0, 0),
            available: Vec2::ZERO,
        }
    }

    /// Takes a finished pass into the texture; with `log`, says so on stderr.
    pub(crate) fn take_frame(&mut self, ctx: &egui::Context, log: bool) {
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
        crate::app::log_line(log, || {
            format!(
                "frame request={} pass={}/{} scale={} size={}x{} samples={} render_ms={:.1} latency_ms={:.1}",
                frame.request,
                frame.index + 1,
                frame.passes,
                frame.pass.scale,
                frame.width,
                frame.height,
                frame.pass.per_pixel(),
                frame.render_time.as_secs_f64() * 1e3,
                frame.latency.as_secs_f64() * 1e3
            )
        });
        self.shown = Some(Shown { frame, texture });
    }

    /// Submits `scene` at the view's size when it (or the size) changed, unless the engine
    /// would refuse it (then `scene_error` says why).
    pub(crate) fn request(&mut self, scene: &Scene) {
        let (w, h) = self.view_size;
        if w == 0 || h == 0 {
            return;
        }
        let key = (scene.clone(), w, h, self.settings.max_samples);
        if self.last_request.as_ref() == Some(&key) {
            return;
        }
        if let Err(v) = marcher_scene::validate(scene) {
            self.scene_error = Some(format!("{}: {}", v.field, v.message));
            self.last_request = Some(key);
            return;
        }
        self.scene_error = None;
        self.request_id = self.previewer.submit(Request {
            scene: scene.clone(),
            width: w,
            height: h,
            max_samples: self.settings.max_samples,
        });
        self.last_request = Some(key);
    }

    /// Lays out the picture in the space left (with the image's shape, or at its very
    /// size for the bench), notes the view's size, and paints the last pass shown.
    pub(crate) fn paint(&mut self, ui: &mut egui::Ui, image: &Image, bench: bool) -> Placed {
        let avail = ui.available_rect_before_wrap();
        self.available = avail.size();
        let ppp = ui.ctx().pixels_per_point();
        let aspect = image.width as f32 / image.height.max(1) as f32;
        let (w, h) = if bench {
            // The bench renders the scene's own size, whatever the window.
            (image.width as f32 / ppp, image.height as f32 / ppp)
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
        Placed {
            rect,
            size: Vec2::new(w, h),
            aspect,
            response,
        }
    }

    /// The preview's part of the status line: frames per second, the picture shown, the
    /// refinement under way, and what is under the mouse.
    pub(crate) fn status(&self, ui: &mut egui::Ui) {
        let fps = self.frame_times.len();
        ui.label(format!("{fps} fps"));
        if let Some(s) = &self.shown {
            let f = &s.frame;
            ui.separator();
            ui.label(format!(
                "{}×{} · {} samples/px · {:.0} ms · {}",
                f.width,
                f.height,
                f.pass.per_pixel(),
                f.render_time.as_secs_f64() * 1e3,
                f.device.as_deref().map_or("CPU".to_string(), |g| format!("GPU {g}")),
            ))
            .on_hover_text(
                "Size, samples per pixel and render time of the picture shown, and the device that rendered it",
            );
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
    }
}
