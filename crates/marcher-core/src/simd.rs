//! Packets of `N` f32 lanes: the lane type of the SIMD engine.
//!
//! Every operation is a loop over a fixed-size array of plain IEEE arithmetic, which the
//! compiler turns into vector instructions of whatever width the enclosing function is
//! compiled for (see `marcher-render`'s dispatch: 16 lanes under AVX-512, 8 under AVX2,
//! 4 on SSE and NEON). No fused multiply-add is used, so each lane rounds exactly as the
//! scalar `f32` path does: packets and the scalar reference give the same bits.

use crate::Fractal;
use crate::lane::{Mask, Real, V3, ln_f32};
use core::ops::{Add, AddAssign, BitAnd, BitOr, Div, Mul, MulAssign, Neg, Not, Sub, SubAssign};

/// The widest packet any path uses.
pub const MAX_LANES: usize = 16;

/// `N` f32 lanes.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(64))]
pub struct Pack<const N: usize>(pub [f32; N]);

/// `N` boolean lanes, each all ones (set) or all zeros, as vector compares produce them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PackMask<const N: usize>(pub [u32; N]);

const SET: u32 = !0;

#[inline(always)]
fn bit(b: bool) -> u32 {
    if b { SET } else { 0 }
}

macro_rules! lanewise {
    ($n:ident, |$k:ident| $e:expr) => {{
        let mut out = [Default::default(); $n];
        for $k in 0..$n {
            out[$k] = $e;
        }
        out
    }};
}

macro_rules! binary_op {
    ($tr:ident, $f:ident, $op:tt, $atr:ident, $af:ident) => {
        impl<const N: usize> $tr for Pack<N> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                Pack(lanewise!(N, |k| self.0[k] $op o.0[k]))
            }
        }
        impl<const N: usize> $atr for Pack<N> {
            #[inline(always)]
            fn $af(&mut self, o: Self) {
                *self = *self $op o;
            }
        }
    };
}

binary_op!(Add, add, +, AddAssign, add_assign);
binary_op!(Sub, sub, -, SubAssign, sub_assign);
binary_op!(Mul, mul, *, MulAssign, mul_assign);

impl<const N: usize> Div for Pack<N> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        Pack(lanewise!(N, |k| self.0[k] / o.0[k]))
    }
}

impl<const N: usize> Neg for Pack<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Pack(lanewise!(N, |k| -self.0[k]))
    }
}

impl<const N: usize> BitAnd for PackMask<N> {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        PackMask(lanewise!(N, |k| self.0[k] & o.0[k]))
    }
}

impl<const N: usize> BitOr for PackMask<N> {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        PackMask(lanewise!(N, |k| self.0[k] | o.0[k]))
    }
}

impl<const N: usize> Not for PackMask<N> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        PackMask(lanewise!(N, |k| !self.0[k]))
    }
}

impl<const N: usize> Mask for PackMask<N> {
    #[inline(always)]
    fn splat(value: bool) -> Self {
        PackMask([bit(value); N])
    }
    #[inline(always)]
    fn any(self) -> bool {
        self.0.iter().fold(0, |a, &b| a | b) != 0
    }
    #[inline(always)]
    fn all(self) -> bool {
        self.0.iter().fold(SET, |a, &b| a & b) == SET
    }
    #[inline(always)]
    fn lane(self, k: usize) -> bool {
        self.0[k] != 0
    }
}

impl<const N: usize> Real for Pack<N> {
    type Mask = PackMask<N>;
    const LANES: usize = N;

