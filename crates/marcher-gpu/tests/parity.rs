//! The GPU back end against the CPU engine, on whatever adapter wgpu finds (in CI Mesa's
//! lavapipe): distance estimates of every formula at 10,000 points, and the pictures of
//! every shipped scene the GPU kernel renders.

use glam::Vec3;
use marcher_core::fractal::{FORMULAS, Fractal};
use marcher_core::lane::V3;
use marcher_core::scene::Scene;
use marcher_gpu::{Gpu, supports};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The GPU the tests run on: any adapter, software ones included. A machine without one
/// fails here with what to install.
fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Gpu> = OnceLock::new();
    GPU.get_or_init(|| {
        Gpu::new(false).unwrap_or_else(|e| {
            panic!("{e}: the GPU tests need an adapter (Mesa's lavapipe: apt install mesa-vulkan-drivers)")
        })
    })
}

fn scenes() -> Vec<(String, Scene)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes");
    let mut files: Vec<PathBuf> = ["", "peers", "plane", "traps"]
        .iter()
        .flat_map(|d| std::fs::read_dir(dir.join(d)).expect("a scenes folder"))
        .map(|e| e.expect("an entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 45, "{} scenes", files.len());
    files
        .iter()
        .map(|p| {
            let name = p
                .strip_prefix(&dir)
                .unwrap()
                .with_extension("")
                .display()
                .to_string();
            let scene = marcher_scene::load(p).unwrap_or_else(|e| panic!("{name}: {e}"));
            (name, scene)
        })
        .collect()
}

/// Whether a case is among those `MARCHER_PARITY` (a substring, when set) picks out.
fn chosen(name: &str) -> bool {
    std::env::var("MARCHER_PARITY").map_or(true, |f| name.contains(&f))
}

/// A deterministic stream of numbers in [0, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// 10,000 points: half uniform in the ball of 1.2 bounding radii, half near the surface
/// (points of the first half walked in along the distance estimate), where the estimate
/// is least stable.
fn points(f: &Fractal) -> Vec<Vec3> {
    let r = f.bounding_radius().min(8.0);
    let mut rng = Lcg(0x5eed);
    let mut out = Vec::with_capacity(10_000);
    while out.len() < 5_000 {
        let p = Vec3::new(rng.next(), rng.next(), rng.next()) * 2.0 - 1.0;
        if p.length_squared() <= 1.0 {
            out.push(p * 1.2 * r);
        }
    }
    for i in 0..5_000 {
        let mut p = out[i];
        let d = -p.normalize_or(Vec3::X);
        for _ in 0..40 {
            let e = f.de::<f32, ()>(V3::splat(p), &mut ());
            if e.is_nan() || e <= 1e-4 * r || p.length() > 1.5 * r {
                break;
            }
            p += d * e.min(0.5 * r);
        }
        out.push(p);
    }
    out
}

/// How a GPU value departs from the CPU's: relative to the CPU's magnitude, or to a
/// thousandth of the bounding radius where the CPU's is smaller (at the surface).
fn departure(cpu: f32, gpu: f32, r: f32) -> f32 {
    if cpu == gpu {
        return 0.0;
    }
    if cpu.is_nan() || gpu.is_nan() {
        return if cpu.is_nan() && gpu.is_nan() {
            0.0
        } else {
            f32::INFINITY
        };
    }
    (gpu - cpu).abs() / cpu.abs().max(1e-3 * r)
}

/// Every formula's preset, and the fractal of every shipped 3D scene (combinations and
/// hybrid chains among them): its distance estimate agrees with the CPU's f32 one to a
/// relative 1e-3 at 99.9 % of 10,000 points, and to 5 % at all of them — iterated maps
/// amplify one rounding at the escape radius's edge into a different iteration count.
#[test]
fn distance_estimates_match_the_cpu() {
    let mut fractals: Vec<(String, Fractal)> = FORMULAS
        .iter()
        .map(|i| {
            (
                format!("{} preset", i.tag),
                Fractal::from_tag(i.tag).unwrap(),
            )
        })
        .collect();
    for (name, scene) in scenes() {
        fractals.push((name, scene.fractal));
    }
    let mut failures = Vec::new();
    for (name, f) in fractals {
        if !chosen(&name) {
            continue;
        }
        if f.plane().is_some() {
            continue; // drawn on the plane; the pictures compare them
        }
        let pts = points(&f);
        let r = f.bounding_radius().min(8.0);
        let cpu: Vec<f32> = pts
            .iter()
            .map(|&p| f.de::<f32, ()>(V3::splat(p), &mut ()))
            .collect();
        let got = match gpu().de_values(&f, &pts) {
            Ok(got) => got,
            Err(e) => {
                failures.push(format!("{name}: {e}"));
                continue;
            }
        };
        let mut dep: Vec<f32> = cpu
            .iter()
            .zip(&got)
            .map(|(&c, &g)| departure(c, g, r))
            .collect();
        dep.sort_by(|a, b| a.total_cmp(b));
        let (p999, max) = (dep[dep.len() * 999 / 1000], dep[dep.len() - 1]);
        println!("{name:28} p99.9 {p999:.2e}  max {max:.2e}");
        if p999.is_nan() || max.is_nan() || p999 > 1e-3 || max > 5e-2 {
            let worst = cpu
                .iter()
                .zip(&got)
                .zip(&pts)
                .max_by(|a, b| {
                    departure(*a.0.0, *a.0.1, r).total_cmp(&departure(*b.0.0, *b.0.1, r))
                })
                .unwrap();
            failures.push(format!(
                "{name}: p99.9 {p999:.2e}, max {max:.2e} (at {}: cpu {} gpu {})",
                worst.1, worst.0.0, worst.0.1
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// 8-bit grey of a linear colour as the PNG encoder would write it.
fn grey(c: [f32; 3]) -> f32 {
    let e = |v: f32| (marcher_render::linear_to_srgb(v.clamp(0.0, 1.0)) * 255.0).round();
    (e(c[0]) + e(c[1]) + e(c[2])) / 3.0
}

/// The shipped scenes the GPU kernel does not render, and why (`supports`): an
/// environment map, and the scenes the CPU iterates in double precision.
const CPU_ONLY: [&str; 4] = [
    "deep_zoom",            // march.precision = "f64"
    "julia_env_path",       // an environment map
    "plane/julia",          // the 2D Julia sets, iterated in f64
    "plane/julia_boundary", // likewise
];

/// Every shipped scene the GPU kernel renders, at 96 pixels wide: the GPU's and the CPU's
/// pictures agree on hit or miss at 99.9 % of pixels (as many pixels as that allows, at
/// least one), and where both hit their grey differs by at most one level on average.
/// Every other scene is one of [`CPU_ONLY`].
#[test]
fn shipped_scenes_look_the_same() {
    let mut failures = Vec::new();
    let mut refused = Vec::new();
    for (name, mut scene) in scenes() {
        if !chosen(&name) {
            continue;
        }
        if let Err(e) = supports(&scene) {
            println!("{name:28} CPU only: {e}");
            refused.push(name);
            continue;
        }
        let aspect = scene.image.height as f64 / scene.image.width as f64;
        scene.image.width = 96;
        scene.image.height = ((96.0 * aspect).round() as u32).max(1);
        let opts = marcher_render::RenderOptions {
            aovs: true,
            ..Default::default()
        };
        let cpu = marcher_render::render(&scene, &opts).expect("the CPU renders");
        let got = match gpu().render(&scene, true, None, None) {
            Ok(got) => got,
            Err(e) => {
                failures.push(format!("{name}: {e}"));
                continue;
            }
        };
        let (a, b) = (cpu.aovs.as_ref().unwrap(), got.aovs.as_ref().unwrap());
        let n = a.depth.len();
        let (mut agree, mut both, mut diff) = (0, 0, 0.0f64);
        for i in 0..n {
            let (ha, hb) = (a.depth[i].is_finite(), b.depth[i].is_finite());
            agree += (ha == hb) as usize;
            if ha && hb {
                both += 1;
                diff += (grey(cpu.color[i]) - grey(got.color[i])).abs() as f64;
            }
        }
        let mismatched = n - agree;
        let mean = if both > 0 { diff / both as f64 } else { 0.0 };
        println!(
            "{name:28} hit/miss {:.3} %  mean grey {mean:.3}",
            100.0 * agree as f64 / n as f64
        );
        let allowed = (n / 1000).max(1);
        if mismatched > allowed || mean > 1.0 {
            failures.push(format!(
                "{name}: {mismatched} of {n} pixels differ in hit or miss, mean grey {mean:.3}"
            ));
        }
    }
    if std::env::var_os("MARCHER_PARITY").is_none() {
        assert_eq!(refused, CPU_ONLY, "the scenes the GPU does not render");
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// An image split into tiles of a few rows, and rows into pieces (a tile's film capped at
/// 7 rows' worth, then at under one row's), is the image rendered in one tile, to the bit,
/// AOVs included.
#[test]
fn tiles_make_the_same_film_as_one_tile() {
    let mut scene =
        marcher_scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/julia.toml"))
            .unwrap();
    (scene.image.width, scene.image.height) = (61, 37);
    let mut gpu = Gpu::new(false).expect("an adapter");
    let whole = gpu.render(&scene, true, None, None).unwrap();
    let row = 61 * 12 * 4;
    for bytes in [7 * row, row / 3] {
        gpu.set_tile_bytes(bytes);
        let rows = std::sync::Mutex::new(Vec::new());
        let progress = |done: usize, total: usize| rows.lock().unwrap().push((done, total));
        let tiled = gpu.render(&scene, true, Some(&progress), None).unwrap();
        assert!(tiled == whole, "{bytes} bytes a tile");
        let rows = rows.into_inner().unwrap();
        assert!(rows.len() > 5 && rows.last() == Some(&(37, 37)), "{rows:?}");
    }
}

/// A 2D set in the path tracer's mode is drawn as in direct lighting's, as on the CPU (the
/// path tracer's entry point has no complex plane).
#[test]
fn a_plane_set_path_traced_is_its_direct_picture() {
    let mut scene = marcher_scene::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/plane/mandelbrot.toml"),
    )
    .unwrap();
    (scene.image.width, scene.image.height) = (32, 24);
    let direct = gpu().render(&scene, true, None, None).unwrap();
    scene.render.mode = marcher_core::scene::RenderMode::Path;
    scene.render.samples = 2;
    let path = gpu().render(&scene, true, None, None).unwrap();
    assert!(path == direct);
    assert!(direct.aovs.unwrap().depth.iter().any(|d| d.is_finite()));
}
