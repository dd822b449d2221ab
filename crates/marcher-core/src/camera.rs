//! The pinhole camera: eye, target, up and vertical field of view.
//!
//! Camera space is right-handed with +Y up, looking along −Z; the world may use any up
//! vector (the peer scenes use +Z). Image rows run top to bottom.

use crate::lane::{Real, V3};
use glam::{DVec3, Vec3};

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

macro_rules! camera {
    ($(#[$doc:meta])* $name:ident, $v:ty, $f:ty, $splat:ident) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug)]
        pub struct $name {
            /// The eye point (ray origin).
            pub eye: $v,
            forward: $v,
            right: $v,
            up: $v,
            /// Image-plane height at distance 1: 2·tan(fov_y / 2).
            plane_height: $f,
            width: $f,
            height: $f,
            origin_offset: $f,
        }

        impl $name {
            /// Builds the camera; `up` need not be orthogonal to the view direction.
            pub fn new(
                eye: $v,
                target: $v,
                up: $v,
                fov_y_deg: $f,
                width: u32,
                height: u32,
                origin: PixelOrigin,
            ) -> Self {
                let forward = (target - eye).normalize_or(<$v>::NEG_Z);
                let right = forward.cross(up).normalize_or(<$v>::X);
                let up = right.cross(forward);
                $name {
                    eye,
                    forward,
                    right,
                    up,
                    plane_height: 2.0 * (0.5 * fov_y_deg.to_radians()).tan(),
                    width: width as $f,
                    height: height as $f,
                    origin_offset: match origin {
                        PixelOrigin::Center => 0.0,
                        PixelOrigin::Corner => -0.5,
                    },
                }
            }

            /// The unit direction through image point (`x`, `y`), in pixels from the
            /// top-left corner, where (`px` + `dx`, `py` + `dy`) with `dx`, `dy` ∈ [0, 1)
            /// covers pixel (`px`, `py`) — shifted by half a pixel for
            /// [`PixelOrigin::Corner`].
            #[inline]
            pub fn direction(&self, x: $f, y: $f) -> $v {
                let x = x + self.origin_offset;
                let y = y + self.origin_offset;
                let sx = (x / self.width - 0.5) * (self.width / self.height) * self.plane_height;
                let sy = (0.5 - y / self.height) * self.plane_height;
                (self.forward + self.right * sx + self.up * sy).normalize()
            }

            /// The angle one pixel subtends near the image centre (radians, small-angle).
            pub fn pixel_angle(&self) -> $f {
                self.plane_height / self.height
            }

            /// The camera's up vector, orthogonal to the view direction.
            pub fn up(&self) -> $v {
                self.up
            }

            /// The unit view direction.
            pub fn forward(&self) -> $v {
                self.forward
            }

            /// Thin-lens rays over lanes: from the lens point `lu`·right + `lv`·up off the
            /// eye (scene units) towards where the pinhole ray `rd` meets the plane of
            /// focus, `focus` ahead of the eye along the view direction. Points on that
            /// plane are seen through every lens point at the same place, so they stay
            /// sharp; others blur into a disc. Returns the rays' origins and unit
            /// directions.
            #[inline(always)]
            pub fn lens_rays<T: Real>(&self, rd: V3<T>, lu: T, lv: T, focus: $f) -> (V3<T>, V3<T>) {
                let c = T::$splat;
                let (f, r, u, e) = (self.forward, self.right, self.up, self.eye);
                let along = rd.x * c(f.x) + rd.y * c(f.y) + rd.z * c(f.z);
                let s = c(focus) / along;
                let o = V3::new(
                    c(e.x) + c(r.x) * lu + c(u.x) * lv,
                    c(e.y) + c(r.y) * lu + c(u.y) * lv,
                    c(e.z) + c(r.z) * lu + c(u.z) * lv,
                );
                let focal = V3::new(c(e.x) + rd.x * s, c(e.y) + rd.y * s, c(e.z) + rd.z * s);
                let d = focal - o;
                let inv = c(1.0) / (d.x * d.x + d.y * d.y + d.z * d.z).sqrt();
                (o, d * inv)
            }

            /// `direction` over lanes: the same operations in the same order (plain
            /// products and sums, no fused multiply-adds), at this camera's precision, so
            /// every lane holds `direction`'s bits.
            #[inline(always)]
            pub fn directions<T: Real>(&self, x: T, y: T) -> V3<T> {
                let c = T::$splat;
                let x = x + c(self.origin_offset);
                let y = y + c(self.origin_offset);
                let sx =
                    (x / c(self.width) - c(0.5)) * c(self.width / self.height) * c(self.plane_height);
                let sy = (c(0.5) - y / c(self.height)) * c(self.plane_height);
                let (f, r, u) = (self.forward, self.right, self.up);
                let v = V3::new(
                    c(f.x) + c(r.x) * sx + c(u.x) * sy,
                    c(f.y) + c(r.y) * sx + c(u.y) * sy,
                    c(f.z) + c(r.z) * sx + c(u.z) * sy,
                );
                let inv = c(1.0) / (v.x * v.x + v.y * v.y + v.z * v.z).sqrt();
                v * inv
            }
        }
    };
}

camera!(
    /// A camera ready to generate rays for one image size.
    Camera,
    Vec3,
    f32,
    splat
);

camera!(
    /// The camera in double precision, for deep zooms: at a field of view of 10⁻⁵ degrees
    /// neighbouring pixels' rays differ by less than f32 resolves.
    CameraF64,
    DVec3,
    f64,
    splat_f64
);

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

    /// An oblique camera in f64, so no product in its rays is trivial.
    fn cam64(origin: PixelOrigin) -> CameraF64 {
        CameraF64::new(
            DVec3::new(1.0, 2.0, 5.0),
            DVec3::new(0.3, -0.7, 0.2),
            DVec3::new(0.1, 1.0, 0.2),
            0.004,
            640,
            480,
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
    fn the_f64_camera_matches_the_f32_one() {
        let c = cam(PixelOrigin::Center);
        let d = CameraF64::new(
            DVec3::new(1.0, 2.0, 5.0),
            DVec3::new(1.0, 2.0, 0.0),
            DVec3::Y,
            60.0,
            64,
            48,
            PixelOrigin::Center,
        );
        for (x, y) in [(0.0, 0.0), (10.5, 40.25), (63.0, 47.0)] {
            let (a, b) = (c.direction(x as f32, y as f32), d.direction(x, y));
            assert!((a.as_dvec3() - b).length() < 1e-6, "{a} vs {b}");
        }
        assert!((c.pixel_angle() as f64 - d.pixel_angle()).abs() < 1e-7);
    }

    #[test]
    fn directions_over_lanes_are_direction_to_the_bit() {
        for origin in [PixelOrigin::Center, PixelOrigin::Corner] {
            let c = cam(origin);
            for (x, y) in [(0.0f32, 0.0f32), (10.5, 40.25), (63.0, 47.0), (31.7, 0.3)] {
                let d = c.directions::<f32>(x, y);
                assert_eq!(d.to_glam(), c.direction(x, y), "({x}, {y})");
                let c64 = cam64(origin);
                let d = c64.directions::<f64>(x as f64, y as f64);
                let want = c64.direction(x as f64, y as f64);
                assert_eq!([d.x, d.y, d.z], want.to_array(), "f64 ({x}, {y})");
            }
        }
    }

    #[test]
    fn corner_origin_shifts_by_half_a_pixel() {
        let a = cam(PixelOrigin::Corner).direction(32.5, 24.5);
        let b = cam(PixelOrigin::Center).direction(32.0, 24.0);
        assert!((a - b).length() < 1e-6);
    }
}
