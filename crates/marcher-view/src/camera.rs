//! Camera controls on the scene's camera (eye, target, up): orbit about the target, pan,
//! zoom, fly. Pure functions of the camera, so each is unit-tested without a window.
//!
//! Orbiting is in spherical coordinates about the scene's up vector, with the polar angle
//! kept a little away from both poles: the view direction never becomes parallel to `up`,
//! so the image's right vector never jumps and the view never flips over the top.

use glam::DVec3;
use marcher_core::Fractal;
use marcher_core::params::ParamValue;
use marcher_core::scene::CameraSpec;

/// Closest the view direction comes to the up vector (or its opposite), in radians.
pub const POLE_MARGIN: f64 = 0.5 * std::f64::consts::PI / 180.0;

/// Closest the eye may zoom to the target, in scene units.
pub const MIN_DISTANCE: f64 = 1e-5;

/// Farthest the eye may zoom out from the target, in scene units.
pub const MAX_DISTANCE: f64 = 1e5;

fn v(a: [f64; 3]) -> DVec3 {
    DVec3::from_array(a)
}

/// The unit up vector of the camera's world (+Y when the scene's is degenerate).
fn world_up(cam: &CameraSpec) -> DVec3 {
    v(cam.up).try_normalize().unwrap_or(DVec3::Y)
}

/// A unit vector perpendicular to `u`.
fn any_perpendicular(u: DVec3) -> DVec3 {
    let helper = if u.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    u.cross(helper).normalize()
}

/// The camera's orthonormal frame: (forward, right, up in the image), as the renderer
/// builds it (right = forward × up).
pub fn frame(cam: &CameraSpec) -> (DVec3, DVec3, DVec3) {
    let u = world_up(cam);
    let forward = (v(cam.target) - v(cam.eye))
        .try_normalize()
        .unwrap_or(DVec3::NEG_Z);
    let right = forward
        .cross(u)
        .try_normalize()
        .unwrap_or_else(|| any_perpendicular(forward));
    (forward, right, right.cross(forward))
}

/// The focus distance (along the view direction) that puts in focus the surface seen at
/// `depth` along the ray through the point (`fx`, `fy`) of the picture, in fractions of its
/// width and height from the top-left corner, for a picture of aspect `aspect` (width over
/// height).
pub fn focus_at(cam: &CameraSpec, fx: f64, fy: f64, aspect: f64, depth: f64) -> f64 {
    let (forward, right, up) = frame(cam);
    let h = 2.0 * (0.5 * cam.fov_y_deg.to_radians()).tan();
    let d = (forward + right * ((fx - 0.5) * aspect * h) + up * ((0.5 - fy) * h)).normalize();
    depth * d.dot(forward)
}

/// Distance from the eye to the target.
pub fn distance(cam: &CameraSpec) -> f64 {
    (v(cam.target) - v(cam.eye)).length()
}

/// Orbits the eye about the target: `yaw` radians about the up vector, `pitch` radians
/// towards the up vector (positive looks down from higher up). The distance to the target
/// stays the same, and the polar angle stays within [`POLE_MARGIN`] of the poles.
pub fn orbit(cam: &mut CameraSpec, yaw: f64, pitch: f64) {
    let u = world_up(cam);
    let target = v(cam.target);
    let offset = v(cam.eye) - target;
    let d = offset.length();
    if d <= 0.0 || !d.is_finite() {
        return;
    }
    let (_, right, _) = frame(cam);
    let along = offset.dot(u);
    let horizontal = (offset - along * u)
        .try_normalize()
        // Exactly above or below the target: the horizontal direction is the one the
        // camera's frame implies (behind the eye, away from the view).
        .unwrap_or_else(|| u.cross(right).normalize());
    let theta = (along / d).clamp(-1.0, 1.0).acos();
    let theta = (theta - pitch).clamp(POLE_MARGIN, std::f64::consts::PI - POLE_MARGIN);
    let (s, c) = yaw.sin_cos();
    // Rodrigues' rotation of a vector perpendicular to u, about u.
    let horizontal = horizontal * c + u.cross(horizontal) * s;
    let eye = target + d * (theta.sin() * horizontal + theta.cos() * u);
    cam.eye = eye.to_array();
}

