//! Rendering without a distance estimate agrees with sphere tracing.

mod common;

use marcher_core::scene::MarchMethod;

fn hit_mask(method: MarchMethod) -> (Vec<bool>, std::time::Duration) {
    let mut s = common::load("scenes/julia.toml");
    // Sphere tracing hits within ε (half a pixel) of a lower-bound DE, a slightly fatter
    // shape than the inside test's: they differ on a fringe about a pixel wide along the
    // silhouettes, so the share of disagreeing pixels falls as the image grows.
    s.image.width = 320;
    s.image.height = 240;
    s.image.samples = 1;
    s.march.method = method;
    let start = std::time::Instant::now();
    let film = common::render(&s, None, true);
    let elapsed = start.elapsed();
    assert!(film.color.iter().flatten().all(|v| v.is_finite()));
    (
        film.aovs
            .unwrap()
            .depth
            .iter()
            .map(|d| d.is_finite())
            .collect(),
        elapsed,
    )
}

fn agreement(a: &[bool], b: &[bool]) -> f64 {
    a.iter().zip(b).filter(|(x, y)| x == y).count() as f64 / a.len() as f64
}

#[test]
fn brute_force_marching_agrees_with_sphere_tracing_on_the_default_julia() {
    let (de, t_de) = hit_mask(MarchMethod::Sphere);
    let (brute, t_brute) = hit_mask(MarchMethod::Brute);
    let (random, t_random) = hit_mask(MarchMethod::BruteRandom);
    let coverage = de.iter().filter(|&&h| h).count() as f64 / de.len() as f64;
    assert!(
        coverage > 0.2,
        "the scene shows the fractal ({coverage:.2})"
    );
    let a = agreement(&de, &brute);
    let only_brute = de.iter().zip(&brute).filter(|(d, b)| !**d && **b).count();
    let only_de = de.iter().zip(&brute).filter(|(d, b)| **d && !**b).count();
    eprintln!("pixels hit only by brute: {only_brute}, only by sphere tracing: {only_de}");
    let r = agreement(&de, &random);
    eprintln!(
        "hit/miss agreement with sphere tracing: brute {:.2} %, brute_random {:.2} %; time ×{:.1} and ×{:.1}",
        100.0 * a,
        100.0 * r,
        t_brute.as_secs_f64() / t_de.as_secs_f64(),
        t_random.as_secs_f64() / t_de.as_secs_f64()
    );
    assert!(a >= 0.97, "brute agrees on {:.2} % of pixels", 100.0 * a);
    assert!(
        r >= 0.97,
        "brute_random agrees on {:.2} % of pixels",
        100.0 * r
    );
}

#[test]
fn normals_from_neighbouring_depths_match_the_spheres() {
    let mut s = marcher_core::Scene {
        fractal: marcher_core::Fractal::from_tag("sphere").unwrap(),
        ..Default::default()
    };
    s.image.width = 40;
    s.image.height = 40;
    s.march.method = MarchMethod::Brute;
    let film = common::render(&s, None, true);
    let a = film.aovs.unwrap();
    let eye = glam::Vec3::new(0.0, 0.0, 3.0);
    let mut checked = 0;
    for (i, d) in a.depth.iter().enumerate() {
        if !d.is_finite() {
            continue;
        }
        let kernel = marcher_core::Kernel::new(&s);
        let (x, y) = ((i % 40) as f32 + 0.5, (i / 40) as f32 + 0.5);
        let rd = kernel.direction(x, y);
        let p = eye + rd * d;
        if p.normalize().dot(-rd) < 0.5 {
            continue; // near the silhouette the neighbours miss: one-sided, coarser
        }
        let n = glam::Vec3::from_array(a.normal[i]);
        assert!(
            (n - p.normalize()).length() < 0.05,
            "pixel {i}: normal {n} at {p}"
        );
        checked += 1;
    }
    assert!(checked > 100);
}
