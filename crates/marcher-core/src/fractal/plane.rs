//! Shared machinery of the formulas of the complex plane (`mandelbrot2d`, `julia2d`):
//! iterating z ← z² + c with its derivative, and the three colourings.
//!
//! - **binary** (0, the seed's): bounded points red, escaped points black;
//! - **smooth** (1) escape time ν = n + 1 − log₂(ln|zₙ| / ln R), continuous across the
//!   iteration bands, through the cosine palette; bounded points black;
//! - **boundary** (2): the 2D distance estimate ½·|zₙ|·ln|zₙ|/|z′ₙ| (Milnor) measured in
//!   pixels, so the set's boundary is drawn dark on white at any zoom.
//!
//! In 3D these formulas are the set as a thin slab in the plane z = 0, which keeps them
//! within the formula contract (and its tests); `marcher render` shows them on the plane.

use super::{Orbit, all_lanes};
use crate::lane::{Mask, Real, V3};
use crate::palette::cosine_palette;
use crate::quat::{Complex, Quat};
use glam::Vec3;

/// Half-thickness of the slab that stands for the set in 3D.
pub(crate) const SLAB: f32 = 0.01;

/// The end of an orbit, per lane.
pub(crate) struct Escape<T: Real> {
    /// Iterations done.
    pub n: T,
    /// Lanes whose |z| passed the escape radius.
    pub escaped: T::Mask,
    /// |zₙ|.
    pub r: T,
    /// |z′ₙ|.
    pub dr: T,
}

/// Iterates z ← z² + c from `z0`, with z′ ← 2·z·z′ + `dc` from `dz0` (`dc` = 1, `dz0` = 0
/// for the Mandelbrot set's derivative in c; `dc` = 0, `dz0` = 1 for a Julia set's
/// derivative in z₀). Escaped lanes freeze.
#[inline(always)]
pub(crate) fn iterate<T: Real, O: Orbit<T>>(
    z0: Complex<T>,
    c: Complex<T>,
    dz0: Complex<T>,
    dc: f32,
    iterations: u32,
    escape_radius: f32,
    orbit: &mut O,
) -> Escape<T> {
    let (mut z, mut dz) = (z0, dz0);
    let bail2 = T::splat(escape_radius * escape_radius);
    let (two, one, zero) = (T::splat(2.0), T::splat(1.0), T::splat(0.0));
    let dc = Complex::new(T::splat(dc), zero);
    let mut n = zero;
    let mut alive: T::Mask = all_lanes();
    for _ in 0..iterations {
        let dz_next = Complex::new(two, zero) * z * dz + dc;
        let z_next = z * z + c;
        dz = Complex::new(
            T::select(alive, dz_next.re, dz.re),
            T::select(alive, dz_next.im, dz.im),
        );
        z = Complex::new(
            T::select(alive, z_next.re, z.re),
            T::select(alive, z_next.im, z.im),
        );
        n = T::select(alive, n + one, n);
        orbit.visit(Quat::new(z.re, z.im, zero, zero), alive);
        alive = z.norm2().le_where(bail2, alive);
        if !alive.any() {
            break;
        }
    }
    Escape {
        n,
        escaped: !alive,
        r: z.norm2().sqrt(),
        dr: dz.norm2().sqrt(),
    }
}

/// The 2D distance estimate ½·r·ln r / r′ of an orbit's end, kept finite.
#[inline(always)]
pub(crate) fn bound<T: Real>(e: &Escape<T>) -> T {
    let r = e.r.max(T::splat(1e-20));
    T::splat(0.5) * r * r.ln() / e.dr.max(T::splat(1e-20))
}

/// The 3D stand-in: the 2D bound intersected with the slab |z| ≤ [`SLAB`] (the larger of
/// two lower bounds is a lower bound of the distance to the intersection).
#[inline(always)]
pub(crate) fn slab<T: Real>(p: V3<T>, de2: T) -> T {
    de2.max(p.z.abs() - T::splat(SLAB))
}

/// A plane formula's colouring (0 binary, 1 smooth, 2 boundary) of one orbit's end.
pub(crate) fn colour(
    e: &Escape<f64>,
    coloring: u32,
    escape_radius: f32,
    pixel_size: f64,
    palette: [[f32; 3]; 4],
) -> Vec3 {
    let [a, b, c, d] = palette.map(Vec3::from_array);
    match (coloring, e.escaped) {
        (0, false) => Vec3::new(1.0, 0.0, 0.0),
        (0, true) | (_, false) => Vec3::ZERO,
        (1, true) => {
            // ln ln|z| grows by ln 2 per iteration: subtracting it makes ν continuous.
            let ratio = (e.r.ln() / (escape_radius as f64).ln()).max(1e-300);
            let nu = e.n + 1.0 - ratio.ln() / std::f64::consts::LN_2;
            cosine_palette((0.05 * nu) as f32, a, b, c, d)
        }
        (_, true) => Vec3::splat(((bound(e) / pixel_size).clamp(0.0, 1.0) as f32).powf(0.25)),
    }
}
