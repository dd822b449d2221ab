//! The Mandelbox (Tom Lowe's "amazing box", 2010), as Mandelbulber2's `mandelbox` formula.
//!
//! One iteration, with s the scale and dr₀ = 1:
//! 1. box fold, per axis: z_i ← V − z_i where z_i > L, −V − z_i where z_i < −L (L the
//!    fold limit, V the fold value: 1 and 2 give Lowe's fold, a reflection about ±1);
//! 2. sphere fold about the offset o, with r² = |z − o|²: where r² < m² (the minimum
//!    radius), z − o and dr are scaled by f²/m²; where m² ≤ r² < f² (the fixed radius), by
//!    f²/r² (an inversion in the sphere of radius f);
//! 3. the optional rotation R, then z ← s·R·z + c, with c = p (or the Julia constant),
//!    and dr ← |s|·dr + 1 (without the 1 in Julia mode, where c does not depend on p).
//!
//! Iteration stops once |z| exceeds the escape radius. DE: (|z| − |s − 1|)/dr:
//! Mandelbulber's linear estimate |z|/dr less Rrrola's shift, which keeps it below the
//! distance where the plain one overshoots it (by up to 1 % tens of units off; tested
//! along rays). Near the surface, where dr is large, the shift is a few millionths of a
//! pixel's footprint, so the pictures match Mandelbulber2's (`scenes/peers/mandelbox.toml`).

use super::escape::{Add, linear_de, scale_add};
use super::{DeKind, Formula, Orbit, all_lanes};
use crate::lane::{Mask, Real, V3};
use crate::quat::Quat;
use crate::rotation::Rotation;

crate::formula_params! {
    /// Parameters of the Mandelbox.
    pub struct Mandelbox {
        /// The scale s of each iteration. Negative scales (−1.5 is the classic) give the
        /// closed box; 2 to 3 the open, city-like one; |s| near 1 is a thin shell.
        scale: f32 = -1.5, range(-4.0, 4.0);
        /// Maximum iterations; 10–20 is typical.
        iterations: u32 = 15, range(1, 1000);
        /// Escape radius: iteration stops once |z| exceeds it (100 as in Mandelbulber).
        escape_radius: f32 = 100.0, range(1.0, 1.0e6);
        /// The box fold's limit L: coordinates beyond ±L are folded back.
        fold_limit: f32 = 1.0, range(0.01, 10.0);
        /// The box fold's value V: a coordinate x beyond L becomes V − x (V = 2L reflects
        /// about the limit).
        fold_value: f32 = 2.0, range(0.0, 20.0);
        /// The sphere fold's minimum radius m: points nearer the offset than m are scaled
        /// up by f²/m².
        min_radius: f32 = 0.5, range(0.0, 10.0);
        /// The sphere fold's fixed radius f: points between m and f are inverted in the
        /// sphere of radius f.
        fixed_radius: f32 = 1.0, range(0.01, 10.0);
        /// Rotation of z in every iteration, after the folds: Euler angles in degrees about
        /// x, then y, then z.
        rotation_deg: [f32; 3] = [0.0, 0.0, 0.0], range(-360.0, 360.0);
        /// The centre o of the sphere fold.
        offset: [f32; 3] = [0.0, 0.0, 0.0], range(-4.0, 4.0);
        /// Julia mode: add the constant `c` in every iteration instead of the point.
        julia: bool = false, range(0, 1);
        /// The constant added in Julia mode.
        c: [f32; 3] = [0.0, 0.0, 0.0], range(-10.0, 10.0);
    }
}

/// The box fold of one coordinate: V − x beyond L, −V − x below −L.
#[inline(always)]
fn fold_coordinate<T: Real>(x: T, limit: T, value: T) -> T {
    let high = T::select(limit.lt(x), value - x, x);
    T::select(x.lt(-limit), -value - x, high)
}

