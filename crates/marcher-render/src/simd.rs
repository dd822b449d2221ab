//! Choosing the packet width at run time: 16 lanes where the CPU has AVX-512, 8 with AVX2,
//! 4 otherwise (SSE2 on every x86-64, NEON on every AArch64), or the scalar path on request.
//! Every width runs the same kernel source and gives the same bits.

use marcher_core::simd::{Lanes as LaneType, MAX_LANES, Pack};
use marcher_core::{Kernel, PixelValue};

/// How many lanes the engine traces at once.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Lanes {
    /// The widest the CPU runs natively.
    #[default]
    Auto,
    /// One ray at a time (the scalar reference).
    Scalar,
    /// Packets of 4.
    X4,
    /// Packets of 8 (AVX2 when present).
    X8,
    /// Packets of 16 (AVX-512 when present).
    X16,
}

impl Lanes {
    /// The width `Auto` picks on this CPU.
    pub fn detect() -> Lanes {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512vl")
            {
                return Lanes::X16;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                return Lanes::X8;
            }
        }
        Lanes::X4
    }

    /// Lanes per packet (1 for the scalar path).
    pub fn count(self) -> usize {
        match self {
            Lanes::Auto => Lanes::detect().count(),
            Lanes::Scalar => 1,
            Lanes::X4 => 4,
            Lanes::X8 => 8,
            Lanes::X16 => 16,
        }
    }
}

/// Renders pixels `x0..x1` of row `y` with `lanes`, handing each pixel to `set` with its
/// index from `x0`.
pub(crate) fn render_row(
    kernel: &Kernel,
    y: u32,
    (x0, x1): (u32, u32),
    lanes: Lanes,
    set: &mut dyn FnMut(usize, PixelValue),
) {
    let lanes = if lanes == Lanes::Auto {
        Lanes::detect()
    } else {
        lanes
    };
    match lanes {
        Lanes::Scalar => (x0..x1).for_each(|x| set((x - x0) as usize, kernel.pixel(x, y))),
        Lanes::X4 => row::<4>(kernel, y, (x0, x1), set),
        #[cfg(target_arch = "x86_64")]
        Lanes::X8 if std::arch::is_x86_feature_detected!("avx2") => {
            // SAFETY: the CPU has AVX2, checked just above.
            unsafe { row_avx2(kernel, y, (x0, x1), set) }
        }
        Lanes::X8 => row::<8>(kernel, y, (x0, x1), set),
        #[cfg(target_arch = "x86_64")]
        Lanes::X16
            if std::arch::is_x86_feature_detected!("avx512f")
                && std::arch::is_x86_feature_detected!("avx512vl") =>
        {
            // SAFETY: the CPU has AVX-512F and VL, checked just above.
            unsafe { row_avx512(kernel, y, (x0, x1), set) }
        }
        Lanes::X16 | Lanes::Auto => row::<16>(kernel, y, (x0, x1), set),
    }
}

#[inline(always)]
fn row<const N: usize>(
    kernel: &Kernel,
    y: u32,
    (x0, x1): (u32, u32),
    set: &mut dyn FnMut(usize, PixelValue),
) where
    Pack<N>: LaneType,
{
    const { assert!(N <= MAX_LANES) };
    let mut values = [PixelValue::default(); N];
    let mut x = x0;
    while x < x1 {
        let count = (x1 - x).min(N as u32) as usize;
        kernel.pixels::<Pack<N>>(x, y, &mut values[..count]);
        for (k, v) in values[..count].iter().enumerate() {
            set((x - x0) as usize + k, *v);
        }
        x += N as u32;
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn row_avx2(kernel: &Kernel, y: u32, xs: (u32, u32), set: &mut dyn FnMut(usize, PixelValue)) {
    row::<8>(kernel, y, xs, set)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,avx512dq,avx2")]
fn row_avx512(kernel: &Kernel, y: u32, xs: (u32, u32), set: &mut dyn FnMut(usize, PixelValue)) {
    row::<16>(kernel, y, xs, set)
}
