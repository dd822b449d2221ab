//! Infinitely many spheres: one sphere repeated on a cubic lattice by domain repetition
//! (the seed's "infinite spheres", a modulus on the sphere distance).
//!
//! Centres at cell·(i, j, k) for all integers i, j, k. Each coordinate is wrapped into the
//! cell about its nearest centre, q = mod(p + cell/2, cell) − cell/2 with
//! mod(x, m) = x − m·⌊x/m⌋, and DE = |q| − radius. q is p minus its nearest lattice point,
//! so the DE is the exact distance to the nearest sphere — exact (outside the spheres;
//! with radius < cell/2 the spheres are disjoint, at cell/2 they touch, which is why the
//! radius is capped there).
//!
//! Inside test: |q| ≤ radius. The spheres fill all of space, so there is no bounding
//! sphere: the bounding radius is +∞ and rays stop at `march.max_distance`.

use super::{DeKind, Formula, Orbit, all_lanes};
use crate::lane::{Real, V3};
use crate::quat::Quat;

crate::formula_params! {
    /// Parameters of the sphere lattice.
    pub struct Spheres {
        /// Spacing of the cubic lattice of sphere centres, in scene units; a sphere sits at
        /// the origin.
        cell: f32 = 2.0, range(1.0e-3, 1.0e4);
        /// Radius of every sphere, in scene units. Keep it below cell/2 so the spheres stay
        /// apart; a larger value acts as cell/2 (touching spheres).
        radius: f32 = 0.5, range(1.0e-4, 1.0e4);
    }
}

impl Spheres {
    /// The radius in use: at most half the cell.
    fn effective_radius(&self) -> f32 {
        self.radius.min(0.5 * self.cell)
    }

    /// `p` minus the nearest lattice point, per coordinate.
    #[inline(always)]
    fn wrap<T: Real>(&self, p: V3<T>) -> V3<T> {
        // A function, not a closure, so it is inlined into the SIMD entry points.
        #[inline(always)]
        fn w<T: Real>(x: T, cell: T, half: T) -> T {
            let y = x + half;
            y - cell * (y / cell).floor() - half
        }
        let cell = T::splat(self.cell);
        let half = T::splat(0.5 * self.cell);
        V3::new(w(p.x, cell, half), w(p.y, cell, half), w(p.z, cell, half))
    }
}

impl Formula for Spheres {
    const SUMMARY: &'static str =
        "Infinitely many spheres on a cubic lattice (domain repetition), fills all space";
    const DE_KIND: DeKind = DeKind::Exact;

    #[inline(always)]
    fn de<T: Real, O: Orbit<T>>(&self, p: V3<T>, orbit: &mut O) -> T {
        let q = self.wrap(p);
        orbit.visit(Quat::new(q.x, q.y, q.z, T::splat(0.0)), all_lanes());
        q.length() - T::splat(self.effective_radius())
    }

    #[inline(always)]
    fn inside<T: Real>(&self, p: V3<T>) -> T::Mask {
        let q = self.wrap(p);
        let r = self.effective_radius();
        q.dot(q).le(T::splat(r * r))
    }

    fn bounding_radius(&self) -> f32 {
        f32::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::cube_points;
    use glam::Vec3;


    fn de(s: &Spheres, p: Vec3) -> f32 {
        s.de(V3::<f32>::splat(p), &mut ())
    }

    /// The distance to the nearest sphere by searching the centres around `p` (f64).
    fn nearest_sphere_distance(s: &Spheres, p: Vec3) -> f64 {
        let c = s.cell as f64;
        let p = p.as_dvec3();
        let base = (p / c).floor();
        let mut best = f64::INFINITY;
        for i in -1..=2 {
            for j in -1..=2 {
                for k in -1..=2 {
                    let centre = (base + glam::DVec3::new(i as f64, j as f64, k as f64)) * c;
                    best = best.min((p - centre).length());
                }
            }
        }
        best - s.effective_radius() as f64
    }

    #[test]
    fn de_is_the_exact_distance_to_the_nearest_sphere() {
        let cases = [
            Spheres::default(),
            Spheres {
                cell: 0.7,
                radius: 0.1,
            },
            Spheres {
                cell: 3.0,
                radius: 1.49,
            },
        ];
        for s in cases {
            for p in cube_points(21, 3000, 20.0).chain(cube_points(22, 1000, 1.5)) {
                let (d, want) = (de(&s, p), nearest_sphere_distance(&s, p));
                let tol = 1e-5 * (1.0 + p.length() as f64);
                assert!(
                    (d as f64 - want).abs() <= tol,
                    "cell {}: de({p}) = {d}, nearest sphere at {want}",
                    s.cell
                );
                assert_eq!(s.inside(V3::<f32>::splat(p)), d <= 0.0, "inside({p})");
            }
        }
    }

    #[test]
    fn the_lattice_repeats_and_has_a_sphere_at_the_origin() {
        let s = Spheres::default();
        assert_eq!(de(&s, Vec3::ZERO), -0.5);
        assert!((de(&s, Vec3::new(1.0, 1.0, 1.0)) - (3.0f32.sqrt() - 0.5)).abs() < 1e-6);
        for p in cube_points(23, 200, 1.0) {
            let shifted = p + Vec3::new(2.0, -4.0, 6.0);
            assert!((de(&s, p) - de(&s, shifted)).abs() < 1e-5);
        }
    }

    #[test]
    fn a_radius_beyond_half_the_cell_acts_as_touching_spheres() {
        let s = Spheres {
            cell: 2.0,
            radius: 5.0,
        };
        assert_eq!(de(&s, Vec3::new(1.0, 0.0, 0.0)), 0.0);
        assert!(de(&s, Vec3::new(1.0, 1.0, 0.0)) > 0.0);
    }

    #[test]
    fn an_infinite_bound_clips_every_ray_to_zero_and_infinity() {
        // The kernel clips camera rays to the bounding sphere, then to `max_distance`.
        let r = Spheres::default().bounding_radius();
        for (ro, rd) in [
            (Vec3::new(1.0, 1.0, 1.0), Vec3::Z),
            (Vec3::new(-30.0, 4.0, 1e4), Vec3::new(0.6, -0.8, 0.0)),
            (Vec3::ZERO, Vec3::NEG_X),
        ] {
            assert_eq!(
                crate::march::sphere_interval(ro, rd, r),
                Some((0.0, f32::INFINITY))
            );
        }
    }

    #[test]
    fn floor_rounds_down_per_lane() {
        assert_eq!(Real::floor(-0.5f32), -1.0);
        assert_eq!(Real::floor(2.0f64), 2.0);
        assert_eq!(Real::floor(1.999f32), 1.0);
    }
}
