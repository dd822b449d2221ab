//! Scenes whose answer is known from geometry.

mod common;

use marcher_core::Fractal;
use marcher_core::params::ParamValue;
use marcher_core::scene::EpsilonMode;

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
