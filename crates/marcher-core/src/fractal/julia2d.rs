//! A Julia set {z₀ : z ← z² + c stays bounded} on the complex plane (Julia 1918, Fatou),
//! drawn as the seed draws it, or with smooth or boundary colouring.
//! DE (2D): ½·|zₙ|·ln|zₙ|/|∂zₙ/∂z₀| — a lower bound up to a factor.

use super::plane::{self, SLAB};
use super::{DeKind, Formula, Orbit};
use crate::lane::{Real, V3};
use crate::quat::Complex;
use glam::Vec3;

crate::formula_params! {
    /// Parameters of the Julia set view.
    pub struct Julia2d {
        /// The constant c = [re, im] (the seed's Julia set: −0.8 + 0.156i).
        c: [f32; 2] = [-0.8, 0.156], range(-4.0, 4.0);
        /// The point of the plane at the image centre, [re, im].
        center: [f32; 2] = [0.0, 0.0], range(-4.0, 4.0);
        /// Width of the view on the plane (the height follows the image's aspect).
        view_width: f32 = 3.6, range(1.0e-6, 100.0);
        /// Maximum iterations; deep views need more.
        iterations: u32 = 256, range(1, 100_000);
        /// Escape radius; larger gives smoother smooth colouring (2 is the least).
        escape_radius: f32 = 64.0, range(2.0, 1.0e6);
        /// Colouring: 0 binary (bounded red, escaped black), 1 smooth escape time through
        /// the palette, 2 boundary shading from the distance estimate.
        coloring: u32 = 1, range(0, 2);
        /// Cosine palette offset a of colour(t) = a + b·cos(2π(c·t + d)).
        palette_a: [f32; 3] = [0.5, 0.5, 0.5], range(-10.0, 10.0);
        /// Cosine palette amplitude b.
        palette_b: [f32; 3] = [0.5, 0.5, 0.5], range(-10.0, 10.0);
        /// Cosine palette frequency c.
        palette_c: [f32; 3] = [1.0, 1.0, 1.0], range(-100.0, 100.0);
        /// Cosine palette phase d, in turns.
        palette_d: [f32; 3] = [0.3, 0.2, 0.2], range(-10.0, 10.0);
    }
}

impl Julia2d {
    fn escape<T: Real, O: Orbit<T>>(&self, z0: Complex<T>, orbit: &mut O) -> plane::Escape<T> {
        let c = Complex::new(T::splat(self.c[0]), T::splat(self.c[1]));
        let one = Complex::new(T::splat(1.0), T::splat(0.0));
        plane::iterate(z0, c, one, 0.0, self.iterations, self.escape_radius, orbit)
    }
}

impl Formula for Julia2d {
    const SUMMARY: &'static str = "A Julia set z ← z² + c on the complex plane (2D)";
    const DE_KIND: DeKind = DeKind::LowerBound;

    fn de<T: Real, O: Orbit<T>>(&self, p: V3<T>, orbit: &mut O) -> T {
        let e = self.escape(Complex::new(p.x, p.y), orbit);
        plane::slab(p, plane::bound(&e))
    }

    fn inside<T: Real>(&self, p: V3<T>) -> T::Mask {
        let e = self.escape(Complex::new(p.x, p.y), &mut ());
        !e.escaped & p.z.abs().le(T::splat(SLAB))
    }

    fn bounding_radius(&self) -> f32 {
        // Orbits from |z| > R = (1 + √(1 + 4|c|))/2 escape.
        let c = (self.c[0] * self.c[0] + self.c[1] * self.c[1]).sqrt();
        let r = 0.5 * (1.0 + (1.0 + 4.0 * c).sqrt());
        (r * r + SLAB * SLAB).sqrt() + 1e-3
    }

    fn plane(&self) -> Option<super::PlaneView> {
        Some(super::PlaneView { center: self.center, width: self.view_width })
    }

    fn plane_color(&self, x: f64, y: f64, pixel_size: f64) -> (Vec3, bool) {
        let e = self.escape(Complex::new(x, y), &mut ());
        let palette = [self.palette_a, self.palette_b, self.palette_c, self.palette_d];
        let color = plane::colour(&e, self.coloring, self.escape_radius, pixel_size, palette);
        (color, !e.escaped)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn with_c_zero_the_set_is_the_unit_disk() {
        let f = Julia2d { c: [0.0, 0.0], iterations: 200, escape_radius: 2.0, ..Default::default() };
        for (re, im, inside) in [(0.0f64, 0.0f64, true), (0.7, 0.7, true), (0.0, -0.99, true), (1.01, 0.0, false), (0.75, 0.75, false)] {
            let bounded = !f.escape(Complex::new(re, im), &mut ()).escaped;
            assert_eq!(bounded, inside, "z0 = {re} + {im}i");
        }
    }
}
