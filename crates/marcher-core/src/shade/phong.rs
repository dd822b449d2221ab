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
    diffuse * lambert + specular * power(cos.max(0.0), exponent)
}

/// xⁿ for x ≥ 0: by repeated multiplication for whole exponents up to 256 (the usual
/// case, several times faster than a general power), else `powf`.
#[inline]
fn power(x: f32, n: f32) -> f32 {
    if n.fract() == 0.0 && (0.0..=256.0).contains(&n) {
        let (mut base, mut e, mut acc) = (x, n as u32, 1.0f32);
        while e > 0 {
            if e & 1 == 1 {
                acc *= base;
            }
            base *= base;
            e >>= 1;
        }
        acc
    } else {
        x.powf(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_powers_are_the_general_power() {
        for n in [0.0f32, 1.0, 2.0, 7.0, 30.0, 255.0, 256.0, 2.5, 300.0] {
            for i in 0..=100 {
                let x = i as f32 / 100.0;
                let (a, b) = (power(x, n), x.powf(n));
                assert!(
                    (a - b).abs() <= 1e-5 * b.max(1e-30) + 1e-37,
                    "{x}^{n}: {a} vs {b}"
                );
            }
        }
    }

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
