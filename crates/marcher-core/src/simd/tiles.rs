//! The band layer's tile loops, which its entry points compile once per lane type: a
//! band's tiles through the pixel kernel, and a batch of distance estimates.

use crate::Fractal;
use crate::lane::V3;
use crate::packet::{Lanes, MAX_LANES};
use crate::pixel::{Kernel, PixelValue, Tile, stopped};
use core::sync::atomic::AtomicBool;

/// Independent multiply-add chains of [`fma_peak_probe`](super::fma_peak_probe): enough to
/// cover the latency of two FMA units (4 cycles × 2 per cycle).
pub(super) const FMA_CHAINS: usize = 12;

/// Rows `y0..y0 + rows`, pixels `xs`, in tiles `cols` wide; `stop`, once set, ends the
/// band at the next tile or sample (its pixels are then incomplete).
#[derive(Clone, Copy, Debug)]
pub(super) struct BandTiles<'a> {
    pub(super) y0: u32,
    pub(super) rows: u32,
    pub(super) xs: (u32, u32),
    pub(super) cols: u32,
    pub(super) stop: Option<&'a AtomicBool>,
}

#[inline(always)]
pub(super) fn render_tiles<T: Lanes, const PATHS: bool>(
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
        if PATHS {
            kernel.path_tile::<T>(tile, out, stop);
        } else {
            kernel.direct_tile::<T>(tile, out, stop);
        }
        for (r, line) in out.chunks_exact(w as usize).enumerate() {
            set((x - x0) as usize, r, line);
        }
        x += cols;
    }
}

/// Points to evaluate the distance estimate at, as (x, y, z).
pub(super) type DeSource = [[f32; 3]];

#[inline(always)]
pub(super) fn batch<T: Lanes>(f: &Fractal, points: &DeSource, out: &mut [f32]) {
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
