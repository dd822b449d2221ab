//! The SIMD engine's lane types and its dispatch.
//!
//! [`Pack<N>`] is the portable packet: a fixed-size array whose every operation is a lane
//! loop, which the compiler turns into vector instructions of whatever width the enclosing
//! function is compiled for. On x86-64 the engine runs register packets instead (`avx`:
//! one AVX-512 or AVX2 register per packet, intrinsics), two in flight ([`X2`]).
//! [`render_band`] and [`de_batch`] pick the width and instruction set at run time.
//! Multiply-adds are fused in every lane as in the scalar `f32` path ([`Real::mul_add`]),
//! so each lane rounds exactly as the scalar path does: every packet type and the scalar
//! reference give the same bits.

use crate::Fractal;
use crate::lane::{Mask, Real, V3, ln_f32};
use crate::pixel::{Kernel, PixelValue, Tile};
use crate::scene::Precision;
use core::ops::{Add, AddAssign, BitAnd, BitOr, Div, Mul, MulAssign, Neg, Not, Sub, SubAssign};
use core::sync::atomic::AtomicBool;

/// The widest packet any path uses.
pub const MAX_LANES: usize = 32;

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
    const LANES: usize = N;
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
    fn store(self, out: &mut [f32]) {
        out[..N].copy_from_slice(&self.0);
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
        Pack(lanewise!(N, |k| if self.0[k] < o.0[k] {
            self.0[k]
        } else {
            o.0[k]
        }))
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        Pack(lanewise!(N, |k| if self.0[k] > o.0[k] {
            self.0[k]
        } else {
            o.0[k]
        }))
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        Pack(lanewise!(N, |k| self.0[k].mul_add(a.0[k], b.0[k])))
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

    /// Says on the test's output which register packets `test` could not check on this CPU
    /// (it checks the others), so that a pass on a CPU without them is not read as theirs.
    pub(super) fn report_skips(test: &str) {
        #[cfg(target_arch = "x86_64")]
        {
            if !x86::has_avx512() {
                eprintln!(
                    "{test}: skipped the AVX-512 packets: this CPU lacks AVX-512 F, VL or DQ"
                );
            }
            if !x86::has_avx2() {
                eprintln!("{test}: skipped the AVX2 packets: this CPU lacks AVX2 or FMA");
            }
            if !x86::has_fma() {
                eprintln!("{test}: the FMA entry points ran as the portable code: no FMA here");
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        eprintln!("{test}: skipped the AVX2 and AVX-512 packets: not an x86-64 CPU");
    }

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
        report_skips("packets_and_scalars_agree_to_the_bit_for_every_formula");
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
                // The portable packets' entry point (with FMA where the CPU has it).
                let entry = <Pack<16> as Lanes>::fractal_de(&f, p);
                assert_eq!(
                    entry.0.map(f32::to_bits),
                    packed.0.map(f32::to_bits),
                    "{}",
                    info.tag
                );
                #[cfg(target_arch = "x86_64")]
                let registers = (
                    avx::tests::de16(&f, core::array::from_fn(at)),
                    avx::tests::de8(&f, core::array::from_fn(at)),
                );
                // The engine's pairs of packets: 32 points, the second 16 new ones.
                #[cfg(target_arch = "x86_64")]
                for (d, is_in, n) in [
                    avx::tests::de_x2::<32>(&f, at).map(|(d, m)| (d.to_vec(), m.to_vec(), 32)),
                    avx::tests::de_x2::<16>(&f, at).map(|(d, m)| (d.to_vec(), m.to_vec(), 16)),
                ]
                .into_iter()
                .flatten()
                {
                    for k in 0..n {
                        let q = V3::<f32>::new(at(k)[0], at(k)[1], at(k)[2]);
                        let tag = info.tag;
                        assert_eq!(
                            d[k].to_bits(),
                            f.de(q, &mut ()).to_bits(),
                            "{tag} ×{n} at {q:?}"
                        );
                        assert_eq!(is_in[k], f.inside(q), "{tag} ×{n} inside at {q:?}");
                    }
                }
                for k in 0..16 {
                    let q = V3::<f32>::new(at(k)[0], at(k)[1], at(k)[2]);
                    let (d, is_in) = (f.de(q, &mut ()), f.inside(q));
                    let tag = info.tag;
                    assert_eq!(packed.0[k].to_bits(), d.to_bits(), "{tag} at {q:?}");
                    assert_eq!(inside.lane(k), is_in, "{tag} inside at {q:?}");
                    let lanes = <f32 as Lanes>::fractal_de(&f, q);
                    assert_eq!(lanes.to_bits(), d.to_bits(), "{tag} (FMA entry) at {q:?}");
                    #[cfg(target_arch = "x86_64")]
                    {
                        if let Some((d16, in16)) = registers.0 {
                            assert_eq!(d16[k].to_bits(), d.to_bits(), "{tag} AVX-512 at {q:?}");
                            assert_eq!(in16[k], is_in, "{tag} AVX-512 inside at {q:?}");
                        }
                        if let Some((d8, in8)) = registers.1.filter(|_| k < 8) {
                            assert_eq!(d8[k].to_bits(), d.to_bits(), "{tag} AVX2 at {q:?}");
                            assert_eq!(in8[k], is_in, "{tag} AVX2 inside at {q:?}");
                        }
                    }
                }
            }
        }
    }

    /// Every formula's DE in f64 register packets equals the scalar f64 DE lane by lane, bit
    /// for bit, as does the inside test.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn f64_packets_and_f64_scalars_agree_to_the_bit_for_every_formula() {
        report_skips("f64_packets_and_f64_scalars_agree_to_the_bit_for_every_formula");
        let mut checked = 0;
        for info in crate::FORMULAS {
            let f = Fractal::from_tag(info.tag).unwrap();
            for base in 0..64 {
                let at = |k: usize| {
                    let h = crate::sample::Hash::new(base, k as u32);
                    // Points in f64 that no f32 holds: a unit of f32 noise, then f64 detail.
                    [0, 1, 2].map(|c| {
                        let u = 4.0 * h.unit(c) as f64 - 2.0;
                        u + 1e-9 * h.unit(c + 3) as f64
                    })
                };
                for (n, got) in [
                    (16, avx::tests::de_f64_x2::<16>(&f, at)),
                    (8, avx::tests::de_f64_x2::<8>(&f, at)),
                ] {
                    let Some((d, is_in)) = got else { continue };
                    for k in 0..n {
                        let q = V3::<f64>::new(at(k)[0], at(k)[1], at(k)[2]);
                        let tag = info.tag;
                        let want = <f64 as Lanes>::fractal_de(&f, q);
                        assert_eq!(d[k].to_bits(), want.to_bits(), "{tag} f64 ×{n} at {q:?}");
                        let inside = <f64 as Lanes>::fractal_inside(&f, q);
                        assert_eq!(is_in[k], inside, "{tag} f64 ×{n} inside at {q:?}");
                        checked += 1;
                    }
                }
            }
        }
        if x86::has_avx2() {
            assert!(checked > 0);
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
/// instruction set: the formulas are inlined into one function per lane type (with FMA,
/// AVX2 or AVX-512 enabled when the CPU has them), which the kernel calls, rather than into
/// every call site — that keeps the build fast and the code small.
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
baseline_lanes!(f64, de_f64, inside_f64);

/// Double precision, one ray at a time (`precision = "f64"` at the scalar and 4-lane
/// widths, or without AVX2): f64 multiply-adds are not fused, so no entry point needs FMA.
impl Lanes for f64 {
    #[inline(always)]
    fn fractal_de(f: &Fractal, p: V3<Self>) -> Self {
        de_f64(f, p)
    }
    #[inline(always)]
    fn fractal_inside(f: &Fractal, p: V3<Self>) -> bool {
        inside_f64(f, p)
    }
}

/// Lane types whose evaluation has an FMA entry point on x86-64 (the scalar reference and
/// the 4-lane packets, which run on every CPU): used there when the CPU has FMA.
macro_rules! fma_dispatched_lanes {
    ($t:ty, $de:ident, $inside:ident, $de_fma:ident, $inside_fma:ident) => {
        impl Lanes for $t {
            #[inline(always)]
            fn fractal_de(f: &Fractal, p: V3<Self>) -> Self {
                #[cfg(target_arch = "x86_64")]
                if x86::has_fma() {
                    // SAFETY: the CPU has FMA, checked just above.
                    return unsafe { x86::$de_fma(f, p) };
                }
                $de(f, p)
            }
            #[inline(always)]
            fn fractal_inside(f: &Fractal, p: V3<Self>) -> <Self as Real>::Mask {
                #[cfg(target_arch = "x86_64")]
                if x86::has_fma() {
                    // SAFETY: the CPU has FMA, checked just above.
                    return unsafe { x86::$inside_fma(f, p) };
                }
                $inside(f, p)
            }
        }
    };
}

fma_dispatched_lanes!(f32, de_f32, inside_f32, de_f32_fma, inside_f32_fma);
fma_dispatched_lanes!(Pack<4>, de_4, inside_4, de_4_fma, inside_4_fma);
// The portable 8- and 16-lane packets: what runs where the CPU lacks AVX2 or AVX-512 (the
// x86-64 engine uses its register packets, `avx`, where it has them).
fma_dispatched_lanes!(Pack<8>, de_8, inside_8, de_8_fma, inside_8_fma);
fma_dispatched_lanes!(Pack<16>, de_16, inside_16, de_16_fma, inside_16_fma);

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
            if x86::has_avx512() {
                return Width::X16;
            }
            if x86::has_avx2() {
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
/// widths run two packets in flight (see [`X2`]): 8×4 tiles with AVX-512, 4×4 with AVX2.
fn shape(width: Width) -> (u32, u32) {
    #[cfg(target_arch = "x86_64")]
    match width {
        Width::X8 if x86::has_avx2() => return (4, 4),
        Width::X16 if x86::has_avx512() => return (8, 4),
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
/// (on x86-64: FMA, AVX2 + FMA, AVX-512), else portably. `precision = "f64"` scenes run in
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
        match width {
            // SAFETY (both): the CPU has what the entry point is compiled for, checked in
            // the guard.
            Width::X16 if x86::has_avx512() => {
                let band = BandTiles {
                    y0,
                    rows,
                    xs,
                    cols: cols / 2,
                    stop,
                };
                return unsafe { avx::band_f64_16(kernel, band, set) };
            }
            // With AVX2 alone, 16 lanes run as the 8-lane pairs (2×4 tiles either way).
            Width::X8 | Width::X16 if x86::has_avx2() => {
                let band = BandTiles {
                    y0,
                    rows,
                    xs,
                    cols: cols / 2,
                    stop,
                };
                return unsafe { avx::band_f64_8(kernel, band, set) };
            }
            _ => {}
        }
        return render_f64(kernel, y0, rows, xs, stop, set);
    }
    let band = BandTiles {
        y0,
        rows,
        xs,
        cols,
        stop,
    };
    #[cfg(target_arch = "x86_64")]
    match width {
        // SAFETY (all four): the CPU has what the entry point is compiled for, checked in
        // the guard.
        Width::Scalar if x86::has_fma() => {
            return unsafe { x86::band_scalar_fma(kernel, band, set) };
        }
        Width::X4 if x86::has_fma() => return unsafe { x86::band_4_fma(kernel, band, set) },
        Width::X8 if x86::has_avx2() => return unsafe { avx::band_8(kernel, band, set) },
        Width::X16 if x86::has_avx512() => return unsafe { avx::band_16(kernel, band, set) },
        // SAFETY (both): as above; the portable packets with fused multiply-adds.
        Width::X8 if x86::has_fma() => return unsafe { x86::band_8_fma(kernel, band, set) },
        Width::X16 if x86::has_fma() => return unsafe { x86::band_16_fma(kernel, band, set) },
        _ => {}
    }
    match width {
        Width::Scalar => render_tiles::<f32>(kernel, band, set),
        Width::X4 => render_tiles::<Pack<4>>(kernel, band, set),
        Width::X8 => render_tiles::<Pack<8>>(kernel, band, set),
        Width::X16 => render_tiles::<Pack<16>>(kernel, band, set),
    }
}

/// A band in double precision, one ray at a time.
fn render_f64(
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
            kernel.pixels::<f64>(Tile::single(x, y0 + r), &mut value, stop);
            set((x - x0) as usize, r as usize, &value);
        }
    }
}

