//! Kaleidoscopic IFS (knighty, fractalforums.com 2010; Christensen, "Distance Estimated 3D
//! Fractals" parts III and VI): fold space into one chamber of a reflection group, scale
//! about a point, repeat.
//!
//! One iteration, with R_b, R_a the rotations before and after the fold, s the scale and c
//! the scale point:
//!
//! 1. p ← R_b·p
//! 2. p ← fold(p), one of (`fold`):
//!    - 0, tetrahedral (the Sierpinski tetrahedron, exactly Mandelbulber2's `sierpinski3d`):
//!      sort so that x ≥ y ≥ z (if x < y swap x, y; if x < z swap x, z; if y < z swap y, z),
//!      then if x + y < 0: (x, y) ← (−y, −x); if x + z < 0: (x, z) ← (−z, −x);
//!      if y + z < 0: (y, z) ← (−z, −y).
//!    - 1, octahedral: p ← (|x|, |y|, |z|), then the same sort (x ≥ y ≥ z ≥ 0). With
//!      `scale_point` [1, 0, 0] and scale 2 the Sierpinski octahedron.
//!    - 2, Menger sponge: the octahedral fold; step 4 then adds the z step below.
//!      With `scale_point` [1, 1, 1] and scale 3 the Menger sponge.
//! 3. p ← R_a·p
//! 4. p ← s·p − c·(s − 1); dr ← s·dr (dr₀ = 1). Menger only: then z ← |z + h| − h with
//!    h = ½·c_z·(s − 1). That is Christensen's "if z < −h: z ← z + 2h" (it keeps the edge
//!    cubes of the sponge) up to the sign of z, which the next iteration's abs drops: with
//!    no `rotation_before_deg` the sponge is exactly his. Unlike his translation it is
//!    continuous, which keeps the DE a lower bound (see below) with rotations too.
//!
//! A rotation is given as Euler angles in degrees [a_x, a_y, a_z], applied about the x axis
//! first, then y, then z: R = R_z(a_z)·R_y(a_y)·R_x(a_x). The matrices are built once per
//! call of `de`, not per iteration; all-zero angles skip the rotation.
//!
//! The orbit stops (the lane keeps its |p| and dr) once |p| exceeds the escape radius, raised to K
//! below if smaller, or after `iterations` steps. DE = (|p| − K)/dr with K = max(2, |c|)
//! for the tetrahedral fold (Mandelbulber's "IFS" analytic DE uses 2) and K = |c| for the
//! others — a lower bound on the distance. Why: folds and rotations keep |p|, so
//! |p′| ≥ s·|p| − |c|·(s − 1), i.e. |p′| − |c| ≥ s·(|p| − |c|) (for the Menger step too):
//! an orbit that leaves the ball of radius |c| escapes, so the attractor lies in that ball
//! and is mapped into itself. Every fold is a chain of conditional reflections, so each
//! iteration is continuous and piecewise a similarity of ratio s, n of them are
//! sⁿ-Lipschitz, and for q on the attractor |p − q| ≥ (|pₙ| − |qₙ|)/sⁿ ≥ (|pₙ| − K)/sⁿ
//! (the tests check it by brute force along rays, rotations included).
//!
//! Inside test: the same map, inside when |p| stays within the (raised) escape radius for
//! every one of the `iterations` steps, i.e. |pₙ| ≤ R.
//! Bounding sphere: radius K. Outside it |p| only grows (|pₖ| ≥ |p₀| > K ≥ |c|), so the DE
//! is positive there, whatever the rotations and the scale point.

use super::{DeKind, Formula, Orbit, all_lanes};
use crate::rotation::Rotation;
use crate::lane::{Mask, Real, V3};
use crate::quat::Quat;

/// `fold` value of the tetrahedral fold (Sierpinski tetrahedron).
pub const FOLD_TETRAHEDRAL: u32 = 0;
/// `fold` value of the octahedral fold (abs, then sort).
pub const FOLD_OCTAHEDRAL: u32 = 1;
/// `fold` value of the Menger sponge (octahedral fold plus the z step).
pub const FOLD_MENGER: u32 = 2;

