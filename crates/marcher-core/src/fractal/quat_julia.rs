//! Quaternion Julia set z ← z² + c (Hart, Sandin & Kauffman 1989), sliced to 3D.
//!
//! The point p = (x, y, z) starts the orbit at z₀ = (x, y, z, w), the slice's 4D point
//! (w the slice's offset, the whole turned in 4D by its angles: see [`Slice`]).
//! DE: ½·ln|zₙ|·|zₙ|/|z′ₙ| with the running derivative |z′ₙ| = 2·|zₙ₋₁|·|z′ₙ₋₁|, |z′₀| = 1
//! (kept squared, as |z′ₙ|² = 4·|zₙ₋₁|²·|z′ₙ₋₁|², so an iteration needs no square root)
//! — a lower bound on the distance (Dang, Kauffman & Sandin 2002).

use super::escape::{Add, log_de_squared};
use super::slice::Slice;
use super::{DeKind, Formula, Orbit, all_lanes};
use crate::lane::{Mask, Real, V3};
use crate::quat::Quat;

crate::formula_params! {
    /// Parameters of the quadratic quaternion Julia set.
    pub struct QuatJulia {
        /// The constant c = [re, i, j, k]. Connected sets have c near the 2D Mandelbrot set.
        c: [f32; 4] = [-0.2, 0.6, 0.2, 0.2], range(-4.0, 4.0);
        /// Maximum iterations; 8–16 is typical, more sharpens detail and costs time.
        iterations: u32 = 12, range(1, 10_000);
        /// Escape radius: iteration stops once |z| exceeds it (2 or more).
        escape_radius: f32 = 2.0, range(1.0, 1.0e6);
        /// The fourth coordinate of the 3D slice through the 4D set (0 = the k = 0 slice).
        slice_w: f32 = 0.0, range(-4.0, 4.0);
        /// The slice's turn in 4D: angles in degrees in the xw, yw and zw planes.
        slice_rotation_deg: [f32; 3] = [0.0, 0.0, 0.0], range(-360.0, 360.0);
    }
}

/// zᴰ + c for D = 2 or 3.
#[inline(always)]
fn power_add<T: Real, const D: u32>(z: Quat<T>, c: Quat<T>) -> Quat<T> {
    if D == 2 { z.square_add(c) } else { z.square() * z + c }
}

/// zᴰ (D = 2 or 3) and what `add` adds: the hybrid's `quat_square` and `quat_cube` steps.
#[inline(always)]
pub(super) fn power<T: Real, const D: u32>(z: Quat<T>, add: Add<Quat<T>>) -> Quat<T> {
    match add {
        Add::Nothing if D == 2 => z.square(),
        Add::Nothing => z.square() * z,
        Add::Constant(c) | Add::Point(c) => power_add::<T, D>(z, c),
    }
}

/// The distance estimate of the quaternion Julia set z ← zᴰ + c (D = 2 or 3) from z₀:
/// ½·|z|·ln|z|/|z′| with |z′|² ← D²·|z|^(2(D−1))·|z′|² (chain rule on zᴰ, |z| from before
/// the step), kept squared so an iteration needs no square root. Where it overflows (about
/// 64 iterations deep) the true estimate is below 1e-19, and the result is 0.
#[inline(always)]
pub(super) fn escape_de<T: Real, O: Orbit<T>, const D: u32>(
    mut z: Quat<T>,
    c: Quat<T>,
    iterations: u32,
    bail2: T,
    orbit: &mut O,
) -> T {
    let mut r2 = z.norm2();
    let mut dz2 = T::splat(1.0);
    let mut alive: T::Mask = all_lanes();
    for _ in 0..iterations {
        let grow = if D == 2 { T::splat(4.0) * r2 } else { T::splat(9.0) * (r2 * r2) };
        dz2 = T::select(alive, grow * dz2, dz2);
        // Escaped lanes keep their r2 and |z′|², but z iterates on in every lane (to
        // infinity and NaN where escaped, which nothing reads): a select on z would put
        // the escape test on the orbit's dependency chain, which bounds the loop.
        z = power_add::<T, D>(z, c);
        let next = z.norm2();
        r2 = T::select(alive, next, r2);
        orbit.visit(z, alive);
        alive = next.le_where(bail2, alive);
        if !alive.any() {
            break;
        }
    }
    log_de_squared(r2, dz2)
}

/// Whether the orbit of z ← zᴰ + c from z₀ stays within √`bail2` for every iteration.
/// Escaped lanes iterate on, and stay escaped (NaN ≤ R is false).
#[inline(always)]
pub(super) fn escape_inside<T: Real, const D: u32>(
    mut z: Quat<T>,
    c: Quat<T>,
    iterations: u32,
    bail2: T,
) -> T::Mask {
    let mut alive: T::Mask = all_lanes();
    for _ in 0..iterations {
        z = power_add::<T, D>(z, c);
        alive = z.norm2().le_where(bail2, alive);
        if !alive.any() {
            break;
        }
    }
    alive
}

impl QuatJulia {
    fn slice(&self) -> Slice {
        Slice::new(self.slice_w, self.slice_rotation_deg)
    }

    /// R = (1 + √(1 + 4|c|))/2: every orbit from |z| > R grows without bound, since then
    /// |z² + c| ≥ |z|² − |c| > |z|. The 4D set lies within this radius.
    fn set_radius(&self) -> f32 {
        let c = Quat::<f32>::splat(self.c).norm();
        0.5 * (1.0 + (1.0 + 4.0 * c).sqrt())
    }
}

impl Formula for QuatJulia {
    const SUMMARY: &'static str = "Quaternion Julia set z ← z² + c, a 3D slice of the 4D set";
    const DE_KIND: DeKind = DeKind::LowerBound;

    #[inline(always)]
    fn de<T: Real, O: Orbit<T>>(&self, p: V3<T>, orbit: &mut O) -> T {
        let bail2 = T::splat(self.escape_radius * self.escape_radius);
        escape_de::<T, O, 2>(self.slice().point(p), Quat::splat(self.c), self.iterations, bail2, orbit)
    }

    /// Inside when the orbit stays within R = (1 + √(1 + 4|c|))/2 for every iteration: an
    /// orbit that leaves that radius provably escapes (see `bounding_radius`), so the test
    /// is as tight as the iteration count allows whatever the DE's escape radius.
    #[inline(always)]
    fn inside<T: Real>(&self, p: V3<T>) -> T::Mask {
        let r = self.escape_radius.min(self.set_radius());
        let (z, c) = (self.slice().point(p), Quat::splat(self.c));
        escape_inside::<T, 2>(z, c, self.iterations, T::splat(r * r))
    }

    fn bounding_radius(&self) -> f32 {
        self.slice().radius(self.set_radius()) + 1e-3
    }
}
