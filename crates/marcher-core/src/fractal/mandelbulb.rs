//! The Mandelbulb (White & Nylander, 2009) of any real power n, in Mandelbulber2's form.
//!
//! One iteration, with r = |z|, the elevation θ = asin(z_z/r) (or, in the polar form, the
//! inclination θ = acos(z_z/r)) and the azimuth φ = atan2(z_y, z_x), each plus its offset:
//!   z ← rⁿ·(cos nθ·cos nφ, cos nθ·sin nφ, sin nθ) + c
//!   (polar: rⁿ·(sin nθ·cos nφ, sin nθ·sin nφ, cos nθ) + c),
//!   dr ← n·rⁿ⁻¹·dr + 1 (without the 1 in Julia mode), dr₀ = 1,
//! with c = p, or the Julia constant. Iteration stops once |z| exceeds the escape radius.
//! DE: ½·r·ln r/dr (Hart's potential-based estimate; a lower bound in practice, tested
//! along rays). The two forms are different surfaces: Mandelbulber2 uses the elevation.
//!
//! For whole powers up to 16 the iteration needs no trigonometry: rⁿ·(cos nθ + i·sin nθ)
//! is (ρ + i·z)ⁿ with ρ = √(x² + y²), and cos nφ + i·sin nφ is ((x + i·y)/ρ)ⁿ, each a few
//! complex products (`angles_whole`). Other powers use the angles, with the lane type's own
//! functions (`lane::math`), so every lane width gives the same bits either way.

use super::escape::{Add, log_de};
use super::{DeKind, Formula, Orbit, all_lanes};
use crate::lane::{Mask, Real, V3};
use crate::quat::Quat;

crate::formula_params! {
    /// Parameters of the Mandelbulb.
    pub struct Mandelbulb {
        /// The power n (8 is the classic bulb; 2 gives a smooth, pearly form; any real
        /// number from 1.5 up).
        power: f32 = 8.0, range(1.5, 32.0);
        /// Maximum iterations; 8–16 is typical.
        iterations: u32 = 12, range(1, 1000);
        /// Escape radius: iteration stops once |z| exceeds it (2 as in Mandelbulber).
        escape_radius: f32 = 2.0, range(1.0, 1.0e6);
        /// Use the polar form θ = acos(z/r) (the common one in shaders) instead of the
        /// elevation θ = asin(z/r) (Mandelbulber's).
        polar: bool = false, range(0, 1);
        /// Added to θ before it is multiplied by the power, in degrees.
        theta_offset_deg: f32 = 0.0, range(-360.0, 360.0);
        /// Added to φ before it is multiplied by the power, in degrees.
        phi_offset_deg: f32 = 0.0, range(-360.0, 360.0);
        /// Julia mode: add the constant `c` in every iteration instead of the point.
        julia: bool = false, range(0, 1);
        /// The constant added in Julia mode.
        c: [f32; 3] = [0.0, 0.0, 0.0], range(-4.0, 4.0);
    }
}

/// (a + i·b)·(c + i·d). A function, not a closure: a closure would be compiled on its own,
/// without the entry point's vector instructions.
#[inline(always)]
fn cmul<T: Real>((a, b): (T, T), (c, d): (T, T)) -> (T, T) {
    (a.mul_add(c, -(b * d)), a.mul_add(d, b * c))
}

/// (a + i·b)ᵏ by repeated squaring, for a whole k ≥ 1: the same products in the same order
/// in every lane type.
#[inline(always)]
fn cpowi<T: Real>(z: (T, T), k: u32) -> (T, T) {
    // The lowest set bit of k starts the product, so no multiplication by 1 is needed.
    let (mut base, mut k) = (z, k);
    while k & 1 == 0 {
        base = cmul(base, base);
        k >>= 1;
    }
    let mut out = base;
    k >>= 1;
    while k > 0 {
        base = cmul(base, base);
        if k & 1 == 1 {
            out = cmul(out, base);
        }
        k >>= 1;
    }
    out
}

/// rᵏ by repeated squaring, for a whole k ≥ 0: the same products in the same order in every
/// lane type.
#[inline(always)]
fn powi<T: Real>(r: T, k: u32) -> T {
    let (mut out, mut base, mut k) = (T::splat(1.0), r, k);
    while k > 0 {
        if k & 1 == 1 {
            out *= base;
        }
        k >>= 1;
        if k > 0 {
            base *= base;
        }
    }
    out
}

/// `z` turned by n·`deg` degrees (a product with a constant unit complex number).
#[inline(always)]
fn turn<T: Real>(z: (T, T), n: u32, deg: f32) -> (T, T) {
    if deg == 0.0 {
        return z;
    }
    let (s, c) = (n as f32 * deg.to_radians()).sin_cos();
    cmul(z, (T::splat(c), T::splat(s)))
}

