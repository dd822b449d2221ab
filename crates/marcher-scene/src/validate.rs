//! Range and consistency checks with the field's path, for readable messages.

use marcher_core::Scene;
use marcher_core::scene::{LightKind, MarchMethod, Precision};

/// Most samples per side of a pixel (N of N×N).
pub const MAX_SAMPLES: u32 = 32;
/// Most lights in a scene.
pub const MAX_LIGHTS: usize = 64;
/// Most pixels per side of an image.
pub const MAX_SIDE: u32 = 65_535;
/// Largest magnitude of an orbit-trap palette component (`a`, `b`, `c`, `d`).
pub const MAX_PALETTE: f64 = 1.0e6;
/// Largest camera coordinate (of the eye, the target and the up vector), in scene units:
/// far beyond any fractal (whose march ends at `march.max_distance` ≤ 1e9), and small
/// enough that the camera's arithmetic cannot overflow.
pub const MAX_COORDINATE: f64 = 1.0e9;

/// A field that fails its check.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// Dotted path: `camera.fov_y_deg`, `light[1].radius`.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

fn fail<T>(field: impl Into<String>, message: impl Into<String>) -> Result<T, Violation> {
    Err(Violation {
        field: field.into(),
        message: message.into(),
    })
}

fn in_range<T: PartialOrd + std::fmt::Display + Copy>(
    field: &str,
    v: T,
    lo: T,
    hi: T,
) -> Result<(), Violation> {
    if v >= lo && v <= hi {
        Ok(())
    } else {
        fail(field, format!("must be between {lo} and {hi}, got {v}"))
    }
}

fn finite3(field: &str, v: [f64; 3]) -> Result<(), Violation> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        fail(field, "must be finite numbers")
    }
}

/// A point or vector whose every component is finite and at most `limit` in size.
fn within(field: &str, v: [f64; 3], limit: f64) -> Result<(), Violation> {
    finite3(field, v)?;
    if v.iter().all(|x| x.abs() <= limit) {
        Ok(())
    } else {
        fail(
            field,
            format!("each component must be between -{limit:e} and {limit:e}, got {v:?}"),
        )
    }
}

fn colour(field: &str, v: [f64; 3]) -> Result<(), Violation> {
    finite3(field, v)?;
    if v.iter().all(|&x| (0.0..=1.0e6).contains(&x)) {
        Ok(())
    } else {
        fail(
            field,
            format!("colour components must be between 0 and 1e6, got {v:?}"),
        )
    }
}

