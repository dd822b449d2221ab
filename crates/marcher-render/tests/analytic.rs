//! Scenes whose answer is known from geometry.

mod common;

use marcher_core::Fractal;
use marcher_core::params::ParamValue;
use marcher_core::scene::{EpsilonMode, Precision};

#[test]
fn a_spheres_silhouette_covers_its_analytic_area() {
    let mut scene = marcher_core::Scene::default();
    let radius = 1.0f64;
    let distance = 4.0f64;
    let mut sphere = Fractal::from_tag("sphere").unwrap();
    sphere.set("radius", &ParamValue::Float(radius)).unwrap();
    scene.fractal = sphere;
    scene.camera.eye = [0.0, 0.0, distance];
    scene.camera.fov_y_deg = 40.0;
    scene.image.width = 240;
    scene.image.height = 200;
    scene.march.epsilon_mode = EpsilonMode::Absolute;
    scene.march.epsilon = 1e-5;
    scene.march.max_steps = 2000;
    let film = common::render(&scene, None, true);
    let hits = film
        .aovs
        .as_ref()
        .unwrap()
        .depth
        .iter()
        .filter(|d| d.is_finite())
        .count() as f64;
    // The silhouette is a circle of angular radius asin(r/D); on the image plane at
    // distance 1 its radius is tan of that, and the plane is 2·tan(fov/2) = height pixels.
    let alpha = (radius / distance).asin();
    let rho = alpha.tan() / (2.0 * (0.5 * scene.camera.fov_y_deg.to_radians()).tan())
        * scene.image.height as f64;
    let area = std::f64::consts::PI * rho * rho;
    assert!(
        (hits / area - 1.0).abs() < 0.01,
        "{hits} pixels hit, analytic area {area:.1}"
    );
}

#[test]
fn a_spheres_depth_is_the_distance_to_its_front() {
    let mut scene = marcher_core::Scene {
        fractal: Fractal::from_tag("sphere").unwrap(),
        ..Default::default()
    };
    scene.image.width = 21;
    scene.image.height = 21;
    scene.march.epsilon_mode = EpsilonMode::Absolute;
    scene.march.epsilon = 1e-5;
    let film = common::render(&scene, None, true);
    let a = film.aovs.unwrap();
    let centre = 10 * 21 + 10;
    assert!(
        (a.depth[centre] - 2.0).abs() < 1e-3,
        "depth {}",
        a.depth[centre]
    );
    let n = a.normal[centre];
    assert!((n[2] - 1.0).abs() < 1e-3, "normal {n:?}");
    assert!(a.steps[centre] >= 1);
    assert!(a.depth[0].is_infinite(), "the corner misses");
}

/// A deep zoom onto the straight edge where a clipping plane cuts a sphere: the plane
/// x = 0.5 seen edge-on through a field of view of 10⁻⁶ degrees, so a pixel spans
/// 2.2·10⁻⁹ radians (4.7·10⁻⁹ scene units at the edge). Columns left of the image centre see the sphere, the others the
/// cut-away part, in every row.
fn deep_zoom_on_an_edge(precision: Precision) -> Vec<usize> {
    let mut scene = marcher_core::Scene {
        fractal: Fractal::from_tag("sphere").unwrap(),
        ..Default::default()
    };
    scene.camera.eye = [0.5, 0.0, 3.0];
    scene.camera.target = [0.5, 0.0, 0.0];
    scene.camera.fov_y_deg = 1e-6;
    scene.image.width = 64;
    scene.image.height = 8;
    scene.clip.enabled = true;
    scene.clip.normal = [1.0, 0.0, 0.0];
    scene.clip.offset = 0.5;
    // A threshold far below a pixel's footprint, so the edge is where the geometry puts it.
    scene.march.epsilon_mode = EpsilonMode::Absolute;
    scene.march.epsilon = 1e-12;
    scene.march.precision = precision;
    marcher_scene::validate(&scene).unwrap();
    let film = common::render(&scene, None, true);
    let depth = &film.aovs.as_ref().unwrap().depth;
    // The first column that misses, per row.
    depth
        .chunks(64)
        .map(|row| row.iter().position(|d| !d.is_finite()).unwrap_or(64))
        .collect()
}

#[test]
fn precision_f64_resolves_a_deep_zoom_that_f32_cannot() {
    // Pixel 31's centre lies half a pixel left of the edge, pixel 32's half a pixel right.
    let f64_edges = deep_zoom_on_an_edge(Precision::F64);
    assert!(
        f64_edges.iter().all(|&e| e == 32),
        "f64: first miss per row {f64_edges:?}, the edge is at column 32"
    );
    // In f32 a point's x near 0.5 is rounded to steps of 6·10⁻⁸, 13 pixels' footprints
    // here, so rounding to nearest moves the edge by up to about 6 columns (to 38 on
    // x86-64). This shows the scene is beyond f32,
    // so the assertion above tests the f64 path.
    let f32_edges = deep_zoom_on_an_edge(Precision::F32);
    assert!(
        f32_edges.iter().all(|&e| e.abs_diff(32) > 4),
        "f32: first miss per row {f32_edges:?}"
    );
}

#[test]
fn precision_f64_draws_the_f32_picture_at_ordinary_zooms() {
    // Hard shadows; orbit-trap colouring; a clipping plane with soft shadows.
    for rel in [
        "scenes/peers/julia_quat.toml",
        "scenes/traps/point.toml",
        "scenes/julia_cut.toml",
    ] {
        let mut scene = common::load(rel);
        scene.image.width = 160;
        scene.image.height = 120;
        scene.image.samples = 1;
        let a = common::to_rgb8(&scene, &common::render(&scene, None, false));
        scene.march.precision = Precision::F64;
        let b = common::to_rgb8(&scene, &common::render(&scene, None, false));
        let agree = marcher_render::compare(&a, &b).unwrap();
        assert!(
            agree.hit_agreement >= 0.995
                && agree.mean_grey_difference <= 1.0
                && agree.both_hit > 1000,
            "{rel}: {agree:?}"
        );
    }
}
