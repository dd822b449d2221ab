//! Surface normals from the gradient of the distance estimate, over lanes.

use crate::lane::{Field, Real, V3};

/// How the gradient is sampled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum NormalMethod {
    /// Central differences, de(p + h·e) − de(p − h·e) per axis: six samples (the paper's).
    #[default]
    Central,
    /// Forward differences, de(p + h·e) − de(p) per axis: four samples (three beyond
    /// de(p), the seed's).
    Forward,
}

/// The unit normal at `p` from the gradient of `de`, sampled `h` apart; (0, 0, 1) where
/// the gradient vanishes.
#[inline(always)]
pub fn estimate_normal<T: Real>(de: &impl Field<T>, p: V3<T>, h: T, method: NormalMethod) -> V3<T> {
    let zero = T::splat(0.0);
    let (x, y, z) = (
        V3::new(h, zero, zero),
        V3::new(zero, h, zero),
        V3::new(zero, zero, h),
    );
    let g = match method {
        NormalMethod::Central => V3::new(
            de.de(p + x) - de.de(p - x),
            de.de(p + y) - de.de(p - y),
            de.de(p + z) - de.de(p - z),
        ),
        NormalMethod::Forward => {
            let d = de.de(p);
            V3::new(de.de(p + x) - d, de.de(p + y) - d, de.de(p + z) - d)
        }
    };
    let len = g.length();
    let ok = len.gt(zero) & len.lt(T::splat(f32::INFINITY));
    let unit = g * (T::splat(1.0) / len);
    V3::select(ok, unit, V3::new(zero, zero, T::splat(1.0)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn both_methods_find_the_sphere_normal() {
        let sphere = |p: V3<f32>| p.length() - 1.0;
        let p = Vec3::new(0.3, -0.5, 0.2).normalize();
        for m in [NormalMethod::Central, NormalMethod::Forward] {
            let n = estimate_normal(&sphere, V3::splat(p), 1e-3, m).to_glam();
            assert!((n - p).length() < 2e-3, "{m:?}: {n} vs {p}");
        }
    }

    #[test]
    fn central_differences_are_exact_on_a_plane() {
        let normal = Vec3::new(1.0, 2.0, 2.0) / 3.0;
        let plane = |p: V3<f32>| p.dot(V3::splat(normal));
        let n =
            estimate_normal(&plane, V3::splat(Vec3::ZERO), 0.1, NormalMethod::Central).to_glam();
        assert!((n - normal).length() < 1e-5);
        let flat = estimate_normal(
            &|_: V3<f32>| 1.0,
            V3::splat(Vec3::ZERO),
            0.1,
            NormalMethod::Central,
        );
        assert_eq!(flat.to_glam(), Vec3::Z);
    }
}
