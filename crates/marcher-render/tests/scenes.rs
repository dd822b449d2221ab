//! Every shipped scene renders; the peer scene matches Mandelbulber2's picture; golden
//! images guard the look of the presets.
//!
//! Goldens live in `tests/golden/`; a failing comparison writes the new image to
//! `tests/golden-failures/` (ignored by git). `MARCHER_BLESS=1 cargo test` re-blesses.

mod common;

use marcher_render::{Rgb8, compare};
use std::path::{Path, PathBuf};

fn scene_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            scene_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "toml")
            || p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("Configuration"))
        {
            out.push(p);
        }
    }
}

#[test]
fn every_shipped_scene_renders_tiny_finite_and_not_all_background() {
    let mut files = Vec::new();
    scene_files(&common::repo().join("scenes"), &mut files);
    assert!(files.len() >= 2, "scenes found: {files:?}");
    // An animated preset also shows its last frame (which may fill the picture: a flight
    // ends close to the surface).
    let mut scenes = Vec::new();
    for f in files {
        let loaded = marcher_scene::load_with_notes(&f).unwrap_or_else(|e| panic!("{e}"));
        if let Some(t) = &loaded.timeline {
            let last = t.scene_at((t.frames() - 1) as f64).unwrap();
            scenes.push((f.with_extension("toml (last frame)"), last, true));
        }
        scenes.push((f, loaded.scene, false));
    }
    for (f, mut s, last_frame) in scenes {
        s.image.width = 40;
        s.image.height = 30;
        s.image.samples = 1;
        s.render.samples = s.render.samples.min(4);
        let film = common::render(&s, None, true);
        assert!(
            film.color.iter().flatten().all(|v| v.is_finite()),
            "{}: non-finite colour",
            f.display()
        );
        if s.fractal.plane().is_some() {
            // The plane is all "surface": check the picture is not one flat colour.
            let corner = film.color[0];
            let differ = film.color.iter().filter(|&&c| c != corner).count() as f64;
            let share = differ / film.color.len() as f64;
            assert!(
                share > 0.02,
                "{}: {:.1} % of pixels show anything",
                f.display(),
                100.0 * share
            );
        } else {
            let cover = film.coverage().unwrap();
            assert!(
                cover > 0.02 && (cover < 0.98 || last_frame),
                "{}: {:.1} % of rays hit",
                f.display(),
                100.0 * cover
            );
        }
    }
}

/// Renders `scenes/peers/NAME.toml` and holds it to Mandelbulber2's picture of the same
/// scene (`tests/peers/NAME.mandelbulber2.png`, rendered with one thread so it is exactly
/// reproducible): hit/miss agrees on ≥ 99.5 % of pixels, and where both hit the grey levels
/// differ by ≤ 2 on average.
fn check_peer(name: &str) {
    let s = common::load(&format!("scenes/peers/{name}.toml"));
    let ours = common::to_rgb8(&s, &common::render(&s, None, false));
    let reference = common::repo().join(format!("tests/peers/{name}.mandelbulber2.png"));
    let c = compare(&ours, &Rgb8::read_png(&reference).unwrap()).unwrap();
    assert!(
        c.hit_agreement >= 0.995,
        "{name}: hit/miss agreement {:.4}",
        c.hit_agreement
    );
    assert!(
        c.mean_grey_difference <= 2.0,
        "{name}: mean grey difference {:.3}",
        c.mean_grey_difference
    );
}

#[test]
fn the_peer_julia_scene_matches_mandelbulber2() {
    check_peer("julia_quat");
}

#[test]
fn the_peer_sierpinski_scene_matches_mandelbulber2() {
    check_peer("sierpinski");
}

#[test]
fn the_peer_mandelbulb_scene_matches_mandelbulber2() {
    check_peer("mandelbulb");
}

#[test]
fn the_peer_mandelbox_scene_matches_mandelbulber2() {
    check_peer("mandelbox");
}

