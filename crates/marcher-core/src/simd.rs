//! The band layer: the engine's widths, and the dispatch that runs each where the CPU has
//! what it needs.
//!
//! [`render_band`] and [`de_batch`] pick the width and instruction set at run time, over
//! the lane types of the lanes layer (`packet`) and the pixel kernel (`pixel`): on x86-64
//! each width runs in an entry point compiled for its instructions (`x86`), reached with
//! the CPU token that detection gives ([`cpu`](crate::packet::cpu)). Every width gives the
//! same bits.

use crate::Fractal;
use crate::packet::Pack;
#[cfg(target_arch = "x86_64")]
use crate::packet::cpu::{self, Avx2, Avx512, Fma};
use crate::pixel::{Kernel, PixelValue, Tile, stopped};
use crate::scene::Precision;
use core::sync::atomic::AtomicBool;

mod tiles;
#[cfg(target_arch = "x86_64")]
mod x86;

#[cfg(not(target_arch = "x86_64"))]
use tiles::render_tiles;
use tiles::{BandTiles, FMA_CHAINS, batch};

/// The engine's packet width. Every width gives the same bits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Width {
    /// One ray at a time: the scalar reference.
    Scalar,
    /// Packets of 4 (SSE or NEON registers).
    X4,
    /// Packets of 8: AVX2 registers, two in flight (16 rays), where the CPU has AVX2 and
    /// FMA.
    X8,
    /// Packets of 16: AVX-512 registers, two in flight (32 rays), where the CPU has
    /// AVX-512.
    X16,
}

impl Width {
    /// The widest this CPU runs in single registers.
    pub fn detect() -> Width {
        #[cfg(target_arch = "x86_64")]
        {
            if cpu::has_avx512() {
                return Width::X16;
            }
            if cpu::has_avx2() {
                return Width::X8;
            }
        }
        Width::X4
    }

    /// Lanes per packet (1 for the scalar path); packets may run two at a time.
    pub fn count(self) -> usize {
        match self {
            Width::Scalar => 1,
            Width::X4 => 4,
            Width::X8 => 8,
            Width::X16 => 16,
        }
    }
}

/// The lane grid a packet covers, (columns, rows), for `width` on this CPU: packets of
/// square-ish tiles, whose rays stay together longer than a row's. On x86-64 the register
/// widths run two packets in flight (see [`X2`](crate::packet::X2)): 8×4 tiles with
/// AVX-512, 4×4 with AVX2.
fn shape(width: Width) -> (u32, u32) {
    #[cfg(target_arch = "x86_64")]
    match width {
        Width::X8 if cpu::has_avx2() => return (4, 4),
        Width::X16 if cpu::has_avx512() => return (8, 4),
        _ => {}
    }
    match width {
        Width::Scalar => (1, 1),
        Width::X4 => (2, 2),
        Width::X8 => (4, 2),
        Width::X16 => (4, 4),
    }
}

/// Rows of pixels [`render_band`] renders together for `width` on this CPU.
pub fn band_rows(width: Width) -> u32 {
    shape(width).1
}

