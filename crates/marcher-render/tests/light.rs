//! The effects of light and medium — ambient occlusion, fog, glow, exposure — against what
//! geometry says they must give.

mod common;

use marcher_core::Scene;
use marcher_core::scene::{EpsilonMode, OcclusionMode, RenderMode};
use marcher_render::Film;

/// A unit sphere resting on the floor y = −1 (a sphere of radius 1000 below it), seen from
/// low in front, lit by its ambient light alone (white, 1), so a pixel's colour is what
/// occlusion left of it.
fn sphere_on_floor() -> Scene {
    let toml = r#"
        version = 1
        [image]
        width = 96
        height = 64
        [camera]
        eye = [0.0, -0.3, 4.5]
        target = [0.0, -0.9, 0.0]
        up = [0.0, 1.0, 0.0]
        fov_y_deg = 50.0
        [march]
        epsilon_mode = "absolute"
        epsilon = 1e-3
        max_steps = 2000
        max_distance = 100.0
        [fractal]
        type = "union"
        [[fractal.member]]
        type = "sphere"
        radius = 1.0
        [[fractal.member]]
        type = "sphere"
        radius = 1000.0
        placement = { offset = [0.0, -1001.0, 0.0] }
        [material]
        ambient = [1.0, 1.0, 1.0]
        diffuse = [0.0, 0.0, 0.0]
        specular = [0.0, 0.0, 0.0]
        [background]
        color = [0.0, 0.0, 0.0]
        "#;
    let mut s: Scene =
        marcher_scene::from_toml_str(toml, "sphere_on_floor").unwrap_or_else(|e| panic!("{e}"));
    s.lights.clear();
    s
}

/// The floor's hit pixels: (horizontal distance from the sphere's contact point, pixel).
fn floor_pixels(scene: &Scene, film: &Film) -> Vec<(f32, usize)> {
    let kernel = marcher_core::Kernel::new(scene);
    let eye = glam::Vec3::from_array(scene.camera.eye.map(|v| v as f32));
    let a = film.aovs.as_ref().unwrap();
    let mut out = Vec::new();
    for y in 0..film.height {
        for x in 0..film.width {
            let i = (y * film.width + x) as usize;
            if !a.depth[i].is_finite() {
                continue;
            }
            let p = eye + kernel.direction(x as f32 + 0.5, y as f32 + 0.5) * a.depth[i];
            if p.y < -0.999 {
                out.push((p.x.hypot(p.z), i));
            }
        }
    }
    out
}

/// Mean of `f(pixel)` over the floor pixels whose distance from the contact lies in `r`.
fn mean_over(
    pixels: &[(f32, usize)],
    r: std::ops::Range<f32>,
    f: impl Fn(usize) -> f32,
) -> (f32, usize) {
    let chosen: Vec<usize> = pixels
        .iter()
        .filter(|(d, _)| r.contains(d))
        .map(|&(_, i)| i)
        .collect();
    assert!(chosen.len() >= 8, "only {} pixels in {r:?}", chosen.len());
    let sum: f32 = chosen.iter().map(|&i| f(i)).sum();
    (sum / chosen.len() as f32, chosen.len())
}

#[test]
fn rays_ambient_occlusion_of_a_sphere_on_a_floor_is_its_view_factor() {
    let mut s = sphere_on_floor();
    s.ao.mode = OcclusionMode::Rays;
    s.ao.samples = 64;
    s.ao.length = 50.0;
    let film = common::render(&s, None, true);
    let floor = floor_pixels(&s, &film);
    let a = film.aovs.as_ref().unwrap();
    // A sphere of radius R wholly above a point's horizon, its centre at distance d and at
    // height R, covers the share (R/d)²·cos θ = (R/d)³ of the cosine-weighted hemisphere.
    for r in [0.4f32, 0.8, 1.5, 3.0] {
        let band = r - 0.05..r + 0.05;
        let (ao, count) = mean_over(&floor, band.clone(), |i| a.ao[i]);
        let want = 1.0 - (1.0 / (r * r + 1.0).sqrt()).powi(3);
        assert!(
            (ao - want).abs() < 0.03,
            "at {r} from the contact ({count} pixels): ao {ao}, view factor gives {want}"
        );
        // The colour is the ambient light times what occlusion left.
        let (red, _) = mean_over(&floor, band, |i| film.color[i][0]);
        assert!((red - ao).abs() < 1e-5, "colour {red} against ao {ao}");
    }
}

