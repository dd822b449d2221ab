//! Ambient occlusion over lanes: how much of the sky above a surface point the fractal hides,
//! 0 (open) to 1 (closed in). The renderer takes `strength` × this from 1 and scales the
//! ambient light by what is left, so occlusion only ever darkens.

use super::shadow::hard_shadow;
use crate::lane::{Field, Real, V3};
use crate::sample::Hash;
use glam::Vec3;

/// Occlusion from the distance estimate at `samples` points p + i·`step`·n along the
/// normal (i = 1…N), the fast kind (Quilez; Mandelbulber2's "fast AO"): at each point a
/// surface nearer than the point's own height i·step hides part of the sky, by the share
/// (i·step − d)/(i·step) clamped to [0, 1], and the shares are averaged with weights that
/// halve at each point, so the nearest points count most. A lower-bound DE can only
/// overstate the share, never give less than 0 or more than 1.
#[inline(always)]
pub fn occlusion_de<T: Real>(de: &impl Field<T>, p: V3<T>, n: V3<T>, step: f32, samples: u32) -> T {
    let (zero, one) = (T::splat(0.0), T::splat(1.0));
    let mut sum = zero;
    let mut weight = 1.0f32;
    let mut total = 0.0f32;
    for i in 1..=samples {
        let h = step * i as f32;
        let d = de.de(p.along(n, T::splat(h)));
        let share = ((T::splat(h) - d) * T::splat(1.0 / h)).clamp(zero, one);
        sum = share.mul_add(T::splat(weight), sum);
        total += weight;
        weight *= 0.5;
    }
    if total > 0.0 {
        sum * T::splat(1.0 / total)
    } else {
        zero
    }
}

/// Occlusion from `samples` rays cast from each lane's point over the hemisphere about its
/// normal, cosine-weighted (the kind that converges to the true ambient occlusion): the
/// share of rays that meet the surface within `length`. Ray j of lane k goes in
/// `direction(k, j)`. Each ray marches like a hard shadow ray, from `2·eps`; lanes outside
/// `active` give 0.
#[allow(clippy::too_many_arguments)] // the shadow ray's arguments plus the ray set
#[inline(always)]
pub fn occlusion_rays<T: Real>(
    de: &impl Field<T>,
    p: V3<T>,
    eps: T,
    length: f32,
    samples: u32,
    max_steps: u32,
    active: T::Mask,
    direction: impl Fn(u32) -> V3<T>,
) -> T {
    let zero = T::splat(0.0);
    let mut blocked = zero;
    for j in 0..samples {
        let d = direction(j);
        // The shadow march starts `eps` from here: 2·eps from the point in all, so the
        // point's own surface does not meet a ray that leaves it at a slant.
        let from = p.along(d, eps);
        let open = hard_shadow(de, from, d, T::splat(length), eps, max_steps, active);
        blocked += T::splat(1.0) - open;
    }
    let inside = T::select(active, blocked, zero);
    if samples == 0 {
        zero
    } else {
        inside * T::splat(1.0 / samples as f32)
    }
}

/// Direction `j` of `count` over the hemisphere about the unit normal `n`, cosine-weighted,
/// for the sample seeded by `seed`: a Fibonacci lattice over the unit square, turned by a
/// random offset of the seed (so neighbouring pixels do not share their directions), mapped
/// to the disc and lifted onto the hemisphere (Malley's method) in a frame about `n` (Duff
/// et al. 2017). A pure function of its arguments.
pub fn hemisphere_direction(n: Vec3, seed: u32, j: u32, count: u32) -> Vec3 {
    let h = Hash::new(seed, 0x000a_0cc1);
    let u1 = ((j as f32 + 0.5) / count.max(1) as f32 + h.unit(0)).fract();
    let u2 = (j as f32 * 0.618_034 + h.unit(1)).fract();
    let r = u1.sqrt();
    let (s, c) = (core::f32::consts::TAU * u2).sin_cos();
    let (x, y, z) = (r * c, r * s, (1.0 - u1).max(0.0).sqrt());
    let (tangent, bitangent) = frame(n);
    tangent * x + bitangent * y + n * z
}

/// Two unit vectors that make a right-handed orthonormal frame with the unit vector `n`
/// (Duff et al. 2017: no branch but the sign, no singularity).
#[inline]
pub fn frame(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lane::Field;

    /// The plane z = 0 with a wall x = 0 rising from it (an inside corner along the y axis).
    struct Corner;
    impl Field<f32> for Corner {
        fn de(&self, p: V3<f32>) -> f32 {
            p.z.min(p.x)
        }
    }
    /// The plane z = 0 alone.
    struct Floor;
    impl Field<f32> for Floor {
        fn de(&self, p: V3<f32>) -> f32 {
            p.z
        }
    }

    /// A point `x` from the wall, at the height of a refined hit above the floor.
    fn at(x: f32) -> V3<f32> {
        V3::splat(Vec3::new(x, 0.0, 1e-4))
    }

    #[test]
    fn an_open_plane_is_unoccluded_and_a_corner_is_darker_nearer_its_crease() {
        let up = V3::splat(Vec3::Z);
        assert_eq!(occlusion_de(&Floor, at(0.5), up, 0.1, 5), 0.0);
        let near = occlusion_de(&Corner, at(0.05), up, 0.1, 5);
        let far = occlusion_de(&Corner, at(0.3), up, 0.1, 5);
        let open = occlusion_de(&Corner, at(2.0), up, 0.1, 5);
        assert!(
            near > far && far > open && open == 0.0,
            "{near} {far} {open}"
        );
        assert!((0.0..=1.0).contains(&near));
        let rays = |x: f32, seed: u32| {
            let d = |j: u32| V3::splat(hemisphere_direction(Vec3::Z, seed, j, 64));
            occlusion_rays(&Corner, at(x), 1e-4, 1.0, 64, 200, true, d)
        };
        assert_eq!(rays(5.0, 1), 0.0);
        let (near, far) = (rays(0.05, 1), rays(0.5, 1));
        assert!(near > far && far > 0.0 && near <= 1.0, "{near} {far}");
        // At the crease itself half the hemisphere's cosine-weighted directions lead into
        // the wall: 0.5 up to the lattice's error.
        let crease = rays(1e-3, 7);
        assert!((crease - 0.5).abs() < 0.05, "{crease}");
    }

    #[test]
    fn hemisphere_directions_are_unit_above_the_normal_and_cosine_weighted() {
        for n in [
            Vec3::Z,
            -Vec3::Z,
            Vec3::new(0.3, -0.8, 0.2).normalize(),
            Vec3::X,
        ] {
            let count = 256;
            let mut mean_cos = 0.0;
            for j in 0..count {
                let d = hemisphere_direction(n, 99, j, count);
                assert!((d.length() - 1.0).abs() < 1e-4, "{n} {d}");
                assert!(d.dot(n) >= -1e-6, "{n} {d}");
                mean_cos += d.dot(n) / count as f32;
            }
            // E[cos θ] = 2/3 under the density cos θ / π.
            assert!((mean_cos - 2.0 / 3.0).abs() < 0.01, "{n}: {mean_cos}");
        }
    }
}
