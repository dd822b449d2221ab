//! A solid sphere about the origin: the reference shape with a known answer.
//! DE: |p| − radius — exact.

use super::{DeKind, Formula, Orbit};
use crate::lane::{Real, V3};
use crate::quat::Quat;

crate::formula_params! {
    /// Parameters of the sphere.
    pub struct Sphere {
        /// Radius in scene units.
        radius: f32 = 1.0, range(1.0e-4, 1.0e4);
    }
}

impl Formula for Sphere {
    const SUMMARY: &'static str = "A solid sphere: the reference shape for analytic tests";
    const DE_KIND: DeKind = DeKind::Exact;

    #[inline(always)]
    fn de<T: Real, O: Orbit<T>>(&self, p: V3<T>, orbit: &mut O) -> T {
        orbit.visit(Quat::new(p.x, p.y, p.z, T::splat(0.0)), super::all_lanes());
        p.length() - T::splat(self.radius)
    }

    #[inline(always)]
    fn inside<T: Real>(&self, p: V3<T>) -> T::Mask {
        p.dot(p).le(T::splat(self.radius * self.radius))
    }

    fn bounding_radius(&self) -> f32 {
        self.radius * (1.0 + 1e-4)
    }
}
