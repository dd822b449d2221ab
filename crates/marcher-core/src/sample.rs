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
    /// The hash's 32 bits, as a seed for another sequence.
    #[inline]
    pub fn bits(self) -> u32 {
        self.0
    }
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
    concentric(u1, u2)
}

/// The point of the unit square (`u1`, `u2`) on the unit disc by Shirley and Chiu's
/// concentric map, which keeps the areas of strata.
#[inline]
pub fn concentric(u1: f32, u2: f32) -> (f32, f32) {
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

/// The generator matrices of the first four dimensions of Sobol's sequence, as 32 direction
/// numbers each (Joe and Kuo's primitive polynomials and initial numbers: 1; x + 1;
/// x² + x + 1 with 1, 3; x³ + x + 1 with 1, 3, 1), built at compile time (public for the
/// GPU's twin of [`sobol4`]).
pub const SOBOL: [[u32; 32]; 4] = {
    // (degree s, the polynomial's inner coefficients a, the initial numbers m).
    const POLY: [(usize, u32, [u32; 3]); 3] =
        [(1, 0, [1, 0, 0]), (2, 1, [1, 3, 0]), (3, 1, [1, 3, 1])];
    let mut v = [[0u32; 32]; 4];
    let mut i = 0;
    while i < 32 {
        v[0][i] = 1 << (31 - i);
        i += 1;
    }
    let mut d = 0;
    while d < 3 {
        let (s, a, m) = POLY[d];
        let dir = &mut v[d + 1];
        let mut i = 0;
        while i < 32 {
            dir[i] = if i < s {
                m[i] << (31 - i)
            } else {
                let mut x = dir[i - s] ^ (dir[i - s] >> s);
                let mut k = 1;
                while k < s {
                    if (a >> (s - 1 - k)) & 1 == 1 {
                        x ^= dir[i - k];
                    }
                    k += 1;
                }
                x
            };
            i += 1;
        }
        d += 1;
    }
    v
};

/// Coordinate `dim` (0–3) of point `index` of Sobol's sequence, as 32 bits of [0, 1).
#[inline]
fn sobol_bits(index: u32, dim: usize) -> u32 {
    let (mut x, mut i, mut bit) = (0u32, index, 0);
    while i != 0 {
        if i & 1 == 1 {
            x ^= SOBOL[dim][bit];
        }
        i >>= 1;
        bit += 1;
    }
    x
}

/// A nested uniform (Owen) scramble of the bits of `x` by `seed`, as a hash that lets each
/// bit depend only on the bits above it (Laine and Karras's construction with Burley's
/// constants, "Practical hash-based Owen scrambling", 2020).
#[inline]
fn owen_scramble(x: u32, seed: u32) -> u32 {
    let mut x = x.reverse_bits();
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x.reverse_bits()
}

/// Point `index` of a four-dimensional Owen-scrambled Sobol sequence for `seed`, in
/// [0, 1)⁴: the points' order is shuffled and each coordinate scrambled by hashes of the
/// seed (Burley 2020), so every seed (a pixel and a set of dimensions) has its own
/// well-spread sequence and any prefix of it is well spread. The path tracer draws each
/// of a path's decisions from one such set. A pure function of its arguments.
#[inline]
pub fn sobol4(index: u32, seed: u32) -> [f32; 4] {
    let shuffled = owen_scramble(index, mix(seed ^ 0x5bd1_e995));
    let mut out = [0.0; 4];
    for (dim, o) in out.iter_mut().enumerate() {
        let bits = owen_scramble(
            sobol_bits(shuffled, dim),
            mix(seed.wrapping_add((dim as u32).wrapping_mul(0x9e37_79b9))),
        );
        // The top 24 bits, so the value is exact in f32 and below 1.
        *o = (bits >> 8) as f32 * (1.0 / 16_777_216.0);
    }
    out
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
    fn sobol_matches_its_first_points_and_scrambles_stay_stratified() {
        // The unscrambled sequence in index order (Joe and Kuo list it in Gray-code order:
        // index 3 is their point 2, index 5 their point 6).
        let unit = |b: u32| b as f64 / 4_294_967_296.0;
        let p3: Vec<f64> = (0..4).map(|d| unit(sobol_bits(3, d))).collect();
        assert_eq!(p3, [0.75, 0.25, 0.25, 0.25]);
        let p5: Vec<f64> = (0..4).map(|d| unit(sobol_bits(5, d))).collect();
        assert_eq!(p5, [0.625, 0.125, 0.875, 0.625]);
        // Scrambled, any 16 consecutive points from 0 put one point in each sixteenth of
        // every dimension, and dimensions 0 and 1 (a (0, 2)-sequence) one in each 4×4 cell.
        for seed in [0u32, 1, 77, 0xdead_beef] {
            let pts: Vec<[f32; 4]> = (0..16).map(|i| sobol4(i, seed)).collect();
            for d in 0..4 {
                let mut cells = [0; 16];
                for p in &pts {
                    assert!((0.0..1.0).contains(&p[d]));
                    cells[(p[d] * 16.0) as usize] += 1;
                }
                assert!(
                    cells.iter().all(|&c| c == 1),
                    "seed {seed} dim {d}: {cells:?}"
                );
            }
            for (a, b) in [(0, 1)] {
                let mut cells = [0; 16];
                for p in &pts {
                    cells[(p[a] * 4.0) as usize * 4 + (p[b] * 4.0) as usize] += 1;
                }
                assert!(
                    cells.iter().all(|&c| c == 1),
                    "seed {seed} dims {a},{b}: {cells:?}"
                );
            }
        }
        assert_ne!(sobol4(0, 1), sobol4(0, 2));
        assert_eq!(sobol4(9, 3), sobol4(9, 3));
    }

    #[test]
    fn hash_is_deterministic_and_spread() {
        assert_eq!(Hash::new(7, 9).unit(2), Hash::new(7, 9).unit(2));
        let mean: f32 = (0..10_000).map(|i| Hash::new(1, i).unit(0)).sum::<f32>() / 10_000.0;
        assert!((mean - 0.5).abs() < 0.02, "mean {mean}");
        assert!((0..1000).all(|i| (0.0..1.0).contains(&Hash::new(3, i).unit(1))));
    }
}
