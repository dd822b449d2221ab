//! Phong and Blinn–Phong reflection (Phong 1975; Blinn 1977), in linear light.

use crate::scene::SpecularModel;
use glam::Vec3;

/// Light reflected towards the viewer by one light, per unit of the light's colour:
/// `diffuse·max(0, N·L) + specular·max(0, cos)ⁿ`, where cos is N·H (Blinn, H the half
/// vector of L and V) or R·V (Phong, R the reflection of L about N). `n`, `l` and `v`
/// are unit vectors from the surface; `v` points to the eye.
#[inline]
pub fn phong(
    n: Vec3,
    l: Vec3,
    v: Vec3,
    diffuse: Vec3,
    specular: Vec3,
    exponent: f32,
    model: SpecularModel,
) -> Vec3 {
    let lambert = n.dot(l).max(0.0);
    let cos = match model {
        SpecularModel::Blinn => n.dot((l + v).normalize_or_zero()),
        SpecularModel::Phong => (2.0 * n.dot(l) * n - l).dot(v),
    };
    diffuse * lambert + specular * cos.max(0.0).powf(exponent)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn head_on_light_gives_full_diffuse_and_specular() {
        for m in [SpecularModel::Blinn, SpecularModel::Phong] {
            let c = phong(
                Vec3::Z,
                Vec3::Z,
                Vec3::Z,
                Vec3::splat(0.5),
                Vec3::splat(0.25),
                30.0,
                m,
            );
            assert!((c - Vec3::splat(0.75)).length() < 1e-6, "{m:?}: {c}");
        }
    }

    #[test]
    fn light_from_behind_gives_nothing_diffuse() {
        let c = phong(
            Vec3::Z,
            Vec3::NEG_Z,
            Vec3::Z,
            Vec3::ONE,
            Vec3::ZERO,
            30.0,
            SpecularModel::Blinn,
        );
        assert_eq!(c, Vec3::ZERO);
    }

    #[test]
    fn lambert_follows_the_cosine() {
        let l = Vec3::new(0.0, 0.6, 0.8);
        let c = phong(
            Vec3::Z,
            l,
            Vec3::Z,
            Vec3::ONE,
            Vec3::ZERO,
            1.0,
            SpecularModel::Blinn,
        );
        assert!((c.x - 0.8).abs() < 1e-6);
    }
}
