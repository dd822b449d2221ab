//! The quaternion Mandelbrot set z ← z² + q, z₀ = q, sliced to 3D.
//!
//! q is the scene point's 4D point on the slice ([`Slice`]). DE: ½·|zₙ|·ln|zₙ|/|z′ₙ| with
//! |z′| ← 2·|z|·|z′| + 1, |z′₀| = 1 (the derivative with respect to q; |z| from before the
//! step) — the quaternion form of the Mandelbrot set's lower bound. The unturned slice
//! w = 0 is the 2D set spun about the real axis; turning it shows the 4D set's other
//! sides.

use super::slice::Slice;
use super::{DeKind, Formula, Orbit, all_lanes};
use crate::lane::{Mask, Real, V3};

crate::formula_params! {
    /// Parameters of the quaternion Mandelbrot set.
    pub struct QuatMandelbrot {
        /// Maximum iterations; 8–16 is typical.
        iterations: u32 = 12, range(1, 10_000);
        /// Escape radius: iteration stops once |z| exceeds it (2 or more).
        escape_radius: f32 = 2.0, range(2.0, 1.0e6);
        /// The fourth coordinate of the 3D slice through the 4D set.
        slice_w: f32 = 0.0, range(-2.0, 2.0);
        /// The slice's turn in 4D: angles in degrees in the xw, yw and zw planes.
        slice_rotation_deg: [f32; 3] = [0.0, 0.0, 0.0], range(-360.0, 360.0);
    }
}

impl QuatMandelbrot {
    fn slice(&self) -> Slice {
        Slice::new(self.slice_w, self.slice_rotation_deg)
    }
}

impl Formula for QuatMandelbrot {
    const SUMMARY: &'static str = "Quaternion Mandelbrot set z ← z² + q, a turnable 3D slice of the 4D set";
    const DE_KIND: DeKind = DeKind::LowerBound;

    #[inline(always)]
    fn de<T: Real, O: Orbit<T>>(&self, p: V3<T>, orbit: &mut O) -> T {
        let q = self.slice().point(p);
        let bail2 = T::splat(self.escape_radius * self.escape_radius);
        let mut z = q;
        let mut r2 = z.norm2();
        let mut dz = T::splat(1.0);
        let mut alive: T::Mask = all_lanes();
        for _ in 0..self.iterations {
            dz = T::select(alive, (T::splat(2.0) * r2.sqrt()).mul_add(dz, T::splat(1.0)), dz);
            // As in the Julia set: escaped lanes keep r2 and |z′|, z iterates on.
            z = z.square_add(q);
            let next = z.norm2();
            r2 = T::select(alive, next, r2);
            orbit.visit(z, alive);
            alive = next.le_where(bail2, alive);
            if !alive.any() {
                break;
            }
        }
        super::escape::log_de(r2, dz)
    }

    /// Inside when |z| stays within 2 for every iteration: beyond 2 every orbit escapes.
    #[inline(always)]
    fn inside<T: Real>(&self, p: V3<T>) -> T::Mask {
        let q = self.slice().point(p);
        let mut z = q;
        let mut alive: T::Mask = all_lanes();
        for _ in 0..self.iterations {
            z = z.square_add(q);
            alive = z.norm2().le_where(T::splat(4.0), alive);
            if !alive.any() {
                break;
            }
        }
        alive
    }

    /// The 4D set lies within |q| ≤ 2 (beyond, |z| grows from the first step).
    fn bounding_radius(&self) -> f32 {
        self.slice().radius(2.0) + 1e-3
    }
}
