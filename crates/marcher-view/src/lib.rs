//! Marcher's live viewer (`marcher view`): a window (eframe/egui on OpenGL) showing a scene
//! rendered progressively by the CPU engine — coarse at once, then full resolution, then
//! antialiased — while the camera flies and the parameters change.
//!
//! The pieces that need no window are modules of their own and unit-tested: the camera
//! controls ([`camera`]), the progressive renderer ([`preview`]), undo/redo ([`history`]),
//! files and presets ([`files`]), PNG export ([`export`]) and the bench path ([`bench`](mod@bench)).
#![warn(missing_docs)]

mod app;
pub mod bench;
pub mod camera;
mod dialogs;
mod document;
pub mod export;
pub mod files;
pub mod history;
mod input;
pub mod panel;
mod picture;
pub mod preview;
mod timeline;

use marcher_core::Scene;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};

/// What `marcher view` opens.
pub struct ViewOptions {
    /// The scene shown first.
    pub scene: Scene,
    /// Its `[animation]`, where it has one (the timeline shows it).
    pub animation: Option<marcher_scene::animation::Animation>,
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
/// panel, with the timeline below it for an `animated` scene (corrected once the panels
/// are drawn).
pub fn window_size(width: u32, height: u32, bench: bool, animated: bool) -> [f32; 2] {
    let panel = if bench { 0.0 } else { app::PANEL_WIDTH };
    let timeline = if animated && !bench {
        app::TIMELINE_HEIGHT
    } else {
        0.0
    };
    let [w, h] = picture_size(width, height);
    [w + panel, h + app::BARS_HEIGHT + timeline]
}

/// Opens the window and runs until it is closed.
///
/// When another X11 client destroys the window (a window manager's bug, a script's
/// `DestroyWindow`), winit 0.30's X11 backend panics on its next request about the window
/// (`TranslateCoordinates` answers `BadWindow`, `GetGeometry` `BadDrawable`, and winit
/// unwraps them; eframe ignores winit's `Destroyed` event). Such a panic, from winit's
/// X11 code with the window gone from the server, ends the process with
/// [`DESTROYED_MESSAGE`] on stderr and exit status 1 instead of a panic message and an
/// abort (status 134 in release builds); every other panic goes to the hook in place
/// before.
pub fn run(opts: ViewOptions) -> Result<(), ViewError> {
    let size = window_size(
        opts.scene.image.width,
        opts.scene.image.height,
        opts.bench,
        opts.animation.is_some(),
    );
    let native = eframe::NativeOptions {
        viewport: eframe::egui::ViewportBuilder::default()
            .with_title("Marcher")
            .with_app_id("marcher")
            .with_inner_size(size)
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Glow,
        ..Default::default()
    };
    // The X11 id of the window, once it is open (0 until then: no window has id 0).
    let window = Arc::new(AtomicU32::new(0));
    let previous = exit_when_destroyed(window.clone());
    let result = eframe::run_native(
        "Marcher",
        native,
        Box::new(move |cc| {
            window.store(x11_window(cc).unwrap_or(0), Ordering::Relaxed);
            Ok(Box::new(app::ViewerApp::new(cc, opts)))
        }),
    )
    .map_err(|e| ViewError::Window(e.to_string()));
    // The window is closed: the panic hook of before, again.
    drop(std::panic::take_hook());
    std::panic::set_hook(Box::new(move |info| previous(info)));
    result
}

/// What the viewer says on stderr, before it exits with status 1, when its window was
/// destroyed by another X11 client.
pub const DESTROYED_MESSAGE: &str =
    "marcher: view: the window was closed from outside (destroyed by another X11 client)";

type PanicHook = Box<dyn Fn(&std::panic::PanicHookInfo<'_>) + Sync + Send + 'static>;

/// Installs the panic hook that exits cleanly when winit's X11 backend panics because the
/// window (X11 id in `window`) is gone; returns the hook it replaced, which it calls for
/// every other panic. A hook runs before the abort of `panic = "abort"`, so this works in
/// release builds too.
fn exit_when_destroyed(window: Arc<AtomicU32>) -> Arc<PanicHook> {
    let previous: Arc<PanicHook> = Arc::new(std::panic::take_hook());
    let chained = previous.clone();
    std::panic::set_hook(Box::new(move |info| {
        let id = window.load(Ordering::Relaxed);
        if info.location().is_some_and(|l| in_winit_x11(l.file())) && id != 0 && gone(id) {
            eprintln!("{DESTROYED_MESSAGE}");
            std::process::exit(1);
        }
        chained(info)
    }));
    previous
}

/// Whether a source file is winit's X11 backend (as a panic's location names it).
fn in_winit_x11(file: &str) -> bool {
    let file = file.replace('\\', "/");
    file.contains("/platform_impl/linux/x11/")
        && file
            .split('/')
            .any(|part| part == "winit" || part.starts_with("winit-"))
}

/// The X11 id of the window eframe opened, if it is an X11 window.
fn x11_window(cc: &eframe::CreationContext<'_>) -> Option<u32> {
    use raw_window_handle::{HasWindowHandle as _, RawWindowHandle};
    match cc.window_handle().ok()?.as_raw() {
        RawWindowHandle::Xlib(h) => u32::try_from(h.window).ok(),
        RawWindowHandle::Xcb(h) => Some(h.window.get()),
        _ => None,
    }
}

/// Whether the X server (`DISPLAY`, as winit found it) says that window `id` does not
/// exist: asked on a connection of its own, as the panicking one is winit's.
fn gone(id: u32) -> bool {
    use x11rb::errors::ReplyError;
    use x11rb::protocol::ErrorKind;
    use x11rb::protocol::xproto::ConnectionExt as _;
    let Ok((conn, _)) = x11rb::rust_connection::RustConnection::connect(None) else {
        return false;
    };
    let reply = conn.get_window_attributes(id).map(|c| c.reply());
    matches!(reply, Ok(Err(ReplyError::X11Error(e))) if e.error_kind == ErrorKind::Window)
}

#[cfg(test)]
mod tests {
    use super::in_winit_x11;

    #[test]
    fn only_winit_x11_sources_count_as_the_window_system_panicking() {
        let registry = "/root/.cargo/registry/src/index.crates.io-1949cf8c6b5b557f";
        for yes in [
            format!("{registry}/winit-0.30.13/src/platform_impl/linux/x11/window.rs"),
            format!("{registry}/winit-0.30.13/src/platform_impl/linux/x11/util/geometry.rs"),
            "/home/u/winit/src/platform_impl/linux/x11/event_processor.rs".to_string(),
        ] {
            assert!(in_winit_x11(&yes), "{yes}");
        }
        for no in [
            format!("{registry}/winit-0.30.13/src/platform_impl/linux/wayland/window/mod.rs"),
            format!("{registry}/winit-0.30.13/src/window.rs"),
            format!("{registry}/eframe-0.37.0/src/native/glow_integration.rs"),
            format!("{registry}/x11rb-0.13.2/src/platform_impl/linux/x11/a.rs"),
            "crates/marcher-view/src/app.rs".to_string(),
        ] {
            assert!(!in_winit_x11(&no), "{no}");
        }
    }
}