#[test]
fn de_ambient_occlusion_darkens_the_crease_and_never_brightens() {
    let plain = sphere_on_floor();
    let lit = common::render(&plain, None, true);
    for mode in [OcclusionMode::De, OcclusionMode::Rays] {
        let mut s = sphere_on_floor();
        s.ao.mode = mode;
        s.ao.step = 0.1;
        s.ao.length = 1.0;
        s.ao.samples = if mode == OcclusionMode::De { 5 } else { 32 };
        let film = common::render(&s, None, true);
        let floor = floor_pixels(&s, &film);
        let a = film.aovs.as_ref().unwrap();
        let (near, _) = mean_over(&floor, 0.3..0.5, |i| a.ao[i]);
        let (far, _) = mean_over(&floor, 2.5..3.5, |i| a.ao[i]);
        assert!(
            far > 0.97,
            "{mode:?}: far from the sphere the floor is open: {far}"
        );
        assert!(
            near < far - 0.2,
            "{mode:?}: the crease {near} against the open floor {far}"
        );
        for (i, (c, l)) in film.color.iter().zip(&lit.color).enumerate() {
            assert!(
                (0.0..=1.0).contains(&a.ao[i]),
                "{mode:?}: ao {} at {i}",
                a.ao[i]
            );
            assert!(
                c[0] <= l[0] && c[1] <= l[1] && c[2] <= l[2],
                "{mode:?}: brighter at {i}"
            );
        }
        // Strength 0 in the material turns it off; strength 2 darkens twice as much.
        let mut off = s.clone();
        off.material.occlusion = 0.0;
        assert_eq!(common::render(&off, None, false).color, lit.color);
        let mut twice = s.clone();
        twice.material.occlusion = 2.0;
        let strong = common::render(&twice, None, true);
        let (near2, _) = mean_over(&floor, 0.3..0.5, |i| strong.aovs.as_ref().unwrap().ao[i]);
        let want = (1.0 - 2.0 * (1.0 - near)).max(0.0);
        assert!(
            (near2 - want).abs() < 0.05,
            "{mode:?}: strength 2 gives {near2}, want {want}"
        );
    }
}

#[test]
fn fog_mixes_towards_its_colour_by_beer_lambert_and_fills_the_misses() {
    let mut s = sphere_on_floor();
    s.material.ambient = [0.2, 0.4, 0.6];
    s.fog.density = 0.3;
    s.fog.start = 1.0;
    s.fog.color = [1.0, 0.5, 0.0];
    let film = common::render(&s, None, true);
    let clear = {
        let mut c = s.clone();
        c.fog.density = 0.0;
        common::render(&c, None, false)
    };
    let a = film.aovs.as_ref().unwrap();
    let mut misses = 0;
    for (i, (c, b)) in film.color.iter().zip(&clear.color).enumerate() {
        let t = a.depth[i];
        let share = if t.is_finite() {
            1.0 - (-0.3 * (t - 1.0).max(0.0)).exp()
        } else {
            misses += 1;
            1.0
        };
        for k in 0..3 {
            let want = b[k] + share * (s.fog.color[k] as f32 - b[k]);
            assert!(
                (c[k] - want).abs() < 1e-5,
                "pixel {i} channel {k}: {} vs {want}",
                c[k]
            );
        }
    }
    assert!(misses > 0, "the view shows some sky");
}

