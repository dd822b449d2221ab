//! The cubic quaternion Julia set z ← z³ + c, sliced to 3D.
//!
//! The orbit starts at the scene point's 4D point on the slice ([`Slice`]). Powers of one
//! quaternion commute, so z³ = z²·z is well defined. DE: ½·|zₙ|·ln|zₙ|/|z′ₙ| with
//! |z′| ← 3·|z|²·|z′|, |z′₀| = 1: the loop of `quat_julia` with the cube.

use super::quat_julia::{escape_de, escape_inside};
use super::slice::Slice;
use super::{DeKind, Formula, Orbit};
use crate::lane::{Real, V3};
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
        let bail2 = T::splat(self.escape_radius * self.escape_radius);
        escape_de::<T, O, 3>(self.slice().point(p), Quat::splat(self.c), self.iterations, bail2, orbit)
    }

    #[inline(always)]
    fn inside<T: Real>(&self, p: V3<T>) -> T::Mask {
        let r = self.escape_radius.min(self.set_radius());
        let (z, c) = (self.slice().point(p), Quat::splat(self.c));
        escape_inside::<T, 3>(z, c, self.iterations, T::splat(r * r))
    }

    fn bounding_radius(&self) -> f32 {
        self.slice().radius(self.set_radius()) + 1e-3
    }
}