/// Rows `y0..y0 + rows`, pixels `xs`, in tiles `cols` wide; `stop`, once set, ends the
/// band at the next tile or sample (its pixels are then incomplete).
#[derive(Clone, Copy, Debug)]
struct BandTiles<'a> {
    y0: u32,
    rows: u32,
    xs: (u32, u32),
    cols: u32,
    stop: Option<&'a AtomicBool>,
}

/// Whether `stop` is set.
#[inline(always)]
pub(crate) fn stopped(stop: Option<&AtomicBool>) -> bool {
    stop.is_some_and(|s| s.load(std::sync::atomic::Ordering::Relaxed))
}

#[inline(always)]
fn render_tiles<T: Lanes>(
    kernel: &Kernel,
    band: BandTiles,
    set: &mut dyn FnMut(usize, usize, &[PixelValue]),
) {
    let BandTiles {
        y0,
        rows,
        xs: (x0, x1),
        cols,
        stop,
    } = band;
    let mut values = [PixelValue::default(); MAX_LANES];
    let mut x = x0;
    while x < x1 && !stopped(stop) {
        let w = (x1 - x).min(cols);
        let tile = Tile {
            x0: x,
            y0,
            cols,
            w,
            h: rows,
        };
        let out = &mut values[..(w * rows) as usize];
        kernel.pixels::<T>(tile, out, stop);
        for (r, line) in out.chunks_exact(w as usize).enumerate() {
            set((x - x0) as usize, r, line);
        }
        x += cols;
    }
}