#[test]
fn glow_is_brightest_beside_the_silhouette_and_only_adds_light() {
    let mut s = common::load("scenes/sphere.toml");
    s.image.width = 80;
    s.image.height = 60;
    s.lights.clear();
    s.material.ambient = [0.0; 3];
    s.background.color = [0.0; 3];
    s.background.top = None;
    s.glow.intensity = 1.0;
    s.glow.color = [1.0, 1.0, 1.0];
    s.glow.radius = 4.0;
    let film = common::render(&s, None, true);
    let dark = {
        let mut d = s.clone();
        d.glow.intensity = 0.0;
        common::render(&d, None, false)
    };
    for (c, d) in film.color.iter().zip(&dark.color) {
        assert!(c[0] >= d[0] && c[0] <= d[0] + 1.0, "{c:?} over {d:?}");
    }
    // Along the middle row: the glow of the misses grows towards the sphere's edge.
    let a = film.aovs.as_ref().unwrap();
    let row = 30 * 80;
    let edge = (0..80)
        .find(|&x| a.depth[row + x].is_finite())
        .expect("the middle row meets the sphere");
    assert!(edge > 4, "the sphere is framed with room beside it");
    let glow = |x: usize| film.color[row + x][0];
    assert!(
        glow(edge - 1) > glow(edge - 3) && glow(edge - 3) > glow(0),
        "{:?}",
        (0..edge).map(glow).collect::<Vec<_>>()
    );
    assert!(glow(edge - 1) > 0.3 && glow(0) < 0.05);
}

#[test]
fn exposure_scales_the_light_by_its_power_of_two() {
    let mut s = sphere_on_floor();
    s.march.epsilon_mode = EpsilonMode::Pixel;
    s.march.epsilon = 1.0;
    let base = common::render(&s, None, false);
    s.output.exposure = 1.5;
    let bright = common::render(&s, None, false);
    let k = 1.5f32.exp2();
    for (b, c) in base.color.iter().zip(&bright.color) {
        for i in 0..3 {
            assert_eq!(c[i], b[i] * k);
        }
    }
}

/// A white sphere of radius ½ four units before the eye, on black, lit by its ambient light
/// alone, so a pixel's colour is the share of its rays that meet it; 16×16 samples, so 256
/// points of the lens.
fn lens_scene(aperture: f64, focus: f64) -> Scene {
    let mut s = sphere_on_floor();
    s.fractal = marcher_core::Fractal::from_tag("sphere").unwrap();
    s.fractal
        .set("radius", &marcher_core::params::ParamValue::Float(0.5))
        .unwrap();
    s.camera.eye = [0.0, 0.0, 4.0];
    s.camera.target = [0.0, 0.0, 0.0];
    s.camera.fov_y_deg = 30.0;
    s.camera.aperture = aperture;
    s.camera.focus_distance = focus;
    s.image.width = 120;
    s.image.height = 90;
    s.image.samples = 16;
    s
}

/// Along the middle row, right of the centre: the pixels partly covered (between 2 % and
/// 98 %), and where the coverage crosses ½ (interpolated), in pixels from the left.
fn edge(film: &Film) -> (usize, f32) {
    let row = &film.color[45 * 120..46 * 120];
    let cover: Vec<f32> = row.iter().map(|c| c[0]).collect();
    let partial = cover[60..]
        .iter()
        .filter(|&&c| c > 0.02 && c < 0.98)
        .count();
    let k = (60..119)
        .find(|&x| cover[x] >= 0.5 && cover[x + 1] < 0.5)
        .unwrap();
    let half = k as f32 + (cover[k] - 0.5) / (cover[k] - cover[k + 1]) + 0.5;
    (partial, half)
}