crate::formula_params! {
    /// Parameters of the kaleidoscopic IFS.
    pub struct Kifs {
        /// The fold: 0 = tetrahedral (Sierpinski tetrahedron), 1 = octahedral, 2 = Menger.
        /// Tetrahedral: sort x ≥ y ≥ z, then fold across x + y = 0, x + z = 0, y + z = 0.
        /// Octahedral: abs of every coordinate, then the sort. Menger: octahedral plus the z
        /// step of the sponge (use scale 3).
        fold: u32 = FOLD_TETRAHEDRAL, range(0, 2);
        /// Maximum iterations; each one divides the detail by `scale`. 8–16 is typical, and
        /// more than about 24 adds nothing visible in single precision.
        iterations: u32 = 12, range(1, 60);
        /// The scale factor s of each iteration: 2 for the tetrahedron and the octahedron,
        /// 3 for the Menger sponge.
        scale: f32 = 2.0, range(1.01, 4.0);
        /// The point c scaled from (p ← s·p − c·(s − 1)), the fixed point of the map:
        /// [1, 1, 1] for the tetrahedron and the sponge, [1, 0, 0] for the octahedron.
        scale_point: [f32; 3] = [1.0, 1.0, 1.0], range(-4.0, 4.0);
        /// Rotation before the fold in every iteration: Euler angles in degrees about x,
        /// then y, then z.
        rotation_before_deg: [f32; 3] = [0.0, 0.0, 0.0], range(-360.0, 360.0);
        /// Rotation after the fold in every iteration (before the scaling): Euler angles in
        /// degrees about x, then y, then z.
        rotation_after_deg: [f32; 3] = [0.0, 0.0, 0.0], range(-360.0, 360.0);
        /// Escape radius: iteration stops once |p| exceeds it (10 as in Mandelbulber). A
        /// value below the attractor's radius max(2, |c|) or |c| acts as that radius.
        escape_radius: f32 = 10.0, range(1.0, 1.0e6);
    }
}

/// Everything one iteration needs, prepared once per call from the parameters.
#[derive(Clone, Copy, Debug)]
struct Map {
    before: Option<Rotation>,
    after: Option<Rotation>,
    scale: f32,
    /// c·(s − 1).
    offset: [f32; 3],
}

/// Per lane: (a, b) ordered so that a ≥ b, as a max and a min — the swap where a < b (where
/// a = b it may give the other zero's sign).
#[inline(always)]
fn order<T: Real>(a: T, b: T) -> (T, T) {
    (a.max(b), a.min(b))
}

/// Sorts every lane so that x ≥ y ≥ z (Mandelbulber's three conditional swaps).
#[inline(always)]
fn sort_descending<T: Real>(mut p: V3<T>) -> V3<T> {
    (p.x, p.y) = order(p.x, p.y);
    (p.x, p.z) = order(p.x, p.z);
    (p.y, p.z) = order(p.y, p.z);
    p
}

/// Per lane where a + b < 0: (a, b) ← (−b, −a), the reflection across a + b = 0. As
/// a + b < 0 exactly when a < −b (a rounded sum keeps its sign), that is
/// (max(a, −b), max(b, −a)): two operations a coordinate, no compare.
#[inline(always)]
fn fold_sum<T: Real>(a: T, b: T) -> (T, T) {
    (a.max(-b), b.max(-a))
}

/// p·s − `offset`: the scaling by s about the point c, with `offset` = c·(s − 1).
#[inline(always)]
pub(super) fn scale_about<T: Real>(p: V3<T>, scale: f32, offset: [f32; 3]) -> V3<T> {
    let s = T::splat(scale);
    let [ox, oy, oz] = offset.map(|o| T::splat(-o));
    V3::new(p.x.mul_add(s, ox), p.y.mul_add(s, oy), p.z.mul_add(s, oz))
}