/// Lowe's box fold (V = 2L) of one coordinate, 2·clamp(x, −L, L) − x: a function, not a
/// closure, which would be compiled without the entry point's vector instructions.
#[inline(always)]
fn reflect<T: Real>(x: T, limit: T) -> T {
    T::splat(2.0).mul_add(x.clamp(-limit, limit), -x)
}

impl Mandelbox {
    /// A radius beyond which every orbit escapes, or +∞ where none is known.
    ///
    /// Julia mode (c fixed): the box fold moves each coordinate by at most V, so
    /// |fold(z)| ≥ |z| − V√3; beyond f + |o| the sphere fold is the identity and the
    /// rotation keeps |z|, so |z′| ≥ |s|(|z| − V√3) − |c|, which exceeds |z| once
    /// |z| > (|s|V√3 + |c|)/(|s| − 1): from there the orbit grows without bound.
    /// Mandelbrot mode (c = p), negative scale s < −1, no rotation, m ≤ f: a coordinate
    /// x₀ = P of p beyond B = max(L, V + |o|∞) escapes. Beyond L the fold gives V − x, the
    /// sphere fold scales z − o by k ≥ 1, and x − V + o_x > 0, so
    /// x′ = s·(o_x + k(V − x − o_x)) + P ≥ |s|(x − V) + P: x stays ≥ P and
    /// x′ − x ≥ |s|(P − V) > 0, growing without bound. The set lies in the cube of
    /// half-side B (√3·B for its corners: 3.46 at the preset, whose set reaches 3.32).
    /// Other Mandelbrot-mode boxes: Lowe's cube of half-side 2(|s| + 1)/(|s| − 1) for his
    /// fold (L = 1, V = 2), scaled with V/2 for other folds — proved for his fold and
    /// positive scales, a generous estimate otherwise (the registry's tests check the DE
    /// outside it), and at least the sphere fold's reach. For |s| ≤ 1 the set fills space:
    /// no bound.
    fn set_radius(&self) -> f32 {
        let s = self.scale.abs();
        if s <= 1.0 {
            return f32::INFINITY;
        }
        let v = self.fold_value.max(2.0 * self.fold_limit);
        let root3 = 3f32.sqrt();
        let fold = self.fixed_radius + glam::Vec3::from(self.offset).length() + v * root3;
        let escape = if self.julia {
            let c = glam::Vec3::from(self.c).length();
            (s * v * root3 + c) / (s - 1.0)
        } else if self.scale < 0.0
            && self.rotation_deg == [0.0; 3]
            && self.min_radius <= self.fixed_radius
        {
            let o = self.offset.iter().fold(0.0f32, |m, x| m.max(x.abs()));
            return self.fold_limit.max(self.fold_value + o) * root3;
        } else {
            v * (s + 1.0) / (s - 1.0) * root3
        };
        escape.max(fold)
    }

    /// A radius beyond which an iterate z's orbit provably escapes, whatever p within the
    /// set's bound: the Julia-mode argument of [`Mandelbox::set_radius`] with |c| at most
    /// that bound in Mandelbrot mode, (|s|·V√3 + |c|)/(|s| − 1), and at least the sphere
    /// fold's reach.
    fn escape_bail(&self) -> f32 {
        let s = self.scale.abs();
        let r = self.set_radius();
        if !r.is_finite() {
            return f32::INFINITY;
        }
        let v = self.fold_value.max(2.0 * self.fold_limit);
        let root3 = 3f32.sqrt();
        let c = if self.julia { glam::Vec3::from(self.c).length() } else { r };
        let fold = self.fixed_radius + glam::Vec3::from(self.offset).length() + v * root3;
        ((s * v * root3 + c) / (s - 1.0)).max(fold)
    }

