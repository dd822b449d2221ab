//! Marcher's scene files.
//!
//! A scene is read from TOML (`version = 1`, every field optional, unknown keys refused) or
//! from a PNG that Marcher rendered (the scene travels in an `iTXt` chunk). Every error
//! names the file, the line and column, and the field.
#![warn(missing_docs)]

pub mod animation;
pub mod input;
pub mod legacy;
mod locate;
pub mod schema;
mod texture;
mod validate;

use marcher_core::Scene;
use std::path::{Path, PathBuf};

pub use schema::MAX_SAMPLES;
pub use validate::{Violation, validate};

/// The keyword of the PNG text chunk that carries the scene's TOML.
pub const PNG_SCENE_KEY: &str = "marcher:scene";

/// Why a scene could not be read.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read: the system refused, it is not a regular file, or it is
    /// larger than a scene may be.
    #[error(transparent)]
    Input(#[from] input::InputError),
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
        /// The file, as shown.
        path: String,
    },
    /// A PNG that could not be decoded, or whose scene chunk could not be.
    #[error("{path}: {message}")]
    BadPng {
        /// The file, as shown.
        path: String,
        /// What is wrong, in words.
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

/// What a scene was read from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// A TOML scene file.
    Toml,
    /// A PNG with the scene embedded.
    Png,
    /// The seed's configuration file (and the scene file it names), or a bare scene file.
    Seed,
}

/// A scene read from a file, with what was said along the way.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The scene.
    pub scene: Scene,
    /// What the file was.
    pub format: Format,
    /// Unknown keys and approximations of the seed's files.
    pub warnings: Vec<legacy::Warning>,
    /// The seed's `Window: 1` asked for the interactive window.
    pub window: bool,
    /// Every file read: the scene, the seed's scene file it names, the texture.
    pub inputs: Vec<PathBuf>,
    /// The scene's `[animation]`, made ready; `scene` is the scene as written.
    pub timeline: Option<animation::Timeline>,
    /// Where each field was set, for messages about the scene found after it was read.
    source: Source,
}

/// Where a loaded scene's fields were set.
#[derive(Clone, Debug)]
enum Source {
    /// A TOML text (of a file, or embedded in a PNG) and its name.
    Toml { file: String, text: String },
    /// The seed's files: the configuration's name and the lines that set fields.
    Seed {
        file: String,
        origins: Vec<legacy::Origin>,
    },
}

impl Loaded {
    /// The scene of `frame` of the animation (the scene as written where there is none),
    /// or the error placed at the line of the field refused.
    pub fn frame(&self, frame: f64) -> Result<Scene, SceneError> {
        match &self.timeline {
            None => Ok(self.scene.clone()),
            Some(t) => t
                .scene_at(frame)
                .map_err(|v| self.error_at(&v.field, v.message)),
        }
    }

    /// An error about `field` of the scene (a dotted path: `image.width`), placed at the
    /// line of the file that set it, or at the start of the file where no line did.
    pub fn error_at(&self, field: &str, message: String) -> SceneError {
        match &self.source {
            Source::Toml { file, text } => locate::invalid(text, file, field, message),
            Source::Seed { file, origins } => legacy::locate(origins, file, field, message),
        }
    }
}

/// Like [`load`], also returning the file's format, the warnings of the seed's files,
/// whether they asked for the window, and every file read.
pub fn load_with_notes(path: &Path) -> Result<Loaded, SceneError> {
    let file = input::open_regular(path)?;
    let name = input::shown(path);
    let mut head = [0u8; 8];
    let n = read_head(&file, &mut head).map_err(|source| input::InputError::Io {
        path: name.clone(),
        source,
    })?;
    let mut loaded = if head[..n] == *b"\x89PNG\r\n\x1a\n" {
        let text = png_scene(file, path)?;
        let file = format!("{name} (embedded scene)");
        let (scene, timeline) = parse_animated(&text, &file, path.parent())?;
        Loaded {
            scene,
            format: Format::Png,
            warnings: Vec::new(),
            window: false,
            timeline,
            inputs: vec![path.to_path_buf()],
            source: Source::Toml { file, text },
        }
    } else {
        let bytes = input::read_limited(file, path, input::MAX_TEXT_BYTES, "scene file")?;
        let text = String::from_utf8(bytes).map_err(|e| {
            let (line, column) =
                locate::line_col_of_bytes(e.as_bytes(), e.utf8_error().valid_up_to());
            SceneError::Invalid {
                file: name.clone(),
                line,
                column,
                field: None,
                message: "not UTF-8 text".into(),
            }
        })?;
        if legacy::is_legacy(&text) {
            legacy::read(path, &text)?
        } else {
            let (scene, timeline) = parse_animated(&text, &name, path.parent())?;
            Loaded {
                scene,
                format: Format::Toml,
                warnings: Vec::new(),
                window: false,
                timeline,
                inputs: vec![path.to_path_buf()],
                source: Source::Toml { file: name, text },
            }
        }
    };
    if let Some(texture) = &loaded.scene.orbit_trap.texture {
        loaded.inputs.push(PathBuf::from(texture));
    }
    Ok(loaded)
}

