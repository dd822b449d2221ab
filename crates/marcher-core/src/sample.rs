//! Deterministic sampling: every pattern is a pure function of indices, never of entropy,
//! so a pixel's value does not depend on the thread or tile that computed it.

/// A tiny integer hash (lowbias32 by Chris Wellons) of a seed and an index.
#[derive(Clone, Copy, Debug)]
pub struct Hash(u32);

#[inline]
fn mix(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^ (x >> 16)
}

impl Hash {
    /// The hash of `(seed, index)`.
    #[inline]
    pub fn new(seed: u32, index: u32) -> Self {
        Hash(mix(seed.wrapping_mul(0x9e37_79b9) ^ mix(index)))
    }
    /// The `k`-th uniform number in `[0, 1)` of this hash.
    #[inline]
    pub fn unit(self, k: u32) -> f32 {
        (mix(self.0 ^ k.wrapping_mul(0x68e3_1da4)) >> 8) as f32 * (1.0 / 16_777_216.0)
    }
}

/// `n` pseudo-random points in the cube [−`s`, `s`]³, a pure function of `seed`: the
/// sample sets of the property tests.
pub fn cube_points(seed: u32, n: u32, s: f32) -> impl Iterator<Item = glam::Vec3> {
    (0..n).map(move |i| {
        let h = Hash::new(seed, i);
        glam::Vec3::new(h.unit(0), h.unit(1), h.unit(2)) * (2.0 * s) - glam::Vec3::splat(s)
    })
}

/// Offset inside the pixel, in `[0, 1)²`, of sample `i` of an `n`×`n` stratified grid:
/// the centre of cell `(i mod n, i div n)`.
#[inline]
pub fn grid_offset(i: u32, n: u32) -> (f32, f32) {
    let inv = 1.0 / n as f32;
    (((i % n) as f32 + 0.5) * inv, ((i / n) as f32 + 0.5) * inv)
}

/// Point `i` of `count` on the unit disc, for the pixel hashed by `pixel`: a Fibonacci
/// lattice over the unit square, its order scrambled and the whole turned by offsets of the
/// pixel's hash (so a pixel's points are spread evenly, and neighbouring pixels' differ),
/// mapped onto the disc by Shirley and Chiu's concentric map, which keeps the strata's
/// areas. The lens samples of depth of field.
pub fn disc_point(pixel: u32, i: u32, count: u32) -> (f32, f32) {
    let h = Hash::new(pixel, 0x1e45);
    let count = count.max(1);
    // 7919 is prime and so coprime to any count up to 32²: j runs over every index once.
    let j = ((i as u64 * 7919 + (h.unit(2) * count as f32) as u64) % count as u64) as f32;
    let u1 = ((j + 0.5) / count as f32 + h.unit(0)).fract();
    let u2 = (j * 0.618_034 + h.unit(1)).fract();
    let (a, b) = (2.0 * u1 - 1.0, 2.0 * u2 - 1.0);
    if a == 0.0 && b == 0.0 {
        return (0.0, 0.0);
    }
    let quarter = core::f32::consts::FRAC_PI_4;
    let (r, phi) = if a.abs() > b.abs() {
        (a, quarter * (b / a))
    } else {
        (b, 2.0 * quarter - quarter * (a / b))
    };
    let (s, c) = phi.sin_cos();
    (r * c, r * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_offsets_are_cell_centres() {
        assert_eq!(grid_offset(0, 1), (0.5, 0.5));
        assert_eq!(grid_offset(0, 2), (0.25, 0.25));
        assert_eq!(grid_offset(3, 2), (0.75, 0.75));
    }

    #[test]
    fn disc_points_cover_the_disc_evenly() {
        for count in [1u32, 4, 16, 64, 1024] {
            let (mut mx, mut my, mut r2) = (0.0, 0.0, 0.0);
            for i in 0..count {
                let (x, y) = disc_point(12_345, i, count);
                assert!(x * x + y * y <= 1.0 + 1e-6, "{count}: ({x}, {y})");
                (mx, my, r2) = (mx + x, my + y, r2 + x * x + y * y);
            }
            let n = count as f32;
            if count >= 64 {
                // Uniform on the disc: mean 0, E[r²] = ½.
                assert!((mx / n).abs() < 0.03 && (my / n).abs() < 0.03, "{count}");
                assert!((r2 / n - 0.5).abs() < 0.02, "{count}: {}", r2 / n);
            }
        }
        assert_ne!(disc_point(1, 0, 16), disc_point(2, 0, 16));
        assert_eq!(disc_point(1, 3, 16), disc_point(1, 3, 16));
    }

    #[test]
    fn hash_is_deterministic_and_spread() {
        assert_eq!(Hash::new(7, 9).unit(2), Hash::new(7, 9).unit(2));
        let mean: f32 = (0..10_000).map(|i| Hash::new(1, i).unit(0)).sum::<f32>() / 10_000.0;
        assert!((mean - 0.5).abs() < 0.02, "mean {mean}");
        assert!((0..1000).all(|i| (0.0..1.0).contains(&Hash::new(3, i).unit(1))));
    }
}