#[test]
fn depth_of_field_keeps_the_plane_in_focus_sharp_and_blurs_by_the_thin_lens_circle() {
    // The silhouette is the circle where the rays graze the sphere, at depth
    // D = 4 − r²/4 along the view.
    let silhouette = 4.0 - 0.25 / 4.0;
    let pinhole = common::render(&lens_scene(0.0, 0.0), None, false);
    let (sharp_width, sharp_half) = edge(&pinhole);
    assert!(
        sharp_width <= 2,
        "the pinhole's edge spans {sharp_width} pixels"
    );
    let focused = common::render(&lens_scene(0.12, silhouette), None, false);
    let (width, half) = edge(&focused);
    assert!(width <= 2, "in focus, the edge spans {width} pixels");
    assert!(
        (half - sharp_half).abs() < 0.3,
        "in focus at {half}, pinhole {sharp_half}"
    );
    // Focused at 2: the edge blurs into the circle of confusion, of angular diameter
    // 2·A·|1/D − 1/F|, over which a straight edge's coverage falls from 1 to 0.
    let (aperture, focus) = (0.12f64, 2.0f64);
    let blurred = common::render(&lens_scene(aperture, focus), None, false);
    let pixel = 2.0 * (15f64.to_radians()).tan() / 90.0;
    let circle = 2.0 * aperture * (1.0 / silhouette - 1.0 / focus).abs() / pixel;
    let (width, half) = edge(&blurred);
    assert!(
        (width as f64 - circle).abs() <= 1.5,
        "the blurred edge spans {width} pixels, the circle of confusion {circle:.2}"
    );
    assert!(
        (half - sharp_half).abs() < 0.6,
        "blurred about {half}, sharp at {sharp_half}"
    );
    // Focused on the target (0): the plane through the sphere's centre.
    let target = common::render(&lens_scene(aperture, 0.0), None, false);
    let want = 2.0 * aperture * (1.0 / silhouette - 1.0 / 4.0).abs() / pixel;
    let (width, _) = edge(&target);
    assert!(
        (width as f64 - want).abs() <= 1.5,
        "{width} against {want:.2}"
    );
}

/// A lone sphere, lit by its ambient light alone, before a gradient sky (so every reflected
/// direction sees its own colour).
fn mirror_scene(reflectance: f64) -> Scene {
    let mut s = common::load("scenes/sphere.toml");
    s.image.width = 64;
    s.image.height = 48;
    s.image.samples = 1;
    s.lights.clear();
    s.material.ambient = [0.2, 0.1, 0.05];
    s.material.reflectance = reflectance;
    s.background.color = [0.0, 0.0, 0.3];
    s.background.top = Some([1.0, 0.6, 0.0]);
    s
}

#[test]
fn a_mirror_shows_the_sky_in_the_mirrored_direction_weighted_by_schlicks_fresnel() {
    let plain = mirror_scene(0.0);
    let base = common::render(&plain, None, true);
    let kernel = marcher_core::Kernel::new(&plain);
    // The gradient runs along the camera's up: the scene's, made orthogonal to the view.
    let v = |a: [f64; 3]| glam::Vec3::from_array(a.map(|v| v as f32));
    let forward = (v(plain.camera.target) - v(plain.camera.eye)).normalize();
    let right = forward.cross(v(plain.camera.up)).normalize();
    let up = right.cross(forward);
    let sky = |d: glam::Vec3| {
        let (bottom, top) = (
            glam::Vec3::new(0.0, 0.0, 0.3),
            glam::Vec3::new(1.0, 0.6, 0.0),
        );
        bottom.lerp(top, 0.5 * (1.0 + d.dot(up)))
    };
    for f0 in [1.0f64, 0.5, 0.04] {
        let film = common::render(&mirror_scene(f0), None, true);
        let a = film.aovs.as_ref().unwrap();
        let mut hits = 0;
        for y in 0..48u32 {
            for x in 0..64u32 {
                let i = (y * 64 + x) as usize;
                if !a.depth[i].is_finite() {
                    assert_eq!(film.color[i], base.color[i], "a miss is the sky");
                    continue;
                }
                let d = kernel.direction(x as f32 + 0.5, y as f32 + 0.5);
                let n = glam::Vec3::from_array(a.normal[i]);
                let cos = (-n.dot(d)).clamp(0.0, 1.0);
                let f = f0 as f32 + (1.0 - f0 as f32) * (1.0 - cos).powi(5);
                let mirrored = d - n * (2.0 * d.dot(n));
                let local = glam::Vec3::from_array(base.color[i]);
                let want = local * (1.0 - f) + sky(mirrored) * f;
                let got = glam::Vec3::from_array(film.color[i]);
                assert!(
                    (got - want).abs().max_element() < 2e-3,
                    "F₀ {f0} at ({x}, {y}): {got} vs {want}"
                );
                hits += 1;
            }
        }
        assert!(hits > 300, "{hits} pixels on the sphere");
    }
    // No bounces: the plain image.
    let mut none = mirror_scene(1.0);
    none.lighting.reflection_bounces = 0;
    assert_eq!(common::render(&none, None, false).color, base.color);
}

