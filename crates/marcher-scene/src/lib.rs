//! Marcher's scene files.
//!
//! A scene is read from TOML (`version = 1`, every field optional, unknown keys refused) or
//! from a PNG that Marcher rendered (the scene travels in an `iTXt` chunk). Every error
//! names the file, the line and column, and the field.
#![warn(missing_docs)]

pub mod legacy;
mod locate;
mod texture;
mod validate;

use marcher_core::Scene;
use std::path::{Path, PathBuf};

pub use validate::{MAX_SAMPLES, Violation, validate};

/// The keyword of the PNG text chunk that carries the scene's TOML.
pub const PNG_SCENE_KEY: &str = "marcher:scene";

/// Why a scene could not be read.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// The file was read but its content is wrong.
    #[error("{file}:{line}:{column}: {field}{message}", field = field_prefix(.field))]
    Invalid {
        /// The file's name as given.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// Dotted path of the field (`camera.fov_y_deg`, `light[0].radius`), when known.
        field: Option<String>,
        /// What is wrong.
        message: String,
    },
    /// A PNG without an embedded scene.
    #[error("{path}: this PNG carries no Marcher scene (no `{PNG_SCENE_KEY}` text chunk)")]
    NoEmbeddedScene {
        /// The file.
        path: PathBuf,
    },
    /// A PNG that could not be decoded.
    #[error("{path}: not a readable PNG: {message}")]
    BadPng {
        /// The file.
        path: PathBuf,
        /// The decoder's message.
        message: String,
    },
}

fn field_prefix(field: &Option<String>) -> String {
    field.as_ref().map(|f| format!("{f}: ")).unwrap_or_default()
}

/// Reads a scene from a file: TOML, a PNG with an embedded scene, or the seed's
/// configuration or scene file — recognised by content, not by name.
pub fn load(path: &Path) -> Result<Scene, SceneError> {
    load_with_notes(path).map(|l| l.scene)
}

/// Like [`load`], also returning the warnings of the seed's files and whether they asked
/// for the window.
pub fn load_with_notes(path: &Path) -> Result<legacy::Legacy, SceneError> {
    let plain = |scene| legacy::Legacy {
        scene,
        warnings: Vec::new(),
        window: false,
    };
    let bytes = std::fs::read(path).map_err(|source| SceneError::Io {
        path: path.into(),
        source,
    })?;
    let name = path.display().to_string();
    if bytes.starts_with(b"\x89PNG\r\n\x1a\n") {
        let text = embedded_scene(&bytes).map_err(|message| SceneError::BadPng {
            path: path.into(),
            message,
        })?;
        let text = text.ok_or_else(|| SceneError::NoEmbeddedScene { path: path.into() })?;
        return parse(&text, &format!("{name} (embedded scene)"), path.parent()).map(plain);
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        let (line, column) = locate::line_col_of_bytes(e.as_bytes(), e.utf8_error().valid_up_to());
        SceneError::Invalid {
            file: name.clone(),
            line,
            column,
            field: None,
            message: "not UTF-8 text".into(),
        }
    })?;
    if legacy::is_legacy(&text) {
        return legacy::read(path, &text);
    }
    parse(&text, &name, path.parent()).map(plain)
}

/// The scene TOML stored in a PNG's `marcher:scene` chunk, if any.
pub fn embedded_scene(png_bytes: &[u8]) -> Result<Option<String>, String> {
    let decoder = png::Decoder::new(std::io::Cursor::new(png_bytes));
    let reader = decoder.read_info().map_err(|e| e.to_string())?;
    let info = reader.info();
    for chunk in &info.utf8_text {
        if chunk.keyword == PNG_SCENE_KEY {
            return chunk.get_text().map(Some).map_err(|e| e.to_string());
        }
    }
    Ok(None)
}

/// Parses and validates a TOML scene; `file` names it in messages. Relative texture paths
/// are resolved against the current folder.
pub fn from_toml_str(src: &str, file: &str) -> Result<Scene, SceneError> {
    parse(src, file, None)
}

/// Parses, validates and loads the resources of a TOML scene whose relative paths start in
/// `base` (the scene file's folder).
pub fn parse(src: &str, file: &str, base: Option<&Path>) -> Result<Scene, SceneError> {
    let mut scene: Scene = toml::from_str(src).map_err(|e| locate::toml_error(src, file, &e))?;
    validate(&scene).map_err(|v| locate::invalid(src, file, &v.field, v.message))?;
    load_resources(&mut scene, base)
        .map_err(|v| locate::invalid(src, file, &v.field, v.message))?;
    Ok(scene)
}

/// Loads the files a scene refers to (the orbit-trap texture) into it, and makes their
/// paths absolute.
pub fn load_resources(scene: &mut Scene, base: Option<&Path>) -> Result<(), validate::Violation> {
    let trap = &mut scene.orbit_trap;
    trap.texture_image = None;
    if let Some(rel) = &trap.texture {
        let path = base.unwrap_or(Path::new("")).join(rel);
        let texture = texture::load(&path).map_err(|message| validate::Violation {
            field: "orbit_trap.texture".into(),
            message: format!("cannot read texture {}: {message}", path.display()),
        })?;
        trap.texture_image = Some(std::sync::Arc::new(texture));
        // From here on the scene names the file absolutely, so the copy embedded in a
        // rendered PNG (or written by `convert`) finds it from wherever it is read.
        if let Ok(absolute) = std::path::absolute(&path) {
            trap.texture = Some(absolute.display().to_string());
        }
    }
    Ok(())
}

/// The scene as TOML, complete (every field written), which [`from_toml_str`] reads back
/// to the same scene.
pub fn to_toml_string(scene: &Scene) -> String {
    toml::to_string(scene).expect("a scene always serialises")
}

#[cfg(test)]
mod tests;
