//! Marcher's live viewer (`marcher view`): a window (eframe/egui on OpenGL) showing a scene
//! rendered progressively by the CPU engine — coarse at once, then full resolution, then
//! antialiased — while the camera flies and the parameters change.
//!
//! The pieces that need no window are modules of their own and unit-tested: the camera
//! controls ([`camera`]), the progressive renderer ([`preview`]), undo/redo ([`history`]),
//! files and presets ([`files`]), PNG export ([`export`]) and the bench path ([`bench`]).
#![warn(missing_docs)]

mod app;
pub mod bench;
pub mod camera;
pub mod export;
pub mod files;
pub mod history;
pub mod panel;
pub mod preview;

use marcher_core::Scene;
use std::path::PathBuf;

/// What `marcher view` opens.
pub struct ViewOptions {
    /// The scene shown first.
    pub scene: Scene,
    /// The file it came from, if any.
    pub path: Option<PathBuf>,
    /// Whether that file is TOML (so Save may write back to it).
    pub path_is_toml: bool,
    /// Messages to show at the start (the seed's files' warnings).
    pub warnings: Vec<String>,
    /// Fly the bench path, print frames per second, and quit.
    pub bench: bool,
    /// Print a line on stderr per picture shown and per window event (`MARCHER_VIEW_LOG=1`).
    pub log: bool,
}

/// Why the window could not run.
#[derive(Debug, thiserror::Error)]
pub enum ViewError {
    /// No display, no OpenGL, or the window system refused.
    #[error("cannot open the window: {0}")]
    Window(String),
}

/// The size the picture area opens at for a scene image of `width`×`height` pixels,
/// kept between 160×120 and 3840×2160.
pub fn picture_size(width: u32, height: u32) -> [f32; 2] {
    [
        (width as f32).clamp(160.0, 3840.0),
        (height as f32).clamp(120.0, 2160.0),
    ]
}

/// The window's first inner size for a picture of `width`×`height` pixels beside the
/// panel (corrected once the panels are drawn).
pub fn window_size(width: u32, height: u32, bench: bool) -> [f32; 2] {
    let panel = if bench { 0.0 } else { app::PANEL_WIDTH + 16.0 };
    let [w, h] = picture_size(width, height);
    [w + panel, h + app::BARS_HEIGHT]
}

/// Opens the window and runs until it is closed.
pub fn run(opts: ViewOptions) -> Result<(), ViewError> {
    let size = window_size(opts.scene.image.width, opts.scene.image.height, opts.bench);
    let native = eframe::NativeOptions {
        viewport: eframe::egui::ViewportBuilder::default()
            .with_title("Marcher")
            .with_app_id("marcher")
            .with_inner_size(size)
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Glow,
        ..Default::default()
    };
    eframe::run_native(
        "Marcher",
        native,
        Box::new(move |cc| Ok(Box::new(app::ViewerApp::new(cc, opts)))),
    )
    .map_err(|e| ViewError::Window(e.to_string()))
}
