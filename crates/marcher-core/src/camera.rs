//! The pinhole camera: eye, target, up and vertical field of view.
//!
//! Camera space is right-handed with +Y up, looking along −Z; the world may use any up
//! vector (the peer scenes use +Z). Image rows run top to bottom.

use glam::Vec3;

/// Where a pixel's rays go through.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum PixelOrigin {
    /// Through the pixel centre (x + ½, y + ½): the usual convention.
    #[default]
    Center,
    /// Through the pixel's top-left corner (x, y): Mandelbulber2's convention.
    Corner,
}

/// A camera ready to generate rays for one image size.
#[derive(Clone, Copy, Debug)]
pub struct Camera {
    /// The eye point (ray origin).
    pub eye: Vec3,
    forward: Vec3,
    right: Vec3,
    up: Vec3,
    /// Image-plane height at distance 1: 2·tan(fov_y / 2).
    plane_height: f32,
    width: f32,
    height: f32,
    origin_offset: f32,
}

impl Camera {
    /// Builds the camera; `up` need not be orthogonal to the view direction.
    pub fn new(
        eye: Vec3,
        target: Vec3,
        up: Vec3,
        fov_y_deg: f32,
        width: u32,
        height: u32,
        origin: PixelOrigin,
    ) -> Self {
        let forward = (target - eye).normalize_or(Vec3::NEG_Z);
        let right = forward.cross(up).normalize_or(Vec3::X);
        let up = right.cross(forward);
        Camera {
            eye,
            forward,
            right,
            up,
            plane_height: 2.0 * (0.5 * fov_y_deg.to_radians()).tan(),
            width: width as f32,
            height: height as f32,
            origin_offset: match origin {
                PixelOrigin::Center => 0.0,
                PixelOrigin::Corner => -0.5,
            },
        }
    }

    /// The unit direction through image point (`x`, `y`), in pixels from the top-left
    /// corner, where (`px` + `dx`, `py` + `dy`) with `dx`, `dy` ∈ [0, 1) covers pixel
    /// (`px`, `py`) — shifted by half a pixel for [`PixelOrigin::Corner`].
    #[inline]
    pub fn direction(&self, x: f32, y: f32) -> Vec3 {
        let x = x + self.origin_offset;
        let y = y + self.origin_offset;
        let sx = (x / self.width - 0.5) * (self.width / self.height) * self.plane_height;
        let sy = (0.5 - y / self.height) * self.plane_height;
        (self.forward + self.right * sx + self.up * sy).normalize()
    }

    /// The angle one pixel subtends near the image centre (radians, small-angle).
    pub fn pixel_angle(&self) -> f32 {
        self.plane_height / self.height
    }

    /// The camera's up vector, orthogonal to the view direction.
    pub fn up(&self) -> Vec3 {
        self.up
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cam(origin: PixelOrigin) -> Camera {
        Camera::new(
            Vec3::new(1.0, 2.0, 5.0),
            Vec3::new(1.0, 2.0, 0.0),
            Vec3::Y,
            60.0,
            64,
            48,
            origin,
        )
    }

    #[test]
    fn centre_pixel_looks_at_the_target() {
        let d = cam(PixelOrigin::Center).direction(32.0, 24.0);
        assert!((d - Vec3::NEG_Z).length() < 1e-6, "{d}");
    }

    #[test]
    fn image_corners_span_the_field_of_view() {
        let c = cam(PixelOrigin::Center);
        let top = c.direction(32.0, 0.0);
        let half_angle = top.y.atan2(-top.z).to_degrees();
        assert!((half_angle - 30.0).abs() < 1e-3, "{half_angle}");
        assert!(c.direction(0.0, 24.0).x < 0.0, "left is −x");
        assert!(c.direction(32.0, 48.0).y < 0.0, "bottom row is down");
    }

    #[test]
    fn corner_origin_shifts_by_half_a_pixel() {
        let a = cam(PixelOrigin::Corner).direction(32.5, 24.5);
        let b = cam(PixelOrigin::Center).direction(32.0, 24.0);
        assert!((a - b).length() < 1e-6);
    }
}
