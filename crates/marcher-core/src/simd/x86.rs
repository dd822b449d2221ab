//! The band layer's x86-64 entry points: each runs its lane type in a function compiled
//! for the instructions the type needs, and takes the CPU token that proves the CPU has
//! them, so calling one is safe.

use super::tiles::{BandTiles, DeSource, FMA_CHAINS, batch, render_tiles};
use crate::Fractal;
use crate::packet::Pack;
use crate::packet::cpu::{Avx2, Avx512, Fma, Registers};
use crate::pixel::{Kernel, PixelValue};
use core::arch::x86_64::*;

/// A band's tiles in lane type `$t`, compiled for `$features`, behind token `$token`, by
/// direct lighting only (the path tracer runs one pixel at a time at these widths).
macro_rules! direct_band_entry {
    ($(#[$doc:meta])* $name:ident, $token:ty, $features:literal, $t:ty) => {
        $(#[$doc])*
        pub(super) fn $name(
            _: $token,
            kernel: &Kernel,
            band: BandTiles,
            set: &mut dyn FnMut(usize, usize, &[PixelValue]),
        ) {
            #[target_feature(enable = $features)]
            fn run(
                kernel: &Kernel,
                band: BandTiles,
                set: &mut dyn FnMut(usize, usize, &[PixelValue]),
            ) {
                render_tiles::<$t, false>(kernel, band, set)
            }
            // SAFETY: the token shows that the CPU has the features.
            unsafe { run(kernel, band, set) }
        }
    };
}

/// The path tracer one pixel at a time with fused multiply-adds, for the widths below the
/// register packets.
pub(super) fn paths_by_pixel_fma(
    _: Fma,
    kernel: &Kernel,
    band: BandTiles,
    set: &mut dyn FnMut(usize, usize, &[PixelValue]),
) {
    #[target_feature(enable = "fma")]
    fn run(kernel: &Kernel, band: BandTiles, set: &mut dyn FnMut(usize, usize, &[PixelValue])) {
        super::paths_one_by_one(kernel, band, set)
    }
    // SAFETY: the token shows that the CPU has FMA.
    unsafe { run(kernel, band, set) }
}

/// A band's tiles in lane type `$t`, compiled for `$features`, behind token `$token`.
macro_rules! band_entry {
    ($(#[$doc:meta])* $name:ident, $token:ty, $features:literal, $t:ty) => {
        $(#[$doc])*
        pub(super) fn $name(
            _: $token,
            kernel: &Kernel,
            band: BandTiles,
            set: &mut dyn FnMut(usize, usize, &[PixelValue]),
        ) {
            #[target_feature(enable = $features)]
            fn run(
                kernel: &Kernel,
                band: BandTiles,
                set: &mut dyn FnMut(usize, usize, &[PixelValue]),
            ) {
                render_tiles::<$t, false>(kernel, band, set)
            }
            // The path tracer in a function of its own (see `Kernel::pixels`).
            #[target_feature(enable = $features)]
            #[inline(never)]
            fn run_paths(
                kernel: &Kernel,
                band: BandTiles,
                set: &mut dyn FnMut(usize, usize, &[PixelValue]),
            ) {
                render_tiles::<$t, true>(kernel, band, set)
            }
            // SAFETY: the token shows that the CPU has the features.
            unsafe {
                if kernel.is_path() {
                    run_paths(kernel, band, set)
                } else {
                    run(kernel, band, set)
                }
            }
        }
    };
}

/// Distance estimates in lane type `$t`, compiled for `$features`, behind token `$token`.
macro_rules! batch_entry {
    ($(#[$doc:meta])* $name:ident, $token:ty, $features:literal, $t:ty) => {
        $(#[$doc])*
        pub(super) fn $name(_: $token, f: &Fractal, src: &DeSource, out: &mut [f32]) {
            #[target_feature(enable = $features)]
            fn run(f: &Fractal, src: &DeSource, out: &mut [f32]) {
                batch::<$t>(f, src, out)
            }
            // SAFETY: the token shows that the CPU has the features.
            unsafe { run(f, src, out) }
        }
    };
}

band_entry!(
    /// A band in 8×4 tiles, two AVX-512 packets in flight.
    band_16, Avx512, "avx512f,avx512vl,avx512dq,avx2,fma", <Avx512 as Registers>::F32Pair
);
band_entry!(
    /// A band in 4×4 tiles, two AVX2 packets in flight.
    band_8, Avx2, "avx2,fma", <Avx2 as Registers>::F32Pair
);
band_entry!(
    /// A band in double precision in 4×4 tiles, two AVX-512 packets of 8 f64 lanes in
    /// flight.
    band_f64_16, Avx512, "avx512f,avx512vl,avx512dq,avx2,fma", <Avx512 as Registers>::F64Pair
);
band_entry!(
    /// A band in double precision in 2×4 tiles, two AVX2 packets of 4 f64 lanes in flight.
    band_f64_8, Avx2, "avx2,fma", <Avx2 as Registers>::F64Pair
);
direct_band_entry!(band_scalar_fma, Fma, "fma", f32);
direct_band_entry!(band_4_fma, Fma, "fma", Pack<4>);
direct_band_entry!(band_8_fma, Fma, "fma", Pack<8>);
direct_band_entry!(band_16_fma, Fma, "fma", Pack<16>);

batch_entry!(
    /// The distance estimates at `src`'s points into `out`, 16 at a time.
    batch_16, Avx512, "avx512f,avx512vl,avx512dq,avx2,fma", <Avx512 as Registers>::F32
);
batch_entry!(
    /// The distance estimates at `src`'s points into `out`, 8 at a time.
    batch_8, Avx2, "avx2,fma", <Avx2 as Registers>::F32
);

/// [`FMA_CHAINS`] chains of `rounds` fused multiply-adds in AVX-512 registers.
pub(super) fn fma_chains_16(_: Avx512, rounds: u32) -> f32 {
    #[inline(never)]
    #[target_feature(enable = "avx512f,avx512vl,fma")]
    fn run(rounds: u32) -> f32 {
        let (m, a) = (_mm512_set1_ps(0.999_999), _mm512_set1_ps(1.0e-7));
        let mut acc = [_mm512_set1_ps(1.0); FMA_CHAINS];
        for _ in 0..rounds {
            for c in acc.iter_mut() {
                *c = _mm512_fmadd_ps(*c, m, a);
            }
        }
        acc.iter().map(|&c| _mm512_reduce_add_ps(c)).sum()
    }
    // SAFETY: the token shows that the CPU has AVX-512 and FMA.
    unsafe { run(rounds) }
}

/// [`FMA_CHAINS`] chains of `rounds` fused multiply-adds in AVX2 registers.
pub(super) fn fma_chains_8(_: Avx2, rounds: u32) -> f32 {
    #[inline(never)]
    #[target_feature(enable = "avx2,fma")]
    fn run(rounds: u32) -> f32 {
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
    // SAFETY: the token shows that the CPU has AVX2 and FMA.
    unsafe { run(rounds) }
}
