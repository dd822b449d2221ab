//! The cubic quaternion Julia set z ← z³ + c, sliced to 3D.
//!
//! The orbit starts at the scene point's 4D point on the slice ([`Slice`]). Powers of one
//! quaternion commute, so z³ = z²·z is well defined. DE: ½·|zₙ|·ln|zₙ|/|z′ₙ| with
//! |z′| ← 3·|z|²·|z′|, |z′₀| = 1 (kept squared, so an iteration needs no square root).

use super::slice::Slice;
use super::{DeKind, Formula, Orbit, all_lanes};
use crate::lane::{Mask, Real, V3};
use crate::quat::Quat;

crate::formula_params! {
    /// Parameters of the cubic quaternion Julia set.
    pub struct QuatCubicJulia {
        /// The constant c = [re, i, j, k].
        c: [f32; 4] = [-0.3, 0.55, 0.1, 0.25], range(-4.0, 4.0);
        /// Maximum iterations; 8–16 is typical.
        iterations: u32 = 10, range(1, 10_000);
        /// Escape radius: iteration stops once |z| exceeds it (2 or more).
        escape_radius: f32 = 2.0, range(1.0, 1.0e6);
        /// The fourth coordinate of the 3D slice through the 4D set.
        slice_w: f32 = 0.0, range(-4.0, 4.0);
        /// The slice's turn in 4D: angles in degrees in the xw, yw and zw planes.
        slice_rotation_deg: [f32; 3] = [0.0, 0.0, 0.0], range(-360.0, 360.0);
    }
}

impl QuatCubicJulia {
    fn slice(&self) -> Slice {
        Slice::new(self.slice_w, self.slice_rotation_deg)
    }

    /// R = max(|c|, √2): from |z| > R, |z|³ − |c| ≥ |z|³ − |z| > |z|, so the orbit grows
    /// without bound. The 4D set lies within it.
    fn set_radius(&self) -> f32 {
        Quat::<f32>::splat(self.c).norm().max(2f32.sqrt())
    }
}

impl Formula for QuatCubicJulia {
    const SUMMARY: &'static str = "Cubic quaternion Julia set z ← z³ + c, a turnable 3D slice of the 4D set";
    const DE_KIND: DeKind = DeKind::LowerBound;

    #[inline(always)]
    fn de<T: Real, O: Orbit<T>>(&self, p: V3<T>, orbit: &mut O) -> T {
        let c = Quat::splat(self.c);
        let bail2 = T::splat(self.escape_radius * self.escape_radius);
        let mut z = self.slice().point(p);
        let mut r2 = z.norm2();
        let mut dz2 = T::splat(1.0);
        let mut alive: T::Mask = all_lanes();
        for _ in 0..self.iterations {
            dz2 = T::select(alive, T::splat(9.0) * (r2 * r2) * dz2, dz2);
            z = z.square() * z + c;
            let next = z.norm2();
            r2 = T::select(alive, next, r2);
            orbit.visit(z, alive);
            alive = next.le_where(bail2, alive);
            if !alive.any() {
                break;
            }
        }
        let (r2, dz2) = (r2.max(T::splat(1e-30)), dz2.max(T::splat(1e-30)));
        T::splat(0.25) * r2.ln() * (r2 / dz2).sqrt()
    }

    #[inline(always)]
    fn inside<T: Real>(&self, p: V3<T>) -> T::Mask {
        let c = Quat::splat(self.c);
        let r = self.escape_radius.min(self.set_radius());
        let bail2 = T::splat(r * r);
        let mut z = self.slice().point(p);
        let mut alive: T::Mask = all_lanes();
        for _ in 0..self.iterations {
            z = z.square() * z + c;
            alive = z.norm2().le_where(bail2, alive);
            if !alive.any() {
                break;
            }
        }
        alive
    }

    fn bounding_radius(&self) -> f32 {
        self.slice().radius(self.set_radius()) + 1e-3
    }
}