/// Pans eye and target together by a drag of (`dx`, `dy`) pixels (x right, y down) in an
/// image `view_height` pixels tall, so the point at the target's depth follows the mouse.
/// The view direction does not change.
pub fn pan(cam: &mut CameraSpec, dx: f64, dy: f64, view_height: f64) {
    if view_height <= 0.0 {
        return;
    }
    let (_, right, up) = frame(cam);
    let per_pixel = 2.0 * distance(cam) * (0.5 * cam.fov_y_deg.to_radians()).tan() / view_height;
    let shift = (-dx * right + dy * up) * per_pixel;
    cam.eye = (v(cam.eye) + shift).to_array();
    cam.target = (v(cam.target) + shift).to_array();
}

/// Moves the eye towards the target (`factor` < 1) or away from it (`factor` > 1), the
/// distance kept within [`MIN_DISTANCE`, `MAX_DISTANCE`].
pub fn zoom(cam: &mut CameraSpec, factor: f64) {
    if !(factor.is_finite() && factor > 0.0) {
        return;
    }
    let (forward, _, _) = frame(cam);
    let d = (distance(cam) * factor).clamp(MIN_DISTANCE, MAX_DISTANCE);
    cam.eye = (v(cam.target) - forward * d).to_array();
}

/// Flies eye and target together: `forward`, `right` along the view, `up` along the world's
/// up vector, each in units of the distance to the target (so the speed suits the scale).
pub fn fly(cam: &mut CameraSpec, forward: f64, right: f64, up: f64) {
    let (f, r, _) = frame(cam);
    let d = distance(cam).max(MIN_DISTANCE);
    let shift = (f * forward + r * right + world_up(cam) * up) * d;
    cam.eye = (v(cam.eye) + shift).to_array();
    cam.target = (v(cam.target) + shift).to_array();
}

/// Formulas of the complex plane ignore the camera: their view is the parameters `center`
/// and `view_width`. Pans the view by a drag of (`dx`, `dy`) pixels (x right, y down) in a
/// picture `view_width_px` pixels wide, so the plane follows the mouse; `false` for a
/// formula without those parameters.
pub fn plane_pan(fractal: &mut Fractal, dx: f64, dy: f64, view_width_px: f64) -> bool {
    let (Some(ParamValue::Vector(c)), Some(ParamValue::Float(w))) =
        (fractal.get("center"), fractal.get("view_width"))
    else {
        return false;
    };
    if c.len() != 2 || view_width_px <= 0.0 {
        return false;
    }
    let per_pixel = w / view_width_px;
    let info = fractal.params().iter().find(|p| p.name == "center");
    let (lo, hi) = info.map_or((f64::MIN, f64::MAX), |p| (p.min, p.max));
    let moved = vec![
        (c[0] - dx * per_pixel).clamp(lo, hi),
        (c[1] + dy * per_pixel).clamp(lo, hi),
    ];
    fractal.set("center", &ParamValue::Vector(moved)).is_ok()
}

/// Zooms a formula of the complex plane: the view's width times `factor`, within the
/// parameter's range; `false` for a formula without `view_width`.
pub fn plane_zoom(fractal: &mut Fractal, factor: f64) -> bool {
    let Some(ParamValue::Float(w)) = fractal.get("view_width") else {
        return false;
    };
    if !(factor.is_finite() && factor > 0.0) {
        return false;
    }
    let info = fractal.params().iter().find(|p| p.name == "view_width");
    let (lo, hi) = info.map_or((f64::MIN_POSITIVE, f64::MAX), |p| (p.min, p.max));
    fractal
        .set("view_width", &ParamValue::Float((w * factor).clamp(lo, hi)))
        .is_ok()
}

