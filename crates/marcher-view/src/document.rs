//! The document: the scene being edited, the file it belongs to, what was last saved (so
//! the window knows about unsaved changes), the camera to reset to, and undo/redo.

use crate::files::{self, Opened};
use crate::history::History;
use marcher_core::Scene;
use marcher_core::scene::CameraSpec;
use marcher_scene::animation::Animation;
use std::path::{Path, PathBuf};

/// The scene in the window and its file.
pub(crate) struct Document {
    /// The scene as edited; every picture shows it.
    pub(crate) scene: Scene,
    /// The camera that Reset (R) goes back to: the one the scene was opened with.
    pub(crate) home: CameraSpec,
    /// The file the scene came from or was saved to last.
    pub(crate) path: Option<PathBuf>,
    /// Whether `path` is a TOML scene (so Save may write back to it).
    pub(crate) path_is_toml: bool,
    /// The scene as last opened or saved.
    pub(crate) saved: Scene,
    /// Undo/redo of the settled changes.
    pub(crate) history: History,
    /// The scene's animation, as edited in the timeline.
    pub(crate) animation: Option<Animation>,
    /// The animation as last opened or saved.
    pub(crate) saved_animation: Option<Animation>,
    /// The frame the timeline is at (the scene holds that frame's values of the animated
    /// fields).
    pub(crate) frame: u32,
}

impl Document {
    /// A document for `scene` (with its animation, if any) from `path` (if any), at frame
    /// 0, with nothing to undo or save.
    pub(crate) fn animated(
        scene: Scene,
        animation: Option<Animation>,
        path: Option<PathBuf>,
        path_is_toml: bool,
    ) -> Self {
        let mut doc = Document {
            saved_animation: animation.clone(),
            animation,
            frame: 0,
            home: scene.camera.clone(),
            saved: scene.clone(),
            history: History::new(&scene),
            scene,
            path,
            path_is_toml,
        };
        // The picture starts at frame 0, as `marcher render` draws an animated scene.
        let _ = crate::timeline::go_to(&mut doc, 0);
        doc.home = doc.scene.camera.clone();
        doc
    }

    /// Whether the scene differs from the one last opened or saved.
    pub(crate) fn dirty(&self) -> bool {
        self.scene != self.saved || self.animation != self.saved_animation
    }

    /// The window's title: the file's name, marked while there are unsaved changes.
    pub(crate) fn title(&self) -> String {
        let name = self
            .path
            .as_ref()
            .and_then(|p| p.file_name())
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "untitled".into());
        format!("{}{name} — Marcher", if self.dirty() { "• " } else { "" })
    }

    /// Replaces everything by a scene just read from a file; returns its warnings.
    pub(crate) fn replace(&mut self, opened: Opened) -> Vec<String> {
        *self = Document::animated(
            opened.scene,
            opened.animation,
            Some(opened.path),
            opened.is_toml,
        );
        opened.warnings
    }

    /// Writes the scene to `path` as TOML; on success that file is the document's.
    pub(crate) fn save_to(&mut self, path: PathBuf) -> Result<(), String> {
        crate::timeline::check(self)?;
        files::save_toml(&self.scene, self.animation.as_ref(), &path)?;
        self.saved = self.scene.clone();
        self.saved_animation = self.animation.clone();
        self.path = Some(path);
        self.path_is_toml = true;
        Ok(())
    }

    /// The file name the save-as dialog suggests: the scene file's own name with `.toml`.
    pub(crate) fn toml_name(&self) -> String {
        self.path
            .as_deref()
            .map(files::toml_sibling)
            .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
            .unwrap_or_else(|| "scene.toml".into())
    }

    /// The file name the export dialog suggests: the scene file's stem with `.png`.
    pub(crate) fn png_name(&self) -> String {
        let stem = self
            .path
            .as_deref()
            .and_then(Path::file_stem)
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "marcher".into());
        format!("{stem}.png")
    }
}