/// The scene TOML embedded in the PNG at `path`, read from its chunks before the image
/// data (the image is not decoded); `Ok(None)` for a PNG that carries none.
pub fn embedded_scene_in(path: &Path) -> Result<Option<String>, SceneError> {
    let file = input::open_regular(path)?;
    match png_scene(file, path) {
        Ok(text) => Ok(Some(text)),
        Err(SceneError::NoEmbeddedScene { .. }) => Ok(None),
        Err(e) => Err(e),
    }
}

/// Reads up to `head.len()` bytes from the start of `file`, then seeks back to the start.
fn read_head(mut file: &std::fs::File, head: &mut [u8]) -> std::io::Result<usize> {
    use std::io::{Read, Seek};
    let mut n = 0;
    while n < head.len() {
        match file.read(&mut head[n..])? {
            0 => break,
            k => n += k,
        }
    }
    file.rewind()?;
    Ok(n)
}

/// The scene TOML of the PNG `file` (opened from `path`), read from its chunks before the
/// image data: the image itself is not decoded.
fn png_scene(file: std::fs::File, path: &Path) -> Result<String, SceneError> {
    let bad = |message: String| SceneError::BadPng {
        path: input::shown(path),
        message,
    };
    match embedded_scene_from(std::io::BufReader::new(file)) {
        Ok(Some(text)) => Ok(text),
        Ok(None) => Err(SceneError::NoEmbeddedScene {
            path: input::shown(path),
        }),
        Err(message) => Err(bad(message)),
    }
}

/// Most bytes the PNG decoder may allocate for the chunks before the image data (the
/// scene's text included).
const PNG_CHUNK_LIMIT: usize = 64 << 20;

/// The decoder's words with each `ChunkType { type: IHDR, critical: … }` (its debug form)
/// written as the chunk's name, `IHDR` (bytes outside ASCII escaped).
fn plain_chunk_types(text: &str) -> String {
    const START: &str = "ChunkType { type: ";
    let mut out = String::new();
    let mut rest = text;
    while let Some(i) = rest.find(START) {
        out.push_str(&rest[..i]);
        let after = &rest[i + START.len()..];
        let (name, tail) = after.split_once(", critical").unwrap_or((after, ""));
        let name: String = name
            .chars()
            .flat_map(|c| {
                if c.is_ascii_graphic() {
                    vec![c]
                } else {
                    format!("\\u{{{:x}}}", c as u32).chars().collect()
                }
            })
            .collect();
        out.push_str(&format!("`{name}`"));
        rest = tail.split_once('}').map_or("", |(_, t)| t);
    }
    out.push_str(rest);
    input::shorten(&out)
}

/// The scene TOML stored in a PNG's `marcher:scene` chunk, if any. The error is a
/// sentence for a user: the file is not a PNG that can be read, or its scene chunk is
/// not UTF-8 text.
pub fn embedded_scene(png_bytes: &[u8]) -> Result<Option<String>, String> {
    embedded_scene_from(std::io::Cursor::new(png_bytes))
}

fn embedded_scene_from<R: std::io::BufRead + std::io::Seek>(
    mut r: R,
) -> Result<Option<String>, String> {
    let decoder = png::Decoder::new_with_limits(
        &mut r,
        png::Limits {
            bytes: PNG_CHUNK_LIMIT,
        },
    );
    let reader = decoder.read_info().map_err(png_message)?;
    let unreadable = || {
        format!(
            "its `{PNG_SCENE_KEY}` chunk is damaged, not UTF-8 text, or larger than {} MiB \
             once decompressed, so its scene cannot be read",
            input::MAX_TEXT_BYTES >> 20
        )
    };
    if let Some(chunk) = reader
        .info()
        .utf8_text
        .iter()
        .find(|c| c.keyword == PNG_SCENE_KEY)
    {
        // Decompressed with a bound (a small compressed chunk may inflate to gigabytes).
        let mut chunk = chunk.clone();
        chunk
            .decompress_text_with_limit(input::MAX_TEXT_BYTES as usize)
            .map_err(|_| unreadable())?;
        return chunk.get_text().map(Some).map_err(|_| unreadable());
    }
    drop(reader);
    // The decoder skips a text chunk it cannot decode: tell that from a PNG without one.
    r.rewind().map_err(|e| format!("cannot be read: {e}"))?;
    if has_scene_chunk(&mut r) {
        return Err(unreadable());
    }
    Ok(None)
}