/// Points to evaluate the distance estimate at, as (x, y, z).
type DeSource = [[f32; 3]];

/// The fractal's distance estimate at every point of `points` into `out` (the same
/// length), `width` points at a time: the engine's own evaluation, for measuring it and for
/// callers who sample the field.
///
/// # Panics
/// If `out` and `points` differ in length.
pub fn de_batch(f: &Fractal, points: &[[f32; 3]], out: &mut [f32], width: Width) {
    assert_eq!(points.len(), out.len(), "one output per point");
    #[cfg(target_arch = "x86_64")]
    match width {
        // SAFETY (both): the CPU has what the entry point is compiled for, checked in the
        // guard.
        Width::X16 if x86::has_avx512() => return unsafe { avx::de_batch(f, points, out, width) },
        Width::X8 if x86::has_avx2() => return unsafe { avx::de_batch(f, points, out, width) },
        _ => {}
    }
    match width {
        Width::Scalar => batch::<f32>(f, points, out),
        Width::X4 => batch::<Pack<4>>(f, points, out),
        Width::X8 => batch::<Pack<8>>(f, points, out),
        Width::X16 => batch::<Pack<16>>(f, points, out),
    }
}

#[inline(always)]
fn batch<T: Lanes>(f: &Fractal, points: &DeSource, out: &mut [f32]) {
    for (pts, out) in points.chunks(T::LANES).zip(out.chunks_mut(T::LANES)) {
        // Lanes past the end repeat the last point; their results are dropped.
        let at = |k: usize, c: usize| pts[k.min(pts.len() - 1)][c];
        let p = V3::new(
            T::from_lanes(|k| at(k, 0)),
            T::from_lanes(|k| at(k, 1)),
            T::from_lanes(|k| at(k, 2)),
        );
        let d = T::fractal_de(f, p);
        for (k, o) in out.iter_mut().enumerate() {
            *o = d.lane(k);
        }
    }
}