/// The Menger sponge's z step after the scaling, with h = ½·`offset_z`: Christensen's
/// "if z < −h: z += 2h" as the reflection z ← |z + h| − h, the same up to the sign of z
/// (which the next fold's abs drops), but continuous.
#[inline(always)]
pub(super) fn menger_edge<T: Real>(mut p: V3<T>, offset_z: f32) -> V3<T> {
    let h = T::splat(0.5 * offset_z);
    p.z = (p.z + h).abs() - h;
    p
}

/// The tetrahedral fold, in Mandelbulber2's `sierpinski3d` order.
#[inline(always)]
pub(super) fn fold_tetrahedral<T: Real>(p: V3<T>) -> V3<T> {
    let mut p = sort_descending(p);
    (p.x, p.y) = fold_sum(p.x, p.y);
    (p.x, p.z) = fold_sum(p.x, p.z);
    (p.y, p.z) = fold_sum(p.y, p.z);
    p
}

/// The octahedral fold: abs, then sort.
#[inline(always)]
pub(super) fn fold_octahedral<T: Real>(p: V3<T>) -> V3<T> {
    sort_descending(V3::new(p.x.abs(), p.y.abs(), p.z.abs()))
}

impl Map {
    /// Made on every evaluation: inlined, with the rotations' zero test in line, since
    /// most evaluations far from the attractor end after an iteration or two.
    #[inline(always)]
    fn new(k: &Kifs) -> Self {
        let s1 = k.scale - 1.0;
        let rotation = |angles: [f32; 3]| {
            if angles == [0.0; 3] {
                None
            } else {
                Rotation::from_euler_deg(angles)
            }
        };
        Map {
            before: rotation(k.rotation_before_deg),
            after: rotation(k.rotation_after_deg),
            scale: k.scale,
            offset: k.scale_point.map(|c| c * s1),
        }
    }

    /// One iteration of fold `FOLD`, with the rotations when `ROTATE` (without, the loop
    /// has no branch on them and holds fewer registers).
    #[inline(always)]
    fn step<T: Real, const FOLD: u32, const ROTATE: bool>(&self, mut p: V3<T>) -> V3<T> {
        if ROTATE && let Some(r) = &self.before {
            p = r.apply(p);
        }
        p = match FOLD {
            FOLD_TETRAHEDRAL => fold_tetrahedral(p),
            _ => fold_octahedral(p),
        };
        if ROTATE && let Some(r) = &self.after {
            p = r.apply(p);
        }
        p = scale_about(p, self.scale, self.offset);
        if FOLD == FOLD_MENGER {
            p = menger_edge(p, self.offset[2]);
        }
        p
    }
}

impl Kifs {
    /// K: the radius of a ball about the origin that holds the attractor, as used by the DE.
    pub(crate) fn attractor_radius(&self) -> f32 {
        let c = V3::<f32>::new(
            self.scale_point[0],
            self.scale_point[1],
            self.scale_point[2],
        )
        .length();
        if self.fold == FOLD_TETRAHEDRAL {
            c.max(2.0)
        } else {
            c
        }
    }

    /// Iterates `p`: |p|² of the final point, dr = sᵏ and the lanes that never escaped.
    #[inline(always)]
    fn iterate<T: Real, O: Orbit<T>, const FOLD: u32>(
        &self,
        p: V3<T>,
        orbit: &mut O,
    ) -> (T, T, T::Mask) {
        let map = Map::new(self);
        if map.before.is_some() || map.after.is_some() {
            self.iterate_map::<T, O, FOLD, true>(&map, p, orbit)
        } else {
            self.iterate_map::<T, O, FOLD, false>(&map, p, orbit)
        }
    }