/// Renders pixels `x0..x1` of rows `y0..y0 + rows` (at most [`band_rows`]) a tile at a
/// time, handing each run of a tile row's pixels to `set` as (column of the first from
/// `x0`, row from `y0`, values). Each
/// width runs in a function compiled for the instructions it needs where the CPU has them
/// (on x86-64: FMA, AVX2 + FMA, AVX-512; without FMA, one pixel at a time), else portably. `precision = "f64"` scenes run in
/// pairs of f64 register packets (8 lanes each with AVX-512, 4 with AVX2) where the CPU
/// and `width` allow, else one f64 ray at a time. Every pixel is the same whatever the
/// band or tile it was traced in.
pub fn render_band(
    kernel: &Kernel,
    y0: u32,
    rows: u32,
    xs: (u32, u32),
    width: Width,
    stop: Option<&AtomicBool>,
    set: &mut dyn FnMut(usize, usize, &[PixelValue]),
) {
    let (cols, most) = shape(width);
    assert!(rows >= 1 && rows <= most, "{rows} rows in a band of {most}");
    if kernel.precision() == Precision::F64 {
        // f64 packets hold half the lanes of f32 ones: tiles of the same height, half as
        // wide.
        #[cfg(target_arch = "x86_64")]
        {
            let band = BandTiles {
                y0,
                rows,
                xs,
                cols: cols / 2,
                stop,
            };
            let wide = matches!(width, Width::X16);
            if let Some(cpu) = Avx512::detect().filter(|_| wide) {
                return x86::band_f64_16(cpu, kernel, band, set);
            }
            // With AVX2 alone, 16 lanes run as the 8-lane pairs (2×4 tiles either way).
            let paired = matches!(width, Width::X8 | Width::X16);
            if let Some(cpu) = Avx2::detect().filter(|_| paired) {
                return x86::band_f64_8(cpu, kernel, band, set);
            }
        }
        return by_pixel::<f64>(kernel, y0, rows, xs, stop, set);
    }
    let band = BandTiles {
        y0,
        rows,
        xs,
        cols,
        stop,
    };
    #[cfg(target_arch = "x86_64")]
    {
        match (width, Avx2::detect(), Avx512::detect()) {
            (Width::X8, Some(cpu), _) => return x86::band_8(cpu, kernel, band, set),
            (Width::X16, _, Some(cpu)) => return x86::band_16(cpu, kernel, band, set),
            _ => {}
        }
        // The scalar reference and the portable packets, with fused multiply-adds; the path
        // tracer one pixel at a time there.
        if let Some(cpu) = Fma::detect() {
            if kernel.is_path() {
                return x86::paths_by_pixel_fma(cpu, kernel, band, set);
            }
            return match width {
                Width::Scalar => x86::band_scalar_fma(cpu, kernel, band, set),
                Width::X4 => x86::band_4_fma(cpu, kernel, band, set),
                Width::X8 => x86::band_8_fma(cpu, kernel, band, set),
                Width::X16 => x86::band_16_fma(cpu, kernel, band, set),
            };
        }
    }
    portable(kernel, width, band, set)
}

/// A band where the CPU has no entry point of its own. On x86-64 that is a CPU without FMA
/// (from before 2013), where each fused multiply-add is a library call that packets do not
/// hide: every width one pixel at a time by the scalar path, whose bits every width has
/// (the portable packets, instantiated for these CPUs alone, took almost half the crate's
/// build).
#[cfg(target_arch = "x86_64")]
fn portable(
    kernel: &Kernel,
    _: Width,
    band: BandTiles,
    set: &mut dyn FnMut(usize, usize, &[PixelValue]),
) {
    by_pixel::<f32>(kernel, band.y0, band.rows, band.xs, band.stop, set)
}

/// A band in the portable packets, where the CPU has no entry point of its own.
#[cfg(not(target_arch = "x86_64"))]
fn portable(
    kernel: &Kernel,
    width: Width,
    band: BandTiles,
    set: &mut dyn FnMut(usize, usize, &[PixelValue]),
) {
    match (width, kernel.is_path()) {
        (Width::Scalar, false) => render_tiles::<f32, false>(kernel, band, set),
        (Width::X4, false) => render_tiles::<Pack<4>, false>(kernel, band, set),
        (Width::X8, false) => render_tiles::<Pack<8>, false>(kernel, band, set),
        (Width::X16, false) => render_tiles::<Pack<16>, false>(kernel, band, set),
        (Width::X4, true) => render_paths::<Pack<4>>(kernel, band, set),
        (_, true) => paths_by_pixel(kernel, band, set),
    }
}

/// The path tracer's tiles, in a function of their own (see `Kernel::pixels`).
#[cfg(not(target_arch = "x86_64"))]
#[inline(never)]
fn render_paths<T: crate::packet::Lanes>(
    kernel: &Kernel,
    band: BandTiles,
    set: &mut dyn FnMut(usize, usize, &[PixelValue]),
) {
    render_tiles::<T, true>(kernel, band, set)
}