fn len(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Checks every field of `scene`, a section at a time; the first violation is returned.
pub fn validate(scene: &Scene) -> Result<(), Violation> {
    version(scene)?;
    image(&scene.image)?;
    camera(&scene.camera)?;
    march(&scene.march)?;
    material(&scene.material)?;
    lighting(scene.lighting.attenuation)?;
    lights(&scene.lights)?;
    clip(&scene.clip)?;
    orbit_trap(&scene.orbit_trap)?;
    background_and_output(scene)
}

/// The format's version.
fn version(scene: &Scene) -> Result<(), Violation> {
    if scene.version != marcher_core::scene::SCENE_VERSION {
        return fail(
            "version",
            format!(
                "this Marcher reads scene format version {}, the file has {}",
                marcher_core::scene::SCENE_VERSION,
                scene.version
            ),
        );
    }
    Ok(())
}

/// `[image]`.
fn image(img: &marcher_core::scene::Image) -> Result<(), Violation> {
    in_range("image.width", img.width, 1, MAX_SIDE)?;
    in_range("image.height", img.height, 1, MAX_SIDE)?;
    in_range("image.samples", img.samples, 1, MAX_SAMPLES)?;
    Ok(())
}

/// `[camera]`: the coordinates, the field of view, and a view direction and up vector that make a frame.
fn camera(cam: &marcher_core::scene::CameraSpec) -> Result<(), Violation> {
    within("camera.eye", cam.eye, MAX_COORDINATE)?;
    within("camera.target", cam.target, MAX_COORDINATE)?;
    within("camera.up", cam.up, MAX_COORDINATE)?;
    if !(cam.fov_y_deg > 0.0 && cam.fov_y_deg < 179.0) {
        return fail(
            "camera.fov_y_deg",
            format!(
                "must be between 0 and 179 degrees (exclusive), got {}",
                cam.fov_y_deg
            ),
        );
    }
    let view = [
        cam.target[0] - cam.eye[0],
        cam.target[1] - cam.eye[1],
        cam.target[2] - cam.eye[2],
    ];
    if len(view) < 1e-9 {
        return fail("camera.target", "must differ from camera.eye");
    }
    let cross = [
        view[1] * cam.up[2] - view[2] * cam.up[1],
        view[2] * cam.up[0] - view[0] * cam.up[2],
        view[0] * cam.up[1] - view[1] * cam.up[0],
    ];
    if len(cross) <= 1e-6 * len(view) * len(cam.up).max(1e-300) {
        return fail(
            "camera.up",
            "must not be zero or parallel to the view direction (target − eye)",
        );
    }
    Ok(())
}

/// `[march]`.
fn march(m: &marcher_core::scene::MarchSpec) -> Result<(), Violation> {
    in_range("march.max_steps", m.max_steps, 1, 1_000_000)?;
    in_range("march.brute_steps", m.brute_steps, 1, 1_000_000)?;
    if !(m.epsilon > 0.0 && m.epsilon <= 1.0e3) {
        return fail(
            "march.epsilon",
            format!("must be above 0 and at most 1000, got {}", m.epsilon),
        );
    }
    if !(m.max_distance > 0.0 && m.max_distance <= 1.0e9) {
        return fail(
            "march.max_distance",
            format!("must be above 0 and at most 1e9, got {}", m.max_distance),
        );
    }
    if !(m.step_scale > 0.0 && m.step_scale <= 1.0) {
        return fail(
            "march.step_scale",
            format!(
                "must be above 0 and at most 1 (a longer step could cross the surface), got {}",
                m.step_scale
            ),
        );
    }
    in_range("march.refine_steps", m.refine_steps, 0, 64)?;
    if !(m.relaxation >= 1.0 && m.relaxation < 2.0) {
        return fail(
            "march.relaxation",
            format!("must be at least 1 and below 2, got {}", m.relaxation),
        );
    }
    if m.precision == Precision::F64 && m.method != MarchMethod::Sphere {
        return fail(
            "march.precision",
            "\"f64\" needs method = \"sphere\" (the methods without a distance estimate \
             trace in f32)",
        );
    }
    Ok(())
}

/// `[material]`.
fn material(mat: &marcher_core::scene::Material) -> Result<(), Violation> {
    colour("material.ambient", mat.ambient)?;
    colour("material.diffuse", mat.diffuse)?;
    colour("material.specular", mat.specular)?;
    if !(0.0..=1.0e4).contains(&mat.exponent) {
        return fail(
            "material.exponent",
            format!("must be between 0 and 10000, got {}", mat.exponent),
        );
    }
    Ok(())
}

/// `[lighting]`.
fn lighting(att: [f64; 3]) -> Result<(), Violation> {
    finite3("lighting.attenuation", att)?;
    if !att.iter().all(|&a| (0.0..=1.0).contains(&a)) {
        return fail(
            "lighting.attenuation",
            format!(
                "each channel is the fraction of light kept per unit distance, between 0 and 1, got {att:?}"
            ),
        );
    }
    Ok(())
}

/// `[[light]]`: their number, then each.
fn lights(lights: &[marcher_core::scene::Light]) -> Result<(), Violation> {
    if lights.len() > MAX_LIGHTS {
        // Named by the first light too many, so the message points at its table.
        return fail(
            format!("light[{MAX_LIGHTS}]"),
            format!(
                "at most {MAX_LIGHTS} lights, and the scene has {}",
                lights.len()
            ),
        );
    }
    for (i, l) in lights.iter().enumerate() {
        let f = |name: &str| format!("light[{i}].{name}");
        colour(&f("color"), l.color)?;
        if !(0.0..=1.0e6).contains(&l.intensity) {
            return fail(
                f("intensity"),
                format!("must be between 0 and 1e6, got {}", l.intensity),
            );
        }
        match l.kind {
            LightKind::Directional => {
                if l.position.is_some() {
                    return fail(
                        f("position"),
                        "a directional light has no position (use `direction`, or `type = \"point\"`)",
                    );
                }
                if let Some(d) = l.direction {
                    finite3(&f("direction"), d)?;
                    if len(d) < 1e-9 {
                        return fail(f("direction"), "must not be zero");
                    }
                }
                if !(0.0..45.0).contains(&l.radius) {
                    return fail(
                        f("radius"),
                        format!(
                            "a directional light's radius is an angle in degrees, from 0 up to 45, got {}",
                            l.radius
                        ),
                    );
                }
            }
            LightKind::Point => {
                if l.direction.is_some() {
                    return fail(
                        f("direction"),
                        "a point light has no direction (use `position`, or `type = \"directional\"`)",
                    );
                }
                if let Some(p) = l.position {
                    finite3(&f("position"), p)?;
                }
                if !(0.0..=1.0e6).contains(&l.radius) {
                    return fail(
                        f("radius"),
                        format!("must be between 0 and 1e6 scene units, got {}", l.radius),
                    );
                }
            }
        }
    }
    Ok(())
}

/// `[clip]`.
fn clip(clip: &marcher_core::scene::Clip) -> Result<(), Violation> {
    if clip.enabled {
        finite3("clip.normal", clip.normal)?;
        if len(clip.normal) < 1e-9 {
            return fail("clip.normal", "must not be zero");
        }
        if !clip.offset.is_finite() {
            return fail("clip.offset", "must be a finite number");
        }
    }
    Ok(())
}

/// `[orbit_trap]`.
fn orbit_trap(trap: &marcher_core::scene::OrbitTrap) -> Result<(), Violation> {
    finite3("orbit_trap.point", trap.point)?;
    if !(trap.scale.is_finite() && trap.scale > 0.0 && trap.scale <= 1.0e6) {
        return fail(
            "orbit_trap.scale",
            format!("must be above 0 and at most 1e6, got {}", trap.scale),
        );
    }
    in_range("orbit_trap.blend", trap.blend, 0.0, 1.0)?;
    let p = &trap.palette;
    for (name, v) in [("a", p.a), ("b", p.b), ("c", p.c), ("d", p.d)] {
        // Far inside f32's range, so that a + b·cos(…) is a finite colour.
        within(&format!("orbit_trap.palette.{name}"), v, MAX_PALETTE)?;
    }
    Ok(())
}

/// `[background]` and `[output]`.
fn background_and_output(scene: &Scene) -> Result<(), Violation> {
    colour("background.color", scene.background.color)?;
    if let Some(top) = scene.background.top {
        colour("background.top", top)?;
    }
    if !matches!(scene.output.bit_depth, 8 | 16) {
        return fail(
            "output.bit_depth",
            format!("must be 8 or 16, got {}", scene.output.bit_depth),
        );
    }
    Ok(())
}
