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
    fn hash_is_deterministic_and_spread() {
        assert_eq!(Hash::new(7, 9).unit(2), Hash::new(7, 9).unit(2));
        let mean: f32 = (0..10_000).map(|i| Hash::new(1, i).unit(0)).sum::<f32>() / 10_000.0;
        assert!((mean - 0.5).abs() < 0.02, "mean {mean}");
        assert!((0..1000).all(|i| (0.0..1.0).contains(&Hash::new(3, i).unit(1))));
    }
}