/// The point of the complex plane at fractions (`fx`, `fy`) of a picture `aspect` times as
/// wide as tall, for a formula with `center` and `view_width`.
pub fn plane_point(fractal: &Fractal, fx: f64, fy: f64, aspect: f64) -> Option<[f64; 2]> {
    let view = fractal.plane()?;
    let w = view.width as f64;
    let h = w / aspect.max(1e-9);
    Some([
        view.center[0] as f64 + (fx - 0.5) * w,
        view.center[1] as f64 - (fy - 0.5) * h,
    ])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cam() -> CameraSpec {
        CameraSpec {
            eye: [0.4, 0.9, 2.7],
            target: [0.1, -0.2, 0.3],
            ..CameraSpec::default()
        }
    }

    /// The focus distance picked under the mouse is the depth of the surface point seen
    /// there, measured along the view direction: the renderer's ray through that point of
    /// the picture, taken `depth` far, lies on the plane in focus.
    #[test]
    fn focusing_under_the_mouse_puts_the_surface_point_on_the_plane_in_focus() {
        let c = cam();
        assert!(close(focus_at(&c, 0.5, 0.5, 4.0 / 3.0, 2.5), 2.5, 1e-12));
        let (width, height) = (400u32, 300u32);
        let renderer = marcher_core::camera::CameraF64::new(
            v(c.eye),
            v(c.target),
            v(c.up),
            c.fov_y_deg,
            width,
            height,
            c.pixel_origin,
        );
        let (forward, _, _) = frame(&c);
        for (fx, fy) in [(0.1, 0.2), (0.9, 0.75), (0.5, 0.05)] {
            let depth = 3.0;
            let focus = focus_at(&c, fx, fy, width as f64 / height as f64, depth);
            let d = renderer.direction(fx * width as f64, fy * height as f64);
            let point = d * depth;
            assert!(close(point.dot(forward), focus, 1e-9), "{fx} {fy}: {focus}");
            assert!(focus < depth);
        }
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
    }

    #[test]
    fn orbit_keeps_the_distance_to_the_target_and_the_target() {
        let mut c = cam();
        let d0 = distance(&c);
        for i in 0..200 {
            orbit(
                &mut c,
                0.13 * (i as f64).sin(),
                0.07 * (i as f64 * 0.3).cos(),
            );
            assert!(
                close(distance(&c), d0, 1e-12),
                "step {i}: {} vs {d0}",
                distance(&c)
            );
            assert_eq!(c.target, cam().target);
        }
    }

    #[test]
    fn orbit_never_flips_over_the_poles() {
        for dir in [1.0, -1.0] {
            let mut c = cam();
            let (_, mut right, _) = frame(&c);
            for _ in 0..400 {
                orbit(&mut c, 0.0, dir * 0.05);
                let (f, r, up) = frame(&c);
                let angle = f.dot(world_up(&c)).abs().acos();
                assert!(
                    angle >= POLE_MARGIN * 0.999,
                    "view direction reached the pole"
                );
                assert!(r.dot(right) > 0.99, "the image's right vector jumped");
                assert!(up.dot(world_up(&c)) > 0.0, "the image is upside down");
                right = r;
            }
        }
    }

    #[test]
    fn orbit_from_straight_above_moves_off_the_pole() {
        let mut c = CameraSpec {
            eye: [0.0, 3.0, 0.0],
            ..CameraSpec::default()
        };
        orbit(&mut c, 0.3, -0.2);
        let (f, _, _) = frame(&c);
        assert!(f.dot(DVec3::Y).abs() < 1.0 - 1e-6);
        assert!(close(distance(&c), 3.0, 1e-12));
        assert!(c.eye.iter().all(|x| x.is_finite()));
    }

    #[test]
    fn yaw_turns_about_the_up_vector() {
        let mut c = CameraSpec::default(); // eye (0, 0, 3), looking at the origin
        orbit(&mut c, std::f64::consts::FRAC_PI_2, 0.0);
        assert!(close(c.eye[1], 0.0, 1e-12), "height unchanged: {:?}", c.eye);
        assert!(close(c.eye[0].abs(), 3.0, 1e-12) && c.eye[2].abs() < 1e-9);
    }

    #[test]
    fn pan_keeps_the_view_direction_and_follows_the_mouse() {
        let mut c = cam();
        let (f0, r0, u0) = frame(&c);
        let eye0 = v(c.eye);
        pan(&mut c, 30.0, -12.0, 480.0);
        let (f1, _, _) = frame(&c);
        assert!((f1 - f0).length() < 1e-12, "view direction changed");
        assert!(close(distance(&c), distance(&cam()), 1e-12));
        let moved = v(c.eye) - eye0;
        assert!(moved.dot(f0).abs() < 1e-12, "pan moved along the view");
        assert!(
            moved.dot(r0) < 0.0 && moved.dot(u0) < 0.0,
            "drag right/up moves the scene with the mouse"
        );
        // A drag of the whole image height moves by the image plane's height at the target.
        let mut c = CameraSpec::default();
        pan(&mut c, 0.0, 480.0, 480.0);
        let h = 2.0 * 3.0 * (22.5f64).to_radians().tan();
        assert!(close(c.eye[1], h, 1e-12), "{} vs {h}", c.eye[1]);
    }

    #[test]
    fn zoom_moves_along_the_view_and_stops_at_the_limits() {
        let mut c = cam();
        let (f0, _, _) = frame(&c);
        let d0 = distance(&c);
        zoom(&mut c, 0.5);
        assert!(close(distance(&c), 0.5 * d0, 1e-12));
        assert!((frame(&c).0 - f0).length() < 1e-12);
        for _ in 0..200 {
            zoom(&mut c, 0.1);
        }
        assert!(close(distance(&c), MIN_DISTANCE, 1e-9));
        assert!(
            (frame(&c).0 - f0).length() < 1e-9,
            "never zooms through the target"
        );
        zoom(&mut c, f64::NAN);
        zoom(&mut c, 0.0);
        assert!(close(distance(&c), MIN_DISTANCE, 1e-9));
    }

    #[test]
    fn fly_moves_eye_and_target_together() {
        let mut c = cam();
        let (f0, r0, _) = frame(&c);
        let d0 = distance(&c);
        fly(&mut c, 0.5, 0.0, 0.0);
        assert!(close(distance(&c), d0, 1e-12));
        let moved = v(c.eye) - v(cam().eye);
        assert!(close(moved.dot(f0), 0.5 * d0, 1e-12));
        let mut c = cam();
        fly(&mut c, 0.0, -1.0, 0.0);
        assert!(close((v(c.eye) - v(cam().eye)).dot(r0), -d0, 1e-12));
        let mut c = cam();
        fly(&mut c, 0.0, 0.0, 0.25);
        assert!(close(c.eye[1] - cam().eye[1], 0.25 * d0, 1e-12));
        assert!((frame(&c).0 - f0).length() < 1e-12);
    }

    #[test]
    fn the_complex_plane_pans_with_the_mouse_and_zooms_within_its_range() {
        let mut f = Fractal::from_tag("mandelbrot2d").unwrap();
        let before = f.plane().unwrap();
        let point = plane_point(&f, 0.75, 0.25, 4.0 / 3.0).unwrap();
        // Drag the point at (0.75, 0.25) of a 400-pixel-wide picture to the centre.
        assert!(plane_pan(&mut f, -100.0, 75.0, 400.0));
        let after = f.plane().unwrap();
        assert!(
            (after.center[0] as f64 - point[0]).abs() < 1e-6,
            "{after:?} vs {point:?}"
        );
        assert!((after.center[1] as f64 - point[1]).abs() < 1e-6);
        assert!(plane_zoom(&mut f, 0.5));
        assert!((f.plane().unwrap().width - 0.5 * before.width).abs() < 1e-6);
        for _ in 0..100 {
            plane_zoom(&mut f, 1e-3);
        }
        assert!(f.plane().unwrap().width > 0.0, "stops at the range");
        let mut julia3d = Fractal::default();
        assert!(!plane_pan(&mut julia3d, 1.0, 1.0, 100.0));
        assert!(!plane_zoom(&mut julia3d, 0.5));
        assert!(plane_point(&julia3d, 0.5, 0.5, 1.0).is_none());
    }
}