    #[inline(always)]
    fn iterate_map<T: Real, O: Orbit<T>, const FOLD: u32, const ROTATE: bool>(
        &self,
        map: &Map,
        mut p: V3<T>,
        orbit: &mut O,
    ) -> (T, T, T::Mask) {
        let bail = self.escape_radius.max(self.attractor_radius());
        let bail2 = T::splat(bail * bail);
        let s = T::splat(self.scale);
        let zero = T::splat(0.0);
        let mut dr = T::splat(1.0);
        let mut r2 = p.dot(p);
        let mut alive: T::Mask = all_lanes();
        for _ in 0..self.iterations {
            // Escaped lanes keep their |p|² and dr, but p iterates on in every lane (a
            // select on p would put the escape test on the orbit's dependency chain, which
            // bounds the loop); what it becomes there is never read.
            p = map.step::<T, FOLD, ROTATE>(p);
            let next = p.dot(p);
            r2 = T::select(alive, next, r2);
            dr = T::select(alive, dr * s, dr);
            orbit.visit(Quat::new(p.x, p.y, p.z, zero), alive);
            alive = next.le_where(bail2, alive);
            if !alive.any() {
                break;
            }
        }
        (r2, dr, alive)
    }

    #[inline(always)]
    fn run<T: Real, O: Orbit<T>>(&self, p: V3<T>, orbit: &mut O) -> (T, T, T::Mask) {
        match self.fold {
            FOLD_TETRAHEDRAL => self.iterate::<T, O, FOLD_TETRAHEDRAL>(p, orbit),
            FOLD_OCTAHEDRAL => self.iterate::<T, O, FOLD_OCTAHEDRAL>(p, orbit),
            _ => self.iterate::<T, O, FOLD_MENGER>(p, orbit),
        }
    }
}

impl Formula for Kifs {
    const SUMMARY: &'static str = "Kaleidoscopic IFS (knighty): Sierpinski tetrahedron, octahedron or Menger sponge, with rotations";
    const DE_KIND: DeKind = DeKind::LowerBound;

    #[inline(always)]
    fn de<T: Real, O: Orbit<T>>(&self, p: V3<T>, orbit: &mut O) -> T {
        let (r2, dr, _) = self.run(p, orbit);
        super::escape::linear_de(r2, self.attractor_radius(), dr)
    }

    #[inline(always)]
    fn inside<T: Real>(&self, p: V3<T>) -> T::Mask {
        self.run(p, &mut ()).2
    }