    #[inline(always)]
    fn splat(v: f32) -> Self {
        Pack([v; N])
    }
    #[inline(always)]
    fn from_lanes(mut f: impl FnMut(usize) -> f32) -> Self {
        Pack(lanewise!(N, |k| f(k)))
    }
    #[inline(always)]
    fn lane(self, k: usize) -> f32 {
        self.0[k]
    }
    #[inline(always)]
    fn splat_f64(v: f64) -> Self {
        Pack([v as f32; N])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Pack(lanewise!(N, |k| self.0[k].sqrt()))
    }
    #[inline(always)]
    fn ln(self) -> Self {
        Pack(lanewise!(N, |k| ln_f32(self.0[k])))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Pack(lanewise!(N, |k| self.0[k].abs()))
    }
    #[inline(always)]
    fn floor(self) -> Self {
        Pack(lanewise!(N, |k| self.0[k].floor()))
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        Pack(lanewise!(N, |k| self.0[k].min(o.0[k])))
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Pack(lanewise!(N, |k| self.0[k].max(o.0[k])))
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        self * a + b
    }
    #[inline(always)]
    fn lt(self, o: Self) -> PackMask<N> {
        PackMask(lanewise!(N, |k| bit(self.0[k] < o.0[k])))
    }
    #[inline(always)]
    fn le(self, o: Self) -> PackMask<N> {
        PackMask(lanewise!(N, |k| bit(self.0[k] <= o.0[k])))
    }
    #[inline(always)]
    fn select(m: PackMask<N>, a: Self, b: Self) -> Self {
        Pack(lanewise!(N, |k| f32::from_bits(
            (a.0[k].to_bits() & m.0[k]) | (b.0[k].to_bits() & !m.0[k])
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The FMA probe computes what it claims: rounds of x ← x·m + a, fused, in every lane
    /// of every chain.
    #[test]
    fn the_fma_probe_does_its_fused_multiply_adds() {
        let rounds = 5;
        let mut x = 1.0f32;
        for _ in 0..rounds {
            x = x.mul_add(0.999_999, 1.0e-7);
        }
        let (sum, lanes) = fma_peak_probe(rounds);
        assert!([4, 8, 16].contains(&lanes));
        let want = x * (FMA_CHAINS * lanes) as f32;
        assert!((sum - want).abs() <= 1e-4 * want, "{sum} vs {want}");
        assert_eq!(fma_peak_probe(0).0, (FMA_CHAINS * lanes) as f32);
    }

    /// Every formula's DE in packets equals the scalar DE lane by lane, bit for bit.
    #[test]
    fn packets_and_scalars_agree_to_the_bit_for_every_formula() {
        for info in crate::FORMULAS {
            let f = Fractal::from_tag(info.tag).unwrap();
            for base in 0..64 {
                let at = |k: usize| {
                    let h = crate::sample::Hash::new(base, k as u32);
                    [h.unit(0), h.unit(1), h.unit(2)].map(|u| 4.0 * u - 2.0)
                };
                let p = V3::new(
                    Pack::<16>::from_lanes(|k| at(k)[0]),
                    Pack::<16>::from_lanes(|k| at(k)[1]),
                    Pack::<16>::from_lanes(|k| at(k)[2]),
                );
                let packed = f.de(p, &mut ());
                let inside = f.inside(p);
                for k in 0..16 {
                    let q = V3::<f32>::new(at(k)[0], at(k)[1], at(k)[2]);
                    assert_eq!(
                        packed.0[k].to_bits(),
                        f.de(q, &mut ()).to_bits(),
                        "{} at {q:?}",
                        info.tag
                    );
                    assert_eq!(inside.lane(k), f.inside(q), "{} inside at {q:?}", info.tag);
                }
            }
        }
    }

    #[test]
    fn masks_reduce() {
        let m = PackMask([SET, 0, 0, 0]);
        assert!(m.any() && !m.all() && (!m).any());
        assert_eq!(
            Pack::<4>::select(m, Pack::splat(1.0), Pack::splat(2.0)).0,
            [1.0, 2.0, 2.0, 2.0]
        );
    }
}

/// Lane types the kernel runs on, with the formula evaluation compiled once per width and
/// instruction set: the formulas are inlined into one function per lane type (with AVX2 or
/// AVX-512 enabled when the CPU has them), which the kernel calls, rather than into every
/// call site — that keeps the build fast and the code small.
pub trait Lanes: Real {
    /// The fractal's distance estimate over these lanes.
    fn fractal_de(f: &Fractal, p: V3<Self>) -> Self;
    /// The fractal's inside test over these lanes.
    fn fractal_inside(f: &Fractal, p: V3<Self>) -> Self::Mask;
}

#[inline(always)]
fn de_body<T: Real>(f: &Fractal, p: V3<T>) -> T {
    f.de(p, &mut ())
}

#[inline(always)]
fn inside_body<T: Real>(f: &Fractal, p: V3<T>) -> T::Mask {
    f.inside(p)
}

macro_rules! baseline_lanes {
    ($t:ty, $de:ident, $inside:ident) => {
        #[inline(never)]
        fn $de(f: &Fractal, p: V3<$t>) -> $t {
            de_body(f, p)
        }
        #[inline(never)]
        fn $inside(f: &Fractal, p: V3<$t>) -> <$t as Real>::Mask {
            inside_body(f, p)
        }
    };
}

baseline_lanes!(f32, de_f32, inside_f32);
baseline_lanes!(Pack<4>, de_4, inside_4);
baseline_lanes!(Pack<8>, de_8, inside_8);
baseline_lanes!(Pack<16>, de_16, inside_16);

impl Lanes for f32 {
    #[inline(always)]
    fn fractal_de(f: &Fractal, p: V3<f32>) -> f32 {
        de_f32(f, p)
    }
    #[inline(always)]
    fn fractal_inside(f: &Fractal, p: V3<f32>) -> bool {
        inside_f32(f, p)
    }
}

impl Lanes for Pack<4> {
    #[inline(always)]
    fn fractal_de(f: &Fractal, p: V3<Self>) -> Self {
        de_4(f, p)
    }
    #[inline(always)]
    fn fractal_inside(f: &Fractal, p: V3<Self>) -> PackMask<4> {
        inside_4(f, p)
    }
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::*;

    /// Whether the AVX2 path may run (checked once, then a relaxed load).
    pub(super) fn has_avx2() -> bool {
        std::arch::is_x86_feature_detected!("avx2")
    }

    /// Whether the AVX-512 path may run.
    pub(super) fn has_avx512() -> bool {
        std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512vl")
    }

    #[inline(never)]
    #[target_feature(enable = "avx2")]
    pub(super) fn de_8_avx2(f: &Fractal, p: V3<Pack<8>>) -> Pack<8> {
        de_body(f, p)
    }

    #[inline(never)]
    #[target_feature(enable = "avx2")]
    pub(super) fn inside_8_avx2(f: &Fractal, p: V3<Pack<8>>) -> PackMask<8> {
        inside_body(f, p)
    }

    #[inline(never)]
    #[target_feature(enable = "avx512f,avx512vl,avx512dq,avx2")]
    pub(super) fn de_16_avx512(f: &Fractal, p: V3<Pack<16>>) -> Pack<16> {
        de_body(f, p)
    }

    #[inline(never)]
    #[target_feature(enable = "avx512f,avx512vl,fma")]
    pub(super) fn fma_chains_16(rounds: u32) -> f32 {
        use std::arch::x86_64::*;
        let (m, a) = (_mm512_set1_ps(0.999_999), _mm512_set1_ps(1.0e-7));
        let mut acc = [_mm512_set1_ps(1.0); FMA_CHAINS];
        for _ in 0..rounds {
            for c in acc.iter_mut() {
                *c = _mm512_fmadd_ps(*c, m, a);
            }
        }
        acc.iter().map(|&c| _mm512_reduce_add_ps(c)).sum()
    }

    #[inline(never)]
    #[target_feature(enable = "avx2,fma")]
    pub(super) fn fma_chains_8(rounds: u32) -> f32 {
        use std::arch::x86_64::*;
        let (m, a) = (_mm256_set1_ps(0.999_999), _mm256_set1_ps(1.0e-7));
        let mut acc = [_mm256_set1_ps(1.0); FMA_CHAINS];
        for _ in 0..rounds {
            for c in acc.iter_mut() {
                *c = _mm256_fmadd_ps(*c, m, a);
            }
        }
        let mut out = [0.0f32; 8];
        let mut sum = 0.0;
        for c in acc {
            // SAFETY: `out` holds 8 floats, the vector's width.
            unsafe { _mm256_storeu_ps(out.as_mut_ptr(), c) };
            sum += out.iter().sum::<f32>();
        }
        sum
    }

    #[inline(never)]
    #[target_feature(enable = "avx512f,avx512vl,avx512dq,avx2")]
    pub(super) fn inside_16_avx512(f: &Fractal, p: V3<Pack<16>>) -> PackMask<16> {
        inside_body(f, p)
    }
}

impl Lanes for Pack<8> {
    #[inline(always)]
    fn fractal_de(f: &Fractal, p: V3<Self>) -> Self {
        #[cfg(target_arch = "x86_64")]
        if x86::has_avx2() {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { x86::de_8_avx2(f, p) };
        }
        de_8(f, p)
    }
    #[inline(always)]
    fn fractal_inside(f: &Fractal, p: V3<Self>) -> PackMask<8> {
        #[cfg(target_arch = "x86_64")]
        if x86::has_avx2() {
            // SAFETY: the CPU has AVX2, checked just above.
            return unsafe { x86::inside_8_avx2(f, p) };
        }
        inside_8(f, p)
    }
}

impl Lanes for Pack<16> {
    #[inline(always)]
    fn fractal_de(f: &Fractal, p: V3<Self>) -> Self {
        #[cfg(target_arch = "x86_64")]
        if x86::has_avx512() {
            // SAFETY: the CPU has AVX-512F and VL, checked just above.
            return unsafe { x86::de_16_avx512(f, p) };
        }
        de_16(f, p)
    }
    #[inline(always)]
    fn fractal_inside(f: &Fractal, p: V3<Self>) -> PackMask<16> {
        #[cfg(target_arch = "x86_64")]
        if x86::has_avx512() {
            // SAFETY: the CPU has AVX-512F and VL, checked just above.
            return unsafe { x86::inside_16_avx512(f, p) };
        }
        inside_16(f, p)
    }
}

/// Independent multiply-add chains of [`fma_peak_probe`]: enough to cover the latency of
/// two FMA units (4 cycles × 2 per cycle).
const FMA_CHAINS: usize = 12;

/// The machine's fused-multiply-add peak, for judging kernels against it: runs `rounds` ×
/// 12 independent fused multiply-adds on the widest packet this CPU has (16 lanes with
/// AVX-512, 8 with AVX2 + FMA, else 4) and returns a value that depends on every one (so
/// none is optimised away) and the lanes per packet. Each lane's FMA is 2 floating-point
/// operations.
pub fn fma_peak_probe(rounds: u32) -> (f32, usize) {
    #[cfg(target_arch = "x86_64")]
    {
        if x86::has_avx512() {
            // SAFETY: the CPU has AVX-512F and VL, checked just above.
            return (unsafe { x86::fma_chains_16(rounds) }, 16);
        }
        if x86::has_avx2() && std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU has AVX2 and FMA, checked just above.
            return (unsafe { x86::fma_chains_8(rounds) }, 8);
        }
    }
    (fma_chains::<4>(rounds), 4)
}

#[inline(always)]
fn fma_chains<const N: usize>(rounds: u32) -> f32 {
    let mut acc = [[1.0f32; N]; FMA_CHAINS];
    let m = [0.999_999f32; N];
    let a = [1.0e-7f32; N];
    for _ in 0..rounds {
        for chain in acc.iter_mut() {
            for k in 0..N {
                chain[k] = chain[k].mul_add(m[k], a[k]);
            }
        }
    }
    acc.iter().flatten().sum()
}
