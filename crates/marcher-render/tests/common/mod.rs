//! Helpers shared by the engine's integration tests.
#![allow(dead_code)]

use marcher_core::Scene;
use marcher_render::{Film, RenderOptions, Rgb8};
use std::path::{Path, PathBuf};

/// The repository root.
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn load(rel: &str) -> Scene {
    marcher_scene::load(&repo().join(rel)).unwrap_or_else(|e| panic!("{e}"))
}

pub fn render(scene: &Scene, threads: Option<usize>, aovs: bool) -> Film {
    marcher_render::render(
        scene,
        &RenderOptions {
            threads,
            aovs,
            ..Default::default()
        },
    )
    .unwrap()
}

/// The film as it would be written to an 8-bit PNG, decoded back.
pub fn to_rgb8(scene: &Scene, film: &Film) -> Rgb8 {
    let bytes = marcher_render::png_bytes(film, scene.output.transfer(), 8, None).unwrap();
    let dir = std::env::temp_dir().join(format!("marcher-render-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!(
        "{:x}.png",
        bytes.len() ^ bytes.iter().map(|&b| b as usize).sum::<usize>()
    ));
    std::fs::write(&path, &bytes).unwrap();
    let img = Rgb8::read_png(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    img
}