impl Mandelbulb {
    /// R = max(|c|, 2^(1/(n − 1))): from |z| > R, |z|ⁿ − |c| > |z|, so the orbit grows without
    /// bound (in Mandelbrot mode c = p, and |z₀| = |p|). The set lies within R.
    fn set_radius(&self) -> f32 {
        let r = 2f32.powf(1.0 / (self.power - 1.0));
        if self.julia {
            r.max(glam::Vec3::from(self.c).length())
        } else {
            r
        }
    }

    /// The whole power n − 1 where n is one up to 16, for the multiplication chain.
    fn whole_power(&self) -> Option<u32> {
        let n = self.power;
        (n.fract() == 0.0 && (2.0..=16.0).contains(&n)).then_some(n as u32 - 1)
    }

    /// One iteration: z ← zⁿ (+ what `add` adds) and the derivative's length, given
    /// r = |z|. A hybrid's `mandelbulb` step is this function.
    #[inline(always)]
    pub(super) fn step<T: Real>(&self, z: V3<T>, r: T, dr: T, add: Add<V3<T>>) -> (V3<T>, T) {
        let (rn1, (ring, height, spin)) = match self.whole_power() {
            Some(k) => (powi(r, k), self.angles_whole(z, k + 1)),
            None => {
                let rn1 = r.pow(T::splat(self.power - 1.0));
                (rn1, self.angles_real(z, r, rn1 * r))
            }
        };
        let dr = add.derivative(T::splat(self.power), rn1 * dr);
        let z = match add {
            Add::Nothing => V3::new(ring * spin.0, ring * spin.1, height),
            Add::Constant(c) | Add::Point(c) => V3::new(
                ring.mul_add(spin.0, c.x),
                ring.mul_add(spin.1, c.y),
                height + c.z,
            ),
        };
        (z, dr)
    }

    /// For a real power: rⁿ·(cos nθ, sin nθ) (swapped in the polar form) and (cos nφ,
    /// sin nφ), from the angles, given r = |z| and `rn` = rⁿ.
    #[inline(always)]
    fn angles_real<T: Real>(&self, z: V3<T>, r: T, rn: T) -> (T, T, (T, T)) {
        let n = T::splat(self.power);
        // Guards keep the origin finite: there θ = φ = 0 and rⁿ = 0.
        let safe = r.max(T::splat(1e-30));
        let cz = (z.z / safe).clamp(T::splat(-1.0), T::splat(1.0));
        let theta = if self.polar { cz.acos() } else { cz.asin() };
        let theta = theta + T::splat(self.theta_offset_deg.to_radians());
        let phi = z.y.atan2(z.x) + T::splat(self.phi_offset_deg.to_radians());
        let (st, ct) = (theta * n).sin_cos();
        let (sp, cp) = (phi * n).sin_cos();
        let (ring, height) = if self.polar { (st, ct) } else { (ct, st) };
        (ring * rn, height * rn, (cp, sp))
    }

    /// For a whole power n, without trigonometry: with ρ = √(x² + y²), the elevation's
    /// rⁿ·(cos nθ + i·sin nθ) is (ρ + i·z)ⁿ (polar form: (z + i·ρ)ⁿ, read swapped), and
    /// the azimuth's cos nφ + i·sin nφ is ((x + i·y)/ρ)ⁿ (1 on the z axis, as atan2(0, 0)
    /// = 0); the angle offsets multiply each by a constant unit complex number.
    #[inline(always)]
    fn angles_whole<T: Real>(&self, z: V3<T>, n: u32) -> (T, T, (T, T)) {
        let rho = z.x.mul_add(z.x, z.y * z.y).sqrt();
        let (a, b) = if self.polar { (z.z, rho) } else { (rho, z.z) };
        let elevation = cpowi((a, b), n);
        let on_axis = rho.le(T::splat(0.0));
        let inv = T::splat(1.0) / T::select(on_axis, T::splat(1.0), rho);
        let unit = (
            T::select(on_axis, T::splat(1.0), z.x * inv),
            T::select(on_axis, T::splat(0.0), z.y * inv),
        );
        let azimuth = cpowi(unit, n);
        let (e_re, e_im) = turn(elevation, n, self.theta_offset_deg);
        let spin = turn(azimuth, n, self.phi_offset_deg);
        let (ring, height) = if self.polar { (e_im, e_re) } else { (e_re, e_im) };
        (ring, height, spin)
    }

}

impl Formula for Mandelbulb {
    const SUMMARY: &'static str =
        "Mandelbulb of any power (asin or acos form), angle offsets, Julia mode";
    const DE_KIND: DeKind = DeKind::LowerBound;