#[cfg(target_arch = "x86_64")]
mod avx;

/// What the x86-64 entry points need of the CPU, and the ones without packet registers.
#[cfg(target_arch = "x86_64")]
pub mod x86 {
    use super::*;

    /// Whether fused multiply-add instructions may run (checked once, then a relaxed load).
    /// Without them the fused multiply-adds are C library calls: the same bits, slowly.
    pub fn has_fma() -> bool {
        std::arch::is_x86_feature_detected!("fma")
    }

    /// Whether the 8-lane registers may run: AVX2 with FMA.
    pub fn has_avx2() -> bool {
        std::arch::is_x86_feature_detected!("avx2") && has_fma()
    }

    /// Whether the 16-lane registers may run: AVX-512 F, VL and DQ, with AVX2 and FMA.
    pub fn has_avx512() -> bool {
        std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512vl")
            && std::arch::is_x86_feature_detected!("avx512dq")
            && has_avx2()
    }

    macro_rules! fma_lanes {
        ($t:ty, $de:ident, $inside:ident) => {
            #[inline(never)]
            #[target_feature(enable = "fma")]
            pub(super) fn $de(f: &Fractal, p: V3<$t>) -> $t {
                de_body(f, p)
            }
            #[inline(never)]
            #[target_feature(enable = "fma")]
            pub(super) fn $inside(f: &Fractal, p: V3<$t>) -> <$t as Real>::Mask {
                inside_body(f, p)
            }
        };
    }

