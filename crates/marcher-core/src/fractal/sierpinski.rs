//! The Sierpinski tetrahedron by folding (Christensen, "Distance Estimated 3D Fractals"
//! part III; knighty's rotations before and after the fold and adjustable scale point):
//! the [`kifs`](super::kifs) map with its tetrahedral fold, under the seed's name. The
//! seed's RotationBF, RotationAF and Scalepoint are its parameters.
//! DE: (|p| − max(2, |c|))/sⁿ — a lower bound (see `kifs.rs` for the proof).

use super::kifs::{FOLD_TETRAHEDRAL, Kifs};
use super::{DeKind, Formula, Orbit};
use crate::lane::{Real, V3};

crate::formula_params! {
    /// Parameters of the Sierpinski tetrahedron.
    pub struct Sierpinski {
        /// Maximum iterations; each one halves the detail (at scale 2). 8–16 is typical.
        iterations: u32 = 12, range(1, 60);
        /// The scale factor s of each iteration (2 gives the classic tetrahedron).
        scale: f32 = 2.0, range(1.01, 4.0);
        /// The point c scaled from, p ← s·p − c·(s − 1) (the seed's Scalepoint); [1, 1, 1]
        /// is a vertex of the tetrahedron.
        scale_point: [f32; 3] = [1.0, 1.0, 1.0], range(-4.0, 4.0);
        /// Rotation before the fold in every iteration (the seed's RotationBF): Euler angles
        /// in degrees about x, then y, then z.
        rotation_before_deg: [f32; 3] = [0.0, 0.0, 0.0], range(-360.0, 360.0);
        /// Rotation after the fold in every iteration (the seed's RotationAF): Euler angles
        /// in degrees about x, then y, then z.
        rotation_after_deg: [f32; 3] = [0.0, 0.0, 0.0], range(-360.0, 360.0);
        /// Escape radius: iteration stops once |p| exceeds it (10 as in Mandelbulber).
        escape_radius: f32 = 10.0, range(1.0, 1.0e6);
    }
}

impl Sierpinski {
    /// The same map as a [`Kifs`] with the tetrahedral fold.
    pub fn as_kifs(&self) -> Kifs {
        Kifs {
            fold: FOLD_TETRAHEDRAL,
            iterations: self.iterations,
            scale: self.scale,
            scale_point: self.scale_point,
            rotation_before_deg: self.rotation_before_deg,
            rotation_after_deg: self.rotation_after_deg,
            escape_radius: self.escape_radius,
        }
    }
}

impl Formula for Sierpinski {
    const SUMMARY: &'static str = "Sierpinski tetrahedron by folding, with rotations and scale point";
    const DE_KIND: DeKind = DeKind::LowerBound;

    #[inline(always)]
    fn de<T: Real, O: Orbit<T>>(&self, p: V3<T>, orbit: &mut O) -> T {
        self.as_kifs().de(p, orbit)
    }

    #[inline(always)]
    fn inside<T: Real>(&self, p: V3<T>) -> T::Mask {
        self.as_kifs().inside(p)
    }

    fn bounding_radius(&self) -> f32 {
        self.as_kifs().bounding_radius()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn it_is_the_kifs_tetrahedron() {
        let s = Sierpinski { rotation_after_deg: [10.0, 0.0, 5.0], ..Default::default() };
        let k = s.as_kifs();
        for p in [Vec3::new(0.3, -0.2, 0.9), Vec3::new(1.5, 1.0, -0.4), Vec3::ZERO] {
            assert_eq!(s.de(V3::<f32>::splat(p), &mut ()), k.de(V3::<f32>::splat(p), &mut ()));
        }
        assert_eq!(Sierpinski::default().as_kifs(), Kifs::default());
    }
}