    /// One Mandelbox iteration of `z` (and its running derivative), then what `add` adds:
    /// the hybrid's `box_fold`, `sphere_fold`, `rotation` and `scale` steps in a row.
    #[inline(always)]
    fn step<T: Real>(&self, z: V3<T>, dr: T, add: Add<V3<T>>, rotation: Option<&Rotation>) -> (V3<T>, T) {
        let z = box_fold(z, self.fold_limit, self.fold_value);
        let (z, dr) = sphere_fold(z, dr, self.min_radius, self.fixed_radius, self.offset);
        let z = match rotation {
            Some(r) => r.apply(z),
            None => z,
        };
        let z = scale_add(z, T::splat(self.scale), add);
        (z, add.derivative(T::splat(self.scale.abs()), dr))
    }
}

/// The box fold of every coordinate: V − x beyond L, −V − x below −L.
#[inline(always)]
pub(super) fn box_fold<T: Real>(z: V3<T>, fold_limit: f32, fold_value: f32) -> V3<T> {
    let (limit, value) = (T::splat(fold_limit), T::splat(fold_value));
    if fold_value == 2.0 * fold_limit {
        // A reflection about ±L (Lowe's fold): 2·clamp(x, −L, L) − x, the same bits
        // (2L is exact, and 2x − x is x) in two operations fewer.
        V3::new(reflect(z.x, limit), reflect(z.y, limit), reflect(z.z, limit))
    } else {
        V3::new(
            fold_coordinate(z.x, limit, value),
            fold_coordinate(z.y, limit, value),
            fold_coordinate(z.z, limit, value),
        )
    }
}

/// The sphere fold about `offset` o, with r² = |z − o|²: where r² < m², z − o and dr are
/// scaled by f²/m²; where m² ≤ r² < f², by f²/r².
#[inline(always)]
pub(super) fn sphere_fold<T: Real>(
    z: V3<T>,
    dr: T,
    min_radius: f32,
    fixed_radius: f32,
    offset: [f32; 3],
) -> (V3<T>, T) {
    let o = V3::<T>::splat(glam::Vec3::from(offset));
    let q = z - o;
    let r2 = q.dot(q);
    let (min2, fixed2) = (min_radius * min_radius, fixed_radius * fixed_radius);
    let inner = T::splat(if min2 > 0.0 { fixed2 / min2 } else { 1.0 });
    let inverted = T::splat(fixed2) / r2.max(T::splat(min2.max(1e-30)));
    let factor = T::select(
        r2.lt(T::splat(min2)),
        inner,
        T::select(r2.lt(T::splat(fixed2)), inverted, T::splat(1.0)),
    );
    (q * factor + o, factor * dr)
}

impl Formula for Mandelbox {
    const SUMMARY: &'static str =
        "Mandelbox (Lowe's amazing box): box fold, sphere fold, scale; Julia mode";
    const DE_KIND: DeKind = DeKind::LowerBound;

    #[inline(always)]
    fn de<T: Real, O: Orbit<T>>(&self, p: V3<T>, orbit: &mut O) -> T {
        let rotation = Rotation::from_euler_deg(self.rotation_deg);
        let add = Add::julia_or_point(self.julia, self.c, p);
        let bail2 = T::splat(self.escape_radius * self.escape_radius);
        let (mut z, mut dr) = (p, T::splat(1.0));
        let mut r2 = z.dot(z);
        let mut alive: T::Mask = all_lanes();
        for _ in 0..self.iterations {
            let (next, next_dr) = self.step(z, dr, add, rotation.as_ref());
            // Escaped lanes keep the |z|² and dr they escaped with, but z iterates on in
            // every lane (to infinity and NaN where escaped, which nothing reads), as in
            // `quat_julia`: a select on z would lengthen the orbit's dependency chain.
            dr = T::select(alive, next_dr, dr);
            z = next;
            let next_r2 = z.dot(z);
            r2 = T::select(alive, next_r2, r2);
            orbit.visit(Quat::new(z.x, z.y, z.z, T::splat(0.0)), alive);
            alive = next_r2.le_where(bail2, alive);
            if !alive.any() {
                break;
            }
        }
        linear_de(r2, (self.scale - 1.0).abs(), dr)
    }