/// Two mirrors face to face, 4 apart, the eye between them 2 from each, in fog: every
/// reflection followed adds its stretch of fog, so the bounce limit shows in the colour.
#[test]
fn the_bounce_limit_caps_the_reflections_between_two_mirrors() {
    let toml = r#"
        version = 1
        [image]
        width = 9
        height = 9
        [camera]
        eye = [0.0, 0.0, 0.0]
        target = [0.0, 0.0, -1.0]
        fov_y_deg = 1.0
        [march]
        epsilon_mode = "absolute"
        epsilon = 1e-4
        max_distance = 100.0
        [fractal]
        type = "union"
        [[fractal.member]]
        type = "sphere"
        radius = 1000.0
        placement = { offset = [0.0, 0.0, -1002.0] }
        [[fractal.member]]
        type = "sphere"
        radius = 1000.0
        placement = { offset = [0.0, 0.0, 1002.0] }
        [material]
        ambient = [0.0, 0.0, 0.0]
        diffuse = [0.0, 0.0, 0.0]
        specular = [0.0, 0.0, 0.0]
        reflectance = 0.5
        [fog]
        density = 0.1
        color = [1.0, 1.0, 1.0]
        "#;
    let mut s: Scene =
        marcher_scene::from_toml_str(toml, "mirrors").unwrap_or_else(|e| panic!("{e}"));
    s.lights.clear();
    let share = |length: f32| 1.0 - (-0.1 * length).exp();
    let mut last = -1.0;
    for bounces in 0..5u32 {
        s.lighting.reflection_bounces = bounces;
        let centre = common::render(&s, None, false).color[4 * 9 + 4][0];
        // Head-on F = ½ and black surfaces: after the last surface reached only fog is
        // seen; each reflection before it sees ½ of what lies beyond, through more fog.
        let mut want = share(4.0 - 2e-4);
        for _ in 1..bounces {
            want = share(4.0 - 2e-4) + (1.0 - share(4.0 - 2e-4)) * 0.5 * want;
        }
        if bounces > 0 {
            want = share(2.0) + (1.0 - share(2.0)) * 0.5 * want;
        } else {
            want = share(2.0);
        }
        assert!(
            (centre - want).abs() < 1e-3,
            "{bounces} bounces: {centre}, want {want}"
        );
        assert!(
            centre > last,
            "{bounces} bounces add fog seen in the mirrors"
        );
        last = centre;
    }
}