    fma_lanes!(f32, de_f32_fma, inside_f32_fma);
    fma_lanes!(Pack<4>, de_4_fma, inside_4_fma);
    fma_lanes!(Pack<8>, de_8_fma, inside_8_fma);
    fma_lanes!(Pack<16>, de_16_fma, inside_16_fma);

    macro_rules! fma_band {
        ($name:ident, $t:ty) => {
            /// # Safety
            /// The CPU must have FMA.
            #[target_feature(enable = "fma")]
            pub(super) unsafe fn $name(
                kernel: &Kernel,
                band: BandTiles,
                set: &mut dyn FnMut(usize, usize, &[PixelValue]),
            ) {
                render_tiles::<$t>(kernel, band, set)
            }
        };
    }

    fma_band!(band_scalar_fma, f32);
    fma_band!(band_4_fma, Pack<4>);
    fma_band!(band_8_fma, Pack<8>);
    fma_band!(band_16_fma, Pack<16>);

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
        if x86::has_avx2() {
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

/// Two packets evaluated side by side: every operation is two independent instructions,
/// so the processor overlaps their latencies (a distance estimate is one long dependency
/// chain per packet). Its mask is the two masks; a loop ends when both halves are done.
#[derive(Clone, Copy, Debug)]
pub struct X2<P>(pub P, pub P);

/// The mask of [`X2`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct X2Mask<M>(pub M, pub M);

impl<M: Mask> BitAnd for X2Mask<M> {
    type Output = Self;
    #[inline(always)]
    fn bitand(self, o: Self) -> Self {
        X2Mask(self.0 & o.0, self.1 & o.1)
    }
}

impl<M: Mask> BitOr for X2Mask<M> {
    type Output = Self;
    #[inline(always)]
    fn bitor(self, o: Self) -> Self {
        X2Mask(self.0 | o.0, self.1 | o.1)
    }
}

impl<M: Mask> Not for X2Mask<M> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        X2Mask(!self.0, !self.1)
    }
}

/// Which half lane `k` lies in, and its index there, for halves of `lanes` lanes.
#[inline(always)]
fn half(k: usize, lanes: usize) -> (bool, usize) {
    if k < lanes {
        (false, k)
    } else {
        (true, k - lanes)
    }
}

macro_rules! x2_binary {
    ($tr:ident, $f:ident, $atr:ident, $af:ident) => {
        impl<P: Real> $tr for X2<P> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                X2(self.0.$f(o.0), self.1.$f(o.1))
            }
        }
        impl<P: Real> $atr for X2<P> {
            #[inline(always)]
            fn $af(&mut self, o: Self) {
                *self = (*self).$f(o);
            }
        }
    };
}