    /// Inside when p lies within the set's bound and its orbit stays within
    /// [`Mandelbox::escape_bail`] (or the escape radius, if smaller) for every iteration.
    #[inline(always)]
    fn inside<T: Real>(&self, p: V3<T>) -> T::Mask {
        let rotation = Rotation::from_euler_deg(self.rotation_deg);
        let add = Add::julia_or_point(self.julia, self.c, p);
        let (bound, bail) = (self.set_radius(), self.escape_bail().min(self.escape_radius));
        let bail2 = T::splat(bail * bail);
        let mut z = p;
        let mut alive: T::Mask = p.dot(p).le(T::splat(bound * bound));
        for _ in 0..self.iterations {
            // The derivative is not needed here, and its arithmetic compiles away.
            z = self.step(z, T::splat(1.0), add, rotation.as_ref()).0;
            alive = z.dot(z).le_where(bail2, alive);
            if !alive.any() {
                break;
            }
        }
        alive
    }

    fn bounding_radius(&self) -> f32 {
        self.set_radius() + 1e-3
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn de(m: &Mandelbox, p: Vec3) -> f32 {
        m.de(V3::<f32>::splat(p), &mut ())
    }

    #[test]
    fn the_folds_are_lowes() {
        let m = Mandelbox::default();
        // Box fold: reflection about ±1 beyond the limit, nothing within.
        let fold = |x: f32| fold_coordinate(x, 1.0, 2.0);
        assert_eq!([fold(1.5), fold(-3.0), fold(0.25)], [0.5, 1.0, 0.25]);
        // Sphere fold: one step from a point at radius 0.2 scales z by 4 (then ×s + p).
        let p = Vec3::new(0.2, 0.0, 0.0);
        let (z, dr) = m.step(V3::<f32>::splat(p), 1.0, Add::Point(V3::<f32>::splat(p)), None);
        assert_eq!(z.to_glam(), Vec3::new(-1.5 * 0.8 + 0.2, 0.0, 0.0));
        assert_eq!(dr, 1.5 * 4.0 + 1.0);
        // Between the radii: inverted in the unit sphere, 0.5 → 2.
        let p = Vec3::new(0.0, 0.5, 0.0);
        let (z, dr) = m.step(V3::<f32>::splat(p), 1.0, Add::Point(V3::<f32>::splat(p)), None);
        assert_eq!(z.to_glam(), Vec3::new(0.0, -1.5 * 2.0 + 0.5, 0.0));
        assert_eq!(dr, 1.5 * 4.0 + 1.0);
    }

    #[test]
    fn the_box_is_solid_near_the_origin_and_empty_far_out() {
        let m = Mandelbox::default();
        assert!(m.inside(V3::<f32>::splat(Vec3::ZERO)));
        assert!(de(&m, Vec3::ZERO) < 1e-3);
        assert!(!m.inside(V3::<f32>::splat(Vec3::splat(5.0))));
        assert!(de(&m, Vec3::splat(5.0)) > 1.0);
    }

    #[test]
    fn julia_mode_adds_the_constant_not_the_point() {
        let m = Mandelbox { julia: true, c: [0.3, -0.2, 0.1], ..Default::default() };
        let p = V3::<f32>::splat(Vec3::new(0.0, 0.5, 0.0));
        let (z, dr) = m.step(p, 1.0, Add::julia_or_point(m.julia, m.c, p), None);
        assert_eq!(z.to_glam(), Vec3::new(0.3, -1.5 * 2.0 - 0.2, 0.1));
        // dr has no +1: the constant does not move with the point.
        assert_eq!(dr, 1.5 * 4.0);
        assert!(m.bounding_radius().is_finite());
        assert_ne!(de(&m, Vec3::new(0.7, 0.1, 0.2)), de(&Mandelbox::default(), Vec3::new(0.7, 0.1, 0.2)));
    }
}