/// Whether this platform is the one the goldens were made on (x86-64 Linux): there a
/// render must equal its golden to the byte, since the renderer's arithmetic is the same
/// on every packet width and CPU of it (the scalar fallbacks round as the vector code does).
/// Elsewhere the C library's `powf` (the sRGB curve) may round differently: there at most
/// 1 % of pixels may differ by more than 8 levels and the mean difference must stay under
/// 1 level.
const EXACT_GOLDENS: bool = cfg!(all(target_arch = "x86_64", target_os = "linux"));

/// Compares a render with its golden image (see [`EXACT_GOLDENS`]).
fn check_golden(name: &str, scene_rel: &str, width: u32, height: u32) {
    let mut s = common::load(scene_rel);
    s.image.width = width;
    s.image.height = height;
    let film = common::render(&s, None, false);
    let golden = common::repo()
        .join("tests/golden")
        .join(format!("{name}.png"));
    let bless = std::env::var_os("MARCHER_BLESS").is_some();
    if bless || !golden.exists() {
        assert!(
            bless,
            "{} is missing: run with MARCHER_BLESS=1 to create it",
            golden.display()
        );
        marcher_render::write_png(&golden, &film, s.output.transfer(), 8, None).unwrap();
        return;
    }
    let ours = common::to_rgb8(&s, &film);
    let want = Rgb8::read_png(&golden).unwrap();
    let (w, h) = (want.width, want.height);
    assert_eq!((ours.width, ours.height), (w, h));
    let diffs: Vec<i32> = ours
        .data
        .iter()
        .zip(&want.data)
        .map(|(&a, &b)| (a as i32 - b as i32).abs())
        .collect();
    let big = diffs
        .chunks(3)
        .filter(|px| px.iter().any(|&d| d > 8))
        .count() as f64
        / (w * h) as f64;
    let mean = diffs.iter().sum::<i32>() as f64 / diffs.len() as f64;
    let differ = diffs.iter().any(|&d| d != 0);
    if (EXACT_GOLDENS && differ) || big > 0.01 || mean > 1.0 {
        let dir = common::repo().join("tests/golden-failures");
        std::fs::create_dir_all(&dir).unwrap();
        let out = dir.join(format!("{name}.png"));
        marcher_render::write_png(&out, &film, s.output.transfer(), 8, None).unwrap();
        let changed = diffs
            .chunks(3)
            .filter(|px| px.iter().any(|&d| d != 0))
            .count();
        panic!(
            "{name}: {changed} pixels differ, {:.2} % by more than 8 levels, mean {mean:.3}; see {}",
            100.0 * big,
            out.display()
        );
    }
}

#[test]
fn golden_default_julia() {
    check_golden("julia", "scenes/julia.toml", 96, 72);
}

#[test]
fn golden_peer_julia() {
    check_golden("peer_julia_quat", "scenes/peers/julia_quat.toml", 96, 72);
}

#[test]
fn golden_sierpinski() {
    check_golden("sierpinski", "scenes/sierpinski.toml", 96, 72);
}

#[test]
fn golden_kifs_menger() {
    check_golden("kifs_menger", "scenes/kifs_menger.toml", 96, 72);
}

#[test]
fn golden_spheres() {
    check_golden("spheres", "scenes/spheres.toml", 96, 72);
}

#[test]
fn golden_mix_union() {
    check_golden("mix", "scenes/mix.toml", 96, 72);
}

#[test]
fn golden_difference() {
    check_golden("difference", "scenes/difference.toml", 96, 72);
}

#[test]
fn golden_mandelbrot2d() {
    check_golden("plane_mandelbrot", "scenes/plane/mandelbrot.toml", 96, 72);
}

#[test]
fn golden_orbit_trap_texture() {
    check_golden("traps_texture", "scenes/traps/texture.toml", 96, 72);
}