/// The sky's light: a white sphere under a uniform white sky of 1 is 1 everywhere (every
/// direction above every point is sky), and under a gradient each point gets the gradient's
/// cosine-weighted mean about its normal.
#[test]
fn a_white_sphere_under_a_white_sky_is_white_and_a_gradient_sky_lights_by_its_mean() {
    let mut s = mirror_scene(0.0);
    s.material.ambient = [0.0; 3];
    s.material.diffuse = [1.0, 1.0, 1.0];
    s.material.specular = [0.0; 3];
    s.background.top = None;
    s.background.color = [1.0, 1.0, 1.0];
    s.background.light = 1.0;
    let film = common::render(&s, None, true);
    let a = film.aovs.as_ref().unwrap();
    for (i, c) in film.color.iter().enumerate() {
        assert!(
            c.iter().all(|&v| (v - 1.0).abs() < 1e-5),
            "pixel {i} (depth {}): {c:?}",
            a.depth[i]
        );
    }
    s.material.diffuse = [0.5, 0.8, 1.0];
    s.background.color = [0.0, 0.0, 0.3];
    s.background.top = Some([1.0, 0.6, 0.0]);
    s.background.light = 2.0;
    let film = common::render(&s, None, true);
    let a = film.aovs.as_ref().unwrap();
    let v = |a: [f64; 3]| glam::Vec3::from_array(a.map(|v| v as f32));
    let forward = (v(s.camera.target) - v(s.camera.eye)).normalize();
    let up = forward.cross(v(s.camera.up)).normalize().cross(forward);
    let mut hits = 0;
    for (i, c) in film.color.iter().enumerate() {
        if !a.depth[i].is_finite() {
            continue;
        }
        let n = glam::Vec3::from_array(a.normal[i]);
        let sky = glam::Vec3::new(0.0, 0.0, 0.3)
            .lerp(glam::Vec3::new(1.0, 0.6, 0.0), 0.5 + n.dot(up) / 3.0);
        let want = glam::Vec3::new(0.5, 0.8, 1.0) * sky * 2.0;
        assert!(
            (glam::Vec3::from_array(*c) - want).abs().max_element() < 1e-4,
            "{c:?} vs {want}"
        );
        hits += 1;
    }
    assert!(hits > 300);
}

/// `s` path traced with `samples` paths per pixel and `bounces` bounces.
fn path_traced(s: &Scene, samples: u32, bounces: u32) -> Film {
    let mut s = s.clone();
    s.render.mode = RenderMode::Path;
    s.render.samples = samples;
    s.render.bounces = bounces;
    common::render(&s, None, true)
}

#[test]
fn the_path_tracer_keeps_a_white_furnace_white() {
    // A white diffuse sphere in a uniform white environment: every path leaves the sphere
    // with its whole weight, so every pixel is 1 whatever the sample.
    let mut s = mirror_scene(0.0);
    s.material.diffuse = [1.0, 1.0, 1.0];
    s.background.top = None;
    s.background.color = [1.0, 1.0, 1.0];
    s.lights.clear();
    let film = path_traced(&s, 4, 8);
    let a = film.aovs.as_ref().unwrap();
    assert!(a.depth.iter().filter(|d| d.is_finite()).count() > 300);
    for (i, c) in film.color.iter().enumerate() {
        assert!(
            c.iter().all(|&v| (v - 1.0).abs() < 1e-5),
            "pixel {i}: {c:?}"
        );
    }
    // The same furnace as an environment map: its light is found both by directions drawn
    // from the map and by the bounces, each weighted by the power heuristic, and the two
    // must still add up to 1 (noise aside: the mean over the sphere, then every pixel).
    let texels = vec![glam::Vec3::ONE; 32 * 16];
    let map = marcher_core::texture::Texture::new(32, 16, texels).unwrap();
    s.background.environment_image = Some(std::sync::Arc::new(
        marcher_core::environment::EnvironmentMap::new(map),
    ));
    let film = path_traced(&s, 16, 8);
    let a = film.aovs.as_ref().unwrap();
    let hit: Vec<f32> = (film.color.iter().zip(&a.depth))
        .filter(|(_, d)| d.is_finite())
        .map(|(c, _)| c[1])
        .collect();
    let mean = hit.iter().sum::<f32>() / hit.len() as f32;
    eprintln!(
        "furnace, environment map: mean {mean} over {} pixels",
        hit.len()
    );
    assert!(
        (mean - 1.0).abs() < 0.005,
        "mean {mean} over {} pixels",
        hit.len()
    );
    assert!(
        hit.iter().all(|v| (v - 1.0).abs() < 0.25),
        "a pixel far from 1"
    );
    // A Menger sponge traps paths in its tunnels for many bounces; with albedo 1 a path
    // brings 1 if it leaves within the bounce limit and 0 if not, so no pixel may exceed
    // 1 (energy made) and nearly all the light must come out (energy lost: only paths
    // still inside after 48 bounces).
    let mut s = common::load("scenes/kifs_menger.toml");
    (s.image.width, s.image.height) = (24, 18);
    s.material.diffuse = [1.0, 1.0, 1.0];
    s.material.reflectance = 0.0;
    s.orbit_trap.enabled = false;
    s.background.top = None;
    s.background.color = [1.0, 1.0, 1.0];
    s.lights.clear();
    s.fog.density = 0.0;
    s.glow.intensity = 0.0;
    s.output.exposure = 0.0;
    let film = path_traced(&s, 16, 48);
    let mean = film.color.iter().map(|c| c[0] as f64).sum::<f64>() / film.color.len() as f64;
    assert!(
        film.color
            .iter()
            .all(|c| c.iter().all(|&v| v <= 1.0 + 1e-5)),
        "a pixel above 1"
    );
    eprintln!("furnace, Menger sponge: mean {mean}");
    assert!(mean > 0.995, "mean {mean}");
}

