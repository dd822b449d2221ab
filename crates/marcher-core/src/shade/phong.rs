//! Phong and Blinn–Phong reflection (Phong 1975; Blinn 1977), in linear light.

use crate::lane::{Real, V3};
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

/// [`phong`] over lanes, with its operations in its order, so every lane holds `phong`'s
/// bits; `None` where the exponent is not whole or above 256 (then use [`phong`] per lane).
#[inline(always)]
pub fn phong_lanes<T: Real>(
    n: V3<T>,
    l: V3<T>,
    v: V3<T>,
    diffuse: V3<T>,
    specular: Vec3,
    exponent: f32,
    model: SpecularModel,
) -> Option<V3<T>> {
    let whole = whole_exponent(exponent)?;
    let zero = T::splat(0.0);
    // glam's dot product: plain products, summed left to right.
    let dot = |a: V3<T>, b: V3<T>| a.x * b.x + a.y * b.y + a.z * b.z;
    let ndl = dot(n, l);
    let lambert = ndl.max(zero);
    let cos = match model {
        SpecularModel::Blinn => {
            // normalize_or_zero: h·(1/|h|) where that factor is finite and positive.
            let h = l + v;
            let rcp = T::splat(1.0) / dot(h, h).sqrt();
            let ok = rcp.lt(T::splat(f32::INFINITY)) & rcp.gt(zero);
            dot(n, V3::select(ok, h * rcp, V3::new(zero, zero, zero)))
        }
        SpecularModel::Phong => {
            let s = T::splat(2.0) * ndl;
            dot(V3::new(s * n.x, s * n.y, s * n.z) - l, v)
        }
    };
    let (mut base, mut e, mut acc) = (cos.max(zero), whole, T::splat(1.0));
    while e > 0 {
        if e & 1 == 1 {
            acc *= base;
        }
        base *= base;
        e >>= 1;
    }
    let c = T::splat;
    Some(V3::new(
        diffuse.x * lambert + c(specular.x) * acc,
        diffuse.y * lambert + c(specular.y) * acc,
        diffuse.z * lambert + c(specular.z) * acc,
    ))
}

/// `n` as a whole number, if it is one in 0…256.
#[inline]
fn whole_exponent(n: f32) -> Option<u32> {
    (n.fract() == 0.0 && (0.0..=256.0).contains(&n)).then_some(n as u32)
}

/// xⁿ for x ≥ 0: by repeated multiplication for whole exponents up to 256 (the usual
/// case, several times faster than a general power), else `powf`.
#[inline]
fn power(x: f32, n: f32) -> f32 {
    if let Some(mut e) = whole_exponent(n) {
        let (mut base, mut acc) = (x, 1.0f32);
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
    fn phong_over_lanes_is_phong_to_the_bit() {
        let n = Vec3::new(0.3, 0.8, -0.2).normalize();
        let d = Vec3::new(0.8, 0.4, 0.3);
        let s = Vec3::splat(0.5);
        for model in [SpecularModel::Blinn, SpecularModel::Phong] {
            for (l, v) in [
                (Vec3::new(0.2, 0.9, 0.1), Vec3::new(-0.1, 0.7, 0.6)),
                (Vec3::new(-0.6, 0.2, 0.7), Vec3::new(0.6, -0.2, -0.7)),
                (Vec3::new(0.0, -1.0, 0.0), Vec3::new(0.3, 0.3, 0.9)),
            ] {
                let (l, v) = (l.normalize(), v.normalize());
                for e in [0.0, 1.0, 30.0, 45.0, 256.0] {
                    let want = phong(n, l, v, d, s, e, model);
                    let got = phong_lanes::<f32>(
                        V3::splat(n),
                        V3::splat(l),
                        V3::splat(v),
                        V3::splat(d),
                        s,
                        e,
                        model,
                    )
                    .unwrap()
                    .to_glam();
                    assert_eq!(got, want, "{model:?} exponent {e}");
                }
            }
            let splat = V3::<f32>::splat(n);
            assert!(phong_lanes(splat, splat, splat, splat, s, 2.5, model).is_none());
        }
    }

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