#[test]
fn each_orbit_trap_mode_gives_a_different_image() {
    let modes = ["axes", "origin", "planes", "point", "texture"];
    let films: Vec<_> = modes
        .iter()
        .map(|m| {
            let mut s = common::load(&format!("scenes/traps/{m}.toml"));
            s.image.width = 48;
            s.image.height = 36;
            s.image.samples = 1;
            assert!(s.orbit_trap.enabled);
            (m, common::render(&s, None, false))
        })
        .collect();
    let mut plain = common::load("scenes/traps/axes.toml");
    plain.orbit_trap.enabled = false;
    plain.image.width = 48;
    plain.image.height = 36;
    plain.image.samples = 1;
    let plain = common::render(&plain, None, false);
    for (i, (a, fa)) in films.iter().enumerate() {
        assert!(fa.color != plain.color, "{a} looks like no trap at all");
        for (b, fb) in &films[i + 1..] {
            let differing = fa
                .color
                .iter()
                .zip(&fb.color)
                .filter(|(x, y)| x != y)
                .count();
            assert!(
                differing > 100,
                "{a} and {b} differ in only {differing} pixels"
            );
        }
    }
}

#[test]
fn a_textured_trap_uses_the_texture_file() {
    let s = common::load("scenes/traps/texture.toml");
    let t = s.orbit_trap.texture_image.as_ref().expect("texture loaded");
    assert_eq!(t.size(), (128, 128));
}

/// The scene `scene_rel` with its `[fractal]` table replaced by `fractal` (a TOML table
/// whose `{bound}` is the scene's formula's bounding radius).
fn with_fractal(scene_rel: &str, fractal: &str) -> marcher_core::Scene {
    let text = std::fs::read_to_string(common::repo().join(scene_rel)).unwrap();
    let formula = common::load(scene_rel).fractal;
    let start = text.find("\n[fractal]").expect("a [fractal] table");
    let end = text[start + 1..]
        .find("\n[")
        .map_or(text.len(), |k| start + 1 + k);
    let fractal = fractal.replace("{bound}", &format!("{}", formula.bounding_radius()));
    let text = format!("{}\n{}{}", &text[..start], fractal, &text[end..]);
    marcher_scene::parse(&text, scene_rel, None).unwrap_or_else(|e| panic!("{e}"))
}

/// A hybrid chain of a formula's steps renders the formula's image to the byte.
#[test]
fn a_chain_of_a_formulas_steps_renders_its_image() {
    let cases = [
        (
            "scenes/mandelbulb.toml",
            "[fractal]\ntype = \"hybrid\"\niterations = 12\nescape_radius = 2.0\nbound = {bound}\n\
             [[fractal.step]]\ntype = \"mandelbulb\"\npower = 8.0\n[[fractal.step]]\ntype = \"add_point\"\n",
        ),
        (
            "scenes/mandelbox.toml",
            "[fractal]\ntype = \"hybrid\"\niterations = 15\nescape_radius = 100.0\nde_shift = 2.5\nbound = {bound}\n\
             [[fractal.step]]\ntype = \"box_fold\"\n[[fractal.step]]\ntype = \"sphere_fold\"\n\
             [[fractal.step]]\ntype = \"scale\"\nscale = -1.5\n[[fractal.step]]\ntype = \"add_point\"\n",
        ),
        (
            "scenes/julia_turned.toml",
            "[fractal]\ntype = \"hybrid\"\niterations = 14\nescape_radius = 4.0\nbound = {bound}\n\
             slice_w = 0.1\nslice_rotation_deg = [35.0, 0.0, 20.0]\n\
             [[fractal.step]]\ntype = \"quat_square\"\n\
             [[fractal.step]]\ntype = \"add_c\"\nc = [-0.291, -0.399, 0.339, 0.437]\n",
        ),
    ];
    for (scene, chain) in cases {
        let mut formula = common::load(scene);
        let mut hybrid = with_fractal(scene, chain);
        assert_eq!(hybrid.fractal.tag(), "hybrid");
        for s in [&mut formula, &mut hybrid] {
            (s.image.width, s.image.height) = (96, 72);
        }
        let a = common::to_rgb8(&formula, &common::render(&formula, None, false));
        let b = common::to_rgb8(&hybrid, &common::render(&hybrid, None, false));
        let differ = a.data.iter().zip(&b.data).filter(|(x, y)| x != y).count();
        assert_eq!(
            differ, 0,
            "{scene}: {differ} bytes differ between the formula and its chain"
        );
    }
}
