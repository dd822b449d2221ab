//! Choosing the packet width at run time: 16 lanes where the CPU has AVX-512, 8 with AVX2
//! and FMA (two packets in flight in both), 4 otherwise (SSE2 on every x86-64, NEON on
//! every AArch64), or the scalar path on request.
//! Every width runs the same kernel source and gives the same bits; the rows themselves are
//! `marcher_core::simd::render_band`.

use marcher_core::simd::{Width, render_band as core_band};
use marcher_core::{Kernel, PixelValue};

/// How many lanes the engine traces at once.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LaneWidth {
    /// The widest the CPU runs natively.
    #[default]
    Auto,
    /// One ray at a time (the scalar reference).
    Scalar,
    /// Packets of 4.
    X4,
    /// Packets of 8 (AVX2 registers when present, two in flight).
    X8,
    /// Packets of 16 (AVX-512 registers when present, two in flight).
    X16,
}

impl LaneWidth {
    /// The width `Auto` picks on this CPU.
    pub fn detect() -> LaneWidth {
        match Width::detect() {
            Width::Scalar => LaneWidth::Scalar,
            Width::X4 => LaneWidth::X4,
            Width::X8 => LaneWidth::X8,
            Width::X16 => LaneWidth::X16,
        }
    }

    /// The engine's width for this choice.
    pub fn width(self) -> Width {
        match self {
            LaneWidth::Auto => Width::detect(),
            LaneWidth::Scalar => Width::Scalar,
            LaneWidth::X4 => Width::X4,
            LaneWidth::X8 => Width::X8,
            LaneWidth::X16 => Width::X16,
        }
    }

    /// LaneWidth per packet (1 for the scalar path); 8 and 16 run two packets at a time.
    pub fn count(self) -> usize {
        self.width().count()
    }
}

/// Renders pixels `xs` of the rows of `band` with `lanes`, handing each pixel to `set` with
/// its column from `xs.0` and its row in the band; once `stop` is set it ends at the next
/// tile or sample.
pub(crate) fn render_band(
    kernel: &Kernel,
    y0: u32,
    rows: u32,
    xs: (u32, u32),
    lanes: LaneWidth,
    stop: Option<&std::sync::atomic::AtomicBool>,
    set: &mut dyn FnMut(usize, usize, &[PixelValue]),
) {
    core_band(kernel, y0, rows, xs, lanes.width(), stop, set)
}

/// Rows rendered together with `lanes` on this CPU.
pub(crate) fn band_rows(lanes: LaneWidth) -> u32 {
    marcher_core::simd::band_rows(lanes.width())
}