/// The path tracer one pixel at a time, for the widths that have no packets of paths of
/// their own (the portable 8 and 16 lanes, and on x86-64 every width below the register
/// ones: the path tracer in each of those lane types added minutes to the crate's build,
/// for the same bits).
#[cfg(not(target_arch = "x86_64"))]
#[inline(never)]
fn paths_by_pixel(
    kernel: &Kernel,
    band: BandTiles,
    set: &mut dyn FnMut(usize, usize, &[PixelValue]),
) {
    paths_one_by_one(kernel, band, set)
}

/// [`paths_by_pixel`]'s body, for the entry points with target features to inline.
#[inline(always)]
fn paths_one_by_one(
    kernel: &Kernel,
    band: BandTiles,
    set: &mut dyn FnMut(usize, usize, &[PixelValue]),
) {
    let BandTiles {
        y0,
        rows,
        xs: (x0, x1),
        stop,
        ..
    } = band;
    let mut value = [PixelValue::default()];
    for r in 0..rows {
        for x in x0..x1 {
            if stopped(stop) {
                return;
            }
            kernel.path_tile::<f32>(Tile::single(x, y0 + r), &mut value, stop);
            set((x - x0) as usize, r as usize, &value);
        }
    }
}

/// A band one ray at a time by `Kernel::pixels` (direct lighting or the path tracer), in
/// `T`: f64, or f32 on x86-64 CPUs without FMA.
fn by_pixel<T: crate::packet::Lanes>(
    kernel: &Kernel,
    y0: u32,
    rows: u32,
    (x0, x1): (u32, u32),
    stop: Option<&AtomicBool>,
    set: &mut dyn FnMut(usize, usize, &[PixelValue]),
) {
    let mut value = [PixelValue::default()];
    for r in 0..rows {
        for x in x0..x1 {
            if stopped(stop) {
                return;
            }
            kernel.pixels::<T>(Tile::single(x, y0 + r), &mut value, stop);
            set((x - x0) as usize, r as usize, &value);
        }
    }
}

/// The fractal's distance estimate at every point of `points` into `out` (the same
/// length), `width` points at a time: the engine's own evaluation, for measuring it and for
/// callers who sample the field.
///
/// # Panics
/// If `out` and `points` differ in length.
pub fn de_batch(f: &Fractal, points: &[[f32; 3]], out: &mut [f32], width: Width) {
    assert_eq!(points.len(), out.len(), "one output per point");
    #[cfg(target_arch = "x86_64")]
    {
        match (width, Avx2::detect(), Avx512::detect()) {
            (Width::X8, Some(cpu), _) => return x86::batch_8(cpu, f, points, out),
            (Width::X16, _, Some(cpu)) => return x86::batch_16(cpu, f, points, out),
            _ => {}
        }
    }
    match width {
        Width::Scalar => batch::<f32>(f, points, out),
        Width::X4 => batch::<Pack<4>>(f, points, out),
        Width::X8 => batch::<Pack<8>>(f, points, out),
        Width::X16 => batch::<Pack<16>>(f, points, out),
    }
}

/// The machine's fused-multiply-add peak, for judging kernels against it: runs `rounds` ×
/// 12 independent fused multiply-adds on the widest packet this CPU has (16 lanes with
/// AVX-512, 8 with AVX2 + FMA, else 4) and returns a value that depends on every one (so
/// none is optimised away) and the lanes per packet. Each lane's FMA is 2 floating-point
/// operations.
pub fn fma_peak_probe(rounds: u32) -> (f32, usize) {
    #[cfg(target_arch = "x86_64")]
    {
        if let Some(cpu) = Avx512::detect() {
            return (x86::fma_chains_16(cpu, rounds), 16);
        }
        if let Some(cpu) = Avx2::detect() {
            return (x86::fma_chains_8(cpu, rounds), 8);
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
}