x2_binary!(Add, add, AddAssign, add_assign);
x2_binary!(Sub, sub, SubAssign, sub_assign);
x2_binary!(Mul, mul, MulAssign, mul_assign);

impl<P: Real> Div for X2<P> {
    type Output = Self;
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        X2(self.0 / o.0, self.1 / o.1)
    }
}

impl<P: Real> Neg for X2<P> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        X2(-self.0, -self.1)
    }
}

impl<M: Mask> Mask for X2Mask<M> {
    const LANES: usize = 2 * M::LANES;
    #[inline(always)]
    fn splat(value: bool) -> Self {
        X2Mask(M::splat(value), M::splat(value))
    }
    #[inline(always)]
    fn any(self) -> bool {
        (self.0 | self.1).any()
    }
    #[inline(always)]
    fn all(self) -> bool {
        (self.0 & self.1).all()
    }
    #[inline(always)]
    fn lane(self, k: usize) -> bool {
        match half(k, M::LANES) {
            (false, k) => self.0.lane(k),
            (true, k) => self.1.lane(k),
        }
    }
}

impl<P: Real> Real for X2<P>
where
    P::Mask: Send + Sync + core::fmt::Debug,
{
    type Mask = X2Mask<P::Mask>;
    const LANES: usize = 2 * P::LANES;
    const F64: bool = P::F64;

    #[inline(always)]
    fn splat(v: f32) -> Self {
        X2(P::splat(v), P::splat(v))
    }
    #[inline(always)]
    fn from_lanes(mut f: impl FnMut(usize) -> f32) -> Self {
        let a = P::from_lanes(&mut f);
        X2(a, P::from_lanes(|k| f(k + P::LANES)))
    }
    #[inline(always)]
    fn lane(self, k: usize) -> f32 {
        match half(k, P::LANES) {
            (false, k) => self.0.lane(k),
            (true, k) => self.1.lane(k),
        }
    }
    #[inline(always)]
    fn from_lanes_f64(mut f: impl FnMut(usize) -> f64) -> Self {
        let a = P::from_lanes_f64(&mut f);
        X2(a, P::from_lanes_f64(|k| f(k + P::LANES)))
    }
    #[inline(always)]
    fn lane_f64(self, k: usize) -> f64 {
        match half(k, P::LANES) {
            (false, k) => self.0.lane_f64(k),
            (true, k) => self.1.lane_f64(k),
        }
    }
    #[inline(always)]
    fn store(self, out: &mut [f32]) {
        let (a, b) = out.split_at_mut(P::LANES);
        self.0.store(a);
        self.1.store(b);
    }
    #[inline(always)]
    fn splat_f64(v: f64) -> Self {
        X2(P::splat_f64(v), P::splat_f64(v))
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        X2(self.0.sqrt(), self.1.sqrt())
    }
    #[inline(always)]
    fn ln(self) -> Self {
        X2(self.0.ln(), self.1.ln())
    }
    #[inline(always)]
    fn abs(self) -> Self {
        X2(self.0.abs(), self.1.abs())
    }
    #[inline(always)]
    fn floor(self) -> Self {
        X2(self.0.floor(), self.1.floor())
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        X2(self.0.min(o.0), self.1.min(o.1))
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        X2(self.0.max(o.0), self.1.max(o.1))
    }
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        X2(self.0.mul_add(a.0, b.0), self.1.mul_add(a.1, b.1))
    }
    #[inline(always)]
    fn lt(self, o: Self) -> Self::Mask {
        X2Mask(self.0.lt(o.0), self.1.lt(o.1))
    }
    #[inline(always)]
    fn le(self, o: Self) -> Self::Mask {
        X2Mask(self.0.le(o.0), self.1.le(o.1))
    }
    #[inline(always)]
    fn le_where(self, o: Self, m: Self::Mask) -> Self::Mask {
        X2Mask(self.0.le_where(o.0, m.0), self.1.le_where(o.1, m.1))
    }
    #[inline(always)]
    fn select(m: Self::Mask, a: Self, b: Self) -> Self {
        X2(P::select(m.0, a.0, b.0), P::select(m.1, a.1, b.1))
    }
}