    fn bounding_radius(&self) -> f32 {
        // Outside radius K ≥ |c| every orbit grows (see the module docs); the margin covers
        // rounding, the floor the degenerate c = 0 (a single point).
        self.attractor_radius() * (1.0 + 1e-4) + 1e-4
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sample::cube_points;
    use glam::Vec3;


    fn de(k: &Kifs, p: Vec3) -> f32 {
        k.de(V3::<f32>::splat(p), &mut ())
    }

    fn tetra() -> Kifs {
        Kifs::default()
    }

    fn octa() -> Kifs {
        Kifs {
            fold: FOLD_OCTAHEDRAL,
            scale_point: [1.0, 0.0, 0.0],
            ..Kifs::default()
        }
    }

    fn menger() -> Kifs {
        Kifs {
            fold: FOLD_MENGER,
            scale: 3.0,
            ..Kifs::default()
        }
    }

    /// Mirror images across the fold planes, written as exact coordinate maps.
    type Mirror = fn(Vec3) -> Vec3;
    const SWAPS: [(&str, Mirror); 3] = [
        ("x = y", |p| Vec3::new(p.y, p.x, p.z)),
        ("x = z", |p| Vec3::new(p.z, p.y, p.x)),
        ("y = z", |p| Vec3::new(p.x, p.z, p.y)),
    ];
    const TETRA_SUMS: [(&str, Mirror); 3] = [
        ("x + y = 0", |p| Vec3::new(-p.y, -p.x, p.z)),
        ("x + z = 0", |p| Vec3::new(-p.z, p.y, -p.x)),
        ("y + z = 0", |p| Vec3::new(p.x, -p.z, -p.y)),
    ];
    const COORDINATE_PLANES: [(&str, Mirror); 3] = [
        ("x = 0", |p| Vec3::new(-p.x, p.y, p.z)),
        ("y = 0", |p| Vec3::new(p.x, -p.y, p.z)),
        ("z = 0", |p| Vec3::new(p.x, p.y, -p.z)),
    ];

    #[test]
    fn mirror_images_through_every_fold_plane_have_the_same_de() {
        let tetra_planes: Vec<_> = SWAPS.iter().chain(&TETRA_SUMS).collect();
        let octa_planes: Vec<_> = SWAPS.iter().chain(&COORDINATE_PLANES).collect();
        let cases = [
            (tetra(), &tetra_planes),
            (octa(), &octa_planes),
            (menger(), &octa_planes),
        ];
        for (k, planes) in cases {
            for p in cube_points(12, 500, 2.5) {
                let d = de(&k, p);
                for (name, mirror) in planes.iter() {
                    let dm = de(&k, mirror(p));
                    assert!(
                        (d - dm).abs() <= 1e-6 * (1.0 + d.abs()),
                        "fold {}: de({p}) = {d} but its mirror across {name} gives {dm}",
                        k.fold
                    );
                }
            }
        }
    }

    #[test]
    fn a_full_turn_equals_no_rotation() {
        for base in [tetra(), octa(), menger()] {
            let turned = [
                ([360.0, 0.0, 0.0], [0.0; 3]),
                ([0.0; 3], [0.0, -360.0, 0.0]),
                ([360.0, 360.0, -360.0], [0.0, 0.0, 360.0]),
            ];
            for (before, after) in turned {
                let k = Kifs {
                    rotation_before_deg: before,
                    rotation_after_deg: after,
                    ..base.clone()
                };
                for p in cube_points(13, 300, 2.0) {
                    let (a, b) = (de(&base, p), de(&k, p));
                    assert!(
                        (a - b).abs() <= 1e-5,
                        "fold {} {before:?}/{after:?}: de({p}) = {b}, unrotated {a}",
                        k.fold
                    );
                }
            }
        }
    }

    #[test]
    fn rotations_apply_x_then_y_then_z() {
        let r = Rotation::from_euler_deg([90.0, 90.0, 0.0]).unwrap();
        // x first: (0, 1, 0) → (0, 0, 1); then y: (0, 0, 1) → (1, 0, 0).
        let q = r.apply(V3::<f32>::new(0.0, 1.0, 0.0)).to_glam();
        assert!((q - Vec3::X).length() < 1e-6, "{q}");
        let r = Rotation::from_euler_deg([0.0, 0.0, 90.0]).unwrap();
        let q = r.apply(V3::<f32>::new(1.0, 0.0, 0.0)).to_glam();
        assert!((q - Vec3::Y).length() < 1e-6, "{q}");
        assert!(Rotation::from_euler_deg([0.0; 3]).is_none());
    }

    #[test]
    fn the_tetrahedron_matches_mandelbulber_by_hand() {
        // One iteration of sierpinski3d at p = (−0.3, 0.2, −0.9): sorted (0.2, −0.3, −0.9);
        // x + y < 0 gives (0.3, −0.2, −0.9), x + z < 0 gives (0.9, −0.2, −0.3), y + z < 0
        // gives (0.9, 0.3, 0.2); then 2p − 1 = (0.8, −0.4, −0.6).
        let k = Kifs {
            iterations: 1,
            ..tetra()
        };
        let p = Vec3::new(-0.3, 0.2, -0.9);
        let want = (Vec3::new(0.8, -0.4, -0.6).length() - 2.0) / 2.0;
        assert!((de(&k, p) - want).abs() < 1e-6);
        // The vertices are fixed points: on the surface, below the hit epsilon.
        for v in [
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(1.0, -1.0, -1.0),
            Vec3::new(-1.0, 1.0, -1.0),
            Vec3::new(-1.0, -1.0, 1.0),
        ] {
            assert!(de(&tetra(), v) <= 0.0, "vertex {v}");
            assert!(tetra().inside(V3::<f32>::splat(v)));
        }
    }

    /// Christensen's Menger sponge as he writes it (the z step a translation), scalar.
    fn christensen_menger(p: Vec3, n: u32, s: f32, c: Vec3) -> f32 {
        let mut z = p;
        let mut dr = 1.0;
        for _ in 0..n {
            z = z.abs();
            if z.x < z.y {
                (z.x, z.y) = (z.y, z.x);
            }
            if z.x < z.z {
                (z.x, z.z) = (z.z, z.x);
            }
            if z.y < z.z {
                (z.y, z.z) = (z.z, z.y);
            }
            z = z * s - c * (s - 1.0);
            if z.z < -0.5 * c.z * (s - 1.0) {
                z.z += c.z * (s - 1.0);
            }
            dr *= s;
            if z.length() > 10.0 {
                break;
            }
        }
        (z.length() - c.length()) / dr
    }

    #[test]
    fn the_menger_step_is_christensens_without_rotation_before_the_fold() {
        let cases = [
            menger(),
            Kifs {
                scale_point: [1.2, 0.8, 0.5],
                scale: 2.6,
                ..menger()
            },
        ];
        for k in cases {
            let c = Vec3::from_array(k.scale_point);
            for p in cube_points(17, 2000, 2.0) {
                let (a, b) = (de(&k, p), christensen_menger(p, k.iterations, k.scale, c));
                assert!(
                    (a - b).abs() <= 1e-6 * (1.0 + b.abs()),
                    "de({p}) = {a}, Christensen {b}"
                );
            }
        }
    }

    /// Brute force along rays for folds and rotations the registry-wide tests do not reach:
    /// the DE never exceeds the distance to the first point the inside test accepts.
    #[test]
    fn de_is_a_lower_bound_for_every_fold_and_with_rotations() {
        let rotated = Kifs {
            scale: 1.7,
            rotation_before_deg: [10.0, 20.0, 0.0],
            rotation_after_deg: [0.0, 0.0, 12.0],
            scale_point: [1.0, 0.9, 0.8],
            ..tetra()
        };
        let menger_rotated = Kifs {
            rotation_before_deg: [10.0, 0.0, 25.0],
            rotation_after_deg: [0.0, 0.0, 15.0],
            ..menger()
        };
        for k in [octa(), menger(), rotated, menger_rotated] {
            let r = k.bounding_radius();
            let mut checked = 0;
            for (a, b) in cube_points(14, 120, 1.0).zip(cube_points(15, 120, 0.5 * r)) {
                let ro = a.normalize_or(Vec3::X) * (1.5 * r);
                let rd = (b - ro).normalize();
                let step = 2e-4;
                let hit = (0..(3.0 * r / step) as u32)
                    .map(|i| i as f32 * step)
                    .find(|&t| k.inside(V3::<f32>::splat(ro + rd * t)));
                let Some(t_hit) = hit else { continue };
                for j in 0..8 {
                    let t = t_hit * j as f32 / 8.0;
                    let d = de(&k, ro + rd * t);
                    assert!(
                        d <= t_hit - t + 1e-3,
                        "fold {}: de = {d} at t = {t}, hit at {t_hit}",
                        k.fold
                    );
                }
                // Outside the bounding sphere the DE is positive.
                assert!(de(&k, ro) > 0.0);
                checked += 1;
            }
            assert!(checked > 20, "fold {}: only {checked} rays hit", k.fold);
        }
    }

    #[test]
    fn de_is_positive_outside_the_bound_for_odd_parameters() {
        let cases = [
            Kifs {
                scale_point: [-3.0, 4.0, 0.5],
                scale: 1.5,
                rotation_before_deg: [45.0, 10.0, -80.0],
                ..tetra()
            },
            Kifs {
                scale_point: [0.0, 0.0, 0.0],
                ..octa()
            },
            Kifs {
                scale_point: [2.0, -1.0, 3.0],
                scale: 4.0,
                escape_radius: 1.0,
                rotation_after_deg: [0.0, 90.0, 30.0],
                ..menger()
            },
        ];
        for k in cases {
            let r = k.bounding_radius();
            for p in cube_points(16, 3000, 3.0 * r).filter(|p| p.length() > r) {
                assert!(de(&k, p) > 0.0, "fold {}: de({p}) = {}", k.fold, de(&k, p));
            }
        }
    }
}