/// Whether the PNG read by `r` has an `iTXt` chunk named [`PNG_SCENE_KEY`] before its image
/// data, whatever its content.
fn has_scene_chunk<R: std::io::Read + std::io::Seek>(r: &mut R) -> bool {
    let mut signature = [0u8; 8];
    if r.read_exact(&mut signature).is_err() {
        return false;
    }
    let key = PNG_SCENE_KEY.as_bytes();
    let mut header = [0u8; 8];
    while r.read_exact(&mut header).is_ok() {
        let len = u32::from_be_bytes([header[0], header[1], header[2], header[3]]) as i64;
        let kind = &header[4..8];
        if kind == b"IDAT" || kind == b"IEND" {
            return false;
        }
        let mut skip = len + 4;
        if kind == b"iTXt" && len as usize > key.len() {
            let mut name = vec![0u8; key.len() + 1];
            if r.read_exact(&mut name).is_err() {
                return false;
            }
            if name[..key.len()] == *key && name[key.len()] == 0 {
                return true;
            }
            skip -= name.len() as i64;
        }
        if r.seek(std::io::SeekFrom::Current(skip)).is_err() {
            return false;
        }
    }
    false
}

/// A PNG decoder's error as a sentence.
pub fn png_message(e: png::DecodingError) -> String {
    match e {
        png::DecodingError::IoError(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => {
            "not a valid PNG: it ends too early".to_string()
        }
        png::DecodingError::IoError(e) => format!("cannot be read: {e}"),
        png::DecodingError::Format(e) => {
            format!("not a valid PNG: {}", plain_chunk_types(&e.to_string()))
        }
        png::DecodingError::Parameter(e) => format!("cannot be decoded: {e}"),
        png::DecodingError::LimitsExceeded => format!(
            "not read: its chunks before the image need more than {} MiB",
            PNG_CHUNK_LIMIT >> 20
        ),
    }
}

/// Parses and validates a TOML scene; `file` names it in messages. Relative texture paths
/// are resolved against the current folder.
pub fn from_toml_str(src: &str, file: &str) -> Result<Scene, SceneError> {
    parse(src, file, None)
}

/// Parses, validates and loads the resources of a TOML scene whose relative paths start in
/// `base` (the scene file's folder).
pub fn parse(src: &str, file: &str, base: Option<&Path>) -> Result<Scene, SceneError> {
    parse_animated(src, file, base).map(|(scene, _)| scene)
}

/// Like [`parse`], also reading the scene's `[animation]`, made ready as a timeline.
pub fn parse_animated(
    src: &str,
    file: &str,
    base: Option<&Path>,
) -> Result<(Scene, Option<animation::Timeline>), SceneError> {
    use serde::Deserialize;
    let located = |e: toml::de::Error| locate::toml_error(src, file, &e);
    let mut document = toml::de::DeTable::parse(src).map_err(located)?;
    // The animation is read apart from the scene; the spans of both stay the file's.
    let animation = document.get_mut().remove("animation");
    let mut scene = Scene::deserialize(toml::de::Deserializer::from(document)).map_err(located)?;
    let animation = animation
        .map(|value| animation::Animation::deserialize(toml::de::ValueDeserializer::from(value)))
        .transpose()
        .map_err(located)?;
    let invalid = |v: Violation| locate::invalid(src, file, &v.field, v.message);
    validate(&scene).map_err(invalid)?;
    load_resources(&mut scene, base).map_err(invalid)?;
    let timeline = animation
        .map(|a| animation::Timeline::new(&a, &scene))
        .transpose()
        .map_err(invalid)?;
    Ok((scene, timeline))
}

/// Loads the files a scene refers to (the orbit-trap texture, the environment map) into it, and makes their
/// paths absolute.
pub fn load_resources(scene: &mut Scene, base: Option<&Path>) -> Result<(), validate::Violation> {
    let trap = &mut scene.orbit_trap;
    trap.texture_image = None;
    if let Some(rel) = &trap.texture {
        let path = base.unwrap_or(Path::new("")).join(rel);
        let texture = texture::load(&path).map_err(|message| validate::Violation {
            field: "orbit_trap.texture".into(),
            message: format!(
                "cannot read texture {}: {}",
                input::shown(&path),
                input::shorten(&message)
            ),
        })?;
        trap.texture_image = Some(std::sync::Arc::new(texture));
        // From here on the scene names the file absolutely, so the copy embedded in a
        // rendered PNG (or written by `convert`) finds it from wherever it is read.
        if let Ok(absolute) = std::path::absolute(&path) {
            trap.texture = Some(absolute.display().to_string());
        }
    }
    let background = &mut scene.background;
    background.environment_image = None;
    if let Some(rel) = &background.environment {
        let path = base.unwrap_or(Path::new("")).join(rel);
        let map = texture::load_environment(&path).map_err(|message| validate::Violation {
            field: "background.environment".into(),
            message: format!(
                "cannot read environment map {}: {}",
                input::shown(&path),
                input::shorten(&message)
            ),
        })?;
        background.environment_image = Some(std::sync::Arc::new(map));
        if let Ok(absolute) = std::path::absolute(&path) {
            background.environment = Some(absolute.display().to_string());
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
