//! Surface normals from the gradient of the distance estimate.

use glam::Vec3;

/// How the gradient is sampled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum NormalMethod {
    /// Central differences, de(p + h·e) − de(p − h·e) per axis: six samples (the paper's).
    #[default]
    Central,
    /// Forward differences, de(p + h·e) − de(p) per axis: three extra samples (the seed's).
    Forward,
}

/// The unit normal at `p` from the gradient of `de`, sampled `h` apart; `de_p` is de(p),
/// already known to the caller (used by forward differences).
#[inline]
pub fn estimate_normal(
    de: impl Fn(Vec3) -> f32,
    p: Vec3,
    de_p: f32,
    h: f32,
    method: NormalMethod,
) -> Vec3 {
    let (x, y, z) = (Vec3::X * h, Vec3::Y * h, Vec3::Z * h);
    let g = match method {
        NormalMethod::Central => Vec3::new(
            de(p + x) - de(p - x),
            de(p + y) - de(p - y),
            de(p + z) - de(p - z),
        ),
        NormalMethod::Forward => Vec3::new(de(p + x) - de_p, de(p + y) - de_p, de(p + z) - de_p),
    };
    g.normalize_or(Vec3::Z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_methods_find_the_sphere_normal() {
        let sphere = |p: Vec3| p.length() - 1.0;
        let p = Vec3::new(0.3, -0.5, 0.2).normalize();
        for m in [NormalMethod::Central, NormalMethod::Forward] {
            let n = estimate_normal(sphere, p, sphere(p), 1e-3, m);
            assert!((n - p).length() < 2e-3, "{m:?}: {n} vs {p}");
        }
    }

    #[test]
    fn central_differences_are_exact_on_a_plane() {
        let plane = |p: Vec3| p.dot(Vec3::new(1.0, 2.0, 2.0) / 3.0);
        let n = estimate_normal(plane, Vec3::ZERO, 0.0, 0.1, NormalMethod::Central);
        assert!((n - Vec3::new(1.0, 2.0, 2.0) / 3.0).length() < 1e-5);
    }
}