    #[inline(always)]
    fn de<T: Real, O: Orbit<T>>(&self, p: V3<T>, orbit: &mut O) -> T {
        let add = Add::julia_or_point(self.julia, self.c, p);
        let bail2 = T::splat(self.escape_radius * self.escape_radius);
        let (mut z, mut dr) = (p, T::splat(1.0));
        let mut r2 = z.dot(z);
        let mut alive: T::Mask = all_lanes();
        for _ in 0..self.iterations {
            let (next, next_dr) = self.step(z, r2.sqrt(), dr, add);
            // Escaped lanes keep the z and dr they escaped with.
            z = V3::select(alive, next, z);
            dr = T::select(alive, next_dr, dr);
            r2 = z.dot(z);
            orbit.visit(Quat::new(z.x, z.y, z.z, T::splat(0.0)), alive);
            alive = r2.le_where(bail2, alive);
            if !alive.any() {
                break;
            }
        }
        log_de(r2, dr)
    }

    #[inline(always)]
    fn inside<T: Real>(&self, p: V3<T>) -> T::Mask {
        let add = Add::julia_or_point(self.julia, self.c, p);
        let r = self.set_radius().min(self.escape_radius);
        let bail2 = T::splat(r * r);
        let mut z = p;
        let mut alive: T::Mask = all_lanes();
        for _ in 0..self.iterations {
            // The derivative is not needed here, and its arithmetic compiles away.
            let next = self.step(z, z.dot(z).sqrt(), T::splat(1.0), add).0;
            z = V3::select(alive, next, z);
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

    fn de(m: &Mandelbulb, p: Vec3) -> f32 {
        m.de(V3::<f32>::splat(p), &mut ())
    }

    #[test]
    fn one_step_is_the_triplex_power() {
        // z = (0, 0.5, 0.5): r = √½, θ = 45°, φ = 90°; n = 2 gives θ' = 90°, φ' = 180°, so
        // z² = r²·(cos 90°·cos 180°, cos 90°·sin 180°, sin 90°) = (0, 0, ½).
        let m = Mandelbulb { power: 2.0, ..Default::default() };
        let z = V3::<f32>::splat(Vec3::new(0.0, 0.5, 0.5));
        let (next, dr) = m.step(z, z.length(), 1.0, Add::Point(V3::<f32>::splat(Vec3::ZERO)));
        assert!((next.to_glam() - Vec3::new(0.0, 0.0, 0.5)).length() < 1e-6, "{next:?}");
        assert!((dr - (2.0 * 0.5f32.sqrt() + 1.0)).abs() < 1e-6);
        // The polar form measures θ from the pole: θ = 45° again, z² = r²·(sin 90°·cos 180°,
        // sin 90°·sin 180°, cos 90°) = (−½, 0, 0).
        let m = Mandelbulb { polar: true, ..m };
        let (next, _) = m.step(z, z.length(), 1.0, Add::Point(V3::<f32>::splat(Vec3::ZERO)));
        assert!((next.to_glam() - Vec3::new(-0.5, 0.0, 0.0)).length() < 1e-6, "{next:?}");
    }

    /// The trigonometry-free iteration of whole powers is the angles' iteration, in both
    /// forms and with angle offsets.
    #[test]
    fn whole_and_real_powers_agree() {
        assert_eq!(Mandelbulb::default().whole_power(), Some(7));
        for (power, polar, offsets) in [
            (8.0, false, [0.0, 0.0]),
            (8.0, true, [0.0, 0.0]),
            (3.0, false, [20.0, -35.0]),
            (5.0, true, [-10.0, 50.0]),
        ] {
            let whole = Mandelbulb {
                power,
                polar,
                theta_offset_deg: offsets[0],
                phi_offset_deg: offsets[1],
                ..Default::default()
            };
            // 2⁻²⁰ off a whole number: the angles' path, the same surface to f32 precision.
            let real = Mandelbulb { power: power + 1.0 / 1_048_576.0, ..whole.clone() };
            assert_eq!(real.whole_power(), None);
            for p in [Vec3::new(0.6, 0.3, -0.2), Vec3::new(-0.1, 0.9, 0.4), Vec3::splat(0.7)] {
                let z = V3::<f32>::splat(p);
                let (a, _) = whole.step(z, z.length(), 1.0, Add::Point(z));
                let (b, _) = real.step(z, z.length(), 1.0, Add::Point(z));
                let (a, b) = (a.to_glam(), b.to_glam());
                assert!((a - b).length() <= 1e-4 * a.length(), "{power} {polar} {p}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn the_bulb_is_solid_at_the_origin_and_bounded() {
        let m = Mandelbulb::default();
        assert!(m.inside(V3::<f32>::splat(Vec3::ZERO)));
        assert!(de(&m, Vec3::ZERO).is_finite() && de(&m, Vec3::ZERO) < 1e-3);
        assert!((m.bounding_radius() - 2f32.powf(1.0 / 7.0)).abs() < 2e-3);
        assert!(de(&m, Vec3::new(1.2, 0.0, 0.0)) > 0.0);
        let julia = Mandelbulb { julia: true, c: [3.0, 0.0, 0.0], ..Default::default() };
        assert!(julia.bounding_radius() >= 3.0);
    }
}

