//! What every front end (the command line, the viewer's export, Python) does before and
//! after a render, written once: the caller's overrides of the image, validation, the
//! pixel budget, the thread count, and a PNG that carries the scene it shows.

use crate::{Film, RenderError};
use marcher_core::Scene;
use marcher_core::scene::RenderMode;
use marcher_scene::Violation;
use std::path::Path;

/// Most render threads a caller may ask for.
pub const MAX_THREADS: usize = 1024;

/// What a caller changes of a scene's image for one render (`--width`, `width=`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Overrides {
    /// Image width in pixels.
    pub width: Option<u32>,
    /// Image height in pixels.
    pub height: Option<u32>,
    /// N of N×N samples per pixel; with the path tracer, paths per pixel.
    pub samples: Option<u32>,
}

impl Overrides {
    /// The override's name (`width`, `height`, `samples`) that set `field` (a dotted scene
    /// path such as `image.width`), if one did.
    pub fn name_of(&self, field: &str) -> Option<&'static str> {
        [
            ("image.width", "width", self.width),
            ("image.height", "height", self.height),
            ("image.samples", "samples", self.samples),
            ("render.samples", "samples", self.samples),
        ]
        .into_iter()
        .find(|(f, _, set)| *f == field && set.is_some())
        .map(|(_, name, _)| name)
    }
}

/// Why a scene cannot be rendered as asked.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// A field fails validation: `field` is the scene's path, `by` the override that set
    /// it, if one did (so the caller names its flag or argument instead of the file).
    #[error("{}: {}", by.unwrap_or(&violation.field), violation.message)]
    Invalid {
        /// The field and what is wrong with it.
        violation: Violation,
        /// The override that set the field.
        by: Option<&'static str>,
    },
    /// The image is over the pixel budget; `field` is the larger side, `by` its override.
    #[error("{}: {error}", by.unwrap_or(field))]
    TooLarge {
        /// The side that took the image past the budget (`image.width` or `image.height`).
        field: &'static str,
        /// The override that set it.
        by: Option<&'static str>,
        /// The budget's refusal, with the memory the image would need.
        error: RenderError,
    },
}

/// The scene to render: `scene` with `overrides` applied, validated, and within the pixel
/// budget (with the AOV buffers where `aovs`; only the `region` is held where one is
/// rendered, so a tile of an image beyond the budget is fine).
pub fn prepare(
    scene: &Scene,
    overrides: &Overrides,
    aovs: bool,
    region: Option<&crate::Region>,
) -> Result<Scene, SetupError> {
    let mut s = scene.clone();
    s.image.width = overrides.width.unwrap_or(s.image.width);
    s.image.height = overrides.height.unwrap_or(s.image.height);
    match s.render.mode {
        RenderMode::Direct => s.image.samples = overrides.samples.unwrap_or(s.image.samples),
        RenderMode::Path => s.render.samples = overrides.samples.unwrap_or(s.render.samples),
    }
    marcher_scene::validate(&s).map_err(|violation| SetupError::Invalid {
        by: overrides.name_of(&violation.field),
        violation,
    })?;
    if let Some(r) = region {
        // The region's own fit in the image is the engine's to check.
        crate::check_budget(r.width, r.height, aovs).map_err(|error| SetupError::TooLarge {
            field: "region",
            by: Some("region"),
            error,
        })?;
        return Ok(s);
    }
    let (w, h) = (s.image.width, s.image.height);
    crate::check_budget(w, h, aovs).map_err(|error| {
        let field = if w >= h {
            "image.width"
        } else {
            "image.height"
        };
        SetupError::TooLarge {
            field,
            by: overrides.name_of(field),
            error,
        }
    })?;
    Ok(s)
}

/// Refuses a thread count outside 1 to [`MAX_THREADS`] (`None`, every core, is fine).
pub fn check_threads(threads: Option<usize>) -> Result<(), String> {
    match threads {
        Some(t) if !(1..=MAX_THREADS).contains(&t) => {
            Err(format!("must be between 1 and {MAX_THREADS}, got {t}"))
        }
        _ => Ok(()),
    }
}

/// Writes `film` as the PNG of `scene` (its encoding and bit depth), with the scene
/// embedded so that the picture can be rendered again from it: what `marcher render`
/// writes.
pub fn write_scene_png(path: &Path, film: &Film, scene: &Scene) -> std::io::Result<()> {
    let toml = marcher_scene::to_toml_string(scene);
    crate::write_png(
        path,
        film,
        scene.output.transfer(),
        scene.output.bit_depth,
        Some(&toml),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_override_is_named_by_its_name_and_the_scene_by_its_field() {
        let scene = Scene::default();
        let o = Overrides {
            width: Some(0),
            ..Default::default()
        };
        let e = prepare(&scene, &o, false, None).unwrap_err();
        assert!(e.to_string().starts_with("width: must be between 1"), "{e}");
        let mut bad = scene.clone();
        bad.image.samples = 0;
        let e = prepare(&bad, &Overrides::default(), false, None).unwrap_err();
        assert!(e.to_string().starts_with("image.samples: "), "{e}");
        let o = Overrides {
            width: Some(60_000),
            height: Some(60_000),
            samples: None,
        };
        match prepare(&scene, &o, false, None).unwrap_err() {
            SetupError::TooLarge { field, by, .. } => {
                assert_eq!((field, by), ("image.width", Some("width")))
            }
            e => panic!("{e}"),
        }
        let mut tall = scene.clone();
        (tall.image.width, tall.image.height) = (100, 60_000);
        let o = Overrides {
            width: Some(60_000),
            ..Default::default()
        };
        match prepare(&tall, &o, false, None).unwrap_err() {
            SetupError::TooLarge { field, by, .. } => {
                assert_eq!((field, by), ("image.width", Some("width")))
            }
            e => panic!("{e}"),
        }
        let s = prepare(
            &scene,
            &Overrides {
                samples: Some(3),
                ..Default::default()
            },
            true,
            None,
        )
        .unwrap();
        assert_eq!(s.image.samples, 3);
        // With the path tracer `samples` counts paths, and a bad count names the flag.
        let mut path = scene.clone();
        path.render.mode = RenderMode::Path;
        let o = |n| Overrides {
            samples: Some(n),
            ..Default::default()
        };
        let s = prepare(&path, &o(256), false, None).unwrap();
        assert_eq!(
            (s.render.samples, s.image.samples),
            (256, scene.image.samples)
        );
        match prepare(&path, &o(0), false, None).unwrap_err() {
            SetupError::Invalid { violation, by } => {
                assert_eq!(
                    (violation.field.as_str(), by),
                    ("render.samples", Some("samples"))
                )
            }
            e => panic!("{e}"),
        }
        // A tile of an image beyond the budget is within it.
        let big = Overrides {
            width: Some(60_000),
            height: Some(60_000),
            samples: None,
        };
        let tile = crate::Region {
            x: 0,
            y: 0,
            width: 256,
            height: 256,
        };
        assert!(prepare(&scene, &big, false, Some(&tile)).is_ok());
        assert_eq!(
            check_threads(Some(0)).unwrap_err(),
            "must be between 1 and 1024, got 0"
        );
        assert!(check_threads(None).is_ok() && check_threads(Some(1024)).is_ok());
    }
}
