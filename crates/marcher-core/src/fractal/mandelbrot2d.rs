//! The Mandelbrot set {c : z ← z² + c from z₀ = 0 stays bounded} on the complex plane
//! (Mandelbrot 1980), drawn as the seed draws it, or with smooth or boundary colouring.
//! DE (2D): ½·|zₙ|·ln|zₙ|/|∂zₙ/∂c| — a lower bound up to a factor (Milnor 1989).

use super::plane::{self, SLAB};
use super::{DeKind, Formula, Orbit};
use crate::lane::{Real, V3};
use crate::quat::Complex;
use glam::Vec3;

crate::formula_params! {
    /// Parameters of the Mandelbrot set view.
    pub struct Mandelbrot2d {
        /// The point of the plane at the image centre, [re, im].
        center: [f32; 2] = [-0.6, 0.0], range(-4.0, 4.0);
        /// Width of the view on the plane (the height follows the image's aspect).
        view_width: f32 = 3.2, range(1.0e-6, 100.0);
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
        palette_d: [f32; 3] = [0.0, 0.1, 0.2], range(-10.0, 10.0);
    }
}

impl Mandelbrot2d {
    fn escape<T: Real, O: Orbit<T>>(&self, c: Complex<T>, orbit: &mut O) -> plane::Escape<T> {
        let zero = Complex::new(T::splat(0.0), T::splat(0.0));
        plane::iterate(zero, c, zero, 1.0, self.iterations, self.escape_radius, orbit)
    }
}

impl Formula for Mandelbrot2d {
    const SUMMARY: &'static str = "The Mandelbrot set on the complex plane (2D)";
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
        // The set lies in |c| ≤ 2.
        (4.0 + SLAB * SLAB).sqrt() + 1e-3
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

    fn bounded(f: &Mandelbrot2d, re: f64, im: f64) -> bool {
        !f.escape(Complex::new(re, im), &mut ()).escaped
    }

    #[test]
    fn zero_is_in_the_set_and_one_is_not() {
        let f = Mandelbrot2d::default();
        assert!(bounded(&f, 0.0, 0.0));
        assert!(bounded(&f, -1.0, 0.0), "−1 is a period-2 point");
        assert!(!bounded(&f, 1.0, 0.0));
        assert!(!bounded(&f, 0.0, 1.1));
    }

    #[test]
    fn binary_colouring_is_the_seeds_red_and_black() {
        let f = Mandelbrot2d { coloring: 0, ..Default::default() };
        assert_eq!(f.plane_color(0.0, 0.0, 0.01).0, Vec3::new(1.0, 0.0, 0.0));
        assert_eq!(f.plane_color(1.0, 0.0, 0.01).0, Vec3::ZERO);
    }
}
