//! The fixed camera path of `marcher view --bench`: from the scene's own camera, orbit
//! three quarters of a turn about the target while bobbing up and down and zooming in and
//! out, so every frame shows a new view.

use crate::camera;
use marcher_core::scene::CameraSpec;

/// Frames of the path.
pub const FRAMES: usize = 120;

/// The camera of frame `i` (of [`FRAMES`]) of the path starting at `home`.
pub fn camera_at(home: &CameraSpec, i: usize) -> CameraSpec {
    let t = i as f64 / FRAMES as f64;
    let tau = std::f64::consts::TAU;
    let mut c = home.clone();
    camera::orbit(&mut c, 0.75 * tau * t, 0.35 * (tau * t).sin());
    camera::zoom(&mut c, 1.0 + 0.25 * (2.0 * tau * t).sin());
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_path_moves_every_frame_and_keeps_the_target() {
        let home = CameraSpec::default();
        let start = camera_at(&home, 0);
        let gap: f64 = (0..3).map(|k| (start.eye[k] - home.eye[k]).abs()).sum();
        assert!(gap < 1e-9, "the path starts at the scene's camera");
        let mut last = home.clone();
        for i in 1..FRAMES {
            let c = camera_at(&home, i);
            assert_ne!(c.eye, last.eye, "frame {i} repeats the last");
            assert_eq!(c.target, home.target);
            let d = camera::distance(&c);
            assert!((2.0..4.0).contains(&d), "frame {i}: distance {d}");
            last = c;
        }
    }
}