/// A diffuse sphere on a floor lit by one sun, no ambient or specular light.
fn sunlit(s: &mut Scene, radius_deg: f64) {
    s.material.ambient = [0.0; 3];
    s.material.diffuse = [0.8, 0.6, 0.4];
    s.material.specular = [0.0; 3];
    s.lights = vec![marcher_core::scene::Light {
        direction: Some([0.6, 1.0, 0.7]),
        radius: radius_deg,
        ..Default::default()
    }];
}

#[test]
fn direct_light_alone_path_traced_has_the_direct_renderers_picture_as_its_mean() {
    let mut s = sphere_on_floor();
    (s.image.width, s.image.height) = (48, 32);
    sunlit(&mut s, 0.0);
    s.image.samples = 8;
    let direct = common::render(&s, None, true);
    // One bounce and a black sky: the sun through its shadow ray at the first surface,
    // which is what the direct renderer computes; only where the pixel's samples land
    // differs (the path tracer's are Sobol points, the direct renderer's an 8×8 grid).
    let path = path_traced(&s, 256, 1);
    let (mut diff, mut lit) = (0.0f64, 0.0f64);
    for (a, b) in direct.color.iter().zip(&path.color) {
        for c in 0..3 {
            diff += (a[c] - b[c]).abs() as f64;
            lit += a[c] as f64;
        }
    }
    let n = (direct.color.len() * 3) as f64;
    assert!(lit / n > 0.1, "the scene is lit: mean {}", lit / n);
    eprintln!(
        "direct vs path: mean difference {} (mean {})",
        diff / n,
        lit / n
    );
    assert!(
        diff / n < 2e-3,
        "mean difference {} (mean {})",
        diff / n,
        lit / n
    );
}

#[test]
fn the_path_tracers_error_falls_as_the_samples_grow() {
    let mut s = sphere_on_floor();
    (s.image.width, s.image.height) = (24, 16);
    sunlit(&mut s, 4.0);
    s.background.color = [0.1, 0.15, 0.3];
    s.background.top = Some([0.6, 0.8, 1.0]);
    let reference = path_traced(&s, 4096, 4);
    let error = |samples| {
        let film = path_traced(&s, samples, 4);
        let sum: f64 = film
            .color
            .iter()
            .zip(&reference.color)
            .map(|(a, b)| (0..3).map(|c| (a[c] - b[c]).abs() as f64).sum::<f64>())
            .sum();
        sum / (film.color.len() * 3) as f64
    };
    let (e16, e64) = (error(16), error(64));
    eprintln!("mean error against 4096 paths: {e16} at 16, {e64} at 64");
    assert!(e16 / e64 >= 1.8, "error {e16} at 16 paths, {e64} at 64");
}
